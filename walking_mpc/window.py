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

from dataclasses import dataclass

import numpy as np

from .footsteps import Timeline
from .params import MpcParams

SINGLE = 0
DOUBLE = 1


@dataclass(kw_only=True)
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
    Describe the window of samples tick+1 .. tick+N.

    :param timeline: the walking timeline (steps with touch-down ticks).
    :param tick: current sample k.
    :param N: number of samples.
    :param params: MPC parameters (theta profile, lock time).
    :param adapt_feet: whether unlanded steps may be variable.
    :return: the Window.
    """
    T = timeline.sampling_period
    phases = timeline.phases(tick, N + 1)
    now = phases[0]
    now_double = now[0] == 'double'
    standing = now_double and now[4] == 0
    profile = params.theta_profile
    last_step = len(timeline.steps) - 1
    # plain Python lists, one array each at the end: at N ~ 15 this beats NumPy scalar writes
    kind, a_list, b_list, theta, ff = [], [], [], [], []
    for k_, a, b, jj, n in phases[1:]:
        a_list.append(a)
        b_list.append(b)
        if k_ == 'single':
            kind.append(SINGLE)
            theta.append(0.0)
            ff.append(False)
        else:
            kind.append(DOUBLE)
            theta.append(theta_reference(jj, n, profile, final=b == last_step))
            ff.append(now_double and a == now[1] and b == now[2])
    steps = timeline.steps
    lock_ticks = params.lock_time / T
    first, last = min(a_list), max(b_list)
    variable = []
    nominal = {}
    F = []                                   # nominal positions, indexed by step - first
    yaws = []
    step_yaw, step_side = {}, {}
    for s in range(first, last + 1):
        st = steps[s]
        is_var = (adapt_feet and not st.landed and st.touchdown > tick
                  and (st.touchdown - tick) > lock_ticks + 1e-9)
        if is_var:
            variable.append(s)
            pos = st.ref[:2].copy()
        else:
            pos = st.actual.copy()
        F.append(pos)
        yaws.append(st.ref[2])
        nominal[s] = pos
        step_yaw[s] = st.yaw
        step_side[s] = st.side
    F = np.array(F)
    a_arr = np.array(a_list)
    b_arr = np.array(b_list)
    kind = np.array(kind, dtype=np.int8)
    theta = np.array(theta)
    ia, ib = a_arr - first, b_arr - first
    wb = np.where(kind == SINGLE, 0.0, theta)
    wa = 1.0 - wb
    centres = wa[:, None] * F[ia] + wb[:, None] * F[ib]
    # Z^ref: references of variable steps, actual positions of fixed ones (= the nominal)
    return Window(tick=tick, kind=kind, step_a=a_arr, step_b=b_arr, theta=theta,
                  ff=np.array(ff), yaw=np.array(yaws)[ia], weight_a=wa, weight_b=wb,
                  centres=centres, variable=variable, nominal=nominal, step_yaw=step_yaw,
                  step_side=step_side, standing=standing)
