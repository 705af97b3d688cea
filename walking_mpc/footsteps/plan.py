# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Footsteps and validated footstep plans.

A footstep is the pose (x, y, yaw) of a sole frame in the world frame; its origin is the
"point of interest" of the ZMP constraints (the ankle projection, Section VI), its yaw gives the
rotation R_i of (7). Steps alternate sides. Step 0 and step 1 are the feet on the ground when a
plan starts (both fixed). Step i >= 1 touches down at ``touchdown`` (start of the double support
from step i-1 to step i, of ``ds_duration``), then is the single support for ``ss_duration``
while the other foot swings to step i+1. After the last step lands the robot stands in double
support between the last two steps, ZMP reference at their midpoint.

Safety zone (13): step i+1 must satisfy lo <= R_i^T (F_{i+1} - F_i) <= hi, the box d_f around
the nominal offset O_L = (offset_x, +-step_width) in the frame of step i (see
:func:`safety_zone_box`).
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..exceptions import PlanError
from ..geometry import rotation, SafetyZone, wrap_angle
from ..params import GaitParams, ticks_of

SIDES = ('left', 'right')
# the theta_max = 0.85 heuristic of Section III-B.1 holds up to this yaw between successive steps
MAX_RELATIVE_YAW = math.radians(30.0)   # [rad]
RULE_TOLERANCE = 1e-9   # [m, rad, s] rounding slack of the reach, yaw and duration rules


@dataclass(frozen=True)
class Footstep:
    """One footstep: side, sole pose in the world frame and timing."""

    side: str                 # 'left' | 'right'
    x: float                  # [m] sole origin (ankle projection), world frame
    y: float                  # [m]
    yaw: float = 0.0          # [rad] sole orientation about z
    ds_duration: float = 0.2  # [s] double support that starts when this step touches down
    ss_duration: float = 0.4  # [s] single support on this step after its double support

    @property
    def position(self) -> np.ndarray:
        """(2,) sole position [m]."""
        return np.array([self.x, self.y])

    def rotation(self) -> np.ndarray:
        """(2, 2) rotation R_i of the sole frame, eq. (7)."""
        return rotation(self.yaw)


@dataclass(frozen=True)
class FootstepPlan:
    """
    A validated footstep sequence.

    ``steps[0]`` and ``steps[1]`` are the feet on the ground at ``start_time``, when the double
    support towards ``steps[1]`` begins (the double support of ``steps[1]``).
    """

    steps: tuple
    start_time: float = 0.0   # [s] touch-down time of steps[1]
    frame_id: str = 'world'

    def touchdown_times(self) -> np.ndarray:
        """(len(steps),) touch-down time [s] of each step; step 0 is -inf (already down)."""
        t = np.empty(len(self.steps))
        t[0] = -np.inf
        t[1] = self.start_time
        for i in range(2, len(self.steps)):
            prev = self.steps[i - 1]
            t[i] = t[i - 1] + prev.ds_duration + prev.ss_duration
        return t


def safety_zone_box(gait: GaitParams, side_prev: str) -> tuple[np.ndarray, np.ndarray]:
    """
    Box lo <= R_i^T (F_{i+1} - F_i) <= hi of the safety zone (13) for the step after ``side_prev``.

    D_f is the box [[-1, 0], [0, -1], [1, 0], [0, 1]] around O_L; O_L = (offset_x, -width) after
    a left foot and (offset_x, +width) after a right foot (mirrored); d_f = (front, outer, back,
    inner), "outer" pointing away from the previous foot
    (:class:`~walking_mpc.geometry.SafetyZone`).

    :return: lo (2,), hi (2,) in the frame of the previous foot [m].
    """
    zone = SafetyZone.from_bounds(gait.safety_zone)
    return zone.box(gait.safety_offset_x, gait.step_width, side_prev)


def _is_number(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)


def check_step_pair(prev_side: str, prev_position: np.ndarray, prev_yaw: float, step: Footstep,
                    index: int, gait: GaitParams,
                    max_relative_yaw: float = MAX_RELATIVE_YAW, prev_name: str = '') -> None:
    """
    Check that ``step`` may follow a foot: it alternates, is reachable (13), and turns little.

    :param prev_side: Side of the previous foot.
    :param prev_position: (2,) previous foot position, world frame [m].
    :param prev_yaw: Previous foot yaw [rad].
    :param step: The next step.
    :param index: Index reported in the error.
    :param gait: Gait parameters (safety zone).
    :param max_relative_yaw: Largest yaw change [rad].
    :param prev_name: How the previous foot is named in messages (default ``step index-1``).
    :raises PlanError: Rules ``alternate``, ``reach`` or ``yaw``.
    """
    prev = prev_name or f'step {index - 1}'
    if step.side == prev_side:
        raise PlanError(f'step {index}: side {step.side} repeats the side of {prev} '
                        '(sides must alternate)', index, 'alternate')
    rel = rotation(prev_yaw).T @ (step.position - np.asarray(prev_position, dtype=float))
    lo, hi = safety_zone_box(gait, prev_side)
    if np.any(rel < lo - RULE_TOLERANCE) or np.any(rel > hi + RULE_TOLERANCE):
        raise PlanError(f'step {index}: relative position ({rel[0]:.3f}, {rel[1]:.3f}) m is '
                        f'outside the safety zone of {prev} (x in [{lo[0]:.3f}, {hi[0]:.3f}], '
                        f'y in [{lo[1]:.3f}, {hi[1]:.3f}])', index, 'reach')
    dyaw = abs(wrap_angle(step.yaw - prev_yaw))
    if dyaw > max_relative_yaw + RULE_TOLERANCE:
        raise PlanError(f'step {index}: yaw change {math.degrees(dyaw):.1f} deg from {prev} '
                        f'exceeds {math.degrees(max_relative_yaw):.0f} deg', index, 'yaw')


def validate_plan(plan: FootstepPlan, gait: GaitParams, sampling_period: float,
                  max_relative_yaw: float = MAX_RELATIVE_YAW) -> None:
    """
    Check every rule of a footstep plan.

    Rules (the ``rule`` attribute of the error): ``frame`` the plan's frame equals
    ``gait.frame_id``; ``length`` at least two steps; ``type`` steps are Footsteps; ``finite``
    finite numbers; ``side`` known sides; ``alternate`` sides alternate; ``time`` start time
    and durations are >= 0 multiples of T and every step but the last lasts at least T (the
    touch-down times increase; the last step's double support counts, its single support does
    not); ``reach`` each step inside the safety zone (13) of its predecessor; ``yaw`` relative
    yaw between successive steps at most ``max_relative_yaw`` (the theta_max = 0.85 heuristic of
    Section III-B.1 holds up to 30 deg).

    :param plan: The plan.
    :param gait: Gait parameters (safety zone, frame).
    :param sampling_period: MPC period T [s].
    :param max_relative_yaw: Largest yaw change between successive steps [rad].
    :raises PlanError: Naming the first step (``step``, None for the whole plan) and rule broken.
    """
    if not isinstance(plan, FootstepPlan) or not isinstance(plan.steps, (tuple, list)):
        raise PlanError('a plan is a FootstepPlan with a sequence of steps', None,
                        'structure')
    steps = plan.steps
    T = sampling_period
    if plan.frame_id != gait.frame_id:
        raise PlanError(f'plan frame {plan.frame_id!r} is not the world frame '
                        f'{gait.frame_id!r}', None, 'frame')
    if not _is_number(plan.start_time):
        raise PlanError(f'plan start time {plan.start_time} is not finite', None, 'finite')
    if plan.start_time < 0:
        raise PlanError(f'plan start time {plan.start_time} is negative (it counts from now)',
                        None, 'time')
    if ticks_of(plan.start_time, T) is None:
        raise PlanError(f'plan start time {plan.start_time} is not a multiple of the sampling '
                        f'period {T}', None, 'time')
    if len(steps) < 2:
        raise PlanError(f'a plan needs at least the two feet on the ground, got {len(steps)} '
                        'step(s)', None, 'length')
    for i, s in enumerate(steps):
        if not isinstance(s, Footstep):
            raise PlanError(f'step {i} is not a Footstep', i, 'type')
        values = (s.x, s.y, s.yaw, s.ds_duration, s.ss_duration)
        if not all(_is_number(v) for v in values):
            raise PlanError(f'step {i}: non-finite number in {values}', i, 'finite')
        if s.side not in SIDES:
            raise PlanError(f'step {i}: side {s.side!r} is not left or right', i, 'side')
        if i >= 1:
            names = ('ds_duration', 'ss_duration') if i < len(steps) - 1 else ('ds_duration',)
            for name in names:
                v = getattr(s, name)
                if v < 0:
                    raise PlanError(f'step {i}: {name} = {v} is negative (times must '
                                    'increase)', i, 'time')
                if ticks_of(v, T) is None:
                    raise PlanError(f'step {i}: {name} = {v} is not a multiple of the '
                                    f'sampling period {T}', i, 'time')
            if i < len(steps) - 1 and s.ds_duration + s.ss_duration < T - RULE_TOLERANCE:
                raise PlanError(f'step {i}: zero step duration, step {i + 1} would touch down '
                                'at the same time (times must increase)', i, 'time')
        if i > 0:
            prev = steps[i - 1]
            check_step_pair(prev.side, prev.position, prev.yaw, s, i, gait, max_relative_yaw)


__all__ = ['SIDES', 'MAX_RELATIVE_YAW', 'RULE_TOLERANCE', 'Footstep', 'FootstepPlan',
           'safety_zone_box', 'check_step_pair', 'validate_plan', 'rotation', 'wrap_angle']
