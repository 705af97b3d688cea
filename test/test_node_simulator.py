# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Tests of the ``lipm_simulator`` node, in-process with simulated time.

A driver node publishes ``/clock``; the simulator runs with ``use_sim_time`` so every tick is
at a known time. The CoM state is compared with an independent closed form of constant-jerk
motion p + v t + a t^2 / 2 + j t^3 / 6; a push must change the velocity by F / m * duration;
malformed inputs are dropped while the node keeps publishing.
"""
import math
import os

import numpy as np
import pytest

from helpers.core import C_Z, G, MASS
from helpers.ros import spin_until

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

pytestmark = pytest.mark.ros

T0 = 100.0        # [s] simulated start time
PERIOD = 0.1      # [s] MPC period T
INITIAL = (0.1, -0.05)


class Harness:
    """Simulator, driver node publishing /clock, com_trajectory and push, collected outputs."""

    def __init__(self, ctx, executor, overrides=()):
        from geometry_msgs.msg import PointStamped, WrenchStamped
        from nav_msgs.msg import Odometry
        from rclpy.node import Node
        from rclpy.parameter import Parameter
        from rosgraph_msgs.msg import Clock
        from trajectory_msgs.msg import MultiDOFJointTrajectory
        from walking_mpc.nodes.simulator import LipmSimulator

        params = [Parameter('use_sim_time', value=True),
                  Parameter('substeps', value=2),
                  Parameter('initial_com', value=list(INITIAL)),
                  Parameter('plan_timeout', value=0.0)] + list(overrides)
        self.sim = LipmSimulator(context=ctx, parameter_overrides=params)
        self.driver = Node('driver', context=ctx)
        self.states, self.zmps = [], []
        self.driver.create_subscription(Odometry, 'com_state', self.states.append, 50)
        self.driver.create_subscription(PointStamped, 'zmp_measured', self.zmps.append, 50)
        self.clock_pub = self.driver.create_publisher(Clock, '/clock', 10)
        self.plan_pub = self.driver.create_publisher(MultiDOFJointTrajectory,
                                                     'com_trajectory', 10)
        self.push_pub = self.driver.create_publisher(WrenchStamped, 'push', 10)
        self.executor = executor
        executor.add_node(self.sim)
        executor.add_node(self.driver)
        self.now = T0
        self._clock_cls = Clock
        assert spin_until(executor, lambda: self.clock_pub.get_subscription_count() > 0
                          and self.sim.count_publishers('com_trajectory') > 0, 5.0)
        self.set_clock(T0)

    def set_clock(self, t):
        """Publish the simulated time ``t`` until a com_state stamped ``t`` arrives."""
        from builtin_interfaces.msg import Time
        self.now = t
        sec = int(math.floor(t))
        stamp = Time(sec=sec, nanosec=int(round((t - sec) * 1e9)))
        msg = self._clock_cls(clock=stamp)

        def arrived():
            self.clock_pub.publish(msg)
            return any(_t(s.header.stamp) == pytest.approx(t, abs=1e-9) for s in self.states)

        assert spin_until(self.executor, arrived, 5.0), f'no com_state at t={t}'
        return [s for s in self.states if _t(s.header.stamp) == pytest.approx(t, abs=1e-9)][-1]

    def close(self):
        self.executor.remove_node(self.sim)
        self.executor.remove_node(self.driver)
        self.sim.destroy_node()
        self.driver.destroy_node()


def _t(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


def _stamp(t):
    from builtin_interfaces.msg import Time
    sec = int(math.floor(t))
    return Time(sec=sec, nanosec=int(round((t - sec) * 1e9)))


def closed_form(p0, v0, a0, jerk, t):
    """Independent constant-jerk motion: position, velocity, acceleration (2,) each."""
    p0, v0, a0, jerk = (np.asarray(x, dtype=float) for x in (p0, v0, a0, jerk))
    return (p0 + v0 * t + a0 * t ** 2 / 2 + jerk * t ** 3 / 6,
            v0 + a0 * t + jerk * t ** 2 / 2,
            a0 + jerk * t)


def make_plan(t0, jerk, n_points=10, frame='world', p0=INITIAL):
    """A com_trajectory from rest at ``p0`` with constant ``jerk`` (2,)."""
    from builtin_interfaces.msg import Duration
    from geometry_msgs.msg import Transform, Twist
    from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = frame
    msg.header.stamp = _stamp(t0)
    msg.joint_names = ['com']
    for k in range(n_points):
        t = k * PERIOD
        p, v, a = closed_form(p0, (0, 0), (0, 0), jerk, t)
        tr, vel, acc = Transform(), Twist(), Twist()
        tr.translation.x, tr.translation.y, tr.translation.z = float(p[0]), float(p[1]), C_Z
        tr.rotation.w = 1.0
        vel.linear.x, vel.linear.y = float(v[0]), float(v[1])
        acc.linear.x, acc.linear.y = float(a[0]), float(a[1])
        sec = int(t)
        msg.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tr], velocities=[vel], accelerations=[acc],
            time_from_start=Duration(sec=sec, nanosec=int(round((t - sec) * 1e9)))))
    return msg


def make_push(t, force, frame='world'):
    """A push message stamped ``t`` with force (x, y)."""
    from geometry_msgs.msg import WrenchStamped
    msg = WrenchStamped()
    msg.header.frame_id = frame
    msg.header.stamp = _stamp(t)
    msg.wrench.force.x, msg.wrench.force.y = float(force[0]), float(force[1])
    return msg


@pytest.fixture
def harness(ros_context, executor):
    h = Harness(ros_context, executor)
    try:
        yield h
    finally:
        h.close()


def test_constant_jerk_matches_closed_form(harness):
    jerk = np.array([0.8, -0.4])
    harness.plan_pub.publish(make_plan(T0, jerk))
    assert spin_until(harness.executor, lambda: harness.sim.plant.plan is not None, 5.0)
    for k in range(1, 13):
        t = T0 + 0.05 * k
        msg = harness.set_clock(t)
        tau = min(t - T0, 0.9)          # the plan ends at 0.9 s, zero jerk afterwards
        p, v, a = closed_form(INITIAL, (0, 0), (0, 0), jerk, tau)
        if t - T0 > 0.9:
            dt = t - T0 - 0.9
            p, v = p + v * dt + a * dt ** 2 / 2, v + a * dt
        pos = msg.pose.pose.position
        lin = msg.twist.twist.linear
        np.testing.assert_allclose([pos.x, pos.y], p, atol=1e-12)
        np.testing.assert_allclose([lin.x, lin.y], v, atol=1e-12)
        assert pos.z == pytest.approx(C_Z)
        assert msg.header.frame_id == 'world'
        np.testing.assert_allclose(harness.sim.state[2], a, atol=1e-12)
    assert spin_until(harness.executor, lambda: any(
        _t(z.header.stamp) == pytest.approx(T0 + 0.3) for z in harness.zmps), 5.0)
    zmp = [z for z in harness.zmps if _t(z.header.stamp) == pytest.approx(T0 + 0.3)][-1]
    p, _, a = closed_form(INITIAL, (0, 0), (0, 0), jerk, 0.3)
    np.testing.assert_allclose([zmp.point.x, zmp.point.y], p - C_Z / G * a, atol=1e-12)


def test_plan_between_ticks_keeps_old_jerk_until_its_stamp(harness):
    """A plan stamped between two ticks: old jerk up to its stamp, new jerk after (exact)."""
    j_old, j_new = np.array([0.8, -0.4]), np.array([-1.5, 2.0])
    t_new = T0 + 0.07                   # between the ticks at T0 + 0.05 and T0 + 0.1
    harness.plan_pub.publish(make_plan(T0, j_old))
    assert spin_until(harness.executor, lambda: harness.sim.plant.plan is not None, 5.0)
    harness.set_clock(T0 + 0.05)
    old_plan = harness.sim.plant.plan
    harness.plan_pub.publish(make_plan(t_new, j_new))
    assert spin_until(harness.executor, lambda: harness.sim.plant.plan is not old_plan, 5.0)
    msg = harness.set_clock(T0 + 0.1)
    # Independent closed form: constant j_old on [T0, t_new], then constant j_new.
    p, v, a = closed_form(INITIAL, (0, 0), (0, 0), j_old, t_new - T0)
    p, v, a = closed_form(p, v, a, j_new, T0 + 0.1 - t_new)
    pos, lin = msg.pose.pose.position, msg.twist.twist.linear
    np.testing.assert_allclose([pos.x, pos.y], p, atol=1e-12)
    np.testing.assert_allclose([lin.x, lin.y], v, atol=1e-12)
    np.testing.assert_allclose(harness.sim.state[2], a, atol=1e-12)
    # Later ticks follow the new plan only.
    msg = harness.set_clock(T0 + 0.2)
    p, v, a = closed_form(p, v, a, j_new, 0.1)
    pos = msg.pose.pose.position
    np.testing.assert_allclose([pos.x, pos.y], p, atol=1e-12)
    np.testing.assert_allclose(harness.sim.state[2], a, atol=1e-12)


def test_plan_arriving_after_its_stamp_applies_from_its_stamp(harness):
    """A plan stamped before the last tick (it arrived late): integrated again from its stamp."""
    j_old, j_new = np.array([0.8, -0.4]), np.array([-1.5, 2.0])
    t_new = T0 + 0.07                   # between the ticks at T0 + 0.05 and T0 + 0.1
    harness.plan_pub.publish(make_plan(T0, j_old))
    assert spin_until(harness.executor, lambda: harness.sim.plant.plan is not None, 5.0)
    harness.set_clock(T0 + 0.05)
    harness.set_clock(T0 + 0.1)         # integrated past t_new with j_old
    old_plan = harness.sim.plant.plan
    harness.plan_pub.publish(make_plan(t_new, j_new))
    assert spin_until(harness.executor, lambda: harness.sim.plant.plan is not old_plan, 5.0)
    assert harness.sim.replayed_plans == 1
    msg = harness.set_clock(T0 + 0.15)
    p, v, a = closed_form(INITIAL, (0, 0), (0, 0), j_old, t_new - T0)
    p, v, a = closed_form(p, v, a, j_new, T0 + 0.15 - t_new)
    pos, lin = msg.pose.pose.position, msg.twist.twist.linear
    np.testing.assert_allclose([pos.x, pos.y], p, atol=1e-12)
    np.testing.assert_allclose([lin.x, lin.y], v, atol=1e-12)
    np.testing.assert_allclose(harness.sim.state[2], a, atol=1e-12)


def test_splice_plans_is_piecewise():
    """Old jerk before the new stamp (zero past the old end), new jerk from the stamp on."""
    from walking_mpc.lipm_plant import JerkPlan, splice_plans
    ns = 1_000_000_000
    old = JerkPlan(np.array([0, ns, 2 * ns]), np.array([[1.0, 2.0], [3.0, 4.0]]), 0)
    new = JerkPlan(np.array([3 * ns, 4 * ns]), np.array([[5.0, 6.0]]), int(2.5 * ns))
    plan = splice_plans(old, new, start_ns=ns // 2)
    for t, jerk in ((0.6, (1, 2)), (1.5, (3, 4)), (2.2, (0, 0)), (2.7, (0, 0)),
                    (3.5, (5, 6)), (4.5, (0, 0))):
        np.testing.assert_array_equal(plan.jerk_at(t * ns), jerk, err_msg=str(t))
    assert plan.stamp_ns == int(2.5 * ns)
    assert splice_plans(None, new) is new


def test_push_changes_velocity_by_impulse(harness):
    force = np.array([2.0, -1.0])
    duration = 0.1          # the default push_duration
    harness.push_pub.publish(make_push(T0, force))
    assert spin_until(harness.executor, lambda: len(harness.sim.plant.pushes) == 1, 5.0)
    for k in range(1, 5):
        msg = harness.set_clock(T0 + 0.05 * k)
    lin = msg.twist.twist.linear
    dv = force / MASS * duration
    np.testing.assert_allclose([lin.x, lin.y], dv, atol=1e-12)
    # Position: accelerated for `duration`, then coasting for 0.1 s.
    expected = np.array(INITIAL) + force / MASS * duration ** 2 / 2 + dv * 0.1
    pos = msg.pose.pose.position
    np.testing.assert_allclose([pos.x, pos.y], expected, atol=1e-12)
    np.testing.assert_allclose(harness.sim.state[2], 0.0)   # the ZMP is not pushed
    t_end = _t(msg.header.stamp)
    assert spin_until(harness.executor, lambda: any(
        _t(z.header.stamp) == pytest.approx(t_end) for z in harness.zmps), 5.0)
    z = [z for z in harness.zmps if _t(z.header.stamp) == pytest.approx(t_end)][-1].point
    np.testing.assert_allclose([z.x, z.y], [pos.x, pos.y], atol=1e-12)


def test_bad_inputs_dropped_and_node_keeps_publishing(harness):
    nan_plan = make_plan(T0, (0.5, 0.5))
    nan_plan.points[3].accelerations[0].linear.x = float('nan')
    wrong_joint = make_plan(T0, (0.5, 0.5))
    wrong_joint.joint_names = ['base']
    bad_time = make_plan(T0, (0.5, 0.5))
    bad_time.points[2].time_from_start = bad_time.points[1].time_from_start
    bad = [nan_plan, make_plan(T0, (0.5, 0.5), frame='odom'), wrong_joint, bad_time,
           make_plan(T0, (0.5, 0.5), n_points=1)]
    for k, msg in enumerate(bad):   # depth 1 (keep the latest): one at a time
        harness.plan_pub.publish(msg)
        assert spin_until(harness.executor,
                          lambda: harness.sim.dropped['com_trajectory'] == k + 1, 5.0)
    harness.push_pub.publish(make_push(T0, (float('nan'), 0.0)))
    harness.push_pub.publish(make_push(T0, (1.0, 0.0), frame='base_link'))
    assert spin_until(harness.executor, lambda: harness.sim.dropped == {
        'com_trajectory': len(bad), 'push': 2, 'footsteps/actual': 0}, 5.0), harness.sim.dropped
    assert harness.sim.plant.plan is None and not harness.sim.plant.pushes
    n_before = len(harness.states)
    for k in range(1, 4):
        msg = harness.set_clock(T0 + 0.05 * k)
    assert len(harness.states) > n_before
    pos, lin = msg.pose.pose.position, msg.twist.twist.linear
    assert (pos.x, pos.y, lin.x, lin.y) == pytest.approx((*INITIAL, 0.0, 0.0))


def test_parameters_declared_and_validated(harness):
    from rclpy.parameter import Parameter
    sim = harness.sim
    assert sim.get_parameter('lipm.mass').value == pytest.approx(MASS)
    assert sim.get_parameter('period').value == pytest.approx(PERIOD)
    assert sim.describe_parameters(['period'])[0].read_only
    bad = sim.set_parameters([Parameter('push_duration', value=0.0)])[0]
    assert not bad.successful and 'push_duration' in bad.reason
    ok = sim.set_parameters([Parameter('lipm.mass', value=10.0)])[0]
    assert ok.successful and sim._lipm.mass == 10.0
    assert not sim.set_parameters([Parameter('lipm.com_height', value=0.3)])[0].successful


def test_out_of_range_override_raises(ros_context):
    from rclpy.exceptions import InvalidParameterValueException
    from rclpy.parameter import Parameter
    from walking_mpc.nodes.simulator import LipmSimulator

    with pytest.raises(InvalidParameterValueException):
        LipmSimulator(context=ros_context,
                      parameter_overrides=[Parameter('lipm.mass', value=-1.0)])


def test_wall_clock_timer_publishes(ros_context, executor):
    """Wiring: the real timer at 0.1 s publishes at least 3 com_state in about 0.5 s."""
    from nav_msgs.msg import Odometry
    from rclpy.node import Node
    from walking_mpc.nodes.simulator import LipmSimulator

    sim = LipmSimulator(context=ros_context)
    listener = Node('listener', context=ros_context)
    got = []
    listener.create_subscription(Odometry, 'com_state', got.append, 10)
    executor.add_node(sim)
    executor.add_node(listener)
    try:
        assert spin_until(executor, lambda: len(got) >= 3, 3.0)
        stamps = [_t(m.header.stamp) for m in got]
        assert all(b > a for a, b in zip(stamps, stamps[1:]))
    finally:
        sim.destroy_node()
        listener.destroy_node()


def test_config_file_matches_declared_parameters():
    """config/lipm_simulator.yaml names only declared parameters, at their defaults."""
    from pathlib import Path

    import yaml
    from walking_mpc.nodes.simulator import simulator_specs

    path = Path(__file__).resolve().parents[1] / 'config' / 'lipm_simulator.yaml'
    params = yaml.safe_load(path.read_text())['lipm_simulator']['ros__parameters']
    flat = {}
    for key, value in params.items():
        if isinstance(value, dict):
            flat.update({f'{key}.{k}': v for k, v in value.items()})
        else:
            flat[key] = value
    defaults = {name: default for name, default, _ in simulator_specs()}
    assert set(flat) == set(defaults)
    for name, value in flat.items():
        assert type(value) is type(defaults[name]) or isinstance(defaults[name], tuple), name
        assert (tuple(value) if isinstance(value, list) else value) == defaults[name], name


def test_fall_stops_the_integration_reports_error_and_reset_restarts(harness):
    """A 40 N push: the capture point leaves fall_distance from the ZMP; frozen until reset."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rclpy.parameter import Parameter
    from std_msgs.msg import Empty

    diags = []
    harness.driver.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 50)
    reset_pub = harness.driver.create_publisher(Empty, 'reset', 1)
    force = np.array([0.0, 40.0])
    harness.sim.set_parameters([Parameter('push_duration', value=0.3)])
    harness.push_pub.publish(make_push(T0, force))
    assert spin_until(harness.executor, lambda: len(harness.sim.plant.pushes) == 1, 5.0)
    omega = math.sqrt(G / C_Z)
    # independent: without a plan c'' = 0, so the ZMP is the CoM and xi - z = c' / omega,
    # with c' = F / m t under the push
    fall_t = next(T0 + 0.05 * k for k in range(1, 7)
                  if np.hypot(*(force / MASS * 0.05 * k / omega)) > 0.15)
    assert fall_t == pytest.approx(T0 + 0.15)
    for k in range(1, 7):
        msg = harness.set_clock(T0 + 0.05 * k)
    assert harness.sim.fallen and harness.sim.fallen_at == round(fall_t * 1e9)
    # frozen at the state it fell in
    t = fall_t - T0
    np.testing.assert_allclose([msg.twist.twist.linear.x, msg.twist.twist.linear.y],
                               force / MASS * t, atol=1e-12)
    assert spin_until(harness.executor, lambda: any(
        d.status[0].level == DiagnosticStatus.ERROR for d in diags), 5.0)
    err = [d for d in diags if d.status[0].level == DiagnosticStatus.ERROR][-1].status[0]
    assert 'fall_distance' in err.message
    # a plan stamped before the fall (a late plan) is not replayed past it, nor is a push
    # taken: the CoM stays where it fell while the time goes on
    fallen = [msg.pose.pose.position.x, msg.pose.pose.position.y,
              msg.twist.twist.linear.x, msg.twist.twist.linear.y]
    harness.plan_pub.publish(make_plan(T0, (3.0, 40.0)))
    harness.push_pub.publish(make_push(fall_t + 0.05, (0.0, 30.0)))
    assert spin_until(harness.executor, lambda: harness.sim.ignored_while_fallen == 2, 5.0)
    for k in range(7, 40):
        msg = harness.set_clock(T0 + 0.05 * k)
        assert [msg.pose.pose.position.x, msg.pose.pose.position.y, msg.twist.twist.linear.x,
                msg.twist.twist.linear.y] == fallen
    assert harness.sim.fallen_at == round(fall_t * 1e9)
    # reset: standing again at initial_com, integrating
    assert spin_until(harness.executor, lambda: reset_pub.get_subscription_count() > 0, 5.0)
    reset_pub.publish(Empty())
    assert spin_until(harness.executor, lambda: harness.sim.resets == 1, 5.0)
    msg = harness.set_clock(T0 + 2.5)
    assert not harness.sim.fallen
    pos, lin = msg.pose.pose.position, msg.twist.twist.linear
    np.testing.assert_allclose([pos.x, pos.y, lin.x, lin.y], [*INITIAL, 0.0, 0.0], atol=1e-12)


def make_wrench(t, force=(1.0, 0.0, 0.0), torque=(0.0, 0.0, 0.0), nanosec=None):
    msg = make_push(t, force[:2])
    msg.wrench.force.z = float(force[2])
    msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z = map(float, torque)
    if nanosec is not None:
        msg.header.stamp.nanosec = nanosec
    return msg


@pytest.mark.parametrize('msg,reason', [
    (lambda: make_wrench(T0, force=(100.01, 0.0, 0.0)), 'push_max_force'),
    (lambda: make_wrench(T0, force=(60.0, 60.0, 60.0)), 'push_max_force'),   # |F| = 103.9
    (lambda: make_wrench(T0, force=(1.7e308, 0.0, 0.0)), 'push_max_force'),
    (lambda: make_wrench(T0, torque=(float('nan'), 0.0, 0.0)), 'torque is not finite'),
    (lambda: make_wrench(T0, torque=(0.0, 0.0, float('inf'))), 'torque is not finite'),
    (lambda: make_wrench(T0, force=(1.0, 0.0, float('-inf'))), 'force is not finite'),
    (lambda: make_wrench(T0, nanosec=1_000_000_000), 'not normalised'),
    (lambda: make_wrench(T0 + 2.0 + 1e-3), 'in the future'),
    (lambda: make_wrench(T0 + 3600.0), 'in the future'),
], ids=['fx', 'norm', 'dbl_max', 'nan_torque', 'inf_torque', 'inf_fz', 'nanosec',
        'future', 'far_future'])
def test_implausible_push_refused_with_reason(harness, msg, reason):
    sim = harness.sim
    harness.push_pub.publish(msg())
    assert spin_until(harness.executor, lambda: sim.dropped['push'] == 1, 5.0)
    assert not sim.plant.pushes
    # the reason reaches the log and the diagnostics; the parser says it on its own
    assert reason in sim.inputs.reasons['push'], sim.inputs.reasons['push']
    from walking_mpc.exceptions import StateError
    from walking_mpc.nodes.msgs import push_from_msg
    if reason not in ('in the future', 'not normalised'):   # the input gate's (header)
        with pytest.raises(StateError, match=reason):
            push_from_msg(msg(), MASS, sim._sim.push_max_force)
    msg = harness.set_clock(T0 + 0.05)
    lin = msg.twist.twist.linear
    assert (lin.x, lin.y) == (0.0, 0.0)          # nothing was applied


def test_push_at_the_bounds_is_accepted_and_applied(harness):
    force = np.array([100.0, 0.0])                # exactly push_max_force
    harness.push_pub.publish(make_wrench(T0 + 2.0, force=(100.0, 0.0, 0.0)))   # at tolerance
    assert spin_until(harness.executor, lambda: len(harness.sim.plant.pushes) == 1, 5.0)
    assert harness.sim.dropped['push'] == 0
    start, end, acc = harness.sim.plant.pushes[0]
    assert start == int(round((T0 + 2.0) * 1e9)) and end - start == int(0.1 * 1e9)
    np.testing.assert_allclose(acc, force / MASS)


def test_pending_pushes_are_bounded_and_expire(ros_context, executor):
    from rclpy.parameter import Parameter
    harness = Harness(ros_context, executor, [Parameter('push_max_pending', value=5)])
    try:
        sim = harness.sim
        for k in range(8):                            # pending: stamped 1 s ahead
            harness.push_pub.publish(make_wrench(T0 + 1.0 + 0.01 * k))
            assert spin_until(harness.executor,
                              lambda: len(sim.plant.pushes) + sim.dropped['push'] == k + 1, 5.0)
        assert len(sim.plant.pushes) == 5 and sim.dropped['push'] == 3
        # they act, end at T0 + 1.17 at the latest and are forgotten HISTORY_DURATION later
        for k in range(1, 50):
            harness.set_clock(T0 + 0.05 * k)
        assert not sim.plant.pushes
        harness.push_pub.publish(make_wrench(T0 + 2.5))  # room again
        assert spin_until(harness.executor, lambda: len(sim.plant.pushes) == 1, 5.0)
        assert sim.dropped['push'] == 3
    finally:
        harness.close()


def test_clock_and_lockstep_wait_for_the_plan_of_the_current_time(ros_context, executor):
    """clock: the simulator is the time source; lockstep: it stops one plan period after the
    latest plan's stamp until the next plan arrives, then integrates it exactly."""
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock
    from nav_msgs.msg import Odometry
    from trajectory_msgs.msg import MultiDOFJointTrajectory
    from walking_mpc.exceptions import ConfigError
    from walking_mpc.nodes.simulator import LipmSimulator, SimulatorParams

    with pytest.raises(ConfigError, match='needs clock'):
        SimulatorParams.from_dict({'lockstep': True})
    sim = LipmSimulator(context=ros_context, parameter_overrides=[
        Parameter('clock', value=True), Parameter('lockstep', value=True),
        Parameter('real_time_factor', value=20.0), Parameter('substeps', value=10),
        Parameter('initial_com', value=list(INITIAL))])
    driver = Node('driver', context=ros_context)
    clocks, states = [], []
    driver.create_subscription(Clock, '/clock', lambda m: clocks.append(_t(m.clock)), 100)
    driver.create_subscription(Odometry, 'com_state', states.append, 100)
    plan_pub = driver.create_publisher(MultiDOFJointTrajectory, 'com_trajectory', 10)
    executor.add_node(sim)
    executor.add_node(driver)
    try:
        # free-running before the first plan, 10 ms of simulated time per step from 100 s
        assert spin_until(executor, lambda: len(clocks) >= 5, 10.0)
        steps = np.round(np.diff(clocks[-4:]), 9)
        assert np.all(steps == 0.01), clocks
        assert sim.time == pytest.approx(100.0 + 0.01 * round((sim.time - 100.0) / 0.01),
                                         abs=1e-9)
        assert spin_until(executor, lambda: plan_pub.get_subscription_count() > 0, 5.0)
        jerk = np.array([0.5, -0.3])
        t_plan = round(sim.time + 0.05, 2)
        plan_pub.publish(make_plan(t_plan, jerk))
        # it stops at t_plan + plan_period: the next plan is due there
        assert spin_until(executor, lambda: sim.time >= t_plan + 0.1 - 1e-9, 10.0)
        spin_until(executor, lambda: False, 0.4)
        assert sim.time == pytest.approx(t_plan + 0.1, abs=1e-9)
        msg = [s for s in states if _t(s.header.stamp) == pytest.approx(t_plan + 0.1)][-1]
        p, v, _ = closed_form(INITIAL, (0, 0), (0, 0), jerk, 0.1)
        np.testing.assert_allclose([msg.pose.pose.position.x, msg.pose.pose.position.y,
                                    msg.twist.twist.linear.x, msg.twist.twist.linear.y],
                                   [*p, *v], atol=1e-12)
        # the next plan lets it go one period further, and no further
        plan_pub.publish(make_plan(t_plan + 0.1, jerk, p0=p))
        assert spin_until(executor, lambda: sim.time >= t_plan + 0.2 - 1e-9, 10.0)
        spin_until(executor, lambda: False, 0.4)
        assert sim.time == pytest.approx(t_plan + 0.2, abs=1e-9)
        assert sim.lockstep_timeouts == 0
    finally:
        executor.remove_node(sim)
        executor.remove_node(driver)
        sim.destroy_node()
        driver.destroy_node()


def test_stale_plan_safe_stop_is_reported_and_leaves_the_plant_standing(ros_context, executor):
    """plan_timeout 0.5 s: after the last plan the plant stops on the closed feet (WARN)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.parameter import Parameter
    from walking_mpc.safe_stop import stop_plan
    from walking_mpc.lipm_plant import advance as plant_advance
    h = Harness(ros_context, executor, [Parameter('plan_timeout', value=0.5)])
    diags = []
    h.driver.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 50)
    try:
        jerk = np.array([0.8, -0.4])
        h.plan_pub.publish(make_plan(T0, jerk))
        assert spin_until(h.executor, lambda: h.sim.plant.plan is not None, 5.0)
        for k in range(1, 41):
            h.set_clock(T0 + 0.05 * k)
        assert h.sim.plant.stopping and h.sim.plant.stop_ns == int(round((T0 + 0.5) * 1e9))
        # independent: the constant jerk up to the stale time, then the stopping plan
        p, v, a = closed_form(INITIAL, (0, 0), (0, 0), jerk, 0.5)
        x = np.array([p, v, a])
        t_stop = int(round((T0 + 0.5) * 1e9))
        x = plant_advance(x, t_stop, int(round((T0 + 2.0) * 1e9)),
                          stop_plan(x, t_stop, C_Z, G, None))
        np.testing.assert_allclose(h.sim.state, x, atol=1e-9)
        assert not h.sim.fallen and np.max(np.abs(x[1])) < 0.01
        assert spin_until(h.executor, lambda: any(
            st.message == 'plan stale: safe stop' and ord(st.level) == 1
            for d in diags for st in d.status), 5.0)
        values = {kv.key: kv.value for st in diags[-1].status for kv in st.values}
        assert values['safe_stop'] == 'True' and float(values['plan.age']) > 1.0
    finally:
        h.close()
