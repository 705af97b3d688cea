# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The estimator of one sensor sample at a time: kinematics, attitude filter, LIPM filter.

:class:`StateEstimator` is the sequence of :func:`walking_mpc.physics.walk.run_physics`'s
control period after the plant step, packaged for the callers that get their samples from
outside: the MuJoCo runner (:class:`walking_mpc.physics.runner.PlantRunner`, the core of
``mujoco_simulator``) and the ``nao_estimator`` node (a NAO's sensors). For each sample:

1. the attitude, when ``EstimatorParams.attitude`` is ``'filter'``: the
   :class:`~walking_mpc.physics.estimator.AttitudeFilter` (gyro + accelerometer, the stance
   leg's kinematic tilt, the plan's CoM acceleration as the torso's known acceleration),
   else the IMU board's roll and pitch (``Sensors.imu_quat``);
2. :class:`~walking_mpc.physics.estimator.KinematicEstimator`: CoM, sole poses, contacts and
   the FSR ZMP;
3. :class:`~walking_mpc.physics.estimator.LipmFilter`: predicted with the plan's jerk over the
   period (zero without a plan), corrected with the kinematic CoM and the FSR ZMP.

No ROS here.
"""
from __future__ import annotations

import numpy as np

from ..ik.model import RobotModel
from ..params import LipmParams
from .estimator import AttitudeFilter, EstimatorParams, KinematicEstimate, KinematicEstimator, \
    LipmFilter
from .plant import Sensors


class StateEstimator:
    """
    Attitude + kinematics + LIPM filter on samples (see the module docstring).

    :param robot: Pinocchio model (its ``data`` is used).
    :param params: :class:`EstimatorParams`.
    :param soles: Initial sole poses {side: pin.SE3}, world.
    :param stance: Initial anchor side.
    :param period: Sample period dt [s] of the filters.
    :param lipm: c_z and g of the LIPM filter.
    :param calibration_samples: With the attitude filter: the first this many samples given
        to :meth:`collect` calibrate it (the robot standing still), as ``run_physics``'s
        ``calibration_duration``; 0: :meth:`calibrate` is called by the caller.
    """

    def __init__(self, robot: RobotModel, params: EstimatorParams, soles: dict,
                 stance: str = 'right', period: float = 0.01, lipm: LipmParams | None = None,
                 calibration_samples: int = 0):
        lipm = lipm or LipmParams()
        self.params = params
        self.period = period
        self.kinematics = KinematicEstimator(robot, params, soles, stance)
        self.filter = LipmFilter(period, lipm.com_height, lipm.gravity, params)
        self.attitude = None if params.attitude == 'board' else \
            AttitudeFilter(params, lipm.gravity)
        self.last: KinematicEstimate | None = None
        self.samples = 0
        self.calibration_samples = int(calibration_samples)
        #: standing samples collected for the calibration (None: calibrated or not needed)
        self.calibration: list[Sensors] | None = \
            [] if self.attitude is not None and self.calibration_samples > 0 else None

    @property
    def calibrating(self) -> bool:
        """Return whether the attitude filter still collects its standing samples."""
        return self.calibration is not None

    def collect(self, sample: Sensors) -> bool:
        """
        Take a sample for the calibration while it lasts; return whether it still does.

        The ``calibration_samples``-th sample calibrates the filter (:meth:`calibrate`) and is
        the first to estimate from (False); the ones before are only collected (True: the
        robot stands still meanwhile, no estimate).
        """
        if self.calibration is None:
            return False
        self.calibration.append(sample)
        if len(self.calibration) < self.calibration_samples:
            return True
        self.calibrate(self.calibration)
        self.calibration = None
        return False

    @property
    def started(self) -> bool:
        """Return whether :meth:`start` has run."""
        return self.last is not None

    def calibrate(self, samples: list[Sensors]) -> None:
        """Start the attitude filter from samples of the robot at rest (no-op for 'board')."""
        if self.attitude is not None and samples:
            self.attitude.calibrate(np.array([s.gyro for s in samples]),
                                    np.array([s.accelerometer for s in samples]),
                                    samples[-1].imu_quat)

    def start(self, sample: Sensors) -> KinematicEstimate:
        """Estimate from the first sample and start the filter there, at rest."""
        est = self.kinematics.update(sample, None if self.attitude is None
                                     else self.attitude.quaternion)
        state = np.zeros((3, 2))
        state[0] = est.com[:2]
        self.filter.reset(state)
        self.last = est
        self.samples = 1
        return est

    def update(self, sample: Sensors, jerk: np.ndarray | None = None,
               acceleration: np.ndarray | None = None) -> KinematicEstimate:
        """
        One period: attitude, kinematics, filter (see the module docstring).

        :param jerk: The plan's CoM jerk (2,) over the period (None: zero).
        :param acceleration: The plan's CoM acceleration (2,) (the attitude filter's known
            torso acceleration; None: zero).
        :return: The kinematic estimate; the filtered state is :attr:`state`.
        """
        if self.last is None:
            return self.start(sample)
        est = self.kinematics.update(sample, self._attitude_source(sample, acceleration))
        self.filter.predict(np.zeros(2) if jerk is None else np.asarray(jerk, dtype=float))
        self.filter.correct(est.com, est.zmp)
        self.last = est
        self.samples += 1
        return est

    def _attitude_source(self, sample: Sensors, acceleration):
        """None (the board's attitude), or R_kin -> the attitude filter's quaternion."""
        if self.attitude is None:
            return None
        acc = np.zeros(2) if acceleration is None else np.asarray(acceleration, dtype=float)
        att, dt = self.attitude, self.period
        return lambda R_kin: att.update(dt, sample.gyro, sample.accelerometer, acc, R_kin)

    @property
    def state(self) -> np.ndarray:
        """Return the filtered CoM estimate (3, 2): rows c, c', c''."""
        return self.filter.state

    @property
    def force(self) -> np.ndarray:
        """Return the estimated external force per unit mass (2,) [m/s^2]."""
        return self.filter.force


class EstimatedRobot:
    """
    What :class:`~walking_mpc.physics.controller.PlanFollower` reads of a plant, from estimates.

    The follower works on a :class:`~walking_mpc.physics.runner.PlantRunner` (``ik``, ``soles``,
    ``lipm``, ``estimator.anchor``, ``filter``, ``last_estimate``); on a robot these come from a
    :class:`StateEstimator` fed with the robot's samples (``nao_controller``).

    :param robot: The model.
    :param ik: The :class:`~walking_mpc.ik.solver.WholeBodyIk` the follower solves with.
    :param estimator: The :class:`StateEstimator` (started).
    :param soles: Initial sole poses {side: pin.SE3}, world (the scheduler's start).
    :param lipm: c_z, g.
    """

    def __init__(self, robot: RobotModel, ik, estimator: StateEstimator, soles: dict,
                 lipm: LipmParams):
        self.robot = robot
        self.ik = ik
        self.state_estimator = estimator
        self.estimator = estimator.kinematics
        self.filter = estimator.filter
        self.soles = soles
        self.lipm = lipm

    @property
    def last_estimate(self) -> KinematicEstimate | None:
        """Return the last kinematic estimate."""
        return self.state_estimator.last


__all__ = ['EstimatedRobot', 'StateEstimator']
