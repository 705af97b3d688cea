# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The safe stop (issue 21, item 1), without ROS: stale plans leave the LIPM standing.

The support check is written here from the rectangles' half-planes (not the hull code under
test); rest and the capture point are computed from the state directly; the negative
control is the same plant with ``plan_timeout`` 0 (the last plan runs out and it falls).
"""
import math

import numpy as np
import pytest

from helpers.core import C_Z, G
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import load_config
from walking_mpc.lipm_plant import JerkPlan, LipmPlant, advance
from walking_mpc.safe_stop import project_to_hull, stop_plan, stop_soles, support_polygon

NS = 1_000_000_000
T0 = 100 * NS
STEP = 10_000_000       # [ns] 10 ms ticks
W = math.sqrt(G / C_Z)
FOOT = (0.04, 0.015, 0.02, 0.015)


def _in_some_rectangle_hull(p, soles, tol=1e-9):
    """Tell whether p is inside the hull of the soles' rectangles (no separating direction)."""
    def corners(x, y, yaw):
        c, s = math.cos(yaw), math.sin(yaw)
        f, lft, b, r = FOOT
        return [(x + c * u - s * v, y + s * u + c * v)
                for u, v in ((f, lft), (-b, lft), (-b, -r), (f, -r))]
    pts = np.array([q for sole in soles for q in corners(*sole)])
    # p inside the convex hull of pts iff no separating direction: test 3600 directions
    a = np.linspace(0.0, 2 * math.pi, 3600, endpoint=False)
    d = np.stack([np.cos(a), np.sin(a)], axis=1)
    return bool(np.all(d @ np.asarray(p) <= np.max(pts @ d.T, axis=0) + tol))


def _walking(ticks=25):
    """A real walk at 0.08 m/s: the plan of sample ``ticks`` as a JerkPlan, the feet."""
    mpc = WalkingMpc(load_config())
    mpc.set_velocity_goal(0.08, 0.0, 0.0)
    for k in range(ticks):
        res = mpc.step(None, tick=k)
    T_ns = int(round(mpc.T * NS))
    times = T0 + T_ns * np.arange(len(res.plan.jerk) + 1, dtype=np.int64)
    plan = JerkPlan(times, np.asarray(res.plan.jerk, dtype=float), T0)
    t_plan = res.plan.time
    steps = [(T0 * 1e-9 + s.touchdown_time - t_plan if s.touchdown_time is not None else 0.0,
              *s.actual) for s in res.plan.footsteps]
    return res.plan.com[0].copy(), plan, steps


@pytest.mark.parametrize('ticks', [22, 25, 27, 29])
def test_stop_from_a_walk_comes_to_rest_with_the_zmp_in_the_support(ticks):
    state, plan, steps = _walking(ticks)
    t_stop = T0 + 3 * STEP * 10            # 0.3 s into the last plan
    state = advance(state, T0, t_stop, plan)
    soles = stop_soles(steps, t_stop * 1e-9)
    poly = support_polygon(soles, FOOT)
    stop = stop_plan(state, t_stop, C_Z, G, poly)
    x = state
    for i in range(200):
        x = advance(x, t_stop + i * STEP, t_stop + (i + 1) * STEP, stop)
        z = x[0] - x[2] / W ** 2
        assert _in_some_rectangle_hull(z, soles, tol=1e-6), (i, z)
    assert np.max(np.abs(x[1])) < 1e-3 and np.max(np.abs(x[2])) < 1e-2     # at rest
    xi = x[0] + x[1] / W
    assert _in_some_rectangle_hull(xi, soles)


def test_project_to_hull_matches_a_dense_search():
    rng = np.random.default_rng(3)
    for _ in range(30):
        verts = rng.uniform(-1, 1, (5, 2))
        p = rng.uniform(-2, 2, 2)
        q = project_to_hull(p, verts)
        # independent: the nearest of many convex combinations of the vertices
        w = rng.dirichlet(np.ones(5), 20000)
        cand = w @ verts
        best = np.min(np.hypot(*(cand - p).T))
        assert np.hypot(*(q - p)) <= best + 1e-9
    assert np.allclose(project_to_hull((2.0, 1.0), [(0, 0), (1, 0)]), (1.0, 0.0))
    assert np.allclose(project_to_hull((2.0, 1.0), [(0.5, 0.5)]), (0.5, 0.5))


def _run(plant, plan, until_ns):
    plant.advance_to(T0)
    plant.set_plan(plan)
    fell = False
    t = T0
    while t < until_ns and not fell:
        t += STEP
        plant.advance_to(t)
        fell = plant.check_fall(0.15, C_Z, G)
    return fell


def test_a_dead_generator_leaves_the_plant_standing():
    state, plan, steps = _walking(25)
    plant = LipmPlant((0.0, 0.0), 1.0, plan_timeout=0.5, com_height=C_Z, gravity=G)
    plant.state = state.copy()
    plant.support = support_polygon(stop_soles(steps, (T0 + NS // 2) * 1e-9), FOOT)
    assert not _run(plant, plan, T0 + 10 * NS)
    assert plant.stopping and plant.stops == 1 and 'plan stale' in plant.stop_reason
    assert plant.stop_ns == T0 + NS // 2
    assert np.max(np.abs(plant.state[1])) < 1e-3
    # negative control: no timeout, the last plan runs out, the LIPM falls
    control = LipmPlant((0.0, 0.0), 1.0, plan_timeout=0.0, com_height=C_Z, gravity=G)
    control.state = state.copy()
    assert _run(control, plan, T0 + 10 * NS)


def test_fresh_plan_ends_the_stop_and_a_stale_one_is_ignored():
    state, plan, _ = _walking(25)
    plant = LipmPlant((0.0, 0.0), 1.0, plan_timeout=0.5, com_height=C_Z, gravity=G)
    plant.state = state.copy()
    _run(plant, plan, T0 + 2 * NS)
    assert plant.stopping
    old = JerkPlan(plan.times_ns + NS, plan.jerks, T0 + NS)     # 1 s old on arrival
    assert not plant.set_plan(old) and plant.stale_plans == 1 and plant.stopping
    fresh = JerkPlan(plan.times_ns + 2 * NS, np.zeros_like(plan.jerks), T0 + 2 * NS)
    plant.set_plan(fresh)
    assert not plant.stopping and plant.plan_ns == T0 + 2 * NS


def test_time_jumping_back_starts_the_stop_at_the_current_state():
    state, plan, _ = _walking(25)
    plant = LipmPlant((0.0, 0.0), 1.0, plan_timeout=0.5, com_height=C_Z, gravity=G)
    plant.state = state.copy()
    _run(plant, plan, T0 + NS // 5)
    before = plant.state.copy()
    assert not plant.advance_to(NS // 100)          # a simulation restarted at 0.01 s
    assert plant.stopping and plant.stop_reason == 'time jumped back'
    assert np.array_equal(plant.state, before)
    t = NS // 100
    for _ in range(300):
        t += STEP
        plant.advance_to(t)
        assert not plant.check_fall(0.15, C_Z, G)
    assert np.max(np.abs(plant.state[1])) < 1e-3


def test_the_plant_stands_after_a_stale_plan_at_every_phase_of_a_gait_cycle():
    """12 ticks = one gait cycle (2 x (0.4 + 0.2) s); 5 s: the stop renewed past its end."""
    mpc = WalkingMpc(load_config())
    mpc.set_velocity_goal(0.08, 0.0, 0.0)
    results = [mpc.step(None, tick=k) for k in range(27)]
    for res in results[15:27]:
        times = T0 + 100_000_000 * np.arange(len(res.plan.jerk) + 1, dtype=np.int64)
        plan = JerkPlan(times, np.asarray(res.plan.jerk, dtype=float), T0)
        steps = [(T0 * 1e-9 + s.touchdown_time - res.plan.time, *s.actual)
                 for s in res.plan.footsteps]
        plant = LipmPlant((0.0, 0.0), 1.0, plan_timeout=0.5, com_height=C_Z, gravity=G)
        plant.state = res.plan.com[0].copy()
        plant.support = lambda t_ns, steps=steps: support_polygon(
            stop_soles(steps, t_ns * 1e-9, 0.2), FOOT)
        assert not _run(plant, plan, T0 + 5 * NS), res.plan.tick
        assert np.max(np.abs(plant.state[1])) < 1e-3, res.plan.tick


def test_a_stop_ends_only_on_a_plan_that_starts_where_the_plant_is():
    """A generator that has not seen the stop plans for another state: refused, counted."""
    state, plan, _ = _walking(25)
    plant = LipmPlant((0.0, 0.0), 1.0, plan_timeout=0.5, com_height=C_Z, gravity=G)
    plant.state = state.copy()
    _run(plant, plan, T0 + 2 * NS)
    assert plant.stopping
    here = plant.state.copy()
    t = plant.t_ns
    zero = np.zeros((3, 2))
    off = JerkPlan(np.array([t, t + NS // 10]), zero[:1], t, here + [[0.05, 0.0], [0, 0], [0, 0]])
    assert not plant.set_plan(off) and plant.refused_plans == 1 and plant.stopping
    ahead = JerkPlan(np.array([t + NS, t + NS + NS // 10]), zero[:1], t + NS, here.copy())
    assert not plant.set_plan(ahead) and plant.refused_plans == 2 and plant.stopping
    fast = JerkPlan(np.array([t, t + NS // 10]), zero[:1], t, here + [[0, 0], [0.3, 0.0], [0, 0]])
    assert not plant.set_plan(fast) and plant.refused_plans == 3     # xi 4.9 cm off
    near = JerkPlan(np.array([t, t + NS // 10]), zero[:1], t, here + [[0.01, 0.0], [0, 0], [0, 0]])
    plant.set_plan(near)
    assert not plant.stopping and plant.refused_plans == 3
