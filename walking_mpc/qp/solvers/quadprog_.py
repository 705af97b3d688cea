# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""quadprog (Goldfarb-Idnani dual active set), cold start; bounds become rows."""
from __future__ import annotations

import time

import numpy as np

from ..qp import ActiveSet, Qp
from .base import FINITE_INF, Backend, QpSolution


class QuadprogBackend(Backend):
    """quadprog, cold on every call (the reference of the tests)."""

    name = 'quadprog'

    def __init__(self, tolerance: float = 1e-9, max_iterations: int = 1000):
        super().__init__(tolerance, max_iterations)
        import quadprog
        self._qp = quadprog

    def _solve_raw(self, qp: Qp, warm: ActiveSet | None, P_changed: bool) -> QpSolution:
        """Solve with C^T x >= b built from the finite bounds and rows."""
        n = qp.n
        rows, rhs = [], []
        for M, low, high in ((np.eye(n), qp.lb, qp.ub), (qp.A, qp.lo, qp.hi)):
            if M is None or M.shape[0] == 0:
                continue
            fl = np.isfinite(low) & (low > -FINITE_INF)
            fh = np.isfinite(high) & (high < FINITE_INF)
            rows += [M[fl], -M[fh]]
            rhs += [low[fl], -high[fh]]
        C = np.vstack(rows).T if rows else np.zeros((n, 0))
        b = np.concatenate(rhs) if rhs else np.zeros(0)
        t0 = time.perf_counter()
        try:
            x, _, _, iters, _, _ = self._qp.solve_qp(np.ascontiguousarray(qp.P), -qp.q, C, b, 0)
            found, status, it = True, 'solved', int(iters[0])
        except ValueError as exc:
            x, found, it = np.full(n, np.nan), False, 0
            status = 'infeasible' if 'constraints' in str(exc) else 'failed'
        return QpSolution(found, np.asarray(x, dtype=float), status, it,
                          time.perf_counter() - t0)
