# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Foot damping (CoP) control of the stabilizer (physics.stabilizer.FootDamping).

Checked against closed forms written here: the first-order recursion a+ = a (1 - dt / tau)
+ dt K e summed as a geometric series, the desired ZMP carried into the sole frame by hand,
and the sign of the rotation from the height of the sole's corners.
"""
import math

import numpy as np
import pinocchio as pin
import pytest

from walking_mpc.physics.sensors import FSR_POSITIONS, SensorParams
from walking_mpc.physics.stabilizer import FootDamping, rotate_sole, SOLE_BOX, \
    StabilizerParams

DT = 0.01


def pose(x=0.0, y=0.0, yaw=0.0):
    c, s = math.cos(yaw), math.sin(yaw)
    return pin.SE3(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]),
                   np.array([x, y, 0.0]))


def geometric(k, e, tau, n):
    """a_n of a_0 = 0, a+ = a (1 - DT / tau) + DT k e, in closed form."""
    r = 1.0 - DT / tau
    return DT * k * e * (1.0 - r ** n) / (1.0 - r)


def test_single_support_integrates_the_cop_error_with_a_leak():
    params = StabilizerParams(cop_gain=3.0, cop_leak_time_constant=0.5)
    damp = FootDamping(params)
    soles = {'left': pose(0.1, 0.05, math.pi / 2), 'right': pose()}
    # desired ZMP 10 mm ahead of the left sole in the world (+y): in the yawed sole frame it
    # is (0.01, 0) (x_sole = world y); its cells put the CoP at (0.03, 0.02) in the sole
    zmp_d = np.array([0.1, 0.06])
    cop = {'left': np.array([0.03, 0.02]), 'right': np.zeros(2)}
    loaded = {'left': True, 'right': False}
    for _ in range(20):
        out = damp.update(DT, zmp_d, soles, cop, loaded)
    ex, ey = 0.03 - 0.01, 0.02 - 0.0
    assert out['left'][0] == pytest.approx(geometric(3.0, ey, 0.5, 20), abs=1e-12)
    assert out['left'][1] == pytest.approx(geometric(3.0, -ex, 0.5, 20), abs=1e-12)
    assert np.array_equal(out['right'], np.zeros(2))


def test_the_desired_cop_is_clipped_to_the_cells_box_and_the_angle_bounded():
    cells = np.vstack([FSR_POSITIONS['left'], FSR_POSITIONS['right']])
    assert np.allclose(SOLE_BOX, [(cells[:, 0].min(), cells[:, 0].max()),
                                  (cells[:, 1].min(), cells[:, 1].max())], atol=5e-4, rtol=0)
    params = StabilizerParams(cop_gain=3.0, cop_max_angle=0.01)
    damp = FootDamping(params)
    soles = {'left': pose(), 'right': pose()}
    loaded = {'left': False, 'right': True}
    cop = {'left': np.zeros(2), 'right': np.array([0.0, 0.0])}
    out = damp.update(DT, np.array([0.5, -0.5]), soles, cop, loaded)   # far outside
    # p_d = the box's corner (0.07, -0.0299): e = (-0.07, 0.0299)
    assert out['right'][0] == pytest.approx(DT * 3.0 * (0.0 - SOLE_BOX[1][0]), abs=1e-15)
    assert out['right'][1] == pytest.approx(DT * 3.0 * SOLE_BOX[0][1], abs=1e-15)
    for _ in range(1000):
        out = damp.update(DT, np.array([0.5, -0.5]), soles, cop, loaded)
    assert np.allclose(np.abs(out['right']), 0.01, atol=0.0)


def test_double_support_only_leaks_and_a_lifted_foot_restarts_from_zero():
    params = StabilizerParams(cop_gain=3.0, cop_leak_time_constant=0.5)
    damp = FootDamping(params)
    soles = {'left': pose(), 'right': pose(0.0, -0.1)}
    cop = {'left': np.array([0.02, -0.01]), 'right': np.zeros(2)}
    for _ in range(10):
        a = damp.update(DT, np.zeros(2), soles, cop, {'left': True, 'right': False})['left']
    for n in range(1, 11):
        out = damp.update(DT, np.zeros(2), soles, cop, {'left': True, 'right': True})
        assert np.allclose(out['left'], a * (1.0 - DT / 0.5) ** n, rtol=1e-12, atol=0.0)
    out = damp.update(DT, np.zeros(2), soles, cop, {'left': False, 'right': True})
    assert np.array_equal(out['left'], np.zeros(2))


def test_the_rotation_lowers_the_side_the_load_must_move_to():
    # a CoP too far to +y (roll > 0) must lower the -y side; too far forward (pitch < 0)
    # must lift the toe: the corners' world heights, rotated by rotate_sole
    base = pose(0.2, 0.1, 0.7)
    rolled = rotate_sole(base, 0.05, 0.0)
    assert (rolled.act(np.array([0.0, -0.03, 0.0]))[2] ==
            pytest.approx(-0.03 * math.sin(0.05), abs=1e-15))
    pitched = rotate_sole(base, 0.0, -0.05)
    assert (pitched.act(np.array([0.07, 0.0, 0.0]))[2] ==
            pytest.approx(0.07 * math.sin(0.05), abs=1e-15))
    assert np.allclose(rotate_sole(base, 0.0, 0.0).homogeneous, base.homogeneous)


def test_on_with_nao_sensors_only():
    assert StabilizerParams.from_sensors(SensorParams()).cop_gain == 3.0
    assert StabilizerParams.from_sensors(SensorParams.ideal()).cop_gain == 0.0


def test_the_plan_follower_refuses_the_foot_damping_it_does_not_run():
    from walking_mpc.exceptions import ConfigError
    from walking_mpc.physics.controller import PlanFollower
    with pytest.raises(ConfigError, match='cop_gain'):
        PlanFollower(object(), stabilizer_params=StabilizerParams(cop_gain=3.0))
