# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The drift measurement of the walking odometry (walking_mpc.tools.odometry_drift), no ROS."""
import math

import numpy as np
import pytest

from walking_mpc.tools.odometry_drift import _relative, odometry_drift


def test_relative_pose_against_the_rotation_written_out():
    origin = np.array([1.0, 2.0, 0.5])
    # a point 0.3 m ahead and 0.1 m to the left of the origin, turned by 0.2 rad
    x = 1.0 + 0.3 * math.cos(0.5) - 0.1 * math.sin(0.5)
    y = 2.0 + 0.3 * math.sin(0.5) + 0.1 * math.cos(0.5)
    np.testing.assert_allclose(_relative(origin, np.array([x, y, 0.7])), [0.3, 0.1, 0.2],
                               atol=1e-12)
    assert _relative(np.array([0.0, 0.0, 3.0]), np.array([0.0, 0.0, -3.0]))[2] == \
        pytest.approx(2 * math.pi - 6.0)


@pytest.mark.slow
def test_a_short_mujoco_walk_keeps_the_odometry_on_the_torso():
    r = odometry_drift(distance=0.3, speed=0.1)
    assert not r['fallen']
    assert r['displacement'] >= 0.3 and r['distance'] >= r['displacement']
    # measured 0.1 mm and 0.003 rad (commit of this test): within 1 cm and 0.02 rad
    assert r['error_xy'] < 0.01 and abs(r['error_yaw']) < 0.02
    assert r['series'] and all(e >= 0.0 for _, _, e, _ in r['series'])
