# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
ROS 2 node ``nao_controller``: the plan follower below the generator, on a NAO's nao_lola topics.

The follower is :class:`walking_mpc.physics.controller.PlanFollower`, what ``walking-mpc
physics`` and ``mujoco_simulator`` (``controller: true``) run between the MPC's plan and the
servos: the DCM stabilizer (a CoM offset from the DCM error through CoM admittance, and the
servo-sag estimate), the feet in contact held at their measured (anchored) poses, the swing
foot from the footsteps, and the whole-body IK. This node converts messages and keeps the
clock.

Inputs: ``com_trajectory`` and ``footsteps/actual`` (trajectory_msgs/MultiDOFJointTrajectory
from ``walking_pattern_generator``) and the robot's estimate. The stabilizer needs the
stance-foot anchors, the contacts and the filter's external-force state besides the CoM state
of ``com_state``, so the node runs its own instance of the estimator ``nao_estimator`` runs
(:class:`~walking_mpc.physics.state_estimator.StateEstimator`, the same parameters) on the same
nao_lola sensor samples (``sensors/*``, :class:`walking_mpc.nodes.nao_sensors.LolaSampler`).

Outputs: ``effectors/joint_positions`` (nao_lola_command_msgs/JointPositions, the 23 LoLA body
joints in LoLA order, RHipYawPitch folded into LHipYawPitch), one per sensor sample, computed
from it: the LoLA cycle (100 Hz in ``mujoco_simulator``, 83 Hz on a NAO V6), as a LoLA client
answers each sensor packet; a timer would act on the sample before the last one whenever it
fires before the sample is taken; ``effectors/joint_stiffnesses``
(nao_lola_command_msgs/JointStiffnesses): ``stiffness`` on every commanded joint once the
first sensor sample has arrived (activation), 0 when the node is destroyed (shutdown: the
servos released); ``/diagnostics`` at 10 Hz.

Before the first plan the robot holds the initial posture of the IK (standing on the initial
feet; the robot is expected to stand there, as after a stand motion). A ``com_trajectory``
older than ``plan_timeout`` (ROS time) starts the safe stop
(:func:`walking_mpc.ik.stale_plan.stop_following`: the CoM comes to rest over the feet, the swing
in progress ends on its target, no new step; WARN ``plan stale: safe stop``); a fresh plan ends
it. An IK failure holds the last command (counted, WARN).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import math
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from trajectory_msgs.msg import MultiDOFJointTrajectory

from walking_mpc.exceptions import ConfigError, WalkingMpcError
from walking_mpc.ik.model import load_robot
from walking_mpc.ik.solver import WholeBodyIk
from walking_mpc.ik.stale_plan import stop_following
from walking_mpc.nodes import ros_params, spin_node
from walking_mpc.nodes.input_gate import InputGate, WARN_PERIOD
from walking_mpc.nodes.msgs import nao as nao_msgs
from walking_mpc.nodes.msgs.com import com_plan_from_msg
from walking_mpc.nodes.msgs.diagnostics import DiagnosticsBuffer, OK, WARN
from walking_mpc.nodes.msgs.footsteps import steps_from_msg
from walking_mpc.nodes.nao_estimator import initial_soles
from walking_mpc.nodes.nao_sensors import JOINTS, LOLA_SIGMA_COP, LolaSampler, READINGS
from walking_mpc.params import GaitParams, ParamGroup, param, WalkingConfig
from walking_mpc.physics.controller import PlanFollower
from walking_mpc.physics.estimator import EstimatorParams
from walking_mpc.physics.stabilizer import StabilizerParams
from walking_mpc.physics.state_estimator import EstimatedRobot, StateEstimator

NODE_NAME = 'nao_controller'
DIAGNOSTICS_PERIOD = 0.1    # [s]


@dataclass(frozen=True)
class NaoControllerParams(ParamGroup):
    """Parameters of ``nao_controller``; the stabilizer's and estimator's are groups."""

    stiffness: float = param(1.0, 'Stiffness of every commanded joint from activation', '',
                             0.0, 1.0, read_only=True)
    plan_horizon: float = param(0.3, 'com_trajectory kept, checked and executed up to this '
                                'time after its first point', 's', 0.1, 10.0, positive=True,
                                read_only=True)
    plan_timeout: float = param(1.0, 'A com_trajectory older than this is out of date: safe '
                                'stop; 0 = never', 's', 0.0, 60.0)
    stop_zmp_bounds: tuple = param((0.04, 0.015, 0.02, 0.015), 'Safe stop: ZMP rectangle of a '
                                   'foot (front, left, back, right) around its sole point',
                                   'm', 0.0, 0.5)
    double_support_duration: float = param(0.2, 'Double support after each touch-down '
                                           '(gait.double_support_duration)', 's', 0.0, 10.0,
                                           read_only=True)
    step_height: float = param(0.02, 'Swing foot apex height (gait.step_height)', 'm', 0.0,
                               0.2, read_only=True)
    sample_period: float = param(0.01, 'Period of the sensor samples: the filters\' and the '
                                 'controller\'s dt (LoLA: 0.012 s on a NAO V6, 0.01 s in '
                                 'mujoco_simulator)', 's', 0.001, 0.1, read_only=True,
                                 positive=True)
    max_age: float = param(0.05, 'A sample needs every reading received within this before '
                           'its joint positions', 's', 0.001, 10.0, positive=True)
    calibration_samples: int = param(50, 'estimator.attitude filter: standing samples that '
                                     'calibrate the gyro bias and attitude before the first '
                                     'estimate (as nao_estimator)', '', 1, 100000,
                                     read_only=True)
    initial_com: tuple = param((0.0, 0.0), 'Midpoint (x, y) of the initial feet, world', 'm',
                               -1000.0, 1000.0, read_only=True)
    step_width: float = param(0.1, 'Lateral distance of the initial feet', 'm', 0.01, 1.0,
                              read_only=True)
    frame_id: str = param('world', 'World frame of the plans', read_only=True)

    def _validate_cross(self) -> None:
        if len(self.initial_com) != 2:
            raise ConfigError('initial_com', self.initial_com, 'needs exactly (x, y)')
        if len(self.stop_zmp_bounds) != 4:
            raise ConfigError('stop_zmp_bounds', self.stop_zmp_bounds,
                              'needs (front, left, back, right)')


def specs() -> list[ros_params.Spec]:
    """Parameter specifications: node, ``stabilizer.*``, ``estimator.*``, ``lipm``."""
    groups = [('', NaoControllerParams()), ('stabilizer.', StabilizerParams()),
              ('estimator.', EstimatorParams(sigma_cop=LOLA_SIGMA_COP))]
    out = []
    for prefix, d in groups:
        cls = type(d)
        out += [(prefix + f.name, getattr(d, f.name), dict(f.metadata))
                for f in dataclasses.fields(cls)]
    return out + ros_params.group_specs('lipm')


#: The parameters the node declares (its README table: :mod:`walking_mpc.tools.param_docs`).
SPECS: list[ros_params.Spec] = specs()


def split_values(values: dict[str, Any]):
    """Return (node, stabilizer, estimator, lipm) parameters (validated)."""
    def group(prefix):
        return {k[len(prefix):]: v for k, v in values.items() if k.startswith(prefix)}
    node = NaoControllerParams.from_dict({k: v for k, v in values.items() if '.' not in k})
    stab = StabilizerParams.from_dict(group('stabilizer.'))
    est = EstimatorParams.from_dict(group('estimator.'))
    lipm = WalkingConfig.from_flat({k: v for k, v in values.items()
                                    if k.startswith('lipm.')}).lipm
    return node, stab, est, lipm


class NaoController(Node):
    """Plan + estimate in, nao_lola joint positions out (see the module docstring)."""

    def __init__(self, **kwargs: Any):
        """
        Declare the parameters, import the nao_lola types, build the follower, the interfaces.

        :param kwargs: Forwarded to ``rclpy.node.Node``.
        :raises ConfigError: If a parameter breaks a rule.
        :raises walking_mpc.tools.interfaces.InterfacesError: If the nao_lola types are
            neither installed nor built.
        """
        super().__init__(NODE_NAME, **kwargs)
        self._specs = specs()
        ros_params.declare_specs(self, self._specs)
        self.params, stab, est, self.lipm = split_values(ros_params.read_values(self,
                                                                                self._specs))
        self.add_on_set_parameters_callback(self.on_set_parameters)
        p = self.params
        self.types = types = nao_msgs.types()
        self.robot = load_robot('nao')
        self.joint_map = nao_msgs.LolaJointMap(self.robot.joint_names)
        soles = initial_soles(p.initial_com, p.step_width)
        self.core = StateEstimator(self.robot, est, soles, 'right', p.sample_period, self.lipm,
                                   p.calibration_samples)
        self.ik = WholeBodyIk(self.robot)
        self.q0 = self.ik.initialize(np.array([*p.initial_com, self.lipm.com_height]),
                                     soles['left'], soles['right'], 0.0).q
        self.dt = p.sample_period
        gait = GaitParams().replace(double_support_duration=p.double_support_duration,
                                    step_height=p.step_height)
        self.follower = PlanFollower(EstimatedRobot(self.robot, self.ik, self.core, soles,
                                                    self.lipm), gait, self.dt, stab)
        self.inputs = InputGate(p.frame_id, None, self.get_logger(),
                                (JOINTS, *READINGS, 'com_trajectory', 'footsteps/actual'),
                                ordered=False)
        self.sampler = LolaSampler(self, types, self.joint_map, self.inputs, self.on_sample,
                                   p.max_age)
        self.outputs = {
            'effectors/joint_positions': self.create_publisher(
                types.JointPositionsCommand, 'effectors/joint_positions', 10),
            'effectors/joint_stiffnesses': self.create_publisher(
                types.JointStiffnessesCommand, 'effectors/joint_stiffnesses', 10),
            '/diagnostics': self.create_publisher(DiagnosticArray, '/diagnostics', 10),
        }
        self.create_subscription(MultiDOFJointTrajectory, 'com_trajectory',
                                 self.on_com_trajectory, 1)
        self.create_subscription(MultiDOFJointTrajectory, 'footsteps/actual',
                                 self.on_footsteps, 1)
        self.active = False
        self.targets = self.q0[7:].copy()
        self.commands = 0
        self.ik_failures = 0
        self.safe_stops = 0
        self._commanded = False         # a command ran since the last sample (after_step)
        self._jerk = None               # the plan's jerk over the last commanded period
        self._plan_stamp: float | None = None
        self._stopping = ''
        self._notice = ''
        self._last_diagnostics = -math.inf
        self._diagnostics = DiagnosticsBuffer(f'{NODE_NAME}: follower', hardware_id='nao')

    def on_set_parameters(self, parameters) -> SetParametersResult:
        try:
            node, _, _, _ = split_values(ros_params.proposed_values(self, self._specs,
                                                                    parameters))
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.params = node
        self.sampler.max_age = node.max_age
        return SetParametersResult(successful=True)

    @property
    def dropped(self) -> dict[str, int]:
        """Dropped messages per input topic."""
        return self.inputs.dropped

    # ---------------------------------------------------------------- inputs
    def on_com_trajectory(self, msg: MultiDOFJointTrajectory) -> None:
        now = self.get_clock().now().nanoseconds
        stamp = self.inputs.accept('com_trajectory', msg.header, now, aged=False)
        if stamp is None:
            return
        try:
            plan = com_plan_from_msg(msg, horizon=self.params.plan_horizon)
        except WalkingMpcError as exc:
            self.inputs.drop('com_trajectory', str(exc))
            return
        self.follower.set_plan(com_plan=plan)
        self._plan_stamp = stamp * 1e-9
        self._stopping = ''             # a fresh plan ends the safe stop

    def on_footsteps(self, msg: MultiDOFJointTrajectory) -> None:
        now = self.get_clock().now().nanoseconds
        if self.inputs.accept('footsteps/actual', msg.header, now, aged=False) is None:
            return
        try:
            steps = steps_from_msg(msg)
        except WalkingMpcError as exc:
            self.inputs.drop('footsteps/actual', str(exc))
            return
        if not self._stopping:          # the safe stop takes no new step
            self.follower.set_plan(steps=steps)

    def on_sample(self, sample, t_ns: int) -> None:
        """One LoLA cycle: estimate from the sample, then answer it with the joint command."""
        if self.core.collect(sample):       # attitude filter: calibrating, standing
            pass
        elif not self.core.started:
            self.core.start(sample)
        else:
            plan = self.follower.com_plan
            acc = None if plan is None else plan.sample(t_ns * 1e-9).acceleration[:2]
            self.core.update(sample, self._jerk if self._commanded else None, acc)
        if self._commanded:
            self.follower.after_step()      # the servo-sag estimate, from the new estimate
            self._commanded = False
        if not self.active:
            self._set_stiffness(self.params.stiffness)
            self.active = True
        self._command(t_ns * 1e-9)

    def _command(self, now: float) -> None:
        if self.follower.ready and self.core.started:
            self._check_stale(now)
            try:
                self.targets, self._jerk = self.follower.command(now)
                self._commanded = True
            except WalkingMpcError as exc:    # refused plan: hold the last command
                self.ik_failures += 1
                self.get_logger().warning(f'controller: {exc}', throttle_duration_sec=WARN_PERIOD)
        indexes, positions = self.joint_map.command(self.targets)
        self.outputs['effectors/joint_positions'].publish(
            self.types.JointPositionsCommand(indexes=indexes, positions=positions))
        self.commands += 1
        self._publish_diagnostics(now)

    def _check_stale(self, now: float) -> None:
        timeout = self.params.plan_timeout
        if (timeout <= 0.0 or self._stopping or self._plan_stamp is None
                or now - self._plan_stamp <= timeout):
            return
        t = self._plan_stamp + timeout if now - self._plan_stamp < timeout + 0.5 else now
        plan, keep = stop_following(self.follower.com_plan, self.follower.scheduler.steps, t,
                                    self.params.double_support_duration,
                                    self.params.stop_zmp_bounds, self.lipm.gravity)
        self.follower.set_plan(com_plan=plan, steps=keep)
        self.safe_stops += 1
        self._stopping = (f'plan stale: {now - self._plan_stamp:.3f} s old > plan_timeout '
                          f'{timeout} s: safe stop')
        self._notice = self._stopping
        self.get_logger().warning(self._stopping)

    def _set_stiffness(self, value: float) -> None:
        indexes = [int(i) for i in self.joint_map.indexes]
        self.outputs['effectors/joint_stiffnesses'].publish(self.types.JointStiffnessesCommand(
            indexes=indexes, stiffnesses=[float(value)] * len(indexes)))

    def _publish_diagnostics(self, now: float) -> None:
        if now - self._last_diagnostics < DIAGNOSTICS_PERIOD - 1e-9 and not self._notice:
            return
        self._last_diagnostics = now
        level, message = OK, 'following' if self.follower.ready else 'standing: no plan yet'
        if self._notice:
            level, message, self._notice = WARN, self._notice, ''
        elif self._stopping:
            level, message = WARN, 'plan stale: safe stop'
        values = {'commands': self.commands, 'ik_failures': self.ik_failures,
                  'safe_stops': self.safe_stops, 'safe_stop': bool(self._stopping),
                  'samples': self.sampler.samples, **self.inputs.values()}
        self.outputs['/diagnostics'].publish(self._diagnostics.fill(
            self.get_clock().now().nanoseconds, level, message, values))

    def destroy_node(self) -> None:
        """Release the servos (stiffness 0) if activated, then destroy the node."""
        if self.active:
            try:
                self._set_stiffness(0.0)
            except Exception:       # noqa: B902 -- the context is already shut down
                self.get_logger().error('could not release the stiffness: context shut down')
            self.active = False
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    """
    Run the ``nao_controller`` node until shutdown.

    :param args: ROS command-line arguments (default ``sys.argv``).
    """
    spin_node(NaoController, args)


if __name__ == '__main__':
    main()
