# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Plausibility of a plan: one a walking robot can follow (pure, no ROS).

The generator publishes a plan only if :func:`check_plan` finds nothing wrong with it; else it
publishes the stand-still plan (:meth:`walking_mpc.mpc.WalkingMpc.stand_still`) and says why
on ``/diagnostics``. Checked, with the bounds of :class:`PlanLimits`:

* every number of the plan (CoM states, ZMP, jerk, footsteps) is finite;
* over the first ``horizon`` seconds of the plan (what the robot executes before the next
  plans replace it), the CoM is at most ``max_com_distance`` from the nearest foot on the
  ground and its speed is at most ``max_com_velocity``;
* consecutive footsteps are at most ``max_step_distance`` apart.

Only the beginning of the CoM rollout is checked, on purpose: the rollout (5), (6) of a pushed
state diverges at the end of the 1.5 s preview even in walks that recover (measured with
``simulate``, pushes of 1-4 N over 0.4 s starting 2.0-2.5 s, bounded and l1: the last sample
up to 52 m from the feet and 324 m/s in walks that recovered); only the first samples are
executed, and the next tick replans. The tail is that sensitive in unpushed walks too: an
estimate at rest 3 ticks into a walk (a few mm/s off the plan) gave 623 m/s at +1.5 s, and
the walk went on normally. Over the first 0.3 s the recovering walks stayed within 0.084 m
of the landed feet and 0.25 m/s; the falling ones passed 0.5 m and 2 m/s one to four ticks
before the MPC's own fall detection, and after the plant fell the open-loop prediction ran
to 8.4e4 m.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import ParamGroup, param


@dataclass(frozen=True)
class PlanLimits(ParamGroup):
    """Bounds of a plausible plan (``plausibility.*`` parameters of the generator)."""

    horizon: float = param(0.3, 'Plausibility: the CoM bounds apply to the plan\'s first this '
                           'many seconds (what runs before newer plans replace it)', 's', 0.0,
                           10.0)
    max_com_distance: float = param(
        0.5, 'Plausibility: largest distance of the planned CoM from the nearest foot on the '
        'ground (recovering walks: < 0.09 m)', 'm', 0.01, 1000.0, positive=True)
    max_com_velocity: float = param(
        2.0, 'Plausibility: largest planned CoM speed (recovering walks: < 0.3 m/s)', 'm/s',
        0.01, 1000.0, positive=True)
    max_step_distance: float = param(
        0.5, 'Plausibility: largest distance between consecutive footsteps (walks: < 0.13 m)',
        'm', 0.01, 1000.0, positive=True)


def check_plan(plan, limits: PlanLimits, period: float) -> str:
    """
    Tell what makes a plan implausible.

    :param plan: The :class:`~walking_mpc.result.Plan` (``MpcResult.plan``): ``com``
        (N + 1, 3, 2), ``zmp``, ``jerk`` and ``footsteps`` (StepReport with ``actual``,
        ``landed``, ``index``).
    :param limits: The bounds.
    :param period: Sampling period T [s] of the rollout.
    :return: '' if the plan is plausible, else the reason (one line, values and bounds).
    """
    com = np.asarray(plan.com, dtype=float)
    steps = sorted(plan.footsteps, key=lambda s: s.index)
    feet = np.array([np.asarray(s.actual, dtype=float)[:2] for s in steps]).reshape(-1, 2)
    for name, values in (('CoM', com), ('ZMP', plan.zmp), ('jerk', plan.jerk),
                         ('footsteps', feet)):
        if not np.all(np.isfinite(values)):
            return f'{name} not finite'
    if feet.size:
        gaps = np.hypot(*np.diff(feet, axis=0).T) if len(feet) > 1 else np.zeros(0)
        if gaps.size and gaps.max() > limits.max_step_distance:
            j = int(np.argmax(gaps))
            return (f'footsteps {steps[j].index} and {steps[j + 1].index} are {gaps[j]:.3f} m '
                    f'apart > max_step_distance {limits.max_step_distance} m')
    n = min(len(com) - 1, int(np.floor(limits.horizon / period + 1e-9)))
    head = com[:n + 1]
    speed = np.hypot(head[:, 1, 0], head[:, 1, 1])
    j = int(np.argmax(speed))
    if speed[j] > limits.max_com_velocity:
        return (f'CoM speed {speed[j]:.3f} m/s at +{j * period:.1f} s > max_com_velocity '
                f'{limits.max_com_velocity} m/s')
    ground = feet[[k for k, s in enumerate(steps) if s.landed]][-2:]
    if ground.size:
        dist = np.min(np.hypot(*(head[:, 0, None, :] - ground[None]).transpose(2, 0, 1)),
                      axis=1)
        j = int(np.argmax(dist))
        if dist[j] > limits.max_com_distance:
            return (f'CoM ({head[j, 0, 0]:.3f}, {head[j, 0, 1]:.3f}) m at +{j * period:.1f} s '
                    f'is {dist[j]:.3f} m from the feet on the ground > max_com_distance '
                    f'{limits.max_com_distance} m')
    return ''
