# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Walking odometry: the pose and twist of ``base_footprint`` in ``odom`` (REP 105, REP 120).

The estimator's kinematic odometry (:class:`walking_mpc.physics.estimator.KinematicEstimator`:
the stance foot anchored in the world, the base placed by the leg's encoders and the IMU)
gives a configuration q per sensor sample, its free-flyer base ``base_link`` (the torso) in
the estimator's world frame, which is ``odom``: continuous, drifting, its origin where the
robot started. ``base_footprint`` is the base projected on the ground: (x, y, 0) and the yaw
of the base, no roll or pitch (REP 120).

The twist is the motion between two consecutive samples, in ``base_footprint`` (the child
frame of nav_msgs/Odometry): the chord (x_k - x_{k-1}, y_k - y_{k-1}) / dt rotated by minus the
mid yaw (yaw_{k-1} + yaw_k) / 2, and the wrapped yaw difference / dt. For a base on a circle of
radius R at a constant rate w this is exactly (2 R sin(w dt / 2) / dt, 0, w) (the chord of the
arc is along the mid heading). No ROS here.
"""
from __future__ import annotations

import math

import numpy as np

from .geometry import yaw_of_quaternion


def footprint(q: np.ndarray) -> np.ndarray:
    """
    Return (x, y, yaw) of ``base_footprint``: the free-flyer base of ``q`` on the ground.

    :param q: Pinocchio configuration, free flyer first (x, y, z, qx, qy, qz, qw).
    """
    return np.array([float(q[0]), float(q[1]), yaw_of_quaternion(*(float(v) for v in q[3:7]))])


class FootprintOdometry:
    """The odometry of consecutive configurations (module docstring)."""

    def __init__(self):
        """Start without a sample: the first twist is zero."""
        self._last: tuple[int, np.ndarray] | None = None

    def reset(self) -> None:
        """Forget the last sample (time jumped back): the next twist is zero."""
        self._last = None

    def update(self, q: np.ndarray, t_ns: int) -> tuple[np.ndarray, np.ndarray]:
        """
        Take the configuration of the sample at ``t_ns``.

        :param q: Estimated configuration (free flyer first).
        :param t_ns: The sample's time [ns].
        :return: (pose (x, y, yaw) in ``odom``, twist (v_x, v_y, w_z) in ``base_footprint``).
        """
        pose = footprint(q)
        twist = np.zeros(3)
        if self._last is not None and t_ns > self._last[0]:
            t0, prev = self._last
            dt = (t_ns - t0) * 1e-9
            dyaw = math.remainder(pose[2] - prev[2], math.tau)
            mid = prev[2] + 0.5 * dyaw
            c, s = math.cos(mid), math.sin(mid)
            dx, dy = pose[0] - prev[0], pose[1] - prev[1]
            twist = np.array([c * dx + s * dy, -s * dx + c * dy, dyaw]) / dt
        self._last = (int(t_ns), pose)
        return pose, twist
