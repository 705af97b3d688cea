# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The LIPM plant driven by the MPC's jerk, with pushes (pure, no ROS).

Per axis the state (c, c', c'') of eq. (1) is integrated exactly by
:func:`walking_mpc.lipm.integrate` under a piecewise-constant jerk. A CoM plan (the
``com_trajectory`` convention: knots t_j with accelerations a_j) has the jerk
(a_{j+1} - a_j) / (t_{j+1} - t_j) on [t_j, t_{j+1}) and zero outside (:class:`JerkPlan`). A new
plan applies from its stamp s: before s the previous plan's jerk still acts
(:func:`splice_plans`). A push is a constant force F on the CoM over [start, end); F / m is
integrated into velocity and position only, so the commanded acceleration and the ZMP
z = c - c_z / g c'' are unchanged (an unmodelled disturbance). :func:`advance` splits the
interval at plan knots and push edges, so every piece has one jerk and one push and the
integration stays exact. Times are integer nanoseconds.
"""
from __future__ import annotations

from collections import deque
from typing import NamedTuple, Sequence

import numpy as np

from .jerk_plan import JerkPlan, NS  # noqa: F401 (re-exported: the plant's plan type)
from .lipm import capture_point, integrate, zmp_from_state
from .safe_stop import stop_plan


class Disturbance(NamedTuple):
    """
    A push as the plant sees it: a constant acceleration F / m on the CoM over [start, end).

    :class:`walking_mpc.simulation.Push` (a force in seconds) converts to it with
    :meth:`~walking_mpc.simulation.Push.disturbance`.
    """

    start_ns: int               # [ns]
    end_ns: int                 # [ns]
    acceleration: np.ndarray    # (2,) F / m [m/s^2]


def splice_plans(old: JerkPlan | None, new: JerkPlan, start_ns: int | None = None) -> JerkPlan:
    """
    Piecewise plan: ``old`` before the new plan's stamp s, ``new`` from s on.

    The jerk of the result is ``old.jerk_at(t)`` for t < s and ``new.jerk_at(t)`` for t >= s
    (each zero outside its own knots). Its knots are the old knots before s, s itself and the
    new knots after s, so every segment has one constant jerk and the integration split at
    the knots stays exact. Old knots before ``start_ns`` (already integrated) are dropped.

    :param old: The plan in force, or None (zero jerk before s).
    :param new: The plan just received; s = ``new.stamp_ns`` (default its first knot).
    :param start_ns: Time [ns] from which the result is needed (the last tick), or None.
    :return: The spliced plan, with ``stamp_ns`` = s.
    """
    s = int(new.times_ns[0] if new.stamp_ns is None else new.stamp_ns)
    if old is None:
        return new
    lo = s if start_ns is None else min(int(start_ns), s)
    before = [int(t) for t in old.times_ns if lo <= t < s]
    if start_ns is not None and start_ns < s and (not before or before[0] > start_ns):
        before.insert(0, int(start_ns))   # the old segment covering the last tick
    after = [int(t) for t in new.times_ns if t > s]
    knots = before + [s] + after
    if len(knots) < 2:
        return new
    times_ns = np.array(knots, dtype=np.int64)
    mids = 0.5 * (times_ns[:-1] + times_ns[1:])
    jerks = np.array([old.jerk_at(m) if m < s else new.jerk_at(m) for m in mids])
    return JerkPlan(times_ns, jerks.reshape(-1, 2), s)


def advance(state: np.ndarray, t0_ns: int, t1_ns: int, plan: JerkPlan | None,
            pushes: Sequence[Disturbance] = ()) -> np.ndarray:
    """
    Integrate the LIPM exactly from ``t0_ns`` to ``t1_ns``.

    The interval is split at plan knots and push edges, so jerk and push are constant on each
    piece and :func:`walking_mpc.lipm.integrate` is exact.

    :param state: (3, 2) state at ``t0_ns``: rows position, velocity, acceleration.
    :param t0_ns: Start time [ns].
    :param t1_ns: End time [ns], >= ``t0_ns``.
    :param plan: Jerk plan, or None (zero jerk).
    :param pushes: The pushes acting (:class:`Disturbance`).
    :return: (3, 2) state at ``t1_ns``.
    """
    cuts = {t0_ns, t1_ns}
    if plan is not None:
        cuts.update(int(t) for t in plan.times_ns if t0_ns < t < t1_ns)
    for push in pushes:
        cuts.update(t for t in (push.start_ns, push.end_ns) if t0_ns < t < t1_ns)
    edges = sorted(cuts)
    for a, b in zip(edges[:-1], edges[1:]):
        mid = 0.5 * (a + b)
        jerk = plan.jerk_at(mid) if plan is not None else np.zeros(2)
        extra = None
        for push in pushes:
            if push.start_ns <= mid < push.end_ns:
                extra = push.acceleration if extra is None else extra + push.acceleration
        state = integrate(state, jerk, (b - a) * 1e-9, extra)
    return state


def capture_point_distance(state: np.ndarray, com_height: float, gravity: float) -> float:
    """
    Distance [m] of the capture point xi = c + c' / omega from the ZMP z = c - c_z / g c''.

    The LIPM diverges from there (xi' = omega (xi - z)); beyond a few centimetres no ZMP inside
    the feet brings it back.

    :param state: (3, 2) state.
    :return: |xi - z| [m].
    """
    xi = capture_point(state, com_height, gravity)
    return float(np.hypot(*(xi - zmp_from_state(state, com_height, gravity))))


class LipmPlant:
    """
    The LIPM in the loop: integrates the commanded jerk and the pushes up to each tick.

    A plan applies from its stamp s (:func:`splice_plans`). A plan that arrives after the
    plant has integrated past s can still apply from s (``replay``): the integration is redone
    from the last tick at or before s, whose state is kept for ``history_duration``. This is
    what the generator assumes when it advances an estimate with the jerk it commanded.

    A fall stops the plant (:meth:`check_fall`): from then on it integrates nothing, ignores
    plans and pushes, and keeps the state it fell in until :meth:`reset`. Nothing may replay
    past a fall: a plan stamped before the fall would otherwise redo the integration from the
    last state before it up to the current time, and the CoM of a fallen LIPM runs away
    exponentially (measured before this rule: 0.43 m -> 9289 m within 5 s of a 6 N push).

    A plan older than ``plan_timeout`` (the generator died or stalled, or time jumped) is
    stale: from its stamp + ``plan_timeout`` on the plant follows the safe stop of
    :mod:`walking_mpc.safe_stop` from its own state (``stopping``, ``stop_reason``), on the
    support polygon ``support`` (set by the owner from ``footsteps/actual``, or a function of
    the stop's start time [ns] giving it; None: hold the capture point). A fresh plan ends
    the stop; after a stop began nothing replays back before it, and a plan already stale on
    arrival is ignored (``stale_plans``). Time jumping back starts the stop at once (the
    plans in force belong to the old time).

    :param initial_com: (x, y) [m] of the CoM at rest after construction and :meth:`reset`.
    :param history_duration: Past tick states kept for replays [s]; pushes that ended longer
        ago are forgotten.
    :param plan_timeout: [s] age of the last plan beyond which the safe stop takes over;
        0 = never.
    :param resume_tolerance: [m] a plan ends a stop only if its planned capture point
        c + c' / omega (from ``start``) is this close to the plant's at the current time
        (position and velocity in one figure) (a plan made for another state, by a
        generator that has not yet seen the stop, would make the plant fall); a plan more
        than ``plan_timeout`` ahead of the plant's time (another time base) neither.
    """

    def __init__(self, initial_com, history_duration: float = 1.0, plan_timeout: float = 0.0,
                 com_height: float = 0.26, gravity: float = 9.8,
                 resume_tolerance: float = 0.02):
        self.resume_tolerance = resume_tolerance
        self.refused_plans = 0
        self.history_ns = int(round(history_duration * NS))
        self.plan_timeout_ns = int(round(plan_timeout * NS))
        self.com_height, self.gravity = com_height, gravity
        self.support = None     # (k, 2) support polygon, a function of the time [ns], or None
        self.stale_plans = 0
        self.stops = 0
        self.reset(initial_com)

    def reset(self, initial_com) -> None:
        """Stand at rest at ``initial_com``: no plan, no push, no time yet."""
        self.state = np.zeros((3, 2))
        self.state[0] = initial_com
        self.t_ns: int | None = None
        self.plan: JerkPlan | None = None
        self.pushes: list[Disturbance] = []
        self._history: deque = deque()          # (t [ns], (3, 2) state), increasing t
        self.fallen_ns: int | None = None       # time [ns] of the fall, None while standing
        self.fall_reason = ''
        self.plan_ns: int | None = None         # stamp of the last plan applied [ns]
        self.stop_ns: int | None = None         # start of the safe stop [ns], None: no stop
        self.stop_reason = ''
        self._stop_support = None

    @property
    def stopping(self) -> bool:
        """Tell whether the plant follows the safe stop (its plans went stale)."""
        return self.stop_ns is not None

    def start_stop(self, t_ns: int, reason: str) -> None:
        """Follow the safe stop from ``t_ns`` (the current state must be the one at t_ns)."""
        if self.stop_ns is None:        # the feet of the stop's start, kept while it lasts
            self._stop_support = (self.support(t_ns) if callable(self.support)
                                  else self.support)
        self.plan = stop_plan(self.state, t_ns, self.com_height, self.gravity,
                              self._stop_support)
        if self.stop_ns is None:
            self.stops += 1
            self.stop_ns = int(t_ns)
            self.stop_reason = reason

    @property
    def fallen(self) -> bool:
        """Tell whether the plant is down (stopped until :meth:`reset`)."""
        return self.fallen_ns is not None

    def check_fall(self, fall_distance: float, com_height: float, gravity: float) -> bool:
        """
        Stop the plant if its capture point is more than ``fall_distance`` from the ZMP.

        The LIPM diverges from there (xi' = omega (xi - z)) and no ZMP inside the feet brings
        it back. The state at the last tick is kept as the fallen state; plans, pushes and
        the integration are ignored from then on (``fall_reason`` says why).

        :param fall_distance: Fall criterion [m], > 0.
        :return: True if the plant has fallen (now or before).
        """
        if self.fallen:
            return True
        distance = capture_point_distance(self.state, com_height, gravity)
        if not distance > fall_distance and np.all(np.isfinite(self.state)):
            return False
        t = self.t_ns if self.t_ns is not None else 0
        self.fallen_ns = t
        self.fall_reason = (f'fallen at t={t * 1e-9:.3f} s: capture point {distance:.3f} m '
                            f'from the ZMP > fall_distance {fall_distance} m; integration '
                            'stopped (reset to restart)')
        self.plan = None
        self.pushes = []
        self._history.clear()
        return True

    def set_plan(self, plan: JerkPlan, replay: bool = True) -> bool:
        """
        Apply a new plan from its stamp.

        :param plan: The plan (``stamp_ns`` = s).
        :param replay: Redo the integration from s when the plant is already past it.
        :return: True if the integration was redone (never after a fall: the plan is ignored).
        """
        if self.fallen:
            return False
        stamp = plan.stamp_ns
        if stamp is None:
            stamp = int(plan.times_ns[0])
        if (self.plan_timeout_ns > 0 and self.t_ns is not None
                and stamp + self.plan_timeout_ns < self.t_ns):
            self.stale_plans += 1       # stale on arrival: the stop (or the plan) goes on
            return False
        if self.stop_ns is not None:    # a fresh plan ends the stop, from now on
            if not self._resumes(plan, stamp):
                self.refused_plans += 1
                return False
            replay = replay and stamp >= self.stop_ns
            self.stop_ns, self.stop_reason = None, ''
        self.plan_ns = stamp if self.plan_ns is None else max(self.plan_ns, stamp)
        base = None
        if replay and self.t_ns is not None and stamp is not None and stamp < self.t_ns:
            base = next((h for h in reversed(self._history) if h[0] <= stamp), None)
        if base is None:
            self.plan = splice_plans(self.plan, plan, self.t_ns)
            return False
        t_base, state = base
        self.plan = splice_plans(self.plan, plan, t_base)
        self.state = advance(state, t_base, self.t_ns, self.plan, self.pushes)
        while self._history and self._history[-1][0] > t_base:
            self._history.pop()
        self._history.append((self.t_ns, self.state.copy()))
        return True

    def add_push(self, push: Disturbance) -> bool:
        """
        Keep a push (it acts over its interval, from the next integration on).

        :return: False if the plant has fallen (the push is ignored).
        """
        if self.fallen:
            return False
        self.pushes.append(push)
        return True

    def expire_pushes(self, now_ns: int) -> None:
        """Forget pushes that ended before the replay history (they can no longer act)."""
        oldest = now_ns - self.history_ns
        self.pushes = [p for p in self.pushes if p.end_ns > oldest]

    def advance_to(self, now_ns: int) -> bool:
        """
        Integrate up to ``now_ns`` and keep the state for replays.

        The first call, or a time before the last one (time jumped back, pushes forgotten),
        starts the integration at ``now_ns`` from the current state. After a fall only the
        time moves: the state stays the fallen one.

        :return: False if time jumped back, True otherwise.
        """
        if self.fallen:
            forward = self.t_ns is None or now_ns >= self.t_ns
            self.t_ns = now_ns if self.t_ns is None else max(self.t_ns, now_ns)
            return forward
        forward = True
        if self.t_ns is None or now_ns < self.t_ns:
            if self.t_ns is not None:
                self.pushes.clear()
                forward = False
                self.plan_ns = None
                if self.plan_timeout_ns > 0:    # the old time's plans: stop here
                    self.start_stop(now_ns, 'time jumped back')
            self._history.clear()
        else:
            self._stop_if_stale(now_ns)
            self.state = advance(self.state, self.t_ns, now_ns, self.plan, self.pushes)
            self.expire_pushes(now_ns)
            while self._history and self._history[0][0] < now_ns - self.history_ns:
                self._history.popleft()
        self.t_ns = now_ns
        self._history.append((now_ns, self.state.copy()))
        return forward

    def _resumes(self, plan: JerkPlan, stamp: int) -> bool:
        """Tell whether ``plan`` may end the stop (it starts where the plant is, in its time)."""
        t = self.t_ns
        if t is None:
            return True
        if stamp > t + self.plan_timeout_ns:
            return False
        if plan.start is None:
            return True
        t0 = int(plan.times_ns[0])
        planned = advance(plan.start, t0, t, plan) if t >= t0 else plan.start
        gap = (capture_point(planned, self.com_height, self.gravity)
               - capture_point(self.state, self.com_height, self.gravity))
        return bool(np.hypot(*gap) <= self.resume_tolerance)

    def _stop_if_stale(self, now_ns: int) -> None:
        """Start (or renew) the safe stop where the plan in force goes stale before now."""
        if self.plan_timeout_ns <= 0 or self.fallen:
            return
        if self.stop_ns is None:
            if self.plan_ns is None:
                return
            stale_ns = self.plan_ns + self.plan_timeout_ns
            if stale_ns >= now_ns:
                return
            at = max(stale_ns, self.t_ns)
            self.state = advance(self.state, self.t_ns, at, self.plan, self.pushes)
            self.t_ns = at
            self.start_stop(at, f'plan stale: {(now_ns - self.plan_ns) * 1e-9:.3f} s old > '
                                f'plan_timeout {self.plan_timeout_ns * 1e-9} s: safe stop')
        while self.plan is not None and self.plan.times_ns[-1] < now_ns:  # renew its end
            end = int(self.plan.times_ns[-1])
            self.state = advance(self.state, self.t_ns, end, self.plan, self.pushes)
            self.t_ns = end
            self.start_stop(end, self.stop_reason)
