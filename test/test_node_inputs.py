# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The generator's inputs (issue 21): taken at the tick, bounded, sized before deserialisation,
never silent; the epoch on the timer's grid; safety parameters reported; safe network defaults.

Simulated ROS time throughout (``tick``, ``_on_tick(nominal_ns=...)``); messages that go over
DDS are waited for with :func:`helpers.ros.wait_queued` (no sleep, bounded).
"""
import copy
import os
import subprocess
import sys

import numpy as np
import pytest

from walking_mpc.verdicts import CommandStatus

from helpers.ros import (capture, diag_values, estimate, make_generator as make_node, now_ns,
                         odometry, set_time, tick, twist, wait_queued, zmp_point)

pytestmark = pytest.mark.ros

NS = 1_000_000_000
T_NS = 100_000_000


def _level(caps):
    status, values = diag_values(caps['/diagnostics'].last)
    return ord(status.level), status.message, values


def test_inputs_are_taken_at_the_tick_at_most_input_depth_per_topic(ros_context):
    """1000 estimates between two ticks: no callback runs, the tick takes the newest 50."""
    import rclpy
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    node = make_node(ros_context)
    peer = None
    ex = SingleThreadedExecutor(context=ros_context)
    try:
        caps = capture(node)
        peer = rclpy.create_node('peer', context=ros_context)
        pub = peer.create_publisher(Odometry, 'com_state',
                                    QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
        node.destroy_timer(node._timer)         # only the ticks below take inputs
        tick(node)
        ex.add_node(node)
        ex.add_node(peer)
        t = now_ns(node)
        for i in range(1000):
            pub.publish(odometry(node, (0.0, 0.0), (0.0, 0.0), stamp=t - (1000 - i) * 100_000))
        assert wait_queued(node, 'com_state')
        for _ in range(20):
            ex.spin_once(timeout_sec=0.0)      # the executor never runs an input callback
        assert node.taken['com_state'] == 0
        tick(node)
        depth = node.params.input_depth
        assert 0 < node.taken['com_state'] <= depth
        assert node.dropped['com_state'] == 0
        # the newest estimate was taken (stamps in order, the last one 0.1 ms before t)
        assert node.inputs.last_stamp['com_state'] == t - 100_000
        status, values = diag_values(caps['/diagnostics'].last)
        assert values['taken.com_state'] == str(node.taken['com_state'])
    finally:
        ex.shutdown(timeout_sec=1.0)
        node.destroy_node()
        if peer is not None:
            peer.destroy_node()


def test_a_cmd_vel_queued_during_a_stall_counts_from_the_tick_that_takes_it(ros_context):
    """The issue's spurious 'cmd_vel timeout' after a stall: the queued goal is taken first."""
    import rclpy
    from geometry_msgs.msg import Twist

    node = make_node(ros_context)
    peer = rclpy.create_node('commander', context=ros_context)
    try:
        caps = capture(node)
        pub = peer.create_publisher(Twist, 'cmd_vel', 10)
        tick(node)
        node._on_cmd_vel(twist(0.05))
        for _ in range(3):
            tick(node)
        # the generator stalls 0.9 s (> cmd_vel_timeout 0.5 s, < time_jump 1 s: a stall, not
        # a time jump); the commander kept streaming, its latest goal is queued
        set_time(node, now_ns(node) + 9 * T_NS)
        pub.publish(twist(0.05))
        assert wait_queued(node, 'cmd_vel')
        tick(node)
        assert node.taken['cmd_vel'] == 1
        assert node.core.command.kind is CommandStatus.FRESH
        assert np.any(node.mpc.velocity_goal)          # still walking: no timeout
        level, message, values = _level(caps)
        assert values['cmd_vel'] == 'fresh'
        assert 'stall' in message and level == 1       # the stall itself is reported
        assert values['skipped_samples'] != '0'
    finally:
        node.destroy_node()
        peer.destroy_node()


def test_the_epoch_is_the_nominal_time_of_the_first_timer_call(ros_context):
    """late_ticks means what it says: calls 0-45 ms late after a first one 30 ms late."""
    rng = np.random.default_rng(3)
    lateness = [30_000_000] + [int(x) for x in rng.uniform(0, 45e6, 40)]
    results = {}
    for nominal in (True, False):
        node = make_node(ros_context)
        try:
            capture(node)
            grid0 = now_ns(node) + T_NS
            for k, late in enumerate(lateness):
                set_time(node, grid0 + k * T_NS + late)
                node._on_tick(nominal_ns=grid0 + k * T_NS if nominal else None)
            results[nominal] = (node.core.late_ticks, node.epoch_ns - grid0,
                                node.core.max_lateness_ns)
        finally:
            node.destroy_node()
    assert results[True][:2] == (0, 0)
    assert results[True][2] == max(lateness)          # lateness measured from the grid
    late_old, offset_old, _ = results[False]
    assert offset_old == 30_000_000 and late_old == sum(x < 30_000_000 for x in lateness[1:])


def _plan_msg(node, caps):
    from walking_mpc.nodes import msgs as conv
    msg = copy.deepcopy(caps['footsteps/actual'].last)
    msg.header.stamp = conv.ns_to_stamp(now_ns(node))
    return msg


@pytest.mark.parametrize('field', ['joint_names', 'points', 'bytes'])
def test_oversized_plans_are_refused_before_deserialisation_naming_the_field(ros_context,
                                                                             field):
    from rclpy.serialization import serialize_message
    from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

    node = make_node(ros_context, plan='plans/forward.yaml')
    try:
        caps = capture(node)
        for _ in range(3):
            tick(node)
        msg = MultiDOFJointTrajectory()
        msg.header.frame_id = 'world'
        if field == 'joint_names':
            msg.joint_names = ['left_sole'] * 1_000_000
        elif field == 'points':
            msg.points = [MultiDOFJointTrajectoryPoint() for _ in range(501)]
        else:
            msg.joint_names = ['x' * 600_000]          # 1 name, 0.6 MB > 4096 + 500 KiB
        data = serialize_message(msg)
        node._on_footsteps(data)
        reason = node.drop_reasons['footsteps']
        assert 'before deserialisation' in reason and node.dropped['footsteps'] == 1
        if field == 'bytes':
            assert f'{len(data)} bytes serialized > {4096 + 1024 * 500}' in reason
        else:
            n = 1_000_000 if field == 'joint_names' else 501
            assert f'{field} has {n} entries > max_plan_steps 500' in reason
        tick(node)
        level, message, values = _level(caps)
        assert level == 1 and values['notices.dropped.footsteps'] == '1'
        # a good plan (the node's own) still parses from its bytes
        node._on_footsteps(serialize_message(_plan_msg(node, caps)))
        assert node.dropped['footsteps'] == 1
    finally:
        node.destroy_node()


def test_truncated_or_garbage_bytes_on_every_input_are_dropped_never_raised(ros_context):
    from rclpy.serialization import serialize_message

    node = make_node(ros_context, plan='plans/forward.yaml')
    try:
        caps = capture(node)
        for _ in range(2):
            tick(node)
        good = {'com_state': serialize_message(odometry(node, (0.0, 0.0), (0.0, 0.0))),
                'zmp_measured': serialize_message(zmp_point(node, (0.0, 0.0))),
                'cmd_vel': serialize_message(twist(0.05)),
                'footsteps': serialize_message(_plan_msg(node, caps))}
        handlers = {'com_state': node._on_com_state, 'zmp_measured': node._on_zmp_measured,
                    'cmd_vel': node._on_cmd_vel, 'footsteps': node._on_footsteps}
        for topic, data in good.items():
            for cut in sorted({0, 1, 2, 4, 8, 12, 16, 20, len(data) // 2}):
                before = node.dropped[topic]
                handlers[topic](data[:cut])               # never raises
                assert node.dropped[topic] == before + 1, (topic, cut)
            handlers[topic](data[:-1])      # the fields read may all be there: no raise
            handlers[topic](bytes(range(256)) * 3)       # garbage: dropped or taken, no raise
        tick(node)
        assert node.last_result.report.found
    finally:
        node.destroy_node()


def test_implausible_cmd_vel_is_refused_and_a_clamp_reported(ros_context):
    node = make_node(ros_context)
    try:
        caps = capture(node)
        tick(node)
        node._on_cmd_vel(twist(1e3, 0.0, 1e3))
        assert node.dropped['cmd_vel'] == 1
        assert 'cmd_vel_max_linear' in node.drop_reasons['cmd_vel']
        assert node.mpc.velocity_goal is None            # nothing applied
        tick(node)
        level, message, _ = _level(caps)
        assert level == 1 and 'dropped.cmd_vel' in message and '1000 m/s' in message
        # within the bound, beyond the step limits: followed clamped, and said so
        node._on_cmd_vel(twist(0.5))
        tick(node)
        level, message, _ = _level(caps)
        assert level == 1 and 'cmd_vel clamped to the step limits: linear.x 0.5 ->' in message
        assert node.dropped['cmd_vel'] == 1
        # the notices clear after notice_hold (2 s) of good input (closed loop)
        for _ in range(25):
            node._on_cmd_vel(twist(0.05))
            node._on_com_state(estimate(node))
            tick(node)
        level, message, values = _level(caps)
        assert level == 0, message
        assert values['notices.dropped.cmd_vel'] == '1'
    finally:
        node.destroy_node()


def test_a_plan_is_refused_while_cmd_vel_streams_and_cmd_vel_overrides_a_plan(ros_context):
    node = make_node(ros_context, plan='plans/forward.yaml')
    try:
        caps = capture(node)
        for _ in range(3):
            tick(node)
        plan = _plan_msg(node, caps)
        # walking the plan: a cmd_vel takes over, reported
        node._on_cmd_vel(twist(0.05))
        tick(node)
        level, message, values = _level(caps)
        assert level == 1 and 'cmd_vel overrides the footstep plan' in message
        assert values['command_source'] == 'cmd_vel'
        # while it streams, a plan is refused with the reason
        plan.header.stamp = caps['footsteps/actual'].last.header.stamp
        node._on_footsteps(plan)
        assert node.dropped['footsteps'] == 1
        assert 'rule source' in node.drop_reasons['footsteps']
        assert 'cmd_vel is streaming' in node.drop_reasons['footsteps']
        assert np.any(node.mpc.velocity_goal)
    finally:
        node.destroy_node()


@pytest.mark.parametrize('kind', ['stale', 'out of order'])
def test_stale_and_out_of_order_estimates_raise_the_diagnostics(ros_context, kind):
    node = make_node(ros_context)
    try:
        caps = capture(node)
        tick(node)
        if kind == 'out of order':
            node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0)))
            tick(node)
        node._on_com_state(odometry(node, (0.0, 0.0), (0.0, 0.0), stamp=now_ns(node) - 2 * NS))
        tick(node)
        level, message, values = _level(caps)
        assert level == 1 and 'dropped.com_state: ' in message and kind in message
        assert values['dropped.com_state'] == '1'
    finally:
        node.destroy_node()


def test_safety_parameters_changed_at_runtime_are_logged_and_reported(ros_context):
    from rclpy.parameter import Parameter

    node = make_node(ros_context)
    try:
        caps = capture(node)
        tick(node)
        assert _level(caps)[0] == 0
        res = node.set_parameters([Parameter('estimator.innovation_position', value=10.0),
                                   Parameter('cmd_vel_timeout', value=0.0)])
        assert all(r.successful for r in res)
        tick(node)
        level, message, values = _level(caps)
        assert level == 1
        assert 'safety parameters changed at runtime' in message
        assert 'estimator.innovation_position 0.008 -> 10.0' in message
        assert 'cmd_vel_timeout 0.5 -> 0.0' in message
        assert values['safety.cmd_vel_timeout'] == '0.0'
        # back to the start-up values: no longer reported
        node.set_parameters([Parameter('estimator.innovation_position', value=0.008),
                             Parameter('cmd_vel_timeout', value=0.5)])
        tick(node)
        assert 'safety parameters' not in _level(caps)[1]
    finally:
        node.destroy_node()


def test_discovery_stays_on_the_host_unless_the_user_chose():
    from walking_mpc.nodes import keep_discovery_local
    env = {}
    assert keep_discovery_local(env) == 'LOCALHOST'
    assert env == {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    env = {'ROS_AUTOMATIC_DISCOVERY_RANGE': ''}
    assert keep_discovery_local(env) == 'LOCALHOST'
    for chosen in ('SUBNET', 'SYSTEM_DEFAULT', 'OFF', 'LOCALHOST'):
        env = {'ROS_AUTOMATIC_DISCOVERY_RANGE': chosen}
        assert keep_discovery_local(env) == chosen
        assert env == {'ROS_AUTOMATIC_DISCOVERY_RANGE': chosen}
    env = {'ROS_LOCALHOST_ONLY': '0'}
    keep_discovery_local(env)
    assert 'ROS_AUTOMATIC_DISCOVERY_RANGE' not in env


def test_fast_dds_readers_free_their_payloads_unless_the_user_chose_profiles():
    """The nodes' Fast DDS XML: DYNAMIC readers (a refused 16 MB plan is not kept)."""
    import xml.etree.ElementTree as ET
    from walking_mpc.nodes import bound_reader_memory
    env = {}
    path = bound_reader_memory(env)
    assert env == {'FASTRTPS_DEFAULT_PROFILES_FILE': path, 'RMW_FASTRTPS_USE_QOS_FROM_XML': '1'}
    ns = {'p': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
    root = ET.parse(path).getroot()
    readers = root.findall('p:data_reader', ns)
    writers = root.findall('p:data_writer', ns)
    assert [r.get('is_default_profile') for r in readers + writers] == ['true', 'true']
    assert readers[0].find('p:historyMemoryPolicy', ns).text == 'DYNAMIC'
    # the writers keep rmw_fastrtps' own defaults (the XML decides them once it is used)
    assert writers[0].find('p:historyMemoryPolicy', ns).text == 'PREALLOCATED_WITH_REALLOC'
    assert writers[0].find('p:qos/p:publishMode/p:kind', ns).text == 'ASYNCHRONOUS'
    for chosen in ({'FASTRTPS_DEFAULT_PROFILES_FILE': '/mine.xml'},
                   {'FASTDDS_DEFAULT_PROFILES_FILE': '/mine.xml'},
                   {'RMW_FASTRTPS_USE_QOS_FROM_XML': '0'},
                   {'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'}):
        env = dict(chosen)
        assert bound_reader_memory(env) is None and env == chosen


def test_spin_node_sets_the_range_before_rclpy_init(monkeypatch):
    import rclpy
    from walking_mpc.nodes import spin_node

    seen = {}

    def fake_init(args=None):
        seen['range'] = os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE')
        raise RuntimeError('stop here')

    monkeypatch.delenv('ROS_AUTOMATIC_DISCOVERY_RANGE', raising=False)
    monkeypatch.delenv('ROS_LOCALHOST_ONLY', raising=False)
    monkeypatch.setattr(rclpy, 'init', fake_init)
    with pytest.raises(SystemExit):
        spin_node(lambda: None, [])
    assert seen['range'] == 'LOCALHOST'
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'SUBNET')
    with pytest.raises(SystemExit):
        spin_node(lambda: None, [])
    assert seen['range'] == 'SUBNET'


def test_a_node_with_security_enforced_never_runs_unprotected(tmp_path):
    """
    SROS2: with ROS_SECURITY_ENABLE and Enforce the node runs secured or not at all.

    The keystore's enclave holds placeholder files (no ``ros2 security`` CLI in the wheels):
    a Fast DDS with the security plugins refuses the certificates, the Fast DDS of the PyPI
    wheels has no security plugins at all and refuses to create the participant. Either way
    the node must exit 1 with one line, never start without DDS security.
    """
    enclave = tmp_path / 'keystore' / 'enclaves' / 'walking_mpc'
    enclave.mkdir(parents=True)
    for name in ('identity_ca.cert.pem', 'cert.pem', 'key.pem', 'permissions_ca.cert.pem',
                 'governance.p7s', 'permissions.p7s'):
        (enclave / name).write_text('placeholder\n')
    env = dict(os.environ, ROS_SECURITY_ENABLE='true', ROS_SECURITY_STRATEGY='Enforce',
               ROS_SECURITY_KEYSTORE=str(tmp_path / 'keystore'),
               ROS_DOMAIN_ID=str(os.getpid() % 200 + 20))
    proc = subprocess.run([sys.executable, '-m', 'walking_mpc.nodes.simulator', '--ros-args',
                           '--enclave', '/walking_mpc'], env=env, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    errors = [line for line in proc.stderr.splitlines() if ': error: ' in line]
    assert len(errors) == 1 and 'Traceback' not in proc.stderr
    assert 'security' in errors[0].lower(), errors
