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


@dataclass
class Window:
    """Per-sample description of one preview window (arrays of length N)."""

    tick: int
    kind: np.ndarray        # (N,) SINGLE | DOUBLE
    step_a: np.ndarray      # (N,) support step (SS) or first step of the DS
    step_b: np.ndarray      # (N,) = step_a in SS, second step in DS
    theta: np.ndarray       # (N,) predefined theta (DS), 0 in SS; 0.5 in a standing DS
    ff: np.ndarray          # (N,) bool: sample of the F-F double support at window start
    yaw: np.ndarray         # (N,) orientation of the constraint rectangle (foot a) [rad]
    variable: list          # step indices that are variable, in order (ΔV blocks)
    nominal: dict           # step index -> (2,) nominal position F_hat [m]
    zmp_ref: np.ndarray     # (N, 2) reference ZMP Z^ref [m]
    standing: bool          # the window starts in the open-ended standing DS

    @property
    def N(self) -> int:
        """Number of samples."""
        return len(self.kind)

    def coefficients(self, j: int) -> list[tuple[int, float]]:
        """[(step, weight)] with centre_j = sum weight * F_step (SS: F_a; DS: (10))."""
        a, b = int(self.step_a[j]), int(self.step_b[j])
        if self.kind[j] == SINGLE or a == b:
            return [(a, 1.0)]
        t = float(self.theta[j])
        return [(a, 1.0 - t), (b, t)]

    def centre(self, j: int) -> np.ndarray:
        """(2,) nominal centre of the rectangle of sample j (before theta variables)."""
        return sum(w * self.nominal[s] for s, w in self.coefficients(j))


def theta_reference(j: int, n: int, profile: tuple) -> float:
    """Predefined theta of DS sample j (0-based) of n: ``profile[j]`` or (j + 1) / (n + 1)."""
    if n <= 0:
        return 0.5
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
    kind = np.empty(N, dtype=np.int8)
    a_arr = np.empty(N, dtype=np.int64)
    b_arr = np.empty(N, dtype=np.int64)
    theta = np.zeros(N)
    ff = np.zeros(N, dtype=bool)
    now = timeline.phase_at(tick)
    standing = now[0] == 'double' and now[4] == 0
    for j in range(N):
        k_, a, b, jj, n = timeline.phase_at(tick + 1 + j)
        a_arr[j], b_arr[j] = a, b
        if k_ == 'single':
            kind[j] = SINGLE
        else:
            kind[j] = DOUBLE
            theta[j] = theta_reference(jj, n, params.theta_profile)
            ff[j] = now[0] == 'double' and (a, b) == (now[1], now[2])
    steps = timeline.steps
    lock_ticks = params.lock_time / T
    variable = []
    nominal = {}
    for s in sorted(set(a_arr.tolist()) | set(b_arr.tolist())):
        st = steps[s]
        is_var = (adapt_feet and not st.landed and st.touchdown > tick
                  and (st.touchdown - tick) > lock_ticks + 1e-9)
        if is_var:
            variable.append(s)
            nominal[s] = st.ref[:2].copy()
        else:
            nominal[s] = st.actual.copy()
    yaw = np.array([steps[a].yaw for a in a_arr])
    zmp_ref = np.empty((N, 2))
    win = Window(tick, kind, a_arr, b_arr, theta, ff, yaw, variable, nominal, zmp_ref, standing)
    ref_pos = {s: (steps[s].ref[:2] if s in variable else steps[s].actual) for s in nominal}
    for j in range(N):
        zmp_ref[j] = sum(w * ref_pos[s] for s, w in win.coefficients(j))
    return win
