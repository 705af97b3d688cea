"""
The condensed LMPC quadratic programs of the paper, built from a preview window.

Decision variable Z (2N: all x then all y, the paper's footnote-1 ordering) and objective (14):

    1/2 Z^T H Z + Z^T g,
    H   = gamma P_zu^-T P_zu^-1 + alpha P_zu^-T P_vu^T P_vu P_zu^-1 + beta I
    g   = P_c c_k - beta Z^ref  [ - alpha P_zu^-T P_vu^T C'_ref  in velocity mode ]
    P_c = alpha P_zu^-T P_vu^T (P_vs - P_vu P_zu^-1 P_zs) - gamma P_zu^-T P_zu^-1 P_zs

per axis (H is block diagonal with one N x N block ``Hh``).

Formulations
------------
* ``bounded`` (16): Q = R^T Z, bounds d_lo <= Q <= d_hi. R is block diagonal of the rectangle
  rotations; the Hessian R^T H R = [[Hh o cos(a_i - a_j), Hh o sin(a_i - a_j)],
  [-Hh o sin(a_i - a_j), Hh o cos(a_i - a_j)]] is updated only in the rows and columns whose
  rotation changed since the previous tick. The F-F double support at the start of the window
  (Section III-B.1) adds a few general rows on those samples (see ``ff_polygon``).
* ``jerk``: U as variable and the same constraints as general rows D (P_zs c + P_zu U) + d >= 0
  (Herdt et al. 2010), the independent reference of ``bounded``.
* ``l2`` (18), ``l1`` (20), ``linf`` (21): Z, dV (s per variable step) and, for
  linf, w; constraints D [I -T] [Z; dV] + d >= 0 (rows (9), (12)), safety zones (13), and
  dV >= 0 (20) or -w 1 <= dV <= w 1 (21).

Rows are written two-sided: r^T (z_j - centre_j) in [-d_back, d_front] for the foot-frame x
axis r = R_j e_x and [-d_right, d_left] for r = R_j e_y, i.e. D_z with d_z of Fig. 1.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..footsteps import safety_zone_box
from ..lipm import build_preview
from ..params import WalkingConfig
from ..window import SINGLE, Window

INF = np.inf


@dataclass
class QpData:
    """One QP instance plus what is needed to decode its solution."""

    formulation: str
    P: np.ndarray
    q: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    A: np.ndarray | None
    lo: np.ndarray | None
    hi: np.ndarray | None
    dv_steps: list = field(default_factory=list)   # variable step indices (dV blocks)
    s: int = 0                                       # directions per step
    offset: np.ndarray | None = None                 # jerk: Z = offset + P_zu U; bounded: cos, sin
    version: int = -1                                # bounded: changes whenever P changes


def _rot(yaw):
    return np.cos(yaw), np.sin(yaw)


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (Andrew's monotone chain) of (k, 2) points."""
    pts = sorted(map(tuple, np.round(points, 12)))
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-15:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-15:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def rectangle_corners(centre: np.ndarray, yaw: float, bounds) -> np.ndarray:
    """(4, 2) corners (ccw) of the rectangle (front, left, back, right) around ``centre``."""
    front, left, back, right = bounds
    c, s = _rot(yaw)
    R = np.array([[c, -s], [s, c]])
    local = np.array([[front, left], [-back, left], [-back, -right], [front, -right]])
    return centre + local @ R.T


def hull_halfplanes(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Facets n_f^T z <= b_f of a ccw convex polygon: normals (k, 2) and offsets (k,)."""
    nxt = np.roll(vertices, -1, axis=0)
    edge = nxt - vertices
    normals = np.stack([edge[:, 1], -edge[:, 0]], axis=1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return normals, np.einsum('ij,ij->i', normals, vertices)


class LmpcProblem:
    """
    Matrices of (14) computed once per (T, N, c_z, g, gains) and the QP builders.

    Reuse one instance across ticks: the bounded builder keeps its Hessian and updates it in
    place where rotations change.
    """

    def __init__(self, config: WalkingConfig):
        self.config = config
        m, lp = config.mpc, config.lipm
        self.N = N = m.horizon_steps
        self.pv = build_preview(m.sampling_period, N, lp.com_height, lp.gravity)
        self.set_gains(m.alpha, m.beta, m.gamma)
        self._bounded_yaw = None
        self._bounded_PQQ = np.zeros((2 * N, 2 * N))
        self._ff_cache = {}
        self._bounded_version = 0
        self._margin_key = None
        self._margin_cache = None

    # ------------------------------------------------------------------ objective (14)
    def set_gains(self, alpha: float, beta: float, gamma: float) -> None:
        """(Re)compute H, P_c of (14) and the jerk-form Hessian for new gains."""
        pv = self.pv
        N = self.N
        Pinv = pv.P_zu_inv
        PvuPinv = pv.P_vu @ Pinv
        self.alpha, self.beta, self.gamma = alpha, beta, gamma
        # (14): H = gamma Pzu^-T Pzu^-1 + alpha Pzu^-T Pvu^T Pvu Pzu^-1 + beta I
        self.Hh = gamma * Pinv.T @ Pinv + alpha * PvuPinv.T @ PvuPinv + beta * np.eye(N)
        # (14): P_c = alpha Pzu^-T Pvu^T (Pvs - Pvu Pzu^-1 Pzs) - gamma Pzu^-T Pzu^-1 Pzs
        self.Pc = alpha * PvuPinv.T @ (pv.P_vs - PvuPinv @ pv.P_zs) - gamma * Pinv.T @ Pinv @ \
            pv.P_zs
        self.Pvref = -alpha * PvuPinv.T           # velocity-mode term of g
        # jerk form: gamma I + alpha Pvu^T Pvu + beta Pzu^T Pzu
        self.Hu = gamma * np.eye(N) + alpha * pv.P_vu.T @ pv.P_vu + beta * pv.P_zu.T @ pv.P_zu
        self._bounded_yaw = None

    def gradient(self, state: np.ndarray, zmp_ref: np.ndarray,
                 velocity_ref: np.ndarray | None = None) -> np.ndarray:
        """Compute g of (14) (2N,) for the state (3, 2), Z^ref (N, 2) and C'_ref (N, 2) or None."""
        gx = self.Pc @ state[:, 0] - self.beta * zmp_ref[:, 0]
        gy = self.Pc @ state[:, 1] - self.beta * zmp_ref[:, 1]
        if velocity_ref is not None:
            gx = gx + self.Pvref @ velocity_ref[:, 0]
            gy = gy + self.Pvref @ velocity_ref[:, 1]
        return np.concatenate([gx, gy])

    def hessian_z(self) -> np.ndarray:
        """Full (2N, 2N) H of (14)."""
        N = self.N
        H = np.zeros((2 * N, 2 * N))
        H[:N, :N] = self.Hh
        H[N:, N:] = self.Hh
        return H

    def objective_value(self, Z: np.ndarray, g: np.ndarray) -> float:
        """1/2 Z^T H Z + g^T Z for Z (2N,)."""
        N = self.N
        return float(0.5 * (Z[:N] @ self.Hh @ Z[:N] + Z[N:] @ self.Hh @ Z[N:]) + g @ Z)

    # ------------------------------------------------------------------ helpers
    def _margins(self):
        """d_z and d_z^s = d_z - margin as arrays (cached per configuration values)."""
        key = (self.config.mpc.zmp_bounds, self.config.mpc.ds_margin)
        if key != self._margin_key:
            d = np.array(key[0], dtype=float)
            self._margin_cache = (d, np.maximum(d - key[1], 0.0))
            self._margin_key = key
        return self._margin_cache

    # ------------------------------------------------------------------ general rows
    def ff_polygon(self, win: Window, j: int) -> list[np.ndarray]:
        """Return :meth:`_ff_polygon`, cached (the F-F feet are fixed: same polygons each tick)."""
        a, b = int(win.step_a[j]), int(win.step_b[j])
        key = (a, b, win.nominal[a].tobytes(), win.nominal[b].tobytes(),
               win.step_yaw[a], win.step_yaw[b])
        cache = self._ff_cache
        if key not in cache:
            if len(cache) > 64:
                cache.clear()
            cache[key] = [hull_halfplanes(p) for p in self._ff_polygon(win, j)]
        return cache[key]

    def _ff_polygon(self, win: Window, j: int) -> list[np.ndarray]:
        """
        Polygons (ccw vertices) whose intersection bounds z_j in the F-F double support.

        * ``theta`` (Section III-B.1, first alternative): the rectangle (11) of foot a with the
          margin d_z^s at p(theta), 0 <= theta <= theta_max. Its union over theta is the
          Minkowski sum of the rectangle and the segment [0, theta_max] (F_b - F_a), i.e. the
          hull of the rectangles at theta = 0 and theta = theta_max: theta is eliminated
          exactly, so the QP keeps one strictly convex variable set (the Hessian of (14)).
        * ``two_theta`` (second alternative): rectangle a moved by theta_1 in [0, 1] towards
          F_b intersected with rectangle b moved by theta_2 in [0, 1] towards F_a, full d_z.
        * ``hull``: the exact convex hull of both feet's rectangles.
        """
        d, ds = self._margins()
        a, b = int(win.step_a[j]), int(win.step_b[j])
        Fa, Fb = win.nominal[a], win.nominal[b]
        ya, yb = float(win.step_yaw[a]), float(win.step_yaw[b])
        delta = Fb - Fa
        mode = self.config.mpc.ff_mode
        if mode == 'theta':
            tm = self.config.mpc.theta_max
            return [convex_hull(np.vstack([rectangle_corners(Fa, ya, ds),
                                           rectangle_corners(Fa + tm * delta, ya, ds)]))]
        if mode == 'two_theta':
            return [convex_hull(np.vstack([rectangle_corners(Fa, ya, d),
                                           rectangle_corners(Fb, ya, d)])),
                    convex_hull(np.vstack([rectangle_corners(Fb, yb, d),
                                           rectangle_corners(Fa, yb, d)]))]
        return [convex_hull(np.vstack([rectangle_corners(Fa, ya, d),
                                       rectangle_corners(Fb, yb, d)]))]

    def zmp_rows(self, win: Window, S: np.ndarray | None, ff_only: bool = False):
        """
        Build the constraint rows on Z and dV from the window.

        (9) in single support, (12) in double support (F-V and V-V through T of (17)), the F-F
        polygons, and the safety zones (13).

        :param ff_only: only the F-F rows (what the bounded formulation needs).
        :return: dict with Az (m, 2N), Ae (m, s m_v), lo, hi, dv_steps, s, ff_rows (bool, m).
        """
        N = self.N
        d, ds = self._margins()
        dv_steps = list(win.variable) if S is not None else []
        s = S.shape[1] if S is not None else 0
        dv_col = {st: i for i, st in enumerate(dv_steps)}
        n_extra = s * len(dv_steps)
        # rectangle rows (9), (12) of the samples that are not F-F, two per sample:
        # r^T (z_j - centre_j - sum_i T_ji S dV_i) in [-back, front] (r = R_j e_x) and
        # [-right, left] (r = R_j e_y)
        rect = np.zeros(0, dtype=np.int64) if ff_only else np.flatnonzero(~win.ff)
        nr = len(rect)
        ar = np.arange(nr)
        c, sn = np.cos(win.yaw[rect]), np.sin(win.yaw[rect])
        bnd = np.where((win.kind[rect] == SINGLE)[:, None], d, ds)
        Az_r = np.zeros((2 * nr, 2 * N))
        Az_r[ar, rect] = c
        Az_r[ar, N + rect] = sn
        Az_r[nr + ar, rect] = -sn
        Az_r[nr + ar, N + rect] = c
        cen = win.centres[rect]
        offx = c * cen[:, 0] + sn * cen[:, 1]
        offy = -sn * cen[:, 0] + c * cen[:, 1]
        lo_r = np.concatenate([offx - bnd[:, 2], offy - bnd[:, 3]])
        hi_r = np.concatenate([offx + bnd[:, 0], offy + bnd[:, 1]])
        Ae_r = np.zeros((2 * nr, n_extra))
        if dv_steps:
            axS_x = c[:, None] * S[0] + sn[:, None] * S[1]       # r_x^T S per sample
            axS_y = -sn[:, None] * S[0] + c[:, None] * S[1]
            sa, sb = win.step_a[rect], win.step_b[rect]
            wa, wb = win.weight_a[rect], win.weight_b[rect]
            for i, v in enumerate(dv_steps):                  # T_{k,i} of (17)
                w = np.where(sa == v, wa, 0.0) + np.where((sb == v) & (sa != sb), wb, 0.0)
                Ae_r[:nr, s * i:s * (i + 1)] = -w[:, None] * axS_x
                Ae_r[nr:, s * i:s * (i + 1)] = -w[:, None] * axS_y
        rows_z, rows_e, lo, hi = [Az_r], [Ae_r], [lo_r], [hi_r]
        ff_rows = [np.zeros(2 * nr, dtype=bool)]

        def add(jz, cz, ce, low, high, is_ff=False):
            rz = np.zeros((1, 2 * N))
            if jz is not None:
                rz[0, jz] = cz[0]
                rz[0, N + jz] = cz[1]
            rows_z.append(rz)
            rows_e.append(ce.reshape(1, -1))
            lo.append(np.array([low]))
            hi.append(np.array([high]))
            ff_rows.append(np.array([is_ff]))

        for j in np.flatnonzero(win.ff):       # F-F polygons (Section III-B.1)
            for normals, offs in self.ff_polygon(win, j):
                k = len(offs)                  # n_f^T z_j <= b_f, one row per facet
                rz = np.zeros((k, 2 * N))
                rz[:, j] = normals[:, 0]
                rz[:, N + j] = normals[:, 1]
                rows_z.append(rz)
                rows_e.append(np.zeros((k, n_extra)))
                lo.append(np.full(k, -INF))
                hi.append(offs)
                ff_rows.append(np.ones(k, dtype=bool))
        # safety zones (13) for each variable step relative to its predecessor
        if dv_steps:
            gait = self.config.gait
            for st in dv_steps:
                prev = st - 1
                if prev not in win.nominal:
                    continue
                flo, fhi = safety_zone_box(gait, win.step_side[prev])
                c, sn = _rot(float(win.step_yaw[prev]))
                axes = (np.array([c, sn]), np.array([-sn, c]))
                rel = win.nominal[st] - win.nominal[prev]
                for k_, ax in enumerate(axes):
                    ce = np.zeros(n_extra)
                    col = s * dv_col[st]
                    ce[col:col + s] = ax @ S
                    if prev in dv_col:
                        colp = s * dv_col[prev]
                        ce[colp:colp + s] = -(ax @ S)
                    add(None, None, ce, flo[k_] - ax @ rel, fhi[k_] - ax @ rel)
        return {
            'Az': np.vstack(rows_z), 'Ae': np.vstack(rows_e), 'lo': np.concatenate(lo),
            'hi': np.concatenate(hi), 'dv_steps': dv_steps, 's': s,
            'ff_rows': np.concatenate(ff_rows)}

    # ------------------------------------------------------------------ general formulations
    def build_general(self, win: Window, g: np.ndarray, formulation: str,
                      S: np.ndarray | None) -> QpData:
        """
        Formulations (18), (20), (21) with Z as variable (fixed feet when S is None).

        Variables [Z (2N), dV (s m_v), w (linf only)].
        """
        pen = self.config.penalty
        rs = self.zmp_rows(win, S)
        N = self.N
        s, dv_steps = rs['s'], rs['dv_steps']
        n_dv = s * len(dv_steps)
        n_w = 1 if formulation == 'linf' and n_dv else 0
        n = 2 * N + n_dv + n_w
        P = np.zeros((n, n))
        P[:N, :N] = self.Hh
        P[N:2 * N, N:2 * N] = self.Hh
        q = np.zeros(n)
        q[:2 * N] = g
        lb = np.full(n, -INF)
        ub = np.full(n, INF)
        iv = np.arange(2 * N, 2 * N + n_dv)
        if formulation == 'l2':
            P[iv, iv] = pen.l2_mu                          # (18): mu/2 ||dF||^2
        elif formulation == 'l1':
            P[iv, iv] = pen.l1_mu                          # (20): mu/2 ||dV||^2 + xi 1^T dV
            q[iv] = pen.l1_xi
            lb[iv] = 0.0                                   # (20): dV >= 0
        elif formulation == 'linf':
            P[iv, iv] = pen.linf_mu                        # (21): + nu/2 w^2 + xi w
            if n_w:
                P[-1, -1] = pen.linf_nu
                q[-1] = pen.linf_xi
                lb[-1] = 0.0
        A = np.zeros((len(rs['lo']), n))
        A[:, :2 * N] = rs['Az']
        A[:, 2 * N:2 * N + n_dv] = rs['Ae']
        lo, hi = rs['lo'], rs['hi']
        if n_w:   # (21): -w 1 <= dV <= w 1 as dV - w <= 0 and dV + w >= 0
            extra = np.zeros((2 * n_dv, n))
            extra[np.arange(n_dv), iv] = 1.0
            extra[np.arange(n_dv), -1] = -1.0
            extra[n_dv + np.arange(n_dv), iv] = 1.0
            extra[n_dv + np.arange(n_dv), -1] = 1.0
            A = np.vstack([A, extra])
            lo = np.concatenate([lo, np.full(n_dv, -INF), np.zeros(n_dv)])
            hi = np.concatenate([hi, np.zeros(n_dv), np.full(n_dv, INF)])
        return QpData(formulation, P, q, lb, ub, A, lo, hi, dv_steps, s)

    # ------------------------------------------------------------------ jerk formulation
    def build_jerk(self, win: Window, state: np.ndarray, zmp_ref: np.ndarray,
                   velocity_ref: np.ndarray | None = None) -> QpData:
        """
        Build the classical formulation: U as variable, rows D (P_zs c + P_zu U) + d >= 0.

        Objective gamma/2 ||U||^2 + alpha/2 ||C' - C'_ref||^2 + beta/2 ||Z - Z^ref||^2.
        """
        pv = self.pv
        N = self.N
        rs = self.zmp_rows(win, None)
        n = 2 * N
        P = np.zeros((n, n))
        P[:N, :N] = self.Hu
        P[N:, N:] = self.Hu
        q = np.zeros(n)
        vref = np.zeros((N, 2)) if velocity_ref is None else velocity_ref
        offset = np.empty(2 * N)
        for ax in range(2):
            x = state[:, ax]
            z0 = pv.P_zs @ x
            offset[ax * N:(ax + 1) * N] = z0
            q[ax * N:(ax + 1) * N] = self.alpha * pv.P_vu.T @ (pv.P_vs @ x - vref[:, ax]) + \
                self.beta * pv.P_zu.T @ (z0 - zmp_ref[:, ax])
        Az = rs['Az']
        A = np.empty((Az.shape[0], n))
        A[:, :N] = Az[:, :N] @ pv.P_zu                  # D P_zu: dense rows
        A[:, N:] = Az[:, N:] @ pv.P_zu
        shift = Az @ offset
        return QpData('jerk', P, q, np.full(n, -INF), np.full(n, INF), A, rs['lo'] - shift,
                      rs['hi'] - shift, offset=offset)

    # ------------------------------------------------------------------ bounded (16)
    def _bounded_hessian_qq(self, yaw: np.ndarray) -> np.ndarray:
        """R^T H R for rotations ``yaw`` (N,), updated only where ``yaw`` changed."""
        N = self.N
        P = self._bounded_PQQ
        Hh = self.Hh
        if self._bounded_yaw is None:
            changed = np.arange(N)
        else:
            changed = np.flatnonzero(yaw != self._bounded_yaw)
        if len(changed):
            self._bounded_version += 1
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
        self._bounded_yaw = yaw.copy()
        return P

    def build_bounded(self, win: Window, g: np.ndarray) -> QpData:
        """
        Build the simply bounded formulation (16): Q = R^T Z, d_lo <= Q <= d_hi.

        Samples of the F-F double support at the start of the window keep R_j = I (Q_j = z_j)
        and get the few general rows of :meth:`ff_polygon`; every other sample is a box.
        """
        N = self.N
        d, ds = self._margins()
        yaw = np.where(win.ff, 0.0, win.yaw.astype(float))
        PQQ = self._bounded_hessian_qq(yaw)
        c, sn = np.cos(yaw), np.sin(yaw)
        gx, gy = g[:N], g[N:]
        qQ = np.concatenate([c * gx + sn * gy, -sn * gx + c * gy])     # R^T g
        # box of each sample: R_j^T centre_j + [-back, -right] .. [front, left], eq. (16);
        # d_z in single support, d_z^s in double support; F-F samples are free (rows below)
        bnd = np.where((win.kind == SINGLE)[:, None], d, ds)          # (N, 4)
        cx, cy = win.centres[:, 0], win.centres[:, 1]
        qc0 = c * cx + sn * cy
        qc1 = -sn * cx + c * cy
        lb = np.concatenate([qc0 - bnd[:, 2], qc1 - bnd[:, 3]])
        ub = np.concatenate([qc0 + bnd[:, 0], qc1 + bnd[:, 1]])
        A = lo = hi = None
        if win.ff.any():
            ffi = np.flatnonzero(win.ff)
            lb[ffi] = lb[N + ffi] = -INF
            ub[ffi] = ub[N + ffi] = INF
            rs = self.zmp_rows(win, None, ff_only=True)
            A, lo, hi = rs['Az'], rs['lo'], rs['hi']
        # P is the internal buffer (valid until the next build); ``version`` tells a
        # persistent solver whether it changed
        return QpData('bounded', PQQ, qQ, lb, ub, A, lo, hi, offset=np.concatenate([c, sn]),
                      version=self._bounded_version)

    # ------------------------------------------------------------------ decoding
    def decode_zmp(self, qp: QpData, x: np.ndarray) -> np.ndarray:
        """ZMP sequence Z (N, 2) of a QP solution."""
        N = self.N
        if qp.formulation == 'bounded':
            c, sn = qp.offset[:N], qp.offset[N:]
            Qx, Qy = x[:N], x[N:2 * N]
            Z = np.concatenate([c * Qx - sn * Qy, sn * Qx + c * Qy])     # Z = R Q
        elif qp.formulation == 'jerk':
            Z = qp.offset + np.concatenate([self.pv.P_zu @ x[:N], self.pv.P_zu @ x[N:2 * N]])
        else:
            Z = x[:2 * N]
        return np.stack([Z[:N], Z[N:]], axis=1)

    def decode_dv(self, qp: QpData, x: np.ndarray) -> dict:
        """{step: dV_i (s,)} of a foot-repositioning solution."""
        base = 2 * self.N
        return {st: x[base + qp.s * i: base + qp.s * (i + 1)] for i, st in
                enumerate(qp.dv_steps)}
