# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
ROS 2 node ``whole_body_ik``: CoM plan and footsteps in, NAO joint targets out.

Inputs (frame ``frame_id``; times are ``header.stamp + time_from_start``):

- ``com_trajectory`` (trajectory_msgs/MultiDOFJointTrajectory, joint ``com``): point j holds
  the CoM position (transforms[0].translation, z = c_z), velocity (velocities[0].linear) and
  acceleration (accelerations[0].linear); the jerk is constant between points, so the node
  samples the exact cubic (:class:`walking_mpc.ik.com_plan.CubicComPlan`).
- ``footsteps/actual`` (trajectory_msgs/MultiDOFJointTrajectory): one point per step;
  ``joint_names[i]`` in {``left_sole``, ``right_sole``} is the side of step i,
  ``points[i].transforms[0]`` its sole pose and ``time_from_start`` its touch-down time. The
  double support after a touch-down lasts ``double_support_duration``; the swing foot follows
  :class:`walking_mpc.ik.swing.SoleScheduler`, re-planned mid-swing when a landing moves.

Outputs, every 1 / ``control_rate`` seconds: ``joint_targets`` (sensor_msgs/JointState, the 24
revolute NAO joints in model order, RHipYawPitch equal to LHipYawPitch; the LHand/RHand
pseudo-joints are not commanded; positions [rad], velocities [rad/s]) and, at 10 Hz,
``/diagnostics``
(diagnostic_msgs/DiagnosticArray: tracking errors, active limits, IK status and timing).

Sole-pose interface (parameter ``interop_sole_poses``, default true), the ros-sports walk
engine's and ``nao_ik``'s topics and types: input ``motion/sole_poses``
(biped_interfaces/SolePoses: ``l_sole``, ``r_sole``, each the sole pose relative to the torso
frame of the robot, the free-flyer root; no header: its time is its reception), output
``effectors/joint_positions`` (nao_lola_command_msgs/JointPositions: ``indexes`` in LoLA order,
``positions`` [rad] of the 23 LoLA body joints, RHipYawPitch folded into LHipYawPitch, no
hands; :mod:`walking_mpc.nodes.msgs.nao`), one per input message. It is the same QP
(:meth:`walking_mpc.ik.solver.WholeBodyIk.solve_in_base`) with the base pinned at the torso
frame and no CoM task, on its own solver instance (its own warm start). The first message, or
one more than ``MAX_SOLE_POSES_GAP`` after the previous one, is solved without velocity
bounds; later ones bound the joint motion by the velocity limits over the time between them
(1 / ``control_rate`` when it does not increase). The types come from the installed
ros-sports packages or from ``walking-mpc interfaces build``; without either the interface is
off, and ``/diagnostics`` says so (WARN, ``interop``).

Bad messages (non-finite values, wrong frame, empty or inconsistent, more than ``max_points``
points, beyond the plausibility bounds of :func:`walking_mpc.lipm.check_state`: positions
1e4 m, velocities 100 m/s, accelerations 1e4 m/s^2) are dropped with a throttled warning; the
last good message stays in use. Targets farther apart than ``ik.max_target_spread`` are
refused by the IK (a failure, the last command held), and a configuration that is not finite
is never kept: the IK starts again from the nominal posture. The IK never raises out of the tick:
an unreachable target is clamped and reported, a malformed target (``WalkingMpcError``) holds
the last command and counts a failure.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import pinocchio as pin
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import MultiDOFJointTrajectory

from walking_mpc.exceptions import ConfigError, StateError, WalkingMpcError
from walking_mpc.geometry import mean_angle
from walking_mpc.ik.com_plan import CubicComPlan
from walking_mpc.ik.model import load_robot, ROBOTS
from walking_mpc.ik.rate_limit import JointRateLimiter
from walking_mpc.ik.stale_plan import stop_following
from walking_mpc.ik.solver import IkParams, STATUS_CONVERGED, STATUS_SOLVER_FAILED, WholeBodyIk
from walking_mpc.ik.swing import SoleScheduler
from walking_mpc.nodes import ros_params, spin_node
from walking_mpc.nodes.input_gate import InputGate, WARN_PERIOD
from walking_mpc.nodes.msgs import com as com_msgs
from walking_mpc.nodes.msgs import footsteps as footstep_msgs
from walking_mpc.nodes.msgs import nao as nao_msgs
from walking_mpc.nodes.msgs.diagnostics import DiagnosticsBuffer, ERROR, OK, WARN
from walking_mpc.nodes.msgs.time import fill_stamp
from walking_mpc.params import LipmParams, ParamGroup, param

GRAVITY = LipmParams().gravity     # [m/s^2] of the safe stop's LIPM
NODE_NAME = 'whole_body_ik'
DIAGNOSTICS_PERIOD = 0.1   # [s]
SIDES = footstep_msgs.SIDES_OF
MAX_SOLE_POSES_GAP = 1.0   # [s] a longer gap between sole_poses restarts without velocity bounds


@dataclass(frozen=True)
class IkNodeParams(ParamGroup):
    """Parameters of the IK node itself; the IK weights are the ``ik.*`` group."""

    robot: str = param('nao', 'Robot model', choices=tuple(sorted(ROBOTS)), read_only=True)
    control_rate: float = param(100.0, 'Rate of the IK ticks and joint_targets', 'Hz', 1.0,
                                1000.0, read_only=True, positive=True)
    double_support_duration: float = param(0.2, 'Double support after each touch-down', 's',
                                           0.0, 10.0)
    step_height: float = param(0.02, 'Swing foot apex height above the ground', 'm', 0.0, 0.2)
    min_replan_duration: float = param(0.05, 'No swing re-planning closer than this to '
                                       'touch-down', 's', 0.0, 1.0)
    frame_id: str = param('world', 'World frame of the inputs', read_only=True)
    interop_sole_poses: bool = param(True, 'motion/sole_poses (biped_interfaces/SolePoses, '
                                     'torso frame) -> effectors/joint_positions '
                                     '(nao_lola_command_msgs/JointPositions): ros-sports walk '
                                     'and nao_lola', read_only=True)
    plan_horizon: float = param(0.3, 'com_trajectory kept, checked and executed up to this '
                                'time after its first point (the preview\'s tail may diverge '
                                'in walks that recover)', 's', 0.1, 10.0, positive=True,
                                read_only=True)
    max_points: int = param(10000, 'Most points accepted in a com_trajectory or '
                            'footsteps/actual message; a larger one is refused', '', 1,
                            1000000)
    joint_ramp_time: float = param(0.03, 'joint_targets: time from rest to the URDF velocity '
                                   'limit (acceleration limit v_max / this; a stall is caught '
                                   'up smoothly)', 's', 0.001, 10.0, read_only=True,
                                   positive=True)
    plan_timeout: float = param(1.0, 'A com_trajectory older than this is out of date: safe '
                                'stop (the swing ends on its target, no new step, the CoM comes '
                                'to rest over the feet); 0 = never', 's', 0.0, 60.0)
    stop_zmp_bounds: tuple = param((0.04, 0.015, 0.02, 0.015), 'Safe stop: ZMP rectangle of a '
                                   'foot (front, left, back, right) around its sole point',
                                   'm', 0.0, 0.5)
    stall_warning: float = param(0.05, 'A gap of ROS time between two ticks longer than this is '
                                 'a stall (WARN); the joint targets restart from rest', 's',
                                 0.001, 60.0, positive=True)

    def _validate_cross(self) -> None:
        if not self.frame_id:
            raise ConfigError('frame_id', self.frame_id, 'must not be empty')
        if len(self.stop_zmp_bounds) != 4:
            raise ConfigError('stop_zmp_bounds', self.stop_zmp_bounds,
                              'needs (front, left, back, right)')


#: Where the node's ``ik.*`` defaults differ from :class:`IkParams`'s (the core's, which
#: ``walking-mpc physics`` and MuJoCo's plan follower use): the upper-body posture task holds
#: the arms and head, so that the joint targets do not swing them at their velocity limits
#: (after a 0.3-1 s stall the largest step went 0.16-0.25 rad, the wrists, -> 0.063 rad, a leg
#: at its limit: test/test_ik_stall.py). The MuJoCo controller keeps 0: with its sensor noise
#: and model error the arms' motion helps it balance (the first 13 nominal campaign episodes:
#: 3 walks fewer with the task).
IK_NODE_DEFAULTS = {'upper_body_posture_weight': 1e-3}


def ik_node_specs() -> list[ros_params.Spec]:
    """
    Parameter specifications: the node fields, then ``ik.<field>`` of :class:`IkParams`.

    :return: ``[(name, default, metadata)]``.
    """
    node = IkNodeParams()
    ik = IkParams().replace(**IK_NODE_DEFAULTS)
    return ([(f.name, getattr(node, f.name), dict(f.metadata))
             for f in dataclasses.fields(IkNodeParams)]
            + [(f'ik.{f.name}', getattr(ik, f.name), dict(f.metadata))
               for f in dataclasses.fields(IkParams)])


#: The parameters the node declares (its README table: :mod:`walking_mpc.tools.param_docs`).
SPECS: list[ros_params.Spec] = ik_node_specs()


def split_values(values: dict[str, Any]) -> tuple[IkNodeParams, IkParams]:
    """
    Build both validated dataclasses from ``{ros name: value}``.

    :raises ConfigError: If a value breaks a rule.
    """
    node = IkNodeParams.from_dict({k: v for k, v in values.items() if '.' not in k})
    ik = IkParams.from_dict({k[3:]: v for k, v in values.items() if k.startswith('ik.')})
    return node, ik


class WholeBodyIkNode(Node):
    """Whole-body IK in the loop: CoM plan and footsteps in, joint targets out."""

    def __init__(self, **kwargs: Any):
        """
        Declare the parameters, load the robot, create the interfaces and the timer.

        :param kwargs: Forwarded to ``rclpy.node.Node`` (``context``, ``parameter_overrides``).
        :raises ConfigError: If the parameters break a validation rule.
        """
        super().__init__(NODE_NAME, **kwargs)
        self._specs = ik_node_specs()
        ros_params.declare_specs(self, self._specs)
        self._params, ik_params = split_values(ros_params.read_values(self, self._specs))

        self.robot = load_robot(self._params.robot)
        self.ik = WholeBodyIk(self.robot, ik_params)
        self.scheduler = SoleScheduler(self._params.double_support_duration,
                                       self._params.step_height,
                                       self._params.min_replan_duration)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._com_plan: CubicComPlan | None = None
        self._have_steps = False
        self.last_result = None
        log = self.get_logger()
        self.inputs = InputGate(self._params.frame_id, None, log,
                                ('com_trajectory', 'footsteps/actual'), ordered=False)
        self.interop_ik: WholeBodyIk | None = None
        self.last_interop_result = None
        self._last_sole_poses_stamp: int | None = None      # [ns]
        self.failures = 0
        self._last_diagnostics = -math.inf

        self.outputs = {
            'joint_targets': self.create_publisher(JointState, 'joint_targets', 10),
            '/diagnostics': self.create_publisher(DiagnosticArray, '/diagnostics', 10),
        }
        self.create_subscription(MultiDOFJointTrajectory, 'com_trajectory',
                                 self._on_com_trajectory, 1)
        self.create_subscription(MultiDOFJointTrajectory, 'footsteps/actual',
                                 self._on_footsteps, 1)
        self._joint_msg = JointState()
        self._joint_msg.name = list(self.robot.joint_names)
        self._diagnostics = DiagnosticsBuffer(f'{NODE_NAME}: tracking',
                                              hardware_id=self.robot.name)
        # ros-sports: sole poses in the torso frame, no header (the reception time)
        self.interop_inputs = InputGate(None, None, log, ('motion/sole_poses',), ordered=False)
        self.interop_off = ''           # why the interop is off though asked for
        if self._params.interop_sole_poses:
            try:
                self._nao = nao_msgs.types()
            except WalkingMpcError as exc:
                self.interop_off = f'interop_sole_poses off: {exc}'
                log.warning(self.interop_off)
            else:
                self.interop_ik = WholeBodyIk(self.robot, ik_params)
                self.lola = nao_msgs.LolaJointMap(self.robot.joint_names)
                self.outputs['effectors/joint_positions'] = self.create_publisher(
                    self._nao.JointPositionsCommand, 'effectors/joint_positions', 10)
                self.create_subscription(self._nao.SolePoses, 'motion/sole_poses',
                                         self._on_sole_poses, 1)
        self.dt = 1.0 / self._params.control_rate
        v_max = np.asarray(self.robot.model.velocityLimit, dtype=float)[6:]
        self.limiter = JointRateLimiter(v_max * ik_params.velocity_scale, self.dt,
                                        self._params.joint_ramp_time)
        self.stalls = 0
        self.last_stall = 0.0           # [s]
        self._plan_stamp: float | None = None   # [s] stamp of the last com_trajectory
        self._stopping = ''             # why the safe stop runs ('' = following the plan)
        self.safe_stops = 0
        self._last_tick: float | None = None
        self._notice = ''
        self._timer = self.create_timer(self.dt, self._on_tick)

    @property
    def com_plan(self) -> CubicComPlan | None:
        """The CoM plan in force (None before the first ``com_trajectory``; a test seam)."""
        return self._com_plan

    @property
    def dropped(self) -> dict[str, int]:
        """Dropped messages of the walking inputs (``com_trajectory``, ``footsteps/actual``)."""
        return self.inputs.dropped

    @property
    def interop_dropped(self) -> dict[str, int]:
        """Dropped ``motion/sole_poses`` messages (kept apart from :attr:`dropped`)."""
        return self.interop_inputs.dropped

    # ------------------------------------------------------------------ parameters
    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        try:
            values = ros_params.proposed_values(self, self._specs, parameters)
            node_params, ik_params = split_values(values)
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.ik.set_params(ik_params)
        if self.interop_ik is not None:
            self.interop_ik.set_params(ik_params)
        self.scheduler.double_support_duration = node_params.double_support_duration
        self.scheduler.step_height = node_params.step_height
        self.scheduler.min_replan_duration = node_params.min_replan_duration
        self._params = node_params
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------------ inputs
    def _on_com_trajectory(self, msg: MultiDOFJointTrajectory) -> None:
        now = self.get_clock().now().nanoseconds
        if self.inputs.accept('com_trajectory', msg.header, now, aged=False) is None:
            return
        try:
            self._com_plan = com_msgs.com_plan_from_msg(msg, None, self._params.max_points,
                                                        self._params.plan_horizon)
        except StateError as exc:
            self.inputs.drop('com_trajectory', str(exc))
            return
        self._plan_stamp = now * 1e-9 if msg.header.stamp.sec == 0 else (
            msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
        self._stopping = ''             # a fresh plan ends the safe stop

    def _on_footsteps(self, msg: MultiDOFJointTrajectory) -> None:
        now = self.get_clock().now().nanoseconds
        if self.inputs.accept('footsteps/actual', msg.header, now, aged=False) is None:
            return
        try:
            steps = footstep_msgs.steps_from_msg(msg, None, self._params.max_points)
        except WalkingMpcError as exc:
            self.inputs.drop('footsteps/actual', str(exc))
            return
        self.scheduler.set_steps(steps)
        self._have_steps = True

    def _on_sole_poses(self, msg) -> None:
        gate = self.interop_inputs
        stamp = self.get_clock().now().nanoseconds     # SolePoses has no header
        try:
            left, right = footstep_msgs.sole_poses_from_poses((msg.l_sole, msg.r_sole))
        except StateError as exc:
            gate.drop('motion/sole_poses', str(exc))
            return
        last = self._last_sole_poses_stamp
        if last is None or (stamp - last) * 1e-9 > MAX_SOLE_POSES_GAP:
            dt = None
        elif stamp > last:
            dt = (stamp - last) * 1e-9
        else:
            dt = self.dt
        try:
            res = self.interop_ik.solve_in_base(left, right, dt)
        except StateError as exc:          # refused input (plausibility bounds)
            gate.drop('motion/sole_poses', str(exc))
            return
        except WalkingMpcError as exc:
            self.failures += 1
            self.get_logger().warning(f'sole_poses IK failed: {exc}',
                                      throttle_duration_sec=WARN_PERIOD)
            return
        if res.status == STATUS_SOLVER_FAILED:
            self.failures += 1
            self.get_logger().warning('sole_poses IK QP failed: holding the last command',
                                      throttle_duration_sec=WARN_PERIOD)
        self._last_sole_poses_stamp = stamp
        self.last_interop_result = res
        indexes, positions = self.lola.command(res.q[7:])
        self.outputs['effectors/joint_positions'].publish(
            self._nao.JointPositionsCommand(indexes=indexes, positions=positions))

    # ------------------------------------------------------------------ tick
    def _initial_soles(self) -> dict:
        if self.ik.q is not None:
            d = self.robot.data
            pin.framesForwardKinematics(self.robot.model, d, self.ik.q)
            return {'left': pin.SE3(d.oMf[self.robot.left_sole_id]),
                    'right': pin.SE3(d.oMf[self.robot.right_sole_id])}
        out = {}
        for step in self.scheduler.steps:
            out.setdefault(step.side, step.pose)
        return out

    def _on_tick(self) -> None:
        now = self.get_clock().now().nanoseconds * 1e-9
        gap = 0.0 if self._last_tick is None else now - self._last_tick
        self._last_tick = now
        if gap > self._params.stall_warning or gap < 0.0:
            self.stalls += 1
            self.last_stall = gap
            self.limiter.stop()         # the servos held the last target: from rest again
            self._notice = (f'stalled {gap:.3f} s (> stall_warning '
                            f'{self._params.stall_warning} s): joint targets caught up '
                            'within the velocity and acceleration limits')
            self.get_logger().warning(self._notice)
        if self._com_plan is None or not self._have_steps:
            self._publish_diagnostics(now, None, 'waiting for com_trajectory and footsteps')
            return
        initial = self._initial_soles()
        if set(initial) != {'left', 'right'}:
            self._publish_diagnostics(now, None, 'footsteps name only one side')
            return
        self._check_stale(now)
        com = self._com_plan.sample(now)
        soles = self.scheduler.sample(now, initial)
        left, right = soles['left'][0], soles['right'][0]
        yaw = mean_angle(_yaw(left), _yaw(right))
        try:
            res = self.ik.solve(com.position, left, right, yaw, self.dt)
        except WalkingMpcError as exc:
            self.failures += 1
            self.get_logger().warning(f'IK tick failed: {exc}', throttle_duration_sec=WARN_PERIOD)
            self._publish_diagnostics(now, self.last_result, f'failed: {exc}')
            return
        if res.status == STATUS_SOLVER_FAILED:
            self.failures += 1
            self.get_logger().warning('IK QP failed: holding the last command',
                                      throttle_duration_sec=WARN_PERIOD)
        self.last_result = res
        msg = self._joint_msg
        fill_stamp(msg.header.stamp, self.get_clock().now().nanoseconds)
        q = self.limiter(res.q[7:]) if len(self.limiter.v_max) == len(res.q) - 7 else res.q[7:]
        msg.position = q.tolist()
        msg.velocity = (self.limiter.v.tolist() if self.limiter.v is not None
                        and len(self.limiter.v) == len(q) else res.velocity[6:].tolist())
        self.outputs['joint_targets'].publish(msg)
        self._publish_diagnostics(now, res, 'stale CoM plan' if com.stale else res.status)

    def _check_stale(self, now: float) -> None:
        """Replace a stale plan by the safe stop (:mod:`walking_mpc.safe_stop`)."""
        timeout = self._params.plan_timeout
        if (timeout <= 0.0 or self._stopping or self._plan_stamp is None
                or now - self._plan_stamp <= timeout):
            return
        t = self._plan_stamp + timeout if now - self._plan_stamp < timeout + 0.5 else now
        self._com_plan, keep = stop_following(self._com_plan, self.scheduler.steps, t,
                                              self._params.double_support_duration,
                                              self._params.stop_zmp_bounds, GRAVITY)
        if keep is not None:        # no new step: the swing in progress ends on its target
            self.scheduler.set_steps(keep)
        self.safe_stops += 1
        self._stopping = (f'plan stale: {now - self._plan_stamp:.3f} s old > plan_timeout '
                          f'{timeout} s: safe stop')
        self._notice = self._stopping
        self.get_logger().warning(self._stopping)

    def _publish_diagnostics(self, now: float, res, message: str) -> None:
        if now - self._last_diagnostics < DIAGNOSTICS_PERIOD - 1e-9 and not self._notice:
            return
        self._last_diagnostics = now
        values = {**self.inputs.values(), 'failures': self.failures, 'stalls': self.stalls,
                  'stall.last': f'{self.last_stall:.3f}',
                  'rate_limited_ticks': self.limiter.limited,
                  'safe_stop': bool(self._stopping), 'safe_stops': self.safe_stops}
        if self.interop_ik is not None:
            values.update(self.interop_inputs.values())
        if self.interop_off:
            values['interop'] = self.interop_off
        if res is None:
            level = WARN
        else:
            ok = res.status == STATUS_CONVERGED and message == res.status
            level = OK if ok else WARN
            if res.status == STATUS_SOLVER_FAILED:
                level = ERROR
            values.update({
                'status': res.status,
                'com_error': float(np.linalg.norm(res.com_error)),
                'left_sole.position_error': float(np.linalg.norm(res.left_sole_error[:3])),
                'left_sole.orientation_error': float(np.linalg.norm(res.left_sole_error[3:])),
                'right_sole.position_error': float(np.linalg.norm(res.right_sole_error[:3])),
                'right_sole.orientation_error': float(np.linalg.norm(
                    res.right_sole_error[3:])),
                'torso_error': float(np.linalg.norm(res.torso_error)),
                'limits_active': ','.join(res.limits_active),
                'limits_active_count': len(res.limits_active),
                'iterations': res.iterations,
                'solve_time': res.solve_time,
            })
        if self._notice:
            level, message = max(level, WARN), self._notice
            self._notice = ''
        elif self._stopping:
            level, message = max(level, WARN), 'plan stale: safe stop'
        elif self.interop_off:
            level = max(level, WARN)
        self.outputs['/diagnostics'].publish(self._diagnostics.fill(
            self.get_clock().now().nanoseconds, level, message, values))


def _yaw(pose: pin.SE3) -> float:
    """Yaw [rad] of a pose's rotation about z."""
    return math.atan2(pose.rotation[1, 0], pose.rotation[0, 0])


def main(args: list[str] | None = None) -> None:
    """
    Run the ``whole_body_ik`` node until shutdown.

    :param args: ROS command-line arguments (default ``sys.argv``).
    """
    spin_node(WholeBodyIkNode, args)


if __name__ == '__main__':
    main()
