# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
What one tick of :class:`~walking_mpc.mpc.WalkingMpc` returns: the plan and the tick's report.

``MpcResult.plan`` (:class:`Plan`) is what to execute and publish; ``MpcResult.report``
(:class:`TickReport`) is how it was obtained. Callers read them there (``res.plan.zmp``,
``res.report.found``): one place per field.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .window import Window


@dataclass
class StepReport:
    """A footstep as reported in a result (reference and actual pose, timing)."""

    index: int
    side: str
    ref: np.ndarray        # (3,) x, y, yaw
    actual: np.ndarray     # (3,) x, y, yaw (yaw is not adapted)
    touchdown_time: float  # [s]
    ds_duration: float     # [s]
    ss_duration: float     # [s]
    landed: bool
    variable: bool
    initial: bool = False  # on the ground before the timeline: touchdown_time is a placeholder


class Plan:
    """
    The plan of one tick: ZMP, jerks, CoM and footsteps from sample k on.

    ``com`` (the rollout (5), (6)) and ``footsteps`` (reports of the steps around the window,
    from a snapshot taken at the tick) are computed when first read.
    """

    __slots__ = ('tick', 'time', 'formulation', 'zmp', 'zmp_now', 'jerk', 'window',
                 'foot_displacement', '_com', '_rollout', '_footsteps', '_reports')

    def __init__(self, tick: int, time: float, formulation: str, zmp: np.ndarray,
                 zmp_now: np.ndarray, jerk: np.ndarray, window: Window | None,
                 rollout: Callable[[], np.ndarray], foot_displacement: dict | None = None):
        self.tick = tick                  # sample k
        self.time = time                  # [s] time of the state c_k
        self.formulation = formulation
        self.zmp = zmp                    # (N, 2) z_{k+1..k+N}
        self.zmp_now = zmp_now            # (2,) C_z c_k
        self.jerk = jerk                  # (N, 2); jerk[0] is the command for [k, k+1]
        self.window = window
        self.foot_displacement = {} if foot_displacement is None else foot_displacement
        self._rollout = rollout           # () -> (N + 1, 3, 2) states c_k .. c_{k+N}
        self._com = None
        self._reports = None              # () -> list of StepReport
        self._footsteps = None

    @property
    def com(self) -> np.ndarray:
        """(N + 1, 3, 2) states c_k .. c_{k+N} [m, m/s, m/s^2]."""
        if self._com is None:
            self._com = self._rollout()
        return self._com

    @property
    def footsteps(self) -> list:
        """Return the reports (StepReport) of the steps around the window, as at the tick."""
        if self._footsteps is None:
            self._footsteps = [] if self._reports is None else self._reports()
        return self._footsteps

    def set_footsteps(self, reports: Callable[[], list]) -> None:
        """Give the footstep reports as a function called when first read."""
        self._reports = reports
        self._footsteps = None

    def __repr__(self) -> str:
        return f'Plan(tick={self.tick}, formulation={self.formulation!r})'


@dataclass(slots=True)
class TickReport:
    """How the tick's plan was obtained: solver outcome, timings, divergence, bounds."""

    found: bool                      # QP solved and accepted (else the plan is a fallback)
    status: str                      # the solver's status ('solved', 'max_iterations', ...)
    message: str = ''                # why a fallback, a stop or a fall ('' otherwise)
    solve_time: float = 0.0          # [s] backend call(s)
    update_time: float = 0.0         # [s] building the QP
    iterations: int = 0
    residual: float = 0.0            # largest bound/row violation of the accepted solution
    diverging: bool = False
    fallen: bool = False             # diverging for mpc.fall_timeout: stand-still plan held
    skipped: int = 0                 # samples skipped since the previous solve
    capture_point_error: float = 0.0  # [m] capture point outside the hull of the window's supports
    # mpc.step_timing: (step, nominal, new single support [s]) when this tick retimed a step
    step_timing: tuple | None = None
    # mpc.step_timing: the steps placed by capturability at this tick (a push was seen),
    # :meth:`walking_mpc.step_timing.Placement.report`, or None
    capture_steps: dict | None = None
    # Section V-E bounds (l1, linf), NaN: not computed; or a function computing them when
    # first read (``xi_bound_l1``, ``xi_bound_linf``)
    _xi: Any = field(default=(float('nan'), float('nan')), repr=False, compare=False)

    def _xi_bounds(self) -> tuple:
        xi = self._xi
        if callable(xi):
            xi = self._xi = xi()
        return xi

    @property
    def xi_bound_l1(self) -> float:
        """Section V-E bound on xi for (20) (NaN: not computed)."""
        return self._xi_bounds()[0]

    @xi_bound_l1.setter
    def xi_bound_l1(self, value: float) -> None:
        self._xi = (value, self._xi_bounds()[1])

    @property
    def xi_bound_linf(self) -> float:
        """Section V-E bound on xi for (21) (NaN: not computed)."""
        return self._xi_bounds()[1]

    @xi_bound_linf.setter
    def xi_bound_linf(self, value: float) -> None:
        self._xi = (self._xi_bounds()[0], value)

    def set_xi_bounds(self, bounds: Callable[[], tuple]) -> None:
        """Give the Section V-E bounds as a function () -> (l1, linf), called when first read."""
        self._xi = bounds

    @property
    def fallback(self) -> bool:
        """Tell whether the plan is the previous one shifted (no accepted QP solution)."""
        return not self.found


@dataclass(slots=True)
class MpcResult:
    """Outcome of one tick: :class:`Plan` and :class:`TickReport`."""

    plan: Plan
    report: TickReport


def step_reports(steps: tuple, first: int, last: int, T: float, variable=()) -> list:
    """Build the StepReport objects of ``steps[first..last]`` (clipped to the steps)."""
    first = max(first, 0)
    last = min(last, len(steps) - 1)
    variable = set(variable)
    return [StepReport(i, s.side, s.ref.copy(), np.array([s.actual[0], s.actual[1], s.ref[2]]),
                       s.touchdown * T, s.ds_ticks * T, s.ss_ticks * T, s.landed,
                       i in variable, s.initial)
            for i, s in zip(range(first, last + 1), steps[first:last + 1])]


__all__ = ['MpcResult', 'Plan', 'TickReport', 'StepReport', 'step_reports']
