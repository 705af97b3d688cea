# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Step timing adaptation (``mpc.step_timing``): land the swing sooner when that saves the walk.

Formulation: the LMPC of the paper solved over a small set of candidate remaining durations of
the swing in progress (or of the next swing, in double support). It keeps every formulation of
the paper as it is (the QP of a candidate is the same QP on a retimed timeline), reuses the
solver, and is deterministic. Alternatives considered: DCM-based step location and timing
adaptation as one QP (Khadiv et al. 2016) linearises exp(omega T) and replaces the LMPC by a
DCM controller; the IS-MPC timing layer (Scianca et al. 2020) adds a second optimisation in
front of the MPC. Both change the paper's problem; a candidate search over a few durations
(at most ``ss_ticks`` of the nominal swing, here 4) costs a few QPs only on the ticks where
the nominal plan diverges.

Rule (one tick, :func:`choose`):

1. Solve the nominal timing. Its plan is *viable* when the capture point of its last state,
   xi_N = c_N + c'_N / omega, lies within ``mpc.timing_margin`` of the hull of the feet
   the window covers and the step after it (:func:`terminal_capture_error`): the plan brings
   the CoM back over feet it can stand on. A viable nominal plan is kept: an unpushed walk is
   never retimed.
2. Otherwise each candidate single support of the stance step, from the nominal minus one
   sample down to the shortest one allowed (the swing lasts at least ``mpc.min_swing_duration``
   from its lift-off, and lands after the current sample), is solved in that order, and the
   first viable one is kept (the least change of the paper's timing; the QP costs of windows
   with different timings are not comparable: their Z^ref differ). If none is viable, the
   candidate of least terminal capture error is kept when it is strictly below the nominal's.

Only shortening is tried: a push that the feet of the nominal timing cannot catch needs the
next support sooner, not later.
"""
from __future__ import annotations

import math

import numpy as np

from .footsteps import Timeline


def candidates(timeline: Timeline, tick: int, T: float, min_swing: float) -> tuple:
    """
    Return the stance step and its candidate single-support lengths (longest first).

    :param timeline: The timeline at ``tick`` (landed steps marked).
    :param tick: The current sample k.
    :param T: Sampling period [s].
    :param min_swing: Shortest swing [s] (lift-off at the end of the stance step's double
        support to the next touch-down).
    :return: (stance step index, [ss_ticks, ...]) or (None, []) when no swing can be retimed
        (standing, the last step, or the swing already at its shortest).
    """
    steps = timeline.steps
    s = timeline.last_landed(tick)
    if s + 1 >= len(steps) or s < 1 or steps[s + 1].landed:
        return None, []
    st = steps[s]
    if st.ss_ticks <= 0 or steps[s + 1].touchdown <= tick:
        return None, []
    shortest = max(int(math.ceil(min_swing / T - 1e-9)),
                   tick + 1 - st.ds_end, 1)           # lands after the current sample
    return s, list(range(st.ss_ticks - 1, shortest - 1, -1))


def terminal_capture_error(plan_com: np.ndarray, positions: np.ndarray, yaws: np.ndarray,
                           rectangle, supports, w: float) -> float:
    """
    Distance [m] of the plan's final capture point outside the hull of ``positions``' rectangles.

    :param plan_com: (N + 1, 3, 2) planned states.
    :param supports: A :class:`~walking_mpc.supports.SupportCache` (hull of the feet).
    :param w: omega of the LIPM [1/s].
    """
    xi = plan_com[-1, 0] + plan_com[-1, 1] / w
    return supports.capture_point_outside(xi, positions, yaws, rectangle)[0]


__all__ = ['candidates', 'terminal_capture_error']
