# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The nao_lola / biped_interfaces packages: definitions, the cache, the build, the types on DDS.

The definitions are checked against the ros-sports interface facts written out here (package,
message, field names and types); the built types are published and received between two rclpy
endpoints, in this process and from a fresh process that finds the build at start-up as a node
does (``walking_mpc.tools.interfaces.ensure``).
"""
import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

from helpers.process import REPO
from walking_mpc.tools import interfaces

pytestmark = [pytest.mark.ros]

#: ros-sports' published interfaces (package/Message: [(type, field)]), the subset we use
INTERFACE_FACTS = {
    'nao_lola_command_msgs/JointPositions': [('uint8[]', 'indexes'), ('float32[]', 'positions')],
    'nao_lola_command_msgs/JointStiffnesses': [('uint8[]', 'indexes'),
                                               ('float32[]', 'stiffnesses')],
    'nao_lola_sensor_msgs/JointPositions': [('float32[25]', 'positions')],
    'nao_lola_sensor_msgs/JointStiffnesses': [('float32[25]', 'stiffnesses')],
    'nao_lola_sensor_msgs/Accelerometer': [('float32', 'x'), ('float32', 'y'), ('float32', 'z')],
    'nao_lola_sensor_msgs/Gyroscope': [('float32', 'x'), ('float32', 'y'), ('float32', 'z')],
    'nao_lola_sensor_msgs/Angle': [('float32', 'x'), ('float32', 'y')],
    'nao_lola_sensor_msgs/FSR': [('float32', f'{s}_foot_{c}') for s in 'lr'
                                 for c in ('front_left', 'front_right', 'back_left',
                                           'back_right')],
    'nao_lola_sensor_msgs/Touch': [('bool', 'head_front'), ('bool', 'head_middle'),
                                   ('bool', 'head_rear')],
    'nao_lola_sensor_msgs/Buttons': [('bool', 'chest'), ('bool', 'l_foot_bumper_left'),
                                     ('bool', 'l_foot_bumper_right'),
                                     ('bool', 'r_foot_bumper_left'),
                                     ('bool', 'r_foot_bumper_right')],
    'biped_interfaces/SolePoses': [('geometry_msgs/Pose', 'l_sole'),
                                   ('geometry_msgs/Pose', 'r_sole')],
    # ROS 2 geometry2's tf2_msgs (the standard /tf message), built where it is not installed
    'tf2_msgs/TFMessage': [('geometry_msgs/TransformStamped[]', 'transforms')],
}
LOLA = ['HEADYAW', 'HEADPITCH', 'LSHOULDERPITCH', 'LSHOULDERROLL', 'LELBOWYAW', 'LELBOWROLL',
        'LWRISTYAW', 'LHIPYAWPITCH', 'LHIPROLL', 'LHIPPITCH', 'LKNEEPITCH', 'LANKLEPITCH',
        'LANKLEROLL', 'RHIPROLL', 'RHIPPITCH', 'RKNEEPITCH', 'RANKLEPITCH', 'RANKLEROLL',
        'RSHOULDERPITCH', 'RSHOULDERROLL', 'RELBOWYAW', 'RELBOWROLL', 'RWRISTYAW', 'LHAND',
        'RHAND']


def parse_msg(path: Path) -> tuple[list, dict]:
    """Fields [(type, name)] and constants {name: value} of a .msg file (comments dropped)."""
    fields, constants = [], {}
    for line in path.read_text().splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        kind, rest = line.split(None, 1)
        if '=' in rest:
            name, value = rest.split('=', 1)
            constants[name.strip()] = int(value)
        else:
            fields.append((kind, rest.strip()))
    return fields, constants


def test_definitions_are_the_ros_sports_interfaces():
    src = interfaces.source_dir()
    for name, facts in INTERFACE_FACTS.items():
        pkg, msg = name.split('/')
        fields, _ = parse_msg(src / pkg / 'msg' / f'{msg}.msg')
        assert fields == facts, name
    for pkg in ('nao_lola_command_msgs', 'nao_lola_sensor_msgs'):
        fields, constants = parse_msg(src / pkg / 'msg' / 'JointIndexes.msg')
        assert fields == []
        assert constants == {**{n: i for i, n in enumerate(LOLA)}, 'NUMJOINTS': 25}
    # every .msg is listed in its CMakeLists (rosidl_generate_interfaces)
    for pkg in interfaces.PACKAGES:
        cmake = (src / pkg / 'CMakeLists.txt').read_text()
        for path in (src / pkg / 'msg').glob('*.msg'):
            assert f'"msg/{path.name}"' in cmake, (pkg, path.name)


def test_cache_key_follows_the_definitions(tmp_path):
    src = tmp_path / 'interfaces'
    shutil.copytree(interfaces.source_dir(), src)
    key = interfaces.cache_key(src)
    assert key == interfaces.cache_key(interfaces.source_dir())      # same content, same key
    path = src / 'nao_lola_sensor_msgs' / 'msg' / 'Angle.msg'
    path.write_text(path.read_text() + 'float32 z\n')
    assert interfaces.cache_key(src) != key
    path.write_text(path.read_text().replace('float32 z\n', ''))
    assert interfaces.cache_key(src) == key


def test_build_is_idempotent(nao_types):
    """A finished build is found, not rebuilt: the install and its marker stay as they are."""
    install = interfaces.install_dir()
    assert interfaces.is_built()
    marker = install / 'complete'
    before = marker.stat().st_mtime_ns
    lines = []
    assert interfaces.build(log=lines.append) == install
    assert lines == [f'interfaces: up to date in {install}']
    assert marker.stat().st_mtime_ns == before


def test_build_impossible_is_a_clear_error(tmp_path):
    """No CMake on PATH, nothing built: one line that says what is missing, exit status 1."""
    env = dict(os.environ, XDG_CACHE_HOME=str(tmp_path), PATH=str(tmp_path / 'empty'),
               PYTHONPATH=str(REPO))
    env.pop('_ROS_WHEELS_BOOTSTRAP_COMPLETE', None)
    code = ('import sys; from walking_mpc.tools import interfaces as i; '
            'i.missing_packages = lambda: list(i.PACKAGES); '
            'from walking_mpc.cli import main; sys.exit(main(["interfaces", "build"]))')
    done = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 1, done.stdout + done.stderr
    assert 'cannot build the interface packages: no cmake on PATH' in done.stderr
    assert not any(tmp_path.joinpath('walking_mpc').rglob('complete'))


def test_missing_and_unbuilt_is_refused_with_the_command(tmp_path, monkeypatch):
    monkeypatch.setenv('XDG_CACHE_HOME', str(tmp_path))
    monkeypatch.setattr(interfaces, 'missing_packages', lambda: ['nao_lola_sensor_msgs'])
    with pytest.raises(interfaces.InterfacesError, match='walking-mpc interfaces build'):
        interfaces.ensure()


def roundtrip(ros_context, executor, spin_until, msg_type, topic, msg):
    import rclpy.node
    a = rclpy.node.Node('pub_side', context=ros_context)
    b = rclpy.node.Node('sub_side', context=ros_context)
    got = []
    try:
        b.create_subscription(msg_type, topic, got.append, 10)
        pub = a.create_publisher(msg_type, topic, 10)
        executor.add_node(a)
        executor.add_node(b)
        assert spin_until(executor, lambda: pub.get_subscription_count() > 0, 5.0)
        pub.publish(msg)
        assert spin_until(executor, lambda: got, 5.0)
        types = dict(b.get_topic_names_and_types())['/' + topic]
        return got[0], types
    finally:
        for n in (a, b):
            executor.remove_node(n)
            n.destroy_node()


@pytest.mark.parametrize('kind', ['command', 'sensor', 'stiffness', 'fsr', 'sole_poses'])
def test_built_types_pass_between_two_endpoints(ros_context, executor, spin_until, nao_types,
                                                kind):
    t = nao_types
    if kind == 'command':
        msg = t.JointPositionsCommand(indexes=[7, 13, 24], positions=[0.25, -0.5, 1.0])
        got, types = roundtrip(ros_context, executor, spin_until, type(msg),
                               'effectors/joint_positions', msg)
        assert types == ['nao_lola_command_msgs/msg/JointPositions']
        assert list(got.indexes) == [7, 13, 24] and list(got.positions) == [0.25, -0.5, 1.0]
    elif kind == 'sensor':
        msg = t.JointPositions(positions=[0.125 * i for i in range(25)])
        got, types = roundtrip(ros_context, executor, spin_until, type(msg),
                               'sensors/joint_positions', msg)
        assert types == ['nao_lola_sensor_msgs/msg/JointPositions']
        assert list(got.positions) == [0.125 * i for i in range(25)]
    elif kind == 'stiffness':
        msg = t.JointStiffnessesCommand(indexes=list(range(25)), stiffnesses=[0.5] * 25)
        got, types = roundtrip(ros_context, executor, spin_until, type(msg),
                               'effectors/joint_stiffnesses', msg)
        assert types == ['nao_lola_command_msgs/msg/JointStiffnesses']
        assert list(got.stiffnesses) == [0.5] * 25
    elif kind == 'fsr':
        msg = t.FSR(l_foot_front_left=1.5, r_foot_back_right=2.5)
        got, types = roundtrip(ros_context, executor, spin_until, type(msg), 'sensors/fsr', msg)
        assert types == ['nao_lola_sensor_msgs/msg/FSR']
        assert (got.l_foot_front_left, got.r_foot_back_right) == (1.5, 2.5)
    else:
        msg = t.SolePoses()
        msg.l_sole.position.y, msg.r_sole.position.z = 0.05, -0.315
        got, types = roundtrip(ros_context, executor, spin_until, type(msg),
                               'motion/sole_poses', msg)
        assert types == ['biped_interfaces/msg/SolePoses']
        assert (got.l_sole.position.y, got.r_sole.position.z) == (0.05, -0.315)


PUBLISHER = '''
import sys, time
from walking_mpc.tools.interfaces import ensure
ensure()                      # what a node does at start-up
import rclpy
from nao_lola_command_msgs.msg import JointPositions
ctx = rclpy.Context()
rclpy.init(context=ctx, domain_id=int(sys.argv[1]))
node = rclpy.create_node('other_process', context=ctx)
pub = node.create_publisher(JointPositions, 'effectors/joint_positions', 10)
end = time.monotonic() + 60.0
while time.monotonic() < end and pub.get_subscription_count() == 0:
    time.sleep(0.01)
pub.publish(JointPositions(indexes=[1, 2], positions=[0.5, -0.25]))
time.sleep(1.0)
'''


def test_a_fresh_process_finds_the_build_and_is_heard(ros_context, domain_id, executor,
                                                      spin_until, nao_types):
    """Another process: ensure() at start-up, publish; this process receives the real type."""
    import rclpy.node
    node = rclpy.node.Node('listener', context=ros_context)
    got = []
    node.create_subscription(nao_types.JointPositionsCommand, 'effectors/joint_positions',
                             got.append, 10)
    executor.add_node(node)
    env = dict(os.environ, PYTHONPATH=str(REPO))
    env.pop('_ROS_WHEELS_BOOTSTRAP_COMPLETE', None)
    for name in ('LD_LIBRARY_PATH', 'AMENT_PREFIX_PATH'):    # as a fresh shell has them
        env.pop(name, None)
    proc = subprocess.Popen([sys.executable, '-c', PUBLISHER, str(domain_id)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        assert spin_until(executor, lambda: got or proc.poll() is not None, 60.0)
        assert got, proc.communicate(timeout=10)[0]
        assert list(got[0].indexes) == [1, 2] and list(got[0].positions) == [0.5, -0.25]
    finally:
        proc.kill()
        proc.wait(timeout=10)
        executor.remove_node(node)
        node.destroy_node()
