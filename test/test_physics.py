# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
NAO in MuJoCo: model equality with Pinocchio, standing, closed-loop walks, pushes, falls.

Each walk is one closed loop through the whole stack (MPC every 0.1 s from the estimate, IK,
stabilizer, estimator on the simulated sensors, MuJoCo); the figures asserted are MuJoCo's
ground truth, compared with the plan or with an independent computation.
"""
import json

import numpy as np
import pinocchio as pin
import pytest

from walking_mpc.cli import main as cli_main
from walking_mpc.footsteps import straight_plan
from walking_mpc.ik.model import load_robot
from walking_mpc.ik.zmp import NAO_SOLE
from walking_mpc.params import WalkingConfig
from walking_mpc.physics.estimator import EstimatorParams, KinematicEstimator
from walking_mpc.physics.model import armature, build_model, PlantParams
from walking_mpc.physics.plant import JointMap, MujocoPlant
from walking_mpc.physics.report import summary
from walking_mpc.physics.sensors import SensorParams
from walking_mpc.physics.walk import PhysicsParams, run_physics
from walking_mpc.simulation import Push

import mujoco

CFG = WalkingConfig()
PLAN = straight_plan(10, 0.04, CFG.gait)
IDEAL = SensorParams.ideal()     # exact sensors, no delay: the loop these tests were made on


@pytest.fixture(scope='module')
def robot():
    return load_robot('nao')


@pytest.fixture(scope='module')
def walk():
    """The default 10-step closed-loop walk (bounded, kp 200), run once for several tests."""
    return run_physics(CFG, PLAN, sensors=IDEAL)


def test_mass_and_com_equal_pinocchio(robot):
    model = build_model()
    data = mujoco.MjData(model)
    jmap = JointMap(model, robot.joint_names)
    pin.seed(3)
    lo = np.array(robot.model.lowerPositionLimit)[7:]
    hi = np.array(robot.model.upperPositionLimit)[7:]
    assert abs(float(np.sum(model.body_mass)) - robot.mass) < 1e-9
    for _ in range(5):
        q = pin.randomConfiguration(robot.model, np.r_[-np.ones(7), lo],
                                    np.r_[np.ones(7), hi])
        jmap.to_mujoco(q, data.qpos)
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(data.subtree_com[0], pin.centerOfMass(robot.model,
                                                                         robot.data, q),
                                   atol=1e-9)
        assert np.allclose(jmap.to_pinocchio(data.qpos), q)


def test_armature_is_rotor_inertia_times_ratio_squared():
    model = build_model()
    jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, 'LKneePitch')
    assert model.dof_armature[model.jnt_dofadr[jid]] == pytest.approx(4.4e-7 * 130.85 ** 2)
    assert armature('RHipRoll') == pytest.approx(4.4e-7 * 201.3 ** 2)
    assert model.nu == 23      # RHipYawPitch follows LHipYawPitch through the equality


def test_foot_collision_boxes_are_the_sole_rectangle():
    model = build_model()
    for side, body in (('left', 'l_ankle'), ('right', 'r_ankle')):
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body)
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == bid
                 and model.geom_contype[g]]
        assert len(geoms) == 1
        pos, half = model.geom_pos[geoms[0]], model.geom_size[geoms[0]]
        sole = NAO_SOLE if side == 'left' else NAO_SOLE.mirrored()
        assert pos[0] + half[0] == pytest.approx(sole.front) and pos[0] - half[0] == \
            pytest.approx(-sole.back)
        assert pos[1] - half[1] == pytest.approx(-sole.right) and pos[1] + half[1] == \
            pytest.approx(sole.left)
        assert pos[2] - half[2] == pytest.approx(-0.04519)       # on the sole plane


def test_standing_cop_is_com_projection_and_estimate_matches(robot):
    plant = MujocoPlant(robot.joint_names)
    q = robot.q_nominal.copy()
    plant.reset(q)
    plant.step(2.0)
    assert not plant.fallen
    com = plant.com()
    assert np.linalg.norm(plant.cop() - com[:2]) < 0.002
    soles = {s: robot.frame_pose(q, f) for s, f in (('left', 'l_sole'), ('right', 'r_sole'))}
    est = KinematicEstimator(robot, EstimatorParams(), soles).update(plant.sensors())
    assert np.linalg.norm(est.com[:2] - com[:2]) < 0.002      # from encoders + IMU + FSR
    assert np.linalg.norm(est.zmp - plant.cop()) < 0.002       # FSR ZMP vs contact CoP
    assert all(est.contacts.values())


def test_closed_loop_walk_ten_steps(walk):
    s = summary(walk)
    assert not s['fallen'] and s['steps_taken'] == 10
    assert s['planned_distance'] == pytest.approx(0.36)
    assert abs(s['distance'] - s['planned_distance']) < 0.010
    assert s['max_slip_m'] < 0.005
    assert s['max_applied_torque_ratio'] <= 1.0 + 1e-9    # the clamp at the URDF effort
    # the servo demand before the clamp (kp (q* - q) - kv q') stays within the effort
    assert s['max_torque_ratio'] <= 1.0 and s['torque_saturated_fraction'] == 0.0
    assert s['max_tilt_deg'] < 5.0
    # closed loop: every tick started from the estimate, not from the previous prediction
    res = walk.results
    jumps = [np.abs(b.plan.com[0] - a.plan.com[1]).max() for a, b in zip(res[:-1], res[1:])]
    assert len(res) == int(round(walk.sim_time / CFG.mpc.sampling_period))
    assert np.median(jumps) > 1e-5
    # the estimate follows MuJoCo's CoM (it never reads it)
    err = np.array(walk.com_est) - np.array(walk.com_true)[:, :2]
    assert np.sqrt(np.mean(np.sum(err ** 2, axis=1))) < 0.003


def test_pushed_walk_does_not_fall(walk):
    push = Push(0.0, 1.2, 2.0, 0.4)
    log = run_physics(CFG, PLAN, push=push, sensors=IDEAL)
    s = summary(log)
    assert not s['fallen']
    assert abs(s['distance'] - s['planned_distance']) < 0.010
    # the push acted: the estimate moved towards +y compared with the unpushed walk
    k = [i for i, t in enumerate(log.t) if push.start <= t <= push.start + 0.6]
    dy = np.array(log.com_est)[k, 1] - np.array(walk.com_est)[k, 1]
    assert dy.max() > 5e-4


@pytest.mark.parametrize('case', ['kp30_open_loop', 'kp20', 'push20'])
def test_negative_controls_fall(case):
    if case == 'kp30_open_loop':       # the plan replayed on soft servos (no feedback)
        log = run_physics(CFG, PLAN, plant_params=PlantParams(leg_kp=30.0), sensors=IDEAL,
                          params=PhysicsParams(feedback='open_loop', stabilizer=False))
    elif case == 'kp20':               # closed loop, servos too soft
        log = run_physics(CFG, PLAN, plant_params=PlantParams(leg_kp=20.0), sensors=IDEAL)
    else:
        log = run_physics(CFG, PLAN, push=Push(0.0, 20.0, 2.0, 0.4), sensors=IDEAL)
    assert log.fallen and log.fall_time is not None
    plant = log.plant         # the state at the fall, checked from MuJoCo directly
    torso = mujoco.mj_name2id(plant.model, mujoco.mjtObj.mjOBJ_BODY, 'torso')
    R = plant.data.xmat[torso].reshape(3, 3)
    assert (np.arccos(R[2, 2]) > plant.params.fall_tilt
            or plant.data.xpos[torso][2] < plant.params.fall_height)
    if case == 'push20':
        assert log.fall_time > 2.0      # not before the push


def test_mpc_from_the_raw_estimate_without_stabilizer_falls():
    log = run_physics(CFG, PLAN, params=PhysicsParams(stabilizer=False, state_gain=1.0),
                      sensors=IDEAL)
    assert log.fallen


def test_cli_writes_summary(tmp_path, capsys):
    out = tmp_path / 'p.json'
    assert cli_main(['physics', '--steps', '2', '--json', str(out)]) == 0
    data = json.loads(out.read_text())
    for key in ('fallen', 'fall_time', 'steps_taken', 'distance', 'planned_distance',
                'max_tilt_deg', 'max_slip_m', 'cop_zmp_rms_m', 'max_torque_ratio',
                'max_foot_displacement_m'):
        assert key in data['summary']
    assert data['summary']['steps_taken'] == 2 and not data['summary']['fallen']
    assert 'fallen: False' in capsys.readouterr().out


def test_deterministic():
    plan = straight_plan(2, 0.04, CFG.gait)
    a, b = run_physics(CFG, plan, sensors=IDEAL), run_physics(CFG, plan, sensors=IDEAL)
    assert np.array_equal(np.array(a.com_true), np.array(b.com_true))
    assert np.array_equal(np.array(a.com_est), np.array(b.com_est))


def test_estimated_external_force_matches_the_cop_shift_of_a_push():
    """Standing, pushed sideways: the filter's d equals omega^2 (CoP - CoM) of MuJoCo."""
    from walking_mpc.physics.runner import PlantRunner
    runner = PlantRunner()
    hold = runner.initial_targets
    for _ in range(50):
        runner.advance(0.01, hold)
    assert np.abs(runner.filter.force).max() < 0.1        # no force while standing
    for _ in range(100):
        out = runner.advance(0.01, hold, force=np.array([0.0, 3.0, 0.0]))
    assert not out.fallen
    plant = runner.plant
    w2 = CFG.lipm.gravity / CFG.lipm.com_height
    expected = w2 * (plant.cop() - plant.com()[:2])        # ground truth, static balance
    d = runner.filter.force
    assert d[1] > 0.3                                     # in the direction of the push
    assert np.abs(d - expected).max() < 0.1 * abs(expected[1]) + 0.02
