"""
What one tick of :class:`~walking_mpc.mpc.WalkingMpc` returns: the plan and the tick's report.

``MpcResult.plan`` (:class:`Plan`) is what to execute and publish; ``MpcResult.report``
(:class:`TickReport`) is how it was obtained. Their fields read through ``MpcResult`` too
(``res.zmp`` is ``res.plan.zmp``, ``res.found`` is ``res.report.found``).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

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


@dataclass
class Plan:
    """The plan of one tick: ZMP, jerks, CoM and footsteps from sample k on."""

    tick: int                        # sample k
    time: float                      # [s] time of the state c_k
    formulation: str
    zmp: np.ndarray                  # (N, 2) z_{k+1..k+N}
    zmp_now: np.ndarray              # (2,) C_z c_k
    jerk: np.ndarray                 # (N, 2); jerk[0] is the command for [k, k+1]
    com: np.ndarray                  # (N + 1, 3, 2) states c_k .. c_{k+N}
    window: Window | None
    footsteps: list = field(default_factory=list)            # StepReport around the window
    foot_displacement: dict = field(default_factory=dict)    # step -> (2,) dF = S dV (8)


@dataclass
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
    xi_bound_l1: float = float('nan')    # Section V-E bounds; NaN: not computed
    xi_bound_linf: float = float('nan')

    @property
    def fallback(self) -> bool:
        """Tell whether the plan is the previous one shifted (no accepted QP solution)."""
        return not self.found


@dataclass
class MpcResult:
    """Outcome of one tick: :class:`Plan` and :class:`TickReport` (fields read through)."""

    plan: Plan
    report: TickReport


def _read_through(part: str, name: str) -> property:
    return property(lambda self: getattr(getattr(self, part), name),
                    doc=f'``{part}.{name}``')


for _part, _cls in (('plan', Plan), ('report', TickReport)):
    for _f in fields(_cls):
        setattr(MpcResult, _f.name, _read_through(_part, _f.name))
MpcResult.fallback = _read_through('report', 'fallback')

__all__ = ['MpcResult', 'Plan', 'TickReport', 'StepReport']
