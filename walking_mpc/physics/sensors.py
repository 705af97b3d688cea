# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
NAO's sensors as a real robot has them: quantised noisy encoders, a biased IMU, four FSR cells.

:class:`SensorModel` turns one exact sample of :meth:`MujocoPlant.sensors
<walking_mpc.physics.plant.MujocoPlant.sensors>` into what a NAO reports; all randomness
comes from the ``numpy.random.Generator`` it is given (per-episode calibration errors are
drawn at construction, white noise and bias random walks at each sample).

- **Joint encoders**: q_m = s round((q + n) / s), n ~ N(0, sigma_q^2), s = 2 pi / 2^bits.
  NAO's joint position sensors are magnetic rotary encoders (MRE) of 12 bits per turn on the
  joint axis (Aldebaran, "NAO - Motors": 4096 values per turn, about 0.1 deg), so
  s = 2 pi / 4096 = 0.088 deg; sigma_q = 0.1 deg (issue 20's NAO-like figure).
- **IMU** (torso; the accelerometer position of the Aldebaran "Inertial unit" page, the site
  ``imu`` of :mod:`walking_mpc.physics.model`): gyro and accelerometer each with white noise,
  a constant bias drawn per episode and a bias random walk, b+ = b + sigma_w sqrt(dt) n.
  Aldebaran gives ranges (~500 deg/s, ~2 g) and, for V4, precisions of 5 % (gyro) and 1 %
  (accelerometer, of ~2 g: 0.2 m/s^2); the V5/V6 pages give no precision. The white noise,
  0.01 rad/s and 0.05 m/s^2, is issue 20's figure for the gyro and a consumer MEMS figure at
  100 Hz for the accelerometer; the biases (0.01 rad/s, 0.05 m/s^2 per axis after the
  start-up calibration) and their walks are assumptions of that class of MEMS sensors, not
  NAO data. The **attitude the board reports** (Aldebaran: "AngleX/AngleY", computed on the
  inertial board from its accelerometer and gyro) is modelled as the true roll and pitch plus
  a constant offset drawn per episode (sigma ``attitude_offset``) and white noise
  (``attitude_noise`` 0.5 deg, issue 20's figure), and a yaw that drifts with the gyro bias.
- **FSR**: four cells per foot at the NAO FSR centres (ankle frame, Aldebaran "FSRs" page /
  the NAO H25 V5 URDF, :data:`FSR_POSITIONS`). The foot's contact wrench (normal force F and
  CoP p, exact from MuJoCo) is shared by the cells as the rigid sole plate on four supports
  does in the least-norm sense: f = A^+ (F, F p_x, F p_y) with the rows of A (1, x_i, y_i);
  a cell cannot pull, so f is clipped at 0 (a CoP outside the cells' hull is reported on its
  border), and at ``fsr_range`` (Aldebaran: working range 0-25 N). Each cell then has a gain
  error (sigma ``fsr_gain_error``, per episode), an offset (``fsr_offset``, per episode; the
  tare) and white noise sigma ``fsr_noise`` + ``fsr_noise_relative`` f. Aldebaran warns that
  the summed foot weight is "not accurate enough to be meaningful"; 10 % gain and 1 N offset
  are issue 20's figures.
- **Delays** (``sensing_delay``, ``actuation_delay``): applied by the loop
  (:func:`walking_mpc.physics.walk.run_physics`), at the plant's time step. NAO's DCM runs at
  100 Hz: one 10 ms cycle each way is the default.

``noise_scale`` multiplies every noise, bias and calibration sigma (not the quantisation, the
saturation or the delays). :meth:`SensorParams.ideal` is the loop before these models: exact
encoders and IMU, the exact whole-sole CoP, no delay.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace

import numpy as np

from ..params import ParamGroup, param
from .plant import FootPressure, Sensors

SIDES = ('left', 'right')
FSR_MODELS = ('cells', 'exact')
# NAO H25 V5 FSR centres (x, y) [m] in the ankle frame (= sole frame x, y), order FL, FR, RL,
# RR (fact sheet frames LFsrFL .. RFsrRR; Aldebaran "FSRs" page, ros-naoqi V5 URDF)
FSR_POSITIONS = {
    'left': np.array([[0.07025, 0.0299], [0.07025, -0.0231], [-0.03025, 0.0299],
                      [-0.02965, -0.0191]]),
    'right': np.array([[0.07025, 0.0231], [0.07025, -0.0299], [-0.03025, 0.0191],
                       [-0.02965, -0.0299]]),
}
DEG = math.pi / 180.0


@dataclass(frozen=True)
class SensorParams(ParamGroup):
    """NAO's sensors: noise, biases, calibration errors, resolution, delays (module doc)."""

    noise_scale: float = param(1.0, 'Factor on every noise, bias and calibration sigma', '',
                               0.0, 100.0)
    encoder_bits: int = param(12, 'Encoder resolution per turn (MRE, 12 bits; 0: exact)',
                              'bit', 0, 32)
    encoder_noise: float = param(0.1 * DEG, 'Encoder white noise sigma', 'rad', 0.0, 0.1)
    gyro_noise: float = param(0.01, 'Gyro white noise sigma per sample', 'rad/s', 0.0, 10.0)
    gyro_bias: float = param(0.01, 'Gyro constant bias sigma per axis (per episode)', 'rad/s',
                             0.0, 10.0)
    gyro_bias_walk: float = param(1e-4, 'Gyro bias random walk', 'rad/s/sqrt(s)', 0.0, 1.0)
    accel_noise: float = param(0.05, 'Accelerometer white noise sigma per sample', 'm/s^2',
                               0.0, 10.0)
    accel_bias: float = param(0.05, 'Accelerometer constant bias sigma per axis (per '
                              'episode)', 'm/s^2', 0.0, 10.0)
    accel_bias_walk: float = param(1e-3, 'Accelerometer bias random walk', 'm/s^2/sqrt(s)',
                                   0.0, 1.0)
    attitude_noise: float = param(0.5 * DEG, 'White noise sigma of the roll/pitch the IMU '
                                  'board reports', 'rad', 0.0, 0.5)
    attitude_offset: float = param(0.2 * DEG, 'Constant offset sigma of the board roll/pitch '
                                   '(per episode)', 'rad', 0.0, 0.5)
    fsr_model: str = param('cells', 'Foot pressure: four NAO cells, or the exact whole-sole '
                           'CoP', '', choices=FSR_MODELS)
    fsr_noise: float = param(0.5, 'FSR cell white noise sigma', 'N', 0.0, 100.0)
    fsr_noise_relative: float = param(0.05, 'FSR cell white noise sigma per newton of load',
                                      '', 0.0, 10.0)
    fsr_gain_error: float = param(0.1, 'FSR cell gain error sigma (per episode)', '', 0.0, 1.0)
    fsr_offset: float = param(1.0, 'FSR cell offset sigma (per episode)', 'N', 0.0, 100.0)
    fsr_range: float = param(25.0, 'FSR cell saturation (0: none)', 'N', 0.0, 1e4)
    sensing_delay: float = param(0.01, 'Age of the sensor sample the controller gets', 's',
                                 0.0, 1.0)
    actuation_delay: float = param(0.01, 'Time from a joint target to its effect on the servo',
                                   's', 0.0, 1.0)

    @classmethod
    def ideal(cls) -> 'SensorParams':
        """Exact sensors and no delay: the loop before these models."""
        return cls(noise_scale=0.0, encoder_bits=0, fsr_model='exact', fsr_range=0.0,
                   sensing_delay=0.0, actuation_delay=0.0)

    def scaled(self, k: float) -> 'SensorParams':
        """Return these sensors with every noise sigma multiplied by ``k`` (``noise_scale``)."""
        return replace(self, noise_scale=self.noise_scale * k)

    @property
    def is_ideal(self) -> bool:
        """Every sample passes through unchanged."""
        return (self.noise_scale == 0.0 and self.encoder_bits == 0
                and self.fsr_model == 'exact')

    @property
    def encoder_step(self) -> float:
        """Quantisation step 2 pi / 2^bits [rad] (0: exact)."""
        return 0.0 if self.encoder_bits == 0 else 2.0 * math.pi / 2 ** self.encoder_bits

    def sigma(self, name: str) -> float:
        """Return the field ``name`` times ``noise_scale`` (the sigma in force)."""
        return self.noise_scale * getattr(self, name)


def cell_share(positions: np.ndarray) -> np.ndarray:
    """Least-norm map (k, 3) from (F, F p_x, F p_y) to the forces of cells at ``positions``."""
    return np.linalg.pinv(np.vstack([np.ones(len(positions)), positions.T]))


#: :func:`cell_share` of each foot's :data:`FSR_POSITIONS`, computed once from those constants
#: (invariant: equal to ``cell_share(FSR_POSITIONS[side])``; test_physics_sensors checks it).
FSR_SHARE = {side: cell_share(pos) for side, pos in FSR_POSITIONS.items()}


def fsr_cells(force: float, cop: np.ndarray, positions: np.ndarray,
              saturation: float = 0.0, share: np.ndarray | None = None) -> np.ndarray:
    """
    Share a foot's normal force on its cells: least-norm f with sum f = F, sum f r = F p.

    :param force: Normal force F [N].
    :param cop: CoP p (2,) [m] in the sole (ankle) frame.
    :param positions: Cell centres (k, 2) [m], same frame.
    :param saturation: Largest cell reading [N] (0: none).
    :param share: ``cell_share(positions)`` when the caller has it (e.g. :data:`FSR_SHARE`).
    :return: (k,) cell forces [N], clipped to [0, saturation].
    """
    share = cell_share(positions) if share is None else share
    f = share.dot(force * np.array([1.0, cop[0], cop[1]]))
    f = np.maximum(f, 0.0)
    if saturation > 0.0:
        f = np.minimum(f, saturation)
    return f


def cells_cop(cells: np.ndarray, positions: np.ndarray) -> tuple[float, np.ndarray]:
    """Total force [N] and force-weighted mean (2,) [m] of the cells (zeros without load)."""
    w = np.maximum(np.asarray(cells, dtype=float), 0.0)
    # sum on Python floats: np.sum adds fewer than 8 entries in order from 0, as sum() does
    total = float(sum(w.tolist())) if w.ndim == 1 and len(w) < 8 else float(np.sum(w))
    if total <= 1e-9:
        return 0.0, np.zeros(2)
    return total, w.dot(positions) / total


def quat_to_rpy(q: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw (R = Rz Ry Rx) of a quaternion (x, y, z, w)."""
    x, y, z, w = q.tolist() if isinstance(q, np.ndarray) else q     # floats: faster math
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def rpy_to_quat(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Quaternion (x, y, z, w) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


class SensorModel:
    """
    NAO's sensors on exact samples (see the module docstring).

    :param params: :class:`SensorParams`.
    :param rng: The generator of every draw (calibration now, noise at each sample).
    :param n_joints: Number of encoders.
    """

    def __init__(self, params: SensorParams, rng: np.random.Generator, n_joints: int):
        params.validate()
        self.params = p = params
        self.rng = rng
        self.n = n_joints
        self.gyro_bias = rng.normal(0.0, 1.0, 3) * p.sigma('gyro_bias')
        self.accel_bias = rng.normal(0.0, 1.0, 3) * p.sigma('accel_bias')
        self.attitude_offset = rng.normal(0.0, 1.0, 2) * p.sigma('attitude_offset')
        self.fsr_gain = {s: 1.0 + rng.normal(0.0, 1.0, 4) * p.sigma('fsr_gain_error')
                         for s in SIDES}
        self.fsr_offset = {s: rng.normal(0.0, 1.0, 4) * p.sigma('fsr_offset') for s in SIDES}
        self._yaw_drift = 0.0
        self._time = None
        # constants of measure(): the sigmas in force, the bias walks' k sigma_w
        self._ideal, self._exact_fsr = p.is_ideal, p.fsr_model == 'exact'
        self._step = p.encoder_step
        k = p.noise_scale
        self._walks = (k * p.gyro_bias_walk, k * p.accel_bias_walk)
        self._sigma = {name: p.sigma(name) for name in (
            'encoder_noise', 'gyro_noise', 'accel_noise', 'attitude_noise', 'fsr_noise',
            'fsr_noise_relative')}
        self._fsr_gain = np.concatenate([self.fsr_gain[s] for s in SIDES])      # (8,)
        self._fsr_offset = np.concatenate([self.fsr_offset[s] for s in SIDES])

    def measure(self, exact: Sensors) -> Sensors:
        """
        Return what NAO reports for the exact sample ``exact`` (draws from the generator).

        Both feet's cells are processed as one (8,) array (elementwise: the same values as
        per foot); the scalar steps run on Python floats.
        """
        p = self.params
        if self._ideal:
            return exact
        dt = 0.0 if self._time is None else max(exact.time - self._time, 0.0)
        self._time = exact.time
        sg = self._sigma
        z = self.rng.standard_normal(self.n + 22)      # one draw for the whole sample
        if dt > 0.0:                                    # the biases walk
            root = math.sqrt(dt)
            self.gyro_bias = self.gyro_bias + z[:3] * (self._walks[0] * root)
            self.accel_bias = self.accel_bias + z[3:6] * (self._walks[1] * root)
        q = exact.encoders + z[22:] * sg['encoder_noise']
        step = self._step
        if step > 0.0:
            q = step * np.round(q / step)
        gyro = exact.gyro + self.gyro_bias + z[6:9] * sg['gyro_noise']
        acc = exact.accelerometer + self.accel_bias + z[9:12] * sg['accel_noise']
        roll, pitch, yaw = quat_to_rpy(exact.imu_quat)
        self._yaw_drift += dt * float(self.gyro_bias[2])
        s_att = sg['attitude_noise']
        z12, z13 = z[12:14].tolist()
        o0, o1 = self.attitude_offset.tolist()
        quat = rpy_to_quat(roll + o0 + z12 * s_att, pitch + o1 + z13 * s_att,
                           yaw + self._yaw_drift)
        if self._exact_fsr:
            return Sensors(exact.time, q, quat, gyro, acc, dict(exact.feet), None)
        fl, fr = exact.feet['left'], exact.feet['right']
        f = np.concatenate([fsr_cells(fl.force, fl.cop, FSR_POSITIONS['left'], p.fsr_range,
                                      FSR_SHARE['left']),
                            fsr_cells(fr.force, fr.cop, FSR_POSITIONS['right'], p.fsr_range,
                                      FSR_SHARE['right'])])
        sigma = sg['fsr_noise'] + sg['fsr_noise_relative'] * f
        m = self._fsr_gain * f + self._fsr_offset + z[14:22] * sigma
        m = np.maximum(m, 0.0)
        if p.fsr_range > 0.0:
            m = np.minimum(m, p.fsr_range)
        cells = {'left': m[:4], 'right': m[4:]}
        feet = {s: FootPressure(*cells_cop(cells[s], FSR_POSITIONS[s])) for s in SIDES}
        return Sensors(exact.time, q, quat, gyro, acc, feet, cells)


class DelayLine:
    """
    Sensing and actuation delays, at the plant's time step, for one control period at a time.

    A delay d = m dt + r h (dt the control period, h the plant time step, 0 <= r < dt / h).
    Actuation: the servo reference is the undelayed one (the joint targets ramped linearly over
    each period) shifted by d_a; within a period it has a kink r_a steps in, where the plant
    step is split. Sensing: the sample is taken r_s steps before the end of the period (the
    step split there too) and handed to the controller m_s periods later. With no delay this
    is one plant step per period and the sample at its end, as without this class.

    :param params: :class:`SensorParams` (``sensing_delay``, ``actuation_delay``).
    :param dt: Control period [s].
    :param timestep: Plant time step [s].
    :param targets: Joint targets the servos hold at the start (n,).
    :param sample: The sensor sample the controller has at the start.
    """

    def __init__(self, params: SensorParams, dt: float, timestep: float, targets: np.ndarray,
                 sample):
        self.h = timestep
        self.n = n = max(1, int(round(dt / timestep)))
        self.m_s, self.r_s = divmod(int(round(params.sensing_delay / timestep)), n)
        self.m_a, self.r_a = divmod(int(round(params.actuation_delay / timestep)), n)
        targets = np.asarray(targets, dtype=float)
        self.targets = deque([targets] * (self.m_a + 2), maxlen=self.m_a + 2)
        self.samples = deque([sample] * (self.m_s + 1), maxlen=self.m_s + 1)
        self.current = targets.copy()       # servo reference at the start of the period
        self.points = sorted({self.r_a, n - self.r_s, n} - {0})

    def _reference(self, i: int, start: np.ndarray) -> np.ndarray:
        a, b = self.targets[0], self.targets[1]
        if i <= self.r_a:
            return start + (i / self.r_a) * (a - start)
        if i - self.r_a == self.n:
            return b
        return a + ((i - self.r_a) / self.n) * (b - a)

    def advance(self, plant, targets: np.ndarray, measure):
        """
        Step ``plant`` one control period with the new joint ``targets``.

        :param measure: Sensor model: exact sample -> measured sample.
        :return: The sample the controller gets at the end of the period.
        """
        self.targets.append(np.asarray(targets, dtype=float))
        start, done = self.current, 0
        for i in self.points:
            ref = self._reference(i, start)
            plant.step((i - done) * self.h, ref)
            done = i
            if i == self.n - self.r_s:
                self.samples.append(measure(plant.sensors()))
        self.current = ref
        return self.samples[0]


__all__ = ['SensorParams', 'SensorModel', 'DelayLine', 'FSR_POSITIONS', 'FSR_SHARE', 'cell_share',
           'fsr_cells', 'cells_cop',
           'quat_to_rpy', 'rpy_to_quat', 'FSR_MODELS']
