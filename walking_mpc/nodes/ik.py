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

ros-sports interop (parameter ``interop_sole_poses``, default true), so that the ros-sports
walk engine can drive this IK in place of ``nao_ik``: input ``motion/sole_poses``
(geometry_msgs/PoseArray, ``poses = [left_sole, right_sole]``, each the sole pose relative to
the torso frame of the robot, the free-flyer root; ``header.frame_id`` is not checked),
output ``effectors/joint_positions`` (sensor_msgs/JointState, the same 24 joints and order as
``joint_targets``, positions [rad], stamped with the input stamp), one per input message. It
is the same QP (:meth:`walking_mpc.ik.solver.WholeBodyIk.solve_in_base`) with the base pinned
at the torso frame and no CoM task, on its own solver instance (its own warm start). The first
message, or one more than ``MAX_SOLE_POSES_GAP`` after the previous stamp, is solved without
velocity bounds; later ones bound the joint motion by the velocity limits over the stamp
difference (1 / ``control_rate`` when the stamps do not increase).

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

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseArray
import numpy as np
import pinocchio as pin
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import MultiDOFJointTrajectory

from walking_mpc.exceptions import ConfigError, StateError, WalkingMpcError
from walking_mpc.ik.com_plan import CubicComPlan
from walking_mpc.ik.model import load_robot, ROBOTS
from walking_mpc.ik.solver import IkParams, STATUS_CONVERGED, STATUS_SOLVER_FAILED, WholeBodyIk
from walking_mpc.ik.swing import SoleScheduler, StepTarget
from walking_mpc.lipm import MAX_POSITION
from walking_mpc.nodes import ros_params, spin_node
from walking_mpc.params import _Validated, param

NODE_NAME = 'whole_body_ik'
WARN_PERIOD = 1.0          # [s] throttle of warnings
DIAGNOSTICS_PERIOD = 0.1   # [s]
SIDES = {'left_sole': 'left', 'right_sole': 'right'}
MAX_SOLE_POSES_GAP = 1.0   # [s] a longer gap between sole_poses restarts without velocity bounds


@dataclass(frozen=True)
class IkNodeParams(_Validated):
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
    interop_sole_poses: bool = param(True, 'ros-sports interop: motion/sole_poses (torso '
                                     'frame) -> effectors/joint_positions', read_only=True)
    max_points: int = param(10000, 'Most points accepted in a com_trajectory or '
                            'footsteps/actual message; a larger one is refused', '', 1,
                            1000000)

    def _validate_cross(self) -> None:
        if not self.frame_id:
            raise ConfigError('frame_id', self.frame_id, 'must not be empty')


def ik_node_specs() -> list[ros_params.Spec]:
    """
    Parameter specifications: the node fields, then ``ik.<field>`` of :class:`IkParams`.

    :return: ``[(name, default, metadata)]``.
    """
    node = IkNodeParams()
    ik = IkParams()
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


def _stamp_s(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def _duration_s(d) -> float:
    return d.sec + d.nanosec * 1e-9


def _vec(v) -> np.ndarray:
    return np.array([v.x, v.y, v.z], dtype=float)


def _pose(transform) -> pin.SE3:
    r = transform.rotation
    quat = np.array([r.x, r.y, r.z, r.w], dtype=float)
    norm = np.linalg.norm(quat)
    if not np.all(np.isfinite(quat)) or abs(norm - 1.0) > 1e-3:
        raise ValueError('rotation is not a unit quaternion')
    p = _vec(transform.translation)
    if not np.all(np.isfinite(p)):
        raise ValueError('translation is not finite')
    if np.abs(p).max() > MAX_POSITION:
        raise ValueError(f'translation {p.tolist()} exceeds {MAX_POSITION:g} m')
    q = pin.Quaternion(quat[3], quat[0], quat[1], quat[2])
    q.normalize()
    return pin.SE3(q.matrix(), p)


def sole_poses_from_msg(msg: PoseArray) -> tuple[pin.SE3, pin.SE3]:
    """
    Check a ``motion/sole_poses`` message: (left, right) sole poses in the torso frame.

    :raises ValueError: If it does not hold exactly two finite poses with unit quaternions.
    """
    if len(msg.poses) != 2:
        raise ValueError(f'needs 2 poses [left_sole, right_sole], got {len(msg.poses)}')
    out = []
    for name, pose in zip(('left_sole', 'right_sole'), msg.poses):
        try:
            out.append(_pose(_PoseAsTransform(pose)))
        except ValueError as exc:
            raise ValueError(f'{name}: {exc}') from None
    return out[0], out[1]


class _PoseAsTransform:
    """geometry_msgs/Pose seen as a Transform (translation, rotation) for :func:`_pose`."""

    def __init__(self, pose):
        self.translation, self.rotation = pose.position, pose.orientation


def _check_size(msg, max_points: int) -> None:
    if len(msg.points) > max_points:
        raise ValueError(f'{len(msg.points)} points exceed max_points {max_points}')


def com_plan_from_msg(msg: MultiDOFJointTrajectory, frame_id: str,
                      max_points: int = 10000) -> CubicComPlan:
    """
    Check a ``com_trajectory`` message and build its plan (absolute times [s]).

    :param max_points: Size bound of the message.
    :raises ValueError: If the frame, names, sizes, times or values are wrong, or beyond the
        plausibility bounds (|p| <= 1e4 m, |v| <= 100 m/s, |a| <= 1e4 m/s^2).
    """
    if msg.header.frame_id != frame_id:
        raise ValueError(f'frame {msg.header.frame_id!r} is not {frame_id!r}')
    if list(msg.joint_names) != ['com']:
        raise ValueError(f"joint_names must be ['com'], got {list(msg.joint_names)}")
    if not msg.points:
        raise ValueError('empty trajectory')
    _check_size(msg, max_points)
    t0 = _stamp_s(msg.header.stamp)
    times, p, v, a = [], [], [], []
    for j, pt in enumerate(msg.points):
        if len(pt.transforms) < 1 or len(pt.velocities) < 1 or len(pt.accelerations) < 1:
            raise ValueError(f'point {j} needs a transform, a velocity and an acceleration')
        times.append(t0 + _duration_s(pt.time_from_start))
        p.append(_vec(pt.transforms[0].translation))
        v.append(_vec(pt.velocities[0].linear))
        a.append(_vec(pt.accelerations[0].linear))
    try:
        return CubicComPlan(np.array(times), np.array(p), np.array(v), np.array(a))
    except WalkingMpcError as exc:
        raise ValueError(str(exc)) from None


def steps_from_msg(msg: MultiDOFJointTrajectory, frame_id: str,
                   max_points: int = 10000) -> list[StepTarget]:
    """
    Check a ``footsteps/actual`` message and convert it (absolute touch-down times [s]).

    :param max_points: Size bound of the message.
    :raises ValueError: If the frame, names, sizes, times or values are wrong, or a position
        exceeds 1e4 m.
    """
    if msg.header.frame_id != frame_id:
        raise ValueError(f'frame {msg.header.frame_id!r} is not {frame_id!r}')
    if not msg.points:
        raise ValueError('no footsteps')
    _check_size(msg, max_points)
    if len(msg.joint_names) != len(msg.points):
        raise ValueError(f'{len(msg.joint_names)} names for {len(msg.points)} steps')
    t0 = _stamp_s(msg.header.stamp)
    steps = []
    last = -math.inf
    for i, (name, pt) in enumerate(zip(msg.joint_names, msg.points)):
        if name not in SIDES:
            raise ValueError(f'step {i}: side {name!r} is not left_sole or right_sole')
        if not pt.transforms:
            raise ValueError(f'step {i} has no transform')
        t = t0 + _duration_s(pt.time_from_start)
        if t < last:
            raise ValueError(f'step {i}: touch-down times must not decrease')
        last = t
        try:
            pose = _pose(pt.transforms[0])
        except ValueError as exc:
            raise ValueError(f'step {i}: {exc}') from None
        steps.append(StepTarget(SIDES[name], pose, t))
    return steps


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
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self.robot = load_robot(self._params.robot)
        self.ik = WholeBodyIk(self.robot, ik_params)
        self.scheduler = SoleScheduler(self._params.double_support_duration,
                                       self._params.step_height,
                                       self._params.min_replan_duration)
        self._com_plan: CubicComPlan | None = None
        self._have_steps = False
        self.last_result = None
        self.dropped = {'com_trajectory': 0, 'footsteps/actual': 0}
        self.interop_ik: WholeBodyIk | None = None
        self.last_interop_result = None
        self._last_sole_poses_stamp: float | None = None
        self.failures = 0
        self._last_diagnostics = -math.inf

        self._joint_pub = self.create_publisher(JointState, 'joint_targets', 10)
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_subscription(MultiDOFJointTrajectory, 'com_trajectory',
                                 self._on_com_trajectory, 1)
        self.create_subscription(MultiDOFJointTrajectory, 'footsteps/actual',
                                 self._on_footsteps, 1)
        self._joint_msg = JointState()
        self._joint_msg.name = list(self.robot.joint_names)
        if self._params.interop_sole_poses:
            self.interop_ik = WholeBodyIk(self.robot, ik_params)
            self.interop_dropped = {'motion/sole_poses': 0}   # kept apart from `dropped`
            self._effectors_pub = self.create_publisher(JointState, 'effectors/joint_positions',
                                                        10)
            self.create_subscription(PoseArray, 'motion/sole_poses', self._on_sole_poses, 1)
            self._effectors_msg = JointState()
            self._effectors_msg.name = list(self.robot.joint_names)
        self.dt = 1.0 / self._params.control_rate
        self._timer = self.create_timer(self.dt, self._on_tick)

    # ------------------------------------------------------------------ parameters
    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        try:
            values = ros_params.proposed_values(self, self._specs, parameters)
            node_params, ik_params = split_values(values)
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        if hasattr(self, 'ik'):
            self.ik.set_params(ik_params)
            if self.interop_ik is not None:
                self.interop_ik.set_params(ik_params)
            self.scheduler.double_support_duration = node_params.double_support_duration
            self.scheduler.step_height = node_params.step_height
            self.scheduler.min_replan_duration = node_params.min_replan_duration
        self._params = node_params
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------------ inputs
    def _drop(self, topic: str, reason: str) -> None:
        counts = self.dropped if topic in self.dropped else self.interop_dropped
        counts[topic] += 1
        self.get_logger().warning(f'dropped {topic} message: {reason}',
                                  throttle_duration_sec=WARN_PERIOD)

    def _on_com_trajectory(self, msg: MultiDOFJointTrajectory) -> None:
        try:
            self._com_plan = com_plan_from_msg(msg, self._params.frame_id,
                                               self._params.max_points)
        except ValueError as exc:
            self._drop('com_trajectory', str(exc))

    def _on_footsteps(self, msg: MultiDOFJointTrajectory) -> None:
        try:
            steps = steps_from_msg(msg, self._params.frame_id, self._params.max_points)
        except ValueError as exc:
            self._drop('footsteps/actual', str(exc))
            return
        self.scheduler.set_steps(steps)
        self._have_steps = True

    def _on_sole_poses(self, msg: PoseArray) -> None:
        try:
            left, right = sole_poses_from_msg(msg)
        except ValueError as exc:
            self._drop('motion/sole_poses', str(exc))
            return
        stamp = _stamp_s(msg.header.stamp)
        last = self._last_sole_poses_stamp
        if last is None or stamp - last > MAX_SOLE_POSES_GAP:
            dt = None
        elif stamp > last:
            dt = stamp - last
        else:
            dt = self.dt
        try:
            res = self.interop_ik.solve_in_base(left, right, dt)
        except StateError as exc:          # refused input (plausibility bounds)
            self._drop('motion/sole_poses', str(exc))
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
        out = self._effectors_msg
        out.header.stamp = msg.header.stamp
        out.position = [float(x) for x in res.q[7:]]
        self._effectors_pub.publish(out)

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
        if self._com_plan is None or not self._have_steps:
            self._publish_diagnostics(now, None, 'waiting for com_trajectory and footsteps')
            return
        initial = self._initial_soles()
        if set(initial) != {'left', 'right'}:
            self._publish_diagnostics(now, None, 'footsteps name only one side')
            return
        com = self._com_plan.sample(now)
        soles = self.scheduler.sample(now, initial)
        left, right = soles['left'][0], soles['right'][0]
        yaw = _mean_yaw(left, right)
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
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.position = [float(x) for x in res.q[7:]]
        msg.velocity = [float(x) for x in res.velocity[6:]]
        self._joint_pub.publish(msg)
        self._publish_diagnostics(now, res, 'stale CoM plan' if com.stale else res.status)

    def _publish_diagnostics(self, now: float, res, message: str) -> None:
        if now - self._last_diagnostics < DIAGNOSTICS_PERIOD - 1e-9:
            return
        self._last_diagnostics = now
        status = DiagnosticStatus()
        status.name = f'{NODE_NAME}: tracking'
        status.hardware_id = self.robot.name
        status.message = message
        values = {'dropped_com_trajectory': self.dropped['com_trajectory'],
                  'dropped_footsteps': self.dropped['footsteps/actual'],
                  'failures': self.failures}
        if self.interop_ik is not None:
            values['dropped_sole_poses'] = self.interop_dropped['motion/sole_poses']
        if res is None:
            status.level = DiagnosticStatus.WARN
        else:
            ok = res.status == STATUS_CONVERGED and message == res.status
            status.level = DiagnosticStatus.OK if ok else DiagnosticStatus.WARN
            if res.status == STATUS_SOLVER_FAILED:
                status.level = DiagnosticStatus.ERROR
            values.update({
                'status': res.status,
                'com_error_m': float(np.linalg.norm(res.com_error)),
                'left_sole_position_error_m': float(np.linalg.norm(res.left_sole_error[:3])),
                'left_sole_orientation_error_rad': float(np.linalg.norm(
                    res.left_sole_error[3:])),
                'right_sole_position_error_m': float(np.linalg.norm(res.right_sole_error[:3])),
                'right_sole_orientation_error_rad': float(np.linalg.norm(
                    res.right_sole_error[3:])),
                'torso_error_rad': float(np.linalg.norm(res.torso_error)),
                'limits_active': ','.join(res.limits_active),
                'limits_active_count': len(res.limits_active),
                'iterations': res.iterations,
                'solve_time_s': res.solve_time,
            })
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        arr.status = [status]
        self._diag_pub.publish(arr)


def _mean_yaw(left: pin.SE3, right: pin.SE3) -> float:
    a = math.atan2(left.rotation[1, 0], left.rotation[0, 0])
    b = math.atan2(right.rotation[1, 0], right.rotation[0, 0])
    return math.atan2(math.sin(a) + math.sin(b), math.cos(a) + math.cos(b))


def main(args: list[str] | None = None) -> None:
    """
    Run the ``whole_body_ik`` node until shutdown.

    :param args: ROS command-line arguments (default ``sys.argv``).
    """
    spin_node(WholeBodyIkNode, args)


if __name__ == '__main__':
    main()
