# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The LMPC formulations: each one builds its QP from a window and decodes the solution.

* :class:`Bounded` (16): Q = R^T Z, bounds d_lo <= Q <= d_hi. R is block diagonal of the
  rectangle rotations; the Hessian R^T H R = [[Hh o cos(a_i - a_j), Hh o sin(a_i - a_j)],
  [-Hh o sin(a_i - a_j), Hh o cos(a_i - a_j)]] is updated only in the rows and columns whose
  rotation changed since the previous tick. The F-F double support at the start of the window
  (Section III-B.1) adds a few general rows on those samples (``supports.ff_polygons``).
* :class:`Jerk`: U as variable and the same constraints as general rows D (P_zs c + P_zu U)
  + d >= 0 (Herdt et al. 2010), the independent reference of ``bounded``.
* :class:`FootAdaptation` with ``norm`` ``l2`` (18), ``l1`` (20), ``linf`` (21): Z, dV (s per
  variable step) and, for linf, w; constraints D [I -T] [Z; dV] + d >= 0 (rows (9), (12)),
  safety zones (13), and dV >= 0 (20) or -w 1 <= dV <= w 1 (21).

A new formulation is one class with ``build``, ``decode`` and ``jerk_variable``, its name
added to :data:`walking_mpc.params.FORMULATIONS` (the one list of names, which configurations
are validated against) and made by :func:`make_formulation`. Symbols are listed in
:mod:`walking_mpc.qp.objective`.
"""
from __future__ import annotations

import numpy as np

from ..memo import Memo
from ..params import FORMULATIONS, WalkingConfig
from ..supports import rectangles
from ..window import SINGLE, Window
from .objective import LmpcObjective
from .qp import INF, Affine, Qp, new_version
from ..supports import ff_key
from .rows import ff_rows, RowCache, support_rows


class Formulation:
    """
    Interface of a formulation (one instance per MPC: it may keep structure across ticks).

    ``build(win, state, g, velocity_ref) -> Qp``; ``decode(qp, x) -> (Z (N, 2), {step: dF})``;
    ``jerk_variable(qp, state) -> Affine | None`` (x as an affine map of the jerk U, offered
    to the backends that converge better there).
    """

    name = 'base'
    adapts_feet = False          # the window's unlanded steps may be variable
    exact_penalty = False        # the Section V-E bounds on xi are computed (l1, linf)

    def __init__(self, objective: LmpcObjective, config: WalkingConfig,
                 cache: RowCache | None = None):
        self.objective = objective
        self.config = config
        self.N = objective.N
        # the rows that repeat from tick to tick, shared with the MPC's other formulation;
        # ``cache.enabled`` also switches the formulation's own caches (the cache-free build)
        self.cache = cache if cache is not None else RowCache()

    def build(self, win: Window, state: np.ndarray, g: np.ndarray,
              velocity_ref: np.ndarray | None = None) -> Qp:
        raise NotImplementedError

    def decode(self, qp: Qp, x: np.ndarray) -> tuple[np.ndarray, dict]:
        raise NotImplementedError

    def jerk_variable(self, qp: Qp, state: np.ndarray) -> Affine | None:
        return None

    def _z_of_jerk(self, n: int, state: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M, m of x = M [U; e] + m with Z = P_zs c + P_zu U (4) and e the other variables."""
        pv = self.objective.pv
        N = self.N
        z0 = pv.P_zs @ state                       # (N, 2)
        M = np.zeros((n, n))
        m = np.zeros(n)
        M[2 * N:, 2 * N:] = np.eye(n - 2 * N)
        return M, m, z0


class Bounded(Formulation):
    """The simply bounded formulation (16), fixed feet (see the module docstring)."""

    name = 'bounded'

    def __init__(self, objective: LmpcObjective, config: WalkingConfig,
                 cache: RowCache | None = None):
        super().__init__(objective, config, cache)
        N = self.N
        # R^T H R of the rotations self._yaw, updated in place where a rotation changed: the
        # entries (i, j) depend on H and the yaws of samples i and j only
        self._yaw = None                       # rotations of the current PQQ
        self._PQQ = np.zeros((2 * N, 2 * N))   # R^T H R, updated in place
        self._version = new_version()
        d, ds = rectangles(config)             # d_z, d_z^s as (front, left, back, right)
        self._d, self._ds = np.array(d.as_tuple()), np.array(ds.as_tuple())
        self._rot = None                       # (cos, sin, rows of R_j^T) of self._yaw
        # box half-widths of (16) per sample. Key: the phase kinds (bytes); d_z and d_z^s
        # are fixed at construction. 256 entries.
        self._boxes = Memo(self._box_of, 256, self.cache.enabled)
        # keep the F-F rows of a double support's first tick while it lasts (the samples
        # that left it get no bound), for a backend that keeps its factorisation (DAQP)
        self.steady_rows = False
        self._ff = None                        # (key, samples, A, lo, hi, A version)

    def _hessian(self, yaw: np.ndarray) -> np.ndarray:
        """R^T H R for rotations ``yaw`` (N,), updated only where ``yaw`` changed."""
        if not self.cache.enabled:
            self._yaw = None                   # the cache-free build: every entry again
        if self._yaw is not None and not (yaw != self._yaw).any():
            return self._PQQ                   # the usual tick: no rotation changed
        N = self.N
        P = self._PQQ
        Hh = self.objective.Hh
        changed = np.arange(N) if self._yaw is None else np.flatnonzero(yaw != self._yaw)
        self._version = new_version()
        cos, sin = np.cos(yaw), np.sin(yaw)
        for arr in (cos, sin):
            arr.flags.writeable = False
        # rows of R_j^T for x then y: [cos, sin] and [-sin, cos]
        self._rot = (cos, sin, np.concatenate([cos, sin, -sin, cos]).reshape(2, 2, N))
        if len(changed) == N:
            diff = yaw[:, None] - yaw[None, :]
            C, Sd = Hh * np.cos(diff), Hh * np.sin(diff)
            P[:N, :N] = C
            P[N:, N:] = C
            P[:N, N:] = Sd
            P[N:, :N] = -Sd
        elif len(changed):
            diff = yaw[changed, None] - yaw[None, :]          # rows J, all columns
            C, Sd = Hh[changed] * np.cos(diff), Hh[changed] * np.sin(diff)
            P[changed, :N] = C
            P[N + changed, N:] = C
            P[changed, N:] = Sd
            P[N + changed, :N] = -Sd
            P[:N, changed] = C.T          # symmetric columns
            P[N:, N + changed] = C.T
            P[N:, changed] = Sd.T
            P[:N, N + changed] = -Sd.T
        self._yaw = yaw.copy()
        return P

    def build(self, win, state, g, velocity_ref=None) -> Qp:
        """
        Build (16): Q = R^T Z, d_lo <= Q <= d_hi.

        Samples of the F-F double support at the start of the window keep R_j = I (Q_j = z_j)
        and get the few general rows of the F-F polygons; every other sample is a box. P is
        the internal buffer (valid until the next build); ``P_version`` tells a persistent
        solver whether it changed.
        """
        N = self.N
        has_ff = win.ff.any()
        yaw = np.where(win.ff, 0.0, win.yaw) if has_ff else win.yaw
        PQQ = self._hessian(yaw)
        cos, sin, rot = self._rot
        # R^T g and the box centres R_j^T centre_j of (16), x rows then y rows
        qQ = (rot[:, 0] * g[:N] + rot[:, 1] * g[N:]).ravel()
        qc = (rot[:, 0] * win.centres[:, 0] + rot[:, 1] * win.centres[:, 1]).ravel()
        # box of each sample: R_j^T centre_j + [-back, -right] .. [front, left], eq. (16);
        # d_z in single support, d_z^s in double support; F-F samples are free (rows below)
        low, high = self._box(win.kind)
        lb = qc - low
        ub = qc + high
        A = lo = hi = None
        if has_ff:
            ffi = np.flatnonzero(win.ff)
            lb[ffi] = lb[N + ffi] = -INF
            ub[ffi] = ub[N + ffi] = INF
            if self.steady_rows and self.cache.enabled:
                A, lo, hi, A_version = self._steady_ff_rows(win, ffi)
                return Qp(PQQ, qQ, lb, ub, A, lo, hi, P_version=self._version, scale=False,
                          data=(cos, sin), A_version=A_version)
            A, lo, hi = ff_rows(win, self.config, ffi, self.cache)
        return Qp(PQQ, qQ, lb, ub, A, lo, hi, P_version=self._version, scale=False,
                  data=(cos, sin))

    def _steady_ff_rows(self, win: Window, ffi: np.ndarray) -> tuple:
        """
        F-F rows with the matrix of the double support's first tick: (A, lo, hi, A version).

        The F-F samples are a prefix of the window that shrinks by one sample a tick, their
        polygons fixed: the rows of the samples that left the F-F set stay in A with no bound
        (inactive), so A and its version stay the same through the double support.
        """
        key = ff_key(win, int(ffi[0]), self.config)
        samples = tuple(ffi.tolist())
        f = len(samples)
        kept = self._ff
        if kept is None or kept[0] != key or kept[1][:f] != samples:
            A, lo, hi = ff_rows(win, self.config, ffi, self.cache)
            kept = self._ff = (key, samples, A, lo, hi, new_version())
        _, first, A, lo, hi, version = kept
        if f < len(first):
            hi = hi.copy()
            hi[f * (len(hi) // len(first)):] = INF       # rows of samples no longer F-F
        return A, lo, hi, version

    def _box(self, kind: np.ndarray) -> tuple:
        """(back, right) and (front, left) half-widths of (16) per sample, x rows then y rows."""
        return self._boxes(kind.tobytes())

    def _box_of(self, kind_bytes: bytes) -> tuple:
        kind = np.frombuffer(kind_bytes, dtype=np.int8)
        bounds = np.where((kind == SINGLE)[:, None], self._d, self._ds)      # (N, 4)
        box = (bounds[:, 2:].T.ravel(), bounds[:, :2].T.ravel())
        for arr in box:
            arr.flags.writeable = False
        return box

    def decode(self, qp, x):
        """Z = R Q; no foot moves."""
        N = self.N
        cos, sin = qp.data
        Qx, Qy = x[:N], x[N:2 * N]
        Z = np.empty((N, 2))
        Z[:, 0] = cos * Qx - sin * Qy
        Z[:, 1] = sin * Qx + cos * Qy
        return Z, {}

    def jerk_variable(self, qp, state):
        """Q = R^T (P_zs c + P_zu U): M = R^T blkdiag(P_zu, P_zu), m = R^T P_zs c."""
        P_zu = self.objective.pv.P_zu
        N = self.N
        cos, sin = qp.data
        M, m, z0 = self._z_of_jerk(qp.n, state)
        M[:N, :N] = cos[:, None] * P_zu
        M[:N, N:2 * N] = sin[:, None] * P_zu
        M[N:2 * N, :N] = -sin[:, None] * P_zu
        M[N:2 * N, N:2 * N] = cos[:, None] * P_zu
        m[:N] = cos * z0[:, 0] + sin * z0[:, 1]
        m[N:2 * N] = -sin * z0[:, 0] + cos * z0[:, 1]
        return Affine(M, m)


class Jerk(Formulation):
    """The classical jerk-variable formulation (Herdt et al. 2010), fixed feet."""

    name = 'jerk'

    def build(self, win, state, g, velocity_ref=None) -> Qp:
        """
        Build: U as variable, rows D (P_zs c + P_zu U) + d >= 0.

        Objective gamma/2 ||U||^2 + alpha/2 ||C' - C'_ref||^2 + beta/2 ||Z - Z^ref||^2.
        """
        ob = self.objective
        pv = ob.pv
        N = self.N
        rows = support_rows(win, self.config, None, cache=self.cache)
        n = 2 * N
        P = np.zeros((n, n))
        P[:N, :N] = ob.Hu
        P[N:, N:] = ob.Hu
        q = np.zeros(n)
        vref = np.zeros((N, 2)) if velocity_ref is None else velocity_ref
        zmp_ref = win.zmp_ref
        offset = np.empty(2 * N)
        for ax in range(2):
            x = state[:, ax]
            z0 = pv.P_zs @ x
            offset[ax * N:(ax + 1) * N] = z0
            q[ax * N:(ax + 1) * N] = ob.alpha * pv.P_vu.T @ (pv.P_vs @ x - vref[:, ax]) + \
                ob.beta * pv.P_zu.T @ (z0 - zmp_ref[:, ax])
        Az = rows.A_z
        A = np.empty((Az.shape[0], n))
        A[:, :N] = Az[:, :N] @ pv.P_zu                  # D P_zu: dense rows
        A[:, N:] = Az[:, N:] @ pv.P_zu
        shift = Az @ offset
        return Qp(P, q, np.full(n, -INF), np.full(n, INF), A, rows.lo - shift,
                  rows.hi - shift, data=offset)

    def decode(self, qp, x):
        """Z = P_zs c + P_zu U (4)."""
        N = self.N
        P_zu = self.objective.pv.P_zu
        Z = qp.data + np.concatenate([P_zu @ x[:N], P_zu @ x[N:2 * N]])
        return np.stack([Z[:N], Z[N:]], axis=1), {}


class FootAdaptation(Formulation):
    """Foot repositioning (18), (20) or (21) by ``norm`` (see the module docstring)."""

    adapts_feet = True
    NORMS = ('l2', 'l1', 'linf')

    def __init__(self, objective: LmpcObjective, config: WalkingConfig, norm: str,
                 cache: RowCache | None = None):
        super().__init__(objective, config, cache)
        if norm not in self.NORMS:
            raise ValueError(f'norm {norm!r} is not one of {self.NORMS}')
        self.name = self.norm = norm
        self.exact_penalty = norm in ('l1', 'linf')
        self.S = config.penalty.directions(norm)        # (2, s) of (8)
        # P, q, lb, ub, n_w and P's version of [Z, dV, w]. Key: the number of dV entries;
        # H and the penalty weights are fixed at construction (a config change makes a new
        # formulation). At most one entry per number of variable steps in a window.
        self._objectives = Memo(self._objective_of, 16, self.cache.enabled)

    def _objective(self, n_dv: int) -> tuple:
        """P, the constant part of q, lb of [Z, dV, w] for n_dv dV entries."""
        return self._objectives(n_dv)

    def _objective_of(self, n_dv: int) -> tuple:
        pen = self.config.penalty
        N = self.N
        Hh = self.objective.Hh
        n_w = 1 if self.norm == 'linf' and n_dv else 0
        n = 2 * N + n_dv + n_w
        P = np.zeros((n, n))
        P[:N, :N] = Hh
        P[N:2 * N, N:2 * N] = Hh
        q = np.zeros(n)
        lb = np.full(n, -INF)
        iv = np.arange(2 * N, 2 * N + n_dv)
        if self.norm == 'l2':
            P[iv, iv] = pen.l2_mu                          # (18): mu/2 ||dF||^2
        elif self.norm == 'l1':
            P[iv, iv] = pen.l1_mu                          # (20): mu/2 ||dV||^2 + xi 1^T dV
            q[iv] = pen.l1_xi
            lb[iv] = 0.0                                   # (20): dV >= 0
        else:
            P[iv, iv] = pen.linf_mu                        # (21): + nu/2 w^2 + xi w
            if n_w:
                P[-1, -1] = pen.linf_nu
                q[-1] = pen.linf_xi
                lb[-1] = 0.0
        for arr in (P, q, lb):
            arr.flags.writeable = False
        return P, q, lb, np.full(n, INF), n_w, new_version()

    def build(self, win, state, g, velocity_ref=None) -> Qp:
        """Variables [Z (2N), dV (s m_v), w (linf only)]; P is shared between ticks."""
        N = self.N
        n_dv = len(win.variable) * self.S.shape[1]
        P, q0, lb, ub, n_w, version = self._objective(n_dv)
        # rows (9), (12), F-F, (13) written straight into A, then (21)'s 2 n_dv rows on w
        rows = support_rows(win, self.config, self.S, 2 * n_dv * n_w, n_w, self.cache)
        q = q0.copy()
        q[:2 * N] = g
        A, lo, hi = rows.A, rows.lo, rows.hi
        if n_w:   # (21): -w 1 <= dV <= w 1 as dV - w <= 0 and dV + w >= 0
            m = len(rows.is_ff)
            iv = np.arange(2 * N, 2 * N + n_dv)
            A[m + np.arange(n_dv), iv] = 1.0
            A[m + np.arange(n_dv), -1] = -1.0
            A[m + n_dv + np.arange(n_dv), iv] = 1.0
            A[m + n_dv + np.arange(n_dv), -1] = 1.0
            lo[m:m + n_dv] = -INF
            hi[m:m + n_dv] = 0.0
            lo[m + n_dv:] = 0.0
            hi[m + n_dv:] = INF
        return Qp(P, q, lb, ub, A, lo, hi, P_version=version, data=(rows.dv_steps, rows.s))

    def decode(self, qp, x):
        """Z = x[:2N]; dF_i = S dV_i (8)."""
        N = self.N
        dv_steps, s = qp.data
        base = 2 * N
        dF = {st: self.S @ x[base + s * i: base + s * (i + 1)] for i, st in enumerate(dv_steps)}
        return np.stack([x[:N], x[N:2 * N]], axis=1), dF

    def jerk_variable(self, qp, state):
        """Z = P_zs c + P_zu U (4): M = blkdiag(P_zu, P_zu, I), m = [P_zs c; 0]."""
        P_zu = self.objective.pv.P_zu
        N = self.N
        M, m, z0 = self._z_of_jerk(qp.n, state)
        M[:N, :N] = P_zu
        M[N:2 * N, N:2 * N] = P_zu
        m[:N], m[N:2 * N] = z0[:, 0], z0[:, 1]
        return Affine(M, m)


def make_formulation(name: str, objective: LmpcObjective, config: WalkingConfig,
                     cache: RowCache | None = None) -> Formulation:
    """
    Create the formulation ``name`` on the MPC's ``cache``.

    :param name: One of :data:`walking_mpc.params.FORMULATIONS`, the one list of the names
        (each class carries its own: ``Bounded.name``, ``Jerk.name``, ``FootAdaptation.NORMS``).
    :raises ValueError: For another name.
    """
    if name in FootAdaptation.NORMS:
        return FootAdaptation(objective, config, name, cache)
    for cls in (Bounded, Jerk):
        if name == cls.name:
            return cls(objective, config, cache)
    raise ValueError(f'formulation {name!r} is not one of {FORMULATIONS}')


__all__ = ['Formulation', 'Bounded', 'Jerk', 'FootAdaptation', 'make_formulation']
