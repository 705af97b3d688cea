"""
The constraint rows of the ZMP and the foot variables, from a preview window.

Rows are written two-sided: r^T (z_j - centre_j) in [-d_back, d_front] for the foot-frame x
axis r = R_j e_x and [-d_right, d_left] for r = R_j e_y, i.e. D_z with d_z of Fig. 1 (the
paper's D_z R^T z + d >= 0). With variable feet the centre moves with them through T of (17):

    centre_j = centre_hat_j + sum_i T_ji S dV_i,

T_ji being the weight of variable step i in sample j's centre (1 in its single support,
1 - theta / theta in a double support from / to it, (10)).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..footsteps import safety_zone_box
from ..params import WalkingConfig
from ..supports import ff_halfplanes, sample_bounds
from ..window import Window
from .qp import INF


@dataclass
class SupportRows:
    """Rows lo <= A_z Z + A_dv dV <= hi of (9), (12), the F-F polygons and (13)."""

    A_z: np.ndarray         # (m, 2N)
    A_dv: np.ndarray        # (m, s m_v)
    lo: np.ndarray          # (m,)
    hi: np.ndarray          # (m,)
    is_ff: np.ndarray       # (m,) bool: row of an F-F polygon
    dv_steps: list          # variable steps, in the order of the dV blocks
    s: int                  # directions per step (columns of S)


def t_matrix(win: Window, dv_steps) -> np.ndarray:
    """T of (17): (N, m_v) weight of each variable step in each sample's centre."""
    sa, sb = win.step_a, win.step_b
    T = np.zeros((win.N, len(dv_steps)))
    for i, v in enumerate(dv_steps):
        T[:, i] = np.where(sa == v, win.weight_a, 0.0) + \
            np.where((sb == v) & (sa != sb), win.weight_b, 0.0)
    return T


def ff_rows(win: Window, config: WalkingConfig, ffi) -> tuple:
    """
    Rows n_f^T z_j <= b_f of the F-F polygons of samples ``ffi``: A (m, 2N), lo, hi.

    Every F-F sample is in the same double support (the one at the window's start), so they
    share one set of polygons.
    """
    N = win.N
    normals, offsets = (np.concatenate(parts) for parts in
                        zip(*ff_halfplanes(win, int(ffi[0]), config)))
    k, f = len(offsets), len(ffi)
    A = np.zeros((f * k, 2 * N))
    rows = np.arange(f * k)
    cols = np.repeat(ffi, k)
    A[rows, cols] = np.tile(normals[:, 0], f)
    A[rows, N + cols] = np.tile(normals[:, 1], f)
    return A, np.full(f * k, -INF), np.tile(offsets, f)


def support_rows(win: Window, config: WalkingConfig, S: np.ndarray | None,
                 ff_only: bool = False) -> SupportRows:
    """
    Build the rows on Z and dV from the window.

    (9) in single support, (12) in double support (F-F, F-V and V-V through T of (17)), the
    F-F polygons (``supports.ff_polygons``), and the safety zones (13).

    :param S: direction matrix (2, s) of the variable feet, None for fixed feet.
    :param ff_only: only the F-F rows (what the bounded formulation needs).
    """
    N = win.N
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
    cos, sin = np.cos(win.yaw[rect]), np.sin(win.yaw[rect])
    bounds = sample_bounds(win, config)[rect]
    Az_r = np.zeros((2 * nr, 2 * N))
    Az_r[ar, rect] = cos
    Az_r[ar, N + rect] = sin
    Az_r[nr + ar, rect] = -sin
    Az_r[nr + ar, N + rect] = cos
    cen = win.centres[rect]
    offx = cos * cen[:, 0] + sin * cen[:, 1]
    offy = -sin * cen[:, 0] + cos * cen[:, 1]
    lo_r = np.concatenate([offx - bounds[:, 2], offy - bounds[:, 3]])
    hi_r = np.concatenate([offx + bounds[:, 0], offy + bounds[:, 1]])
    Ae_r = np.zeros((2 * nr, n_extra))
    if dv_steps:
        rxS = cos[:, None] * S[0] + sin[:, None] * S[1]       # r_x^T S per sample
        ryS = -sin[:, None] * S[0] + cos[:, None] * S[1]
        T = t_matrix(win, dv_steps)[rect]                     # (17)
        for i in range(len(dv_steps)):
            Ae_r[:nr, s * i:s * (i + 1)] = -T[:, i, None] * rxS
            Ae_r[nr:, s * i:s * (i + 1)] = -T[:, i, None] * ryS
    rows_z, rows_e, lo, hi = [Az_r], [Ae_r], [lo_r], [hi_r]
    is_ff = [np.zeros(2 * nr, dtype=bool)]
    for j in np.flatnonzero(win.ff):       # F-F polygons (Section III-B.1)
        for normals, offsets in ff_halfplanes(win, j, config):
            k = len(offsets)               # n_f^T z_j <= b_f, one row per facet
            rz = np.zeros((k, 2 * N))
            rz[:, j] = normals[:, 0]
            rz[:, N + j] = normals[:, 1]
            rows_z.append(rz)
            rows_e.append(np.zeros((k, n_extra)))
            lo.append(np.full(k, -INF))
            hi.append(offsets)
            is_ff.append(np.ones(k, dtype=bool))
    # safety zones (13) for each variable step relative to its predecessor
    for st in dv_steps:
        prev = st - 1
        if prev not in win.nominal:
            continue
        flo, fhi = safety_zone_box(config.gait, win.step_side[prev])
        yaw = float(win.step_yaw[prev])
        c, sn = np.cos(yaw), np.sin(yaw)
        rel = win.nominal[st] - win.nominal[prev]
        for axis, r in enumerate((np.array([c, sn]), np.array([-sn, c]))):
            ce = np.zeros(n_extra)
            col = s * dv_col[st]
            ce[col:col + s] = r @ S
            if prev in dv_col:
                colp = s * dv_col[prev]
                ce[colp:colp + s] = -(r @ S)
            rows_z.append(np.zeros((1, 2 * N)))
            rows_e.append(ce.reshape(1, -1))
            lo.append(np.array([flo[axis] - r @ rel]))
            hi.append(np.array([fhi[axis] - r @ rel]))
            is_ff.append(np.array([False]))
    return SupportRows(np.vstack(rows_z), np.vstack(rows_e), np.concatenate(lo),
                       np.concatenate(hi), np.concatenate(is_ff), dv_steps, s)


__all__ = ['SupportRows', 't_matrix', 'support_rows']
