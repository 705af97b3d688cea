# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Velocity-driven footstep references (Herdt et al. 2010, "walking without thinking about it").

A goal g = (v_x, v_y, w_z) is given in the robot (heading) frame. With the step period
T_s = T_ds + T_ss, the robot's mid-feet frame (centre c_i, heading psi_i) advances by one step
per period:

    psi_{i+1} = psi_i + dpsi,                 dpsi = clip(w_z T_s, +-max_step_yaw)
    c_{i+1}   = c_i + R(psi_i + dpsi / 2) (v_x T_s, dy_i)
    F_{i+1}   = c_{i+1} + R(psi_{i+1}) (0, +-w / 2)        (+ for a left foot)

where c_i = F_i + R(psi_i) (0, -+w / 2) is the centre seen from the previous foot F_i, w the
nominal step width, and the lateral motion is made by the step towards the goal only:
dy_i = 2 v_y T_s when the swing foot is on the side of v_y and 0 for the closing step, so the
average lateral velocity is v_y. The position relative to the previous foot,
r = R_i^T (F_{i+1} - F_i), is then clamped to the velocity-mode limits around the nominal
(0, +-w) (forward <= max_step_length, backward <= max_step_back, widening <= max_step_lateral)
and to the safety zone (13), and the yaw change to max_step_yaw (and 30 deg). In steady
walking each step advances the mid-feet frame by v_x T_s, so the average CoM velocity is the
goal, and the feet (hence the rectangles R_i of (7)) turn by w_z T_s per step.

Timeline handling: landed steps and the swing foot's target (the first step with
touch-down > tick) are never changed; every step after it is regenerated from the goal. From
standstill the open-ended double support is restarted as the initial double support; when the
goal becomes zero one final step puts the feet side by side at the nominal width and the
timeline ends (the robot stands in double support, ZMP centred).

The CoM velocity reference of the velocity term alpha / 2 ||C' - C'_ref||^2 is the achievable
goal rotated to the world frame by the heading at each preview sample k + 1 .. k + N, and zero
in the standing double support.
"""
from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .exceptions import ConfigError, StateError
from .footsteps import (Footstep, MAX_RELATIVE_YAW, safety_zone_box, Timeline, TimelineStep,
                        YAW_TOLERANCE)
from .geometry import rotation, wrap_angle
from .params import GaitParams, ticks_of

STOP_TOLERANCE = 1e-3                   # [m] feet closer than this to side by side are stopped
GOAL_EPSILON = 1e-9                     # goal components below this are zero


def _other(side: str) -> str:
    return 'right' if side == 'left' else 'left'


class VelocityPlanner:
    """Generate reference footsteps on a :class:`~walking_mpc.footsteps.Timeline` from a goal."""

    def __init__(self, gait: GaitParams, sampling_period: float):
        """
        Create a planner.

        :param gait: Step timing, width, safety zone and velocity-mode limits.
        :param sampling_period: MPC period T [s]; the gait durations must be multiples of it.
        :raises ConfigError: If a duration is not a multiple of T or a step lasts no sample.
        """
        self._last_key = None
        gait.validate()
        T = float(sampling_period)
        if not T > 0:
            raise ConfigError('sampling_period', sampling_period, 'must be > 0')
        ticks = {}
        for name in ('single_support_duration', 'double_support_duration',
                     'initial_double_support_duration'):
            v = getattr(gait, name)
            ticks[name] = ticks_of(v, T)
            if ticks[name] is None:
                raise ConfigError(name, v, f'must be a multiple of the sampling period {T}')
        self.gait = gait
        self.sampling_period = T
        self.ss_ticks = ticks['single_support_duration']
        self.ds_ticks = ticks['double_support_duration']
        self.initial_ds_ticks = ticks['initial_double_support_duration']
        if self.ss_ticks + self.ds_ticks < 1:
            raise ConfigError('single_support_duration', gait.single_support_duration,
                              'a step needs at least one sample')
        self.step_period = (self.ss_ticks + self.ds_ticks) * T   # T_s [s]
        self.max_yaw = min(gait.max_step_yaw, MAX_RELATIVE_YAW)

    def achievable_goal(self, goal) -> tuple[float, float, float]:
        """
        Clamp a goal to what the step limits allow.

        :param goal: (v_x, v_y, w_z) in the robot frame [m/s, m/s, rad/s].
        :return: The clamped goal: v_x T_s in [-max_step_back, max_step_length] and the safety
            zone, 2 |v_y| T_s <= max_step_lateral (and the outer zone), |w_z| T_s <= max yaw.
        :raises StateError: If the goal is not three finite numbers.
        """
        g = goal_vector(goal)
        gait = self.gait
        Ts = self.step_period
        front, outer, back, inner = gait.safety_zone
        x_hi = min(gait.max_step_length, gait.safety_offset_x + front)
        x_lo = max(-gait.max_step_back, gait.safety_offset_x - back)
        lat = min(gait.max_step_lateral, outer)
        vx = float(np.clip(g[0], min(x_lo, 0.0) / Ts, max(x_hi, 0.0) / Ts))
        vy = float(np.clip(g[1], -lat / (2 * Ts), lat / (2 * Ts)))
        wz = float(np.clip(g[2], -self.max_yaw / Ts, self.max_yaw / Ts))
        return tuple(0.0 if abs(v) < GOAL_EPSILON else v for v in (vx, vy, wz))

    def next_step(self, prev: Footstep, goal) -> Footstep:
        """
        Place the reference footstep after ``prev`` for an (achievable) goal.

        :param prev: Previous foot (side, actual position, yaw).
        :param goal: (v_x, v_y, w_z), robot frame.
        :return: The next footstep, on the other side, with the gait's durations.
        """
        gait = self.gait
        vx, vy, wz = self.achievable_goal(goal)
        Ts = self.step_period
        side = _other(prev.side)
        sign = 1.0 if side == 'left' else -1.0
        half = gait.step_width / 2.0
        dpsi = float(np.clip(wz * Ts, -self.max_yaw, self.max_yaw))
        yaw = prev.yaw + dpsi
        centre = prev.position + rotation(prev.yaw) @ np.array([0.0, sign * half])
        dy = 2.0 * vy * Ts if sign * vy > 0 else 0.0
        centre = centre + rotation(prev.yaw + dpsi / 2.0) @ np.array([vx * Ts, dy])
        target = centre + rotation(yaw) @ np.array([0.0, sign * half])
        rel = self.clamp_relative(rotation(prev.yaw).T @ (target - prev.position), prev.side)
        p = prev.position + rotation(prev.yaw) @ rel
        return Footstep(side, float(p[0]), float(p[1]), float(yaw),
                        self.ds_ticks * self.sampling_period,
                        self.ss_ticks * self.sampling_period)

    def clamp_relative(self, rel: npt.NDArray[np.float64], prev_side: str) -> np.ndarray:
        """
        Clamp a relative step r = R_i^T (F_{i+1} - F_i) to the step limits and safety zone.

        :param rel: (2,) position of the next foot in the previous foot's frame [m].
        :param prev_side: Side of the previous foot.
        :return: (2,) clamped relative position.
        """
        gait = self.gait
        sign = -1.0 if prev_side == 'left' else 1.0     # side of the next foot (+ = left)
        lo, hi = safety_zone_box(gait, prev_side)
        lo, hi = lo.copy(), hi.copy()
        lo[0] = max(lo[0], -gait.max_step_back)
        hi[0] = min(hi[0], gait.max_step_length)
        outward = sign * gait.step_width + sign * gait.max_step_lateral
        if sign > 0:
            hi[1] = min(hi[1], outward)
        else:
            lo[1] = max(lo[1], outward)
        lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
        return np.clip(np.asarray(rel, dtype=float), lo, hi)

    def stop_step(self, prev: Footstep) -> Footstep:
        """
        Place the final step: feet side by side at the nominal width, same yaw as ``prev``.

        :param prev: The foot the robot will stand next to.
        :return: The final footstep.
        """
        side = _other(prev.side)
        sign = 1.0 if side == 'left' else -1.0
        rel = self.clamp_relative(np.array([0.0, sign * self.gait.step_width]), prev.side)
        p = prev.position + rotation(prev.yaw) @ rel
        return Footstep(side, float(p[0]), float(p[1]), prev.yaw,
                        self.ds_ticks * self.sampling_period,
                        self.ss_ticks * self.sampling_period)

    def side_by_side(self, a: TimelineStep, b: TimelineStep) -> bool:
        """Tell whether ``b`` stands next to ``a`` at the nominal width with the same yaw."""
        stop = self.stop_step(a.footstep())
        return (b.side == stop.side and abs(wrap_angle(b.yaw - a.yaw)) <= YAW_TOLERANCE
                and float(np.hypot(*(b.actual - stop.position))) <= STOP_TOLERANCE)

    def update(self, timeline: Timeline, tick: int, goal, horizon_ticks: int) -> int:
        """
        Regenerate the future steps of ``timeline`` for a velocity goal.

        Landed steps and the swing target (first step with touchdown > tick) are kept; the
        steps after it are replaced (:meth:`Timeline.replace_future`). For a non-zero goal,
        steps are generated until one touches down after ``tick + horizon_ticks``, plus one
        more. For a zero goal at most one final step is added, putting the feet side by side.
        From standstill, the open-ended double support is restarted at ``tick`` as the initial
        double support.

        :param timeline: The timeline (changed through its methods).
        :param tick: Current tick.
        :param goal: (v_x, v_y, w_z) in the robot frame [m/s, m/s, rad/s].
        :param horizon_ticks: Preview length N [samples].
        :return: Index of the first regenerated step (``len(timeline.steps)`` if none).
        :raises StateError: If the goal is not three finite numbers.
        """
        g = self.achievable_goal(goal)
        moving = any(v != 0.0 for v in g)
        steps = timeline.steps
        target = timeline.swing_target(tick)
        # nothing to regenerate when the goal, the swing target and the timeline (its version)
        # are those the previous call left and the generated steps still cover the horizon:
        # the steps would be the same (next_step is deterministic)
        key = (g, target, timeline.version)
        if moving and target is not None and key == self._last_key \
                and steps[-2].touchdown > tick + horizon_ticks:
            return len(steps)
        self._last_key = None
        if target is None:
            keep = len(steps) - 1
            if not moving and timeline.standing(tick):
                return len(steps)
            if moving:   # standing or still in the final double support: restart it
                timeline.restart_double_support(tick, self.initial_ds_ticks, self.ss_ticks)
        else:
            keep = target
        kept = timeline.steps[keep]
        if not moving:
            stop = () if self.side_by_side(timeline.steps[keep - 1], kept) \
                else (self.stop_step(kept.footstep()),)
            return timeline.replace_future(keep, stop)
        new = []
        prev, touchdown = kept.footstep(), kept.touchdown
        step_ticks = self.ds_ticks + self.ss_ticks
        while True:
            beyond = touchdown > tick + horizon_ticks
            prev = self.next_step(prev, g)
            new.append(prev)
            touchdown = kept.next_touchdown + (len(new) - 1) * step_ticks
            if beyond:
                break
        first = timeline.replace_future(keep, new)
        if target is not None:
            self._last_key = (g, target, timeline.version)
        return first


def goal_vector(goal) -> np.ndarray:
    """
    Check a velocity goal and return it as an array.

    :param goal: (v_x, v_y, w_z) in the robot frame [m/s, m/s, rad/s].
    :return: (3,) float array.
    :raises StateError: If the goal is not three finite numbers.
    """
    g = np.array(goal, dtype=float).ravel() if _numeric(goal) else None
    if g is None or g.shape != (3,) or not np.all(np.isfinite(g)):
        raise StateError(f'velocity goal must be three finite numbers (vx, vy, wz), got '
                         f'{goal!r}')
    return g


def _numeric(goal) -> bool:
    try:
        np.array(goal, dtype=float)
    except (TypeError, ValueError):
        return False
    return True


def reference_velocity(timeline: Timeline, tick: int, N: int, goal) -> npt.NDArray[np.float64]:
    """
    World-frame CoM velocity reference C'_ref of the preview samples tick + 1 .. tick + N.

    C'_ref(k + j) = R(heading(k + j)) (v_x, v_y), zero in the standing double support; the
    heading is :meth:`~walking_mpc.footsteps.Timeline.headings`. The goal is used as given:
    clamp it first with :meth:`VelocityPlanner.achievable_goal` to follow what the steps
    achieve.

    :param timeline: The timeline (after :meth:`VelocityPlanner.update`).
    :param tick: Current tick k.
    :param N: Number of preview samples.
    :param goal: (v_x, v_y, w_z) in the robot frame [m/s, m/s, rad/s].
    :return: (N, 2) reference velocities [m/s].
    :raises StateError: If the goal is not three finite numbers.
    """
    vx, vy, _ = goal_vector(goal)
    out = np.zeros((N, 2))
    if vx == 0.0 and vy == 0.0:
        return out
    psi = timeline.headings(tick + 1, N)
    c, s = np.cos(psi), np.sin(psi)
    out[:, 0] = c * vx - s * vy
    out[:, 1] = s * vx + c * vy
    # zero in the open-ended standing double support (no step ahead of the sample)
    standing = [ph.standing and timeline.swing_target(tick + 1 + j) is None
                for j, ph in enumerate(timeline.phases(tick + 1, N))]
    out[np.array(standing, dtype=bool)] = 0.0
    return out
