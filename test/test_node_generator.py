# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Tests of the ``walking_pattern_generator`` node, in-process on a private context.

The node is built from the installed parameter file (``--params-file walking_mpc.yaml``) as in
production. Logic tests call ``_on_tick()`` and the input callbacks directly and capture the
publishers; the outputs must equal a direct call of the core (:class:`WalkingMpc` with the same
configuration and inputs) to 1e-9. Wiring tests spin the real timer: a Twist in, ``zmp``,
``com``, ``footsteps/actual`` and ``/diagnostics`` out at 10 Hz; the loop closed with the
``lipm_simulator`` on the same executor; the topics recorded with the bag recorder and read back.
Every kind of bad input is refused, counted and reported while the node keeps ticking with the
previous plan; parameter changes are validated.
"""
import copy
import math
import time

import numpy as np
import pytest

from helpers.core import C_Z, G
from helpers.process import stop_process
from helpers.ros import (capture, diag_values, make_generator as make_node, now_ns, odometry,
                         set_time, SimClock, spin_until, stamp_ns as _stamp_ns, tick, twist,
                         zmp_point)

pytestmark = pytest.mark.ros

OUTPUTS = ('zmp', 'zmp_preview', 'com', 'com_trajectory', 'footsteps/ref', 'footsteps/actual',
           'markers', '/diagnostics')


def plan_override(name='plans/forward.yaml'):
    from rclpy.parameter import Parameter
    return Parameter('plan_file', value=name)


def assert_outputs_equal_result(caps, res, config):
    """Every captured output of the last tick equals the core result ``res`` to 1e-9."""
    from walking_mpc.nodes import msgs as conv
    tol = 1e-9
    z = caps['zmp'].last
    assert z.header.frame_id == 'world'
    np.testing.assert_allclose([z.point.x, z.point.y], res.plan.zmp_now, atol=tol)
    path = caps['zmp_preview'].last
    np.testing.assert_allclose([[p.pose.position.x, p.pose.position.y] for p in path.poses],
                               res.plan.zmp, atol=tol)
    com = caps['com'].last
    np.testing.assert_allclose([com.pose.pose.position.x, com.pose.pose.position.y,
                                com.twist.twist.linear.x, com.twist.twist.linear.y],
                               np.concatenate([res.plan.com[0, 0], res.plan.com[0, 1]]), atol=tol)
    traj = caps['com_trajectory'].last
    assert list(traj.joint_names) == ['com']
    got = np.array([[[p.transforms[0].translation.x, p.transforms[0].translation.y],
                     [p.velocities[0].linear.x, p.velocities[0].linear.y],
                     [p.accelerations[0].linear.x, p.accelerations[0].linear.y]]
                    for p in traj.points])
    np.testing.assert_allclose(got, res.plan.com, atol=tol)
    T_ns = conv.seconds_to_ns(config.mpc.sampling_period)
    assert [conv.duration_to_ns(p.time_from_start) for p in traj.points] == \
        [j * T_ns for j in range(len(res.plan.com))]
    for topic, use_actual in (('footsteps/actual', True), ('footsteps/ref', False)):
        msg = caps[topic].last
        reports = res.plan.footsteps[len(res.plan.footsteps) - len(msg.points):]
        for point, name, r in zip(msg.points, msg.joint_names, reports):
            pose = r.actual if use_actual else r.ref
            tr = point.transforms[0]
            np.testing.assert_allclose([tr.translation.x, tr.translation.y,
                                        conv.quaternion_to_yaw(tr.rotation)], pose, atol=tol)
            assert name == conv.SOLE_NAMES[r.side]
    status, values = diag_values(caps['/diagnostics'].last)
    assert values['formulation'] == res.plan.formulation
    assert values['qp_status'] == res.report.status
    assert int(values['iterations']) == res.report.iterations


# ------------------------------------------------------------------------------ logic
def test_output_equals_direct_core_call(ros_context):
    from rclpy.parameter import Parameter
    from walking_mpc.lipm import integrate
    from walking_mpc.mpc import WalkingMpc
    from walking_mpc.params import find_config, WalkingConfig

    # gates wide open: every estimate is used as it is (the gate has its own tests)
    node = make_node(ros_context, [Parameter('use_sim_time', value=True)] + [
        Parameter(f'estimator.innovation_{name}', value=10.0)
        for name in ('position', 'velocity', 'acceleration')])
    try:
        config = WalkingConfig.from_yaml(find_config())
        assert node.config == config
        core = WalkingMpc(config)
        caps = capture(node)
        T_ns = 100_000_000
        t = 100 * T_ns
        set_time(node, t)
        # open loop at rest
        node._on_tick()
        res = core.step(None)
        assert_outputs_equal_result(caps, res, config)
        # the byte path is what the captures saw: these outputs were published as CDR bytes
        # (deserialized by rclpy in the capture; the footsteps wait for a fixed layout)
        serialized = {topic for topic, cap in caps.items() if cap.serialized}
        assert {'zmp_preview', 'com_trajectory', 'markers', '/diagnostics'} <= serialized
        values = {kv.key: kv.value for kv in caps['/diagnostics'].last.status[0].values}
        assert values['wire'] == 'checked CDR writers'
        # velocity goal
        node._on_cmd_vel(twist(0.05))
        core.set_velocity_goal(0.05, 0.0, 0.0)
        t += T_ns
        set_time(node, t)
        node._on_tick()
        res = core.step(None)
        assert_outputs_equal_result(caps, res, config)
        # CoM estimate and measured ZMP at the tick time: c'' = g / c_z (c - z)
        t += T_ns
        set_time(node, t)
        pos, vel, zmp = (0.004, -0.003), (0.02, -0.01), (0.001, 0.002)
        node._on_com_state(odometry(node, pos, vel))
        node._on_zmp_measured(zmp_point(node, zmp))
        node._on_tick()
        state = np.array([pos, vel, G / C_Z * (np.array(pos) - np.array(zmp))])
        res = core.step(state)
        assert_outputs_equal_result(caps, res, config)
        # CoM estimate without ZMP of its instant, 40 ms old: the acceleration the previous
        # plan has at its stamp, and the state advanced to the tick with the jerk commanded
        # (the last ZMP is 60 ms older than the estimate: never paired with it)
        pos, vel = (0.006, -0.002), (0.03, -0.012)
        set_time(node, t + 60_000_000)
        node._on_com_state(odometry(node, pos, vel, stamp=t + 60_000_000))
        t += T_ns
        set_time(node, t)
        node._on_tick()
        state = integrate(np.array([pos, vel, core.state_at(0.26)[2]]), res.plan.jerk[0], 0.04)
        res = core.step(state)
        assert_outputs_equal_result(caps, res, config)
        # no new estimate: open loop on the prediction
        t += T_ns
        set_time(node, t)
        node._on_tick()
        assert_outputs_equal_result(caps, core.step(None), config)
        assert node.core.open_loop_ticks == 3
        assert sum(node.dropped.values()) == 0
        # the stamps are the tick times
        assert _stamp_ns(caps['zmp'].last) == t
        assert _stamp_ns(caps['com_trajectory'].last) == t
    finally:
        node.destroy_node()


def test_time_jump_back_resets_the_input_stamps(ros_context):
    from rclpy.parameter import Parameter

    node = make_node(ros_context, [Parameter('use_sim_time', value=True)])
    try:
        caps = capture(node)
        t = 1000 * 10 ** 9
        set_time(node, t)
        node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0)))
        node._on_tick()
        assert node.core.open_loop_ticks == 0
        set_time(node, 10 ** 9)                # the simulation restarted
        plans = len(caps['com_trajectory'].msgs)
        node._on_tick()                        # no estimate yet: no plan, WARN
        assert len(caps['com_trajectory'].msgs) == plans and node.core.time_jumps == 1
        assert 'jumped back' in caps['/diagnostics'].last.status[0].message
        node._on_com_state(odometry(node, (0.001, 0.0), (0.0, 0.0)))
        assert node.dropped['com_state'] == 0, node.drop_reasons
        node._on_tick()                        # the estimate re-initialises, standing there
        assert node.core.reinitialisations == 1 and node.core.open_loop_ticks == 0
        assert node.last_result.report.found
        np.testing.assert_allclose(node.last_result.plan.com[0][0], (0.001, 0.0), atol=1e-12)
        status = caps['/diagnostics'].last.status[0]
        assert ord(status.level) == 1 and 'jumped back' in status.message
    finally:
        node.destroy_node()


def test_time_jump_forward_waits_for_an_estimate_and_reinitialises(ros_context):
    """A stall or a /clock jump longer than time_jump: no plan until the next estimate."""
    from rclpy.parameter import Parameter

    node = make_node(ros_context, [Parameter('use_sim_time', value=True)])
    T_ns = 100_000_000
    try:
        caps = capture(node)
        t = 1000 * 10 ** 9
        set_time(node, t)
        node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0)))
        node._on_tick()
        t += T_ns
        set_time(node, t)
        node._on_tick()                        # one period: no jump
        assert node.core.time_jumps == 0
        t += 11 * T_ns                         # 1.1 s > time_jump 1.0 s
        set_time(node, t)
        plans = len(caps['com_trajectory'].msgs)
        node._on_tick()
        assert node.core.time_jumps == 1 and len(caps['com_trajectory'].msgs) == plans
        node._on_com_state(odometry(node, (0.02, 0.01), (0.3, 0.0)))    # still moving
        t += T_ns
        set_time(node, t)
        node._on_tick()
        assert node.core.reinitialisations == 0 and len(caps['com_trajectory'].msgs) == plans
        node._on_com_state(odometry(node, (0.02, 0.01), (0.04, 0.0)))   # at rest
        t += T_ns
        set_time(node, t)
        node._on_tick()
        assert node.core.reinitialisations == 1 and len(caps['com_trajectory'].msgs) == plans + 1
        com = node.last_result.plan.com[0]          # from the estimate advanced to the sample
        assert abs(com[0][0] - (0.02 + 0.04 * 0.1)) < 1e-9 and abs(com[1][0] - 0.04) < 1e-9, (
            node.drop_reasons, node.core.state, com)
    finally:
        node.destroy_node()


def test_footsteps_topic_sets_the_plan(ros_context):
    from walking_mpc.nodes import msgs as conv

    node = make_node(ros_context, [plan_override()])
    try:
        caps = capture(node)
        for _ in range(9):
            tick(node)
        n_steps = len(node.mpc.timeline.steps)
        # send back footsteps/actual with the last two steps shortened: accepted
        msg = caps['footsteps/actual'].last
        msg.header.stamp = conv.ns_to_stamp(now_ns(node))
        del msg.points[-2:]
        del msg.joint_names[-2:]
        node._on_footsteps(msg)
        assert node.dropped['footsteps'] == 0
        assert len(node.mpc.timeline.steps) == n_steps - 2
        tick(node)
        assert node.last_result.report.found
        # an unstamped plan counts as stamped now, so it is not refused as out of order
        msg = copy.deepcopy(caps['footsteps/actual'].last)
        msg.header.stamp = conv.ns_to_stamp(0)
        node._on_footsteps(msg)
        assert node.dropped['footsteps'] == 0, node.drop_reasons
    finally:
        node.destroy_node()


def snapshot(node):
    tl = node.mpc.timeline
    goal = node.mpc.velocity_goal
    return ([(s.side, tuple(s.ref), tuple(s.actual), s.touchdown, s.ds_ticks, s.ss_ticks)
             for s in tl.steps], None if goal is None else tuple(goal))


def _footsteps(node, caps, stamp=None):
    """A valid plan: the node's own footsteps/actual, restamped."""
    from walking_mpc.nodes import msgs as conv
    msg = copy.deepcopy(caps['footsteps/actual'].last)
    msg.header.stamp = conv.ns_to_stamp(now_ns(node) if stamp is None else stamp)
    return msg


def bad_com_nan(node, caps):
    node._on_com_state(odometry(node, (float('nan'), 0.0), (0.0, 0.0)))


def bad_com_inf_velocity(node, caps):
    node._on_com_state(odometry(node, (0.0, 0.0), (0.0, float('inf'))))


def bad_com_frame(node, caps):
    node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0), frame='odom'))


def bad_com_out_of_order(node, caps):
    t = now_ns(node)
    node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0), stamp=t))
    tick(node)
    node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0), stamp=t - 50_000_000))


def bad_com_stale_on_arrival(node, caps):
    node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0), stamp=now_ns(node) - 10 ** 9))


def bad_com_stale_at_tick(node, caps):
    node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0),
                                stamp=now_ns(node) - 280_000_000))
    time.sleep(0.05)


def bad_com_future(node, caps):
    node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0), stamp=now_ns(node) + 3600 * 10 ** 9))


def bad_zmp_nan(node, caps):
    node._on_zmp_measured(zmp_point(node, (0.0, float('nan'))))


def bad_zmp_frame(node, caps):
    node._on_zmp_measured(zmp_point(node, (0.0, 0.0), frame=''))


def bad_cmd_vel_nan(node, caps):
    node._on_cmd_vel(twist(float('nan')))


def bad_cmd_vel_inf(node, caps):
    node._on_cmd_vel(twist(0.0, 0.0, float('-inf')))


def bad_footsteps_frame(node, caps):
    msg = _footsteps(node, caps)
    msg.header.frame_id = 'map'
    node._on_footsteps(msg)


def bad_footsteps_side(node, caps):
    msg = _footsteps(node, caps)
    msg.joint_names[2] = 'left_hand'
    node._on_footsteps(msg)


def bad_footsteps_nan(node, caps):
    msg = _footsteps(node, caps)
    msg.points[3].transforms[0].translation.y = float('nan')
    node._on_footsteps(msg)


def bad_footsteps_reach(node, caps):
    msg = _footsteps(node, caps)
    msg.points[3].transforms[0].translation.x += 0.5
    node._on_footsteps(msg)


def bad_footsteps_connect(node, caps):
    msg = _footsteps(node, caps)
    for point in msg.points:
        point.transforms[0].translation.y += 0.05
    node._on_footsteps(msg)


def bad_footsteps_alternate(node, caps):
    msg = _footsteps(node, caps)
    msg.joint_names[3] = msg.joint_names[2]
    node._on_footsteps(msg)


def bad_footsteps_future(node, caps):
    node._on_footsteps(_footsteps(node, caps, stamp=now_ns(node) + 3600 * 10 ** 9))


def bad_footsteps_out_of_order(node, caps):
    t = now_ns(node)
    node._on_footsteps(_footsteps(node, caps, stamp=t))
    assert node.dropped['footsteps'] == 0
    node._on_footsteps(_footsteps(node, caps, stamp=t - 10 ** 8))


BAD_INPUTS = [
    ('com_state', bad_com_nan, 'non-finite'),
    ('com_state', bad_com_inf_velocity, 'non-finite'),
    ('com_state', bad_com_frame, "frame 'odom'"),
    ('com_state', bad_com_out_of_order, 'out of order'),
    ('com_state', bad_com_stale_on_arrival, 'stale'),
    ('com_state', bad_com_stale_at_tick, 'stale'),
    ('com_state', bad_com_future, 'in the future'),
    ('zmp_measured', bad_zmp_nan, 'not finite'),
    ('zmp_measured', bad_zmp_frame, "frame ''"),
    ('cmd_vel', bad_cmd_vel_nan, 'not finite'),
    ('cmd_vel', bad_cmd_vel_inf, 'not finite'),
    ('footsteps', bad_footsteps_frame, "frame 'map'"),
    ('footsteps', bad_footsteps_side, 'rule side'),
    ('footsteps', bad_footsteps_nan, 'rule finite'),
    ('footsteps', bad_footsteps_reach, 'rule reach'),
    ('footsteps', bad_footsteps_connect, 'rule connect'),
    ('footsteps', bad_footsteps_alternate, 'rule alternate'),
    ('footsteps', bad_footsteps_future, 'in the future'),
    ('footsteps', bad_footsteps_out_of_order, 'out of order'),
]


@pytest.mark.parametrize('topic, corrupt, reason', BAD_INPUTS,
                         ids=[c.__name__[4:] for _, c, _ in BAD_INPUTS])
def test_bad_input_is_refused_and_the_node_keeps_ticking(ros_context, topic, corrupt, reason):
    node = make_node(ros_context, [plan_override()])
    try:
        caps = capture(node)
        for _ in range(3):
            tick(node)
        before = snapshot(node)
        next_tick = node.mpc.tick
        open_loop = node.core.open_loop_ticks
        corrupt(node, caps)
        for _ in range(2):
            tick(node)
        assert node.dropped[topic] >= 1
        assert reason in node.drop_reasons[topic], node.drop_reasons[topic]
        assert sum(node.dropped.values()) == node.dropped[topic]
        # the node kept ticking, on its own prediction, with the previous plan
        assert node.mpc.tick >= next_tick + 2
        assert node.last_result.report.found and not node.last_result.report.fallback
        assert node.core.open_loop_ticks >= open_loop + 1
        assert snapshot(node) == before
        status, values = diag_values(caps['/diagnostics'].last)
        assert values[f'dropped.{topic}'] == str(node.dropped[topic])
        assert reason in values[f'dropped.{topic}.reason']
        assert len(caps['zmp'].msgs) == node.mpc.tick
    finally:
        node.destroy_node()


def test_solver_failure_publishes_the_fallback_and_says_so(ros_context):
    from diagnostic_msgs.msg import DiagnosticStatus
    from walking_mpc.exceptions import WalkingMpcError

    node = make_node(ros_context, [plan_override()])
    try:
        caps = capture(node)
        for _ in range(4):
            tick(node)
        previous = node.last_result

        class Failing:
            wants_jerk_variable = False

            def solve(self, *args, **kwargs):
                raise WalkingMpcError('injected failure')

        real = node.mpc.backends
        node.mpc.use_backends(Failing())
        try:
            tick(node)
        finally:
            node.mpc.use_backends(*real)
        res = node.last_result
        assert res.report.fallback and not res.report.found
        # the previous plan shifted by one sample is what is published
        np.testing.assert_allclose(res.plan.jerk[:-1], previous.plan.jerk[1:], atol=1e-12)
        path = caps['zmp_preview'].last
        np.testing.assert_allclose([[p.pose.position.x, p.pose.position.y]
                                    for p in path.poses], res.plan.zmp, atol=1e-9)
        status, values = diag_values(caps['/diagnostics'].last)
        assert status.level == DiagnosticStatus.ERROR
        assert 'fallback' in status.message and 'injected failure' in status.message
        assert values['fallbacks'] == '1' and values['fallback'] == 'True'
        tick(node)
        assert node.last_result.report.found
        status, values = diag_values(caps['/diagnostics'].last)
        assert status.level != DiagnosticStatus.ERROR and values['fallbacks'] == '1'
    finally:
        node.destroy_node()


# ------------------------------------------------------------------------------ parameters
def test_parameter_changes_accepted_and_refused(ros_context):
    from rclpy.parameter import Parameter

    node = make_node(ros_context)
    try:
        capture(node)
        tick(node)
        ok = node.set_parameters([Parameter('mpc.formulation', value='l1')])[0]
        assert ok.successful, ok.reason
        tick(node)
        assert node.last_result.plan.formulation == 'l1' and node.last_result.report.found
        assert node.set_parameters([Parameter('penalty.l1_xi', value=10.0)])[0].successful
        assert node.mpc.config.penalty.l1_xi == 10.0
        refused = {
            'range': Parameter('mpc.alpha', value=-1.0),
            'read_only': Parameter('mpc.horizon_steps', value=10),
            'model': Parameter('lipm.com_height', value=0.3),
            'choice': Parameter('mpc.formulation', value='l3'),
            'cross': Parameter('mpc.ds_margin', value=0.05),
            'own': Parameter('state_timeout', value=0.0),
            'plan': Parameter('plan_file', value='plans/side.yaml'),
        }
        for why, parameter in refused.items():
            result = node.set_parameters([parameter])[0]
            assert not result.successful, why
            assert result.reason, why
        assert node.config.mpc.formulation == 'l1'
        assert node.config.mpc.horizon_steps == 15
        assert node.get_parameter('mpc.formulation').value == 'l1'
        assert node.set_parameters([Parameter('state_timeout', value=0.5)])[0].successful
        assert node.params.state_timeout == 0.5
        tick(node)
        assert node.last_result.report.found
    finally:
        node.destroy_node()


def test_out_of_range_override_at_construction_raises(ros_context):
    from rclpy.exceptions import InvalidParameterValueException
    from rclpy.parameter import Parameter
    from walking_mpc.exceptions import ConfigError

    with pytest.raises(InvalidParameterValueException):
        make_node(ros_context, [Parameter('mpc.alpha', value=-5.0)])
    with pytest.raises(InvalidParameterValueException):
        make_node(ros_context, [Parameter('state_timeout', value=100.0)])
    with pytest.raises(ConfigError):
        make_node(ros_context, [Parameter('mpc.ds_margin', value=0.05)])
    with pytest.raises(ConfigError):
        make_node(ros_context, [plan_override('plans/no_such_plan.yaml')])


def test_node_parameter_file(ros_context, tmp_path):
    from pathlib import Path

    import yaml
    from walking_mpc.estimation import EstimateGateParams
    from walking_mpc.generator_params import GeneratorParams
    from walking_mpc.nodes.pattern_generator import PatternGenerator
    from walking_mpc.params import find_config
    from walking_mpc.plausibility import PlanLimits

    path = find_config('walking_pattern_generator.yaml')
    data = yaml.safe_load(Path(path).read_text())
    values = data['walking_pattern_generator']['ros__parameters']
    groups = {'estimator', 'plausibility'}
    assert set(values) - groups == set(GeneratorParams().to_dict())
    assert values['estimator'] == EstimateGateParams().to_dict()
    assert values['plausibility'] == PlanLimits().to_dict()
    node = PatternGenerator(context=ros_context, cli_args=[
        '--ros-args', '--params-file', find_config(), '--params-file', path])
    try:
        assert node.params.to_dict() == {k: v for k, v in values.items() if k not in groups}
        assert node.core.estimator.params == EstimateGateParams()
        assert node.core.limits == PlanLimits()
    finally:
        node.destroy_node()
    # a file overriding them is applied (the plan is walked from start-up)
    custom = tmp_path / 'custom.yaml'
    custom.write_text(yaml.safe_dump({'walking_pattern_generator': {'ros__parameters': {
        'state_timeout': 0.5, 'plan_file': 'plans/side.yaml'}}}))
    node = PatternGenerator(context=ros_context, cli_args=[
        '--ros-args', '--params-file', find_config(), '--params-file', str(custom)])
    try:
        assert node.params.state_timeout == 0.5
        assert len(node.mpc.timeline.steps) > 2
    finally:
        node.destroy_node()


# ------------------------------------------------------------------------------ wiring
def test_twist_in_outputs_at_10_hz(ros_context, executor):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PointStamped, Twist
    from nav_msgs.msg import Odometry
    from rclpy.node import Node
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    from rclpy.parameter import Parameter

    node = make_node(ros_context, [Parameter('use_sim_time', value=True)])
    probe = Node('probe', context=ros_context)
    got = {'zmp': [], 'com': [], 'footsteps/actual': [], '/diagnostics': []}
    probe.create_subscription(PointStamped, 'zmp', got['zmp'].append, 10)
    probe.create_subscription(Odometry, 'com', got['com'].append, 10)
    probe.create_subscription(MultiDOFJointTrajectory, 'footsteps/actual',
                              got['footsteps/actual'].append, 10)
    probe.create_subscription(DiagnosticArray, '/diagnostics', got['/diagnostics'].append, 10)
    pub = probe.create_publisher(Twist, 'cmd_vel', 1)
    executor.add_node(node)
    executor.add_node(probe)
    clock = SimClock(ros_context, executor, [node])
    try:
        assert spin_until(executor, lambda: pub.get_subscription_count() > 0, 5.0)
        pub.publish(twist(0.05))
        assert spin_until(executor, lambda: node.mpc.velocity_goal is not None, 2.0)
        # one second of simulated time, published in 5 ms steps: 10 ticks of sample k at
        # t_0 + k T exactly, however late the callbacks run on the wall clock
        for msgs in got.values():
            msgs.clear()
        clock.advance(1.0)
        spin_until(executor, lambda: all(len(m) >= 10 for m in got.values()), 5.0)
        for topic, msgs in got.items():
            assert len(msgs) in (10, 11), (topic, len(msgs))   # both ends of the second
        stamps = [_stamp_ns(m) for m in got['zmp']]
        assert np.all(np.diff(stamps) == 100_000_000), np.diff(stamps)
        assert np.all(np.diff([_stamp_ns(m) for m in got['com']]) == 100_000_000)
        assert got['footsteps/actual'][-1].joint_names[0] in ('left_sole', 'right_sole')
        assert got['/diagnostics'][-1].status[0].name == 'walking_pattern_generator: mpc'
        assert len(got['footsteps/actual'][-1].points) > 2     # velocity mode planned steps
    finally:
        clock.close()
        executor.remove_node(node)
        executor.remove_node(probe)
        node.destroy_node()
        probe.destroy_node()


@pytest.mark.slow
def test_closed_loop_with_the_lipm_simulator(ros_context, executor):
    from nav_msgs.msg import Odometry
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from walking_mpc.footsteps import load_plan
    from walking_mpc.mpc import WalkingMpc
    from walking_mpc.nodes.simulator import LipmSimulator
    from walking_mpc.params import find_config

    sim_time = Parameter('use_sim_time', value=True)
    node = make_node(ros_context, [plan_override(), sim_time])
    # the estimator runs at 10 / T, as a real one would; each tick uses the latest state
    sim = LipmSimulator(context=ros_context, parameter_overrides=[Parameter('substeps', value=1),
                                                                  sim_time])
    probe = Node('probe', context=ros_context)
    states = []
    probe.create_subscription(Odometry, 'com_state', states.append, 50)
    for n in (node, sim, probe):
        executor.add_node(n)
    clock = SimClock(ros_context, executor, [node, sim])
    try:
        clock.advance(3.0)
        assert node.mpc.tick >= 29
        assert states
        # the loop was closed: estimates were used, nothing was dropped, nothing failed
        assert node.core.open_loop_ticks <= node.mpc.tick // 3, node.core.open_loop_ticks
        assert sum(node.dropped.values()) == 0, node.drop_reasons
        assert node.mpc.fallbacks == 0
        assert not node.last_result.report.diverging
        # the simulated CoM follows the plan: compare with the open-loop core at the same tick
        config = node.config
        core = WalkingMpc(config, load_plan(find_config('plans/forward.yaml'), config.gait))
        ticks = node.mpc.tick
        for _ in range(ticks):
            core.step(None)
        expected = core.predicted_state()[0]
        last = states[-1].pose.pose.position
        assert last.x > 0.08
        assert math.hypot(last.x - expected[0], last.y - expected[1]) < 0.03
    finally:
        clock.close()
        for n in (node, sim, probe):
            executor.remove_node(n)
            n.destroy_node()


def _key(msg):
    if hasattr(msg, 'header'):
        return (msg.header.stamp.sec, msg.header.stamp.nanosec)
    return (msg.markers[0].header.stamp.sec, msg.markers[0].header.stamp.nanosec)


def test_recording_round_trip(ros_context, executor, tmp_path):
    from rclpy.node import Node
    from test_recorder import assert_same
    from walking_mpc.tools.recorder import BagRecorder, message_class, read_bag, \
        WALKING_MPC_TOPICS

    from rclpy.parameter import Parameter

    topics = {t: WALKING_MPC_TOPICS[t] for t in OUTPUTS}
    node = make_node(ros_context, [plan_override(), Parameter('use_sim_time', value=True)])
    probe = Node('probe', context=ros_context)
    got = {t: [] for t in topics}
    for t, msgtype in topics.items():
        probe.create_subscription(message_class(msgtype), t, got[t].append, 100)
    bag = tmp_path / 'bag'
    recorder = BagRecorder(bag, topics, context=ros_context)
    for n in (node, probe, recorder):
        executor.add_node(n)
    clock = SimClock(ros_context, executor, [node])
    try:
        clock.advance(0.6)
        assert spin_until(executor, lambda: all(len(m) >= 5 for m in got.values()), 5.0)
        executor.remove_node(node)
        node.destroy_node()
        node = None
        spin_until(executor, lambda: False, 0.3)
    finally:
        clock.close()
        for n in (node, probe, recorder):
            if n is not None:
                executor.remove_node(n)
                n.destroy_node()
    data = read_bag(bag)
    for t in topics:
        name = '/' + t.lstrip('/')
        recorded = {_key(m): m for _, m in data[name]}
        received = {_key(m): m for m in got[t]}
        common = sorted(set(recorded) & set(received))
        assert len(common) >= 4, t
        for k in common:
            assert_same(received[k], recorded[k], t)


def test_main_runs_with_the_params_files_and_stops_on_sigint(ros_context, executor, domain_id):
    import os
    import subprocess
    import sys
    from pathlib import Path

    from geometry_msgs.msg import PointStamped
    from rclpy.node import Node
    from walking_mpc.params import find_config

    repo = Path(__file__).resolve().parents[1]
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONPATH=os.pathsep.join([str(repo), os.environ.get('PYTHONPATH', '')]))
    proc = subprocess.Popen(
        [sys.executable, '-m', 'walking_mpc.nodes.pattern_generator', '--ros-args',
         '--params-file', find_config(), '--params-file',
         find_config('walking_pattern_generator.yaml'), '-p', 'wait_for_estimate:=false'],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    probe = Node('main_probe', context=ros_context)
    got = []
    probe.create_subscription(PointStamped, 'zmp', got.append, 10)
    executor.add_node(probe)
    try:
        assert spin_until(executor, lambda: len(got) >= 3 or proc.poll() is not None, 30.0)
        assert proc.poll() is None and len(got) >= 3
    finally:
        stop_process(proc)
        executor.remove_node(probe)
        probe.destroy_node()
    output = proc.stdout.read()
    assert proc.returncode == 0, output
    assert 'Traceback' not in output, output


def test_consecutive_ticks_publish_independent_messages(ros_context, executor):
    """The node reuses its output objects; a message received earlier must never change."""
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Path
    from rclpy.node import Node
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    from walking_mpc.nodes import msgs as conv

    node = make_node(ros_context)
    probe = Node('probe', context=ros_context)
    topics = {'com_trajectory': MultiDOFJointTrajectory, 'zmp_preview': Path,
              'footsteps/actual': MultiDOFJointTrajectory, '/diagnostics': DiagnosticArray}
    got = {t: [] for t in topics}
    for topic, msg_type in topics.items():
        probe.create_subscription(msg_type, topic,
                                  lambda m, t=topic: got[t].append((m, copy.deepcopy(m))), 10)
    executor.add_node(node)
    executor.add_node(probe)
    try:
        node.destroy_timer(node._timer)          # only the explicit ticks publish
        node.mpc.set_velocity_goal(0.08, 0.0, 0.0)
        assert spin_until(executor, lambda: all(node.outputs[t].get_subscription_count() > 0
                                                for t in topics), 5.0)
        results = []
        for _ in range(2):
            tick(node)                           # one period of simulated time each
            results.append((node.last_result, node.tick_time_ns))
        assert spin_until(executor, lambda: all(len(m) >= 2 for m in got.values()), 5.0)
        for topic, msgs in got.items():
            (first, first_copy), (second, _) = msgs[0], msgs[1]
            assert first == first_copy, topic    # unchanged by the later tick
            assert first is not second, topic
            assert conv.stamp_to_ns(first.header.stamp) == results[0][1], topic
            assert conv.stamp_to_ns(second.header.stamp) == results[1][1], topic
        # and each holds its own tick's values (the CoM moves between ticks)
        for (res, _), (msg, _) in zip(results, got['com_trajectory']):
            x = [p.transforms[0].translation.x for p in msg.points]
            np.testing.assert_allclose(x, res.plan.com[:, 0, 0], atol=1e-9)
        assert (got['com_trajectory'][0][0].points[-1].transforms[0].translation.x
                != got['com_trajectory'][1][0].points[-1].transforms[0].translation.x)
    finally:
        executor.remove_node(node)
        executor.remove_node(probe)
        node.destroy_node()
        probe.destroy_node()


@pytest.mark.parametrize('timeout', [0.5, 0.0])
def test_cmd_vel_timeout_stops_the_walk(ros_context, timeout):
    """A goal older than cmd_vel_timeout (ROS time) stops the walk; 0 keeps it forever."""
    from rclpy.parameter import Parameter

    node = make_node(ros_context, [Parameter('cmd_vel_timeout', value=timeout)])
    try:
        caps = capture(node)
        tick(node)
        node._on_cmd_vel(twist(0.08))
        sent = now_ns(node)
        stopped_at = None
        for _ in range(40):                        # 4 s of simulated time, no more cmd_vel
            tick(node)
            goal = node.mpc.velocity_goal
            if stopped_at is None and goal is not None and not np.any(goal):
                stopped_at = now_ns(node)
                status, values = diag_values(caps['/diagnostics'].last)
                assert 'timeout' in values['cmd_vel'] and 'cmd_vel' in status.message
        tl = node.mpc.timeline
        if timeout == 0.0:
            assert stopped_at is None and tl.swing_target(node.mpc.tick) is not None
            return
        # the first tick more than 0.5 s after the goal arrived stops it
        assert (stopped_at - sent) * 1e-9 == pytest.approx(0.6)
        # ... the current step is finished, the feet closed, then the robot stands
        assert tl.standing(node.mpc.tick)
        left, right = ([s for s in tl.steps if s.side == side][-1] for side in ('left', 'right'))
        assert np.hypot(*(left.actual - right.actual)) == pytest.approx(
            node.config.gait.step_width, abs=1e-6)
        assert node.last_result.report.found and not node.last_result.report.diverging
        # a new goal walks again
        node._on_cmd_vel(twist(0.08))
        for _ in range(10):
            tick(node)
        assert node.mpc.timeline.swing_target(node.mpc.tick) is not None
    finally:
        node.destroy_node()


def test_non_normalised_and_future_stamps_are_refused(ros_context):
    node = make_node(ros_context)
    try:
        capture(node)
        tick(node)
        msg = odometry(node, (0.0, 0.0), (0.0, 0.0))
        msg.header.stamp.nanosec = 1_500_000_000          # not normalised
        node._on_com_state(msg)
        assert 'not normalised' in node.drop_reasons['com_state']
        tol = node.core.estimator.params.future_tolerance
        node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0),
                                    stamp=now_ns(node) + int(1.5 * tol * 1e9)))
        assert 'in the future' in node.drop_reasons['com_state']
        assert node.dropped['com_state'] == 2
        # within the tolerance: taken
        node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0),
                                    stamp=now_ns(node) + int(0.5 * tol * 1e9)))
        assert node.dropped['com_state'] == 2
    finally:
        node.destroy_node()


def test_waits_for_the_first_estimate_before_walking(ros_context):
    """wait_for_estimate: no plan (and no timeline progress) before the robot's state is known."""
    from diagnostic_msgs.msg import DiagnosticStatus
    from rclpy.parameter import Parameter

    node = make_node(ros_context, [plan_override(), Parameter('wait_for_estimate', value=True)])
    try:
        caps = capture(node)
        for _ in range(5):
            tick(node)
        assert node.mpc.tick == 0 and node.last_result is None and not caps['zmp'].msgs
        status, values = diag_values(caps['/diagnostics'].last)
        assert status.level == DiagnosticStatus.WARN and 'waiting' in status.message
        node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0)))
        tick(node)
        # sample 0 is the first tick with an estimate: the plan starts from there
        assert node.last_result.plan.tick == 0 and node.core.open_loop_ticks == 0
        assert node.epoch_ns == now_ns(node)
    finally:
        node.destroy_node()


def test_plans_beyond_max_plan_steps_are_refused_before_parsing(ros_context):
    from rclpy.parameter import Parameter

    node = make_node(ros_context, [plan_override(), Parameter('max_plan_steps', value=20)])
    try:
        caps = capture(node)
        for _ in range(3):
            tick(node)
        before = snapshot(node)
        msg = _footsteps(node, caps)
        while len(msg.points) <= 20:                 # a valid-looking plan, too long
            msg.points.append(copy.deepcopy(msg.points[-1]))
            msg.joint_names.append(msg.joint_names[-2])
        node._on_footsteps(msg)
        assert node.dropped['footsteps'] == 1
        assert 'rule size' in node.drop_reasons['footsteps']
        assert snapshot(node) == before
        tick(node)
        assert node.last_result.report.found
    finally:
        node.destroy_node()


def test_an_implausible_plan_is_replaced_and_the_stand_still_plan_held(ros_context):
    """
    A plan breaking plausibility.* is never published: the stand-still plan is, held (a
    cmd_vel does not release it) until a new footstep plan, with ERROR and the reason.
    """
    from diagnostic_msgs.msg import DiagnosticStatus
    from rclpy.parameter import Parameter
    from walking_mpc.plausibility import check_plan, PlanLimits

    node = make_node(ros_context, [plan_override()])
    try:
        caps = capture(node)
        for _ in range(12):                     # walking: the CoM moves
            tick(node)
        assert not node.core.implausible and node.core.implausible_plans == 0
        bad = node.set_parameters([Parameter('plausibility.max_com_velocity', value=-1.0)])
        assert not bad[0].successful and node.core.limits.max_com_velocity == 2.0
        assert node.set_parameters([Parameter('plausibility.max_com_velocity',
                                              value=0.01)])[0].successful
        tick(node)
        res = node.last_result
        published = caps['com_trajectory'].last
        status, values = diag_values(caps['/diagnostics'].last)
        assert status.level == DiagnosticStatus.ERROR
        assert 'implausible plan' in status.message and 'max_com_velocity 0.01' in status.message
        assert 'max_com_velocity' in values['implausible.reason']
        assert values['implausible_plans'] == '1'
        # what was published is the stand-still plan: at rest above the two feet on the ground
        feet = [s.actual[:2] for s in res.plan.footsteps if s.landed][-2:]
        np.testing.assert_allclose(res.plan.com[0, 0], np.mean(feet, axis=0), atol=1e-12)
        np.testing.assert_allclose(res.plan.com[0, 1], 0.0, atol=1e-12)
        first = published.points[0]
        assert (first.transforms[0].translation.x, first.transforms[0].translation.y) == \
            pytest.approx(tuple(res.plan.com[0, 0]), abs=1e-12)
        assert all(s.landed for s in res.plan.footsteps)
        assert check_plan(res.plan, PlanLimits(), node.mpc.T) == ''
        # bounds back to normal, a cmd_vel: still held
        assert node.set_parameters([Parameter('plausibility.max_com_velocity',
                                              value=2.0)])[0].successful
        node._on_cmd_vel(twist(0.08))
        for _ in range(3):
            tick(node)
        status, values = diag_values(caps['/diagnostics'].last)
        assert status.level == DiagnosticStatus.ERROR and 'holding' in status.message
        assert all(s.landed for s in node.last_result.plan.footsteps)
        # a new footstep plan (standing where it is) releases it; a cmd_vel walks again (the
        # stream stopped first with a zero goal: a live cmd_vel stream wins over a plan)
        node._on_cmd_vel(twist(0.0))
        node._on_footsteps(_footsteps(node, caps))
        tick(node)
        status, values = diag_values(caps['/diagnostics'].last)
        assert status.level != DiagnosticStatus.ERROR, status.message
        assert values['implausible.holding'] == ''
        node._on_cmd_vel(twist(0.08))
        for _ in range(3):
            tick(node)
        assert any(not s.landed for s in node.last_result.plan.footsteps)
        assert node.core.implausible_plans == 1
    finally:
        node.destroy_node()
