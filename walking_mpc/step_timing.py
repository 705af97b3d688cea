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

Rule (one tick, ``WalkingMpc._adapt_timing``):

0. A push seen (the measured capture point off the previous plan's prediction by more than
   ``mpc.capture_innovation``): the next steps and the swing timing are placed by the
   capturability LP (:func:`capture_steps`), and the QP is solved on them.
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
from dataclasses import dataclass

import numpy as np

from .capturability import capture_bound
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


@dataclass
class Placement:
    """The steps and timing :func:`capture_steps` placed at one sample."""

    timeline: Timeline          # retimed (or the same timing) with the placed steps adapted
    stance: int | None          # the stance step whose single support was shortened
    nominal_ss: int             # its single support before [samples]
    ss: int | None              # its new single support [samples] (None: not retimed)
    impulse: float              # [N s] the LP's largest impulse still capturable
    steps: dict                 # step -> (x, y) placed

    def report(self) -> dict:
        """JSON-friendly {'impulse', 'single_support', 'steps'} of the tick report."""
        return {'impulse': self.impulse, 'retimed_step': None if self.ss is None else
                self.stance + 1, 'single_support_ticks': self.ss,
                'steps': {int(s): [float(v) for v in xy] for s, xy in self.steps.items()}}

    def message(self, T: float) -> str:
        """One line for /diagnostics."""
        what = ', '.join(f'{s} at ({xy[0]:.3f}, {xy[1]:.3f})' for s, xy in self.steps.items())
        timing = '' if self.ss is None else (f'; step {self.stance + 1} lands '
                                             f'{(self.nominal_ss - self.ss) * T:.2f} s sooner')
        return (f'push: steps placed by capturability ({self.impulse:.3f} N s still '
                f'capturable): {what}{timing}')


def capture_steps(timeline: Timeline, config, tick: int, state, error) -> Placement | None:
    """
    Place the next steps and the current swing's timing by the capturability LP.

    Called at a sample where the measured capture point is off the previous plan's prediction
    by ``error`` (a push; ``mpc.capture_innovation``). The rest of the push is unknown: it is
    taken to go on for one more sample along ``error``. For the nominal timing and each
    candidate single support (:func:`candidates`), :func:`~walking_mpc.capturability.
    capture_bound` from the current state gives the largest impulse J still capturable; the
    timing of the largest J is kept (the nominal unless a candidate beats it by 5 %), and its
    steps are those that capture ``mpc.capture_fraction`` J with the least l1 change from
    their references (the same LP, J fixed). The LMPC then solves its QP on these steps
    (their positions are its F_hat and Z^ref: ``WindowBuilder.from_adapted``).

    This is the DCM/capture-point step adjustment of Khadiv et al. (2016) in the LP form of
    the bound: the footsteps and the timing answer the push from capturability, not from the
    LMPC's cost (which cannot tell a marginal plan from a safe one one sample after a push).

    :return: The placement, or None (a turning walk, no step to place, nothing capturable).
    """
    T = config.mpc.sampling_period
    s, cands = candidates(timeline, tick, T, config.mpc.min_swing_duration)
    best = None
    for ss in [None] + list(cands):
        tl = timeline
        if ss is not None:
            tl = timeline.copy()
            tl.retime(s, ss)
        steps = {}
        try:
            J = capture_bound(tl, config, tick * T, state, error, T, steps_out=steps,
                              fraction=config.mpc.capture_fraction)
        except ValueError:           # a turning walk: the bound is for straight walks
            return None
        if best is None or J > 1.05 * best[0]:
            best = (J, ss, tl, steps)
    J, ss, tl, steps = best
    steps = {st: xy for st, xy in steps.items() if not tl.steps[st].landed}
    if not steps or not J > 0:
        return None
    tl = tl.copy() if tl is timeline else tl
    for st, xy in steps.items():
        tl.set_adapted(st, np.array(xy, dtype=float))
    nominal = timeline.steps[s].ss_ticks if s is not None else 0
    return Placement(tl, s, nominal, ss, float(J), {st: tuple(xy) for st, xy in steps.items()})


__all__ = ['Placement', 'candidates', 'capture_steps', 'terminal_capture_error']
