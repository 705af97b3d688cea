# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""DAQP (dual active set) through its persistent ``daqp.Model``: set up once per size."""
from __future__ import annotations

import time

import numpy as np

from ..qp import ActiveSet, Qp
from .base import FINITE_INF, Backend, QpSolution

# DAQP's constraint sense flags (bounds then rows)
INACTIVE, ACTIVE_UPPER, ACTIVE_LOWER = 0, 1, 3
_SENSE = np.array([ACTIVE_LOWER, INACTIVE, ACTIVE_UPPER], dtype=np.int32)   # by state + 1


def sense_flags(warm: ActiveSet) -> np.ndarray:
    """DAQP sense array of an active set: 1 = active upper, 3 = active lower, 0 = inactive."""
    return _SENSE[warm.state + 1]


MODELS_KEPT = 16    # workspaces kept, one per QP shape (n, m)


class DaqpBackend(Backend):
    """
    DAQP, warm: one workspace per QP shape (n, m), kept across ticks with its active set.

    The shape changes within a step (the F-F rows of the window's first double support,
    the safety zones of (20)/(21)). A solve that comes back to a kept shape with a warm
    active set (the box QP (16) after a double support) updates that workspace, re-factoring
    the Hessian only if its version changed since; without one it sets up afresh (a cold
    start, never the stale state of an earlier visit).
    """

    name = 'daqp'
    keeps_workspace = True
    _STATUS = {1: 'solved', 2: 'solved', -1: 'infeasible', -2: 'cycling', -3: 'unbounded',
               -4: 'max_iterations', -5: 'nonconvex', -6: 'overdetermined'}

    def __init__(self, tolerance: float = 1e-9, max_iterations: int = 1000):
        super().__init__(tolerance, max_iterations)
        import daqp
        self._daqp = daqp
        self._models = {}          # (n, m) -> [model, H version, bu, bl]
        self._no_rows = {}         # n -> (0, n) empty A
        self._shape = None

    def reset(self) -> None:
        """Drop the workspaces (next solve sets up from scratch: a cold start)."""
        self._models = {}
        self._shape = None

    def _solve_raw(self, qp: Qp, warm: ActiveSet | None, P_changed: bool) -> QpSolution:
        """Solve with the workspace of this shape, set up on its first use."""
        P, q = qp.P, qp.q
        n = len(q)
        A = qp.A
        m = A.shape[0] if A is not None else 0
        shape = (n, m)
        switched = shape != self._shape
        self._shape = shape
        version = self._P_version if self._P_version is not None else -1
        entry = self._models.get(shape)
        if switched and warm is None:   # no active set to start from: a fresh workspace
            entry = None
        if entry is None:
            bu, bl = np.empty(n + m), np.empty(n + m)
        else:
            bu, bl = entry[2], entry[3]
        np.minimum(qp.ub, FINITE_INF, out=bu[:n])
        np.maximum(qp.lb, -FINITE_INF, out=bl[:n])
        if m:
            np.minimum(qp.hi, FINITE_INF, out=bu[n:])
            np.maximum(qp.lo, -FINITE_INF, out=bl[n:])
        sense = None if warm is None else sense_flags(warm)
        t0 = time.perf_counter()
        if entry is None:
            self._models.pop(shape, None)
            if len(self._models) >= MODELS_KEPT:
                self._models.pop(next(iter(self._models)))
            model = self._daqp.Model()
            model.settings = {'primal_tol': self.feasibility_tol * 0.1,
                              'iter_limit': self.max_iterations}
            A_ = A if m else self._no_rows.setdefault(n, np.zeros((0, n)))
            flag = model.setup(np.ascontiguousarray(P), q, A_, bu, bl, sense)
            if isinstance(flag, tuple):
                flag = flag[0]
            if flag < 0:
                self.reset()
                return QpSolution(False, np.full(n, np.nan), 'setup_failed', 0,
                                  time.perf_counter() - t0)
            self._models[shape] = [model, version, bu, bl, qp.A_version]
        else:
            model = entry[0]
            H = None
            if version < 0 or entry[1] != version:
                H = np.ascontiguousarray(P)
                entry[1] = version
            A_new = A if m else None
            if m and qp.A_version >= 0 and entry[4] == qp.A_version:
                A_new = None                    # the same rows: no new factorisation
            entry[4] = qp.A_version
            if sense is None:
                model.update(H=H, f=q, A=A_new, bupper=bu, blower=bl)
            else:
                model.update(H=H, f=q, A=A_new, bupper=bu, blower=bl, sense=sense)
        x, _, flag, info = model.solve()
        elapsed = time.perf_counter() - t0
        flag = int(flag)
        status = self._STATUS.get(flag, f'daqp_{flag}')
        if flag < 0:
            self._models.pop(shape, None)
        lam = info.get('lam')                  # DAQP's signs are qpsolvers' (> 0: upper)
        lam = None if lam is None else np.asarray(lam)
        z_box = lam[:n] if lam is not None and lam.ndim and len(lam) >= n else None
        z = lam[n:] if z_box is not None and m else None
        return QpSolution(flag > 0, None if x is None else np.asarray(x, dtype=float), status,
                          int(info.get('iterations', 0)), elapsed, z_box=z_box, z=z)
