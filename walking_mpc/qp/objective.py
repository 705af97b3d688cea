# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The objective (14) of the condensed LMPC, per (T, N, c_z, g, gains).

Decision variable Z (2N: all x then all y, the paper's footnote-1 ordering) and objective (14):

    1/2 Z^T H Z + Z^T g,
    H   = gamma P_zu^-T P_zu^-1 + alpha P_zu^-T P_vu^T P_vu P_zu^-1 + beta I
    g   = P_c c_k - beta Z^ref  [ - alpha P_zu^-T P_vu^T C'_ref  in velocity mode ]
    P_c = alpha P_zu^-T P_vu^T (P_vs - P_vu P_zu^-1 P_zs) - gamma P_zu^-T P_zu^-1 P_zs

per axis (H is block diagonal with one N x N block ``Hh``).

Symbols of the code that the paper does not name:

=============  =====================================================================
``Hh``         the N x N per-axis block of H in (14)
``Pc``         P_c above: g = P_c c_k - beta Z^ref
``Pvref``      -alpha P_zu^-T P_vu^T, the velocity-mode term of g (C'_ref)
``Hu``         gamma I + alpha P_vu^T P_vu + beta P_zu^T P_zu: the Hessian of the same
               objective with the jerk U as variable (Herdt et al. 2010)
``R``          block diagonal of the rectangle rotations R_j of (16), Q = R^T Z
``PQQ``        R^T H R, the Hessian of (16) (``formulations.Bounded``)
``qQ``         R^T g, the gradient of (16)
``qc``         R_j^T centre_j, the box centres of (16) in the rotated variable
``T``          the (N, m_v) matrix of (17): centre_j = centre_hat_j + sum_i T_ji S dV_i
=============  =====================================================================
"""
from __future__ import annotations

import numpy as np

from ..lipm import Preview, build_preview


class LmpcObjective:
    """H, P_c of (14) and the jerk-form Hessian, computed once per (T, N, c_z, g, gains)."""

    def __init__(self, T: float, N: int, com_height: float, gravity: float,
                 alpha: float, beta: float, gamma: float):
        self.N = N
        self.pv: Preview = build_preview(T, N, com_height, gravity)
        self.set_gains(alpha, beta, gamma)

    @classmethod
    def from_config(cls, config) -> 'LmpcObjective':
        """Objective of a :class:`~walking_mpc.params.WalkingConfig`."""
        m, lp = config.mpc, config.lipm
        return cls(m.sampling_period, m.horizon_steps, lp.com_height, lp.gravity,
                   m.alpha, m.beta, m.gamma)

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

    def gradient(self, state: np.ndarray, zmp_ref: np.ndarray,
                 velocity_ref: np.ndarray | None = None) -> np.ndarray:
        """Compute g of (14) (2N,) for the state (3, 2), Z^ref (N, 2) and C'_ref (N, 2) or None."""
        G = self.Pc @ state - self.beta * zmp_ref          # (N, 2): both axes at once
        if velocity_ref is not None:
            G += self.Pvref @ velocity_ref
        return G.T.ravel()                                  # all x, then all y

    def jerk(self, Z: np.ndarray, state: np.ndarray) -> np.ndarray:
        """U = P_zu^-1 (Z - P_zs c_k) (N, 2) of a ZMP sequence Z (N, 2), from (4)."""
        return self.pv.P_zu_inv @ (Z - self.pv.P_zs @ state)
