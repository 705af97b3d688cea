# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Faults the walking stack must survive (issue 8): core and nodes.

- A push no footstep adaptation can absorb (5 N for 0.4 s): the core reports ``diverging``
  (or a fallback), every published ZMP sample lies in the support the result reports for that
  sample, and the generator resumes once the state is feasible again.
- The solver fails or hits its iteration cap: the fallback (previous plan shifted) is
  published, counted and reported on ``/diagnostics`` with level ERROR; recovery afterwards.
- The estimator stops (stale state: the generator runs open loop and counts it) or jumps by
  10 cm (handled, no crash, finite output); closed loop again when it returns.
- The generator destroyed and recreated mid-walk while the simulator runs: the new node closes
  the loop on the next CoM estimate.
"""
import warnings

import numpy as np
import pytest

from geometry_check import corners, in_hull
from helpers import ros
from helpers.ros import diag_values, estimate, SimClock, spin_until, tick
from walking_mpc.exceptions import StateError
from walking_mpc.footsteps import straight_plan
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import WalkingConfig
from walking_mpc.qp.solvers import QpSolution
from walking_mpc.simulation import plant_step, Push

NS = 1_000_000_000
STRONG_PUSH = Push(5.0, 0.0, 1.0, 0.4)   # [N], from t = 1 s for 0.4 s
TOL = 1e-6


def assert_zmp_in_reported_support(res, bounds):
    """Each z_{k+1+j} of ``res.plan.zmp`` lies in the hull of the feet of window sample j."""
    feet = {r.index: r for r in res.plan.footsteps}
    win = res.plan.window
    for j in range(len(res.plan.zmp)):
        polys = [corners(feet[s].actual[0], feet[s].actual[1], feet[s].actual[2], bounds)
                 for s in sorted({int(win.step_a[j]), int(win.step_b[j])})]
        assert in_hull(res.plan.zmp[j], polys, tol=TOL), (res.plan.tick, j, res.plan.zmp[j],
                                                          res.report.status)


@pytest.mark.parametrize('formulation', ['bounded', 'l1', 'linf'])
def test_push_too_strong_reports_divergence_keeps_zmp_in_support_and_resumes(formulation):
    # fall_timeout 0: diverging is reported but never taken as a fall (see test_fall_*)
    config = WalkingConfig().replace(mpc={'formulation': formulation, 'fall_timeout': 0.0})
    T, mass = config.mpc.sampling_period, config.lipm.mass
    plan = straight_plan(10, 0.04, config.gait)
    mpc, twin = WalkingMpc(config, plan), WalkingMpc(config, plan)
    st = mpc.timeline.steps
    state = np.zeros((3, 2))
    state[0] = 0.5 * (st[0].actual + st[1].actual)
    nominal = state.copy()
    flagged = 0
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', RuntimeWarning)
        for k in range(30):
            try:
                res = mpc.step(state)
            except StateError:     # the pushed CoM left the plausible range: refused
                flagged += 5
                break
            nominal = plant_step(nominal, twin.step(nominal).plan.jerk[0], k * T, T, None, mass)
            assert np.all(np.isfinite(res.plan.zmp)) and np.all(np.isfinite(res.plan.jerk))
            assert_zmp_in_reported_support(res, config.mpc.zmp_bounds)
            flagged += res.report.diverging or res.report.fallback
            state = plant_step(state, res.plan.jerk[0], k * T, T, STRONG_PUSH, mass)
    assert flagged >= 5, 'a push no step can absorb must be reported'
    assert res.report.diverging or res.report.fallback
    # feasible again: the plant reset to where the unpushed twin is at this tick (fixed
    # feet), or to rest over the current stance foot (adapted feet moved away from the twin's)
    if formulation == 'bounded':
        state = nominal
    else:
        stance = [r for r in res.plan.footsteps if r.landed][-1]
        state = np.zeros((3, 2))
        state[0] = stance.actual[:2]
    resumed = []
    for k in range(30, 40):
        res = mpc.step(state)
        resumed.append(res.report.found and not res.report.fallback and not res.report.diverging)
        state = plant_step(state, res.plan.jerk[0], k * T, T, None, mass)
    assert any(resumed), 'the generator must resume once the state is feasible again'


def test_fallback_zmp_preview_stays_in_the_reported_support():
    config = WalkingConfig()
    T, mass = config.mpc.sampling_period, config.lipm.mass
    mpc = WalkingMpc(config, straight_plan(10, 0.04, config.gait))
    state = mpc.step(None).plan.com[1]
    for k in range(1, 12):
        res = mpc.step(state)
        state = plant_step(state, res.plan.jerk[0], k * T, T, STRONG_PUSH, mass)
    mpc.use_backends(_Failing())
    res = mpc.step(state)
    assert res.report.fallback
    assert_zmp_in_reported_support(res, config.mpc.zmp_bounds)


class _Failing:
    """A backend whose every solve fails (status ``max_iter``)."""

    wants_jerk_variable = False

    def solve(self, qp, warm=None, change=None):
        return QpSolution(False, np.full(qp.n, np.nan), 'max_iter', 1, 1e-5, np.inf)


def test_core_solver_failure_falls_back_counts_and_recovers():
    mpc, twin = WalkingMpc(), WalkingMpc()
    for m in (mpc, twin):
        for _ in range(3):
            last = m.step(None)
    real = mpc.backends
    mpc.use_backends(_Failing())
    results = [mpc.step(None) for _ in range(3)]
    assert all(r.report.fallback and not r.report.found for r in results)
    assert 'max_iter' in results[0].report.status
    np.testing.assert_allclose(results[0].plan.jerk[:-1], last.plan.jerk[1:], atol=1e-12)
    assert mpc.fallbacks == 3 and mpc.failures == 3
    mpc.use_backends(*real)
    res = mpc.step(None)
    assert res.report.found and mpc.failures == 0 and mpc.fallbacks == 3


# ============================================================================ nodes
def make_generator(ctx, **kwargs):
    """Build the generator walking the forward plan, its outputs captured (not the markers)."""
    kwargs = {'plan': 'plans/forward.yaml', 'capture': True, **kwargs}
    node = ros.make_generator(ctx, subscriptions=1, **kwargs)   # each output has a subscriber
    if kwargs['capture']:
        node.caps['markers'].subscriptions = 0                  # ... but RViz: not built
    return node


def diagnostics(node):
    return diag_values(node.caps['/diagnostics'].last)


@pytest.mark.ros
def test_iteration_caps_that_lose_the_walk_are_refused(ros_context):
    from rclpy.parameter import Parameter
    node = make_generator(ros_context)
    try:
        for value in (1, 2, 30, 199):
            res = node.set_parameters([Parameter('mpc.max_iterations', value=value)])[0]
            assert not res.successful and 'max_iterations' in res.reason, value
            assert node.config.mpc.max_iterations == 1000
        assert node.set_parameters([Parameter('mpc.max_iterations', value=200)])[0].successful
        assert node.config.mpc.max_iterations == 200
    finally:
        node.destroy_node()


@pytest.mark.ros
def test_node_solver_failure_is_a_counted_reported_fallback(ros_context):
    from diagnostic_msgs.msg import DiagnosticStatus
    node = make_generator(ros_context)
    try:
        for _ in range(4):
            tick(node)
        previous = node.last_result
        real = node.mpc.backends
        node.mpc.use_backends(_Failing())
        for _ in range(3):
            tick(node)
        res = node.last_result
        status, values = diagnostics(node)
        assert res.report.fallback and not res.report.found
        assert status.level == DiagnosticStatus.ERROR and 'fallback' in status.message
        assert int(values['fallbacks']) >= 3 and int(values['consecutive_failures']) >= 3
        assert np.all(np.isfinite(res.plan.zmp))
        assert previous.report.found
        node.mpc.use_backends(*real)
        tick(node)
        status, values = diagnostics(node)
        assert node.last_result.report.found and status.level != DiagnosticStatus.ERROR
        assert values['consecutive_failures'] == '0'
    finally:
        node.destroy_node()


@pytest.mark.ros
def test_estimator_stops_then_jumps_then_returns(ros_context):
    from diagnostic_msgs.msg import DiagnosticStatus
    node = make_generator(ros_context)
    try:
        tick(node)
        node.core.open_loop_ticks = 0
        for _ in range(3):
            node._on_com_state(estimate(node))
            tick(node)
        assert node.core.open_loop_ticks == 0
        # the estimator stops: open loop on the prediction, counted, still solved (4 ticks:
        # the next estimate comes 0.5 s after the last, not beyond estimator.resync_gap)
        for _ in range(4):
            tick(node)
        assert node.core.open_loop_ticks == 4 and node.last_result.report.found
        status, values = diagnostics(node)
        assert values['open_loop_ticks'] == '4'
        # one estimate 10 cm off: beyond the innovation gate, rejected, the tick runs open
        # loop on the prediction and says so
        predicted = node.mpc.predicted_state()
        node._on_com_state(estimate(node, offset=(0.1, 0.0)))
        tick(node)
        assert node.core.open_loop_ticks == 5 and node.core.estimator.rejected == 1
        assert node.dropped['com_state'] == 0
        np.testing.assert_allclose(node.last_result.plan.com[0], predicted, atol=1e-12)
        status, values = diagnostics(node)
        assert status.level == DiagnosticStatus.WARN and 'rejected' in status.message
        assert float(values['estimate.innovation_position']) == pytest.approx(0.1, abs=1e-6)
        # back to consistent estimates: closed loop on each
        for _ in range(3):
            node._on_com_state(estimate(node))
            tick(node)
            assert node.last_result.report.found and not node.last_result.report.diverging
        assert node.core.open_loop_ticks == 5
        # the same 10 cm jump, but it stays (the plant was reset): after innovation_timeout
        # it is believed; beyond reinit_distance the generator restarts standing there
        timeout = node.core.estimator.params.innovation_timeout
        jumped = None
        for _ in range(int(round(timeout / node.mpc.T)) + 2):
            msg = estimate(node)
            if jumped is None:
                jumped = (msg.pose.pose.position.x + 0.1, msg.pose.pose.position.y)
            msg.pose.pose.position.x, msg.pose.pose.position.y = jumped
            msg.twist.twist.linear.x = msg.twist.twist.linear.y = 0.0
            node._on_com_state(msg)
            tick(node)
        assert node.core.reinitialisations == 1
        feet = [s.actual for s in node.mpc.timeline.steps]
        np.testing.assert_allclose(0.5 * (feet[-1] + feet[-2]), jumped, atol=1e-6)
        assert node.last_result.report.found and not node.last_result.report.diverging
    finally:
        node.destroy_node()


@pytest.mark.ros
def test_runaway_estimate_and_prediction_publish_a_standstill_plan_and_an_error(ros_context):
    """A CoM that ran away (the core refuses both the estimate and the prediction)."""
    from diagnostic_msgs.msg import DiagnosticStatus
    node = make_generator(ros_context)
    try:
        tick(node)
        tick(node)
        before = node.last_result
        msg = estimate(node)
        msg.twist.twist.linear.y = 200.0          # [m/s] beyond the core's plausible range
        node.mpc._last.com[1, 1, 1] = 200.0       # and so is the open-loop prediction
        node._on_com_state(msg)
        tick(node)                                # never silent: a stand-still plan, ERROR
        assert node.dropped['com_state'] == 1
        assert node.core.skipped_ticks == 1
        res = node.last_result
        assert res is not before and res.report.found and res.plan.tick == before.plan.tick + 1
        # the plan stands over the supports the robot is on: at rest, the ZMP stays in place
        np.testing.assert_allclose(res.plan.com[0, 1], 0.0, atol=1e-12)
        status, values = diagnostics(node)
        assert status.level == DiagnosticStatus.ERROR and 'lost' in status.message
        assert values['state_lost_ticks'] == '1'
    finally:
        node.destroy_node()


@pytest.mark.ros
def test_generator_restarted_mid_walk_starts_under_the_robot(ros_context, executor):
    from rclpy.parameter import Parameter
    from walking_mpc.nodes.simulator import LipmSimulator
    sim = LipmSimulator(context=ros_context,
                        parameter_overrides=[Parameter('use_sim_time', value=True)])
    executor.add_node(sim)
    gen = make_generator(ros_context, capture=False, clock=True)
    executor.add_node(gen)
    clock = SimClock(ros_context, executor, [sim, gen])
    try:
        clock.advance(2.5)
        walked = gen.mpc.tick
        assert walked >= 20 and gen.core.open_loop_ticks < 5
        executor.remove_node(gen)
        gen.destroy_node()
        clock.nodes = [sim]
        clock.advance(0.3)                                 # the simulator runs on alone
        gen = make_generator(ros_context, plan='', capture=False, clock=True)
        executor.add_node(gen)
        clock.nodes = [sim, gen]
        assert spin_until(executor, lambda: clock._pub.get_subscription_count() >= 2, 10.0)
        clock.advance(1.0)
        assert gen.mpc.tick >= 8
        # the robot walked away from the origin: the new node's first estimate puts the
        # feet under it (not at the origin) and it closes the loop from there
        far = np.linalg.norm(sim.state[0]) > 0.05
        assert far and gen.core.reinitialisations == 1
        assert gen.core.open_loop_ticks <= 3, gen.core.open_loop_ticks
        res = gen.last_result
        assert res.report.found and not res.report.diverging and not res.report.fallen
        feet = [s.actual for s in gen.mpc.timeline.steps]
        assert np.linalg.norm(0.5 * (feet[-1] + feet[-2]) - sim.state[0]) < 0.05
    finally:
        clock.close()
        executor.remove_node(gen)
        executor.remove_node(sim)
        gen.destroy_node()
        sim.destroy_node()


def test_consecutive_failures_stop_the_walk_within_one_step():
    """After mpc.stop_after_failures failed solves the plan ends one step after the swing."""
    config = WalkingConfig().replace(mpc={'stop_after_failures': 3})
    mpc = WalkingMpc(config, straight_plan(10, 0.04, config.gait))
    state = None
    for _ in range(12):                       # walk into the second single support
        res = mpc.step(state)
        state = res.plan.com[1]
    n_before = len(mpc.timeline.steps)
    mpc.use_backends(_Failing())
    results = [mpc.step(None) for _ in range(3)]
    assert all(r.report.fallback for r in results)
    assert mpc.stopping and 'stopping' in results[-1].report.message
    assert 'stopping' not in results[-2].report.message
    target = mpc.timeline.swing_target(mpc.tick)
    steps = mpc.timeline.steps
    assert len(steps) <= target + 2 < n_before     # swing target + one final step
    last, before = steps[-1], steps[-2]
    rel = np.array(last.ref[:2]) - np.array(before.actual)
    assert abs(np.hypot(*rel) - config.gait.step_width) < 1e-6   # side by side
    mpc.set_velocity_goal(0.05, 0.0, 0.0)            # a new goal resumes
    assert not mpc.stopping
