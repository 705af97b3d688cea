"""
The QP formulations checked against independent computations.

* bounded (16) and the jerk-variable reference give the same trajectory;
* every formulation's solution satisfies its constraints (checked by geometry_check);
* with mu ~ 0, xi = 1 the l1 / l-inf QPs minimise ||dV||_1 / ||dF||_inf: compared with an
  LP (HiGHS) written here from scratch for the QP's own ZMP sequence;
* the Section V-E exact-penalty bound predicts when the feet move.
"""
import math

import numpy as np
import pytest
from scipy.optimize import linprog

from geometry_check import corners, in_hull, in_rectangle
from walking_mpc.footsteps import safety_zone_box, straight_plan
from walking_mpc.lipm import integrate
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import WalkingConfig
from walking_mpc.window import SINGLE


def walk_windows(cfg, plan, ticks, push=None):
    """States and windows along a closed-loop walk (push: (fy, k0, k1))."""
    mpc = WalkingMpc(cfg, plan)
    state = np.zeros((3, 2))
    out = []
    for k in range(ticks):
        res = mpc.step(state)
        out.append((mpc, state.copy(), res))
        e = np.array([0.0, push[0] / cfg.lipm.mass]) if push and push[1] <= k < push[2] \
            else None
        state = integrate(state, res.jerk[0], cfg.mpc.sampling_period, e)
    return out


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
        assert ra.found and rb.found, (ra.status, rb.status)
        np.testing.assert_allclose(ra.zmp, rb.zmp, atol=1e-6)
        np.testing.assert_allclose(ra.com[:, 0], rb.com[:, 0], atol=1e-6)
        state = integrate(state, ra.jerk[0], 0.1)


def check_window_solution(cfg, mpc, res):
    """Every sample of the predicted ZMP is in its (adapted) support: independent geometry."""
    win = res.window
    d = np.array(cfg.mpc.zmp_bounds)
    ds = d - cfg.mpc.ds_margin
    steps = mpc.timeline.steps
    pos = {s: win.nominal[s] + res.foot_displacement.get(s, 0.0) for s in win.nominal}
    for j in range(win.N):
        z = res.zmp[j]
        a, b = int(win.step_a[j]), int(win.step_b[j])
        if win.ff[j]:
            if cfg.mpc.ff_mode == 'hull':
                assert in_hull(z, [corners(*pos[a], steps[a].yaw, d),
                                   corners(*pos[b], steps[b].yaw, d)]), (j, z)
            elif cfg.mpc.ff_mode == 'theta':   # exists theta in [0, theta_max]
                thetas = np.linspace(0.0, cfg.mpc.theta_max, 2001)
                assert any(in_rectangle(z, *(pos[a] + t * (pos[b] - pos[a])), steps[a].yaw,
                                        ds, tol=2e-5) for t in thetas), (j, z)
        elif win.kind[j] == SINGLE:
            assert in_rectangle(z, *pos[a], steps[a].yaw, d), (j, z, pos[a])
        else:
            t = win.theta[j]
            p = (1 - t) * pos[a] + t * pos[b]
            assert in_rectangle(z, *p, steps[a].yaw, ds), (j, z, p)
    for s in res.foot_displacement:        # safety zones (13)
        prev = s - 1
        lo, hi = safety_zone_box(cfg.gait, steps[prev].side)
        c, sn = math.cos(steps[prev].yaw), math.sin(steps[prev].yaw)
        rel = pos[s] - pos[prev]
        local = np.array([c * rel[0] + sn * rel[1], -sn * rel[0] + c * rel[1]])
        assert np.all(local >= lo - 1e-7) and np.all(local <= hi + 1e-7), (s, local, lo, hi)


@pytest.mark.parametrize('formulation', ['bounded', 'jerk', 'l2', 'l1', 'linf'])
@pytest.mark.parametrize('ff_mode', ['theta', 'hull'])
def test_solutions_satisfy_constraints(formulation, ff_mode):
    cfg = WalkingConfig().replace(mpc={'formulation': formulation, 'ff_mode': ff_mode})
    plan = straight_plan(8, 0.04, cfg.gait, yaw_rate=0.2)
    for mpc, state, res in walk_windows(cfg, plan, 50, push=(1.0, 4, 8)):
        assert res.found, res.status
        check_window_solution(cfg, mpc, res)


def lp_min_displacement(cfg, mpc, res, norm):
    """min ||dF||_1 or ||dF||_inf over feet making the QP's Z feasible (HiGHS LP)."""
    win = res.window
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
            v = axis @ (res.zmp[j] - centre)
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
        assert res.found, res.status
        if not res.window.variable:
            continue
        assert not res.diverging, res.tick
        dF = np.concatenate([res.foot_displacement[s] for s in res.window.variable])
        qp_norm = np.sum(np.abs(dF)) if norm == 1 else np.max(np.abs(dF))
        lp = lp_min_displacement(cfg, mpc, res, norm)
        assert qp_norm == pytest.approx(lp, abs=2e-6), (res.tick, qp_norm, lp)
        checked += qp_norm > 1e-4
    assert checked >= 2      # the push made the feet move in several ticks


def test_exact_penalty_bound_predicts_foot_motion():
    """xi above the Section V-E bound keeps the feet, below it moves them (same state)."""
    base = WalkingConfig().replace(mpc={'formulation': 'l1'})
    plan = straight_plan(8, 0.04, base.gait)
    runs = walk_windows(base, plan, 12, push=(1.0, 4, 8))
    states = [state for _, state, _ in runs]
    seen = 0
    for _, _, res in runs:
        if not res.window.variable or not 10 < res.xi_bound_l1 < 1e7:
            continue
        for factor, moves in ((1.05, False), (0.9, True)):
            probe = WalkingMpc(base, plan)
            for k in range(res.tick):
                probe.step(states[k])
            probe.update_config(base.replace(penalty={'l1_xi': factor * res.xi_bound_l1}))
            r = probe.step(states[res.tick])
            moved = max((np.abs(v).max() for v in r.foot_displacement.values()), default=0.0)
            assert (moved > 1e-7) == moves, (res.tick, factor, res.xi_bound_l1, moved)
        seen += 1
    assert seen >= 3


@pytest.mark.parametrize('directions', [
    (1.0, 0.0, -0.5, math.sqrt(3) / 2, -0.5, -math.sqrt(3) / 2),          # s = 3 at 120 deg
    tuple(v for a in range(6) for v in (math.cos(a * math.pi / 3), math.sin(a * math.pi / 3)))])
def test_l1_accepts_any_positively_spanning_set(directions):
    cfg = WalkingConfig().replace(mpc={'formulation': 'l1'},
                                  penalty={'l1_directions': directions})
    plan = straight_plan(6, 0.04, cfg.gait)
    moved = 0.0
    for mpc, state, res in walk_windows(cfg, plan, 20, push=(1.0, 4, 8)):
        assert res.found, res.status
        check_window_solution(cfg, mpc, res)
        moved = max([moved] + [np.linalg.norm(v) for v in res.foot_displacement.values()])
    assert moved > 1e-3          # the push is absorbed by moving a foot along these directions


@pytest.mark.parametrize('directions', [
    (1.0, 0.0, 0.0, 1.0),                                   # s = 2 < 3
    (1.0, 0.0, 0.0, 1.0, 0.7, 0.7),                         # all in one half-plane
    (1.0, 0.0, -1.0, 0.0, 2.0, 0.0)])                       # collinear
def test_l1_refuses_directions_that_do_not_positively_span(directions):
    from walking_mpc.exceptions import ConfigError
    with pytest.raises(ConfigError, match='l1_directions'):
        WalkingConfig().replace(penalty={'l1_directions': directions})


def test_divergence_flag_matches_an_independent_hull_test():
    """The capture point test of every tick agrees with scipy's hull of the window feet."""
    from walking_mpc.lipm import capture_point
    cfg = WalkingConfig().replace(mpc={'formulation': 'bounded'})
    plan = straight_plan(8, 0.04, cfg.gait, yaw_rate=0.2)
    seen = {True: 0, False: 0}
    for mpc, state, res in walk_windows(cfg, plan, 18, push=(1.5, 4, 8)):
        win = res.window
        feet = {r.index: r.actual for r in res.footsteps}
        polys = [corners(*feet[s], cfg.mpc.zmp_bounds)
                 for s in range(int(win.step_a[0]), int(win.step_b[-1]) + 1)]
        cp = capture_point(state, cfg.lipm.com_height, cfg.lipm.gravity)
        inside = in_hull(cp, polys, tol=0.0)
        assert (res.capture_point_error == 0.0) == inside or res.capture_point_error < 1e-9
        if not inside:
            from scipy.spatial import ConvexHull
            h = ConvexHull(np.vstack(polys))
            dist = np.max(h.equations[:, :2] @ cp + h.equations[:, 2])
            assert res.capture_point_error == pytest.approx(dist, abs=1e-9)
        seen[inside] += 1
    assert seen[True] > 5 and seen[False] > 5      # both cases met along this walk


@pytest.mark.parametrize('formulation', ['bounded', 'l2', 'l1', 'linf'])
def test_proxsuite_in_the_jerk_variable_matches_daqp(formulation):
    """
    proxsuite (given U as the better-conditioned variable) agrees with daqp to 1e-7.

    Not under a push with fixed feet: once the CoM diverges the QP in U has huge values and
    ProxQP reports it (wrongly) infeasible, a fallback, while DAQP still solves it.
    """
    cfg = WalkingConfig().replace(mpc={'formulation': formulation})
    plan = straight_plan(6, 0.04, cfg.gait, yaw_rate=0.1)
    a = WalkingMpc(cfg, plan)
    b = WalkingMpc(cfg.replace(mpc={'solver': 'proxsuite'}), plan)
    state = np.zeros((3, 2))
    solved = 0
    for k in range(30):
        ra, rb = a.step(state), b.step(state)
        assert ra.found
        if rb.found:
            solved += 1
            np.testing.assert_allclose(rb.zmp, ra.zmp, atol=1e-7)
        b.timeline = a.timeline.copy()          # same adapted feet for the next tick
        pushed = 4 <= k < 8 and formulation != 'bounded'    # fixed feet would diverge
        state = integrate(state, ra.jerk[0], 0.1,
                          np.array([0.0, 1.0 / cfg.lipm.mass]) if pushed else None)
    assert solved == 30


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
        assert sol.found and res.found
        dv_steps, s = qp.data
        base = 2 * mpc.N
        for i, st in enumerate(dv_steps):
            dv = sol.x[base + s * i:base + s * (i + 1)]
            assert np.all(dv >= -1e-9), dv
            np.testing.assert_allclose(S @ dv, res.foot_displacement[st], atol=1e-7)
            moved += np.linalg.norm(S @ dv) > 1e-4
        state = integrate(state, res.jerk[0], 0.1,
                          np.array([0.0, 1.5 / cfg.lipm.mass]) if 4 <= k < 8 else None)
    assert moved >= 2
