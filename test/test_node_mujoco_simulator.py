# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Tests of the ``mujoco_simulator`` node, in-process under a private rclpy context.

Lockstep wiring: a driver answers every /clock with the standing joint targets; the plant
advances exactly one period per answer and publishes its sensors and the estimate, compared
with MuJoCo's ground truth. Logic: calling ``step()`` directly with a 20 N push makes the
robot fall and the diagnostics say ERROR; after the fall the plant stops (the clock goes on).
"""
import os

import numpy as np
import pytest

from conftest import spin_until

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

pytestmark = pytest.mark.ros


def test_lockstep_publishes_clock_sensors_and_estimate(ros_context, executor):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from nav_msgs.msg import Odometry
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState
    from walking_mpc.nodes.msgs import fill_stamp, stamp_to_ns
    from walking_mpc.nodes.mujoco_simulator import MujocoSimulator

    sim = MujocoSimulator(context=ros_context, parameter_overrides=[
        Parameter('lockstep', value=True), Parameter('real_time_factor', value=50.0)])
    driver = Node('driver', context=ros_context)
    got = {'clock': [], 'joint_states': [], 'imu': [], 'com_state': [], 'diag': []}
    target_pub = driver.create_publisher(JointState, 'joint_targets', 10)
    names = sim.runner.joint_names
    targets = [float(v) for v in sim.runner.initial_targets]

    def on_clock(msg):
        got['clock'].append(stamp_to_ns(msg.clock))
        answer = JointState(name=names, position=targets)
        fill_stamp(answer.header.stamp, stamp_to_ns(msg.clock))
        target_pub.publish(answer)

    driver.create_subscription(Clock, '/clock', on_clock, 10)
    driver.create_subscription(JointState, 'joint_states', got['joint_states'].append, 50)
    driver.create_subscription(Imu, 'imu', got['imu'].append, 50)
    driver.create_subscription(Odometry, 'com_state', got['com_state'].append, 50)
    driver.create_subscription(DiagnosticArray, '/diagnostics', got['diag'].append, 50)
    executor.add_node(sim)
    executor.add_node(driver)
    try:
        assert spin_until(executor, lambda: sim.steps >= 30, 30.0)
        steps = sim.steps
        # lockstep: simulated time is exactly one period per step from the start time
        assert sim.time == pytest.approx(100.0 + 0.01 * steps, abs=1e-9)
        assert spin_until(executor, lambda: len(got['com_state']) >= 20, 5.0)
        odom = got['com_state'][-1]
        truth = sim.runner.plant.com()
        assert abs(odom.pose.pose.position.x - truth[0]) < 0.003
        assert abs(odom.pose.pose.position.y - truth[1]) < 0.003
        assert got['joint_states'][-1].name == names
        assert np.allclose(got['joint_states'][-1].position, targets, atol=0.05)
        imu = got['imu'][-1]
        assert abs(imu.linear_acceleration.z - 9.81) < 0.5     # standing still: gravity
        assert got['diag'][-1].status[0].level == DiagnosticStatus.OK
        # without answers the lockstep plant waits (answers already in flight drain first)
        executor.remove_node(driver)
        spin_until(executor, lambda: False, 0.3)
        before = sim.steps
        spin_until(executor, lambda: False, 0.5)
        assert sim.steps == before
    finally:
        executor.remove_node(sim)
        sim.destroy_node()
        driver.destroy_node()


def test_push_makes_it_fall_and_diagnostics_say_error(ros_context, executor):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from geometry_msgs.msg import WrenchStamped
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from walking_mpc.nodes.mujoco_simulator import MujocoSimulator

    sim = MujocoSimulator(context=ros_context, parameter_overrides=[
        Parameter('lockstep', value=True), Parameter('push_duration', value=1.0)])
    driver = Node('driver', context=ros_context)
    diags = []
    driver.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 200)
    executor.add_node(sim)
    executor.add_node(driver)
    try:
        bad = sim.set_parameters([Parameter('push_duration', value=-1.0)])
        assert not bad[0].successful and sim.params.push_duration == 1.0
        push = WrenchStamped()
        push.header.frame_id = 'world'
        push.wrench.force.y = 20.0
        sim.on_push(push)
        for _ in range(150):
            sim.step()
        assert sim.runner.plant.fallen
        assert spin_until(executor, lambda: diags and diags[-1].status[0].level
                          == DiagnosticStatus.ERROR, 5.0)
        assert 'fallen' in diags[-1].status[0].message
        # a fall stops the plant: the clock goes on, the physics and the estimate do not
        plant_time, t = sim.runner.plant.time, sim.time
        state, qpos = sim.runner.filter.state.copy(), sim.runner.plant.data.qpos.copy()
        for _ in range(20):
            sim.step()
        assert sim.time == pytest.approx(t + 20 * 0.01, abs=1e-9)
        assert sim.runner.plant.time == plant_time
        assert np.array_equal(sim.runner.filter.state, state)
        assert np.array_equal(sim.runner.plant.data.qpos, qpos)
        assert sim.steps_after_fall >= 20
    finally:
        executor.remove_node(sim)
        executor.remove_node(driver)
        sim.destroy_node()
        driver.destroy_node()
