# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
NAO H25 V5 model: mass, classic link lengths by forward kinematics, frames, limits, CoM.

Expected figures are the published Aldebaran constants (link lengths, total mass) and the CoM
heights of an independent numpy forward kinematics, written here as numbers.
"""
import math
import os
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from walking_mpc.exceptions import ConfigError, FrameNotFound
from walking_mpc.ik.model import find_robot_file, load_robot, RobotModel, ROBOTS

HERE = os.path.dirname(os.path.abspath(__file__))
ROBOTS_DIR = os.path.join(os.path.dirname(HERE), 'walking_mpc', 'robots')


@pytest.fixture(scope='module')
def nao():
    return load_robot('nao')


def zero_q(robot):
    return pin.neutral(robot.model)


def joint_origin(robot, q, name):
    jid = robot.model.getJointId(name)
    pin.forwardKinematics(robot.model, robot.data, q)
    return robot.data.oMi[jid].translation.copy()


def set_joints(robot, q, values):
    for name, value in values.items():
        q[robot.joint_index_q(name)] = value
    return q


def test_total_mass_v5(nao):
    assert nao.mass == pytest.approx(5.30535, abs=1e-6)


def test_degrees_of_freedom(nao):
    # 24 revolute joints (hands are fixed frames), free flyer; the hip yaw-pitch pair is 1 DoF.
    assert nao.model.nq == 7 + 24
    assert nao.model.nv == 6 + 24
    assert nao.nr == 6 + 23
    assert 'RHipYawPitch' in nao.joint_names and 'LHipYawPitch' in nao.joint_names


@pytest.mark.parametrize('a, b, expected', [
    # (joint or frame, joint or frame, expected offset b - a in the torso frame [m])
    ('root_joint', 'LHipYawPitch', (0.0, 0.050, -0.085)),       # HipOffsetY, HipOffsetZ
    ('root_joint', 'RHipYawPitch', (0.0, -0.050, -0.085)),
    ('LHipPitch', 'LKneePitch', (0.0, 0.0, -0.100)),             # ThighLength
    ('LKneePitch', 'LAnklePitch', (0.0, 0.0, -0.1029)),          # TibiaLength
    ('RKneePitch', 'RAnklePitch', (0.0, 0.0, -0.1029)),
    ('LAnkleRoll', 'l_sole', (0.0, 0.0, -0.04519)),              # FootHeight
    ('RAnkleRoll', 'r_sole', (0.0, 0.0, -0.04519)),
    ('root_joint', 'LShoulderPitch', (0.0, 0.098, 0.100)),       # ShoulderOffsetY, Z
    ('root_joint', 'HeadYaw', (0.0, 0.0, 0.1265)),               # NeckOffsetZ
    ('LShoulderRoll', 'LElbowYaw', (0.105, 0.015, 0.0)),         # UpperArmLength, ElbowOffsetY
    ('RShoulderRoll', 'RElbowYaw', (0.105, -0.015, 0.0)),
    ('LElbowRoll', 'LWristYaw', (0.05595, 0.0, 0.0)),            # LowerArmLength
    ('LWristYaw', 'l_gripper', (0.05775, 0.0, -0.01231)),        # HandOffsetX, HandOffsetZ
    ('RWristYaw', 'r_gripper', (0.05775, 0.0, -0.01231)),
])
def test_link_lengths_by_fk(nao, a, b, expected):
    q = zero_q(nao)
    pin.framesForwardKinematics(nao.model, nao.data, q)

    def pos(name):
        if nao.model.existJointName(name):
            return nao.data.oMi[nao.model.getJointId(name)].translation
        return nao.data.oMf[nao.frame_id(name)].translation

    np.testing.assert_allclose(pos(b) - pos(a), expected, atol=1e-9)


def test_leg_length_torso_to_sole(nao):
    q = zero_q(nao)
    for frame in ('l_sole', 'r_sole'):
        assert nao.frame_pose(q, frame).translation[2] == pytest.approx(-0.33309, abs=1e-9)


def test_sole_frames_parallel_to_torso_at_zero(nao):
    q = zero_q(nao)
    for frame in ('l_sole', 'r_sole', 'l_gripper'):
        np.testing.assert_allclose(nao.frame_pose(q, frame).rotation, np.eye(3), atol=1e-12)


def test_hip_yaw_pitch_axes_are_mirrored(nao):
    q = zero_q(nao)
    pin.forwardKinematics(nao.model, nao.data, q)
    s = math.sqrt(0.5)
    for name, axis in (('LHipYawPitch', (0.0, s, -s)), ('RHipYawPitch', (0.0, s, s))):
        jid = nao.model.getJointId(name)
        # Angular velocity of a unit joint rate, world axes.
        J = pin.computeJointJacobian(nao.model, nao.data, q, jid)
        world = nao.data.oMi[jid].rotation @ J[3:, nao.joint_index_v(name)]
        np.testing.assert_allclose(world, axis, atol=1e-12)


def test_hip_coupling_is_one_dof(nao):
    q = zero_q(nao)
    q[nao.joint_index_q('LHipYawPitch')] = -0.3
    q[nao.joint_index_q('RHipYawPitch')] = 0.7
    nao.enforce_coupling(q)
    assert q[nao.joint_index_q('RHipYawPitch')] == -0.3
    u = np.zeros(nao.nr)
    u[6 + nao.joint_names.index('LHipYawPitch')] = 1.0
    v = nao.S @ u
    assert v[nao.joint_index_v('LHipYawPitch')] == 1.0
    assert v[nao.joint_index_v('RHipYawPitch')] == 1.0
    assert np.count_nonzero(v) == 2


@pytest.mark.parametrize('name, lower, upper, velocity, effort', [
    ('LHipYawPitch', -1.14529, 0.740718, 4.16174, 3.348),
    ('LHipRoll', -0.379435, 0.79046, 4.16174, 3.348),
    ('RHipRoll', -0.79046, 0.379435, 4.16174, 3.348),
    ('LHipPitch', -1.53589, 0.48398, 6.40239, 3.023),
    ('LKneePitch', -0.0923279, 2.11255, 6.40239, 3.023),
    ('RAnklePitch', -1.1863, 0.932006, 6.40239, 3.0226),
    ('LAnkleRoll', -0.397761, 0.768992, 4.16174, 3.348),
    ('HeadPitch', -0.671952, 0.514872, 7.19407, 1.532),
    ('LElbowRoll', -1.54462, -0.0349066, 7.19407, 1.532),
    ('RElbowRoll', 0.0349066, 1.54462, 7.19407, 1.532),
    ('LWristYaw', -1.82387, 1.82387, 24.6229, 0.4075),
])
def test_joint_limits(nao, name, lower, upper, velocity, effort):
    iq, iv = nao.joint_index_q(name), nao.joint_index_v(name)
    m = nao.model
    assert m.lowerPositionLimit[iq] == pytest.approx(lower, abs=1e-9)
    assert m.upperPositionLimit[iq] == pytest.approx(upper, abs=1e-9)
    assert m.velocityLimit[iv] == pytest.approx(velocity, abs=1e-9)
    assert m.effortLimit[iv] == pytest.approx(effort, abs=1e-9)


def com_above_sole(robot, q):
    pin.framesForwardKinematics(robot.model, robot.data, q)
    c = pin.centerOfMass(robot.model, robot.data, q)
    return c - robot.data.oMf[robot.left_sole_id].translation


HALF_SIT = {'LHipPitch': -0.4, 'RHipPitch': -0.4, 'LKneePitch': 0.8, 'RKneePitch': 0.8,
            'LAnklePitch': -0.4, 'RAnklePitch': -0.4}


@pytest.mark.parametrize('posture, height, ahead', [
    ({}, 0.29754, 0.02118),
    (HALF_SIT, 0.28521, 0.02743),
    (dict(HALF_SIT, LShoulderPitch=math.pi / 2, RShoulderPitch=math.pi / 2), 0.26401, 0.00711),
])
def test_standing_com(nao, posture, height, ahead):
    q = set_joints(nao, zero_q(nao), posture)
    d = com_above_sole(nao, q)
    assert d[2] == pytest.approx(height, abs=5e-5)
    assert d[0] == pytest.approx(ahead, abs=5e-5)
    assert d[1] + 0.05 == pytest.approx(0.0, abs=1e-9)   # centred between the feet


def test_left_right_mirror_symmetry(nao):
    rng = np.random.default_rng(3)
    q = zero_q(nao)
    # Mirror: pitch joints equal, roll/yaw joints opposite (HipYawPitch is equal, mirrored axis).
    for name in nao.joint_names:
        if name[0] != 'L':
            continue
        other = 'R' + name[1:]
        value = rng.uniform(nao.model.lowerPositionLimit[nao.joint_index_q(name)],
                            nao.model.upperPositionLimit[nao.joint_index_q(name)])
        q[nao.joint_index_q(name)] = value
        same = 'Pitch' in name and 'Yaw' not in name or name == 'LHipYawPitch'
        q[nao.joint_index_q(other)] = value if same else -value
    pin.framesForwardKinematics(nao.model, nao.data, q)
    mirror = np.diag([1.0, -1.0, 1.0])
    for left, right in (('l_sole', 'r_sole'), ('l_gripper', 'r_gripper')):
        pl = nao.data.oMf[nao.frame_id(left)]
        pr = nao.data.oMf[nao.frame_id(right)]
        np.testing.assert_allclose(mirror @ pl.translation, pr.translation, atol=1e-9)
        np.testing.assert_allclose(mirror @ pl.rotation @ mirror, pr.rotation, atol=1e-9)
    c = pin.centerOfMass(nao.model, nao.data, q)
    assert abs(c[1]) < 2e-3       # masses and CoMs are exact mirrors; inertias only nearly


def test_masses_mirror(nao):
    m = nao.model
    for j in range(2, m.njoints):
        name = m.names[j]
        if name.startswith('L'):
            other = m.getJointId('R' + name[1:])
            assert m.inertias[j].mass == m.inertias[other].mass
            lever = m.inertias[j].lever
            np.testing.assert_allclose(m.inertias[other].lever, lever * [1, -1, 1], atol=1e-12)


def test_frame_lookup_checked(nao):
    assert nao.frame_id('l_sole') == nao.left_sole_id
    with pytest.raises(FrameNotFound):
        nao.frame_id('no_such_frame')
    with pytest.raises(FrameNotFound):
        nao.joint_index_q('NoSuchJoint')


def test_unknown_robot_refused():
    with pytest.raises(ConfigError):
        load_robot('asimo')


def test_root_must_be_free_flyer():
    model = pin.buildModelFromUrdf(find_robot_file('nao.urdf'))
    with pytest.raises(ConfigError):
        RobotModel(model, ROBOTS['nao'])


def test_nominal_posture_inside_limits(nao):
    q = nao.q_nominal
    m = nao.model
    assert np.all(q[7:] >= m.lowerPositionLimit[7:]) and np.all(q[7:] <= m.upperPositionLimit[7:])
    # Placed on the ground: lower sole at z = 0.
    assert min(nao.frame_pose(q, 'l_sole').translation[2],
               nao.frame_pose(q, 'r_sole').translation[2]) == pytest.approx(0.0, abs=1e-12)


def test_generator_reproduces_committed_urdf(tmp_path):
    out = tmp_path / 'nao.urdf'
    subprocess.run([sys.executable, os.path.join(ROBOTS_DIR, 'generate_nao_urdf.py'), str(out)],
                   check=True)
    with open(os.path.join(ROBOTS_DIR, 'nao.urdf'), encoding='utf-8') as fh:
        assert out.read_text(encoding='utf-8') == fh.read()


def test_urdf_has_no_meshes_and_mimic():
    with open(os.path.join(ROBOTS_DIR, 'nao.urdf'), encoding='utf-8') as fh:
        text = fh.read()
    assert '<mesh' not in text
    assert '<mimic joint="LHipYawPitch"' in text


@pytest.mark.parametrize('name, left, right, nv', [
    ('talos', 'left_sole_link', 'right_sole_link', 38),
    ('romeo', 'l_sole', 'r_sole', 37),
])
def test_other_humanoids(name, left, right, nv):
    robot = load_robot(name)
    assert robot.model.nv == nv
    assert robot.spec.left_sole == left and robot.spec.right_sole == right
    pl = robot.frame_pose(robot.q_nominal, left).translation
    pr = robot.frame_pose(robot.q_nominal, right).translation
    assert pl[1] > 0.0 > pr[1]          # left sole on the left
    c = robot.com(robot.q_nominal)
    assert c[2] > 0.3                    # CoM above the feet in the half-sitting posture
