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


class DaqpBackend(Backend):
    """DAQP, warm: the workspace and its active set are kept across ticks while sizes match."""

    name = 'daqp'
    _STATUS = {1: 'solved', 2: 'solved', -1: 'infeasible', -2: 'cycling', -3: 'unbounded',
               -4: 'max_iterations', -5: 'nonconvex', -6: 'overdetermined'}

    def __init__(self, tolerance: float = 1e-9, max_iterations: int = 1000):
        super().__init__(tolerance, max_iterations)
        import daqp
        self._daqp = daqp
        self._model = None
        self._shape = None

    def reset(self) -> None:
        """Drop the workspace (next solve sets up from scratch: a cold start)."""
        self._model = None
        self._shape = None

    def _solve_raw(self, qp: Qp, warm: ActiveSet | None, P_changed: bool) -> QpSolution:
        """Solve with the warm workspace when sizes are unchanged."""
        P, q = qp.P, qp.q
        n = len(q)
        m = qp.A.shape[0] if qp.A is not None else 0
        A_ = qp.A if m else np.zeros((0, n))
        bu = np.concatenate([np.minimum(qp.ub, FINITE_INF), np.minimum(qp.hi, FINITE_INF)]) \
            if m else np.minimum(qp.ub, FINITE_INF)
        bl = np.concatenate([np.maximum(qp.lb, -FINITE_INF), np.maximum(qp.lo, -FINITE_INF)]) \
            if m else np.maximum(qp.lb, -FINITE_INF)
        sense = None if warm is None else sense_flags(warm)
        t0 = time.perf_counter()
        if self._model is None or self._shape != (n, m):
            self._model = self._daqp.Model()
            self._model.settings = {'primal_tol': self.feasibility_tol * 0.1,
                                    'iter_limit': self.max_iterations}
            flag = self._model.setup(np.ascontiguousarray(P), q, A_, bu, bl, sense)
            self._shape = (n, m)
            if isinstance(flag, tuple):
                flag = flag[0]
            if flag < 0:
                self.reset()
                return QpSolution(False, np.full(n, np.nan), 'setup_failed', 0,
                                  time.perf_counter() - t0)
        else:
            kwargs = {} if sense is None else {'sense': sense}
            self._model.update(H=np.ascontiguousarray(P) if P_changed else None, f=q,
                               A=A_ if m else None, bupper=bu, blower=bl, **kwargs)
        x, _, flag, info = self._model.solve()
        elapsed = time.perf_counter() - t0
        flag = int(flag)
        status = self._STATUS.get(flag, f'daqp_{flag}')
        if flag < 0:
            self.reset()
        lam = np.asarray(info.get('lam'))      # DAQP's signs are qpsolvers' (> 0: upper)
        z_box = lam[:n] if lam.ndim and len(lam) >= n else None
        z = lam[n:] if z_box is not None and m else None
        return QpSolution(flag > 0, None if x is None else np.asarray(x, dtype=float), status,
                          int(info.get('iterations', 0)), elapsed, z_box=z_box, z=z)
