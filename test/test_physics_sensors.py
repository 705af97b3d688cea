# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
NAO's sensor models, delays, model error and the estimation that holds under them.

Each check compares with an independent computation: the quantisation step from 2 pi / 4096,
the FSR CoP as a force-weighted mean written out here, the attitude filter against the tilt
of a static IMU, the delayed servo reference against the undelayed ramp shifted in time, the
drawn model error against the MuJoCo model's arrays.
"""
import math

import mujoco
import numpy as np
import pytest

from walking_mpc.footsteps import straight_plan
from walking_mpc.params import WalkingConfig
from walking_mpc.physics.estimator import AttitudeFilter, EstimatorParams
from walking_mpc.physics.model import build_model
from walking_mpc.physics.model_error import ModelError, ModelErrorParams
from walking_mpc.physics.plant import FootPressure, Sensors
from walking_mpc.physics.report import summary
from walking_mpc.physics.sensors import cells_cop, FSR_POSITIONS, FSR_SHARE, fsr_cells, \
    quat_to_rpy, rpy_to_quat, SensorModel, SensorParams
from walking_mpc.physics.stabilizer import StabilizerParams
from walking_mpc.physics.sensors import DelayLine
from walking_mpc.physics.walk import outcome_of, run_physics

CFG = WalkingConfig()
N_JOINTS = 24


def exact_sample(t=0.0, q=None, quat=(0.0, 0.0, 0.0, 1.0), gyro=(0.0, 0.0, 0.0),
                 acc=(0.0, 0.0, 9.81), feet=None):
    feet = feet or {'left': FootPressure(26.0, np.array([0.01, 0.0])),
                    'right': FootPressure(26.0, np.array([0.01, 0.0]))}
    return Sensors(t, np.zeros(N_JOINTS) if q is None else np.asarray(q, dtype=float),
                   np.array(quat, dtype=float), np.array(gyro, dtype=float),
                   np.array(acc, dtype=float), feet)


def test_encoders_are_quantised_at_12_bits_per_turn():
    p = SensorParams(noise_scale=0.0, fsr_model='exact')
    step = 2.0 * math.pi / 4096                    # NAO's MRE: 4096 values per turn
    assert p.encoder_step == pytest.approx(step, rel=1e-12)
    model = SensorModel(p, np.random.default_rng(0), N_JOINTS)
    q = np.random.default_rng(1).uniform(-2.0, 2.0, N_JOINTS)
    m = model.measure(exact_sample(q=q)).encoders
    k = m / step
    assert np.allclose(k, np.round(k), atol=1e-9)  # multiples of the step ...
    assert np.all(np.abs(m - q) <= step / 2 + 1e-12)   # ... the nearest one


def test_encoder_noise_has_the_documented_sigma():
    p = SensorParams(encoder_bits=0, fsr_model='exact')
    model = SensorModel(p, np.random.default_rng(2), N_JOINTS)
    err = np.array([model.measure(exact_sample(t=0.01 * i)).encoders for i in range(400)])
    sigma = math.radians(0.1)
    assert np.std(err) == pytest.approx(sigma, rel=0.05)
    assert abs(np.mean(err)) < 4 * sigma / math.sqrt(err.size)
    doubled = SensorModel(p.scaled(2.0), np.random.default_rng(2), N_JOINTS)
    err2 = np.array([doubled.measure(exact_sample(t=0.01 * i)).encoders for i in range(400)])
    assert np.std(err2) == pytest.approx(2 * sigma, rel=0.05)


@pytest.mark.parametrize('side', ['left', 'right'])
def test_four_cells_report_the_cop_inside_their_hull(side):
    pos = FSR_POSITIONS[side]
    rng = np.random.default_rng(3)
    lo, hi = pos.min(axis=0) + 0.01, pos.max(axis=0) - 0.01
    for _ in range(20):
        cop = rng.uniform(lo, hi)
        force = rng.uniform(5.0, 50.0)
        f = fsr_cells(force, cop, pos)
        if np.any(f <= 0.0):       # a corner the cells cannot reach without pulling
            continue
        assert np.sum(f) == pytest.approx(force, rel=1e-12)
        mean = sum(fi * ri for fi, ri in zip(f, pos)) / sum(f)   # the force-weighted mean
        np.testing.assert_allclose(mean, cop, atol=1e-12)
        total, c = cells_cop(f, pos)
        assert total == pytest.approx(force)
        np.testing.assert_allclose(c, mean, atol=1e-12)


@pytest.mark.parametrize('side', ['left', 'right'])
def test_precomputed_cell_share_equals_a_fresh_least_norm_solution(side):
    """FSR_SHARE (computed once) against lstsq of the cells' equilibrium, solved afresh."""
    pos = FSR_POSITIONS[side]
    a = np.vstack([np.ones(4), pos.T])                     # sum f = F, sum f r = F p
    rhs = 30.0 * np.array([1.0, 0.02, 0.003])
    fresh = np.linalg.lstsq(a, rhs, rcond=None)[0]          # minimum norm for this 3 x 4 system
    np.testing.assert_allclose(FSR_SHARE[side] @ rhs, fresh, atol=1e-9)
    cop = np.array([0.02, 0.003])
    np.testing.assert_allclose(fsr_cells(30.0, cop, pos, share=FSR_SHARE[side]),
                               fsr_cells(30.0, cop, pos), atol=1e-12)


def test_cells_cannot_pull_nor_exceed_their_range():
    pos = FSR_POSITIONS['left']
    f = fsr_cells(52.0, np.array([0.095, 0.0]), pos)       # CoP at the toe, beyond the cells
    assert np.all(f >= 0.0)
    _, c = cells_cop(f, pos)
    assert c[0] <= pos[:, 0].max() + 1e-12                  # reported on the cells' border
    f = fsr_cells(80.0, np.array([0.02, 0.0]), pos, saturation=25.0)
    assert np.all(f <= 25.0) and np.sum(f) < 80.0           # Aldebaran: 0-25 N per cell


def test_fsr_model_errors_are_drawn_per_episode_and_seeded():
    p = SensorParams()
    a = SensorModel(p, np.random.default_rng(7), N_JOINTS)
    b = SensorModel(p, np.random.default_rng(7), N_JOINTS)
    c = SensorModel(p, np.random.default_rng(8), N_JOINTS)
    sa, sb, sc = (m.measure(exact_sample()) for m in (a, b, c))
    np.testing.assert_array_equal(sa.cells['left'], sb.cells['left'])
    assert not np.array_equal(sa.cells['left'], sc.cells['left'])
    assert np.all(np.abs(a.fsr_gain['left'] - 1.0) < 0.5)   # 10 % sigma
    assert SensorParams.ideal().is_ideal
    s = exact_sample()
    assert SensorModel(SensorParams.ideal(), np.random.default_rng(0), N_JOINTS).measure(s) is s


def test_attitude_filter_converges_to_the_tilt_of_a_static_imu():
    roll, pitch = math.radians(4.0), math.radians(-3.0)
    quat = rpy_to_quat(roll, pitch, 0.3)
    R = np.array(mujoco_quat_matrix(quat))
    f = R.T @ np.array([0.0, 0.0, 9.81])                    # specific force, IMU frame
    model = SensorModel(SensorParams(), np.random.default_rng(11), N_JOINTS)
    filt = AttitudeFilter(EstimatorParams(attitude='filter'), 9.81)   # starts level
    est = None
    for i in range(4000):                                   # 40 s at 100 Hz
        m = model.measure(exact_sample(t=0.01 * i, quat=quat, acc=f))
        est = filt.update(0.01, m.gyro, m.accelerometer)
    r, p, _ = quat_to_rpy(est)
    # the only steady error is the accelerometer bias, read as gravity: the tilt whose
    # gravity direction in the IMU frame, (-sin p, sin r cos p, cos r cos p), is f + b
    g = f + model.accel_bias
    expected = (math.atan2(g[1], g[2]), math.atan2(-g[0], math.hypot(g[1], g[2])))
    noise = math.radians(0.1)
    assert abs(r - expected[0]) < noise and abs(p - expected[1]) < noise
    assert abs(r - roll) < math.radians(1.0) and abs(p - pitch) < math.radians(1.0)
    # the roll and pitch gyro biases were learnt (the yaw one is not observable from gravity)
    assert np.allclose(filt.bias[:2], model.gyro_bias[:2], atol=2e-3)


def mujoco_quat_matrix(quat_xyzw):
    x, y, z, w = quat_xyzw
    out = np.zeros(9)
    mujoco.mju_quat2Mat(out, np.array([w, x, y, z]))
    return out.reshape(3, 3)


class _RecordingPlant:
    """Records the servo reference at every plant step (no physics)."""

    def __init__(self, h):
        self.h, self.t, self.ref = h, 0.0, np.zeros(1)
        self.trace = [(0.0, 0.0)]

    def step(self, duration, targets_end):
        n = int(round(duration / self.h))
        start = self.ref.copy()
        for i in range(1, n + 1):
            self.t += self.h
            self.trace.append((self.t, float((start + (targets_end - start) * i / n)[0])))
        self.ref = np.asarray(targets_end, dtype=float).copy()

    def sensors(self):
        return self.t


@pytest.mark.parametrize('delay', [0.0, 0.004, 0.01, 0.013, 0.02])
def test_actuation_delay_shifts_the_servo_reference(delay):
    dt, h = 0.01, 0.001
    plant = _RecordingPlant(h)
    p = SensorParams(actuation_delay=delay, sensing_delay=0.0)
    line = DelayLine(p, dt, h, np.zeros(1), None)
    targets = [math.sin(0.7 * k) for k in range(1, 40)]
    for q in targets:
        line.advance(plant, np.array([q]), lambda s: s)
    # undelayed: ramp to targets[k] over period k; delayed: the same shifted by delay
    knots_t = np.arange(len(targets) + 1) * dt
    knots_q = np.r_[0.0, targets]
    t, ref = np.array(plant.trace).T
    expected = np.interp(t - delay, knots_t, knots_q, left=0.0)
    np.testing.assert_allclose(ref, expected, atol=1e-12)


@pytest.mark.parametrize('delay', [0.0, 0.007, 0.01, 0.02])
def test_sensing_delay_hands_over_the_sample_taken_that_long_ago(delay):
    dt, h = 0.01, 0.001
    plant = _RecordingPlant(h)
    line = DelayLine(SensorParams(sensing_delay=delay, actuation_delay=0.0), dt, h,
                     np.zeros(1), 0.0)
    for k in range(1, 10):
        got = line.advance(plant, np.zeros(1), lambda s: s)   # the sample is its time
        assert got == pytest.approx(max(0.0, k * dt - delay), abs=1e-12)


def test_outcome_tells_falls_from_controller_losses():
    assert outcome_of(None, None) == 'walked'
    assert outcome_of(2.0, None) == 'fell'
    assert outcome_of(None, 1.5) == 'controller_loss'
    assert outcome_of(2.0, 1.5) == 'controller_loss'     # the controller gave up first
    assert outcome_of(1.0, 1.5) == 'fell'


def test_model_error_is_drawn_in_range_and_applied_to_mujoco_only():
    p = ModelErrorParams()
    a = ModelError.draw(np.random.default_rng(5), p)
    assert a == ModelError.draw(np.random.default_rng(5), p)
    assert a != ModelError.draw(np.random.default_rng(6), p)
    assert all(abs(k - 1.0) <= p.mass_error for k in a.mass_scale.values())
    assert p.friction_range[0] <= a.friction <= p.friction_range[1]
    assert math.hypot(*a.slope) <= p.slope_max and abs(a.step_height) <= p.step_max
    nominal, perturbed = build_model(), build_model(model_error=a)
    for name, k in a.mass_scale.items():
        b = mujoco.mj_name2id(nominal, mujoco.mjtObj.mjOBJ_BODY, name)
        assert perturbed.body_mass[b] == pytest.approx(k * nominal.body_mass[b], rel=1e-12)
    for name, k in a.servo_gain_scale.items():
        i = mujoco.mj_name2id(nominal, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        if i >= 0:
            assert perturbed.actuator_gainprm[i, 0] == pytest.approx(
                k * nominal.actuator_gainprm[i, 0])
    floor = mujoco.mj_name2id(perturbed, mujoco.mjtObj.mjOBJ_GEOM, 'floor')
    assert perturbed.geom_friction[floor, 0] == pytest.approx(a.friction)
    assert ModelError.none().is_none


def test_floor_step_top_is_at_the_drawn_height():
    error = ModelError(step_height=0.008, step_x=0.2)
    model = build_model(model_error=error)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, 'floor_step')
    top = data.geom_xpos[g][2] + model.geom_size[g][2]
    left_edge = data.geom_xpos[g][0] - model.geom_size[g][0]
    assert top == pytest.approx(0.008, abs=1e-12)
    assert left_edge == pytest.approx(0.2, abs=1e-12)


def test_same_seed_same_walk_other_seed_other_walk():
    plan = straight_plan(2, 0.04, CFG.gait)
    a, b = run_physics(CFG, plan, seed=3), run_physics(CFG, plan, seed=3)
    c = run_physics(CFG, plan, seed=4)
    assert np.array_equal(np.array(a.com_true), np.array(b.com_true))
    assert np.array_equal(np.array(a.com_est), np.array(b.com_est))
    assert not np.array_equal(np.array(a.com_true), np.array(c.com_true))


@pytest.mark.slow
def test_nao_sensors_default_walks():
    log = run_physics(CFG, straight_plan(6, 0.04, CFG.gait), seed=1)
    s = summary(log)
    assert log.outcome == 'walked' and s['steps_taken'] == 6 and s['sensors'] == 'nao'
    assert abs(s['distance'] - s['planned_distance']) < 0.02
    assert s['cop_zmp_rms_m'] < 0.035


@pytest.mark.slow
def test_negative_control_todays_estimator_falls_under_nominal_noise():
    """Today's settings (board attitude, 1 mm CoM noise, admittance 3 / s) under NAO's noise."""
    sensors = SensorParams(sensing_delay=0.0, actuation_delay=0.0)     # the noise alone
    log = run_physics(CFG, straight_plan(10, 0.04, CFG.gait), sensors=sensors, seed=0,
                      estimator_params=EstimatorParams(), stabilizer_params=StabilizerParams())
    assert log.outcome != 'walked'
