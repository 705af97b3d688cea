# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
State estimation from NAO's sensors: kinematic CoM anchored on the stance foot, LIPM filter.

Kinematics (:class:`KinematicEstimator`). The joint encoders give every sole pose T_bs in the
torso (base) frame (Pinocchio forward kinematics with the base at the identity). The stance
foot s is assumed flat on the floor at its anchor pose A_s (x, y, yaw; z = 0). The base
orientation is the IMU's roll and pitch with the yaw that the kinematics implies,

    R_kin = R_A R_bs^T,    R_b = Rz(yaw(R_kin) - yaw(R_imu)) R_imu,

(the IMU yaw drifts on a robot; roll and pitch are observable from gravity) and the base
position puts the stance sole on its anchor: p_b = p_A - R_b p_bs. The CoM is Pinocchio's at
that configuration. The FSRs decide contact (normal force above ``PlantParams.contact_force``)
and the stance foot: the anchor moves to the other foot when that foot carries more than
``switch_ratio`` of the total normal force; its anchor is then its estimated pose, flattened
(roll = pitch = 0, the height it touched down at). A foot that touches down (its normal force
rising above ``touchdown_force``) is anchored at its estimated pose at that instant, at z = 0
(``floor_height`` 'zero', the default), at its estimated height ('measured') or at it only
when it is below the stance foot ('down'), heights within ``floor_deadband`` of the stance
foot's taken as the same floor; the controller then holds every foot in contact at its anchor,
so that in double support the two legs do not fight over a few millimetres of landing error.
The measured ZMP is the force-weighted mean of the FSR CoPs mapped
to the world through the estimated sole poses.

Filter (:class:`LipmFilter`). Per horizontal axis, the state x = (c, c', c'', d) holds the
LIPM state (1) and d, an external force per unit mass (a push). The servos move the CoM as
commanded, so the plan's jerk u drives (c, c', c'') with the MPC's matrices at the control
period, and d is a random walk:

    x+ = blockdiag(A, 1) x + (B, 0) u.

A force on a robot that stands stiff does not accelerate its CoM: it moves the ZMP, because
the ground must balance it, c'' = omega^2 (c - p) + d. The measurements are the kinematic CoM
and the FSR ZMP,

    y = C x + v,   C = [[1, 0, 0, 0], [1, 0, -1 / omega^2, 1 / omega^2]].

Process noise Q = diag(sigma_u^2 B B^T + diag(0, sigma_v^2, 0), sigma_d^2) (the jerk the
servos did not deliver, unmodelled velocity changes, the change of d per period);
measurement noise R = diag(sigma_c^2, sigma_p^2). The gain is the steady-state Kalman gain
from the discrete algebraic Riccati equation, computed once. The MPC gets (c, c', c''); the
stabilizer compares the LIPM part of the measured ZMP, p - d / omega^2, with its desired ZMP.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg import solve_discrete_are

from ..geometry import yaw_of
from ..ik.model import RobotModel
from ..lipm import state_matrices
from ..params import ParamGroup, param
from .plant import FootPressure, Sensors
from .sensors import cells_cop, FSR_POSITIONS

SIDES = ('left', 'right')
_IDENTITY_BASE = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)   # free flyer at the identity (x y z, quat)
ATTITUDE_SOURCES = ('board', 'filter')
FLOOR_HEIGHTS = ('zero', 'measured', 'down')
# levers of the encoder noise on the kinematic CoM: sum over the joints of |dc_x/dq|^2
# [m^2/rad^2] at the initial posture (c_z = 0.26 m, right stance), finite differences of
# KinematicEstimator with the IMU attitude fixed (stance hip yaw-pitch 0.18, hip pitch 0.20,
# knee 0.13, ankle pitch 0.04 m/rad, the rest below 0.025); y: 0.044
COM_LEVER_SQUARED = 0.093
COM_HEIGHT_LEVER = 0.26     # [m] the CoM error per radian of torso tilt error
ATTITUDE_FILTER_ERROR = 0.1 * math.pi / 180   # [rad] AttitudeFilter's error, NAO sensors


def com_noise(sensors, params: 'EstimatorParams') -> float:
    """
    Return the white noise [m] of the kinematic CoM under ``sensors``.

    Encoders through the stance leg
    (:data:`COM_LEVER_SQUARED`, quantisation as uniform noise s^2 / 12), and the torso tilt
    error (the board's noise, or the filter's error, :data:`ATTITUDE_FILTER_ERROR`, x noise
    scale) times the CoM height, in quadrature.
    """
    var_q = sensors.sigma('encoder_noise') ** 2 + sensors.encoder_step ** 2 / 12.0
    if params.attitude == 'board':
        tilt = sensors.sigma('attitude_noise')
    else:
        tilt = ATTITUDE_FILTER_ERROR * sensors.noise_scale
    return math.sqrt(COM_LEVER_SQUARED * var_q + (COM_HEIGHT_LEVER * tilt) ** 2)


def cop_noise(sensors, params: 'EstimatorParams', load: float = 52.0) -> float:
    """
    Return the noise [m] of the FSR ZMP.

    The default's model error (``sigma_cop``, the multibody effects
    the LIPM neglects) and the white cell noise of one foot carrying ``load`` [N] on its four
    cells, sum_i |r_i - p|^2 sigma_i^2 / F^2 at p the centre of the cells, in quadrature.
    """
    from .sensors import FSR_POSITIONS
    if sensors.fsr_model == 'exact':
        return params.sigma_cop
    pos = FSR_POSITIONS['left']
    f = load / len(pos)
    sigma = sensors.sigma('fsr_noise') + sensors.sigma('fsr_noise_relative') * f
    r2 = float(np.sum((pos - pos.mean(axis=0)) ** 2))
    return math.sqrt(params.sigma_cop ** 2 + r2 * sigma ** 2 / load ** 2)


@dataclass(frozen=True)
class EstimatorParams(ParamGroup):
    """Noise model and contact logic of the estimator."""

    contact_force: float = param(2.0, 'Foot normal force above which the foot is in contact',
                                 'N', 0.0, 100.0)
    touchdown_force: float = param(8.0, 'Foot normal force whose rise marks a touch-down (the '
                                   'foot anchored there, KinematicEstimate.loaded); above the '
                                   'FSR offsets and noise of a foot in the air', 'N', 0.0,
                                   100.0)
    switch_ratio: float = param(0.6, 'Share of the total normal force that makes a foot the '
                                'stance (anchor) foot', '', 0.5, 1.0)
    sigma_jerk: float = param(5.0, 'Process noise: jerk not delivered by the servos',
                              'm/s^3', 0.0, 1e4)
    sigma_velocity: float = param(0.02, 'Process noise: velocity random walk per control '
                                  'period (unmodelled forces)', 'm/s', 0.0, 10.0)
    sigma_com: float = param(0.001, 'Noise of the kinematic CoM', 'm', 1e-6, 1.0,
                             positive=True)
    sigma_cop: float = param(0.01, 'Noise of the FSR ZMP (includes the multibody effects the '
                             'LIPM neglects)', 'm', 1e-6, 1.0, positive=True)
    sigma_force: float = param(0.05, 'Process noise: change of the external force per unit '
                               'mass per control period (0: no force state)', 'm/s^2', 0.0,
                               100.0)
    attitude: str = param('board', 'Torso roll/pitch from the IMU board\'s attitude (board) or '
                          'from gyro + accelerometer (filter, AttitudeFilter)', '',
                          choices=ATTITUDE_SOURCES)
    attitude_time_constant: float = param(1.0, 'AttitudeFilter: time constant of the '
                                          'accelerometer correction (1 / k_P)', 's', 0.01,
                                          100.0, positive=True)
    gyro_bias_time_constant: float = param(10.0, 'AttitudeFilter: time constant of the gyro '
                                           'bias estimate (k_I = k_P / this)', 's', 0.1, 1e4,
                                           positive=True)
    kinematic_time_constant: float = param(0.0, 'AttitudeFilter: time constant of the '
                                           'correction towards the stance leg\'s kinematic '
                                           'tilt (0: gyro + accelerometer only)', 's', 0.0,
                                           100.0)
    floor_time_constant: float = param(2.0, 'AttitudeFilter: time constant of the floor tilt '
                                       'estimate (accelerometer tilt minus kinematic tilt)',
                                       's', 0.01, 1000.0, positive=True)
    floor_height: str = param('zero', 'Height of the anchor of a foot that touches down: '
                              'zero (z = 0), measured (its estimated height: the floor\'s '
                              'height under it), down (measured when below the stance foot, '
                              'else the stance foot\'s height: a foot that touches early '
                              'may rest on a step\'s edge)', '', choices=FLOOR_HEIGHTS)
    floor_deadband: float = param(0.003, 'floor_height: a foot that touches down less than '
                                  'this above or below the stance foot is anchored at the '
                                  'stance foot\'s height (the same floor; the kinematic '
                                  'height is that noisy)', 'm', 0.0, 0.05)
    delay_compensation: bool = param(False, 'Compare the estimate with the plan as executed '
                                     'sensing + actuation delay earlier (the delays of the '
                                     'sensor model)', '')

    @classmethod
    def from_sensors(cls, sensors, contact_force: float = 2.0, **changes) -> 'EstimatorParams':
        """
        Return the estimator for a sensor model.

        Noise levels from it (:func:`com_noise`, :func:`cop_noise`), the attitude filter
        (gyro + accelerometer + the stance leg's tilt, 0.2 s) and the delay compensation on
        (when it is not ideal; docs/physics.md has the ablation).

        :param sensors: :class:`~walking_mpc.physics.sensors.SensorParams`.
        :param changes: Fields set afterwards (ablations).
        """
        base = cls(contact_force=contact_force)
        if not sensors.is_ideal:
            base = base.replace(attitude='filter', delay_compensation=True,
                                kinematic_time_constant=0.2)
            base = base.replace(sigma_com=max(com_noise(sensors, base), 1e-6),
                                sigma_cop=cop_noise(sensors, base))
        return base.replace(**changes) if changes else base


def rot_z(yaw: float) -> np.ndarray:
    """(3, 3) rotation about z."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def flat(pose: pin.SE3, keep_height: bool = False) -> pin.SE3:
    """
    Project a sole pose onto the floor: roll = pitch = 0, same x, y, yaw; z = 0.

    :param keep_height: Keep the pose's z (the floor's height under the foot) instead.
    """
    p = pose.translation.copy()
    if not keep_height:
        p[2] = 0.0
    return pin.SE3(rot_z(yaw_of(pose.rotation)), p)


@dataclass
class KinematicEstimate:
    """Output of :meth:`KinematicEstimator.update` (world frame)."""

    com: np.ndarray            # (3,) [m]
    zmp: np.ndarray | None     # (2,) [m] FSR ZMP, None when no foot is in contact
    contacts: dict             # side -> bool
    stance: str                # anchor side
    soles: dict                # side -> pin.SE3, estimated
    q: np.ndarray              # (nq,) estimated configuration
    loaded: dict = None        # side -> bool, normal force above touchdown_force
    feet: dict = None          # side -> FootPressure (sole frame) as used (cells tared)


class KinematicEstimator:
    """
    CoM and sole poses from encoders, IMU and FSRs (see the module docstring).

    :param robot: Pinocchio model (its ``data`` is used here).
    :param params: :class:`EstimatorParams`.
    :param soles: Initial sole poses {side: pin.SE3}, world (the robot starts on them).
    :param stance: Initial anchor side.
    """

    def __init__(self, robot: RobotModel, params: EstimatorParams, soles: dict,
                 stance: str = 'right'):
        params.validate()
        self.robot = robot
        self.params = params
        self.anchor = {s: flat(soles[s]) for s in SIDES}
        self.stance = stance
        self._sole_id = {'left': robot.left_sole_id, 'right': robot.right_sole_id}
        self.switches = 0
        self._loaded = {s: True for s in SIDES}
        self.cell_offset = {s: np.zeros(len(FSR_POSITIONS[s])) for s in SIDES}

    def tare(self, dt: float, side: str, cells: np.ndarray, time_constant: float) -> None:
        """
        Foot ``side`` is in the air: low-pass its cells' readings into their zero offsets.

        The offsets are subtracted from the cells' readings from then on (``cell_offset``,
        zero until a tare; ``PhysicsParams.fsr_tare_time_constant`` in ``run_physics``). A
        cell whose offset is negative reads 0 in the air (it cannot report a pull): its
        offset estimate stays 0.

        :param time_constant: [s] > 0.
        """
        off = self.cell_offset[side]
        off += min(dt / time_constant, 1.0) * (np.asarray(cells, dtype=float) - off)

    def update(self, sensors: Sensors, attitude=None) -> KinematicEstimate:
        """
        Estimate from one sensor sample.

        :param attitude: Torso orientation quaternion (x y z w) to use instead of the board's
            ``sensors.imu_quat``, or a function of the stance leg's kinematic torso rotation
            R_kin = R_A R_bs^T (3, 3) that returns it (:meth:`AttitudeFilter.update`).
        """
        robot, p = self.robot, self.params
        model, data = robot.model, robot.data
        imu_quat = sensors.imu_quat
        if attitude is not None and not callable(attitude):
            imu_quat = attitude
        feet = sensors.feet
        if sensors.cells is not None:       # NAO: the CoP of each foot from its four cells
            cells, offset = sensors.cells, self.cell_offset     # offset: the tare (0: off)
            feet = {s: FootPressure(*cells_cop(np.maximum(cells[s] - offset[s], 0.0),
                                               FSR_POSITIONS[s])) for s in SIDES}
        f_left, f_right = feet['left'].force, feet['right'].force
        forces = {'left': f_left, 'right': f_right}
        c = p.contact_force
        contacts = {'left': f_left > c, 'right': f_right > c}
        total = f_left + f_right
        other = 'left' if self.stance == 'right' else 'right'
        q = np.empty(model.nq)
        q[:7] = _IDENTITY_BASE
        q[7:] = sensors.encoders
        pin.framesForwardKinematics(model, data, q)
        # R_kin = R_A R_bs^T of the stance foot, at the identity base (the FK just done)
        R_kin = None
        if callable(attitude):
            R_kin = self.anchor[self.stance].rotation.dot(
                data.oMf[self._sole_id[self.stance]].rotation.T)
            imu_quat = attitude(R_kin)
        identity_fk = True          # the frames are those of q with the base at the identity
        if contacts[other] and total > 0.0 and forces[other] > p.switch_ratio * total:
            soles = self._place(q, imu_quat, identity_fk, R_kin)
            identity_fk, R_kin = False, None
            z = self.anchor[other].translation[2]     # the height it touched down at
            self.anchor[other] = flat(soles[other])
            self.anchor[other].translation[2] = 0.0 if p.floor_height == 'zero' else z
            self.stance = other
            self.switches += 1
        soles = self._place(q, imu_quat, identity_fk, R_kin)
        c = p.touchdown_force
        loaded = {'left': f_left > c, 'right': f_right > c}
        for side in SIDES:          # a foot touching down is anchored where it landed
            if loaded[side] and not self._loaded[side] and side != self.stance:
                self.anchor[side] = self._touchdown(soles[side])
        self._loaded = loaded
        # The kinematics of the placed q are current (_place): the CoM from them.
        com = pin.centerOfMass(model, data, pin.KinematicLevel.POSITION, False).copy()
        zmp = None
        if total > p.contact_force:
            zmp = np.zeros(2)
            for s in SIDES:
                if forces[s] > 0.0:
                    R, t = soles[s].rotation, soles[s].translation
                    # '@', not '.dot': on this strided 2x2 block they differ in the last bits
                    zmp += forces[s] * (t[:2] + R[:2, :2] @ feet[s].cop)
            zmp /= total
        return KinematicEstimate(com, zmp, contacts, self.stance, soles, q.copy(), loaded,
                                 feet)

    def _touchdown(self, sole: pin.SE3) -> pin.SE3:
        """Anchor of a foot touching down: flat, at the floor height (``floor_height``)."""
        out, p = flat(sole), self.params
        if p.floor_height != 'zero':
            z0 = self.anchor[self.stance].translation[2]
            dz = sole.translation[2] - z0
            if abs(dz) < p.floor_deadband or (p.floor_height == 'down' and dz > 0.0):
                dz = 0.0
            out.translation[2] = z0 + dz
        return out

    def _base(self, q: np.ndarray, imu_quat: np.ndarray,
              R_kin: np.ndarray | None = None) -> np.ndarray:
        """
        Set q's free flyer from the anchor (FK at the identity base must be current).

        :param R_kin: R_A R_bs^T of the stance foot at these frames, if already computed.
        """
        bs = self.robot.data.oMf[self._sole_id[self.stance]]
        A = self.anchor[self.stance]
        if R_kin is None:
            R_kin = A.rotation.dot(bs.rotation.T)
        R_imu = pin.Quaternion(np.asarray(imu_quat)).normalized().toRotationMatrix()
        R_b = rot_z(yaw_of(R_kin) - yaw_of(R_imu)).dot(R_imu)
        q[:3] = A.translation - R_b.dot(bs.translation)
        q[3:7] = pin.Quaternion(R_b).coeffs()
        return q

    def _place(self, q: np.ndarray, imu_quat: np.ndarray, identity_fk: bool = False,
               R_kin: np.ndarray | None = None) -> dict:
        """
        Place the base (in q), update the frames and return the world sole poses.

        :param identity_fk: The frames are already those of q with the base at the identity.
        :param R_kin: With ``identity_fk``: R_A R_bs^T of the stance foot, if computed.
        """
        model, data = self.robot.model, self.robot.data
        q[:7] = _IDENTITY_BASE
        if not identity_fk:
            pin.framesForwardKinematics(model, data, q)
            R_kin = None
        self._base(q, imu_quat, R_kin)
        pin.framesForwardKinematics(model, data, q)
        oMf, ids = data.oMf, self._sole_id
        return {'left': pin.SE3(oMf[ids['left']]), 'right': pin.SE3(oMf[ids['right']])}


def in_air(swing, t: float, target) -> bool:
    """
    Tell whether a foot is surely in the air at t: in the second quarter of its swing.

    From a quarter of the swing (past the lift-off, the sole 8 mm up at a 20 mm apex, and past
    the sensing delay) to its middle (before any early touch-down, which
    ``PhysicsParams.early_contact_hold`` looks for in the second half).

    :param swing: The foot's ``SwingTrajectory`` (t0, t1), or None.
    :param target: ``SoleScheduler.sample``'s (pose, in support) of the foot.
    """
    if target[1] or swing is None:
        return False
    u = (t - swing.t0) / (swing.t1 - swing.t0)
    return 0.25 <= u < 0.5


def skew(w: np.ndarray) -> np.ndarray:
    """(3, 3) cross-product matrix of w."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def exp_so3(w: np.ndarray) -> np.ndarray:
    """Rotation matrix exp([w]x) (Rodrigues)."""
    return _exp_so3(float(w[0]), float(w[1]), float(w[2]))


def _exp_so3(x: float, y: float, z: float) -> np.ndarray:
    """:func:`exp_so3` of w = (x, y, z) given as Python floats."""
    t2 = x * x + y * y + z * z
    if t2 < 1e-18:
        return np.array([[1.0, -z, y], [z, 1.0, -x], [-y, x, 1.0]])
    t = math.sqrt(t2)
    a, b = math.sin(t) / t, (1.0 - math.cos(t)) / t2
    return np.array([[1.0 - b * (y * y + z * z), -a * z + b * x * y, a * y + b * x * z],
                     [a * z + b * x * y, 1.0 - b * (x * x + z * z), -a * x + b * y * z],
                     [-a * y + b * x * z, a * x + b * y * z, 1.0 - b * (x * x + y * y)]])


def orthonormal(R: np.ndarray) -> np.ndarray:
    """
    Return a rotation near R (Gram-Schmidt on its columns; R is near a rotation).

    x = r_0 / |r_0|, y = r_1 - (x . r_1) x normalised, z = x cross y; on Python floats (the
    same IEEE operations in the same order as on the (3,) columns, without NumPy's per-call
    cost; test_physics_estimator checks it against the column formula).
    """
    (a, b, _), (d, e, _), (g, h, _) = R.tolist()
    n = math.sqrt(a * a + d * d + g * g)
    x0, x1, x2 = a / n, d / n, g / n
    k = x0 * b + x1 * e + x2 * h
    y0, y1, y2 = b - k * x0, e - k * x1, h - k * x2
    n = math.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
    y0, y1, y2 = y0 / n, y1 / n, y2 / n
    return np.array([[x0, y0, x1 * y2 - x2 * y1], [x1, y1, x2 * y0 - x0 * y2],
                     [x2, y2, x0 * y1 - x1 * y0]])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return the cross product of two (3,) vectors (numpy's cross costs 100 us here)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


class AttitudeFilter:
    """
    Torso orientation from gyro + accelerometer: explicit complementary filter on SO(3).

    Mahony, Hamel, Pflimlin, IEEE TAC 2008. With the measured specific force f (IMU frame)
    and the one predicted from the estimate R, v = R^T (a + g e_z), a the torso's horizontal
    acceleration known to the controller (the plan's CoM acceleration; the accelerometer
    then measures gravity, not the walk), the error e = f / |f| x v / |v| corrects

        R+ = R exp((w_m - b + k_P e) dt),   b+ = b - k_I e dt,

    k_P = 1 / ``attitude_time_constant``, k_I = k_P / ``gyro_bias_time_constant``. The gyro
    bias b starts from the mean gyro reading while the robot stands (:meth:`calibrate`). Roll
    and pitch are observable; the yaw drifts (the kinematics gives it).

    :param params: :class:`EstimatorParams`.
    :param gravity: g [m/s^2].
    """

    def __init__(self, params: EstimatorParams, gravity: float):
        self.kp = 1.0 / params.attitude_time_constant
        self.ki = self.kp / params.gyro_bias_time_constant
        tk = params.kinematic_time_constant
        self.kk = 0.0 if tk <= 0.0 else 1.0 / tk
        self.kf = 1.0 / params.floor_time_constant
        self.floor = None           # (roll, pitch) of the floor under the stance foot
        self.R_out = None
        self.g = gravity
        self.R = np.eye(3)
        self.bias = np.zeros(3)

    def calibrate(self, gyro: np.ndarray, accelerometer: np.ndarray,
                  quat: np.ndarray | None = None) -> None:
        """
        Start from standing samples: bias = mean gyro, roll/pitch from the mean specific force.

        :param gyro: (k, 3) gyro samples [rad/s]; accelerometer: (k, 3) [m/s^2].
        :param quat: Orientation whose yaw to keep (x y z w), default yaw 0.
        """
        self.bias = np.mean(np.atleast_2d(gyro), axis=0)
        f = np.mean(np.atleast_2d(accelerometer), axis=0)
        roll = math.atan2(f[1], f[2])
        pitch = math.atan2(-f[0], math.hypot(f[1], f[2]))
        yaw = 0.0 if quat is None else \
            yaw_of(pin.Quaternion(np.asarray(quat)).normalized().toRotationMatrix())
        self.R = rot_z(yaw) @ _rot_y(pitch) @ _rot_x(roll)

    @property
    def quaternion(self) -> np.ndarray:
        """Return the estimated orientation (x y z w)."""
        return pin.Quaternion(self.R).coeffs().copy()

    def update(self, dt: float, gyro: np.ndarray, accelerometer: np.ndarray,
               acceleration: np.ndarray | None = None,
               kinematic: np.ndarray | None = None) -> np.ndarray:
        """
        One sample; return the orientation quaternion (x y z w).

        :param acceleration: The torso's horizontal acceleration (2,) [m/s^2], world.
        :param kinematic: The torso rotation (3, 3) the stance leg gives with the stance foot
            flat (R_kin); with ``kinematic_time_constant`` > 0 the output is the gyro
            corrected towards R_floor R_kin, R_floor the floor tilt, and R (gyro +
            accelerometer) only estimates R_floor = low-pass(R R_kin^T).
        """
        self._update_gravity(dt, gyro, accelerometer, acceleration)
        if kinematic is None or self.kk <= 0.0:
            return self.quaternion
        # On Python floats where the operations are elementwise (the same IEEE operations as
        # on the (3,) arrays); the matrix products stay NumPy's, as ndarray.dot (the same BLAS
        # call as '@' on these contiguous 3x3 operands, a third of its cost).
        r, p_, _ = rpy_of_floats(self.R.dot(kinematic.T))
        if self.floor is None:
            self.floor, self.R_out = np.array([r, p_]), self.R.copy()
        else:
            f0, f1 = self.floor.tolist()
            k = min(dt * self.kf, 1.0)
            self.floor = np.array([f0 + k * (r - f0), f1 + k * (p_ - f1)])
        f0, f1 = self.floor.tolist()
        ref = _rot_y(f1).dot(_rot_x(f0)).dot(kinematic)
        (_, m01, m02), (m10, _, m12), (m20, m21, _) = self.R_out.T.dot(ref).tolist()
        e0, e1, e2 = 0.5 * (m21 - m12), 0.5 * (m02 - m20), 0.5 * (m10 - m01)
        g0, g1, g2 = gyro.tolist() if isinstance(gyro, np.ndarray) else map(float, gyro)
        b0, b1, b2 = self.bias.tolist()
        kk = self.kk
        self.R_out = orthonormal(self.R_out.dot(_exp_so3(((g0 - b0) + kk * e0) * dt,
                                                         ((g1 - b1) + kk * e1) * dt,
                                                         ((g2 - b2) + kk * e2) * dt)))
        return pin.Quaternion(self.R_out).coeffs().copy()

    def _update_gravity(self, dt, gyro, accelerometer, acceleration) -> None:
        """
        Gyro + accelerometer complementary filter step of R and the bias.

        On Python floats where the operations are elementwise (the same IEEE operations in
        the same order as on the (3,) arrays); the matrix products stay NumPy's.
        """
        ref = np.array([0.0, 0.0, self.g])
        if acceleration is not None:
            ref[:2] = acceleration
        v0, v1, v2 = self.R.T.dot(ref).tolist()
        f0, f1, f2 = (accelerometer.tolist() if isinstance(accelerometer, np.ndarray)
                      else map(float, accelerometer))
        nf = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
        if nf > 1e-6:
            nv = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
            a0, a1, a2, c0, c1, c2 = f0 / nf, f1 / nf, f2 / nf, v0 / nv, v1 / nv, v2 / nv
            e0, e1, e2 = a1 * c2 - a2 * c1, a2 * c0 - a0 * c2, a0 * c1 - a1 * c0
        else:
            e0 = e1 = e2 = 0.0
        g0, g1, g2 = gyro.tolist() if isinstance(gyro, np.ndarray) else map(float, gyro)
        b0, b1, b2 = self.bias.tolist()
        kp, kid = self.kp, self.ki * dt
        self.bias = np.array([b0 - kid * e0, b1 - kid * e1, b2 - kid * e2])
        self.R = orthonormal(self.R.dot(_exp_so3(((g0 - b0) + kp * e0) * dt,
                                                 ((g1 - b1) + kp * e1) * dt,
                                                 ((g2 - b2) + kp * e2) * dt)))  # a rotation


def rpy_of_floats(R: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw of R = Rz Ry Rx, as Python floats (:func:`rpy_of`)."""
    (r00, _, _), (r10, _, _), (r20, r21, r22) = R.tolist()
    return (math.atan2(r21, r22), math.asin(max(-1.0, min(1.0, -r20))),
            math.atan2(r10, r00))


def rpy_of(R: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (3,) of R = Rz Ry Rx."""
    return np.array([math.atan2(R[2, 1], R[2, 2]), math.asin(max(-1.0, min(1.0, -R[2, 0]))),
                     math.atan2(R[1, 0], R[0, 0])])


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


class LipmFilter:
    """
    Steady-state Kalman filter of the LIPM state per axis (see the module docstring).

    :param dt: Filter period [s].
    :param com_height: c_z [m].
    :param gravity: g [m/s^2].
    :param params: :class:`EstimatorParams` (noise levels).
    """

    def __init__(self, dt: float, com_height: float, gravity: float, params: EstimatorParams):
        A3, B3, _, _, _ = state_matrices(dt, com_height, gravity)
        A = np.eye(4)
        A[:3, :3] = A3
        self.A, self.B = A, np.r_[B3.reshape(3), 0.0]
        self._B_column = self.B[:, None]
        k = com_height / gravity
        self.C = np.array([[1.0, 0.0, 0.0, 0.0], [1.0, 0.0, -k, k]])
        self.omega2 = 1.0 / k
        Q = params.sigma_jerk ** 2 * np.outer(self.B, self.B)
        Q[1, 1] += params.sigma_velocity ** 2
        Q[3, 3] += params.sigma_force ** 2
        Q += 1e-14 * np.eye(4)
        if params.sigma_force == 0.0:       # no force state: d stays 0
            Q[3, 3] = 0.0
            self.C[1, 3] = 0.0
            A[3, 3] = 0.0
        R = np.diag([params.sigma_com ** 2, params.sigma_cop ** 2])
        P = solve_discrete_are(A.T, self.C.T, Q, R)          # prior covariance
        S = self.C @ P @ self.C.T + R
        self.K = P @ self.C.T @ np.linalg.inv(S)              # (4, 2)
        self.x = None                                         # (4, 2): rows c, c', c'', d

    @property
    def state(self) -> np.ndarray:
        """The LIPM part (3, 2) of the estimate: rows c, c', c''."""
        return self.x[:3].copy()

    @property
    def force(self) -> np.ndarray:
        """The external force per unit mass d (2,) [m/s^2]."""
        return self.x[3].copy()

    def reset(self, state: np.ndarray) -> None:
        """Start from the LIPM ``state`` (3, 2), no external force."""
        self.x = np.zeros((4, 2))
        self.x[:3] = state

    def predict(self, jerk: np.ndarray) -> None:
        """Propagate one period with the jerk (2,) of the plan."""
        # B u^T as np.outer computes it (B[:, None] * u[None, :]), without its wrapper
        self.x = self.A.dot(self.x) + self._B_column * np.asarray(jerk, dtype=float)

    def correct(self, com: np.ndarray, zmp: np.ndarray | None) -> np.ndarray:
        """Fuse the kinematic CoM (2,) and the FSR ZMP (2,) (None: CoM only); return x."""
        if zmp is None:
            zmp = self.C[1] @ self.x          # no ZMP measured: no innovation on it
        y = np.array([com[:2], zmp])          # (2 measurements, 2 axes)
        self.x = self.x + self.K.dot(y - self.C.dot(self.x))
        return self.x.copy()
