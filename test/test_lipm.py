# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""LIPM preview matrices (4)-(6) against stepping the model sample by sample."""
import numpy as np
import pytest

from walking_mpc.lipm import build_preview, check_state, integrate, state_matrices
from walking_mpc.exceptions import StateError


@pytest.mark.parametrize('T, N, cz', [(0.1, 15, 0.26), (0.05, 30, 0.8), (0.1, 60, 0.26)])
def test_preview_matrices_match_recursion(T, N, cz):
    rng = np.random.default_rng(N)
    pv = build_preview(T, N, cz, 9.8)
    A, B, Cz, Cp, Cv = state_matrices(T, cz, 9.8)
    x0 = rng.normal(size=3)
    U = rng.normal(size=N)
    x = x0.copy()
    z, p, v = [], [], []
    for u in U:
        x = A @ x + B * u               # (2)
        z.append(Cz @ x)                # (3)
        p.append(x[0])
        v.append(x[1])
    np.testing.assert_allclose(pv.P_zs @ x0 + pv.P_zu @ U, z, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(pv.P_ps @ x0 + pv.P_pu @ U, p, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(pv.P_vs @ x0 + pv.P_vu @ U, v, rtol=1e-10, atol=1e-12)


def test_jerk_zmp_round_trip():
    pv = build_preview(0.1, 15, 0.26, 9.8)
    rng = np.random.default_rng(1)
    x0 = rng.normal(size=3)
    Z = rng.normal(size=15)
    U = pv.jerk_from_zmp(Z, x0)
    np.testing.assert_allclose(pv.zmp_from_jerk(U, x0), Z, atol=1e-9)


def test_integrate_closed_form_with_push():
    state = np.array([[0.1, -0.2], [0.3, 0.05], [-1.0, 2.0]])
    j = np.array([4.0, -3.0])
    e = np.array([0.5, -0.25])
    t = 0.37
    new = integrate(state, j, t, e)
    p, v, a = state
    np.testing.assert_allclose(new[0], p + v * t + (a + e) * t ** 2 / 2 + j * t ** 3 / 6)
    np.testing.assert_allclose(new[1], v + (a + e) * t + j * t ** 2 / 2)
    np.testing.assert_allclose(new[2], a + j * t)   # the push does not enter c''


@pytest.mark.parametrize('bad', [np.zeros((2, 3)), [[np.nan, 0], [0, 0], [0, 0]], 'x',
                                 np.full((3, 2), np.inf)])
def test_check_state_refuses(bad):
    with pytest.raises(StateError):
        check_state(bad)
