# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The walk options shared by ``walking-mpc simulate`` and ``walking-mpc physics`` (argparse).

Apart from :mod:`walking_mpc.cli` so that :mod:`walking_mpc.physics.report` uses them without
importing the command (which imports every subcommand).
"""
from __future__ import annotations

import math

from .exceptions import ConfigError
from .footsteps import load_plan, straight_plan
from .params import FORMULATIONS, load_config


def add_walk_arguments(p) -> None:
    """Add the walk options of ``simulate`` and ``physics``: configuration, formulation, plan."""
    p.add_argument('--config', help='YAML parameter file (default: installed walking_mpc.yaml)')
    p.add_argument('--formulation', choices=FORMULATIONS)
    p.add_argument('--steps', type=int, default=10, help='number of steps of the default plan')
    p.add_argument('--step-length', type=float, default=0.04, help='[m] default plan')
    p.add_argument('--yaw-rate', type=float, default=0.0, help='[rad/step] default plan')
    p.add_argument('--plan', help='footstep plan file (YAML or JSON)')
    p.add_argument('--vx', type=float, help='velocity goal [m/s] (velocity mode)')
    p.add_argument('--vy', type=float, default=0.0)
    p.add_argument('--wz', type=float, default=0.0)
    p.add_argument('--step-timing', action='store_true',
                   help='step timing adaptation on (mpc.step_timing): a diverging plan may land '
                   'the current swing sooner')


def walk_from_args(args, **mpc_changes):
    """
    Build the configuration, plan and velocity goal from :func:`add_walk_arguments` options.

    :param mpc_changes: Further ``mpc`` fields to set (None values are ignored).
    :return: (config, plan or None, goal (vx, vy, wz) or None).
    :raises WalkingMpcError: For a bad configuration or plan file.
    """
    if args.steps < 1:
        raise ConfigError('--steps', args.steps, 'at least 1')
    for name in ('step_length', 'yaw_rate', 'vx', 'vy', 'wz'):
        value = getattr(args, name)
        if value is not None and not math.isfinite(value):
            raise ConfigError('--' + name.replace('_', '-'), value, 'not a finite number')
    config = load_config(args.config)
    changes = {k: v for k, v in {'formulation': args.formulation,
                                 'step_timing': getattr(args, 'step_timing', False),
                                 **mpc_changes}.items() if v}
    if changes:
        config = config.replace(mpc=changes)
    plan = None
    if args.plan:
        plan = load_plan(args.plan, config.gait)
    elif args.vx is None:
        plan = straight_plan(args.steps, args.step_length, config.gait, args.yaw_rate)
    goal = None if args.vx is None else (args.vx, args.vy, args.wz)
    if goal is not None:
        check_goal(goal, config)
    return config, plan, goal


def check_goal(goal: tuple, config) -> None:
    """
    Refuse a velocity goal beyond what the step limits allow (the planner would clamp it).

    :raises ConfigError: Naming the first component out of reach and its limit.
    """
    from .velocity import VelocityPlanner
    reachable = VelocityPlanner(config.gait, config.mpc.sampling_period).achievable_goal(goal)
    for name, unit, asked, allowed in zip(('--vx', '--vy', '--wz'), ('m/s', 'm/s', 'rad/s'),
                                          goal, reachable):
        if abs(asked - allowed) > 1e-9 * max(1.0, abs(asked)):
            raise ConfigError(name, asked, f'beyond the step limits of the gait: at most '
                              f'{abs(allowed):.4g} {unit} in this direction')


__all__ = ['add_walk_arguments', 'check_goal', 'walk_from_args']
