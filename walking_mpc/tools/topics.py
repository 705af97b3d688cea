# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The topics of the walking_mpc stack and their message types, written once.

Relative names (resolved in the node's namespace) except ``/diagnostics``. The recorder's
``--all`` records every one of them; the demo records the subset :data:`DEMO_TOPICS`. No ROS
import here, so the table is readable without rclpy.
"""
from __future__ import annotations

#: Topic -> message type (``package/msg/Name``) of every walking_mpc node's inputs and outputs.
WALKING_MPC_TOPICS: dict[str, str] = {
    'cmd_vel': 'geometry_msgs/msg/Twist',
    'footsteps': 'trajectory_msgs/msg/MultiDOFJointTrajectory',
    'com_state': 'nav_msgs/msg/Odometry',
    'zmp_measured': 'geometry_msgs/msg/PointStamped',
    'push': 'geometry_msgs/msg/WrenchStamped',
    'zmp': 'geometry_msgs/msg/PointStamped',
    'zmp_preview': 'nav_msgs/msg/Path',
    'com': 'nav_msgs/msg/Odometry',
    'com_trajectory': 'trajectory_msgs/msg/MultiDOFJointTrajectory',
    'footsteps/ref': 'trajectory_msgs/msg/MultiDOFJointTrajectory',
    'footsteps/actual': 'trajectory_msgs/msg/MultiDOFJointTrajectory',
    'markers': 'visualization_msgs/msg/MarkerArray',
    'joint_targets': 'sensor_msgs/msg/JointState',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
}

#: The NAO topics (nao_lola, ros-sports walk): not in rosbags' type store, so not recorded.
NAO_TOPICS: dict[str, str] = {
    'motion/sole_poses': 'biped_interfaces/msg/SolePoses',
    'effectors/joint_positions': 'nao_lola_command_msgs/msg/JointPositions',
    'effectors/joint_stiffnesses': 'nao_lola_command_msgs/msg/JointStiffnesses',
    'sensors/joint_positions': 'nao_lola_sensor_msgs/msg/JointPositions',
    'sensors/accelerometer': 'nao_lola_sensor_msgs/msg/Accelerometer',
    'sensors/gyroscope': 'nao_lola_sensor_msgs/msg/Gyroscope',
    'sensors/angle': 'nao_lola_sensor_msgs/msg/Angle',
    'sensors/fsr': 'nao_lola_sensor_msgs/msg/FSR',
}

#: What ``walking-mpc demo`` records: the loop's signals, without markers and interop topics.
DEMO_TOPICS: dict[str, str] = {name: WALKING_MPC_TOPICS[name] for name in (
    'cmd_vel', 'push', 'com_state', 'zmp_measured', 'zmp', 'zmp_preview', 'com',
    'com_trajectory', 'footsteps/ref', 'footsteps/actual', 'joint_targets', '/diagnostics')}

__all__ = ['DEMO_TOPICS', 'NAO_TOPICS', 'WALKING_MPC_TOPICS']
