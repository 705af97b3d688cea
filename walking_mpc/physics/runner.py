# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The MuJoCo plant with its estimator, stepped by joint targets: the core of ``mujoco_simulator``.

:class:`PlantRunner` owns a :class:`~walking_mpc.physics.plant.MujocoPlant` standing on the two
initial feet and the :class:`~walking_mpc.physics.state_estimator.StateEstimator` (the
:class:`~walking_mpc.physics.estimator.KinematicEstimator` and the
:class:`~walking_mpc.physics.estimator.LipmFilter`; the ``nao_estimator`` node runs the same
class on a robot's samples). ``advance(duration, targets, jerk,
force)`` ramps the servos to the joint targets over ``duration``, applies the force on the
torso, reads the sensors and updates the estimate (predicted with the jerk of the plan the
caller knows, zero without one). It returns what a robot publishes: joint angles and
velocities, IMU, the estimated CoM state and the measured ZMP. No ROS here.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ik.model import load_robot
from ..ik.solver import WholeBodyIk
from ..ik.swing import xyzyaw_to_pose
from ..params import GaitParams, LipmParams
from .estimator import EstimatorParams
from .model import PlantParams
from .plant import MujocoPlant, Sensors
from .state_estimator import StateEstimator


@dataclass
class PlantOutput:
    """One sample after :meth:`PlantRunner.advance` (world frame for the estimate)."""

    time: float                 # [s] simulated time since the start
    sensors: Sensors
    joint_velocities: np.ndarray   # (n,) [rad/s], Pinocchio order (encoder differences)
    com_state: np.ndarray       # (3, 2) estimated c, c', c''
    com_height: float           # [m] estimated CoM height (kinematics)
    zmp: np.ndarray | None      # (2,) FSR ZMP
    fallen: bool


class PlantRunner:
    """
    NAO in MuJoCo standing on two feet, stepped by joint targets (see the module docstring).

    :param lipm: LIPM parameters (c_z, g of the filter).
    :param gait: Gait (step width of the initial feet).
    :param plant_params: :class:`PlantParams`.
    :param estimator_params: :class:`EstimatorParams`.
    :param filter_period: Period of the estimator [s] (the expected ``advance`` duration).
    :param initial_com: (x, y) [m] midpoint of the initial feet.
    :param settle_duration: Standing time [s] before the estimator starts and time 0 (the
        servos holding the initial posture, as ``run_physics``'s ``settle_duration``).
    """

    def __init__(self, lipm: LipmParams | None = None, gait: GaitParams | None = None,
                 plant_params: PlantParams | None = None,
                 estimator_params: EstimatorParams | None = None,
                 filter_period: float = 0.01, initial_com=(0.0, 0.0),
                 settle_duration: float = 0.0):
        self.lipm = lipm or LipmParams()
        gait = gait or GaitParams()
        self.robot = load_robot('nao')
        w = gait.step_width / 2.0
        x0, y0 = float(initial_com[0]), float(initial_com[1])
        soles = {'left': xyzyaw_to_pose(np.array([x0, y0 + w, 0.0, 0.0])),
                 'right': xyzyaw_to_pose(np.array([x0, y0 - w, 0.0, 0.0]))}
        self.soles = soles          # initial sole poses (world)
        self.ik = ik = WholeBodyIk(self.robot)
        self.q0 = ik.initialize(np.array([x0, y0, self.lipm.com_height]), soles['left'],
                                soles['right'], 0.0).q
        self.joint_names = list(self.robot.joint_names)
        self.plant = MujocoPlant(self.joint_names, plant_params)
        self.plant.reset(self.q0)
        if settle_duration > 0.0:
            self.plant.step(settle_duration)
        est = estimator_params or EstimatorParams()
        self.state_estimator = StateEstimator(self.robot, est, soles, 'right', filter_period,
                                              self.lipm)
        self.estimator = self.state_estimator.kinematics
        self.filter = self.state_estimator.filter
        self._last = self.state_estimator.start(self.plant.sensors())
        self._encoders = self.plant.sensors().encoders
        self.t0 = self.plant.time
        #: None, or a callable (plant, targets) that steps the plant one ``filter_period`` in
        #: place of ``plant.step`` (:class:`walking_mpc.physics.sensors.DelayLine`'s ``advance``)
        self.stepper = None

    @property
    def last_estimate(self):
        """The last :class:`~walking_mpc.physics.estimator.KinematicEstimate`."""
        return self._last

    @property
    def initial_targets(self) -> np.ndarray:
        """Joint angles (n,) of the initial posture (hold these before any target arrives)."""
        return self.q0[7:].copy()

    def advance(self, duration: float, targets: np.ndarray | None = None,
                jerk: np.ndarray | None = None, force: np.ndarray | None = None) -> PlantOutput:
        """
        Step the plant ``duration`` [s] and update the estimate.

        :param targets: Joint targets (n,) [rad] reached at the end (ramped); None holds.
        :param jerk: Plan jerk (2,) over the step for the filter's prediction (default 0).
        :param force: Force (3,) [N] on the torso during the step (default none).
        :return: :class:`PlantOutput`.
        """
        self.plant.set_push(np.zeros(3) if force is None else np.asarray(force, dtype=float))
        if self.stepper is None or targets is None:
            self.plant.step(duration, targets)
        else:                       # e.g. the sensing and actuation delays of a sensor model
            self.stepper(self.plant, targets)
        sensors = self.plant.sensors()
        est = self.state_estimator.update(sensors, jerk)
        velocities = (sensors.encoders - self._encoders) / duration
        self._encoders = sensors.encoders
        self._last = est
        return PlantOutput(self.plant.time - self.t0, sensors, velocities, self.filter.state,
                           float(est.com[2]), est.zmp, self.plant.fallen)
