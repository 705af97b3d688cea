# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Round trip of the raw-CDR rosbag2 recorder: publish, record, close, read back, compare.

Messages of five types are published in a private context; the recorder stores the serialized
bytes in an MCAP bag under ``tmp_path``; the ``rosbags`` reader deserializes them and every
field is compared with what was published.
"""
import array
import os

import numpy as np
import pytest

from helpers.process import stop_process, subprocess_env
from helpers.ros import spin_until

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

pytestmark = pytest.mark.ros

TOPICS = {
    'zmp_measured': 'geometry_msgs/msg/PointStamped',
    'com_state': 'nav_msgs/msg/Odometry',
    'com_trajectory': 'trajectory_msgs/msg/MultiDOFJointTrajectory',
    'footstep_markers': 'visualization_msgs/msg/MarkerArray',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
}


def assert_same(ros_msg, bag_msg, path='msg'):
    """Compare an rclpy message with a rosbags dataclass, field by field, recursively."""
    if hasattr(ros_msg, 'get_fields_and_field_types'):
        for name in ros_msg.get_fields_and_field_types():
            assert_same(getattr(ros_msg, name), getattr(bag_msg, name), f'{path}.{name}')
    elif isinstance(ros_msg, (list, tuple)) and ros_msg and \
            hasattr(ros_msg[0], 'get_fields_and_field_types'):
        assert len(ros_msg) == len(bag_msg), path
        for k, (a, b) in enumerate(zip(ros_msg, bag_msg)):
            assert_same(a, b, f'{path}[{k}]')
    elif isinstance(ros_msg, (list, tuple, array.array, np.ndarray)):
        assert len(ros_msg) == len(bag_msg), path
        if len(ros_msg) and isinstance(ros_msg[0], str):
            assert list(ros_msg) == list(bag_msg), path
        else:
            np.testing.assert_array_equal(np.asarray(ros_msg), np.asarray(bag_msg), path)
    elif isinstance(ros_msg, bytes) and len(ros_msg) == 1:   # rclpy 'byte' vs rosbags int
        assert ros_msg[0] == bag_msg, path
    else:
        assert ros_msg == bag_msg, f'{path}: {ros_msg!r} != {bag_msg!r}'


def make_messages(k):
    """One message per topic; ``k`` varies the contents."""
    from builtin_interfaces.msg import Duration
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import PointStamped, Transform, Twist
    from nav_msgs.msg import Odometry
    from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint
    from visualization_msgs.msg import Marker, MarkerArray

    point = PointStamped()
    point.header.frame_id = 'world'
    point.header.stamp.sec, point.header.stamp.nanosec = 10 + k, 5000 * k
    point.point.x, point.point.y, point.point.z = 0.1 * k, -0.2, 1e-9
    odom = Odometry()
    odom.header.frame_id, odom.child_frame_id = 'world', 'com'
    odom.pose.pose.position.x = 0.01 * k
    odom.pose.pose.orientation.w = 1.0
    odom.pose.covariance = [float(i) for i in range(36)]
    odom.twist.twist.linear.y = -0.5 * k
    traj = MultiDOFJointTrajectory()
    traj.header.frame_id = 'world'
    traj.joint_names = ['com']
    for j in range(3):
        tr, vel, acc = Transform(), Twist(), Twist()
        tr.translation.x, tr.translation.z = 0.02 * j + k, 0.26
        tr.rotation.w = 1.0
        vel.linear.x, acc.linear.y = 0.1 * j, -0.3 * j
        traj.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tr], velocities=[vel], accelerations=[acc],
            time_from_start=Duration(sec=0, nanosec=100_000_000 * j)))
    markers = MarkerArray()
    for j in range(2):
        m = Marker()
        m.header.frame_id = 'world'
        m.ns, m.id, m.type, m.action = 'footsteps', j + 10 * k, Marker.CUBE, Marker.ADD
        m.scale.x, m.scale.y, m.scale.z = 0.1, 0.05, 0.01
        m.color.r, m.color.a = 1.0, 0.5
        m.text = f'step {j}'
        markers.markers.append(m)
    diag = DiagnosticArray()
    diag.status = [DiagnosticStatus(level=DiagnosticStatus.WARN, name='mpc', message='slow',
                                    hardware_id='', values=[KeyValue(key='solve_time',
                                                                     value=str(0.001 * k))])]
    return {'zmp_measured': point, 'com_state': odom, 'com_trajectory': traj,
            'footstep_markers': markers, '/diagnostics': diag}


def test_record_and_read_back(ros_context, executor, tmp_path):
    from rclpy.node import Node
    from walking_mpc.tools.recorder import BagRecorder, message_class, read_bag

    bag = tmp_path / 'bag'
    recorder = BagRecorder(bag, TOPICS, context=ros_context)
    talker = Node('talker', context=ros_context)
    pubs = {t: talker.create_publisher(message_class(m), t, 100) for t, m in TOPICS.items()}
    executor.add_node(recorder)
    executor.add_node(talker)
    try:
        assert spin_until(executor, lambda: all(
            p.get_subscription_count() > 0 for p in pubs.values()), 5.0)
        sent = []
        for k in range(4):
            msgs = make_messages(k)
            for topic, msg in msgs.items():
                pubs[topic].publish(msg)
            sent.append(msgs)
            n = len(sent)
            assert spin_until(executor, lambda: all(c == n for c in recorder.counts.values()),
                              5.0), recorder.counts
    finally:
        recorder.destroy_node()
        talker.destroy_node()
    assert (bag / 'metadata.yaml').is_file()
    assert list(bag.glob('*.mcap'))
    data = read_bag(bag)
    assert set(data) == {'/' + t.lstrip('/') for t in TOPICS}
    for topic in TOPICS:
        got = data['/' + topic.lstrip('/')]
        assert len(got) == len(sent)
        times = [t for t, _ in got]
        assert times == sorted(times)
        for msgs, (_, bag_msg) in zip(sent, got):
            assert_same(msgs[topic], bag_msg, topic)


def test_metadata_is_rosbag2_v9_mcap_with_definitions(ros_context, executor, tmp_path):
    import yaml
    from walking_mpc.tools.recorder import BagRecorder

    bag = tmp_path / 'bag'
    recorder = BagRecorder(bag, {'zmp_measured': TOPICS['zmp_measured']}, context=ros_context)
    recorder.destroy_node()
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9
    assert meta['storage_identifier'] == 'mcap'
    topic = meta['topics_with_message_count'][0]['topic_metadata']
    assert topic['name'] == '/zmp_measured'
    assert topic['type'] == 'geometry_msgs/msg/PointStamped'
    assert topic['serialization_format'] == 'cdr'
    assert topic['type_description_hash'].startswith('RIHS01_')


def test_parse_topics():
    from walking_mpc.tools.recorder import parse_topics, WALKING_MPC_TOPICS

    assert parse_topics(['com_state'], False) == {'com_state': 'nav_msgs/msg/Odometry'}
    assert parse_topics(['x:std_msgs/msg/String'], False) == {'x': 'std_msgs/msg/String'}
    assert parse_topics([], True) == WALKING_MPC_TOPICS
    with pytest.raises(ValueError):
        parse_topics(['unknown_topic'], False)


def test_cli_records_until_sigint(ros_context, executor, tmp_path, domain_id):
    import subprocess
    import sys

    from geometry_msgs.msg import PointStamped
    from rclpy.node import Node
    from walking_mpc.tools.recorder import read_bag

    env = subprocess_env(domain_id)
    bag = tmp_path / 'cli_bag'
    proc = subprocess.Popen([sys.executable, '-m', 'walking_mpc.tools.recorder', '-o', str(bag),
                             'zmp_measured'], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    talker = Node('cli_talker', context=ros_context)
    pub = talker.create_publisher(PointStamped, 'zmp_measured', 10)
    executor.add_node(talker)
    try:
        assert spin_until(executor, lambda: pub.get_subscription_count() > 0
                          or proc.poll() is not None, 30.0)
        assert proc.poll() is None, proc.stdout.read()
        for k in range(5):
            msg = PointStamped()
            msg.header.frame_id = 'world'
            msg.point.x = float(k)
            pub.publish(msg)
            spin_until(executor, lambda: False, 0.05)
        spin_until(executor, lambda: False, 0.5)
    finally:
        stop_process(proc)
        talker.destroy_node()
    output = proc.stdout.read()
    assert proc.returncode == 0, output
    data = read_bag(bag)
    assert [m.point.x for _, m in data['/zmp_measured']] == [0.0, 1.0, 2.0, 3.0, 4.0]
