# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Plan plausibility (:mod:`walking_mpc.plausibility`) and the stand-still plan, without ROS.

The plans of real walks (simulate, with and without a recoverable push) pass; copies with one
value moved past a bound fail with that bound named, whatever sample it is in within the
checked horizon, and pass beyond it; a falling walk is caught before the MPC's own fall
detection. The distances are recomputed here from the numbers put in.
"""
import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import WalkingConfig
from walking_mpc.plausibility import check_plan, PlanLimits
from walking_mpc.simulation import Push, simulate

LIMITS = PlanLimits()
T = 0.1


def _config(formulation):
    base = WalkingConfig()
    return dataclasses.replace(base, mpc=dataclasses.replace(base.mpc, formulation=formulation))


def _copy(res):
    steps = [dataclasses.replace(s, actual=np.array(s.actual, dtype=float))
             for s in res.plan.footsteps]
    return SimpleNamespace(com=np.array(res.plan.com), zmp=np.array(res.plan.zmp),
                           jerk=np.array(res.plan.jerk), footsteps=steps)


@pytest.fixture(scope='module')
def walk():
    return simulate(_config('l1'), velocity_goal=(0.08, 0.0, 0.0), duration=4.0)


def test_the_defaults_are_documented():
    assert (LIMITS.horizon, LIMITS.max_com_distance, LIMITS.max_com_velocity,
            LIMITS.max_step_distance) == (0.3, 0.5, 2.0, 0.5)


@pytest.mark.parametrize('formulation,push', [('l1', None), ('l1', Push(0.0, 1.2, 0.4, 0.4)),
                                              ('l1', Push(0.0, 2.0, 2.1, 0.4)),
                                              ('bounded', Push(0.0, 1.5, 2.0, 0.4))])
def test_plans_of_walks_that_do_not_fall_are_plausible(formulation, push):
    log = simulate(_config(formulation), push=push)
    assert log.fall_time is None
    assert all(check_plan(r.plan, LIMITS, T) == '' for r in log.results)


def _ground(plan):
    return np.array([s.actual[:2] for s in sorted(plan.footsteps, key=lambda s: s.index)
                     if s.landed][-2:])


@pytest.mark.parametrize('sample,ahead', [(0, 0.6), (3, 0.6), (4, 0.6), (15, 0.6), (2, 0.45)])
def test_com_far_from_the_feet_is_caught_within_the_horizon(walk, sample, ahead):
    plan = _copy(walk.results[25])
    feet = _ground(plan)
    plan.com[sample, 0] = feet.mean(axis=0) + (ahead, 0.0)      # ahead of the feet
    distance = min(np.hypot(*(plan.com[sample, 0] - f)) for f in feet)
    reason = check_plan(plan, LIMITS, T)
    caught = bool(sample <= 3 and distance > 0.5)                # horizon 0.3 s = 3 samples
    assert bool(reason) is caught, (reason, distance)
    if caught:
        assert 'max_com_distance' in reason and f'+{sample * T:.1f} s' in reason
        assert f'{distance:.3f} m from the feet' in reason


@pytest.mark.parametrize('sample,caught', [(1, True), (3, True), (5, False)])
def test_com_too_fast_is_caught_within_the_horizon(walk, sample, caught):
    plan = _copy(walk.results[25])
    plan.com[sample, 1] = (1.5, -1.4)                         # |v| = 2.05 m/s
    reason = check_plan(plan, LIMITS, T)
    assert bool(reason) is caught, reason
    if caught:
        assert 'max_com_velocity' in reason and '2.052 m/s' in reason


def test_footsteps_too_far_apart_or_not_finite_are_caught(walk):
    plan = _copy(walk.results[25])
    steps = sorted(plan.footsteps, key=lambda s: s.index)
    last = steps[-1]
    last.actual[:2] = steps[-2].actual[:2] + (0.3, 0.41)       # 0.508 m from the previous
    reason = check_plan(plan, LIMITS, T)
    assert 'max_step_distance' in reason and '0.508 m' in reason, reason
    last.actual[:2] = steps[-2].actual[:2] + (0.3, 0.39)       # 0.492 m
    assert check_plan(plan, LIMITS, T) == ''
    last.actual[0] = float('nan')
    assert check_plan(plan, LIMITS, T) == 'footsteps not finite'
    plan = _copy(walk.results[25])
    plan.com[15, 2, 0] = float('inf')                        # anywhere in the rollout
    assert check_plan(plan, LIMITS, T) == 'CoM not finite'


def test_the_tail_of_the_rollout_is_not_bounded(walk):
    """Beyond the horizon only finiteness counts: pushed walks that recover diverge there."""
    plan = _copy(walk.results[25])
    plan.com[15, 1] = (600.0, -300.0)
    plan.com[10, 0] += 50.0
    assert check_plan(plan, LIMITS, T) == ''


def test_a_falling_walk_is_caught_before_the_mpc_says_fallen():
    log = simulate(_config('l1'), push=Push(0.0, 3.0, 2.0, 0.4))
    assert log.fall_time is not None
    flags = [bool(check_plan(r.plan, LIMITS, T)) for r in log.results]
    first = flags.index(True)
    assert log.results[first].plan.time < log.fall_time
    assert all(flags[first:])


def test_stand_still_replaces_the_tick_by_rest_above_the_feet():
    mpc = WalkingMpc(_config('l1'))
    mpc.set_velocity_goal(0.08, 0.0, 0.0)
    state = None
    for k in range(24):
        res = mpc.step(state, tick=k)
        state = None                           # open loop on the prediction
    standing = mpc.stand_still(23)
    assert standing.plan.tick == 23 and mpc.tick == 24
    assert mpc.velocity_goal is None
    feet = _ground(standing.plan)
    np.testing.assert_allclose(standing.plan.com[0, 0], feet.mean(axis=0), atol=1e-12)
    np.testing.assert_allclose(standing.plan.com[0, 1:], 0.0, atol=1e-12)
    assert not any(not s.landed for s in standing.plan.footsteps)  # no step planned any more
    assert check_plan(standing.plan, LIMITS, T) == ''
    # the prediction follows the published plan, and the next ticks keep standing
    np.testing.assert_allclose(mpc.predicted_state(24), standing.plan.com[1], atol=1e-9)
    nxt = mpc.step(None, tick=24)
    assert np.hypot(*(nxt.plan.com[-1, 0] - feet.mean(axis=0))) < 1e-3
    assert res.plan.tick == 23
