# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The walking odometry on ROS: nav_msgs/Odometry and the /tf transform odom -> base_footprint.

The pose and twist are :class:`walking_mpc.odometry.FootprintOdometry`'s (pose in the parent
frame, twist in the child frame, REP 105); the transform is the same pose. ``tf2_msgs`` is
optional: :func:`tf_message_type` is None without it (``nao_estimator`` then says so on
/diagnostics).
"""
from __future__ import annotations

import math

from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
import numpy as np

from .time import fill_stamp


def tf_message_type():
    """``tf2_msgs/msg/TFMessage``, or None when tf2_msgs is not installed."""
    try:
        from tf2_msgs.msg import TFMessage
    except ImportError:
        return None
    return TFMessage


def fill_odometry(msg: Odometry, t_ns: int, parent: str, child: str, pose: np.ndarray,
                  twist: np.ndarray) -> Odometry:
    """
    Fill an Odometry in place: pose (x, y, yaw) in ``parent``, twist (v_x, v_y, w_z) in ``child``.

    :return: ``msg``.
    """
    fill_stamp(msg.header.stamp, t_ns)
    msg.header.frame_id, msg.child_frame_id = parent, child
    p = msg.pose.pose
    p.position.x, p.position.y, p.position.z = float(pose[0]), float(pose[1]), 0.0
    p.orientation.z, p.orientation.w = math.sin(0.5 * pose[2]), math.cos(0.5 * pose[2])
    msg.twist.twist.linear.x, msg.twist.twist.linear.y = float(twist[0]), float(twist[1])
    msg.twist.twist.angular.z = float(twist[2])
    return msg


def transform(odometry: Odometry) -> TransformStamped:
    """Return the /tf transform of an Odometry's pose (same stamp and frames)."""
    tf = TransformStamped()
    tf.header = odometry.header
    tf.child_frame_id = odometry.child_frame_id
    p = odometry.pose.pose
    tf.transform.translation.x, tf.transform.translation.y = p.position.x, p.position.y
    tf.transform.rotation = p.orientation
    return tf
