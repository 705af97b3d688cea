"""
QP solver backends behind one interface.

Every formulation is handed over as

    minimize 1/2 x^T P x + q^T x   s.t.  lb <= x <= ub,   lo <= A x <= hi

(infinite entries allowed), and every backend returns a :class:`QpSolution` whose status is
checked independently of the solver's own word: finite x, bounds and rows satisfied within a
tolerance. Multipliers ``lam`` follow the DAQP sign convention for bounds then rows
(P x + q + [I; A]^T lam = 0, lam > 0 on an active upper bound, < 0 on an active lower bound).

Backends: ``daqp`` (dual active set; a persistent workspace reused across ticks, warm active
set), ``proxsuite`` (ProxQP dense on the jerk variable, duality-gap check and explicit
tolerances, see the README's Solvers section), ``quadprog`` (Goldfarb-Idnani, cold).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..exceptions import ConfigError

INF = 1e20   # what "no bound" becomes for the backends
KKT_TOLERANCE = 1e-9   # relative stationarity / complementarity accepted from ProxQP


@dataclass
class QpSolution:
    """Result of one QP solve."""

    x: np.ndarray
    ok: bool
    status: str                 # 'solved' | 'max_iterations' | 'infeasible' | 'inaccurate' | ...
    iterations: int
    solve_time: float           # [s] wall time of the backend call
    lam: np.ndarray | None = None
    residual: float = 0.0       # largest bound/row violation [same units as the rows]


def check_solution(x, lb, ub, A, lo, hi, tol: float) -> float:
    """
    Largest violation of lb <= x <= ub and lo <= A x <= hi (inf if x is not finite).

    Written independently of the backends so that no solver's word is trusted alone.
    """
    if x is None or not np.all(np.isfinite(x)):
        return float('inf')
    viol = max(0.0, float(np.max(lb - x, initial=0.0)), float(np.max(x - ub, initial=0.0)))
    if A is not None and A.shape[0]:
        Ax = A @ x
        viol = max(viol, float(np.max(lo - Ax, initial=0.0)), float(np.max(Ax - hi,
                                                                           initial=0.0)))
    return viol


class Backend:
    """Interface: ``solve(P, q, lb, ub, A, lo, hi, warm=None) -> QpSolution``."""

    name = 'base'

    def __init__(self, tolerance: float = 1e-9, max_iterations: int = 1000):
        self.tolerance = tolerance
        self.max_iterations = max_iterations
        self.feasibility_tol = max(1e-6, 10 * tolerance)

    prefers_change = False   # solve in the better-conditioned variable of ``change`` if given

    def solve(self, P, q, lb, ub, A, lo, hi, warm=None, scale: bool = True,
              P_changed: bool = True, change=None) -> QpSolution:
        """
        Solve the QP; ``warm`` is an optional DAQP-style active-set sense array.

        ``scale=False`` skips the scaling (the bounded QP (16) is solved well unscaled);
        ``P_changed=False`` tells a persistent backend that P equals the previous call's;
        ``change = (M, m)`` offers the affine change of variable x = M x' + m (the jerk
        variable, see :meth:`solve_changed`), used by the backends that prefer it.

        The problem is Jacobi-scaled first (x = D y, D = diag(P)^-1/2): small gains such as
        nu = 0.001 on w in (21) otherwise give the factorisations a condition number near
        1e14 (DAQP then needs hundreds of proximal iterations); the scaled problem has a unit
        diagonal. Feasibility is re-checked on the unscaled problem.
        """
        if change is not None and self.prefers_change:
            return self.solve_changed(P, q, lb, ub, A, lo, hi, change)
        if not scale:
            sol = self._solve_scaled(P, q, lb, ub, A, lo, hi, warm, P_changed)
            sol.residual = check_solution(sol.x, lb, ub, A, lo, hi, 0.0)
            if sol.ok and sol.residual > self.feasibility_tol:
                sol.ok, sol.status = False, 'inaccurate'
            return sol
        Dg = 1.0 / np.sqrt(np.maximum(np.diag(P), 1e-12))
        sol = self._solve_scaled(P * np.outer(Dg, Dg), q * Dg, lb / Dg, ub / Dg,
                                 None if A is None else A * Dg, lo, hi, warm)
        sol.x = sol.x * Dg
        if sol.lam is not None and len(sol.lam) >= len(q):
            sol.lam = sol.lam.copy()
            sol.lam[:len(q)] = sol.lam[:len(q)] / Dg
        sol.residual = check_solution(sol.x, lb, ub, A, lo, hi, 0.0)
        if sol.ok and sol.residual > self.feasibility_tol:
            sol.ok, sol.status = False, 'inaccurate'
        return sol

    def solve_changed(self, P, q, lb, ub, A, lo, hi, change) -> QpSolution:
        """
        Solve in the variable x' of x = M x' + m and map the solution back.

        P' = M^T P M, q' = M^T (P m + q); the bounds on x become rows M x' in
        [lb - m, ub - m] (finite ones), the rows A M x' in [lo - A m, hi - A m]. With the jerk
        U as x' the Hessian of (14) has a condition number near 270 instead of 1e8.
        """
        M, m = change
        fin = np.isfinite(lb) | np.isfinite(ub)
        rows = [M[fin]]
        low, high = [lb[fin] - m[fin]], [ub[fin] - m[fin]]
        if A is not None and A.shape[0]:
            rows.append(A @ M)
            Am = A @ m
            low.append(lo - Am)
            high.append(hi - Am)
        sol = self._solve_direct(M.T @ P @ M, M.T @ (P @ m + q), np.vstack(rows),
                                 np.concatenate(low), np.concatenate(high))
        sol.x = M @ sol.x + m
        sol.lam = None
        sol.residual = check_solution(sol.x, lb, ub, A, lo, hi, 0.0)
        if sol.ok and sol.residual > self.feasibility_tol:
            sol.ok, sol.status = False, 'inaccurate'
        return sol

    def _solve_scaled(self, P, q, lb, ub, A, lo, hi, warm=None, P_changed=True) -> QpSolution:
        raise NotImplementedError

    def _solve_direct(self, P, q, C, lo, hi) -> QpSolution:
        """Solve min 1/2 x^T P x + q^T x, lo <= C x <= hi as given (well conditioned)."""
        raise NotImplementedError

    def _finish(self, x, ok, status, iterations, elapsed, lam, lb, ub, A, lo, hi):
        # feasibility is judged by solve() on the unscaled problem
        residual = 0.0
        if x is None or not np.all(np.isfinite(x)):
            x = np.full(len(lb), np.nan) if x is None else x
            ok, status = False, status if status != 'solved' else 'non_finite'
        return QpSolution(np.asarray(x, dtype=float), ok, status, int(iterations), elapsed, lam,
                          residual)


class DaqpBackend(Backend):
    """DAQP through its persistent ``daqp.Model``: set up once per size, then ``update``."""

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

    def _solve_scaled(self, P, q, lb, ub, A, lo, hi, warm=None, P_changed=True) -> QpSolution:
        """Solve with the warm workspace when sizes are unchanged."""
        n = len(q)
        m = 0 if A is None else A.shape[0]
        A_ = A if m else np.zeros((0, n))
        bu = np.concatenate([np.minimum(ub, INF), np.minimum(hi, INF)]) if m else \
            np.minimum(ub, INF)
        bl = np.concatenate([np.maximum(lb, -INF), np.maximum(lo, -INF)]) if m else \
            np.maximum(lb, -INF)
        t0 = time.perf_counter()
        if self._model is None or self._shape != (n, m):
            self._model = self._daqp.Model()
            self._model.settings = {'primal_tol': self.feasibility_tol * 0.1,
                                    'iter_limit': self.max_iterations}
            flag = self._model.setup(np.ascontiguousarray(P), q, A_, bu, bl,
                                     None if warm is None else warm.astype(np.int32))
            self._shape = (n, m)
            if isinstance(flag, tuple):
                flag = flag[0]
            if flag < 0:
                self.reset()
                return QpSolution(np.full(n, np.nan), False, 'setup_failed', 0,
                                  time.perf_counter() - t0)
        else:
            kwargs = {}
            if warm is not None:
                kwargs['sense'] = warm.astype(np.int32)
            self._model.update(H=np.ascontiguousarray(P) if P_changed else None, f=q,
                               A=A_ if m else None, bupper=bu, blower=bl, **kwargs)
        x, _, flag, info = self._model.solve()
        elapsed = time.perf_counter() - t0
        status = self._STATUS.get(int(flag), f'daqp_{int(flag)}')
        if int(flag) < 0:
            self.reset()
        return self._finish(x, int(flag) > 0, status, info.get('iterations', 0), elapsed,
                            np.asarray(info.get('lam')), lb, ub, A, lo, hi)


class ProxsuiteBackend(Backend):
    """
    ProxQP dense, on a better-conditioned variable.

    The ZMP-variable Hessian of (14) has a condition number near 1e8 (N = 15) and ProxQP's
    proximal ALM does not reach 1e-9 on it in 10^4 iterations. When the caller offers the jerk
    as the variable (``change``, :meth:`Backend.solve_changed`), the Hessian's condition
    number is about 270 and ProxQP converges in 12-36 iterations to 4e-10 m. Without it the
    problem is whitened (P = L L^T, y = L^T x, bounds as rows L^-T y), which converges but
    was measured to stop up to centimetres from the optimum behind small residuals; its
    stationarity and complementarity are then checked. Explicit eps_abs/eps_rel/max_iter and
    ``check_duality_gap`` are set (without the gap check, points reported "solved" were seen
    to be wrong on this problem class); each solve is a cold start, ProxQP's warm start having
    returned wrong points here.
    """

    name = 'proxsuite'
    prefers_change = True     # the MPC offers the jerk variable: ProxQP converges there

    def __init__(self, tolerance: float = 1e-9, max_iterations: int = 1000):
        super().__init__(tolerance, max_iterations)
        import proxsuite
        self._px = proxsuite
        # measured: ProxQP's proximal ALM ends at about 1e-6 m on these problems (the
        # active-set backends reach 1e-12); accept up to 10 um before calling it inaccurate
        self.feasibility_tol = max(1e-5, 10 * tolerance)

    def _make(self, n, m):
        px = self._px
        qp = px.proxqp.dense.QP(n, 0, m, False)
        s = qp.settings
        s.eps_abs = self.tolerance
        s.eps_rel = 0.0
        s.max_iter = max(self.max_iterations, 1000)
        s.check_duality_gap = True
        s.eps_duality_gap_abs = self.tolerance
        s.eps_duality_gap_rel = 0.0
        s.initial_guess = px.proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS
        s.verbose = False
        return qp

    def _solve_direct(self, P, q, C, lo, hi) -> QpSolution:
        """Solve with ProxQP a well-conditioned problem (the jerk variable), not whitened."""
        n = len(q)
        t0 = time.perf_counter()
        qp = self._make(n, C.shape[0])
        qp.init(P, q, None, None, C, np.maximum(lo, -INF), np.minimum(hi, INF))
        qp.solve()
        elapsed = time.perf_counter() - t0
        r = qp.results
        solved = r.info.status == self._px.proxqp.QPSolverOutput.PROXQP_SOLVED
        status = 'solved' if solved else str(r.info.status).split('.')[-1].lower()
        return self._finish(np.array(r.x), solved, status, r.info.iter, elapsed, None,
                            np.full(n, -np.inf), np.full(n, np.inf), C, lo, hi)

    def _solve_scaled(self, P, q, lb, ub, A, lo, hi, warm=None, P_changed=True) -> QpSolution:
        """Solve in y = L^T x (see the class docstring)."""
        from scipy.linalg import solve_triangular
        n = len(q)
        t0 = time.perf_counter()
        try:
            L = np.linalg.cholesky(P)
        except np.linalg.LinAlgError:
            return QpSolution(np.full(n, np.nan), False, 'not_positive_definite', 0,
                              time.perf_counter() - t0)
        Linv_T = solve_triangular(L, np.eye(n), lower=True).T       # L^-T
        fin = np.isfinite(lb) | np.isfinite(ub)
        rows = [Linv_T[fin]]
        low = [np.maximum(lb[fin], -INF)]
        high = [np.minimum(ub[fin], INF)]
        if A is not None and A.shape[0]:
            rows.append(A @ Linv_T)
            low.append(np.maximum(lo, -INF))
            high.append(np.minimum(hi, INF))
        C = np.vstack(rows)
        qt = Linv_T.T @ q                                             # L^-1 q
        qp = self._make(n, C.shape[0])
        # residuals are absolute in y = L^T x, whose scale is ||L^-1 q||: the tolerance is
        # made relative to it (1e-9 absolute in y would be below double precision here)
        scale = max(1.0, float(np.max(np.abs(qt), initial=0.0)))
        qp.settings.eps_abs = self.tolerance * scale
        qp.settings.eps_duality_gap_abs = self.tolerance * scale * scale
        qp.init(np.eye(n), qt, None, None, C, np.concatenate(low), np.concatenate(high))
        qp.solve()
        elapsed = time.perf_counter() - t0
        r = qp.results
        solved = r.info.status == self._px.proxqp.QPSolverOutput.PROXQP_SOLVED
        status = 'solved' if solved else str(r.info.status).split('.')[-1].lower()
        y = np.asarray(r.x)
        if solved:
            # do not trust "solved": stationarity y + L^-1 q + C^T z = 0 (relative to the
            # problem's scale) and complementarity of the multipliers, checked here
            z = np.asarray(r.z)
            Cy = C @ y
            lo_c, hi_c = np.concatenate(low), np.concatenate(high)
            stat = float(np.max(np.abs(y + qt + C.T @ z), initial=0.0)) / scale
            slack = np.where(z > 0, hi_c - Cy, np.where(z < 0, Cy - lo_c, 0.0))
            comp = float(np.max(np.abs(z * slack), initial=0.0)) / (scale * scale)
            if stat > KKT_TOLERANCE or comp > KKT_TOLERANCE:
                solved, status = False, f'kkt_residual {max(stat, comp):.1e}'
        x = Linv_T @ y
        return self._finish(x, solved, status, r.info.iter, elapsed, None, lb, ub, A, lo, hi)


class QuadprogBackend(Backend):
    """quadprog (Goldfarb-Idnani dual active set), cold start; bounds become rows."""

    name = 'quadprog'

    def __init__(self, tolerance: float = 1e-9, max_iterations: int = 1000):
        super().__init__(tolerance, max_iterations)
        import quadprog
        self._qp = quadprog

    def _solve_scaled(self, P, q, lb, ub, A, lo, hi, warm=None, P_changed=True) -> QpSolution:
        """Solve with C^T x >= b built from the finite bounds and rows."""
        n = len(q)
        rows, rhs = [], []
        eye = np.eye(n)
        for M, low, high in ((eye, lb, ub), (A, lo, hi)):
            if M is None or M.shape[0] == 0:
                continue
            fl = np.isfinite(low) & (low > -INF)
            fh = np.isfinite(high) & (high < INF)
            rows += [M[fl], -M[fh]]
            rhs += [low[fl], -high[fh]]
        C = np.vstack(rows).T if rows else np.zeros((n, 0))
        b = np.concatenate(rhs) if rhs else np.zeros(0)
        t0 = time.perf_counter()
        try:
            x, _, _, iters, _, _ = self._qp.solve_qp(np.ascontiguousarray(P), -q, C, b, 0)
            ok, status, it = True, 'solved', int(iters[0])
        except ValueError as exc:
            x, ok, status, it = np.full(n, np.nan), False, 'infeasible' if 'constraints' in \
                str(exc) else 'failed', 0
        elapsed = time.perf_counter() - t0
        return self._finish(x, ok, status, it, elapsed, None, lb, ub, A, lo, hi)


BACKENDS = {'daqp': DaqpBackend, 'proxsuite': ProxsuiteBackend, 'quadprog': QuadprogBackend}


def make_backend(name: str, tolerance: float = 1e-9, max_iterations: int = 1000) -> Backend:
    """
    Create a backend by name.

    :raises ConfigError: If the name is unknown or its package is not installed.
    """
    if name not in BACKENDS:
        raise ConfigError('mpc.solver', name, f'unknown backend, expected one of {list(BACKENDS)}')
    try:
        return BACKENDS[name](tolerance, max_iterations)
    except ImportError as exc:
        raise ConfigError('mpc.solver', name, f'backend not installed: {exc}') from None
