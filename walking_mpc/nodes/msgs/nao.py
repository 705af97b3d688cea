# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
NAO's ROS 2 interface: ros-sports ``nao_lola`` sensor/command messages and ``biped_interfaces``.

LoLA (the NAO V6 low-level interface) numbers 25 joints (``JointIndexes``): HeadYaw, HeadPitch,
the left arm (LShoulderPitch, LShoulderRoll, LElbowYaw, LElbowRoll, LWristYaw), the left leg
(LHipYawPitch, LHipRoll, LHipPitch, LKneePitch, LAnklePitch, LAnkleRoll), the right leg without
its hip yaw-pitch (RHipRoll .. RAnkleRoll), the right arm, then LHand and RHand. NAO's two hip
yaw-pitch joints are one motor: the model's RHipYawPitch is LoLA's LHipYawPitch (a command sends
their mean, a reading sets both). The model has no hand joints: a command leaves them out,
a reading ignores them.

Topics (nao_lola_client): ``sensors/joint_positions`` (nao_lola_sensor_msgs/JointPositions,
``float32[25] positions``), ``sensors/accelerometer``, ``sensors/gyroscope``, ``sensors/angle``,
``sensors/fsr``, ``sensors/joint_stiffnesses``; ``effectors/joint_positions``
(nao_lola_command_msgs/JointPositions, ``uint8[] indexes``, ``float32[] positions``),
``effectors/joint_stiffnesses`` (``uint8[] indexes``, ``float32[] stiffnesses``); ros-sports walk:
``motion/sole_poses`` (biped_interfaces/SolePoses, ``l_sole``, ``r_sole``). nao_lola's messages
carry no header: a sample's time is when it is received.

The types are imported by :func:`types` after :func:`walking_mpc.tools.interfaces.ensure` (the
installed packages, or the build in the user cache).
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

#: LoLA's joint names in ``JointIndexes`` order (index = position in this tuple).
LOLA_JOINTS = ('HeadYaw', 'HeadPitch', 'LShoulderPitch', 'LShoulderRoll', 'LElbowYaw',
               'LElbowRoll', 'LWristYaw', 'LHipYawPitch', 'LHipRoll', 'LHipPitch',
               'LKneePitch', 'LAnklePitch', 'LAnkleRoll', 'RHipRoll', 'RHipPitch',
               'RKneePitch', 'RAnklePitch', 'RAnkleRoll', 'RShoulderPitch', 'RShoulderRoll',
               'RElbowYaw', 'RElbowRoll', 'RWristYaw', 'LHand', 'RHand')
NUM_JOINTS = len(LOLA_JOINTS)
FOLDED = ('RHipYawPitch', 'LHipYawPitch')    # model joint -> the LoLA joint driving it
#: FSR fields per side in the cell order of :data:`walking_mpc.physics.sensors.FSR_POSITIONS`
_CELLS = ('front_left', 'front_right', 'back_left', 'back_right')
FSR_FIELDS = {side: tuple(f'{side[0]}_foot_{c}' for c in _CELLS) for side in ('left', 'right')}


class LolaJointMap:
    """
    Index maps between a model's joint order (``names``) and LoLA's.

    :param names: The model's joint names (``RobotModel.joint_names``); each must be a LoLA
        joint or RHipYawPitch.
    :raises ValueError: If a name is neither.
    """

    def __init__(self, names):
        self.names = list(names)
        lola = {n: i for i, n in enumerate(LOLA_JOINTS)}
        unknown = [n for n in self.names if n not in lola and n != FOLDED[0]]
        if unknown:
            raise ValueError(f'joints {unknown} are not LoLA joints')
        #: LoLA index of each model joint (RHipYawPitch -> LHipYawPitch's)
        self.lola_of = np.array([lola[FOLDED[1] if n == FOLDED[0] else n] for n in self.names])
        #: the LoLA joints commanded, in LoLA order (those of the model)
        self.indexes = np.array(sorted(set(self.lola_of.tolist())), dtype=np.uint8)
        self._columns = [np.flatnonzero(self.lola_of == i) for i in self.indexes]

    def command(self, q: np.ndarray) -> tuple[list[int], list[float]]:
        """
        Return LoLA ``indexes`` and ``positions`` of model joint angles ``q``.

        :return: Ascending indexes; each position the mean of the model joints mapped to it.
        """
        q = np.asarray(q, dtype=float)
        return ([int(i) for i in self.indexes],
                [float(np.mean(q[c])) for c in self._columns])

    def model(self, positions) -> np.ndarray:
        """Return the model joint angles (n,) of LoLA's 25 positions (RHipYawPitch = LHip...)."""
        p = np.asarray(positions, dtype=float)
        if p.shape != (NUM_JOINTS,):
            raise ValueError(f'{p.size} joint positions, LoLA has {NUM_JOINTS}')
        return p[self.lola_of]

    def lola(self, q: np.ndarray) -> np.ndarray:
        """Return LoLA's 25 positions of model angles ``q`` (hands 0; the folded mean)."""
        out = np.zeros(NUM_JOINTS)
        idx, pos = self.command(q)
        out[idx] = pos
        return out


def sensors_from_lola(t: float, q: np.ndarray, angle, gyroscope, accelerometer, fsr):
    """
    Return one :class:`~walking_mpc.physics.plant.Sensors` sample of nao_lola readings.

    :param t: Sample time [s].
    :param q: Model joint angles (n,) (:meth:`LolaJointMap.model`).
    :param angle: ``Angle`` (x roll, y pitch of the inertial board); the yaw is 0 (the
        estimator takes it from the kinematics).
    :param gyroscope: ``Gyroscope`` [rad/s]; accelerometer: ``Accelerometer`` [m/s^2].
    :param fsr: ``FSR`` [N], four cells per foot.
    """
    from walking_mpc.physics.plant import FootPressure, Sensors     # MuJoCo: imported late
    from walking_mpc.physics.sensors import cells_cop, FSR_POSITIONS, rpy_to_quat
    cells = {s: np.array([float(getattr(fsr, f)) for f in FSR_FIELDS[s]])
             for s in FSR_FIELDS}
    feet = {s: FootPressure(*cells_cop(cells[s], FSR_POSITIONS[s])) for s in cells}
    quat = rpy_to_quat(float(angle.x), float(angle.y), 0.0)
    return Sensors(t, np.asarray(q, dtype=float), quat,
                   np.array([gyroscope.x, gyroscope.y, gyroscope.z], dtype=float),
                   np.array([accelerometer.x, accelerometer.y, accelerometer.z], dtype=float),
                   feet, cells)


def types(build_missing: bool = False) -> SimpleNamespace:
    """
    Import the nao_lola and biped_interfaces message classes into a namespace.

    :param build_missing: Build them into the cache when neither installed nor built.
    :raises walking_mpc.tools.interfaces.InterfacesError: If they are not available.
    """
    from walking_mpc.tools.interfaces import ensure
    ensure(build_missing)
    from biped_interfaces.msg import SolePoses
    from nao_lola_command_msgs import msg as command
    from nao_lola_sensor_msgs import msg as sensor
    return SimpleNamespace(
        SolePoses=SolePoses, JointPositionsCommand=command.JointPositions,
        JointStiffnessesCommand=command.JointStiffnesses, JointPositions=sensor.JointPositions,
        JointStiffnesses=sensor.JointStiffnesses, Accelerometer=sensor.Accelerometer,
        Gyroscope=sensor.Gyroscope, Angle=sensor.Angle, FSR=sensor.FSR, Touch=sensor.Touch,
        Buttons=sensor.Buttons)


__all__ = ['FSR_FIELDS', 'LOLA_JOINTS', 'LolaJointMap', 'NUM_JOINTS', 'sensors_from_lola',
           'types']
