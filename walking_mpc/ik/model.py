# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Robot models for the whole-body IK: loading, checked frame lookup, coupled joints.

A :class:`RobotModel` wraps a Pinocchio model with a free-flyer root (the torso for NAO), the
names of its sole and torso frames, a nominal walking posture and the joint couplings.

Coupled joints. NAO's LHipYawPitch and RHipYawPitch are driven by one motor (q_R = q_L). The
Pinocchio model keeps both as ordinary revolute joints (nv = 6 + 24 for NAO); the IK works in a
reduced tangent space of dimension ``nr`` (6 + 23) through the constant coupling matrix S
(nv x nr): v = S u, so every Jacobian J of the full model becomes J S and the coupling holds
by construction. :meth:`RobotModel.enforce_coupling` restores q_R = q_L exactly after an
integration step.

Frames: the world frame is z up with the ground at z = 0; the sole frames have z along the
sole normal and their origin under the ankle (NAO: FootHeight 45.19 mm below the ankle roll
axis).
"""
from __future__ import annotations

import os
import site
import sys
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..exceptions import ConfigError, FrameNotFound
from ..params import find_share_file

EXAMPLE_ROBOT_DATA_SUBDIR = os.path.join('cmeel.prefix', 'share', 'example-robot-data', 'robots')

# NAO walking posture: half-sitting legs, arms down and slightly out (inside all limits).
NAO_NOMINAL = {
    'HipPitch': -0.4, 'KneePitch': 0.8, 'AnklePitch': -0.4,
    'LShoulderPitch': 1.5, 'RShoulderPitch': 1.5,
    'LShoulderRoll': 0.15, 'RShoulderRoll': -0.15,
    'LElbowYaw': -1.2, 'RElbowYaw': 1.2,
    'LElbowRoll': -0.5, 'RElbowRoll': 0.5,
}


@dataclass(frozen=True)
class RobotSpec:
    """How to load one robot and which frames the IK uses."""

    name: str
    urdf: str                   # file name (NAO) or path below example-robot-data/robots
    left_sole: str
    right_sole: str
    torso: str
    srdf: str = ''              # SRDF with the 'half_sitting' reference posture, if any
    nominal: dict = field(default_factory=dict)     # joint name (or suffix) -> angle [rad]
    couplings: tuple = ()       # (master, slave, multiplier): q_slave = multiplier * q_master
    foot_rectangle: tuple = (0.100, -0.050, 0.0517, -0.0388)  # front, back, outer, inner [m]
    upper_body: tuple = ()      # substrings of the names of the arm and head joints


ROBOTS = {
    'nao': RobotSpec('nao', 'nao.urdf', 'l_sole', 'r_sole', 'torso', nominal=NAO_NOMINAL,
                     couplings=(('LHipYawPitch', 'RHipYawPitch', 1.0),),
                     upper_body=('Head', 'Shoulder', 'Elbow', 'Wrist', 'Hand')),
    'talos': RobotSpec('talos', os.path.join('talos_data', 'robots', 'talos_reduced.urdf'),
                       'left_sole_link', 'right_sole_link', 'torso_2_link',
                       srdf=os.path.join('talos_data', 'srdf', 'talos.srdf'),
                       foot_rectangle=(0.10, -0.10, 0.065, -0.065),
                       upper_body=('arm_', 'gripper_', 'head_')),
    'romeo': RobotSpec('romeo', os.path.join('romeo_description', 'urdf', 'romeo_small.urdf'),
                       'l_sole', 'r_sole', 'body',
                       srdf=os.path.join('romeo_description', 'srdf', 'romeo_small.srdf'),
                       foot_rectangle=(0.12, -0.07, 0.06, -0.05),
                       upper_body=('Head', 'Neck', 'Shoulder', 'Elbow', 'Wrist')),
}


def find_robot_file(file_name: str = 'nao.urdf') -> str:
    """
    Locate a file of our ``robots`` directory.

    Search order: ``<prefix>/share/walking_mpc/robots`` for each prefix of AMENT_PREFIX_PATH,
    then ``sys.prefix``, then the source tree next to this module.

    :param file_name: File name, e.g. ``nao.urdf``.
    :return: Absolute path of the first match.
    :raises ConfigError: If no candidate holds the file.
    """
    return find_share_file('robots', file_name, os.path.join(
        os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'robots'), 'robot')


def example_robot_data_dir() -> str:
    """
    Locate ``example-robot-data``'s ``robots`` directory in a cmeel prefix.

    :return: Absolute path of ``<site-packages>/cmeel.prefix/share/example-robot-data/robots``.
    :raises ConfigError: If example-robot-data is not installed.
    """
    roots = []
    try:
        import cmeel
        roots.append(os.path.dirname(os.path.dirname(os.path.abspath(cmeel.__file__))))
    except ImportError:
        pass
    try:
        roots += site.getsitepackages()
    except AttributeError:   # some virtualenvs lack getsitepackages
        pass
    roots += [p for p in sys.path if p]
    for root in roots:
        path = os.path.join(root, EXAMPLE_ROBOT_DATA_SUBDIR)
        if os.path.isdir(path):
            return path
    raise ConfigError('example-robot-data', EXAMPLE_ROBOT_DATA_SUBDIR,
                      'not installed (pip install example-robot-data); needed for Talos/Romeo')


class RobotModel:
    """
    A free-flyer Pinocchio model with the frames and posture the walking IK needs.

    Attributes: ``model``, ``data`` (Pinocchio), ``spec`` (:class:`RobotSpec`), ``S``
    (nv x nr coupling matrix), ``q_nominal`` (nq,), ``joint_names`` (actuated joints in q
    order), ``left_sole_id``, ``right_sole_id``, ``torso_id`` (frame ids), ``mass`` [kg].
    """

    def __init__(self, model: pin.Model, spec: RobotSpec, q_nominal: np.ndarray | None = None):
        """
        Wrap a model built with a free-flyer root.

        :param model: Pinocchio model; joint 1 must be the free flyer.
        :param spec: Frames, posture and couplings.
        :param q_nominal: Reference posture (nq,); default from ``spec.nominal``.
        :raises FrameNotFound: If a frame of ``spec`` is missing.
        :raises ConfigError: If the root is not a free flyer or a coupling is unknown.
        """
        if model.njoints < 2 or model.joints[1].shortname() != 'JointModelFreeFlyer':
            raise ConfigError('model', spec.name, 'root joint must be a free flyer')
        self.model = model
        self.data = model.createData()
        self.spec = spec
        self.name = spec.name
        self.left_sole_id = self.frame_id(spec.left_sole)
        self.right_sole_id = self.frame_id(spec.right_sole)
        self.torso_id = self.frame_id(spec.torso)
        self.mass = float(sum(inertia.mass for inertia in model.inertias))
        self.joint_names = [model.names[j] for j in range(2, model.njoints)
                            if model.joints[j].nq == 1]
        self._build_coupling()
        self.q_nominal = self._nominal(spec) if q_nominal is None else np.array(q_nominal)
        self.enforce_coupling(self.q_nominal)

    def frame_id(self, name: str) -> int:
        """
        Return the id of frame ``name``, checked.

        :param name: Frame name.
        :return: Pinocchio frame index.
        :raises FrameNotFound: If the model has no such frame.
        """
        if not self.model.existFrame(name):
            raise FrameNotFound(f'frame {name!r} not in model {self.name!r}')
        return int(self.model.getFrameId(name))

    def joint_index_q(self, name: str) -> int:
        """
        Return the index in q of a 1-DoF joint.

        :raises FrameNotFound: If the joint does not exist.
        """
        if not self.model.existJointName(name):
            raise FrameNotFound(f'joint {name!r} not in model {self.name!r}')
        return int(self.model.joints[self.model.getJointId(name)].idx_q)

    def joint_index_v(self, name: str) -> int:
        """Return the index in v of a 1-DoF joint (raises :class:`FrameNotFound`)."""
        if not self.model.existJointName(name):
            raise FrameNotFound(f'joint {name!r} not in model {self.name!r}')
        return int(self.model.joints[self.model.getJointId(name)].idx_v)

    def _build_coupling(self) -> None:
        nv = self.model.nv
        slaves = {}
        for master, slave, multiplier in self.spec.couplings:
            slaves[self.joint_index_v(slave)] = (self.joint_index_v(master), float(multiplier))
        free = [i for i in range(nv) if i not in slaves]
        col = {v: k for k, v in enumerate(free)}
        S = np.zeros((nv, len(free)))
        for i in free:
            S[i, col[i]] = 1.0
        for s, (m, k) in slaves.items():
            S[s, col[m]] = k
        self.S = S
        self.nr = len(free)
        self.reduced_v = np.array(free)          # v index of each reduced coordinate
        # the reduced joint coordinates (after the 6 of the free flyer) of the arms and head
        names = {int(self.model.joints[j].idx_v): self.model.names[j]
                 for j in range(1, self.model.njoints)}
        self.upper_body_joints = np.array(
            [any(a in names.get(int(v), '') for a in self.spec.upper_body) for v in free[6:]],
            dtype=bool)
        self._couplings_q = [(self.model.joints[self.model.getJointId(m)].idx_q,
                              self.model.joints[self.model.getJointId(s)].idx_q, float(k))
                             for m, s, k in self.spec.couplings]

    def enforce_coupling(self, q: np.ndarray) -> np.ndarray:
        """Set every slave joint of ``q`` (in place) from its master; return ``q``."""
        for m, s, k in self._couplings_q:
            q[s] = k * q[m]
        return q

    def _nominal(self, spec: RobotSpec) -> np.ndarray:
        model = self.model
        q = pin.neutral(model)
        if spec.srdf:
            pin.loadReferenceConfigurations(model, os.path.join(example_robot_data_dir(),
                                                                spec.srdf), False)
            if 'half_sitting' in model.referenceConfigurations:
                q = np.array(model.referenceConfigurations['half_sitting'])
        for name in self.joint_names:
            for key, value in spec.nominal.items():
                if name == key or (len(key) < len(name) and name[1:] == key):
                    q[self.joint_index_q(name)] = value
        return q

    def place_on_ground(self, q: np.ndarray) -> np.ndarray:
        """
        Shift the free flyer of ``q`` so that the lower sole is at z = 0, centred in x, y.

        :param q: Configuration (nq,), modified in place and returned.
        :return: ``q``.
        """
        pin.framesForwardKinematics(self.model, self.data, q)
        pl = self.data.oMf[self.left_sole_id].translation
        pr = self.data.oMf[self.right_sole_id].translation
        q[0] -= 0.5 * (pl[0] + pr[0])
        q[1] -= 0.5 * (pl[1] + pr[1])
        q[2] -= min(pl[2], pr[2])
        return q

    def joint_positions(self, q: np.ndarray) -> dict[str, float]:
        """
        Map a configuration to joint names.

        :param q: Configuration (nq,).
        :return: ``{joint name: angle [rad]}`` for every actuated joint, in model order.
        """
        return {n: float(q[self.joint_index_q(n)]) for n in self.joint_names}

    def joint_vector(self, q: np.ndarray) -> np.ndarray:
        """Return the actuated joint angles (nq - 7,) of ``q`` in :attr:`joint_names` order."""
        return np.asarray(q[7:], dtype=float).copy()

    def com(self, q: np.ndarray) -> np.ndarray:
        """Centre of mass (3,) [m] in the world frame for configuration ``q``."""
        return pin.centerOfMass(self.model, self.data, q).copy()

    def frame_pose(self, q: np.ndarray, frame: str | int) -> pin.SE3:
        """World pose of a frame (name or id) at ``q`` (raises :class:`FrameNotFound`)."""
        fid = self.frame_id(frame) if isinstance(frame, str) else frame
        pin.framesForwardKinematics(self.model, self.data, q)
        return pin.SE3(self.data.oMf[fid])


def load_robot(name: str = 'nao') -> RobotModel:
    """
    Load a humanoid by name.

    ``nao`` is our URDF (found by :func:`find_robot_file`); ``talos`` and ``romeo`` come from
    example-robot-data with their SRDF half-sitting posture.

    :param name: One of :data:`ROBOTS`.
    :return: The model, nominal posture placed with the lower sole at z = 0.
    :raises ConfigError: If the name is unknown or the files are missing.
    """
    if name not in ROBOTS:
        raise ConfigError('robot', name, f'must be one of {", ".join(sorted(ROBOTS))}')
    spec = ROBOTS[name]
    if name == 'nao':
        path = find_robot_file(spec.urdf)
    else:
        path = os.path.join(example_robot_data_dir(), spec.urdf)
        if not os.path.isfile(path):
            raise ConfigError('robot file', path, 'missing from example-robot-data')
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    robot = RobotModel(model, spec)
    robot.place_on_ground(robot.q_nominal)
    return robot
