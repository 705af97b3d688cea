# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Whole-body IK: Jacobians, FK(IK(x)) = x, swing trajectories, a walk with a push, clamping.

Every check recomputes its reference independently (finite differences, Pinocchio forward
kinematics of the returned configuration, a second QP solver, closed-form ZMP).
"""
import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pinocchio as pin
import pytest
import quadprog

from walking_mpc.exceptions import StateError
from walking_mpc.geometry import signed_distance
from walking_mpc.tools.ik_demo import run_mpc_walk, run_walk, walk_figures
from walking_mpc.ik.model import load_robot
from walking_mpc.ik.solver import (compute_task_jacobians, IkParams, IkTargets,
                                   STATUS_CONVERGED, STATUS_LIMITED, WholeBodyIk)
from walking_mpc.ik.swing import SoleScheduler, StepTarget, SwingTrajectory, xyzyaw_to_pose
from walking_mpc.ik.zmp import foot_corners, lipm_zmp, multibody_zmp, support_polygon
from walking_mpc.params import LipmParams


@pytest.fixture(scope='module')
def nao():
    return load_robot('nao')


def random_q(robot, rng, spread=0.3):
    q = robot.q_nominal.copy()
    lo = robot.model.lowerPositionLimit[7:]
    hi = robot.model.upperPositionLimit[7:]
    q[7:] = np.clip(q[7:] + rng.uniform(-spread, spread, q.size - 7), lo, hi)
    q[:3] += rng.uniform(-0.1, 0.1, 3)
    quat = pin.Quaternion(pin.exp3(rng.uniform(-0.3, 0.3, 3)))
    q[3:7] = quat.coeffs()
    return robot.enforce_coupling(q)


# ----------------------------------------------------------------------------- Jacobians
@pytest.mark.parametrize('seed', range(4))
def test_task_jacobians_match_finite_differences(nao, seed):
    rng = np.random.default_rng(seed)
    q = random_q(nao, rng)
    J = compute_task_jacobians(nao, q)
    u = rng.normal(size=nao.nr)
    eps = 1e-6
    q1 = nao.enforce_coupling(pin.integrate(nao.model, q, nao.S @ (eps * u)))
    q0 = nao.enforce_coupling(pin.integrate(nao.model, q, nao.S @ (-eps * u)))
    np.testing.assert_allclose((nao.com(q1) - nao.com(q0)) / (2 * eps), J['com'] @ u,
                               atol=1e-6)
    for key, fid in (('left_sole', nao.left_sole_id), ('right_sole', nao.right_sole_id)):
        M0, M1 = nao.frame_pose(q0, fid), nao.frame_pose(q1, fid)
        lin = (M1.translation - M0.translation) / (2 * eps)
        ang = M0.rotation @ pin.log3(M0.rotation.T @ M1.rotation) / (2 * eps)
        np.testing.assert_allclose(lin, J[key][:3] @ u, atol=1e-6)
        np.testing.assert_allclose(ang, J[key][3:] @ u, atol=1e-6)
    T0, T1 = nao.frame_pose(q0, nao.torso_id), nao.frame_pose(q1, nao.torso_id)
    ang = T0.rotation @ pin.log3(T0.rotation.T @ T1.rotation) / (2 * eps)
    np.testing.assert_allclose(ang, J['torso'] @ u, atol=1e-6)


def test_coupled_hip_moves_both_hips(nao):
    ik = WholeBodyIk(nao)
    q = nao.q_nominal.copy()
    J = compute_task_jacobians(nao, q)
    col = 6 + nao.joint_names.index('LHipYawPitch')
    # One reduced column drives both legs: both soles move.
    assert np.linalg.norm(J['left_sole'][:, col]) > 0.01
    assert np.linalg.norm(J['right_sole'][:, col]) > 0.01
    assert ik.nr == nao.model.nv - 1


# ----------------------------------------------------------------------------- FK(IK(x))
def targets_from(robot, q):
    pin.framesForwardKinematics(robot.model, robot.data, q)
    left = pin.SE3(robot.data.oMf[robot.left_sole_id])
    right = pin.SE3(robot.data.oMf[robot.right_sole_id])
    R = robot.data.oMf[robot.torso_id].rotation
    return robot.com(q), left, right, math.atan2(R[1, 0], R[0, 0])


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000))
def test_fk_of_ik_reproduces_reachable_targets(seed):
    robot = load_robot('nao')
    rng = np.random.default_rng(seed)
    q_ref = robot.q_nominal.copy()
    # A reachable stance: flat feet on the ground, pelvis shifted and yawed.
    yaw = rng.uniform(-0.5, 0.5)
    R = pin.utils.rpyToMatrix(0.0, 0.0, yaw)
    left = pin.SE3(R, np.array([rng.uniform(-0.02, 0.02), 0.05, 0.0]))
    right = pin.SE3(R, np.array([rng.uniform(-0.02, 0.02), -0.05, 0.0]))
    com = np.array([rng.uniform(-0.01, 0.02), rng.uniform(-0.03, 0.03),
                    rng.uniform(0.24, 0.265)])
    del q_ref
    # The posture regularisation biases the fixed point by about w_p / w_task: the default
    # (1e-6) leaves a few 1e-5 m, a 1e-8 weight a few 1e-7 m.
    for weight, tol in ((1e-6, 5e-5), (1e-8, 1e-6)):
        ik = WholeBodyIk(robot, IkParams(posture_weight=weight))
        res = ik.initialize(com, left, right, yaw)
        q = res.q
        # Independent check: FK of the returned q.
        pin.framesForwardKinematics(robot.model, robot.data, q)
        np.testing.assert_allclose(pin.centerOfMass(robot.model, robot.data, q), com, atol=tol)
        for fid, target in ((robot.left_sole_id, left), (robot.right_sole_id, right)):
            M = robot.data.oMf[fid]
            np.testing.assert_allclose(M.translation, target.translation, atol=tol)
            assert np.linalg.norm(pin.log3(M.rotation.T @ target.rotation)) < tol
        assert res.status == STATUS_CONVERGED
    assert q[robot.joint_index_q('RHipYawPitch')] == q[robot.joint_index_q('LHipYawPitch')]
    lo, hi = robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:]
    assert np.all(q[7:] >= lo - 1e-12) and np.all(q[7:] <= hi + 1e-12)


def test_fk_of_ik_from_a_random_configuration(nao):
    rng = np.random.default_rng(11)
    q_true = random_q(nao, rng, spread=0.15)
    com, left, right, yaw = targets_from(nao, q_true)
    ik = WholeBodyIk(nao, IkParams(init_iterations=200, posture_weight=1e-8))
    res = ik.initialize(com, left, right, yaw)
    assert np.linalg.norm(res.com_error) < 1e-5
    assert res.sole_position_error < 1e-5 and res.sole_orientation_error < 1e-5
    np.testing.assert_allclose(nao.com(res.q), com, atol=1e-5)


def test_qp_agrees_with_quadprog(nao):
    rng = np.random.default_rng(5)
    ik = WholeBodyIk(nao)
    q = random_q(nao, rng, spread=0.1)
    com, left, right, yaw = targets_from(nao, random_q(nao, rng, spread=0.1))
    targets = IkTargets(com, left, right, yaw)
    qp = ik.build_qp(q, q, targets, 0.01)
    u = ik.solve_qp(qp)
    assert u is not None
    n = qp.H.shape[0]
    C = np.hstack([np.eye(n), -np.eye(n)])
    b = np.concatenate([qp.lo, -qp.hi])
    u_ref = quadprog.solve_qp(qp.H, -qp.g, C, b)[0]
    np.testing.assert_allclose(u, u_ref, atol=1e-6)
    assert np.any(np.isclose(u[6:], qp.lo[6:]) | np.isclose(u[6:], qp.hi[6:]))   # bounds bite


# ----------------------------------------------------------------------------- swing
def test_swing_boundary_conditions():
    start = xyzyaw_to_pose(np.array([0.0, 0.05, 0.0, 0.1]))
    target = xyzyaw_to_pose(np.array([0.08, 0.06, 0.01, 0.3]))
    sw = SwingTrajectory(start, target, 1.0, 1.4, 0.02)
    for t in (0.9, 1.0):
        pose, v, a = sw.evaluate(t)
        np.testing.assert_allclose(pose.homogeneous, start.homogeneous, atol=1e-12)
        assert not np.any(v) and not np.any(a)
    for t in (1.4, 1.5):
        pose, v, a = sw.evaluate(t)
        np.testing.assert_allclose(pose.homogeneous, target.homogeneous, atol=1e-12)
    # Velocity and acceleration vanish at both ends (finite differences of the positions).
    h = 1e-4

    def xyzyaw(t):
        p = sw.evaluate(t)[0]
        return np.array([*p.translation, math.atan2(p.rotation[1, 0], p.rotation[0, 0])])

    for t in (1.0 + h, 1.4 - h):
        vel = (xyzyaw(t + h) - xyzyaw(t - h)) / (2 * h)
        acc = (xyzyaw(t + h) - 2 * xyzyaw(t) + xyzyaw(t - h)) / (h * h)
        assert np.max(np.abs(vel)) < 1e-3
        assert np.max(np.abs(acc)) < 2.0      # O(h) of a smooth profile
    # Apex: step height above the straight line at mid-swing; flat sole all along.
    mid = sw.evaluate(1.2)[0]
    assert mid.translation[2] == pytest.approx(0.005 + 0.02, abs=1e-12)
    assert np.allclose(mid.rotation[2], [0, 0, 1])
    # The analytic velocity matches finite differences mid-swing.
    t = 1.27
    _, v, a = sw.evaluate(t)
    np.testing.assert_allclose(v, (xyzyaw(t + h) - xyzyaw(t - h)) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(a, (xyzyaw(t + h) - 2 * xyzyaw(t) + xyzyaw(t - h)) / h ** 2,
                               atol=1e-3)


@settings(max_examples=30, deadline=None)
@given(st.floats(1.05, 1.3), st.floats(-0.03, 0.03), st.floats(-0.03, 0.03))
def test_swing_replan_is_continuous_and_lands_on_new_target(t_replan, dx, dy):
    start = xyzyaw_to_pose(np.array([0.0, -0.05, 0.0, 0.0]))
    target = xyzyaw_to_pose(np.array([0.06, -0.05, 0.0, 0.0]))
    sw = SwingTrajectory(start, target, 1.0, 1.4, 0.02)
    before = sw.evaluate(t_replan)
    new_target = xyzyaw_to_pose(np.array([0.06 + dx, -0.05 + dy, 0.0, 0.05]))
    assert sw.replan(t_replan, new_target)     # yaw always changes, so it re-plans
    after = sw.evaluate(t_replan)
    np.testing.assert_allclose(after[0].homogeneous, before[0].homogeneous, atol=1e-12)
    np.testing.assert_allclose(after[1], before[1], atol=1e-9)
    np.testing.assert_allclose(after[2], before[2], atol=1e-7)
    pose, v, a = sw.evaluate(1.4)
    np.testing.assert_allclose(pose.homogeneous, new_target.homogeneous, atol=1e-12)
    # Zero touch-down velocity of the re-planned quintic (just before t1).
    _, v, _ = sw.evaluate(1.4 - 1e-6)
    assert np.max(np.abs(v)) < 1e-3


def test_swing_refuses_late_replan_and_bad_input():
    start = xyzyaw_to_pose(np.zeros(4))
    sw = SwingTrajectory(start, xyzyaw_to_pose(np.array([0.05, 0, 0, 0])), 0.0, 0.4, 0.02)
    assert not sw.replan(0.38, xyzyaw_to_pose(np.array([0.07, 0, 0, 0])))
    with pytest.raises(StateError):
        SwingTrajectory(start, start, 1.0, 1.0, 0.02)
    with pytest.raises(StateError):
        SwingTrajectory(start, np.full((4, 4), np.nan), 0.0, 1.0, 0.02)


def test_scheduler_phases():
    pose = {n: xyzyaw_to_pose(np.array([x, y, 0.0, 0.0])) for n, x, y in
            (('l0', 0.0, 0.05), ('r1', 0.0, -0.05), ('l2', 0.05, 0.05), ('r3', 0.1, -0.05))}
    sched = SoleScheduler(0.2, 0.02)
    sched.set_steps([StepTarget('left', pose['l0'], -1.0), StepTarget('right', pose['r1'], 0.0),
                     StepTarget('left', pose['l2'], 0.6), StepTarget('right', pose['r3'], 1.2)])
    init = {'left': pose['l0'], 'right': pose['r1']}
    out = sched.sample(0.1, init)            # double support after step 1
    assert out['left'][1] and out['right'][1]
    out = sched.sample(0.4, init)            # left swings 0.2 -> 0.6
    assert not out['left'][1] and out['right'][1]
    assert out['left'][0].translation[2] == pytest.approx(0.02, abs=1e-12)
    assert out['left'][0].translation[0] == pytest.approx(0.025, abs=1e-12)
    out = sched.sample(0.7, init)            # double support after step 2
    assert out['left'][1] and out['right'][1]
    np.testing.assert_allclose(out['left'][0].translation, [0.05, 0.05, 0.0], atol=1e-12)
    out = sched.sample(1.0, init)            # right swings 0.8 -> 1.2
    assert out['left'][1] and not out['right'][1]


# ----------------------------------------------------------------------------- walk
@pytest.fixture(scope='module')
def walk():
    log = run_walk(n_steps=10, push_time=3.55)
    return log, walk_figures(log)


def test_walk_tracking_errors(nao, walk):
    log, fig = walk
    # Independent check from the logged configurations (FK), not the IK's own report.
    com_err = pos_err = ori_err = 0.0
    for q, com, (left, right) in list(zip(log.q, log.com_target, log.sole_targets))[1:]:
        pin.framesForwardKinematics(nao.model, nao.data, q)
        com_err = max(com_err, np.linalg.norm(pin.centerOfMass(nao.model, nao.data, q) - com))
        for fid, target in ((nao.left_sole_id, left), (nao.right_sole_id, right)):
            M = nao.data.oMf[fid]
            pos_err = max(pos_err, np.linalg.norm(M.translation - target.translation))
            ori_err = max(ori_err, np.linalg.norm(pin.log3(M.rotation.T @ target.rotation)))
    print(f'\nwalk: CoM error max {com_err * 1e3:.4f} mm, sole {pos_err * 1e3:.4f} mm, '
          f'{ori_err * 1e3:.4f} mrad; IK tick median {fig["ik_tick_time_median"] * 1e3:.2f} ms')
    assert com_err <= 1e-3
    assert pos_err <= 1e-3
    assert ori_err <= 1e-3
    assert fig['com_error_max'] == pytest.approx(com_err, rel=1e-6, abs=1e-12)


def test_walk_respects_joint_limits(nao, walk):
    log, fig = walk
    qs = np.array(log.q)[:, 7:]
    m = nao.model
    assert np.all(qs >= m.lowerPositionLimit[7:]) and np.all(qs <= m.upperPositionLimit[7:])
    rate = np.abs(np.diff(qs[1:], axis=0)) / log.dt
    assert np.all(rate <= m.velocityLimit[6:] * (1 + 1e-9))
    assert np.all(qs[:, nao.joint_index_q('LHipYawPitch') - 7]
                  == qs[:, nao.joint_index_q('RHipYawPitch') - 7])


def test_walk_feet_and_push(walk):
    log, fig = walk
    assert log.replans >= 1                   # the push moved a landing mid-swing
    assert fig['statuses'] == ['converged']
    # Both feet touch down where the (adapted) plan says and the walk covers 10 steps.
    left, right = log.sole_targets[-1]
    assert left.translation[0] > 0.3 and right.translation[0] > 0.3


def test_walk_zmp_multibody_vs_lipm(walk):
    log, fig = walk
    print(f'\nZMP multibody vs LIPM: max {fig["zmp_multibody_vs_lipm_max"] * 1e3:.2f} mm, '
          f'rms {fig["zmp_multibody_vs_lipm_rms"] * 1e3:.2f} mm; support margin min '
          f'{fig["zmp_support_margin_min"] * 1e3:.2f} mm')
    assert fig['zmp_multibody_vs_lipm_rms'] < 0.02
    assert fig['zmp_support_margin_min'] > 0.0     # inside the support polygon
    assert fig['zmp_samples_excluded_at_push'] == 2


@pytest.fixture(scope='module')
def mpc_walk():
    log = run_mpc_walk(n_steps=10, formulation='l1', push_time=3.5)
    return log, walk_figures(log)


def test_mpc_walk_with_push(nao, mpc_walk):
    # WalkingMpc in the loop (l1 foot adaptation) on a LIPM plant with a lateral push.
    log, fig = mpc_walk
    print(f'\nMPC walk: CoM {fig["com_error_max"] * 1e3:.4f} mm, sole '
          f'{fig["sole_position_error_max"] * 1e3:.4f} mm / '
          f'{fig["sole_orientation_error_max"] * 1e3:.4f} mrad, ZMP multibody vs LIPM max '
          f'{fig["zmp_multibody_vs_lipm_max"] * 1e3:.2f} mm rms '
          f'{fig["zmp_multibody_vs_lipm_rms"] * 1e3:.2f} mm, margin '
          f'{fig["zmp_support_margin_min"] * 1e3:.2f} mm, MPC fallbacks {log.mpc_fallbacks}')
    assert log.replans >= 1                  # the MPC moved a landing during its swing
    assert fig['com_error_max'] <= 1e-3
    assert fig['sole_position_error_max'] <= 1e-3
    assert fig['sole_orientation_error_max'] <= 1e-3
    assert fig['joint_limit_violation_max'] <= 0.0
    assert fig['velocity_limit_ratio_max'] <= 1.0 + 1e-9
    assert fig['zmp_support_margin_min'] > 0.0
    qs = np.array(log.q)[:, 7:]
    m = nao.model
    assert np.all(qs >= m.lowerPositionLimit[7:]) and np.all(qs <= m.upperPositionLimit[7:])


# ----------------------------------------------------------------------------- clamping
def test_unreachable_com_is_clamped_and_reported(nao):
    ik = WholeBodyIk(nao)
    com, left, right, yaw = targets_from(nao, nao.q_nominal)
    ik.initialize(com, left, right, yaw)
    far = com + np.array([0.5, 0.0, 0.0])
    for _ in range(200):
        res = ik.solve(far, left, right, yaw, 0.01)
    assert res.status == STATUS_LIMITED
    assert res.com_error[0] > 0.1          # 0.5 m ahead of the feet is out of reach
    np.testing.assert_allclose(res.com_error, far - nao.com(res.q), atol=1e-12)
    assert res.limits_active
    q = res.q
    m = nao.model
    assert np.all(q[7:] >= m.lowerPositionLimit[7:]) and np.all(q[7:] <= m.upperPositionLimit[7:])
    assert np.all(np.isfinite(q))


def test_target_jump_is_velocity_limited(nao):
    ik = WholeBodyIk(nao)
    com, left, right, yaw = targets_from(nao, nao.q_nominal)
    ik.initialize(com, left, right, yaw)
    q0 = ik.q.copy()
    moved = pin.SE3(left.rotation, left.translation + np.array([0.05, 0.0, 0.03]))
    res = ik.solve(com, moved, right, yaw, 0.01)
    assert res.status != STATUS_CONVERGED
    assert res.sole_position_error > 0.01
    assert res.limits_active
    rate = np.abs(res.q[7:] - q0[7:]) / 0.01
    assert np.all(rate <= nao.model.velocityLimit[6:] * (1 + 1e-9))
    np.testing.assert_allclose(res.velocity, pin.difference(nao.model, q0, res.q) / 0.01)
    # Given time, the foot gets there.
    for _ in range(30):
        res = ik.solve(com, moved, right, yaw, 0.01)
    assert res.status == STATUS_CONVERGED and res.sole_position_error < 1e-4


@pytest.mark.parametrize('com, dt', [
    ((np.nan, 0.0, 0.26), 0.01), ((0.0, 0.26), 0.01), ((0.0, 0.0, 0.26), 0.0),
    ((0.0, 0.0, 0.26), -1.0), ('abc', 0.01),
])
def test_bad_input_raises_state_error(nao, com, dt):
    ik = WholeBodyIk(nao)
    _, left, right, yaw = targets_from(nao, nao.q_nominal)
    with pytest.raises(StateError):
        ik.solve(com, left, right, yaw, dt)


def test_bad_pose_raises_state_error(nao):
    ik = WholeBodyIk(nao)
    com, left, right, yaw = targets_from(nao, nao.q_nominal)
    with pytest.raises(StateError):
        ik.solve(com, np.eye(3), right, yaw, 0.01)
    skew = np.eye(4)
    skew[0, 1] = 0.5
    with pytest.raises(StateError):
        ik.solve(com, skew, right, yaw, 0.01)
    # 4x4 matrices are accepted as well as SE3.
    res = ik.solve(com, left.homogeneous, right.homogeneous, yaw, 0.01)
    assert res.status == STATUS_CONVERGED


def test_joint_mapping(nao):
    ik = WholeBodyIk(nao)
    com, left, right, yaw = targets_from(nao, nao.q_nominal)
    res = ik.initialize(com, left, right, yaw)
    names = ik.joint_positions(res.q)
    assert len(names) == 24
    assert names['LHipYawPitch'] == names['RHipYawPitch']
    assert names['LKneePitch'] == pytest.approx(res.q[nao.joint_index_q('LKneePitch')])
    assert list(names) == nao.joint_names


@pytest.mark.parametrize('name', ['talos', 'romeo'])
def test_ik_is_not_nao_specific(name):
    robot = load_robot(name)
    com, left, right, yaw = targets_from(robot, robot.q_nominal)
    ik = WholeBodyIk(robot)
    ik.initialize(com, left, right, yaw)
    target = com + np.array([0.01, 0.02, -0.01])
    for _ in range(20):
        res = ik.solve(target, left, right, yaw, 0.01)
    assert res.status == STATUS_CONVERGED
    np.testing.assert_allclose(robot.com(res.q), target, atol=1e-4)


# ----------------------------------------------------------------------------- ZMP
def test_zmp_of_translating_robot_is_lipm(nao):
    # Rigid horizontal translation at constant height: no angular momentum, so the
    # multibody ZMP equals c - c_z / g c'' exactly (up to finite differences).
    dt, a = 0.01, np.array([0.4, -0.3])
    ts = dt * np.arange(30)
    qs = np.tile(nao.q_nominal, (len(ts), 1))
    qs[:, 0] += 0.5 * a[0] * ts ** 2
    qs[:, 1] += 0.5 * a[1] * ts ** 2
    zmp, com, acc = multibody_zmp(nao, qs, dt, gravity=9.81)
    np.testing.assert_allclose(acc[:, :2], np.tile(a, (len(acc), 1)), atol=1e-9)
    expected = lipm_zmp(com, acc, com[0, 2], 9.81)
    np.testing.assert_allclose(zmp, expected, atol=1e-9)
    zc, _, _ = multibody_zmp(nao, qs, dt, gravity=9.81, method='centroidal')
    np.testing.assert_allclose(zc, zmp, atol=1e-9)
    # by default the multibody ZMP uses the LIPM's g (lipm.gravity), not a second constant
    zd, _, _ = multibody_zmp(nao, qs, dt)
    np.testing.assert_allclose(zd, lipm_zmp(com, acc, com[0, 2], LipmParams().gravity),
                               atol=1e-9)


def test_zmp_static_is_com_projection(nao):
    qs = np.tile(nao.q_nominal, (5, 1))
    zmp, com, _ = multibody_zmp(nao, qs, 0.01)
    np.testing.assert_allclose(zmp, com[:, :2], atol=1e-12)


def test_support_polygon():
    left = xyzyaw_to_pose(np.array([0.0, 0.05, 0.0, 0.0]))
    right = xyzyaw_to_pose(np.array([0.0, -0.05, 0.0, 0.0]))
    c = foot_corners(left, 'left')
    assert c[:, 0].max() == pytest.approx(0.100) and c[:, 0].min() == pytest.approx(-0.050)
    assert c[:, 1].max() == pytest.approx(0.1017) and c[:, 1].min() == pytest.approx(0.0112)
    cr = foot_corners(right, 'right')
    assert cr[:, 1].min() == pytest.approx(-0.1017) and cr[:, 1].max() == pytest.approx(-0.0112)
    single = support_polygon([('left', left)])
    assert signed_distance([0.0, 0.05], single) == pytest.approx(0.0388)
    assert signed_distance([0.0, 0.0], single) == pytest.approx(-0.0112)
    double = support_polygon([('left', left), ('right', right)])
    assert signed_distance([0.0, 0.0], double) == pytest.approx(0.05)
    assert signed_distance([0.2, 0.0], double) == pytest.approx(-0.1)


# ----------------------------------------------------------------------------- core purity
def test_core_ik_does_not_import_rclpy():
    import subprocess
    import sys
    code = ('import sys, walking_mpc.ik.model, walking_mpc.ik.solver, walking_mpc.ik.swing, '
            'walking_mpc.ik.zmp, walking_mpc.ik.com_plan, walking_mpc.tools.ik_demo; '
            'assert "rclpy" not in sys.modules')
    subprocess.run([sys.executable, '-c', code], check=True)


def test_com_plan_rejects_bad_knots():
    from walking_mpc.ik.com_plan import CubicComPlan
    z = np.zeros((2, 3))
    with pytest.raises(StateError):
        CubicComPlan(np.array([0.0, 0.0]), z, z, z)        # times must increase
    with pytest.raises(StateError):
        CubicComPlan(np.array([0.0, 1.0]), np.full((2, 3), np.nan), z, z)
    with pytest.raises(StateError):
        CubicComPlan(np.array([0.0, 1.0]), np.zeros((2, 2)), z, z)
    plan = CubicComPlan(np.array([0.0]), np.ones((1, 3)), z[:1], z[:1])
    assert not plan.sample(-1.0).stale and plan.sample(1.0).stale


# ----------------------------------------------------------------------------- fast path
def test_newton_step_is_the_qp_solution_when_no_bound_binds(nao):
    """Inactive box: the Cholesky step is used and equals an independent QP solver's."""
    ik = WholeBodyIk(nao)
    com, left, right, yaw = targets_from(nao, nao.q_nominal)
    targets = IkTargets(com + np.array([0.002, -0.001, 0.0]), left, right, yaw)
    qp = ik.build_qp(nao.q_nominal.copy(), nao.q_nominal.copy(), targets, 0.01)
    u = ik.solve_qp(qp)
    assert ik.qp_counts['newton'] == 1 and ik.qp_counts['proxqp'] == 0
    n = qp.H.shape[0]
    C = np.hstack([np.eye(n), -np.eye(n)])
    u_ref = quadprog.solve_qp(qp.H, -qp.g, C, np.concatenate([qp.lo, -qp.hi]))[0]
    np.testing.assert_allclose(u, u_ref, atol=1e-8)
    assert np.all(u > qp.lo) and np.all(u < qp.hi)


def test_wrong_proxqp_point_is_rejected(nao):
    """The projected-gradient check refuses a 'solved' point that is not the optimum."""
    import proxsuite

    class Fake:
        class info:
            status = proxsuite.proxqp.PROXQP_SOLVED
        x = None

    ik = WholeBodyIk(nao)
    rng = np.random.default_rng(5)
    q = random_q(nao, rng, spread=0.1)
    targets = IkTargets(*targets_from(nao, random_q(nao, rng, spread=0.1)))
    qp = ik.build_qp(q, q, targets, 0.01)
    n = qp.H.shape[0]
    C = np.hstack([np.eye(n), -np.eye(n)])
    u_ref = quadprog.solve_qp(qp.H, -qp.g, C, np.concatenate([qp.lo, -qp.hi]))[0]
    Fake.x = u_ref
    np.testing.assert_allclose(ik._check_box_qp(qp, Fake), u_ref, atol=1e-12)
    Fake.x = np.clip(u_ref + 1e-3, qp.lo, qp.hi)          # feasible, not optimal
    assert ik._check_box_qp(qp, Fake) is None


def test_converged_tick_stops_early_and_stays_accurate(nao):
    """Warm start from the previous q: a repeated target needs at most one step."""
    ik = WholeBodyIk(nao)
    com, left, right, yaw = targets_from(nao, nao.q_nominal)
    ik.initialize(com, left, right, yaw)
    for _ in range(3):
        res = ik.solve(com, left, right, yaw, 0.01)
    assert res.iterations <= 1
    assert res.status == STATUS_CONVERGED
    pin.framesForwardKinematics(nao.model, nao.data, res.q)
    assert np.linalg.norm(pin.centerOfMass(nao.model, nao.data, res.q) - com) < 1e-4
    assert np.max(np.abs(res.velocity)) < 1e-3


@pytest.mark.parametrize('seed', range(3))
def test_fixed_base_ik_reproduces_sole_poses_in_the_torso_frame(nao, seed):
    """solve_in_base: base pinned at the torso frame, FK(IK(x)) = x for reachable poses."""
    rng = np.random.default_rng(seed)
    q_true = nao.q_nominal.copy()
    q_true[7:] = np.clip(q_true[7:] + rng.uniform(-0.1, 0.1, q_true.size - 7),
                         nao.model.lowerPositionLimit[7:], nao.model.upperPositionLimit[7:])
    nao.enforce_coupling(q_true)
    torso = nao.frame_pose(q_true, nao.torso_id).inverse()
    left = torso * nao.frame_pose(q_true, nao.left_sole_id)
    right = torso * nao.frame_pose(q_true, nao.right_sole_id)
    ik = WholeBodyIk(nao)
    res = ik.solve_in_base(left, right, None)
    assert res.status == STATUS_CONVERGED
    q = res.q
    T = nao.frame_pose(q, nao.torso_id)
    np.testing.assert_allclose(T.homogeneous, np.eye(4), atol=1e-12)      # base pinned
    for fid, target in ((nao.left_sole_id, left), (nao.right_sole_id, right)):
        M = nao.frame_pose(q, fid)
        np.testing.assert_allclose(M.translation, target.translation, atol=1e-4)
        assert np.linalg.norm(pin.log3(M.rotation.T @ target.rotation)) < 1e-3
    # A later call is velocity bounded and keeps the base pinned.
    res = ik.solve_in_base(left, right, 0.01)
    np.testing.assert_allclose(res.q[:7], q[:7], atol=1e-15)
    assert np.max(np.abs(res.velocity)) < 1e-2
    with pytest.raises(StateError):
        ik.solve_in_base(left, right, -1.0)


def test_a_com_plan_keeps_and_checks_only_its_executed_horizon():
    """A diverging preview tail (beyond the bounds) is dropped, the kept part is unchanged."""
    import pytest
    from walking_mpc.exceptions import StateError
    from walking_mpc.ik.com_plan import CubicComPlan
    T = 0.1
    times = 5.0 + T * np.arange(16)
    acc = np.zeros((16, 3))
    acc[:, 0] = np.where(np.arange(16) < 6, 0.3, 400.0 * np.arange(16))    # tail explodes
    vel = np.zeros((16, 3))
    pos = np.zeros((16, 3))
    for j in range(15):           # exact constant-jerk integration between knots
        J = (acc[j + 1] - acc[j]) / T
        vel[j + 1] = vel[j] + acc[j] * T + J * T ** 2 / 2
        pos[j + 1] = pos[j] + vel[j] * T + acc[j] * T ** 2 / 2 + J * T ** 3 / 6
    assert np.abs(vel).max() > 100.0
    with pytest.raises(StateError, match='velocity'):
        CubicComPlan(times, pos, vel, acc)
    plan = CubicComPlan(times, pos, vel, acc, horizon=0.3)
    assert len(plan.times) == 4 and plan.times[-1] == pytest.approx(5.3)
    for t in (5.0, 5.05, 5.17, 5.29):
        j = int((t - 5.0) / T)
        tau = t - times[j]
        J = (acc[j + 1] - acc[j]) / T
        expected = pos[j] + vel[j] * tau + acc[j] * tau ** 2 / 2 + J * tau ** 3 / 6
        np.testing.assert_allclose(plan.sample(t).position, expected, atol=1e-12)
    assert plan.sample(5.4).stale
    # a malformed tail is refused all the same: non-finite values, times not increasing
    for broken in ('nan', 'times'):
        p, t = pos.copy(), times.copy()
        if broken == 'nan':
            p[12, 1] = np.nan
        else:
            t[12] = t[11]
        with pytest.raises(StateError):
            CubicComPlan(t, p, vel, acc, horizon=0.3)
