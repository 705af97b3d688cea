# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Step timing adaptation (``mpc.step_timing``) and sagittal / crossing-free foot repositioning on
the LIPM loop; the timeline's retiming; the swing trajectory's re-timing mid-swing.

The checks of the minimum swing time and of the legs not crossing are written here from the
logged footsteps (touch-down times, positions) and the configuration's numbers, apart from the
code that builds the candidates and the safety-zone rows.
"""
import math

import numpy as np
import pytest

from walking_mpc.exceptions import ConfigError, PlanError
from walking_mpc.footsteps import straight_plan
from walking_mpc.footsteps.timeline import Timeline
from walking_mpc.ik.swing import SoleScheduler, StepTarget, SwingTrajectory, xyzyaw_to_pose
from walking_mpc.params import WalkingConfig
from walking_mpc.simulation import Push, simulate

# the finding of the last session: l1 lost this backward push (the feet moved back to the
# safety-zone limit and the walk diverged); measured: fixed-timing l1 survives it up to
# 1.0 N, with step timing up to 1.8 N
BACKWARD = Push(-1.5, 0.0, 3.0, 0.4)


def _config(formulation='l1', timing=False):
    return WalkingConfig().replace(mpc={'formulation': formulation, 'step_timing': timing})


def _walk(formulation='l1', timing=False, push=None, duration=8.0):
    cfg = _config(formulation, timing)
    return simulate(cfg, straight_plan(10, 0.04, cfg.gait), duration=duration, push=push)


def _survived(log, duration=8.0):
    return log.fall_time is None and len(log.samples) == int(round(duration / 0.1))


def swing_durations(log):
    """Lift-off to touch-down of every step after the initial feet, from the logged footsteps."""
    T = log.config.mpc.sampling_period
    steps = [f for f in log.footsteps if f['touchdown_time'] is not None]
    out = []
    for prev, step in zip(steps, steps[1:]):
        if not step['landed'] or prev['index'] < 1:
            continue
        ds = log.config.gait.initial_double_support_duration if prev['index'] == 1 else \
            log.config.gait.double_support_duration
        out.append(step['touchdown_time'] - (prev['touchdown_time'] + ds))
    assert all(math.isfinite(d) for d in out) and T > 0
    return out


def legs_cross(log) -> list:
    """
    Consecutive steps whose lateral offset leaves the side of the swing leg (straight walk).

    A left step must be at least step_width - inner to the left of the right step before it
    (and mirrored): the safety zone (13) d_f = (front, outer, back, inner) of the config.
    """
    gait = log.config.gait
    inner = gait.safety_zone[3]
    bad = []
    steps = log.footsteps
    for prev, step in zip(steps, steps[1:]):
        dy = step['actual'][1] - prev['actual'][1]
        side = 1.0 if step['side'] == 'left' else -1.0
        if side * dy < gait.step_width - inner - 1e-6:
            bad.append((prev['index'], step['index'], dy))
    return bad


# ---------------------------------------------------------------------- unpushed walk
@pytest.mark.parametrize('formulation', ['bounded', 'l1', 'linf'])
def test_timing_leaves_the_unpushed_walk_unchanged(formulation):
    a = _walk(formulation, False)
    b = _walk(formulation, True)
    assert len(a.samples) == len(b.samples)
    np.testing.assert_allclose([s['com'] for s in b.samples], [s['com'] for s in a.samples],
                               atol=1e-9, rtol=0)
    for fa, fb in zip(a.footsteps, b.footsteps):
        assert fa['touchdown_time'] == fb['touchdown_time']
        np.testing.assert_allclose(fb['actual'], fa['actual'], atol=1e-9, rtol=0)
    assert not any(t['step_timing'] for t in b.ticks)


# ---------------------------------------------------------------------- the backward push
def test_backward_push_lost_by_fixed_timing_is_saved_with_timing():
    fixed = _walk('l1', False, BACKWARD)
    timed = _walk('l1', True, BACKWARD)
    assert not _survived(fixed)           # negative control: the paper's timing loses it
    assert _survived(timed)
    retimed = [t for t in timed.ticks if t['step_timing']]
    assert retimed, 'the walk was saved without retiming a step'
    # a backward push moves a foot backwards (sagittal repositioning)
    assert min(f['actual'][0] - f['ref'][0] for f in timed.footsteps) < -0.02
    # ... and the shortened swing respects NAO's minimum swing time (separate check)
    durations = swing_durations(timed)
    assert min(durations) >= timed.config.mpc.min_swing_duration - 1e-9
    assert min(durations) < timed.config.gait.single_support_duration - 1e-9
    assert not legs_cross(timed)


@pytest.mark.parametrize('fy', [9.0, -9.0])
def test_late_lateral_push_lost_by_l1_is_survived_with_timing(fy):
    """Mid-swing (0.1 s after lift-off) towards the swing foot's side, 9 N for 0.1 s.

    Measured by the LIPM push map: l1 survives at most 5.0 N there, l1 + timing 13.25 N.
    """
    t0 = 2.9 if fy > 0 else 2.3          # swing of the left foot (fy > 0) or of the right
    push = Push(0.0, fy, t0, 0.1)
    fixed = _walk('l1', False, push)
    timed = _walk('l1', True, push)
    assert not _survived(fixed)
    assert _survived(timed)
    assert any(t['step_timing'] for t in timed.ticks)
    assert min(swing_durations(timed)) >= timed.config.mpc.min_swing_duration - 1e-9
    assert not legs_cross(timed)


def test_minimum_swing_time_is_respected_when_raised():
    cfg = _config('l1', True).replace(mpc={'min_swing_duration': 0.3})
    log = simulate(cfg, straight_plan(10, 0.04, cfg.gait), duration=8.0, push=BACKWARD)
    assert min(swing_durations(log)) >= 0.3 - 1e-9


def test_timing_parameters_are_validated():
    with pytest.raises(ConfigError):
        WalkingConfig().replace(mpc={'min_swing_duration': -0.1})
    with pytest.raises(ConfigError):
        WalkingConfig().replace(mpc={'step_timing': 1})
    with pytest.raises(ConfigError):
        WalkingConfig().replace(mpc={'timing_margin': -1.0})


# ---------------------------------------------------------------------- crossing-free steps
@pytest.mark.parametrize('formulation', ['l1', 'linf'])
@pytest.mark.parametrize('timing', [False, True])
@pytest.mark.parametrize('t0,fy', [(2.8, -6.0), (3.4, 6.0), (2.9, -12.0), (3.0, 12.0)])
def test_lateral_pushes_never_cross_the_legs(formulation, timing, t0, fy):
    """Pushes towards the stance side just after lift-off (where crossing would help)."""
    log = _walk(formulation, timing, Push(0.0, fy, t0, 0.1))
    assert not legs_cross(log)


# ---------------------------------------------------------------------- the timeline
def test_retime_shifts_every_later_touchdown_and_keeps_the_invariants():
    cfg = WalkingConfig()
    tl = Timeline.from_plan(straight_plan(6, 0.04, cfg.gait), 0.1, cfg.gait)
    tl.land(25)
    s = tl.last_landed(25)
    before = [st.touchdown for st in tl.steps]
    v = tl.version
    tl.retime(s, tl.steps[s].ss_ticks - 2)
    after = [st.touchdown for st in tl.steps]
    assert after[:s + 1] == before[:s + 1]
    assert all(a == b - 2 for a, b in zip(after[s + 1:], before[s + 1:]))
    assert tl.version != v
    for prev, st in zip(tl.steps[1:], tl.steps[2:]):
        assert st.touchdown == prev.touchdown + prev.ds_ticks + prev.ss_ticks
    with pytest.raises(PlanError):
        tl.retime(s - 1, 1)          # its successor has landed
    with pytest.raises(PlanError):
        tl.retime(s, -1)


# ---------------------------------------------------------------------- swing re-timing
def _finite_difference(swing, t, h=1e-5):
    p = [np.r_[swing.evaluate(x)[0].translation, 0.0] for x in (t - h, t, t + h)]
    return (p[2] - p[0]) / (2 * h), (p[2] - 2 * p[1] + p[0]) / (h * h)


def test_swing_retime_is_continuous_and_lands_at_the_new_time():
    start = xyzyaw_to_pose(np.array([0.0, 0.05, 0.0, 0.0]))
    target = xyzyaw_to_pose(np.array([0.04, 0.05, 0.0, 0.0]))
    sw = SwingTrajectory(start, target, 1.0, 1.4, 0.02)
    t = 1.15
    p0, v0, a0 = sw.evaluate(t)
    moved = xyzyaw_to_pose(np.array([-0.02, 0.07, 0.0, 0.0]))
    assert sw.retime(t, 1.3, moved)
    p1, v1, a1 = sw.evaluate(t)
    np.testing.assert_allclose(p1.translation, p0.translation, atol=1e-12)
    np.testing.assert_allclose(v1, v0, atol=1e-9)
    np.testing.assert_allclose(a1, a0, atol=1e-7)
    # the derivatives of the new trajectory are those it reports (finite differences)
    vf, af = _finite_difference(sw, 1.2)
    _, v, a = sw.evaluate(1.2)
    np.testing.assert_allclose(v[:3], vf[:3], atol=1e-5)
    np.testing.assert_allclose(a[:3], af[:3], atol=1e-2)
    p_end, v_end, _ = sw.evaluate(1.3)
    np.testing.assert_allclose(p_end.translation, [-0.02, 0.07, 0.0], atol=1e-12)
    _, v_before, _ = sw.evaluate(1.3 - 1e-7)
    assert np.abs(v_before).max() < 1e-4
    assert sw.t1 == 1.3
    assert not sw.retime(1.28, 1.29, moved)      # closer than min_duration: refused


def test_scheduler_retimes_a_running_swing_without_a_jump():
    sched = SoleScheduler(0.2, 0.02)
    home = {'left': xyzyaw_to_pose(np.array([0.0, 0.05, 0.0, 0.0])),
            'right': xyzyaw_to_pose(np.array([0.0, -0.05, 0.0, 0.0]))}

    def steps(td):
        return [StepTarget('right', home['right'], 0.0, 0.2),
                StepTarget('left', xyzyaw_to_pose(np.array([0.04, 0.05, 0.0, 0.0])), td, 0.2)]
    sched.set_steps(steps(0.6))
    poses = []
    for k in range(0, 60):
        t = k * 0.01
        if abs(t - 0.35) < 1e-9:
            sched.set_steps(steps(0.5))          # the MPC shortened the swing
        poses.append(sched.sample(t, home)['left'][0].translation.copy())
    poses = np.array(poses)
    jumps = np.abs(np.diff(poses, axis=0)).max()
    assert jumps < 0.004                          # no jump back to the stance pose
    np.testing.assert_allclose(poses[50], [0.04, 0.05, 0.0], atol=1e-9)
    assert sched.replans >= 1


def test_cached_and_cache_free_mpcs_agree_while_retiming():
    """The window and row caches across retimed timelines equal a fresh build (test_caches)."""
    from walking_mpc.mpc import WalkingMpc
    from walking_mpc.simulation import plant_step
    cfg = _config('l1', True)
    plan = straight_plan(10, 0.04, cfg.gait)
    mpcs = [WalkingMpc(cfg, plan), WalkingMpc(cfg, plan, caching=False)]
    st = mpcs[0].timeline.steps
    state = np.zeros((3, 2))
    state[0] = 0.5 * (st[0].actual + st[1].actual)
    retimed = 0
    for k in range(60):
        a, b = (m.step(state, tick=k) for m in mpcs)
        assert (a.report.step_timing is None) == (b.report.step_timing is None), k
        retimed += a.report.step_timing is not None
        np.testing.assert_allclose(a.plan.zmp, b.plan.zmp, atol=1e-8, rtol=0)
        assert [s.touchdown for s in mpcs[0].timeline.steps] == \
            [s.touchdown for s in mpcs[1].timeline.steps], k
        state = plant_step(state, a.plan.jerk[0], k * 0.1, 0.1, BACKWARD, cfg.lipm.mass)
    assert retimed > 0


def test_timing_leaves_the_unpushed_physics_walk_unchanged():
    """NAO in MuJoCo with NAO's sensors (noise, seed 0): no tick retimed, the same plan.

    The estimates are noisy, so the nominal plans are not the LIPM's; timing adaptation
    must still keep them all (their terminal capture points stay within mpc.timing_margin).
    """
    from walking_mpc.physics.sensors import SensorParams
    from walking_mpc.physics.walk import run_physics
    logs = []
    for timing in (False, True):
        cfg = _config('l1', timing)
        logs.append(run_physics(cfg, straight_plan(10, 0.04, cfg.gait),
                                sensors=SensorParams(), seed=0))
    fixed, timed = logs
    assert fixed.outcome == timed.outcome == 'walked'
    assert not any(r.report.step_timing for r in timed.results)
    np.testing.assert_allclose(np.array(timed.com_plan), np.array(fixed.com_plan), atol=1e-6,
                               rtol=0)
    assert len(fixed.footsteps) == len(timed.footsteps) == 12
    for a, b in zip(fixed.footsteps, timed.footsteps):
        assert a.touchdown_time == pytest.approx(b.touchdown_time, abs=1e-9)
        np.testing.assert_allclose(b.actual, a.actual, atol=1e-6, rtol=0)


# ---------------------------------------------------------------------- steps placed by the LP
def zone_violations(log) -> list:
    """Steps outside the safety zone (13) of their predecessor (straight walk, yaw 0)."""
    front, outer, back, inner = log.config.gait.safety_zone
    w = log.config.gait.step_width
    bad = []
    steps = log.footsteps
    for prev, step in zip(steps, steps[1:]):
        dx = step['actual'][0] - prev['actual'][0]
        side = 1.0 if step['side'] == 'left' else -1.0
        dy = side * (step['actual'][1] - prev['actual'][1])
        if not (-back - 1e-6 <= dx <= front + 1e-6 and w - inner - 1e-6 <= dy <= w + outer + 1e-6):
            bad.append((prev['index'], step['index'], dx, dy))
    return bad


def test_late_backward_push_is_caught_by_the_steps_placed_by_capturability():
    """10 N for 0.1 s from 2.45 s, late in the single support on the left foot.

    Measured by the LIPM push map: l1 + timing without the LP's steps survives at most 5.8 N
    there. With them (mpc.capture_innovation 5 mm) the push is seen at 2.5 s and 2.6 s and
    the walk goes on; the negative control (capture_innovation 0) falls.
    """
    push = Push(-10.0, 0.0, 2.45, 0.1)
    cfg = _config('l1', True)
    plan = straight_plan(10, 0.04, cfg.gait)
    placed = simulate(cfg, plan, duration=8.0, push=push)
    control = simulate(cfg.replace(mpc={'capture_innovation': 0.0}), plan, duration=8.0,
                       push=push)
    assert not _survived(control)
    assert not any(t['capture_steps'] for t in control.ticks)
    assert _survived(placed)
    ticks = [t['t'] for t in placed.ticks if t['capture_steps']]
    assert ticks and ticks[0] == pytest.approx(2.5)        # the first sample after the push
    # a foot moved backwards, within the safety zones, no crossing, NAO's swing time
    assert min(f['actual'][0] - f['ref'][0] for f in placed.footsteps) < -0.02
    assert not zone_violations(placed)
    assert not legs_cross(placed)
    assert min(swing_durations(placed)) >= cfg.mpc.min_swing_duration - 1e-9
