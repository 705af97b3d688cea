# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The walk options shared by ``walking-mpc simulate`` and ``walking-mpc physics`` (argparse).

Apart from :mod:`walking_mpc.cli` so that :mod:`walking_mpc.physics.report` uses them without
importing the command (which imports every subcommand).
"""
from __future__ import annotations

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


def walk_from_args(args, **mpc_changes):
    """
    Build the configuration, plan and velocity goal from :func:`add_walk_arguments` options.

    :param mpc_changes: Further ``mpc`` fields to set (None values are ignored).
    :return: (config, plan or None, goal (vx, vy, wz) or None).
    :raises WalkingMpcError: For a bad configuration or plan file.
    """
    config = load_config(args.config)
    changes = {k: v for k, v in {'formulation': args.formulation, **mpc_changes}.items()
               if v}
    if changes:
        config = config.replace(mpc=changes)
    plan = None
    if args.plan:
        plan = load_plan(args.plan, config.gait)
    elif args.vx is None:
        plan = straight_plan(args.steps, args.step_length, config.gait, args.yaw_rate)
    goal = None if args.vx is None else (args.vx, args.vy, args.wz)
    return config, plan, goal


__all__ = ['add_walk_arguments', 'walk_from_args']
