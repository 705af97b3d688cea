# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The walking odometry (walking_mpc.odometry) against closed forms (issue 24)."""
import math

import numpy as np
import pinocchio as pin
import pytest

from walking_mpc.odometry import footprint, FootprintOdometry


def _q(x, y, z, roll, pitch, yaw):
    """A free-flyer configuration (pinocchio's quaternion x, y, z, w) with 3 joints."""
    quat = pin.Quaternion(pin.rpy.rpyToMatrix(roll, pitch, yaw))
    return np.array([x, y, z, quat.x, quat.y, quat.z, quat.w, 0.1, -0.2, 0.3])


@pytest.mark.parametrize('yaw', [0.0, 0.7, -2.9, math.pi - 1e-6])
def test_footprint_is_the_base_on_the_ground_yaw_only(yaw):
    # roll and pitch of the torso do not change the footprint's yaw (z-y-x Euler angles)
    q = _q(0.3, -0.2, 0.31, 0.05, -0.08, yaw)
    R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    expected = math.atan2(R[1, 0], R[0, 0])         # independent: from the rotation matrix
    np.testing.assert_allclose(footprint(q), [0.3, -0.2, expected], atol=1e-12)


def test_twist_on_a_circle_is_the_closed_form():
    """A base on a circle of radius R at rate w: (2 R sin(w dt / 2) / dt, 0, w), child frame."""
    R, w, dt = 0.8, 0.4, 0.01
    odom = FootprintOdometry()
    t0 = 1000 * 10 ** 9
    for k in range(400):        # across +-pi: the yaw difference is wrapped
        a = w * k * dt + 2.8
        q = _q(R * math.sin(a), R * (1 - math.cos(a)), 0.3, 0.0, 0.0, a)
        pose, twist = odom.update(q, t0 + k * 10 ** 7)
        np.testing.assert_allclose(pose[:2], [R * math.sin(a), R * (1 - math.cos(a))],
                                   atol=1e-12)
        assert math.remainder(pose[2] - a, math.tau) == pytest.approx(0.0, abs=1e-12)
        if k == 0:
            assert np.all(twist == 0.0)
        else:
            np.testing.assert_allclose(twist, [2 * R * math.sin(w * dt / 2) / dt, 0.0, w],
                                       atol=1e-9)
    odom.reset()
    assert np.all(odom.update(q, t0)[1] == 0.0)     # after a reset: no twist
