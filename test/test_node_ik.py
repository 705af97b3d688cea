# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
ROS 2 node ``whole_body_ik``: conversions, bad messages, parameters, one tick, the wiring.

Uses the private-context fixtures of ``conftest.py`` (``ros_context``, ``executor``,
``spin_until``).
"""
import math

from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Transform, Twist
import numpy as np
import pinocchio as pin
import pytest
from rclpy.exceptions import InvalidParameterValueException
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from walking_mpc.ik.model import load_robot
from walking_mpc.ik.solver import WholeBodyIk
from walking_mpc.nodes.ik import WholeBodyIkNode
from walking_mpc.nodes.msgs.com import com_plan_from_msg
from walking_mpc.nodes.msgs.footsteps import steps_from_msg

COM_HEIGHT = 0.26


def duration(t: float) -> Duration:
    sec = math.floor(t)
    return Duration(sec=int(sec), nanosec=int(round((t - sec) * 1e9)))


def com_msg(knots, stamp=None, frame='world', T=0.1):
    """Knots [(p, v, a)] at j * T."""
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = frame
    if stamp is not None:
        msg.header.stamp = stamp
    msg.joint_names = ['com']
    for j, (p, v, a) in enumerate(knots):
        pt = MultiDOFJointTrajectoryPoint()
        tr = Transform()
        tr.translation.x, tr.translation.y, tr.translation.z = (float(x) for x in p)
        tr.rotation.w = 1.0
        vel, acc = Twist(), Twist()
        vel.linear.x, vel.linear.y, vel.linear.z = (float(x) for x in v)
        acc.linear.x, acc.linear.y, acc.linear.z = (float(x) for x in a)
        pt.transforms, pt.velocities, pt.accelerations = [tr], [vel], [acc]
        pt.time_from_start = duration(j * T)
        msg.points.append(pt)
    return msg


def steps_msg(steps, stamp=None, frame='world'):
    """Steps [(name, x, y, yaw, t)]."""
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = frame
    if stamp is not None:
        msg.header.stamp = stamp
    for name, x, y, yaw, t in steps:
        msg.joint_names.append(name)
        pt = MultiDOFJointTrajectoryPoint()
        tr = Transform()
        tr.translation.x, tr.translation.y = float(x), float(y)
        tr.rotation.z, tr.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        pt.transforms = [tr]
        pt.time_from_start = duration(t)
        msg.points.append(pt)
    return msg


STANDING = [('left_sole', 0.0, 0.05, 0.0, 0.0), ('right_sole', 0.0, -0.05, 0.0, 0.0)]
STILL = [((0.01, 0.0, COM_HEIGHT), (0, 0, 0), (0, 0, 0))]


def cubic_knots(n=6, T=0.1, seed=0):
    """Knots of a random constant-jerk-per-segment trajectory, and the jerks."""
    rng = np.random.default_rng(seed)
    p = np.array([0.0, 0.0, COM_HEIGHT])
    v = np.zeros(3)
    a = np.zeros(3)
    knots, jerks = [(p.copy(), v.copy(), a.copy())], []
    for _ in range(n - 1):
        j = np.append(rng.normal(0, 2.0, 2), 0.0)
        p = p + v * T + a * T * T / 2 + j * T ** 3 / 6
        v = v + a * T + j * T * T / 2
        a = a + j * T
        knots.append((p.copy(), v.copy(), a.copy()))
        jerks.append(j)
    return knots, jerks


def test_com_plan_from_msg_is_the_exact_cubic():
    knots, jerks = cubic_knots()
    msg = com_msg(knots)
    msg.header.stamp.sec = 10
    plan = com_plan_from_msg(msg, 'world')
    T = 0.1
    for j, jerk in enumerate(jerks):
        tau = 0.037
        p0, v0, a0 = knots[j]
        expected = p0 + v0 * tau + a0 * tau ** 2 / 2 + jerk * tau ** 3 / 6
        s = plan.sample(10.0 + j * T + tau)
        np.testing.assert_allclose(s.position, expected, atol=1e-12)
        np.testing.assert_allclose(s.acceleration, a0 + jerk * tau, atol=1e-9)
    assert plan.sample(11.0).stale


def test_steps_from_msg():
    msg = steps_msg([('left_sole', 0.1, 0.05, 0.3, 0.0), ('right_sole', 0.2, -0.05, 0.0, 0.6)])
    msg.header.stamp.sec = 5
    steps = steps_from_msg(msg, 'world')
    assert [s.side for s in steps] == ['left', 'right']
    assert steps[1].touchdown == pytest.approx(5.6)
    np.testing.assert_allclose(steps[0].pose.rotation, pin.utils.rpyToMatrix(0, 0, 0.3),
                               atol=1e-12)
    np.testing.assert_allclose(steps[0].pose.translation, [0.1, 0.05, 0.0])


def _nan_com(msg):
    msg.points[0].transforms[0].translation.x = float('nan')


def _nan_step(msg):
    msg.points[0].transforms[0].translation.y = float('nan')


def _bad_quat(msg):
    msg.points[0].transforms[0].rotation.w = 3.0


BAD_COM = [
    ('nan', _nan_com),
    ('frame', lambda m: setattr(m.header, 'frame_id', 'odom')),
    ('empty', lambda m: m.points.clear()),
    ('name', lambda m: setattr(m, 'joint_names', ['base'])),
    ('no velocity', lambda m: m.points[0].velocities.clear()),
]
BAD_STEPS = [
    ('nan', _nan_step),
    ('frame', lambda m: setattr(m.header, 'frame_id', '')),
    ('empty', lambda m: (m.points.clear(), m.joint_names.clear())),
    ('side', lambda m: m.joint_names.__setitem__(0, 'left_foot')),
    ('sizes', lambda m: m.joint_names.pop()),
    ('quaternion', _bad_quat),
    ('order', lambda m: setattr(m.points[1], 'time_from_start', duration(0.0))
     or setattr(m.points[0], 'time_from_start', duration(1.0))),
]


@pytest.fixture
def node(ros_context):
    n = WholeBodyIkNode(context=ros_context)
    try:
        yield n
    finally:
        n.destroy_node()


@pytest.mark.parametrize('label, mutate', BAD_COM, ids=[b[0] for b in BAD_COM])
def test_bad_com_trajectory_dropped(node, label, mutate):
    msg = com_msg(STILL * 2)
    mutate(msg)
    node._on_com_trajectory(msg)
    assert node.dropped['com_trajectory'] == 1
    assert node.com_plan is None


@pytest.mark.parametrize('label, mutate', BAD_STEPS, ids=[b[0] for b in BAD_STEPS])
def test_bad_footsteps_dropped(node, label, mutate):
    good = steps_msg([('left_sole', 0.0, 0.05, 0.0, 0.0), ('right_sole', 0.0, -0.05, 0.0, 0.5)])
    node._on_footsteps(good)
    assert node.dropped['footsteps/actual'] == 0
    kept = list(node.scheduler.steps)
    msg = steps_msg([('left_sole', 0.0, 0.05, 0.0, 0.0), ('right_sole', 0.0, -0.05, 0.0, 0.5)])
    mutate(msg)
    node._on_footsteps(msg)
    assert node.dropped['footsteps/actual'] == 1
    assert node.scheduler.steps == kept          # the last good message stays


def test_tick_matches_direct_core_call(node):
    published = []
    node.outputs['joint_targets'].publish = published.append
    node._on_tick()                                   # no inputs yet: nothing published
    assert not published
    node._on_com_trajectory(com_msg(STILL))
    node._on_footsteps(steps_msg(STANDING))
    node._on_tick()
    assert len(published) == 1
    from walking_mpc.ik.solver import IkParams
    from walking_mpc.nodes.ik import IK_NODE_DEFAULTS
    robot = load_robot('nao')
    ik = WholeBodyIk(robot, IkParams().replace(**IK_NODE_DEFAULTS))    # the node's defaults
    left = pin.SE3(np.eye(3), np.array([0.0, 0.05, 0.0]))
    right = pin.SE3(np.eye(3), np.array([0.0, -0.05, 0.0]))
    res = ik.solve(np.array([0.01, 0.0, COM_HEIGHT]), left, right, 0.0, 0.01)
    msg = published[0]
    assert list(msg.name) == robot.joint_names
    np.testing.assert_allclose(msg.position, res.q[7:], atol=1e-12)
    assert node.last_result.status == 'converged'
    # Second tick, standing still: joint velocities ~ 0.
    node._on_tick()
    assert np.max(np.abs(published[-1].velocity)) < 1e-3


def test_parameters(ros_context):
    with pytest.raises(InvalidParameterValueException):
        WholeBodyIkNode(context=ros_context,
                        parameter_overrides=[Parameter('control_rate', value=5000.0)])
    n = WholeBodyIkNode(context=ros_context, parameter_overrides=[
        Parameter('control_rate', value=50.0), Parameter('ik.com_weight', value=2.0)])
    try:
        assert n.dt == pytest.approx(0.02)
        assert n.ik.params.com_weight == 2.0
        res = n.set_parameters([Parameter('double_support_duration', value=-1.0)])
        assert not res[0].successful
        res = n.set_parameters([Parameter('control_rate', value=10.0)])
        assert not res[0].successful                      # read-only
        direct = n._on_set_parameters([Parameter('ik.max_iterations', value=0)])
        assert not direct.successful and 'max_iterations' in direct.reason
        res = n.set_parameters([Parameter('ik.posture_weight', value=1e-4),
                                Parameter('step_height', value=0.03)])
        assert all(r.successful for r in res)
        assert n.ik.params.posture_weight == 1e-4
        assert n.scheduler.step_height == 0.03
    finally:
        n.destroy_node()


def test_wiring_publishes_joint_targets_at_control_rate(ros_context, executor, spin_until):
    from conftest import SimClock
    from rclpy.parameter import Parameter
    node = WholeBodyIkNode(context=ros_context,
                           parameter_overrides=[Parameter('use_sim_time', value=True)])
    peer = clock = None
    try:
        import rclpy.node
        peer = rclpy.node.Node('ik_test_peer', context=ros_context)
        received, diagnostics = [], []
        peer.create_subscription(JointState, 'joint_targets',
                                 received.append, 100)
        peer.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
        com_pub = peer.create_publisher(MultiDOFJointTrajectory, 'com_trajectory', 1)
        steps_pub = peer.create_publisher(MultiDOFJointTrajectory, 'footsteps/actual', 1)
        executor.add_node(node)
        executor.add_node(peer)
        clock = SimClock(ros_context, executor, [node])      # rates in simulated time
        now = node.get_clock().now().to_msg()
        knots, _ = cubic_knots(n=20)
        com = com_msg(knots, stamp=now)
        steps = steps_msg(STANDING, stamp=now)

        def inputs_arrived():
            if node.com_plan is None or not node._have_steps:
                com_pub.publish(com)
                steps_pub.publish(steps)
                return False
            return True

        assert spin_until(executor, inputs_arrived, timeout=5.0)
        start = len(received)
        clock.advance(0.5)                             # 50 periods of the 100 Hz control rate
        spin_until(executor, lambda: len(received) - start >= 50, timeout=5.0)
        got = received[start:]
        assert len(got) >= 50
        names = got[-1].name
        assert 'LHipYawPitch' in names and len(names) == 24
        assert all(np.all(np.isfinite(m.position)) for m in got)
        stamps = [m.header.stamp.sec * 10 ** 9 + m.header.stamp.nanosec for m in got]
        assert np.all(np.diff(stamps) == 10_000_000), np.diff(stamps)
        assert diagnostics
        keys = {kv.key for kv in diagnostics[-1].status[0].values}
        assert {'com_error', 'limits_active', 'left_sole.position_error', 'dropped.com_trajectory',
                'dropped.footsteps/actual', 'solve_time'} <= keys
        assert node.last_result.status == 'converged'
    finally:
        if clock is not None:
            clock.close()
        executor.remove_node(node)
        node.destroy_node()
        if peer is not None:
            executor.remove_node(peer)
            peer.destroy_node()


def test_tick_during_a_swing_lifts_the_foot(node):
    now = node.get_clock().now()
    stamp = now.to_msg()
    node._on_com_trajectory(com_msg(STILL, stamp=stamp))
    # Right landed 0.3 s ago, its double support ended 0.1 s ago: the left foot swings
    # towards x = 0.04 until its touch-down 0.3 s from now.
    node._on_footsteps(steps_msg([('left_sole', 0.0, 0.05, 0.0, -1.0),
                                  ('right_sole', 0.0, -0.05, 0.0, -0.3),
                                  ('left_sole', 0.04, 0.05, 0.0, 0.3)], stamp=stamp))
    node._on_tick()
    robot = node.robot
    q = node.last_result.q
    left = robot.frame_pose(q, robot.left_sole_id).translation
    right = robot.frame_pose(q, robot.right_sole_id).translation
    assert 0.002 < left[2] < 0.02                        # in the air, below the apex
    assert 0.0 < left[0] < 0.04
    np.testing.assert_allclose(right, [0.0, -0.05, 0.0], atol=1e-4)


# ----------------------------------------------------------------------------- ros-sports
@pytest.fixture
def interop_node(ros_context, nao_types):
    """The IK node with the real ros-sports types available (built or installed)."""
    n = WholeBodyIkNode(context=ros_context)
    try:
        yield n
    finally:
        n.destroy_node()


def sole_poses_msg(types, left, right):
    """A biped_interfaces/SolePoses from two pin.SE3 (torso frame)."""
    msg = types.SolePoses()
    for pose, M in ((msg.l_sole, left), (msg.r_sole, right)):
        pose.position.x, pose.position.y, pose.position.z = (float(x) for x in M.translation)
        quat = pin.Quaternion(M.rotation)
        o = pose.orientation
        o.x, o.y, o.z, o.w = float(quat.x), float(quat.y), float(quat.z), float(quat.w)
    return msg


def reachable_sole_poses(robot, seed):
    """Sole poses in the torso frame, FK of a random leg configuration (reachable)."""
    rng = np.random.default_rng(seed)
    q = robot.q_nominal.copy()
    q[7:] = np.clip(q[7:] + rng.uniform(-0.1, 0.1, q.size - 7),
                    robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:])
    robot.enforce_coupling(q)
    torso = robot.frame_pose(q, robot.torso_id)
    return (torso.inverse() * robot.frame_pose(q, robot.left_sole_id),
            torso.inverse() * robot.frame_pose(q, robot.right_sole_id))


#: LoLA's JointIndexes, written out here independently of walking_mpc.nodes.msgs.nao
LOLA_INDEX = {'HeadYaw': 0, 'HeadPitch': 1, 'LShoulderPitch': 2, 'LShoulderRoll': 3,
              'LElbowYaw': 4, 'LElbowRoll': 5, 'LWristYaw': 6, 'LHipYawPitch': 7,
              'LHipRoll': 8, 'LHipPitch': 9, 'LKneePitch': 10, 'LAnklePitch': 11,
              'LAnkleRoll': 12, 'RHipRoll': 13, 'RHipPitch': 14, 'RKneePitch': 15,
              'RAnklePitch': 16, 'RAnkleRoll': 17, 'RShoulderPitch': 18, 'RShoulderRoll': 19,
              'RElbowYaw': 20, 'RElbowRoll': 21, 'RWristYaw': 22, 'LHand': 23, 'RHand': 24}


def model_q_from_lola(robot, msg):
    """Model joint angles from a nao_lola JointPositions command (RHipYawPitch = LHip...)."""
    by_index = dict(zip(msg.indexes, msg.positions))
    return np.array([by_index[LOLA_INDEX['LHipYawPitch' if n == 'RHipYawPitch' else n]]
                     for n in robot.joint_names])


def test_sole_poses_interop_on_the_ros_sports_types(ros_context, executor, spin_until,
                                                    nao_types):
    """ros-sports wiring: SolePoses in, nao_lola JointPositions out, on real-type peers."""
    from helpers.ros import set_time
    node = WholeBodyIkNode(context=ros_context,
                           parameter_overrides=[Parameter('use_sim_time', value=True)])
    peer = None
    try:
        import rclpy.node
        peer = rclpy.node.Node('ros_sports_peer', context=ros_context)
        received = []
        peer.create_subscription(nao_types.JointPositionsCommand, 'effectors/joint_positions',
                                 received.append, 10)
        pub = peer.create_publisher(nao_types.SolePoses, 'motion/sole_poses', 10)
        executor.add_node(node)
        executor.add_node(peer)
        assert spin_until(executor, lambda: pub.get_subscription_count() > 0
                          and node.count_publishers('motion/sole_poses') > 0, 5.0)
        names = dict(node.get_topic_names_and_types())
        assert names['/motion/sole_poses'] == ['biped_interfaces/msg/SolePoses']
        assert names['/effectors/joint_positions'] == ['nao_lola_command_msgs/msg/JointPositions']
        robot = node.robot
        for k, seed in enumerate((3, 4)):
            # received 0.5 s apart: the velocity limits allow the change between the poses
            set_time(node, 1000 * 10 ** 9 + k * 5 * 10 ** 8)
            left, right = reachable_sole_poses(robot, seed)
            pub.publish(sole_poses_msg(nao_types, left, right))
            assert spin_until(executor, lambda: len(received) > k, 5.0)
            msg = received[k]
            # 23 LoLA body joints in ascending index order, no hands, no RHipYawPitch
            assert list(msg.indexes) == list(range(23))
            assert len(msg.positions) == 23
            # Independent check: FK of the published joints, torso frame (float32 positions).
            q = robot.q_nominal.copy()
            q[7:] = model_q_from_lola(robot, msg)
            torso = robot.frame_pose(q, robot.torso_id).inverse()
            for fid, target in ((robot.left_sole_id, left), (robot.right_sole_id, right)):
                M = torso * robot.frame_pose(q, fid)
                np.testing.assert_allclose(M.translation, target.translation, atol=2e-4)
                assert np.linalg.norm(pin.log3(M.rotation.T @ target.rotation)) < 2e-3
            res = node.last_interop_result
            np.testing.assert_allclose(q[7:], res.q[7:], atol=1e-6)    # float32 rounding
        assert node.last_interop_result.status == 'converged'
        # The walking IK instance is untouched: its warm start is not the interop one.
        assert node.ik.q is None
    finally:
        executor.remove_node(node)
        node.destroy_node()
        if peer is not None:
            executor.remove_node(peer)
            peer.destroy_node()


def test_sole_poses_matches_direct_core_call(interop_node, nao_types):
    node = interop_node
    robot = node.robot
    published = []
    node.outputs['effectors/joint_positions'].publish = published.append
    left, right = reachable_sole_poses(robot, 7)
    node._on_sole_poses(sole_poses_msg(nao_types, left, right))
    ik = WholeBodyIk(load_robot('nao'))
    res = ik.solve_in_base(left, right, None)
    assert len(published) == 1
    np.testing.assert_allclose(model_q_from_lola(robot, published[0]), res.q[7:], atol=1e-6)
    assert res.status == 'converged' and res.sole_position_error < 1e-4


@pytest.mark.parametrize('label, mutate', [
    ('nan', lambda m: setattr(m.l_sole.position, 'x', float('nan'))),
    ('quaternion', lambda m: setattr(m.r_sole.orientation, 'w', 3.0)),
])
def test_bad_sole_poses_dropped(interop_node, nao_types, label, mutate):
    node = interop_node
    published = []
    node.outputs['effectors/joint_positions'].publish = published.append
    left, right = reachable_sole_poses(node.robot, 1)
    msg = sole_poses_msg(nao_types, left, right)
    mutate(msg)
    node._on_sole_poses(msg)
    assert node.interop_dropped['motion/sole_poses'] == 1
    assert node.dropped == {'com_trajectory': 0, 'footsteps/actual': 0}
    assert not published and node.last_interop_result is None


def test_sole_poses_interop_can_be_disabled(ros_context):
    n = WholeBodyIkNode(context=ros_context,
                        parameter_overrides=[Parameter('interop_sole_poses', value=False)])
    try:
        assert n.interop_ik is None
        assert n.count_publishers('effectors/joint_positions') == 0
        assert n.count_subscribers('motion/sole_poses') == 0
        assert n.describe_parameters(['interop_sole_poses'])[0].read_only
    finally:
        n.destroy_node()


def test_stale_plan_safe_stop_and_a_stall_caught_up_from_rest(ros_context):
    """plan_timeout: the CoM target comes to rest over the feet; after a stall no joint jump."""
    from helpers.ros import set_time
    from walking_mpc.geometry import signed_distance
    from walking_mpc.safe_stop import support_polygon
    n = WholeBodyIkNode(context=ros_context,
                        parameter_overrides=[Parameter('use_sim_time', value=True),
                                             Parameter('plan_timeout', value=0.5)])
    try:
        published, diags = [], []
        n.outputs['joint_targets'].publish = published.append
        n.outputs['/diagnostics'].publish = diags.append
        t0 = 1000 * 10 ** 9
        set_time(n, t0)
        moving = [((0.01 + 0.02 * j * 0.1, 0.0, COM_HEIGHT), (0.02, 0, 0), (0, 0, 0))
                  for j in range(16)]
        stamp = Time(sec=1000)
        n._on_com_trajectory(com_msg(moving, stamp=stamp))
        n._on_footsteps(steps_msg(STANDING, stamp=stamp))
        for k in range(1, 11):
            set_time(n, t0 + k * 10 ** 7)
            n._on_tick()
        q_before = np.array(published[-1].position)
        set_time(n, t0 + 7 * 10 ** 8)         # 0.6 s later: the plan is stale, a stall too
        n._on_tick()
        assert n._stopping.startswith('plan stale') and n.stalls == 1
        status = diags[-1].status[0]
        assert ord(status.level) == 1 and 'plan stale' in status.message
        step = np.abs(np.array(published[-1].position) - q_before)
        v_max = np.asarray(n.robot.model.velocityLimit)[6:]       # URDF
        assert np.all(step <= v_max / 0.03 * 0.01 ** 2 + 1e-12)   # from rest: a_max dt^2
        for k in range(1, 200):
            set_time(n, t0 + 7 * 10 ** 8 + k * 10 ** 7)
            n._on_tick()
        com = n.com_plan.sample(1000.7 + 1.99)
        assert np.max(np.abs(com.velocity)) < 1e-3
        feet = support_polygon([(0.0, 0.05, 0.0), (0.0, -0.05, 0.0)])
        assert signed_distance(com.position[:2], feet) > 0.0       # over the feet
    finally:
        n.destroy_node()
