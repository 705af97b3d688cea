# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Tests of the velocity-goal footstep planner (Herdt et al. 2010) on the timeline.

Limits are checked in each previous foot's frame, r = R_i^T (F_{i+1} - F_i), against the
default GaitParams numbers written out by hand: step width 0.1 m, max forward 0.06, back 0.03,
widening 0.03, yaw 0.35 rad per step, step period 0.6 s.
"""
import math

import numpy as np
import pytest

from walking_mpc.exceptions import StateError
from walking_mpc.footsteps import Footstep, FootstepPlan, Support, Timeline, validate_plan
from walking_mpc.params import GaitParams
from walking_mpc.velocity import reference_velocity, VelocityPlanner

T = 0.1
N = 15
S, D = Support.SINGLE, Support.DOUBLE
GAIT = GaitParams()
TS = 0.6      # step period [s]


def standing(x=0.0, y=0.0, yaw=0.0):
    """Timeline of two feet side by side, standing from tick 4 on."""
    c, s = math.cos(yaw), math.sin(yaw)
    left = Footstep('left', x - 0.05 * s, y + 0.05 * c, yaw)
    right = Footstep('right', x + 0.05 * s, y - 0.05 * c, yaw, ds_duration=0.4)
    return Timeline.from_plan(FootstepPlan((left, right), 0.0), T, GAIT)


def relative(steps, i):
    """Position of step i in the frame of step i-1, and the yaw change."""
    a, b = steps[i - 1], steps[i]
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    d = b.actual - a.actual
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]]), b.yaw - a.yaw


def as_plan(tl):
    return FootstepPlan(tuple(s.footstep() for s in tl.steps), 0.0)


def snapshot(steps):
    return [(s.side, s.ref.tolist(), s.actual.tolist(), s.touchdown, s.ds_ticks, s.ss_ticks,
             s.landed, s.ds_start) for s in steps]


def walk(planner, goal, ticks, tl=None, start=10, horizon=N):
    """Update and land the timeline at every tick from ``start`` for ``ticks`` ticks."""
    tl = tl or standing()
    for k in range(start, start + ticks):
        planner.update(tl, k, goal, horizon)
        tl.land(k)
    return tl


RNG = np.random.default_rng(42)
GOALS = ([(0.1, 0.0, 0.0), (0.5, 0.0, 0.0), (-0.5, 0.0, 0.0), (0.0, 0.3, 0.0), (0.0, -0.3, 0.0),
          (0.0, 0.0, 2.0), (0.0, 0.0, -2.0), (0.3, 0.3, 1.5), (-0.3, -0.3, -1.5)]
         + [tuple(RNG.uniform([-0.3, -0.1, -1.0], [0.3, 0.1, 1.0])) for _ in range(20)])


@pytest.mark.parametrize('goal', GOALS)
def test_steps_respect_limits_and_safety_zone(goal):
    planner = VelocityPlanner(GAIT, T)
    tl = walk(planner, goal, 40)
    steps = tl.steps
    assert len(steps) > 6
    validate_plan(as_plan(tl), GAIT, T)        # alternation, safety zone (13), yaw, times
    for i in range(2, len(steps)):
        assert steps[i].side != steps[i - 1].side
        r, dyaw = relative(steps, i)
        sign = 1.0 if steps[i].side == 'left' else -1.0
        assert -0.03 - 1e-9 <= r[0] <= 0.06 + 1e-9
        assert sign * (r[1] - sign * 0.1) <= 0.03 + 1e-9          # widening
        assert -0.02 - 1e-9 <= sign * (r[1] - sign * 0.1)         # inner zone edge
        assert abs(dyaw) <= 0.35 + 1e-9
        assert steps[i].touchdown - steps[i - 1].ds_begin in (6, 8)   # 0.6 s, 0.8 s first


def test_step_length_is_velocity_times_period():
    planner = VelocityPlanner(GAIT, T)
    tl = walk(planner, (0.05, 0.0, 0.0), 30)
    xs = [s.actual[0] for s in tl.steps[2:]]
    np.testing.assert_allclose(np.diff(xs), 0.05 * TS, atol=1e-12)
    np.testing.assert_allclose([abs(s.actual[1]) for s in tl.steps], 0.05, atol=1e-12)
    # clamped to max_step_length = 0.06 m for 0.2 m/s
    tl = walk(VelocityPlanner(GAIT, T), (0.2, 0.0, 0.0), 30)
    np.testing.assert_allclose(np.diff([s.actual[0] for s in tl.steps[2:]]), 0.06, atol=1e-12)
    assert planner.achievable_goal((0.2, 0.0, 0.0)) == pytest.approx((0.1, 0.0, 0.0))
    assert planner.achievable_goal((-1.0, 1.0, -9.0)) == pytest.approx((-0.05, 0.025,
                                                                        -0.35 / 0.6))


def test_lateral_walk_widens_then_closes():
    tl = walk(VelocityPlanner(GAIT, T), (0.0, 0.02, 0.0), 30)
    ys = [s.actual[1] for s in tl.steps]
    # left steps widen by 2 vy Ts = 0.024, right steps close to the nominal width
    for i in range(2, len(ys)):
        gap = ys[i] - ys[i - 1]
        expected = 0.1 + 0.024 if tl.steps[i].side == 'left' else -0.1
        assert gap == pytest.approx(expected, abs=1e-12)
    # mean lateral speed over two steps is vy
    assert (ys[-1] - ys[-3]) / (2 * TS) == pytest.approx(0.02)


def test_turning_rotates_feet():
    planner = VelocityPlanner(GAIT, T)
    tl = walk(planner, (0.05, 0.0, 0.2), 30)
    yaws = [s.yaw for s in tl.steps[2:]]
    np.testing.assert_allclose(np.diff(yaws), 0.2 * TS, atol=1e-12)
    for s in tl.steps[2:]:
        R = s.footstep().rotation()
        np.testing.assert_allclose(R, [[math.cos(s.yaw), -math.sin(s.yaw)],
                                       [math.sin(s.yaw), math.cos(s.yaw)]])
    # moving left of the initial heading: the path curves towards +y
    assert tl.steps[-1].actual[1] > 0.1


def test_turning_on_the_spot_stays_in_place():
    planner = VelocityPlanner(GAIT, T)
    tl = walk(planner, (0.0, 0.0, 0.5), 60)
    yaws = [s.yaw for s in tl.steps]
    assert yaws[-1] - yaws[1] == pytest.approx(0.3 * (len(yaws) - 2))   # 0.5 * 0.6 per step
    for a, b in zip(tl.steps[1:], tl.steps[2:]):
        centre = (a.actual + b.actual) / 2
        assert np.linalg.norm(centre) < 0.01
        assert np.linalg.norm(a.actual - b.actual) == pytest.approx(0.1, abs=0.003)


def test_start_from_standstill():
    planner = VelocityPlanner(GAIT, T)
    tl = standing()
    feet = snapshot(tl.steps)
    assert tl.standing(10)
    first = planner.update(tl, 10, (0.05, 0.0, 0.0), N)
    assert first == 2
    # the standing DS becomes the initial DS (0.4 s) from tick 10, then 0.4 s single support
    assert tl.phase_at(10) == (D, 0, 1, 0, 4)
    assert tl.phase_at(13) == (D, 0, 1, 3, 4)
    assert tl.phase_at(14) == (S, 1, 1, 0, 0)
    assert tl.steps[2].touchdown == 18 and tl.steps[2].side == 'left'
    assert tl.steps[1].touchdown + tl.steps[1].ds_ticks == 14      # lift-off of the swing
    assert [s[:3] for s in snapshot(tl.steps[:2])] == [s[:3] for s in feet]
    # covers tick + N = 25 plus one step
    tds = [s.touchdown for s in tl.steps]
    assert tds[-2] > 25 and tds[-3] <= 25
    # while standing with a zero goal nothing changes
    tl = standing()
    assert planner.update(tl, 10, (0.0, 0.0, 0.0), N) == 2
    assert snapshot(tl.steps) == feet


def test_start_before_a_plan_started():
    # feet plan whose initial double support would only start at tick 5; goal given at tick 2
    tl = Timeline.from_plan(FootstepPlan((Footstep('left', 0.0, 0.05),
                                          Footstep('right', 0.0, -0.05, 0.0, 0.4)), 0.5), T, GAIT)
    VelocityPlanner(GAIT, T).update(tl, 2, (0.05, 0.0, 0.0), N)
    expected = [(D, 0, 1, 0, 4), (D, 0, 1, 3, 4), (S, 1, 1, 0, 0)]
    assert [tl.phase_at(k) for k in (2, 5, 6)] == expected
    assert [s.touchdown for s in tl.steps[:3]] == [1, 2, 10]
    validate_plan(as_plan(tl), GAIT, T)


def test_stop_brings_feet_side_by_side_and_ends():
    planner = VelocityPlanner(GAIT, T)
    tl = walk(planner, (0.08, 0.0, 0.3), 30)       # ticks 10..39
    k = 40
    target = tl.swing_target(k)
    kept = snapshot(tl.steps[:target + 1])
    planner.update(tl, k, (0.0, 0.0, 0.0), N)
    assert snapshot(tl.steps[:target + 1]) == kept
    assert len(tl.steps) == target + 2                  # one final step
    r, dyaw = relative(tl.steps, len(tl.steps) - 1)
    sign = 1.0 if tl.steps[-1].side == 'left' else -1.0
    np.testing.assert_allclose(r, [0.0, sign * 0.1], atol=1e-12)
    assert dyaw == 0.0
    end = tl.end_tick()
    assert end == tl.steps[-1].touchdown + 2
    tl = walk(planner, (0.0, 0.0, 0.0), end + 5 - k, tl, start=k)
    assert tl.standing(end) and not tl.standing(end - 1)
    assert len(tl.steps) == target + 2                  # nothing added once stopped
    np.testing.assert_array_equal(reference_velocity(tl, end, N, (0.0, 0.0, 0.0)), 0.0)


def test_stop_when_swing_target_already_closes_the_feet():
    planner = VelocityPlanner(GAIT, T)
    tl = walk(planner, (0.0, 0.0, 0.0), 1)
    assert len(tl.steps) == 2
    tl = walk(planner, (0.05, 0.0, 0.0), 3)          # ticks 10..12, swing target step 2
    planner.update(tl, 13, (0.0, 0.0, 0.0), N)
    assert len(tl.steps) == 4
    planner.update(tl, 20, (0.0, 0.0, 0.0), N)       # now heading to the final step 3
    assert len(tl.steps) == 4


def test_goal_change_keeps_landed_steps_and_swing_target():
    planner = VelocityPlanner(GAIT, T)
    tl = walk(planner, (0.06, 0.0, 0.0), 25)        # ticks 10..34
    k = 35
    target = tl.swing_target(k)
    assert tl.steps[target].touchdown > k and tl.steps[target - 1].touchdown <= k
    kept = snapshot(tl.steps[:target + 1])
    old_next = tl.steps[target + 1].ref.copy()
    first = planner.update(tl, k, (-0.03, 0.0, -0.4), N)
    assert first == target + 1
    assert snapshot(tl.steps[:target + 1]) == kept
    new_next = tl.steps[target + 1]
    assert not np.allclose(new_next.ref, old_next)
    r, dyaw = relative(tl.steps, target + 1)
    assert r[0] < 0.0 and dyaw == pytest.approx(-0.24)
    validate_plan(as_plan(tl), GAIT, T)


def test_update_is_idempotent_and_follows_adapted_swing_target():
    planner = VelocityPlanner(GAIT, T)
    tl = walk(planner, (0.05, 0.0, 0.0), 12)
    before = snapshot(tl.steps)
    planner.update(tl, 21, (0.05, 0.0, 0.0), N)
    assert snapshot(tl.steps) == before
    target = tl.swing_target(21)
    version = tl.version
    tl.set_adapted(target, tl.steps[target].actual + np.array([0.01, 0.005]))
    assert tl.version != version
    planner.update(tl, 21, (0.05, 0.0, 0.0), N)
    d = tl.steps[target + 1].actual - tl.steps[target].actual
    assert d[0] == pytest.approx(0.03)


def test_reference_velocity_rotates_goal_by_heading():
    planner = VelocityPlanner(GAIT, T)
    tl = walk(planner, (0.05, 0.02, 0.3), 30)
    k = 40
    ref = reference_velocity(tl, k, N, planner.achievable_goal((0.05, 0.02, 0.3)))
    assert ref.shape == (N, 2)
    np.testing.assert_allclose(np.linalg.norm(ref, axis=1), math.hypot(0.05, 0.02))
    for j in range(N):
        h = tl.headings(k + 1 + j, 1)[0]
        c, s = math.cos(h), math.sin(h)
        np.testing.assert_allclose(ref[j], [0.05 * c - 0.02 * s, 0.05 * s + 0.02 * c])
    headings = tl.headings(k, N)
    assert np.all(np.diff(headings) > 0)              # turning left, smoothly
    # heading at a touch-down is the mean yaw of the two feet
    i = tl.swing_target(k)
    td = tl.steps[i].touchdown
    assert tl.headings(td, 1)[0] == pytest.approx((tl.steps[i].yaw + tl.steps[i - 1].yaw) / 2)
    # the function uses the goal as given; clamped by the planner it follows the steps
    raw = reference_velocity(tl, k, N, (1.0, 0.0, 0.0))
    np.testing.assert_allclose(np.linalg.norm(raw, axis=1), 1.0)
    clamped = reference_velocity(tl, k, N, planner.achievable_goal((1.0, 0.0, 0.0)))
    np.testing.assert_allclose(np.linalg.norm(clamped, axis=1), 0.1)


def test_reference_velocity_zero_when_standing():
    tl = standing()
    ref = reference_velocity(tl, 10, N, (0.05, 0.0, 0.0))
    np.testing.assert_array_equal(ref, 0.0)


@pytest.mark.parametrize('goal', [(float('nan'), 0.0, 0.0), (0.1, 0.0), 'fast', (0, 0, None)])
def test_bad_goal_raises(goal):
    planner = VelocityPlanner(GAIT, T)
    tl = standing()
    before = snapshot(tl.steps)
    with pytest.raises(StateError):
        planner.update(tl, 10, goal, N)
    assert snapshot(tl.steps) == before


def test_non_default_timing():
    gait = GaitParams(single_support_duration=0.5, double_support_duration=0.3,
                      initial_double_support_duration=0.2)
    planner = VelocityPlanner(gait, T)
    tl = Timeline.from_plan(FootstepPlan((Footstep('left', 0.0, 0.05),
                                          Footstep('right', 0.0, -0.05, 0.0, 0.2, 0.5)), 0.0),
                            T, gait)
    planner.update(tl, 5, (0.05, 0.0, 0.0), N)
    assert tl.phase_at(5) == (D, 0, 1, 0, 2)
    assert tl.phase_at(7) == (S, 1, 1, 0, 0)
    tds = [s.touchdown for s in tl.steps[2:]]
    assert tds[0] == 5 + 2 + 5
    assert np.all(np.diff(tds) == 8)
    np.testing.assert_allclose(np.diff([s.actual[0] for s in tl.steps[2:]]), 0.05 * 0.8)


def test_config_checks():
    from walking_mpc.exceptions import ConfigError
    with pytest.raises(ConfigError):
        VelocityPlanner(GaitParams(single_support_duration=0.45), T)


def test_regeneration_cache_never_mixes_timelines():
    """The planner's cache key is the timeline's version: never reused by another timeline."""
    goal = (0.05, 0.0, 0.1)
    shared = VelocityPlanner(GAIT, T)
    for x in (0.0, 0.5, 0.0, 1.0):
        tl = walk(shared, goal, 12, standing(x=x))
        copy = tl.copy()
        shared.update(tl, 22, goal, N)
        # the same walk with a planner of its own (no cache from other timelines)
        alone = walk(VelocityPlanner(GAIT, T), goal, 12, standing(x=x))
        alone_copy = alone.copy()
        VelocityPlanner(GAIT, T).update(alone, 22, goal, N)
        assert snapshot(tl.steps) == snapshot(alone.steps)
        assert snapshot(copy.steps) == snapshot(alone_copy.steps)
        # a copy changed apart from its original is regenerated from its own feet
        target = copy.swing_target(22)
        copy.set_adapted(target, copy.steps[target].actual + np.array([0.01, 0.0]))
        shared.update(copy, 22, goal, N)
        # (next_step is translation-equivariant: the next reference moves with the target)
        np.testing.assert_allclose(copy.steps[target + 1].ref,
                                   tl.steps[target + 1].ref + [0.01, 0.0, 0.0], atol=1e-12)
