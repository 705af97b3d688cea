# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The backend interface, the solution model and the one independent feasibility check.

A backend solves a :class:`~walking_mpc.qp.qp.Qp` and returns a :class:`QpSolution` whose
``found`` is decided by :meth:`Backend._accept`, independently of the solver's own word:
finite x, bounds and rows satisfied within a tolerance. Multipliers follow qpsolvers' signs
(P x + q + z_box + A^T z = 0): ``z_box`` > 0 on an active upper bound, < 0 on an active lower
bound; ``z`` likewise for the two-sided rows. Solver-specific encodings (DAQP's sense flags,
ProxQP's rows) stay inside each backend's file.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..qp import ActiveSet, Affine, Qp

FINITE_INF = 1e20   # what "no bound" (INF) becomes for the backends that need finite numbers


@dataclass
class QpSolution:
    """Result of one QP solve (qpsolvers' field names and signs)."""

    found: bool                 # solved and accepted by the independent check
    x: np.ndarray
    status: str                 # 'solved' | 'max_iterations' | 'infeasible' | 'inaccurate' | ...
    iterations: int = 0
    solve_time: float = 0.0     # [s] wall time of the backend call
    residual: float = 0.0       # largest bound/row violation [same units as the rows]
    z_box: np.ndarray | None = None   # bound multipliers (n,)
    z: np.ndarray | None = None       # row multipliers (m,)


def check_solution(x, qp: Qp) -> float:
    """
    Largest violation of lb <= x <= ub and lo <= A x <= hi (inf if x is not finite).

    Written independently of the backends so that no solver's word is trusted alone.
    """
    if x is None:
        return float('inf')
    viol = np.maximum(qp.lb - x, x - qp.ub).max(initial=0.0)    # NaN in x propagates
    if qp.has_rows:
        Ax = qp.A @ x
        viol = max(viol, np.maximum(qp.lo - Ax, Ax - qp.hi).max(initial=0.0))
    if not viol < float('inf'):             # NaN or inf in x: not a solution
        return float('inf')
    return float(viol)


class Backend:
    """
    Interface: ``solve(qp, warm=None, change=None) -> QpSolution``.

    Subclasses implement :meth:`_solve_raw` (the QP as given, with an optional warm active set
    and a flag telling whether P changed) and, if ``wants_jerk_variable``, :meth:`_solve_rows`
    (min 1/2 x^T P x + q^T x, lo <= C x <= hi, no bounds).
    """

    name = 'base'
    wants_jerk_variable = False   # solve in the better-conditioned variable of ``change``
    keeps_workspace = False       # re-uses its factorisation while the rows' matrix stays

    def __init__(self, tolerance: float = 1e-9, max_iterations: int = 1000):
        self.tolerance = tolerance
        self.max_iterations = max_iterations
        self.feasibility_tol = max(1e-6, 10 * tolerance)
        self._P_version = None
        self._scaled = None          # (D, D P D) of the last P handed over, Jacobi scaling

    def solve(self, qp: Qp, warm: ActiveSet | None = None,
              change: Affine | None = None) -> QpSolution:
        """
        Solve ``qp``; ``warm`` is an optional active set to start from.

        ``change`` offers the affine change of variable x = M x' + m (the jerk variable, see
        :meth:`_solve_changed`), used by the backends that want it (``wants_jerk_variable``).
        Unless ``qp.scale`` is False (the bounded QP (16) is solved well unscaled), the problem
        is Jacobi-scaled first (x = D y, D = diag(P)^-1/2): small gains such as nu = 0.001 on
        w in (21) otherwise give the factorisations a condition number near 1e14 (DAQP then
        needs hundreds of proximal iterations); the scaled problem has a unit diagonal.
        Feasibility is re-checked on the unscaled problem by :meth:`_accept`.
        """
        if change is not None and self.wants_jerk_variable:
            return self._accept(self._solve_changed(qp, change), qp)
        P_changed = qp.P_version < 0 or qp.P_version != self._P_version
        self._P_version = qp.P_version
        if not qp.scale:
            return self._accept(self._solve_raw(qp, warm, P_changed), qp)
        if P_changed or self._scaled is None:
            Dg = 1.0 / np.sqrt(np.maximum(np.diag(qp.P), 1e-12))
            self._scaled = (Dg, qp.P * np.outer(Dg, Dg))
        Dg, P_scaled = self._scaled
        if qp.P_version < 0:
            self._scaled = None
        scaled = Qp(P_scaled, qp.q * Dg, qp.lb / Dg, qp.ub / Dg,
                    None if qp.A is None else qp.A * Dg, qp.lo, qp.hi)
        sol = self._solve_raw(scaled, warm, P_changed)
        sol.x = sol.x * Dg
        if sol.z_box is not None:
            sol.z_box = sol.z_box / Dg
        return self._accept(sol, qp)

    def _accept(self, sol: QpSolution, qp: Qp) -> QpSolution:
        """Judge the solution on the unscaled problem: residual, found, status."""
        sol.residual = check_solution(sol.x, qp)
        if sol.residual == float('inf'):         # no x or not finite
            sol.x = np.full(qp.n, np.nan) if sol.x is None else np.asarray(sol.x, dtype=float)
            if sol.status == 'solved':
                sol.status = 'non_finite'
            sol.found = False
        if sol.found and sol.residual > self.feasibility_tol:
            sol.found, sol.status = False, 'inaccurate'
        return sol

    def _solve_changed(self, qp: Qp, change: Affine) -> QpSolution:
        """
        Solve in the variable x' of x = M x' + m and map the solution back.

        P' = M^T P M, q' = M^T (P m + q); the bounds on x become rows M x' in
        [lb - m, ub - m] (finite ones), the rows A M x' in [lo - A m, hi - A m]. With the jerk
        U as x' the Hessian of (14) has a condition number near 270 instead of 1e8.
        """
        M, m = change.M, change.m
        lb, ub = qp.lb, qp.ub
        fin = np.isfinite(lb) | np.isfinite(ub)
        rows = [M[fin]]
        low, high = [lb[fin] - m[fin]], [ub[fin] - m[fin]]
        if qp.has_rows:
            rows.append(qp.A @ M)
            Am = qp.A @ m
            low.append(qp.lo - Am)
            high.append(qp.hi - Am)
        sol = self._solve_rows(M.T @ qp.P @ M, M.T @ (qp.P @ m + qp.q), np.vstack(rows),
                               np.concatenate(low), np.concatenate(high))
        sol.x = M @ sol.x + m
        sol.z_box = sol.z = None
        return sol

    def _solve_raw(self, qp: Qp, warm: ActiveSet | None, P_changed: bool) -> QpSolution:
        raise NotImplementedError

    def _solve_rows(self, P, q, C, lo, hi) -> QpSolution:
        """Solve min 1/2 x^T P x + q^T x, lo <= C x <= hi as given (well conditioned)."""
        raise NotImplementedError


__all__ = ['Backend', 'QpSolution', 'check_solution', 'FINITE_INF']
