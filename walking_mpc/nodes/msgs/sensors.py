# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""Fill sensor_msgs/Imu and sensor_msgs/JointState from a plant's readings (in place)."""
from __future__ import annotations

from .time import fill_stamp


def fill_joint_state(msg, stamp_ns: int, positions, velocities):
    """
    Write the stamp, positions [rad] and velocities [rad/s] into ``msg`` (names kept).

    :return: ``msg``.
    """
    fill_stamp(msg.header.stamp, stamp_ns)
    msg.position = [float(v) for v in positions]
    msg.velocity = [float(v) for v in velocities]
    return msg


def fill_imu(msg, stamp_ns: int, frame: str, quat, gyro, accelerometer):
    """
    Write an IMU reading into ``msg``: orientation (x, y, z, w), angular velocity, linear acc.

    :return: ``msg``.
    """
    fill_stamp(msg.header.stamp, stamp_ns)
    msg.header.frame_id = frame
    o, w, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
    o.x, o.y, o.z, o.w = (float(v) for v in quat)
    w.x, w.y, w.z = (float(v) for v in gyro)
    a.x, a.y, a.z = (float(v) for v in accelerometer)
    return msg
