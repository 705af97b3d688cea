# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The QP formulations (walking_mpc.qp) checked against independent computations.

* bounded (16) and the jerk-variable reference give the same trajectory;
* every formulation's solution satisfies its constraints (checked by geometry_check);
* with mu ~ 0, xi = 1 the l1 / l-inf QPs minimise ||dV||_1 / ||dF||_inf: compared with an
  LP (HiGHS) written here from scratch for the QP's own ZMP sequence;
* the direction sets S of (8) are checked, and (20) maps dV >= 0 to the feet.
"""
import math

import numpy as np
import pytest
from scipy.optimize import linprog

from mpc_walks import check_window_solution, walk_windows
from walking_mpc.footsteps import safety_zone_box, straight_plan
from walking_mpc.lipm import integrate
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import WalkingConfig
from walking_mpc.window import SINGLE


@pytest.mark.parametrize('ff_mode', ['theta', 'hull', 'two_theta'])
@pytest.mark.parametrize('yaw_rate', [0.0, 0.25])
def test_bounded_equals_jerk_reference(ff_mode, yaw_rate):
    cfg = WalkingConfig().replace(mpc={'ff_mode': ff_mode})
    plan = straight_plan(8, 0.04, cfg.gait, yaw_rate=yaw_rate)
    a = WalkingMpc(cfg.replace(mpc={'formulation': 'bounded', 'ff_mode': ff_mode}), plan)
    b = WalkingMpc(cfg.replace(mpc={'formulation': 'jerk', 'ff_mode': ff_mode}), plan)
    state = np.zeros((3, 2))
    for k in range(60):
        ra, rb = a.step(state), b.step(state)
        assert ra.report.found and rb.report.found, (ra.report.status, rb.report.status)
        np.testing.assert_allclose(ra.plan.zmp, rb.plan.zmp, atol=1e-6)
        np.testing.assert_allclose(ra.plan.com[:, 0], rb.plan.com[:, 0], atol=1e-6)
        state = integrate(state, ra.plan.jerk[0], 0.1)


@pytest.mark.parametrize('formulation', ['bounded', 'jerk', 'l2', 'l1', 'linf'])
@pytest.mark.parametrize('ff_mode', ['theta', 'hull'])
def test_solutions_satisfy_constraints(formulation, ff_mode):
    cfg = WalkingConfig().replace(mpc={'formulation': formulation, 'ff_mode': ff_mode})
    plan = straight_plan(8, 0.04, cfg.gait, yaw_rate=0.2)
    for mpc, state, res in walk_windows(cfg, plan, 50, push=(1.0, 4, 8)):
        assert res.report.found, res.report.status
        check_window_solution(cfg, mpc, res)


def lp_min_displacement(cfg, mpc, res, norm):
    """min ||dF||_1 or ||dF||_inf over feet making the QP's Z feasible (HiGHS LP)."""
    win = res.plan.window
    var = list(win.variable)
    d = np.array(cfg.mpc.zmp_bounds)
    ds = d - cfg.mpc.ds_margin
    steps = mpc.timeline.steps
    nF = 2 * len(var)
    # variables: dF (nF), t (nF) with |dF| <= t  (l1)  or one w (linf)
    n_aux = nF if norm == 1 else 1
    rows, rhs = [], []

    def col(s):
        return 2 * var.index(s)
    for j in range(win.N):
        if win.ff[j]:
            continue
        a, b = int(win.step_a[j]), int(win.step_b[j])
        weights = [(a, 1.0)] if win.kind[j] == SINGLE else \
            [(a, 1 - win.theta[j]), (b, win.theta[j])]
        bnd = d if win.kind[j] == SINGLE else ds
        yaw = steps[a].yaw
        ex = np.array([math.cos(yaw), math.sin(yaw)])
        ey = np.array([-math.sin(yaw), math.cos(yaw)])
        centre = sum(w * win.nominal[s] for s, w in weights)
        for axis, hi_, lo_ in ((ex, bnd[0], bnd[2]), (ey, bnd[1], bnd[3])):
            # lo_ <= axis.(z - centre - sum w dF_s) <= hi_
            coef = np.zeros(nF + n_aux)
            for s, w in weights:
                if s in var:
                    coef[col(s):col(s) + 2] = -w * axis
            v = axis @ (res.plan.zmp[j] - centre)
            rows.append(coef)
            rhs.append(hi_ - v + 1e-8)   # coef.dF <= hi - v  (solver tolerance)
            rows.append(-coef)
            rhs.append(lo_ + v + 1e-8)   # -coef.dF <= lo + v
    for s in var:
        prev = s - 1
        lo, hi = safety_zone_box(cfg.gait, steps[prev].side)
        yaw = steps[prev].yaw
        R = np.array([[math.cos(yaw), math.sin(yaw)], [-math.sin(yaw), math.cos(yaw)]])
        rel = R @ (win.nominal[s] - win.nominal[prev])
        for k in range(2):
            coef = np.zeros(nF + n_aux)
            coef[col(s):col(s) + 2] = R[k]
            if prev in var:
                coef[col(prev):col(prev) + 2] = -R[k]
            rows.append(coef)
            rhs.append(hi[k] - rel[k])
            rows.append(-coef)
            rhs.append(rel[k] - lo[k])
    for i in range(nF):
        e = np.zeros(nF + n_aux)
        e[i] = 1.0
        e[nF + (i if norm == 1 else 0)] = -1.0
        rows.append(e)
        rhs.append(0.0)
        e2 = -e.copy()
        e2[nF + (i if norm == 1 else 0)] = -1.0
        rows.append(e2)
        rhs.append(0.0)
    cost = np.concatenate([np.zeros(nF), np.ones(n_aux)])
    out = linprog(cost, A_ub=np.array(rows), b_ub=np.array(rhs),
                  bounds=[(None, None)] * nF + [(0, None)] * n_aux, method='highs')
    assert out.status == 0, out.message
    return out.fun


@pytest.mark.parametrize('formulation, norm', [('l1', 1), ('linf', math.inf)])
def test_exact_norm_minimisation_against_lp(formulation, norm):
    """With mu ~ 0, nu ~ 0, xi = 1 the QP's foot displacement is the LP's minimum."""
    pen = {'l1': {'l1_mu': 1e-9, 'l1_xi': 1.0},
           'linf': {'linf_mu': 1e-9, 'linf_nu': 1e-9, 'linf_xi': 1.0}}[formulation]
    cfg = WalkingConfig().replace(mpc={'formulation': formulation, 'solver': 'quadprog'},
                                  penalty=pen)
    plan = straight_plan(8, 0.04, cfg.gait)
    checked = 0
    for mpc, state, res in walk_windows(cfg, plan, 30, push=(1.0, 4, 8)):
        assert res.report.found, res.report.status
        if not res.plan.window.variable:
            continue
        assert not res.report.diverging, res.plan.tick
        dF = np.concatenate([res.plan.foot_displacement[s] for s in res.plan.window.variable])
        qp_norm = np.sum(np.abs(dF)) if norm == 1 else np.max(np.abs(dF))
        lp = lp_min_displacement(cfg, mpc, res, norm)
        assert qp_norm == pytest.approx(lp, abs=2e-6), (res.plan.tick, qp_norm, lp)
        checked += qp_norm > 1e-4
    assert checked >= 2      # the push made the feet move in several ticks


@pytest.mark.parametrize('directions', [
    (1.0, 0.0, -0.5, math.sqrt(3) / 2, -0.5, -math.sqrt(3) / 2),          # s = 3 at 120 deg
    tuple(v for a in range(6) for v in (math.cos(a * math.pi / 3), math.sin(a * math.pi / 3)))])
def test_l1_accepts_any_positively_spanning_set(directions):
    cfg = WalkingConfig().replace(mpc={'formulation': 'l1'},
                                  penalty={'l1_directions': directions})
    plan = straight_plan(6, 0.04, cfg.gait)
    moved = 0.0
    for mpc, state, res in walk_windows(cfg, plan, 20, push=(1.0, 4, 8)):
        assert res.report.found, res.report.status
        check_window_solution(cfg, mpc, res)
        moved = max([moved] + [np.linalg.norm(v) for v in res.plan.foot_displacement.values()])
    assert moved > 1e-3          # the push is absorbed by moving a foot along these directions


@pytest.mark.parametrize('directions', [
    (1.0, 0.0, 0.0, 1.0),                                   # s = 2 < 3
    (1.0, 0.0, 0.0, 1.0, 0.7, 0.7),                         # all in one half-plane
    (1.0, 0.0, -1.0, 0.0, 2.0, 0.0)])                       # collinear
def test_l1_refuses_directions_that_do_not_positively_span(directions):
    from walking_mpc.exceptions import ConfigError
    with pytest.raises(ConfigError, match='l1_directions'):
        WalkingConfig().replace(penalty={'l1_directions': directions})


def test_l1_decision_variables_are_non_negative_and_map_to_the_feet():
    """(20): dV >= 0 at the solution, and F - F_ref = S dV for every variable step."""
    from walking_mpc.qp.solvers import make_backend
    from walking_mpc.window import build_window
    cfg = WalkingConfig().replace(mpc={'formulation': 'l1'})
    plan = straight_plan(6, 0.04, cfg.gait)
    S = cfg.penalty.directions('l1')
    backend = make_backend('quadprog')
    moved = 0
    mpc = WalkingMpc(cfg, plan)
    state = np.zeros((3, 2))
    for k in range(12):
        win = build_window(mpc.timeline, mpc.tick, mpc.N, cfg.mpc)
        g = mpc.objective.gradient(state, win.zmp_ref)
        qp = mpc.formulation.build(win, state, g)
        sol = backend.solve(qp)
        res = mpc.step(state)
        assert sol.found and res.report.found
        dv_steps, s = qp.data
        base = 2 * mpc.N
        for i, st in enumerate(dv_steps):
            dv = sol.x[base + s * i:base + s * (i + 1)]
            assert np.all(dv >= -1e-9), dv
            np.testing.assert_allclose(S @ dv, res.plan.foot_displacement[st], atol=1e-7)
            moved += np.linalg.norm(S @ dv) > 1e-4
        state = integrate(state, res.plan.jerk[0], 0.1,
                          np.array([0.0, 1.5 / cfg.lipm.mass]) if 4 <= k < 8 else None)
    assert moved >= 2
