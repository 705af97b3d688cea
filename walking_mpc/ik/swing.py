# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Swing-foot trajectories between footsteps.

A swing lifts off at t0 from pose (x0, y0, z0, yaw0) and touches down at t1 at (x1, y1, z1,
yaw1); the sole stays parallel to the ground (roll = pitch = 0). Per coordinate
p in (x, y, z_base, yaw) a quintic polynomial joins the boundary states

    p(t0) = p0, p'(t0) = v0, p''(t0) = a0;   p(t1) = p1, p'(t1) = 0, p''(t1) = 0,

(v0 = a0 = 0 at lift-off: the minimum-jerk profile). The height is z = z_base + h b(s) with
s = (t - t0) / (t1 - t0) and the bump b(s) = 64 s^3 (1 - s)^3, which peaks at b(1/2) = 1 and has
zero first and second derivatives at s = 0 and s = 1, so the apex is ``step_height`` h above
the straight line and the foot leaves and lands with zero velocity and acceleration.

Re-planning: when the landing target changes mid-swing (online foot adaptation), the quintic
is rebuilt from the current state (p, p', p'') at time t to the new target over [t, t1]; the
bump keeps its original timing, so position, velocity and acceleration stay continuous.

Re-timing (step timing adaptation, ``mpc.step_timing``): when the touch-down time moves
mid-swing to t1', every coordinate, the height with its bump included, is rebuilt as one
quintic from its current state (p, p', p'') at t to the (new) target over [t, t1'] and the bump
is dropped from then on (its timing belonged to the old duration): position, velocity and
acceleration stay continuous, and the foot lands at t1' with zero velocity and acceleration.
"""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..exceptions import StateError
from ..geometry import wrap_angle


def quintic_coefficients(p0: np.ndarray, v0: np.ndarray, a0: np.ndarray, p1: np.ndarray,
                         duration: float) -> np.ndarray:
    """
    Coefficients of the quintic from (p0, v0, a0) to (p1, 0, 0) over ``duration``.

    :param p0: Start positions (k,).
    :param v0: Start velocities (k,).
    :param a0: Start accelerations (k,).
    :param p1: End positions (k,).
    :param duration: D > 0 [s].
    :return: (6, k) array c with p(tau) = sum_i c[i] tau^i, tau in [0, D].
    """
    D = float(duration)
    p0, v0, a0, p1 = (np.asarray(a, dtype=float) for a in (p0, v0, a0, p1))
    c = np.zeros((6, p0.size))
    c[0], c[1], c[2] = p0, v0, a0 / 2.0
    # Remaining conditions at tau = D: p = p1, p' = 0, p'' = 0.
    M = np.array([[D ** 3, D ** 4, D ** 5],
                  [3 * D ** 2, 4 * D ** 3, 5 * D ** 4],
                  [6 * D, 12 * D ** 2, 20 * D ** 3]])
    rhs = np.vstack([p1 - (p0 + v0 * D + a0 * D * D / 2.0), -(v0 + a0 * D), -a0])
    c[3:] = np.linalg.solve(M, rhs)
    return c


_EXPONENTS = np.arange(6)


def _poly(c: np.ndarray, tau: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    powers = tau ** _EXPONENTS
    d1 = np.array([0.0, 1.0, 2 * tau, 3 * tau ** 2, 4 * tau ** 3, 5 * tau ** 4])
    d2 = np.array([0.0, 0.0, 2.0, 6 * tau, 12 * tau ** 2, 20 * tau ** 3])
    return powers.dot(c), d1.dot(c), d2.dot(c)


def pose_to_xyzyaw(pose) -> np.ndarray:
    """
    (x, y, z, yaw) of a sole pose.

    :param pose: ``pin.SE3`` or a 4x4 homogeneous matrix.
    :return: (4,) array [m, m, m, rad]; yaw = atan2(R10, R00).
    """
    M = pose.homogeneous if isinstance(pose, pin.SE3) else np.asarray(pose, dtype=float)
    if M.shape != (4, 4) or not np.isfinite(M).all():
        raise StateError('sole pose must be a finite 4x4 matrix or pin.SE3')
    return np.array([M[0, 3], M[1, 3], M[2, 3], math.atan2(M[1, 0], M[0, 0])])


def xyzyaw_to_pose(p: np.ndarray) -> pin.SE3:
    """Flat sole pose (rotation about z by p[3]) at position p[:3]."""
    c, s = math.cos(p[3]), math.sin(p[3])
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return pin.SE3(R, np.asarray(p[:3], dtype=float).copy())


class SwingTrajectory:
    """
    Swing-foot trajectory from lift-off at ``t0`` to touch-down at ``t1``.

    ``evaluate(t)`` returns the sole pose and its (x, y, z, yaw) velocity and acceleration;
    before t0 it holds the start pose, after t1 the target.
    """

    def __init__(self, start, target, t0: float, t1: float, step_height: float):
        """
        Plan a swing.

        :param start: Lift-off sole pose (pin.SE3 or 4x4).
        :param target: Touch-down sole pose (pin.SE3 or 4x4); only x, y, z, yaw are used.
        :param t0: Lift-off time [s].
        :param t1: Touch-down time [s], > t0.
        :param step_height: Apex height h above the straight line [m], >= 0.
        :raises StateError: On non-finite input or t1 <= t0.
        """
        if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
            raise StateError(f'swing needs finite t0 < t1, got {t0}, {t1}')
        if not (math.isfinite(step_height) and step_height >= 0.0):
            raise StateError(f'step height must be finite and >= 0, got {step_height}')
        self.t0 = float(t0)
        self.t1 = float(t1)
        self.step_height = float(step_height)
        self.start = pose_to_xyzyaw(start)
        self.target = pose_to_xyzyaw(target)
        self.target[3] = self.start[3] + wrap_angle(self.target[3] - self.start[3])
        self._t_plan = self.t0
        zero = np.zeros(4)
        self._c = quintic_coefficients(self.start, zero, zero, self.target, self.t1 - self.t0)
        self.replans = 0
        self._bump_until = math.inf     # the bump is added before this time (re-timing)

    def _base(self, t: float):
        tau = min(max(t, self._t_plan), self.t1) - self._t_plan
        return _poly(self._c, tau)

    def _bump(self, t: float):
        D = self.t1 - self.t0
        s = min(max((t - self.t0) / D, 0.0), 1.0)
        h = self.step_height
        b = 64.0 * s ** 3 * (1 - s) ** 3
        db = 64.0 * (3 * s ** 2 * (1 - s) ** 3 - 3 * s ** 3 * (1 - s) ** 2) / D
        ddb = 64.0 * (6 * s * (1 - s) ** 3 - 18 * s ** 2 * (1 - s) ** 2
                      + 6 * s ** 3 * (1 - s)) / (D * D)
        return h * b, h * db, h * ddb

    def evaluate(self, t: float) -> tuple[pin.SE3, np.ndarray, np.ndarray]:
        """
        Sample the trajectory.

        :param t: Time [s].
        :return: (pose, velocity (4,), acceleration (4,)); velocity and acceleration are the
            time derivatives of (x, y, z, yaw), zero outside [t0, t1].
        """
        p, v, a = self._base(t)             # fresh arrays
        if self.t0 < t < self.t1:
            if t < self._bump_until:
                b, db, ddb = self._bump(t)
                p[2] += b
                v[2] += db
                a[2] += ddb
        else:
            v[:] = 0.0
            a[:] = 0.0
        return xyzyaw_to_pose(p), v, a

    def pose_at(self, t: float) -> pin.SE3:
        """Return the pose of :meth:`evaluate` alone (velocity and acceleration not formed)."""
        tau = min(max(t, self._t_plan), self.t1) - self._t_plan
        p = (tau ** _EXPONENTS).dot(self._c)
        if self.t0 < t < self.t1 and t < self._bump_until:
            p[2] += self._bump(t)[0]
        return xyzyaw_to_pose(p)

    def replan(self, t: float, target, min_duration: float = 0.05,
               target_xyzyaw: np.ndarray | None = None) -> bool:
        """
        Move the landing target at time ``t``, keeping position/velocity/acceleration continuous.

        :param t: Current time [s].
        :param target: New touch-down pose (pin.SE3 or 4x4).
        :param min_duration: Below this remaining time [s] the target is not changed (the
            accelerations needed would be unbounded).
        :param target_xyzyaw: ``pose_to_xyzyaw(target)`` if known (not modified here).
        :return: Whether the trajectory was re-planned.
        """
        new = pose_to_xyzyaw(target) if target_xyzyaw is None else target_xyzyaw.copy()
        new[3] = self.start[3] + wrap_angle(new[3] - self.start[3])
        if float(np.abs(new - self.target).max()) <= 1e-9:    # allclose, atol 1e-9, rtol 0
            return False
        if t <= self.t0:
            zero = np.zeros(4)
            self.target = new
            self._t_plan = self.t0
            self._c = quintic_coefficients(self.start, zero, zero, new, self.t1 - self.t0)
            self.replans += 1
            return True
        if self.t1 - t < min_duration:
            return False
        p, v, a = self._state(t)
        self._c = quintic_coefficients(p, v, a, new, self.t1 - t)
        self._t_plan = float(t)
        self.target = new
        self.replans += 1
        return True

    def _state(self, t: float):
        """Return the base polynomial's (p, p', p'') at t (the height too after a re-timing)."""
        return self._base(t)

    def retime(self, t: float, t1: float, target=None, min_duration: float = 0.05,
               target_xyzyaw: np.ndarray | None = None) -> bool:
        """
        Land at ``t1`` instead (and at ``target`` if given), from the current state at ``t``.

        See the module docstring (re-timing): continuous position, velocity and acceleration.

        :param t: Current time [s], inside the swing (t0 < t < the old t1).
        :param t1: New touch-down time [s].
        :param min_duration: A new touch-down closer than this to ``t`` is refused [s].
        :return: Whether the trajectory changed.
        :raises StateError: On a non-finite t1.
        """
        if not math.isfinite(t1):
            raise StateError(f'touch-down time must be finite, got {t1}')
        if target_xyzyaw is not None:
            new = target_xyzyaw.copy()
        elif target is not None:
            new = pose_to_xyzyaw(target)
        else:
            new = self.target.copy()
        new[3] = self.start[3] + wrap_angle(new[3] - self.start[3])
        if abs(t1 - self.t1) <= 1e-9:
            return self.replan(t, None, min_duration, new)
        if t <= self.t0:            # not lifted off yet: the same swing over the new duration
            if not t1 > self.t0:
                return False
            zero = np.zeros(4)
            self.t1, self.target, self._t_plan = float(t1), new, self.t0
            self._c = quintic_coefficients(self.start, zero, zero, new, self.t1 - self.t0)
            self.replans += 1
            return True
        if t1 - t < min_duration or t >= self.t1:
            return False
        p, v, a = self._base(t)
        if t < self._bump_until:    # the height with its bump becomes the base polynomial's
            b, db, ddb = self._bump(t)
            p[2] += b
            v[2] += db
            a[2] += ddb
            self._bump_until = float(t)
        self._c = quintic_coefficients(p, v, a, new, t1 - t)
        self._t_plan, self.t1, self.target = float(t), float(t1), new
        self.replans += 1
        return True


class StepTarget:
    """A footstep for the sole scheduler: side, sole pose (world) and touch-down time [s]."""

    __slots__ = ('side', 'pose', 'touchdown', 'ds_duration', '_xyzyaw')

    def __init__(self, side: str, pose, touchdown: float, ds_duration: float | None = None):
        """
        Store one step.

        :param side: ``'left'`` or ``'right'``.
        :param pose: Sole pose at touch-down (pin.SE3 or 4x4).
        :param touchdown: Touch-down time [s].
        :param ds_duration: Double support after this touch-down [s]; ``None`` uses the
            scheduler's default.
        :raises StateError: On an unknown side or a non-finite value.
        """
        if side not in ('left', 'right'):
            raise StateError(f'unknown side {side!r}')
        if not math.isfinite(touchdown):
            raise StateError('touch-down time must be finite')
        self.side = side
        self.pose = xyzyaw_to_pose(pose_to_xyzyaw(pose)) if not isinstance(pose, pin.SE3) \
            else pin.SE3(pose)
        self.touchdown = float(touchdown)
        self.ds_duration = None if ds_duration is None else float(ds_duration)
        self._xyzyaw = None

    @property
    def xyzyaw(self) -> np.ndarray:
        """(x, y, z, yaw) of :attr:`pose` (computed once; do not modify)."""
        if self._xyzyaw is None:
            self._xyzyaw = pose_to_xyzyaw(self.pose)
        return self._xyzyaw


class SoleScheduler:
    """
    Sole targets over time from a footstep sequence with touch-down times.

    Step i (side s) touches down at t_i; the double support after it lasts
    ``double_support_duration``; the foot s then swings from its last landed pose, lifting off
    at t_{i-1} + double_support_duration (end of the double support of the step before), and
    lands at t_i. Outside a swing a foot stays on its last landed step (or, before any, where
    it was given by ``initial``). A new sequence with a moved landing re-plans the running
    swing (:meth:`SwingTrajectory.replan`).
    """

    def __init__(self, double_support_duration: float, step_height: float,
                 min_replan_duration: float = 0.05):
        """
        Configure the scheduler.

        :param double_support_duration: [s] >= 0.
        :param step_height: Swing apex height [m] >= 0.
        :param min_replan_duration: No re-planning closer than this to touch-down [s].
        """
        self.double_support_duration = float(double_support_duration)
        self.step_height = float(step_height)
        self.min_replan_duration = float(min_replan_duration)
        self.steps: list = []
        self.swings: dict = {}      # side -> SwingTrajectory
        self.landed: dict = {}      # side -> pose where the last swing ended
        self._landed_times: dict = {}   # side -> touch-down time of that swing
        self.replans = 0            # mid-swing re-plannings so far
        self.floor_height = 0.0     # [m] added to the z of every landing target
        self.start: dict | None = None  # side -> pin.SE3 a new swing lifts off from

    def set_steps(self, steps) -> None:
        """Replace the step sequence (sorted by touch-down time here)."""
        self.steps = sorted(steps, key=lambda s: s.touchdown)

    def sample(self, t: float, initial: dict) -> dict:
        """
        Sole targets at time ``t``.

        :param t: Time [s], same clock as the touch-down times.
        :param initial: ``{side: pin.SE3}`` current sole poses, used for a foot that has no
            landed step in the sequence yet.

        A swing that starts lifts off from ``self.start[side]`` when that is set (the measured
        pose of the foot, e.g. where the estimator anchored it) instead of its last target,
        and lands ``self.floor_height`` above its step's z (the estimated floor).
        :return: ``{side: (pose pin.SE3, in_contact bool)}`` for 'left' and 'right'.
        """
        out = {}
        for side in ('left', 'right'):
            out[side] = self._sample_side(t, side, initial[side])
        return out

    def _sample_side(self, t: float, side: str, initial: pin.SE3):
        steps = self.steps
        last = None
        nxt = None
        for i, s in enumerate(steps):
            if s.side != side:
                continue
            if s.touchdown <= t:
                last = i
            elif nxt is None:
                nxt = i
        swing = self.swings.get(side)
        if swing is not None and t >= swing.t1:
            self.landed[side] = xyzyaw_to_pose(swing.target)
            del self.swings[side]
            swing = None
        if last is not None:
            stance = steps[last].pose
            if side in self.landed and abs(steps[last].touchdown - self._landed_t(side)) < 1e-6:
                stance = self.landed[side]
        else:
            stance = self.landed.get(side, initial)
        if nxt is None or nxt == 0:
            return stance, True
        before = steps[nxt - 1]
        ds = self.double_support_duration if before.ds_duration is None else before.ds_duration
        t_lo = before.touchdown + ds
        t_td = steps[nxt].touchdown
        if t < t_lo or t_lo >= t_td:
            return stance, True
        target = steps[nxt].xyzyaw
        if self.floor_height != 0.0:
            target = target.copy()
            target[2] += self.floor_height
        if swing is not None and abs(swing.t1 - t_td) > 1e-6 and swing.t0 < t < swing.t1:
            # a new touch-down time mid-swing (step timing): re-time from the current state
            if swing.retime(t, t_td, None, self.min_replan_duration, target):
                self.replans += 1
                self._landed_times[side] = swing.t1
        elif swing is None or abs(swing.t1 - t_td) > 1e-6:
            start = stance if self.start is None else self.start[side]
            swing = SwingTrajectory(start, steps[nxt].pose if self.floor_height == 0.0 else
                                    xyzyaw_to_pose(target), t_lo, t_td, self.step_height)
            self.swings[side] = swing
            self._landed_times[side] = t_td
        elif swing.replan(t, None, self.min_replan_duration, target):
            self.replans += 1
        return swing.pose_at(t), False

    def _landed_t(self, side: str) -> float:
        return self._landed_times.get(side, math.nan)
