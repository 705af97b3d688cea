# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The preview window: what each of the N samples z_{k+1} .. z_{k+N} is constrained by.

For sample j (time (k + j) T) the timeline gives the phase: single support on step a, or double
support (DS) from step a to step b. A DS sample gets the point p(theta) = theta F_b + (1 - theta)
F_a of (10) with a predefined theta (profile, eq. (12)); the rectangle has the orientation of
foot a (Section III-B). The DS the robot is in *now* (sample k) is the F-F case of Section
III-B.1: its samples get ``ff = True`` and are handled by the selected ``ff_mode`` (theta as a
QP variable, two thetas, or the exact hull).

Footsteps are fixed when landed (touch-down <= k) or locked (touch-down closer than
``lock_time``); the others are variable (8) when the formulation adapts feet. Nominal positions
F_hat are the actual (adapted) positions of fixed steps and the references of variable ones.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from operator import attrgetter

import numpy as np

from .footsteps import Support, Timeline
from .params import MpcParams

# the Support values as plain ints for the int8 ``kind`` arrays: NumPy compares its scalars
# with an IntEnum on the slow object path (8 us against 0.04 us with an int)
SINGLE = int(Support.SINGLE)
DOUBLE = int(Support.DOUBLE)


@dataclass(kw_only=True, slots=True)
class Window:
    """
    Per-sample description of one preview window (arrays of length N).

    Built by :func:`build_window`; it carries everything the QP rows need (nominal positions,
    yaw and side of the steps it covers), so no builder reads the timeline.
    """

    tick: int                # current sample k
    kind: np.ndarray         # (N,) SINGLE | DOUBLE
    step_a: np.ndarray       # (N,) support step (SS) or first step of the DS
    step_b: np.ndarray       # (N,) = step_a in SS, second step in DS
    theta: np.ndarray        # (N,) predefined theta (DS), 0 in SS; 0.5 in a standing DS
    ff: np.ndarray           # (N,) bool: sample of the F-F double support at window start
    yaw: np.ndarray          # (N,) orientation of the constraint rectangle (foot a) [rad]
    weight_a: np.ndarray     # (N,) weight of step a in the centre, (10): 1 - theta or 1
    weight_b: np.ndarray     # (N,) weight of step b: theta (DS) or 0 (SS)
    centres: np.ndarray      # (N, 2) nominal rectangle centres = reference ZMP Z^ref [m]
    variable: list           # step indices that are variable, in order (dV blocks)
    nominal: dict            # step index -> (2,) nominal position F_hat [m]
    step_yaw: dict           # step index -> yaw of the step [rad] (steps of the window)
    step_side: dict          # step index -> 'left' | 'right'
    standing: bool           # the window starts in the open-ended standing DS
    memo: dict = field(default_factory=dict, repr=False, compare=False)   # derived tables

    @property
    def zmp_ref(self) -> np.ndarray:
        """(N, 2) reference ZMP Z^ref: the nominal centres (no copy)."""
        return self.centres

    @property
    def N(self) -> int:
        """Number of samples."""
        return len(self.kind)

    def coefficients(self, j: int) -> list[tuple[int, float]]:
        """[(step, weight)] with centre_j = sum weight * F_step (SS: F_a; DS: (10))."""
        a, b = int(self.step_a[j]), int(self.step_b[j])
        if a == b:
            return [(a, 1.0)]
        return [(a, float(self.weight_a[j])), (b, float(self.weight_b[j]))]

    def centre(self, j: int) -> np.ndarray:
        """(2,) nominal centre of the rectangle of sample j (before variables)."""
        return self.centres[j]


def theta_reference(j: int, n: int, profile: tuple, final: bool = False) -> float:
    """
    Predefined theta of DS sample j (0-based) of n: ``profile[j]`` or (j + 1) / (n + 1).

    The final double support (the robot stops between the last two steps) ramps to the
    mid-point instead, 0.5 (j + 1) / n, so that its reference never passes the standing
    theta 0.5 that follows (with (j + 1) / (n + 1) it went 1/3, 2/3, then back to 0.5).
    """
    if n <= 0:
        return 0.5
    if final:
        return 0.5 * (j + 1.0) / n
    if len(profile) == n:
        return float(profile[j])
    return (j + 1.0) / (n + 1.0)


def build_window(timeline: Timeline, tick: int, N: int, params: MpcParams,
                 adapt_feet: bool = True) -> Window:
    """
    Describe the window of samples tick+1 .. tick+N (one-shot; see :class:`WindowBuilder`).

    :param timeline: the walking timeline (steps with touch-down ticks).
    :param tick: current sample k.
    :param N: number of samples.
    :param params: MPC parameters (theta profile, lock time).
    :param adapt_feet: whether unlanded steps may be variable.
    :return: the Window.
    """
    return WindowBuilder(N, params).build(timeline, tick, adapt_feet)


_timing = attrgetter('touchdown', 'ds_ticks', 'ds_start')


@dataclass(frozen=True)
class PhaseTable:
    """
    The phases of every tick t0 .. t0 + len - 1 of a timeline, as read-only arrays.

    They depend only on the timeline's timing (touch-downs, double-support lengths and
    restarts, number of steps), not on positions, so they are built once per timing change
    and every window is a slice of them.
    """

    key: tuple
    t0: int
    kind: np.ndarray          # SINGLE | DOUBLE
    step_a: np.ndarray
    step_b: np.ndarray
    theta: np.ndarray         # predefined theta (12) of DS samples, 0 in SS
    weight_a: np.ndarray      # weight of step a in the centre (10): 1 - theta (DS) or 1
    weight_b: np.ndarray      # weight of step b: theta (DS) or 0 (SS)
    standing: np.ndarray      # bool: the open-ended standing DS (n = 0)

    @classmethod
    def build(cls, timeline: Timeline, key: tuple, t0: int, length: int,
              profile: tuple) -> 'PhaseTable':
        """Tabulate ``timeline.phases(t0, length)``."""
        last_step = len(timeline.steps) - 1
        kind, a_list, b_list, theta, standing = [], [], [], [], []
        for support, a, b, j, n in timeline.phases(t0, length):
            a_list.append(a)
            b_list.append(b)
            if support == SINGLE:
                kind.append(SINGLE)
                theta.append(0.0)
                standing.append(False)
            else:
                kind.append(DOUBLE)
                theta.append(theta_reference(j, n, profile, final=b == last_step))
                standing.append(n == 0)
        kind = np.array(kind, dtype=np.int8)
        theta = np.array(theta)
        wb = np.where(kind == SINGLE, 0.0, theta)
        arrays = (kind, np.array(a_list), np.array(b_list), theta, 1.0 - wb, wb,
                  np.array(standing))
        for arr in arrays:
            arr.flags.writeable = False
        return cls(key, t0, *arrays)


class WindowBuilder:
    """
    Build the windows of one MPC (horizon N, its parameters), tick after tick.

    The phases come from a :class:`PhaseTable` rebuilt only when the timeline's timing
    changes (checked each tick on the steps' touch-down, double-support length and restart);
    per tick only the few steps the window covers are read (positions, yaw, side, variable).
    """

    def __init__(self, N: int, params: MpcParams, caching: bool = True):
        self.N = N
        self.params = params
        self.caching = caching          # False: every window from scratch (test_caches.py)
        # step timing: the variable steps' nominal F_hat (and Z^ref) is their adapted position
        self.from_adapted = params.step_timing
        # The phase table in use. Invariant: its ``key`` is the timing key of the timeline it
        # was built from (number of steps and each step's touch-down, DS length and restart,
        # everything Timeline.phases reads) and it covers ticks t0 .. t0 + len - 1; it is
        # reused while the key is the same and the window fits. One table.
        self._table: PhaseTable | None = None
        self._table_version = None      # timeline version the table was last checked on
        # Timing key per timeline version. Key: the version (one process-wide sequence: equal
        # versions are equal contents). 64 entries.
        self._keys = {}
        # The steps a window reads. Key: (version, first, last, adapt_feet), what
        # _WindowSteps reads. 64 entries.
        self._steps = {}
        # Fixed-feet centres (10) and yaws of every tick of a table. Key: (version, the
        # table's identity), checked against the table kept in the value. 16 entries.
        self._centres = {}

    @staticmethod
    def timing_key(steps: tuple) -> tuple:
        """Return what the phases of a timeline depend on: the number of steps, their timing."""
        return (len(steps), tuple(map(_timing, steps)))

    def table(self, timeline: Timeline, tick: int) -> PhaseTable:
        """Return the phase table covering ticks ``tick`` .. ``tick + N`` of ``timeline``."""
        tab = self._table
        N = self.N
        if not self.caching:
            key = self.timing_key(timeline.steps)
            return PhaseTable.build(timeline, key, tick, N + 1, self.params.theta_profile)
        if tab is not None and timeline.version == self._table_version and \
                tab.t0 <= tick and tick + N + 1 <= tab.t0 + len(tab.kind):
            return tab              # the same content: the same timing
        steps = timeline.steps
        key = self._keys.get(timeline.version)
        if key is None:
            if len(self._keys) >= 64:
                self._keys.clear()
            key = self._keys[timeline.version] = self.timing_key(steps)
        self._table_version = timeline.version
        if tab is None or tab.key != key or tick < tab.t0 or \
                tick + N + 1 > tab.t0 + len(tab.kind):
            # up to the end of the walk (then the standing DS) and at least 4 windows ahead
            end = max(steps[-1].touchdown + steps[-1].ds_ticks, tick) + N + 1
            length = max(end - tick, 4 * (N + 1))
            tab = self._table = PhaseTable.build(timeline, key, tick, length,
                                                 self.params.theta_profile)
        return tab

    def build(self, timeline: Timeline, tick: int, adapt_feet: bool = True) -> Window:
        """Describe the window of samples tick+1 .. tick+N (see :func:`build_window`)."""
        N = self.N
        tab = self.table(timeline, tick)
        i = tick - tab.t0
        window = slice(i + 1, i + N + 1)
        kind, a_arr, b_arr = tab.kind[window], tab.step_a[window], tab.step_b[window]
        wa, wb = tab.weight_a[window], tab.weight_b[window]
        if tab.kind[i] == DOUBLE:       # the F-F double support of Section III-B.1
            ff = (kind == DOUBLE) & (a_arr == tab.step_a[i]) & (b_arr == tab.step_b[i])
        else:
            ff = np.zeros(N, dtype=bool)
        first, last = int(a_arr[0]), int(b_arr[-1])     # the phases move forward only
        cover = self._covered(timeline, first, last, adapt_feet)
        lock_ticks = self.params.lock_time / timeline.sampling_period
        # variable (8): not landed, touch-down after this tick and beyond the lock time
        var = tuple(s for s, td in cover.candidates if td > tick and
                    td - tick > lock_ticks + 1e-9)
        F, nominal, variable = cover.nominal(var)
        # Z^ref: references of variable steps, actual positions of fixed ones (= the nominal)
        if variable:
            ia, ib = a_arr - first, b_arr - first
            centres = wa[:, None] * F[ia] + wb[:, None] * F[ib]
            yaw = cover.yaw[ia]
        else:                       # fixed feet: slices of the timeline's centres and yaws
            centres, yaw = self._fixed_centres(timeline, tab)
            centres, yaw = centres[window], yaw[window]
        return Window(tick=tick, kind=kind, step_a=a_arr, step_b=b_arr,
                      theta=tab.theta[window], ff=ff, yaw=yaw, weight_a=wa,
                      weight_b=wb, centres=centres, variable=variable, nominal=nominal,
                      step_yaw=cover.step_yaw, step_side=cover.step_side,
                      standing=bool(tab.standing[i]))

    def _fixed_centres(self, timeline: Timeline, tab: PhaseTable) -> tuple:
        """Centres (10) and rectangle yaws of every tick of ``tab`` with every foot fixed."""
        key = (timeline.version, id(tab))
        out = self._centres.get(key) if self.caching else None
        if out is None or out[0] is not tab:
            steps = timeline.steps
            F = np.array([st.actual for st in steps])          # nominal = actual (fixed)
            yaws = np.array([float(st.ref[2]) for st in steps])
            centres = tab.weight_a[:, None] * F[tab.step_a] + tab.weight_b[:, None] * \
                F[tab.step_b]
            yaw = yaws[tab.step_a]
            for arr in (centres, yaw):
                arr.flags.writeable = False
            if len(self._centres) >= 16:
                self._centres.clear()
            out = self._centres[key] = (tab, centres, yaw)
        return out[1], out[2]

    def _covered(self, timeline: Timeline, first: int, last: int,
                 adapt_feet: bool) -> '_WindowSteps':
        """Read the steps first..last of the window (once per timeline version)."""
        if not self.caching:
            return _WindowSteps(timeline.steps, first, last, adapt_feet, self.from_adapted)
        key = (timeline.version, first, last, adapt_feet)
        cover = self._steps.get(key)
        if cover is None:
            if len(self._steps) >= 64:
                self._steps.clear()
            cover = self._steps[key] = _WindowSteps(timeline.steps, first, last, adapt_feet,
                                                    self.from_adapted)
        return cover


class _WindowSteps:
    """
    What a window reads of its steps first..last: yaw, side, positions (one timeline version).

    The variable steps depend on the tick (landing, lock time): the nominal positions are
    kept per set of variable steps.
    """

    __slots__ = ('first', 'yaw', 'step_yaw', 'step_side', 'candidates', '_ref', '_actual',
                 '_nominal')

    def __init__(self, steps: tuple, first: int, last: int, adapt_feet: bool,
                 from_adapted: bool = False):
        sel = steps[first:last + 1]
        self.first = first
        self.yaw = np.array([float(st.ref[2]) for st in sel])
        self.yaw.flags.writeable = False
        self.step_yaw = {s: float(st.ref[2]) for s, st in enumerate(sel, first)}
        self.step_side = {s: st.side for s, st in enumerate(sel, first)}
        # the steps that may be variable, with their touch-down
        self.candidates = tuple((s, st.touchdown) for s, st in enumerate(sel, first)
                                if adapt_feet and not st.landed)
        self._ref = [st.actual if from_adapted else st.ref[:2] for st in sel]
        self._actual = [st.actual for st in sel]
        self._nominal = {}

    def nominal(self, variable: tuple) -> tuple:
        """(F (m, 2) by step - first, {step: F_hat}, [variable steps]) for these variable steps."""
        out = self._nominal.get(variable)
        if out is None:
            first = self.first
            F = np.array([self._ref[n] if s in variable else self._actual[n]
                          for n, s in enumerate(range(first, first + len(self._ref)))])
            F.flags.writeable = False
            nominal = {s: F[n] for n, s in enumerate(range(first, first + len(F)))}  # read-only
            out = self._nominal[variable] = (F, nominal, list(variable))
        return out
