# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The physics loop's fast paths (Python floats instead of small NumPy calls) against the
straightforward array formulas they replace, on random inputs.
"""
import math

import numpy as np
import pinocchio as pin

from walking_mpc.physics.estimator import AttitudeFilter, EstimatorParams, exp_so3, orthonormal
from walking_mpc.physics.sensors import cells_cop, FSR_POSITIONS

TOL = 1e-12


def _orthonormal_columns(R):
    x = R[:, 0] / np.linalg.norm(R[:, 0])
    y = R[:, 1] - (x @ R[:, 1]) * x
    y = y / np.linalg.norm(y)
    return np.column_stack([x, y, np.cross(x, y)])


def test_orthonormal_matches_gram_schmidt_on_columns():
    rng = np.random.default_rng(3)
    for _ in range(500):
        R = exp_so3(rng.standard_normal(3)) + 1e-3 * rng.standard_normal((3, 3))
        out = orthonormal(R)
        np.testing.assert_allclose(out, _orthonormal_columns(R), rtol=0, atol=TOL)
        np.testing.assert_allclose(out.T @ out, np.eye(3), rtol=0, atol=1e-12)


class _ArrayAttitude:
    """The attitude filter written on (3,) arrays (Mahony et al.), as a reference."""

    def __init__(self, f: AttitudeFilter):
        self.f = f
        self.R, self.bias, self.floor, self.R_out = f.R.copy(), f.bias.copy(), None, None

    def update(self, dt, gyro, acc, a_plan, kin):
        f = self.f
        ref = np.array([0.0, 0.0, f.g])
        ref[:2] = a_plan
        v = self.R.T @ ref
        e = np.cross(acc / np.linalg.norm(acc), v / np.linalg.norm(v))
        w = gyro - self.bias + f.kp * e
        self.bias = self.bias - f.ki * dt * e
        self.R = _orthonormal_columns(self.R @ exp_so3(w * dt))
        M = self.R @ kin.T
        tilt = np.array([math.atan2(M[2, 1], M[2, 2]), math.asin(-M[2, 0])])
        if self.floor is None:
            self.floor, self.R_out = tilt, self.R.copy()
        else:
            self.floor = self.floor + min(dt * f.kf, 1.0) * (tilt - self.floor)
        cr, sr = math.cos(self.floor[0]), math.sin(self.floor[0])
        cp, sp = math.cos(self.floor[1]), math.sin(self.floor[1])
        Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
        Rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
        M = self.R_out.T @ (Ry @ Rx @ kin)
        e = 0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
        self.R_out = _orthonormal_columns(self.R_out @ exp_so3((gyro - self.bias + f.kk * e) * dt))
        return pin.Quaternion(self.R_out).coeffs()


def test_attitude_filter_matches_array_formulas():
    rng = np.random.default_rng(5)
    params = EstimatorParams(attitude='filter', kinematic_time_constant=0.2)
    f = AttitudeFilter(params, 9.81)
    f.calibrate(0.01 * rng.standard_normal((20, 3)),
                np.array([0.1, -0.2, 9.81]) + 0.05 * rng.standard_normal((20, 3)))
    ref = _ArrayAttitude(f)
    for _ in range(300):
        gyro = 0.3 * rng.standard_normal(3)
        acc = np.array([0.0, 0.0, 9.81]) + rng.standard_normal(3)
        a_plan = 0.5 * rng.standard_normal(2)
        kin = exp_so3(0.05 * rng.standard_normal(3))
        quat = f.update(0.01, gyro, acc, a_plan, kin)
        np.testing.assert_allclose(quat, ref.update(0.01, gyro, acc, a_plan, kin), rtol=0,
                                   atol=TOL)
        np.testing.assert_allclose(f.bias, ref.bias, rtol=0, atol=TOL)
        np.testing.assert_allclose(f.R, ref.R, rtol=0, atol=TOL)


def test_cells_cop_matches_weighted_mean():
    rng = np.random.default_rng(7)
    pos = FSR_POSITIONS['left']
    for _ in range(500):
        cells = rng.uniform(-2.0, 25.0, 4)
        w = np.maximum(cells, 0.0)
        total, cop = cells_cop(cells, pos)
        assert abs(total - np.sum(w)) <= TOL * max(1.0, np.sum(w))
        if np.sum(w) > 1e-9:
            np.testing.assert_allclose(cop, (w[:, None] * pos).sum(axis=0) / np.sum(w),
                                       rtol=0, atol=TOL)


def test_dcm_stabilizer_matches_array_formulas():
    from walking_mpc.physics.stabilizer import DcmStabilizer, StabilizerParams
    rng = np.random.default_rng(11)
    params = StabilizerParams(max_zmp_offset=0.02, max_offset=0.01)
    stab = DcmStabilizer(params, 0.26, 9.81)
    w, offset = stab.omega, np.zeros(2)
    for _ in range(400):
        plan = tuple(rng.standard_normal(3) * s for s in (0.1, 0.2, 1.0))
        state = rng.standard_normal((3, 2)) * 0.05
        zmp = None if rng.uniform() < 0.1 else rng.standard_normal(2) * 0.05
        out = stab.update(0.01, plan, state, zmp)
        c_p, v_p, a_p = (x[:2] for x in plan)
        xi_err = (state[0] + state[1] / w) - (c_p + v_p / w)
        dz = (1.0 + params.dcm_gain / w) * xi_err
        if np.linalg.norm(dz) > params.max_zmp_offset:
            dz *= params.max_zmp_offset / np.linalg.norm(dz)
        z_d = c_p - a_p / w ** 2 + dz
        rate = -offset / params.leak_time_constant
        if zmp is not None:
            rate = rate + params.com_admittance * (zmp - z_d)
        offset = offset + 0.01 * rate
        if np.linalg.norm(offset) > params.max_offset:
            offset *= params.max_offset / np.linalg.norm(offset)
        for a, b in ((out.offset, offset), (out.zmp_desired, z_d), (out.dcm_error, xi_err)):
            np.testing.assert_allclose(a, b, rtol=0, atol=TOL)


def test_foot_damping_matches_array_formulas():
    from walking_mpc.physics.stabilizer import FootDamping, SOLE_BOX, StabilizerParams
    rng = np.random.default_rng(13)
    params = StabilizerParams(cop_gain=3.0, cop_max_angle=0.002)
    damping = FootDamping(params)
    angles = {'left': np.zeros(2), 'right': np.zeros(2)}
    for _ in range(400):
        loaded = {'left': bool(rng.uniform() < 0.8), 'right': bool(rng.uniform() < 0.5)}
        soles = {s: pin.SE3(exp_so3(0.3 * rng.standard_normal(3)), rng.standard_normal(3))
                 for s in ('left', 'right')}
        cops = {s: 0.05 * rng.standard_normal(2) for s in ('left', 'right')}
        zmp_d = rng.standard_normal(2)
        out = damping.update(0.01, zmp_d, soles, cops, loaded)
        single = sum(loaded.values()) == 1
        for side in ('left', 'right'):
            a = angles[side]
            if not loaded[side]:
                a[:] = 0.0
            else:
                rate = -a / params.cop_leak_time_constant
                if single:
                    R, t = soles[side].rotation, soles[side].translation
                    d = np.clip(R[:2, :2].T @ (zmp_d - t[:2]), [SOLE_BOX[0][0], SOLE_BOX[1][0]],
                                [SOLE_BOX[0][1], SOLE_BOX[1][1]])
                    e = cops[side] - d
                    rate = rate + params.cop_gain * np.array([e[1], -e[0]])
                a += 0.01 * rate
                np.clip(a, -params.cop_max_angle, params.cop_max_angle, out=a)
            np.testing.assert_allclose(out[side], a, rtol=0, atol=TOL)
