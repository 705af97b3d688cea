# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
WalkingMpc checked against independent computations.

* the Section V-E exact-penalty bound predicts when the feet move;
* the divergence flag agrees with scipy's hull of the window's feet.
"""
import dataclasses

import numpy as np
import pytest

from geometry_check import corners, in_hull
from mpc_walks import walk_windows
from walking_mpc.footsteps import straight_plan
from walking_mpc.lipm import integrate
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import WalkingConfig


def test_exact_penalty_bound_predicts_foot_motion():
    """xi above the Section V-E bound keeps the feet, below it moves them (same state)."""
    base = WalkingConfig().replace(mpc={'formulation': 'l1'})
    plan = straight_plan(8, 0.04, base.gait)
    runs = walk_windows(base, plan, 12, push=(1.0, 4, 8))
    states = [state for _, state, _ in runs]
    seen = 0
    for _, _, res in runs:
        if not res.plan.window.variable or not 10 < res.report.xi_bound_l1 < 1e7:
            continue
        for factor, moves in ((1.05, False), (0.9, True)):
            probe = WalkingMpc(base, plan)
            for k in range(res.plan.tick):
                probe.step(states[k])
            probe.update_config(base.replace(penalty={'l1_xi': factor * res.report.xi_bound_l1}))
            r = probe.step(states[res.plan.tick])
            moved = max((np.abs(v).max() for v in r.plan.foot_displacement.values()), default=0.0)
            assert (moved > 1e-7) == moves, (res.plan.tick, factor, res.report.xi_bound_l1, moved)
        seen += 1
    assert seen >= 3


@pytest.mark.parametrize('formulation, force', [('bounded', 1.5), ('l1', 4.0)])
def test_divergence_flag_matches_an_independent_hull_test(formulation, force):
    """
    The capture point test of every tick agrees with scipy's hull of the window feet.

    l1 adapts the feet tick after tick, so it meets the hull's first-seen-feet path (angle
    test, no hull) as well as the cached one.
    """
    from walking_mpc.lipm import capture_point
    cfg = WalkingConfig().replace(mpc={'formulation': formulation})
    plan = straight_plan(8, 0.04, cfg.gait, yaw_rate=0.2)
    seen = {True: 0, False: 0}
    moved = 0
    for mpc, state, res in walk_windows(cfg, plan, 18, push=(force, 4, 8)):
        moved += any(np.linalg.norm(d) > 1e-4 for d in res.plan.foot_displacement.values())
        win = res.plan.window
        feet = {r.index: r.actual for r in res.plan.footsteps}
        polys = [corners(*feet[s], cfg.mpc.zmp_bounds)
                 for s in range(int(win.step_a[0]), int(win.step_b[-1]) + 1)]
        cp = capture_point(state, cfg.lipm.com_height, cfg.lipm.gravity)
        inside = in_hull(cp, polys, tol=0.0)
        error = res.report.capture_point_error
        assert (error == 0.0) == inside or error < 1e-9
        if not inside:
            from scipy.spatial import ConvexHull
            h = ConvexHull(np.vstack(polys))
            dist = np.max(h.equations[:, :2] @ cp + h.equations[:, 2])
            assert res.report.capture_point_error == pytest.approx(dist, abs=1e-9)
        seen[inside] += 1
    assert seen[True] > 5 and seen[False] > 5      # both cases met along this walk
    assert moved > 3 if formulation == 'l1' else moved == 0


def test_backend_factory_injects_the_solver_of_every_qp():
    """``backend_factory`` builds the backends; the plan equals the default one's."""
    from walking_mpc.qp.solvers import make_backend
    made, solved = [], []

    class Counting:
        def __init__(self, backend):
            self.backend, self.wants_jerk_variable = backend, backend.wants_jerk_variable

        def solve(self, qp, warm=None, change=None):
            solved.append(qp.n)
            return self.backend.solve(qp, warm=warm, change=change)

    def factory(*args):
        made.append(args)
        return Counting(make_backend(*args))
    cfg = WalkingConfig().replace(mpc={'formulation': 'l1'})
    plan = straight_plan(4, 0.04, cfg.gait)
    a, b = WalkingMpc(cfg, plan, backend_factory=factory), WalkingMpc(cfg, plan)
    for _ in range(12):
        ra, rb = a.step(), b.step()
        np.testing.assert_array_equal(ra.plan.zmp, rb.plan.zmp)
    assert len(made) == 2 and made[0][0] == 'daqp'
    assert len(solved) == 24              # l1: the fixed-feet (16) for V-E, then (20)


def test_restore_continues_from_a_recorded_timeline():
    """``restore(timeline, tick)`` then ``step`` gives the plan the live walk gave."""
    cfg = WalkingConfig()
    plan = straight_plan(6, 0.04, cfg.gait)
    live = WalkingMpc(cfg, plan)
    replay = WalkingMpc(cfg, plan)
    state = None
    for k in range(25):
        recorded = live.timeline.copy()
        res = live.step(state)
        replay.restore(recorded, k, cold=k % 2 == 1)
        again = replay.step(res.plan.com[0])
        np.testing.assert_allclose(again.plan.zmp, res.plan.zmp, atol=1e-9)
        state = res.plan.com[1]
    assert replay.tick == live.tick


@pytest.mark.parametrize('ff_mode', ['theta', 'two_theta', 'hull'])
def test_steady_ff_rows_give_the_plans_of_rows_rebuilt_every_tick(ff_mode):
    """F-F rows kept through a double support (DAQP) = the rows rebuilt per tick (any backend)."""
    cfg = WalkingConfig().replace(mpc={'formulation': 'bounded', 'ff_mode': ff_mode})
    plan = straight_plan(6, 0.04, cfg.gait, yaw_rate=0.2)
    steady, plain = WalkingMpc(cfg, plan), WalkingMpc(cfg, plan)
    plain.fixed_feet.steady_rows = False
    assert steady.fixed_feet.steady_rows            # DAQP keeps its workspace
    kept = set()
    state = np.zeros((3, 2))
    for k in range(40):
        a, b = steady.step(state), plain.step(state)
        np.testing.assert_allclose(a.plan.zmp, b.plan.zmp, atol=1e-9, rtol=0)
        ff = steady.fixed_feet._ff
        if a.plan.window.ff.any() and ff is not None:
            kept.add((id(ff[2]), int(a.plan.window.ff.sum())))
        push = np.array([0.0, 0.6 / cfg.lipm.mass]) if 12 <= k < 16 else None
        state = integrate(state, a.plan.jerk[0], cfg.mpc.sampling_period, push)
    shared = {}
    for ident, f in kept:
        shared.setdefault(ident, set()).add(f)
    assert any(len(fs) > 1 for fs in shared.values())   # one A served several F-F ticks


def test_the_formulation_names_are_listed_once_and_each_is_made():
    """params.FORMULATIONS is the one registry: every name builds that formulation, no other."""
    from walking_mpc.params import FORMULATIONS
    from walking_mpc.qp.formulations import make_formulation
    for name in FORMULATIONS:
        config = WalkingConfig()
        config = dataclasses.replace(config, mpc=dataclasses.replace(config.mpc,
                                                                     formulation=name))
        assert WalkingMpc(config).formulation.name == name
    with pytest.raises(ValueError, match='not one of'):
        make_formulation('l3', None, WalkingConfig())
