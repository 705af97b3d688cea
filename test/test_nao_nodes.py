# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The robot graph on nao_lola: the LoLA joint map, ``nao_estimator``, ``nao_controller``, and
``mujoco_simulator`` as a drop-in NAO walking with the generator (in-process, simulated time,
lockstep).
"""
import contextlib
import dataclasses
import math

import numpy as np
import pytest
from rclpy.parameter import Parameter

from walking_mpc.ik.model import load_robot
from walking_mpc.nodes.msgs import nao as nao_msgs

pytestmark = [pytest.mark.ros]

#: LoLA's JointIndexes written out independently of walking_mpc.nodes.msgs.nao
LOLA_INDEX = {'HeadYaw': 0, 'HeadPitch': 1, 'LShoulderPitch': 2, 'LShoulderRoll': 3,
              'LElbowYaw': 4, 'LElbowRoll': 5, 'LWristYaw': 6, 'LHipYawPitch': 7,
              'LHipRoll': 8, 'LHipPitch': 9, 'LKneePitch': 10, 'LAnklePitch': 11,
              'LAnkleRoll': 12, 'RHipRoll': 13, 'RHipPitch': 14, 'RKneePitch': 15,
              'RAnklePitch': 16, 'RAnkleRoll': 17, 'RShoulderPitch': 18, 'RShoulderRoll': 19,
              'RElbowYaw': 20, 'RElbowRoll': 21, 'RWristYaw': 22, 'LHand': 23, 'RHand': 24}


def test_lola_joint_map_against_the_index_table():
    robot = load_robot('nao')
    jm = nao_msgs.LolaJointMap(robot.joint_names)
    rng = np.random.default_rng(1)
    q = rng.uniform(-1, 1, len(robot.joint_names))
    i_l, i_r = robot.joint_names.index('LHipYawPitch'), robot.joint_names.index('RHipYawPitch')
    indexes, positions = jm.command(q)
    assert indexes == list(range(23))               # no hands, ascending
    for name, value in zip(robot.joint_names, q):
        if name in ('LHipYawPitch', 'RHipYawPitch'):
            assert positions[7] == pytest.approx(0.5 * (q[i_l] + q[i_r]))
        else:
            assert positions[LOLA_INDEX[name]] == value
    lola = rng.uniform(-1, 1, 25)
    back = jm.model(lola)
    for name, value in zip(robot.joint_names, back):
        key = 'LHipYawPitch' if name == 'RHipYawPitch' else name
        assert value == lola[LOLA_INDEX[key]]
    with pytest.raises(ValueError, match='LoLA has 25'):
        jm.model(lola[:24])
    with pytest.raises(ValueError, match='not LoLA joints'):
        nao_msgs.LolaJointMap(['LHipYawPitch', 'Tail'])


def test_state_estimator_is_the_composition_of_the_physics_classes():
    """StateEstimator == KinematicEstimator + AttitudeFilter + LipmFilter written out."""
    from walking_mpc.ik.swing import xyzyaw_to_pose
    from walking_mpc.physics.estimator import (AttitudeFilter, EstimatorParams,
                                               KinematicEstimator, LipmFilter)
    from walking_mpc.physics.runner import PlantRunner
    from walking_mpc.physics.sensors import SensorModel, SensorParams
    from walking_mpc.physics.state_estimator import StateEstimator
    runner = PlantRunner()
    robot = runner.robot
    soles = {'left': xyzyaw_to_pose(np.array([0.0, 0.05, 0.0, 0.0])),
             'right': xyzyaw_to_pose(np.array([0.0, -0.05, 0.0, 0.0]))}
    params = EstimatorParams.from_sensors(SensorParams())       # attitude filter on
    assert params.attitude == 'filter'
    model = SensorModel(SensorParams(), np.random.default_rng(3), len(runner.joint_names))
    samples = []
    for k in range(40):
        runner.advance(0.01, runner.initial_targets)
        samples.append(model.measure(runner.plant.sensors()))
    core = StateEstimator(robot, params, soles, 'right', 0.01, runner.lipm)
    core.calibrate(samples[:10])
    core.start(samples[10])
    jerk, acc = np.array([0.5, -0.2]), np.array([0.01, 0.02])
    for s in samples[11:]:
        core.update(s, jerk, acc)
    kin = KinematicEstimator(load_robot('nao'), params, soles, 'right')
    att = AttitudeFilter(params, runner.lipm.gravity)
    att.calibrate(np.array([s.gyro for s in samples[:10]]),
                  np.array([s.accelerometer for s in samples[:10]]), samples[9].imu_quat)
    filt = LipmFilter(0.01, runner.lipm.com_height, runner.lipm.gravity, params)
    first = kin.update(samples[10], att.quaternion)
    filt.reset(np.array([first.com[:2], [0.0, 0.0], [0.0, 0.0]]))
    for s in samples[11:]:
        est = kin.update(s, lambda R, s=s: att.update(0.01, s.gyro, s.accelerometer, acc, R))
        filt.predict(jerk)
        filt.correct(est.com, est.zmp)
    np.testing.assert_array_equal(core.state, filt.state)
    np.testing.assert_array_equal(core.last.com, est.com)


def lola_sample_msgs(types, q_model, joint_map, fsr_left=26.0, fsr_right=26.0):
    """nao_lola readings of a robot standing still with joint angles q (model order)."""
    fsr = types.FSR()
    for side, load in (('left', fsr_left), ('right', fsr_right)):
        for name in nao_msgs.FSR_FIELDS[side]:
            setattr(fsr, name, load / 4)
    return {'sensors/accelerometer': types.Accelerometer(x=0.0, y=0.0, z=9.81),
            'sensors/angle': types.Angle(x=0.0, y=0.0),
            'sensors/gyroscope': types.Gyroscope(),
            'sensors/fsr': fsr,
            'sensors/joint_positions': types.JointPositions(
                positions=[float(v) for v in joint_map.lola(q_model)])}


def test_estimator_node_estimates_from_nao_lola_samples(ros_context, nao_types):
    """Standing samples in: com_state at the kinematic CoM of the posture, stamped now."""
    from helpers.ros import set_time
    from walking_mpc.nodes.nao_estimator import NaoEstimator
    from walking_mpc.physics.runner import PlantRunner
    node = NaoEstimator(context=ros_context,
                        parameter_overrides=[Parameter('use_sim_time', value=True)]
                        + nao_sensor_parameters(False))
    try:
        got = {'com_state': [], 'zmp_measured': []}
        for topic in got:
            node.outputs[topic].publish = lambda m, t=topic: got[t].append(
                (m.header.stamp.sec, m.header.stamp.nanosec, _xy(m)))
        runner = PlantRunner()
        q = runner.initial_targets
        jm = nao_msgs.LolaJointMap(runner.joint_names)
        msgs = lola_sample_msgs(nao_types, q, jm)
        handlers = {}
        for sub in node.subscriptions:
            handlers[sub.topic_name.lstrip('/')] = sub.callback
        t0 = 1000 * 10 ** 9
        # the attitude filter (the default) calibrates on the first calibration_samples
        # samples, the last of them the first estimated: nothing published before it
        n_cal = node.params.calibration_samples
        assert node.core.params.attitude == 'filter' and n_cal == 50
        for k in range(n_cal - 1 + 20):
            set_time(node, t0 + k * 10 ** 7)
            for topic in ('sensors/accelerometer', 'sensors/angle', 'sensors/gyroscope',
                          'sensors/fsr', 'sensors/joint_positions'):
                handlers[topic](msgs[topic])
            assert node.core.calibrating == (k < n_cal - 1)
            assert len(got['com_state']) == max(0, k - n_cal + 2)
        assert len(got['com_state']) == 20 and len(got['zmp_measured']) == 20
        sec, nsec, xy = got['com_state'][-1]
        assert sec * 10 ** 9 + nsec == t0 + (n_cal - 1 + 19) * 10 ** 7
        # independent: the CoM of the posture with the right sole on its initial pose
        robot = runner.robot
        qq = robot.q_nominal.copy()
        qq[7:] = q
        sole = robot.frame_pose(qq, robot.right_sole_id)
        com = robot.com(qq)
        expected = com[:2] - sole.translation[:2] + np.array([0.0, -0.05])
        np.testing.assert_allclose(xy, expected, atol=2e-3)       # float32, filter at rest
        # equal loads on both feet: the ZMP midway between the cell centres of the feet
        assert abs(got['zmp_measured'][-1][2][1]) < 0.01
        # a sample without its FSR reading is dropped with the reason
        node.sampler.latest.pop('sensors/fsr')
        handlers['sensors/joint_positions'](msgs['sensors/joint_positions'])
        assert node.dropped['sensors/joint_positions'] == 1
        assert 'sensors/fsr' in node.inputs.reasons['sensors/joint_positions']
        assert len(got['com_state']) == 20
    finally:
        node.destroy_node()


def _xy(msg):
    if hasattr(msg, 'pose'):
        return np.array([msg.pose.pose.position.x, msg.pose.pose.position.y])
    return np.array([msg.point.x, msg.point.y])


def test_estimator_publishes_the_odometry_on_tf(ros_context, executor, spin_until, nao_types):
    """A tf2_msgs/msg/TFMessage subscriber hears odom -> base_footprint, the odom pose."""
    import rclpy.node
    from helpers.ros import set_time
    from nav_msgs.msg import Odometry
    from tf2_msgs.msg import TFMessage      # installed, or built with the nao_lola packages
    from walking_mpc.nodes.nao_estimator import NaoEstimator
    node = NaoEstimator(context=ros_context,
                        parameter_overrides=[Parameter('use_sim_time', value=True),
                                             Parameter('calibration_samples', value=1)])
    peer = rclpy.node.Node('tf_listener', context=ros_context)
    tfs, odoms = [], []
    peer.create_subscription(TFMessage, '/tf', tfs.append, 100)
    peer.create_subscription(Odometry, 'odom', odoms.append, 100)
    try:
        executor.add_node(node)
        executor.add_node(peer)
        assert spin_until(executor, lambda: node.outputs['/tf'].get_subscription_count() > 0
                          and node.outputs['odom'].get_subscription_count() > 0, 5.0)
        handlers = {sub.topic_name.lstrip('/'): sub.callback for sub in node.subscriptions}
        msgs = lola_sample_msgs(nao_types, _standing(node),
                                nao_msgs.LolaJointMap(node.robot.joint_names))
        t0 = 1000 * 10 ** 9
        for k in range(5):
            set_time(node, t0 + k * 10 ** 7)
            for topic in ('sensors/accelerometer', 'sensors/angle', 'sensors/gyroscope',
                          'sensors/fsr', 'sensors/joint_positions'):
                handlers[topic](msgs[topic])
        assert spin_until(executor, lambda: len(tfs) >= 5 and len(odoms) >= 5, 10.0)
        types = dict(peer.get_topic_names_and_types())
        assert types['/tf'] == ['tf2_msgs/msg/TFMessage']
        tf, odom = tfs[-1].transforms[0], odoms[-1]
        assert (tf.header.frame_id, tf.child_frame_id) == ('odom', 'base_footprint')
        assert (tf.header.stamp.sec, tf.header.stamp.nanosec) == (1000, 4 * 10 ** 7)
        assert tf.header.stamp == odom.header.stamp
        p = odom.pose.pose
        assert (tf.transform.translation.x, tf.transform.translation.y,
                tf.transform.translation.z) == (p.position.x, p.position.y, 0.0)
        assert tf.transform.rotation == p.orientation
        # standing on the initial feet at initial_com (0, 0): the base above their midpoint
        assert abs(p.position.y) < 0.01 and abs(p.position.x) < 0.05
    finally:
        for n in (node, peer):
            executor.remove_node(n)
            n.destroy_node()
    off = NaoEstimator(context=ros_context,
                       parameter_overrides=[Parameter('publish_odometry', value=False)])
    try:
        assert '/tf' not in off.outputs and 'odom' not in off.outputs
    finally:
        off.destroy_node()


def _standing(node):
    """The initial posture's joint angles (model order) of the nao nodes' robot."""
    from walking_mpc.physics.runner import PlantRunner
    return PlantRunner().initial_targets


def test_controller_stiffness_on_activation_released_on_destroy(ros_context, executor,
                                                                spin_until, nao_types):
    """Counterpart endpoints of the real types: the controller's commands are received."""
    import rclpy.node
    from walking_mpc.nodes.nao_controller import NaoController
    node = NaoController(context=ros_context)
    peer = rclpy.node.Node('nao_lola_peer', context=ros_context)
    stiff, cmds = [], []
    peer.create_subscription(nao_types.JointStiffnessesCommand, 'effectors/joint_stiffnesses',
                             stiff.append, 10)
    peer.create_subscription(nao_types.JointPositionsCommand, 'effectors/joint_positions',
                             cmds.append, 10)
    pubs = {t: peer.create_publisher(type(m), t, 10) for t, m in lola_sample_msgs(
        nao_types, node.q0[7:], node.joint_map).items()}
    destroyed = False
    try:
        executor.add_node(node)
        executor.add_node(peer)
        assert spin_until(executor, lambda: all(p.get_subscription_count() for p in
                                                pubs.values()), 5.0)
        assert not node.active and not cmds
        msgs = lola_sample_msgs(nao_types, node.q0[7:], node.joint_map)
        for k in range(3):                  # three LoLA cycles: three commands
            for topic, msg in msgs.items():
                pubs[topic].publish(msg)
                assert spin_until(executor, lambda t=topic: t == 'sensors/joint_positions'
                                  or t in node.sampler.latest, 5.0)
            assert spin_until(executor, lambda: len(cmds) > k, 10.0)
        assert spin_until(executor, lambda: stiff and len(cmds) >= 3, 10.0)
        assert node.commands == 3
        # DDS matched the endpoints by name and type: the real nao_lola type names
        types = dict(peer.get_topic_names_and_types())
        assert types['/effectors/joint_positions'] == ['nao_lola_command_msgs/msg/JointPositions']
        assert types['/sensors/joint_positions'] == ['nao_lola_sensor_msgs/msg/JointPositions']
        assert list(stiff[0].indexes) == list(range(23))
        assert list(stiff[0].stiffnesses) == [1.0] * 23
        # no plan yet: the initial posture, LoLA order, RHipYawPitch folded
        q = node.q0[7:]
        assert list(cmds[-1].indexes) == list(range(23))
        for name, value in zip(node.robot.joint_names, q):
            if name != 'RHipYawPitch':
                assert cmds[-1].positions[LOLA_INDEX[name]] == pytest.approx(value, abs=1e-6)
        executor.remove_node(node)
        node.destroy_node()
        destroyed = True
        assert spin_until(executor, lambda: len(stiff) >= 2, 5.0)
        assert list(stiff[-1].stiffnesses) == [0.0] * 23
    finally:
        if not destroyed:
            executor.remove_node(node)
            node.destroy_node()
        executor.remove_node(peer)
        peer.destroy_node()


# ---------------------------------------------------------------------- the robot graph
GENERATOR_ESTIMATOR = {'estimator.innovation_position': 0.002,
                       'estimator.innovation_velocity': 0.02,
                       'estimator.innovation_reject_ratio': 1e6,
                       'estimator.innovation_timeout': 10.0}


def nao_sensor_parameters(stabilizer: bool = True) -> list:
    """The nao nodes' parameters for NAO's sensors (``run_physics``'s from_sensors choice)."""
    from walking_mpc.nodes.nao_sensors import nao_estimator_params, nao_stabilizer_params
    groups = [('estimator.', nao_estimator_params())]
    if stabilizer:
        groups.append(('stabilizer.', nao_stabilizer_params()))
    return [Parameter(prefix + f.name, value=getattr(p, f.name)) for prefix, p in groups
            for f in dataclasses.fields(p)]


@contextlib.contextmanager
def robot_graph(ros_context, duration: float, sim_params=(), node_params=()):
    """
    Walk the robot graph in one executor (simulated time, lockstep) and yield it.

    mujoco_simulator (nao_lola, ``sim_params`` added), nao_estimator and nao_controller
    (``node_params`` added to both), walking_pattern_generator; cmd_vel 0.08 m/s from 0.5 s,
    turning at 0.3 rad/s from 3 s, for ``duration`` of simulated time or until the plant falls.
    Yields a namespace: sim, est, gen, ctl, odom (the odometry messages heard), t (walked).
    """
    import types as pytypes
    import rclpy
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from walking_mpc.nodes.mujoco_simulator import MujocoSimulator
    from walking_mpc.nodes.nao_controller import NaoController
    from walking_mpc.nodes.nao_estimator import NaoEstimator
    from walking_mpc.nodes.pattern_generator import PatternGenerator
    sim_time = [Parameter('use_sim_time', value=True)]
    sim = MujocoSimulator(context=ros_context, parameter_overrides=[
        Parameter('interface', value='nao_lola'), Parameter('lockstep', value=True),
        Parameter('settle_duration', value=0.3), Parameter('real_time_factor', value=100.0),
        *sim_params])
    est = NaoEstimator(context=ros_context, parameter_overrides=sim_time + list(node_params))
    gen = PatternGenerator(context=ros_context, parameter_overrides=sim_time + [
        Parameter(k, value=v) for k, v in GENERATOR_ESTIMATOR.items()],
        cli_args=['--ros-args', '-r', 'zmp_measured:=zmp_measured_unused'])
    ctl = NaoController(context=ros_context, parameter_overrides=sim_time + list(node_params))
    driver = rclpy.create_node('driver', context=ros_context, parameter_overrides=sim_time)
    nodes = [sim, est, gen, ctl, driver]
    ex = SingleThreadedExecutor(context=ros_context)
    try:
        for n in nodes:
            ex.add_node(n)
        cmd = driver.create_publisher(Twist, 'cmd_vel', 10)
        odom = []
        driver.create_subscription(Odometry, 'odom', odom.append, 10)
        goal = Twist()
        goal.linear.x = 0.08
        next_goal = 0.0
        start = sim.time
        while sim.time - start < duration and not sim.runner.plant.fallen:
            now = sim.time - start
            if now >= 0.5 and now >= next_goal:
                goal.angular.z = 0.3 if now >= 3.0 else 0.0      # then a turn
                cmd.publish(goal)
                next_goal = now + 0.1
            ex.spin_once(timeout_sec=0.01)
        yield pytypes.SimpleNamespace(sim=sim, est=est, gen=gen, ctl=ctl, odom=odom,
                                      t=sim.time - start)
    finally:
        ex.shutdown(timeout_sec=1.0)
        for n in nodes:
            n.destroy_node()


def landed_steps(gen) -> int:
    """Steps the generator reports landed."""
    res = gen.last_result
    return 1 + max((s.index for s in res.plan.footsteps if s.landed), default=-1)


@pytest.mark.slow
def test_robot_graph_walks_against_mujoco_on_nao_lola(ros_context, nao_types):
    """
    mujoco_simulator (nao_lola), nao_estimator, walking_pattern_generator, nao_controller.

    One executor, simulated time, lockstep: a walk from cmd_vel 0.08 m/s; the robot must not
    fall, must land steps with the estimate following MuJoCo's CoM, and every joint command
    on the wire is a nao_lola JointPositions.
    """
    from helpers.ros import stamp_ns
    from walking_mpc.odometry import footprint
    duration = 6.0
    with robot_graph(ros_context, duration) as g:
        sim, est, gen, ctl, odom = g.sim, g.est, g.gen, g.ctl, g.odom
        assert not sim.runner.plant.fallen, f'fell at {g.t:.2f} s'
        types = dict(sim.get_topic_names_and_types())
        assert types['/effectors/joint_positions'] == ['nao_lola_command_msgs/msg/JointPositions']
        assert types['/sensors/joint_positions'] == ['nao_lola_sensor_msgs/msg/JointPositions']
        # one command per sensor sample, every joint stiff from the controller's activation
        assert abs(sim.nao.commands - ctl.commands) <= 1
        assert ctl.commands >= 0.95 * duration / 0.01
        assert sim.nao.stiffness[:23].min() == 1.0
        assert landed_steps(gen) >= 8
        c1 = sim.runner.plant.com()[:2]
        x0 = 0.0                                 # the initial feet's midpoint (initial_com)
        assert c1[0] - x0 > 0.2, c1              # walked forward (MuJoCo's ground truth)
        assert c1[1] > 0.01, c1                  # and turned left
        # the kinematic odometry drifts (measured 72 mm after 6 s with the turn, mostly y)
        assert np.linalg.norm(est.core.state[0] - c1) < 0.1
        assert ctl.ik_failures == 0 and ctl.safe_stops == 0
        # the walking odometry odom -> base_footprint against MuJoCo's torso (ground truth):
        # its stamp is a sample's (the last ones); its drift measured 72-79 mm and 0.17-0.23
        # rad (odometry 0.57 rad of the true 0.75-0.81 rad turn) after these 6 s
        last = odom[-1]
        assert (last.header.frame_id, last.child_frame_id) == ('odom', 'base_footprint')
        assert 0 <= est.get_clock().now().nanoseconds - stamp_ns(last) <= 2 * 10 ** 7
        truth = footprint(sim.runner.plant.configuration())
        o = last.pose.pose
        got = [o.position.x, o.position.y, 2 * math.atan2(o.orientation.z, o.orientation.w)]
        assert truth[2] > 0.3 and truth[0] > 0.2, truth      # it walked and turned
        assert np.hypot(*(np.array(got[:2]) - truth[:2])) < 0.12, (got, truth)
        assert abs(math.remainder(got[2] - truth[2], math.tau)) < 0.35, (got, truth)


@pytest.mark.slow
@pytest.mark.parametrize('delays, seed', [(False, 1), (True, 0)])
def test_robot_graph_walks_on_nao_sensor_models(ros_context, nao_types, delays, seed):
    """
    NAO's sensor models (noise, biases, FSR cells; then their 10 + 10 ms delays) in the plant:
    the nodes with run_physics's parameters for NAO's sensors (from_sensors) walk 6 s with
    the turn, the estimate on MuJoCo's CoM (its error measured 1-7 mm rms, seeds 0-4).
    """
    sim = [Parameter('sensor_noise', value=True), Parameter('sensor_delays', value=delays),
           Parameter('seed', value=seed)]
    with robot_graph(ros_context, 6.0, sim, nao_sensor_parameters()) as g:
        assert not g.sim.runner.plant.fallen, f'fell at {g.t:.2f} s'
        assert g.est.core.params.attitude == 'filter' and not g.ctl.core.calibrating
        assert landed_steps(g.gen) >= 8
        c1 = g.sim.runner.plant.com()[:2]
        assert c1[0] > 0.2 and c1[1] > 0.01, c1         # forward, then left (ground truth)
        for core in (g.est.core, g.ctl.core):           # independent: MuJoCo's CoM
            assert np.linalg.norm(core.state[0] - c1) < 0.03, (core.state[0], c1)
        assert g.ctl.ik_failures == 0 and g.ctl.safe_stops == 0


@pytest.mark.slow
def test_robot_graph_falls_on_sensor_models_with_the_board_attitude(ros_context, nao_types):
    """
    Negative control: the IMU board's attitude (0.5 deg noise, 0.2 deg offset) instead of the
    attitude filter, the rest as in the test above: the walk falls (measured at 1.36-1.37 s,
    seeds 0 and 1, with and without the delays).
    """
    sim = [Parameter('sensor_noise', value=True), Parameter('seed', value=0)]
    board = nao_sensor_parameters() + [Parameter('estimator.attitude', value='board')]
    with robot_graph(ros_context, 6.0, sim, board) as g:
        assert g.sim.runner.plant.fallen and g.t < 4.0, g.t


def test_controller_safe_stop_of_a_stale_plan(ros_context, nao_types):
    """plan_timeout: the CoM plan is replaced by the stop (at rest over the feet), WARN."""
    from builtin_interfaces.msg import Time
    from helpers.ros import set_time
    from test_node_ik import com_msg, steps_msg
    from walking_mpc.nodes.nao_controller import NaoController
    node = NaoController(context=ros_context,
                         parameter_overrides=[Parameter('use_sim_time', value=True),
                                              Parameter('plan_timeout', value=0.5)])
    try:
        sent, diags = [], []
        node.outputs['effectors/joint_positions'].publish = sent.append
        node.outputs['effectors/joint_stiffnesses'].publish = lambda m: None
        node.outputs['/diagnostics'].publish = diags.append
        handlers = {sub.topic_name.lstrip('/'): sub.callback for sub in node.subscriptions}
        msgs = lola_sample_msgs(nao_types, node.q0[7:], node.joint_map)
        t0 = 1000 * 10 ** 9

        def cycle(t_ns):
            set_time(node, t_ns)
            for topic in ('sensors/accelerometer', 'sensors/angle', 'sensors/gyroscope',
                          'sensors/fsr', 'sensors/joint_positions'):
                handlers[topic](msgs[topic])

        set_time(node, t0)
        moving = [((0.01 * j * 0.1, 0.0, 0.26), (0.01, 0, 0), (0, 0, 0)) for j in range(16)]
        handlers['com_trajectory'](com_msg(moving, stamp=Time(sec=1000)))
        handlers['footsteps/actual'](steps_msg([('left_sole', 0.0, 0.05, 0.0, -1.0),
                                                ('right_sole', 0.0, -0.05, 0.0, -0.5)],
                                               stamp=Time(sec=1000)))
        for k in range(40):                  # 0.4 s: the plan is fresh
            cycle(t0 + k * 10 ** 7)
        assert not node._stopping and node.follower.ready
        for k in range(40, 80):              # from 0.5 s old: the safe stop
            cycle(t0 + k * 10 ** 7)
        assert node.safe_stops == 1 and node._stopping.startswith('plan stale')
        assert any(ord(d.status[0].level) == 1 and 'plan stale' in d.status[0].message
                   for d in diags)
        # independent: the stopping plan ends at rest, its CoM over the support of the feet
        plan = node.follower.com_plan
        end = plan.sample(plan.times[-1] + 1.0)
        assert np.linalg.norm(end.velocity[:2]) < 1e-6
        # the hull of the two feet's ZMP rectangles (front 0.04, back 0.02, sides 0.015 m)
        assert -0.02 <= end.position[0] <= 0.04 and abs(end.position[1]) <= 0.065
        assert len(sent) == 80 and node.ik_failures == 0
    finally:
        node.destroy_node()


def _head_response(ros_context, nao_types, delays: bool) -> list[float]:
    """HeadYaw as sensors/joint_positions reports it, period by period, after a 0.2 rad step."""
    from walking_mpc.nodes.mujoco_simulator import MujocoSimulator
    sim = MujocoSimulator(context=ros_context, parameter_overrides=[
        Parameter('interface', value='nao_lola'), Parameter('sensor_noise', value=True),
        Parameter('sensor_delays', value=delays), Parameter('seed', value=5)])
    try:
        got = []
        sim.nao.outputs['sensors/joint_positions'].publish = lambda m: got.append(
            m.positions[LOLA_INDEX['HeadYaw']])
        sim.nao.on_stiffnesses(nao_types.JointStiffnessesCommand(indexes=[0],
                                                                 stiffnesses=[1.0]))
        sim.nao.on_positions(nao_types.JointPositionsCommand(indexes=[0], positions=[0.2]))
        for _ in range(8):
            sim.step()
        return got
    finally:
        sim.destroy_node()


def test_mujoco_simulator_applies_the_sensor_models_delays(ros_context, nao_types):
    """sensor_delays: the 10 ms actuation + 10 ms sensing delay shift the reported response."""
    plain = _head_response(ros_context, nao_types, False)
    delayed = _head_response(ros_context, nao_types, True)

    # the response, two periods (10 ms actuation + 10 ms sensing, 10 ms periods) later: the
    # same ramp within the readings' noise and 12-bit quantisation (measured <= 3 mrad)
    assert max(abs(v) for v in delayed[:2]) < 0.005, delayed
    assert plain[1] > 0.03, plain       # without delays the first periods already move
    np.testing.assert_allclose(delayed[2:], plain[:-2], atol=0.01)
