# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Every cache of the core against a cache-free build: the differential harness (issue 22).

Random sequences of public operations (ticks with pushes, skipped ticks, replans with the
same and other numbers of steps and timings, velocity goals, ``reinitialise``,
``update_config``, ``restore``) drive two MPCs with the same inputs: one as used
(``caching=True``) and one that builds every window, phase table, row, polygon, hull and
Hessian from scratch each tick (``caching=False``). Their plans and reports must agree sample
by sample. The harness is shown to fail on a wrong cache key (the phase-table key without the
timing, the mutant of issue 22).
"""
import numpy as np
import pytest

from walking_mpc.exceptions import WalkingMpcError
from walking_mpc.footsteps import Footstep, FootstepPlan, straight_plan
from walking_mpc.lipm import integrate
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import WalkingConfig

# Both MPCs solve the same QPs; the cache-free one hands DAQP a new Hessian version every
# tick (a new factorisation), so they agree to the solver's precision on the ZMP-variable
# Hessian (cond 1.3e8: 1e-9 m a solve), which the open-loop ticks (state None: each MPC's
# own prediction) carry on. Measured: at most 2.5e-7 m over 30 sequences of 90 operations
# (seeds 1-6, five formulations); a wrong key gives millimetres (the mutant below).
TOL = 1e-6          # [m], as bounded = jerk (test_problem.py)
TOL_BOUND = 1e-4    # relative, Section V-E bounds: H Z* + g amplifies Z differences


def _plan_from(mpc: WalkingMpc, rng: np.random.Generator, n_steps: int | None = None,
               timing=None) -> FootstepPlan:
    """A plan that connects to the timeline's kept feet: same or new length and timing."""
    tl = mpc.timeline
    steps = tl.steps
    kept = [i for i, s in enumerate(steps) if s.landed or s.touchdown <= mpc.tick]
    k = max(kept[-1], 1)
    a, b = steps[k - 1], steps[k]
    future = len(steps) - 1 - k
    T = mpc.T
    # the plan in force: its length and the timing of its next step
    current = (steps[-1].ss_ticks * T, steps[-1].ds_ticks * T) if future else (0.4, 0.2)
    mode = int(rng.integers(3))     # same length and timing / same length, other timing / other
    if n_steps is None:
        n_steps = future if mode < 2 else int(rng.choice([future + 2, 3, 6]))
    if timing is None:
        timing = current if mode == 0 else (float(rng.choice([0.3, 0.4, 0.5])),
                                            float(rng.choice([0.1, 0.2, 0.3])))
    n = max(n_steps, 1)
    gait = mpc.config.gait
    ss, ds = timing
    yaw = float(b.ref[2])
    heading = np.array([np.cos(yaw), np.sin(yaw)])
    normal = np.array([-heading[1], heading[0]])
    mid = 0.5 * (a.actual + b.actual)
    length = float(rng.choice([0.0, 0.03, 0.05]))
    out = [Footstep(a.side, *a.actual, float(a.ref[2])),
           Footstep(b.side, *b.actual, float(b.ref[2]))]
    side = a.side
    for i in range(1, n + 1):
        sign = 1.0 if side == 'left' else -1.0
        last = i == n
        pos = mid + (length * i if not last else length * (i - 1)) * heading + \
            sign * 0.5 * gait.step_width * normal
        out.append(Footstep(side, *pos, yaw, ds_duration=ds, ss_duration=ss))
        side = 'right' if side == 'left' else 'left'
    return FootstepPlan(tuple(out), mpc.time, gait.frame_id)


def _compare(a, b, where: str) -> float:
    """Largest plan difference [m] of two results; the report fields must agree."""
    pa, pb, ra, rb = a.plan, b.plan, a.report, b.report
    assert (ra.found, ra.diverging, ra.fallen) == (rb.found, rb.diverging, rb.fallen), where
    for x, y in ((ra.xi_bound_l1, rb.xi_bound_l1), (ra.xi_bound_linf, rb.xi_bound_linf)):
        assert np.isnan(x) == np.isnan(y), where
        if not np.isnan(x):
            assert abs(x - y) <= TOL_BOUND * max(1.0, abs(x)), (where, x, y)
    fa = np.array([f.actual for f in pa.footsteps])
    fb = np.array([f.actual for f in pb.footsteps])
    assert fa.shape == fb.shape, where
    return max(float(np.max(np.abs(pa.zmp - pb.zmp))), float(np.max(np.abs(pa.com - pb.com))),
               float(np.max(np.abs(fa - fb), initial=0.0)),
               abs(ra.capture_point_error - rb.capture_point_error))


def run_pair(formulation: str, seed: int, n_ops: int = 90, cached=None) -> float:
    """
    Drive a cached and a cache-free MPC through the same random operations.

    :param cached: Optional function applied to the cached MPC after construction (a mutant).
    :return: The largest plan difference [m] over the sequence.
    """
    rng = np.random.default_rng(seed)
    config = WalkingConfig().replace(mpc={'formulation': formulation,
                                          'ff_mode': str(rng.choice(['theta', 'hull',
                                                                     'two_theta']))})
    plan = straight_plan(8, 0.04, config.gait, yaw_rate=float(rng.choice([0.0, 0.15])))
    mpcs = [WalkingMpc(config, plan), WalkingMpc(config, plan, caching=False)]
    if cached is not None:
        cached(mpcs[0])
    T = config.mpc.sampling_period
    state, worst = None, 0.0
    for op in range(n_ops):
        u = rng.random()
        where = f'{formulation} seed {seed} op {op}'
        if u < 0.1 and mpcs[0].tick > 0:
            new = _plan_from(mpcs[0], rng)
            errors = []
            for m in mpcs:
                try:
                    m.set_plan(new)
                    errors.append(None)
                except WalkingMpcError as exc:
                    errors.append(str(exc))
            assert errors[0] == errors[1], where
            continue
        if u < 0.14:
            goal = (float(rng.uniform(-0.05, 0.1)), float(rng.uniform(-0.05, 0.05)),
                    float(rng.uniform(-0.2, 0.2)))
            for m in mpcs:
                m.set_velocity_goal(*goal)
            continue
        if u < 0.17 and state is not None:
            for m in mpcs:
                m.reinitialise(state)
            continue
        if u < 0.21:
            change = {'mpc': {'formulation': str(rng.choice(['bounded', 'l1', 'linf', 'l2'])),
                              'ff_mode': str(rng.choice(['theta', 'hull', 'two_theta']))},
                      'penalty': {'l1_xi': float(rng.choice([1000.0, 4000.0]))}}
            cfg = mpcs[0].config.replace(**change)
            for m in mpcs:
                m.update_config(cfg)
            continue
        if u < 0.24 and mpcs[0].tick > 0:
            timeline, tick = mpcs[0].timeline.copy(), mpcs[0].tick
            for m in mpcs:
                m.restore(timeline, tick)
            continue
        skip = int(rng.integers(2, 5)) if u < 0.32 else 0
        if skip:            # late ticks: the state of a skipped-to sample is the prediction
            state = None
        tick = mpcs[0].tick + skip
        results = [m.step(state, tick=tick) for m in mpcs]
        worst = max(worst, _compare(*results, where))
        res = results[0]
        if res.report.diverging:    # pushed too hard: both start again standing
            rest = mpcs[0].rest_state()
            for m in mpcs:
                m.reinitialise(rest)
            state = None
            continue
        push = None
        if rng.random() < 0.2:
            push = rng.normal(0.0, 0.3, 2)           # [m/s^2]: about 1.6 N on NAO
        state = integrate(res.plan.com[0], res.plan.jerk[0], T, push)
    return worst


@pytest.mark.parametrize('formulation', ['bounded', 'jerk', 'l2', 'l1', 'linf'])
@pytest.mark.parametrize('seed', [1, 2, 3])
def test_cached_and_cache_free_mpcs_give_the_same_plans(formulation, seed):
    assert run_pair(formulation, seed) <= TOL


def test_the_harness_fails_a_phase_table_keyed_without_the_timing():
    """The mutant of issue 22: key (len(steps),) survives a replan of the same length."""
    def mutant(mpc):
        mpc._windows.timing_key = lambda steps: (len(steps),)

    config = WalkingConfig()
    plan = straight_plan(8, 0.04, config.gait)
    for caching_mutant in (False, True):
        mpcs = [WalkingMpc(config, plan), WalkingMpc(config, plan, caching=False)]
        if caching_mutant:
            mutant(mpcs[0])
        rng = np.random.default_rng(0)
        worst, state = 0.0, None
        for k in range(40):
            if k == 12:     # same number of steps, another timing
                future = len(mpcs[0].timeline.steps) - 1 - max(
                    i for i, s in enumerate(mpcs[0].timeline.steps)
                    if s.landed or s.touchdown <= mpcs[0].tick)
                new = _plan_from(mpcs[0], rng, n_steps=future, timing=(0.3, 0.1))
                for m in mpcs:
                    m.set_plan(new)
            results = [m.step(state) for m in mpcs]
            try:
                worst = max(worst, _compare(*results, f'tick {k}'))
            except AssertionError:
                worst = np.inf
            state = integrate(results[0].plan.com[0], results[0].plan.jerk[0], 0.1)
        assert (worst > 1e-3) if caching_mutant else (worst <= TOL), (caching_mutant, worst)


def test_the_cache_free_build_keeps_nothing_between_ticks():
    """caching=False: no memo holds an entry after a walk (so it is really a fresh build)."""
    config = WalkingConfig().replace(mpc={'formulation': 'l1'})
    mpc = WalkingMpc(config, straight_plan(6, 0.04, config.gait, yaw_rate=0.1), caching=False)
    for _ in range(30):
        mpc.step()
    memos = [mpc._supports.ff, mpc.formulation.cache.ff_rows, mpc.formulation.cache.rectangles,
             mpc.formulation.cache.zones, mpc.formulation._objectives, mpc.fixed_feet._boxes]
    assert all(len(m) == 0 for m in memos)
    assert not mpc._supports._hulls and not mpc._windows._keys and not mpc._windows._steps
