# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""Ticks driven by the caller's clock: late and skipped samples, falls, re-initialisation."""
import numpy as np
import pytest

from walking_mpc.exceptions import TickError
from walking_mpc.footsteps import straight_plan
from walking_mpc.lipm import integrate
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import WalkingConfig
from walking_mpc.simulation import Push, plant_step, simulate

N_TICKS = 90
GAP_AT = (21, 37, 55)       # ticks after which the next ``gap`` samples are not solved


def closed_loop(formulation, gap=0, velocity=False):
    """
    Walk on an exact LIPM plant; after the ticks of GAP_AT, ``gap`` samples are skipped.

    During a skipped sample the plant keeps following the last plan (its next jerks), as a
    robot does when its generator misses a period. Returns the plant states per sample, the
    results per solved tick and the generator.
    """
    cfg = WalkingConfig().replace(mpc={'formulation': formulation})
    T = cfg.mpc.sampling_period
    mpc = WalkingMpc(cfg, None if velocity else straight_plan(10, 0.04, cfg.gait))
    if velocity:
        mpc.set_velocity_goal(0.08, 0.0, 0.1)
    state = mpc.rest_state()
    states, results, phases = {}, {}, {}
    k = 0
    while k < N_TICKS:
        res = mpc.step(state, tick=k)
        results[k] = res
        phases[k] = mpc.timeline.phase_at(k)
        skip = gap if k in GAP_AT else 0
        for j in range(1 + skip):
            states[k + j] = state.copy()
            state = integrate(state, res.plan.jerk[j], T)
        k += 1 + skip
    return states, results, phases, mpc


def steps_of(mpc):
    return [(s.side, s.touchdown, s.landed) for s in mpc.timeline.steps]


@pytest.mark.parametrize('velocity', [False, True], ids=['footsteps', 'velocity'])
@pytest.mark.parametrize('formulation', ['bounded', 'l1'])
def test_skipped_samples_walk_like_the_gap_free_run(formulation, velocity):
    ref_states, ref_results, ref_phases, ref = closed_loop(formulation, 0, velocity)
    for gap in range(1, 6):
        states, results, phases, mpc = closed_loop(formulation, gap, velocity)
        # every solved tick is the sample of the clock, with the same phase and support
        for k, res in results.items():
            assert res.plan.tick == k and res.plan.time == pytest.approx(k * mpc.T)
            assert phases[k] == ref_phases[k]
            assert res.report.skipped == (gap if k - gap - 1 in GAP_AT else 0)
        # the steps landed at the same samples, at the same positions
        assert steps_of(mpc) == steps_of(ref)
        for a, b in zip(mpc.timeline.steps, ref.timeline.steps):
            np.testing.assert_allclose(a.actual, b.actual, atol=1e-6)
        # the CoM stays on the gap-free walk (receding horizon: not identical, close)
        err = max(np.max(np.abs(states[k][0] - ref_states[k][0])) for k in ref_states)
        assert err < 2e-3, (gap, err)
        assert not any(r.report.diverging or r.report.fallback for r in results.values())


def test_open_loop_after_a_gap_predicts_the_plant_at_the_clock_sample():
    cfg = WalkingConfig()
    T = cfg.mpc.sampling_period
    mpc = WalkingMpc(cfg, straight_plan(6, 0.04, cfg.gait))
    state = mpc.rest_state()
    for k in range(8):
        res = mpc.step(state, tick=k)
        state = integrate(state, res.plan.jerk[0], T)
    # the plant follows the last plan for 4 samples while the generator is silent
    plant = state
    for j in range(1, 4):
        plant = integrate(plant, res.plan.jerk[j], T)
    late = mpc.step(None, tick=11)
    np.testing.assert_allclose(late.plan.com[0], plant, atol=1e-12)
    assert late.report.skipped == 3
    # and by time: state_at interpolates the same piecewise-constant jerk
    np.testing.assert_allclose(mpc.state_at(11.5 * T),
                               integrate(late.plan.com[0], late.plan.jerk[0], 0.5 * T), atol=1e-12)


def test_tick_at_maps_a_late_time_to_its_sample_and_ticks_only_go_forward():
    mpc = WalkingMpc(WalkingConfig())
    T = mpc.T
    assert [mpc.tick_at(t) for t in (0.0, 0.99 * T, T, 2.5 * T, 3 * T - 1e-12)] == [0, 0, 1, 2, 3]
    mpc.step(None, tick=3)
    before = (mpc.tick, steps_of(mpc))
    with pytest.raises(TickError):
        mpc.step(None, tick=3)
    with pytest.raises(TickError):
        mpc.step(None, tick=1)
    assert (mpc.tick, steps_of(mpc)) == before
    assert mpc.step(None).plan.tick == 4


def test_a_push_no_step_absorbs_is_a_fall_after_fall_timeout_and_no_step_follows():
    cfg = WalkingConfig().replace(mpc={'formulation': 'bounded', 'fall_timeout': 0.5})
    T, mass = cfg.mpc.sampling_period, cfg.lipm.mass
    mpc = WalkingMpc(cfg, straight_plan(10, 0.04, cfg.gait))
    push = Push(0.0, 5.0, 0.4, 0.4)
    state = mpc.rest_state()
    first_diverging = fallen_at = None
    for k in range(40):
        res = mpc.step(state, tick=k)
        if res.report.diverging and first_diverging is None:
            first_diverging = k
        if res.report.fallen and fallen_at is None:
            fallen_at = k
            landed = [s.landed for s in mpc.timeline.steps]
        state = plant_step(state, res.plan.jerk[0], k * T, T, push, mass)
        if np.max(np.abs(state)) > 50.0:
            break
    assert first_diverging is not None and fallen_at == first_diverging + 5
    # from the fall on: the feet not landed were dropped, nothing lands any more, the
    # velocity goal is ignored while down
    assert all(landed) and [s.landed for s in mpc.timeline.steps] == landed
    mpc.set_velocity_goal(0.1, 0.0, 0.0)
    assert mpc.step(state).report.fallen and [s.landed for s in mpc.timeline.steps] == landed
    # fall_timeout 0: diverging is reported, never a fall
    never = WalkingMpc(cfg.replace(mpc={'fall_timeout': 0.0}), straight_plan(10, 0.04, cfg.gait))
    state = never.rest_state()
    for k in range(15):
        res = never.step(state, tick=k)
        assert not res.report.fallen
        state = plant_step(state, res.plan.jerk[0], k * T, T, push, mass)
    assert res.report.diverging


def test_reinitialise_stands_with_the_feet_under_the_measured_com():
    cfg = WalkingConfig()
    mpc = WalkingMpc(cfg, straight_plan(10, 0.04, cfg.gait))
    for k in range(12):
        mpc.step(None, tick=k)
    state = np.zeros((3, 2))
    state[0] = (1.5, -0.7)
    mpc.reinitialise(state, tick=20)
    steps = mpc.timeline.steps
    assert len(steps) == 2 and all(s.landed for s in steps)
    mid = 0.5 * (steps[0].actual + steps[1].actual)
    np.testing.assert_allclose(mid, state[0], atol=1e-12)
    assert np.hypot(*(steps[0].actual - steps[1].actual)) == pytest.approx(cfg.gait.step_width)
    res = mpc.step(state, tick=20)
    assert res.report.found and not res.report.diverging and res.plan.tick == 20
    np.testing.assert_allclose(res.plan.zmp_now, state[0], atol=1e-12)


def test_simulate_reports_a_fall_instead_of_raising():
    cfg = WalkingConfig().replace(mpc={'formulation': 'bounded'})
    log = simulate(cfg, push=Push(0.0, 3.0, 0.4, 0.4))
    s = log.summary()
    assert s['fallen'] and s['diverged']
    assert s['fall_time'] == pytest.approx(s['first_divergence_at'] + cfg.mpc.fall_timeout)
    ok = simulate(cfg.replace(mpc={'formulation': 'l1'}), push=Push(0.0, 1.0, 0.4, 0.4))
    assert not ok.summary()['fallen'] and ok.summary()['fall_time'] is None


def test_advance_state_takes_the_jerk_of_the_plan_in_force_at_each_time():
    cfg = WalkingConfig()
    T = cfg.mpc.sampling_period
    mpc = WalkingMpc(cfg, straight_plan(6, 0.04, cfg.gait))
    state = mpc.rest_state()
    plans = []
    for k in range(12):
        res = mpc.step(state, tick=k)
        plans.append(res)
        state = integrate(state, res.plan.jerk[0], T)
    # from 9.5 T to 11.25 T: plan 9's first jerk, plan 10's, then plan 11's
    x0 = mpc.state_at(9.5 * T)
    expected = integrate(integrate(integrate(x0, plans[9].plan.jerk[0], 0.5 * T),
                                   plans[10].plan.jerk[0], T), plans[11].plan.jerk[0], 0.25 * T)
    np.testing.assert_allclose(mpc.advance_state(x0, 9.5 * T, 11.25 * T), expected, atol=1e-12)
    np.testing.assert_allclose(mpc.advance_state(expected, 11.25 * T, 9.5 * T), x0, atol=1e-12)
    # a sample solved again replaces its plan
    again = mpc.step(plans[11].plan.com[0] + 1e-3, tick=11, replace=True)
    assert again.plan.tick == 11 and mpc.tick == 12
    np.testing.assert_allclose(mpc.state_at(11 * T), plans[11].plan.com[0] + 1e-3, atol=1e-12)
    with pytest.raises(TickError):
        mpc.step(None, tick=10, replace=True)
