# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
ROS 2 node ``nao_estimator``: a NAO's nao_lola sensor topics in, the generator's estimate out.

The estimator is :class:`walking_mpc.physics.state_estimator.StateEstimator`, the class
``mujoco_simulator``'s plant runner uses (stance-foot kinematics from the encoders and the
IMU, the FSR ZMP, the LIPM Kalman filter with an external-force state; the attitude filter
with ``estimator.attitude: filter``); this node converts messages and keeps the clock.

Inputs (:class:`walking_mpc.nodes.nao_sensors.LolaSampler`): ``sensors/joint_positions``,
``sensors/accelerometer``, ``sensors/gyroscope``, ``sensors/angle``, ``sensors/fsr``
(nao_lola_sensor_msgs); each ``sensors/joint_positions`` is one sample, stamped with its
reception time (nao_lola's messages have no header). ``com_trajectory`` (optional,
trajectory_msgs/MultiDOFJointTrajectory from ``walking_pattern_generator``): its jerk drives
the filter's prediction, its acceleration the attitude filter's known torso acceleration
(without a plan both are zero).

Outputs, stamped with the sample's time: ``odom`` (nav_msgs/Odometry, ``odom_frame`` ->
``base_frame``: the walking odometry of the stance feet, :mod:`walking_mpc.odometry`) and its
transform on ``/tf`` (when tf2_msgs is installed; ``publish_odometry`` turns both off),
``com_state`` (nav_msgs/Odometry: CoM position at
``lipm.com_height``, velocity), ``zmp_measured`` (geometry_msgs/PointStamped, the FSR ZMP; not
published while no foot is loaded) and ``/diagnostics`` at 10 Hz (samples, drops with their
reasons, stance foot, contacts, external force, calibration).

With ``estimator.attitude: filter`` the first ``calibration_samples`` samples calibrate the
gyro bias and the attitude (the robot standing still); nothing is published meanwhile
(WARN ``calibrating``). The robot starts on its two feet at ``initial_com`` +- half
``step_width``, the right foot the stance foot: where ``walking_pattern_generator`` starts.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from trajectory_msgs.msg import MultiDOFJointTrajectory

from walking_mpc.exceptions import ConfigError, WalkingMpcError
from walking_mpc.ik.model import load_robot
from walking_mpc.ik.swing import xyzyaw_to_pose
from walking_mpc.nodes import ros_params, spin_node
from walking_mpc.nodes.input_gate import InputGate
from walking_mpc.nodes.msgs import nao as nao_msgs
from walking_mpc.nodes.msgs import odometry as odometry_msgs
from walking_mpc.nodes.msgs.com import (com_plan_from_msg, fill_com_odometry, fill_point,
                                        jerk_plan_from_msg)
from walking_mpc.nodes.msgs.diagnostics import DiagnosticsBuffer, OK, WARN
from walking_mpc.nodes.nao_sensors import JOINTS, LOLA_SIGMA_COP, LolaSampler, READINGS
from walking_mpc.nodes.msgs.odometry import tf_message_type
from walking_mpc.odometry import FootprintOdometry
from walking_mpc.params import ParamGroup, param, WalkingConfig
from walking_mpc.physics.estimator import EstimatorParams
from walking_mpc.physics.state_estimator import StateEstimator

NODE_NAME = 'nao_estimator'
DIAGNOSTICS_PERIOD = 0.1    # [s]


@dataclass(frozen=True)
class NaoEstimatorParams(ParamGroup):
    """Parameters of the ``nao_estimator`` node; the estimator's are the ``estimator`` group."""

    sample_period: float = param(0.01, 'Period of the sensor samples: the filters\' dt (LoLA: '
                                 '0.012 s on a NAO V6, 0.01 s in mujoco_simulator)', 's',
                                 0.001, 0.1, read_only=True, positive=True)
    max_age: float = param(0.05, 'A sample needs every reading (accelerometer, gyroscope, '
                           'angle, fsr) received within this before its joint positions', 's',
                           0.001, 10.0, positive=True)
    calibration_samples: int = param(50, 'estimator.attitude filter: standing samples that '
                                     'calibrate the gyro bias and attitude before the first '
                                     'estimate', '', 1, 100000, read_only=True)
    initial_com: tuple = param((0.0, 0.0), 'Midpoint (x, y) of the initial feet, world', 'm',
                               -1000.0, 1000.0, read_only=True)
    step_width: float = param(0.1, 'Lateral distance of the initial feet (gait.step_width)',
                              'm', 0.01, 1.0, read_only=True)
    plan_horizon: float = param(0.3, 'com_trajectory: the part read (its tail may diverge in '
                                'walks that recover)', 's', 0.1, 10.0, positive=True,
                                read_only=True)
    frame_id: str = param('world', 'World frame of com_trajectory and the outputs',
                          read_only=True)
    publish_odometry: bool = param(True, 'Publish the walking odometry (odom, nav_msgs/'
                                   'Odometry) and its /tf transform (when tf2_msgs is '
                                   'installed)', read_only=True)
    odom_frame: str = param('odom', 'Odometry frame: the world frame of the estimate under '
                            'this name (REP 105)', read_only=True)
    base_frame: str = param('base_footprint', 'Child frame of the odometry: the base on the '
                            'ground, yaw only (REP 120)', read_only=True)

    def _validate_cross(self) -> None:
        if len(self.initial_com) != 2:
            raise ConfigError('initial_com', self.initial_com, 'needs exactly (x, y)')
        for name in ('frame_id', 'odom_frame', 'base_frame'):
            if not getattr(self, name):
                raise ConfigError(name, getattr(self, name), 'must not be empty')


def specs() -> list[ros_params.Spec]:
    """Parameter specifications: the node's fields, ``estimator.*``, then the ``lipm`` group."""
    node, est = NaoEstimatorParams(), EstimatorParams(sigma_cop=LOLA_SIGMA_COP)
    return ([(f.name, getattr(node, f.name), dict(f.metadata))
             for f in dataclasses.fields(NaoEstimatorParams)]
            + [(f'estimator.{f.name}', getattr(est, f.name), dict(f.metadata))
               for f in dataclasses.fields(EstimatorParams)]
            + ros_params.group_specs('lipm'))


#: The parameters the node declares (its README table: :mod:`walking_mpc.tools.param_docs`).
SPECS: list[ros_params.Spec] = specs()


def split_values(values: dict[str, Any]):
    """Return (node, estimator, lipm) parameters of ``{ros name: value}`` (validated)."""
    node = NaoEstimatorParams.from_dict({k: v for k, v in values.items() if '.' not in k})
    est = EstimatorParams.from_dict({k[10:]: v for k, v in values.items()
                                     if k.startswith('estimator.')})
    lipm = WalkingConfig.from_flat({k: v for k, v in values.items()
                                    if k.startswith('lipm.')}).lipm
    return node, est, lipm


def initial_soles(center, step_width: float) -> dict:
    """Return the two initial sole poses {side: pin.SE3} around ``center`` (x, y), yaw 0."""
    x, y, w = float(center[0]), float(center[1]), 0.5 * step_width
    return {'left': xyzyaw_to_pose(np.array([x, y + w, 0.0, 0.0])),
            'right': xyzyaw_to_pose(np.array([x, y - w, 0.0, 0.0]))}


class NaoEstimator(Node):
    """nao_lola sensors in, ``com_state`` and ``zmp_measured`` out (see the module docstring)."""

    def __init__(self, **kwargs: Any):
        """
        Declare the parameters, import the nao_lola types, create the estimator and interfaces.

        :param kwargs: Forwarded to ``rclpy.node.Node`` (``context``, ``parameter_overrides``).
        :raises ConfigError: If a parameter breaks a rule.
        :raises walking_mpc.tools.interfaces.InterfacesError: If the nao_lola types are
            neither installed nor built.
        """
        super().__init__(NODE_NAME, **kwargs)
        self._specs = specs()
        ros_params.declare_specs(self, self._specs)
        self.params, est, self.lipm = split_values(ros_params.read_values(self, self._specs))
        self.add_on_set_parameters_callback(self.on_set_parameters)
        types = nao_msgs.types()
        p = self.params
        self.robot = load_robot('nao')
        self.core = StateEstimator(self.robot, est, initial_soles(p.initial_com, p.step_width),
                                   'right', p.sample_period, self.lipm, p.calibration_samples)
        self.inputs = InputGate(p.frame_id, None, self.get_logger(),
                                (JOINTS, *READINGS, 'com_trajectory'), ordered=False)
        self.sampler = LolaSampler(self, types, nao_msgs.LolaJointMap(self.robot.joint_names),
                                   self.inputs, self.on_sample, p.max_age)
        self._jerk_plan = None
        self._com_plan = None
        self._last_sample_ns = None
        self.irregular = 0              # samples whose gap differs from sample_period by > 50 %
        self._last_diagnostics = -math.inf
        self._drops_reported = 0
        self.outputs = {
            'com_state': self.create_publisher(Odometry, 'com_state', 10),
            'zmp_measured': self.create_publisher(PointStamped, 'zmp_measured', 10),
            '/diagnostics': self.create_publisher(DiagnosticArray, '/diagnostics', 10),
        }
        self.odometry = FootprintOdometry()
        self._tf_type = tf_message_type() if p.publish_odometry else None
        if p.publish_odometry:
            self.outputs['odom'] = self.create_publisher(Odometry, 'odom', 10)
        if self._tf_type is not None:
            self.outputs['/tf'] = self.create_publisher(self._tf_type, '/tf', 100)
        self._walk_odom = Odometry()
        self.create_subscription(MultiDOFJointTrajectory, 'com_trajectory',
                                 self.on_com_trajectory, 1)
        self._odom, self._zmp = Odometry(), PointStamped()
        self._diagnostics = DiagnosticsBuffer(f'{NODE_NAME}: estimate', hardware_id='nao')

    def on_set_parameters(self, parameters) -> SetParametersResult:
        try:
            values = ros_params.proposed_values(self, self._specs, parameters)
            node, _, _ = split_values(values)
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.params = node
        self.sampler.max_age = node.max_age
        return SetParametersResult(successful=True)

    @property
    def dropped(self) -> dict[str, int]:
        """Dropped messages per input topic."""
        return self.inputs.dropped

    def on_com_trajectory(self, msg: MultiDOFJointTrajectory) -> None:
        now = self.get_clock().now().nanoseconds
        if self.inputs.accept('com_trajectory', msg.header, now, aged=False) is None:
            return
        try:
            jerk = jerk_plan_from_msg(msg)
            com = com_plan_from_msg(msg, horizon=self.params.plan_horizon)
        except WalkingMpcError as exc:
            self.inputs.drop('com_trajectory', str(exc))
            return
        self._jerk_plan, self._com_plan = jerk, com

    def on_sample(self, sample, t_ns: int) -> None:
        last, self._last_sample_ns = self._last_sample_ns, t_ns
        if last is not None and abs((t_ns - last) * 1e-9 - self.params.sample_period) > \
                0.5 * self.params.sample_period:
            self.irregular += 1
        if self.core.collect(sample):           # attitude filter: calibrate first
            self._publish_diagnostics(t_ns, WARN, 'calibrating: the robot must stand still')
            return
        jerk = acc = None
        if self._jerk_plan is not None:
            jerk = self._jerk_plan.jerk_at(t_ns - 0.5 * self.params.sample_period * 1e9)
            acc = self._com_plan.sample(t_ns * 1e-9).acceleration[:2]
        est = self.core.update(sample, jerk, acc)
        p = self.params
        frame = p.frame_id
        self.outputs['com_state'].publish(fill_com_odometry(
            self._odom, t_ns, frame, self.core.state, self.lipm.com_height))
        if est.zmp is not None:
            self.outputs['zmp_measured'].publish(fill_point(self._zmp, t_ns, frame, est.zmp))
        if 'odom' in self.outputs:      # the stance feet's kinematic odometry
            odom = odometry_msgs.fill_odometry(self._walk_odom, t_ns, p.odom_frame,
                                               p.base_frame, *self.odometry.update(est.q, t_ns))
            self.outputs['odom'].publish(odom)
            if self._tf_type is not None:
                self.outputs['/tf'].publish(self._tf_type(
                    transforms=[odometry_msgs.transform(odom)]))
        self._publish_diagnostics(t_ns, OK if est.zmp is not None else WARN,
                                  'estimating' if est.zmp is not None else 'no foot loaded')

    def _publish_diagnostics(self, t_ns: int, level, message: str) -> None:
        t = t_ns * 1e-9
        if t - self._last_diagnostics < DIAGNOSTICS_PERIOD - 1e-9:
            return
        self._last_diagnostics = t
        est = self.core.last
        values = {'samples': self.sampler.samples, 'irregular_samples': self.irregular,
                  'odometry.tf': ('off' if not self.params.publish_odometry else 'published'
                                  if self._tf_type is not None else
                                  'not published: tf2_msgs is not installed'),
                  'calibrating': self.core.calibrating, **self.inputs.values()}
        if est is not None:
            force = self.core.force
            values.update({'stance': est.stance, 'contact.left': bool(est.contacts['left']),
                           'contact.right': bool(est.contacts['right']),
                           'stance_switches': self.core.kinematics.switches,
                           'external_force': float(np.hypot(force[0], force[1]))})
        drops = sum(self.inputs.dropped.values())
        if drops > self._drops_reported:        # drops since the last diagnostics
            level = max(level, WARN)
            message = f'{message}; dropped {drops - self._drops_reported} input(s)'
        self._drops_reported = drops
        self.outputs['/diagnostics'].publish(self._diagnostics.fill(t_ns, level, message,
                                                                    values))


def main(args: list[str] | None = None) -> None:
    """
    Run the ``nao_estimator`` node until shutdown.

    :param args: ROS command-line arguments (default ``sys.argv``).
    """
    spin_node(NaoEstimator, args)


if __name__ == '__main__':
    main()
