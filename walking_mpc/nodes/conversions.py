"""
Message conversions of walking_mpc: ROS messages to core inputs and core results to messages.

Shared by the pattern generator, the IK node and the recorder/plot tools, so every node reads
and writes the same conventions. Nothing here solves anything; the only formula is the LIPM
relation (1) read backwards, c'' = g / c_z (c - z), which turns a measured ZMP z into the CoM
acceleration of the state (3, 2) (rows position, velocity, acceleration; columns x, y).

Footstep convention (``footsteps``, ``footsteps/ref``, ``footsteps/actual``;
trajectory_msgs/MultiDOFJointTrajectory, one point per step):

- ``joint_names[i]`` in {``left_sole``, ``right_sole``} is the side of step i;
- ``points[i].transforms[0]`` is the sole pose in ``header.frame_id`` (the world frame
  ``gait.frame_id``): translation x, y (z ignored, written 0), rotation a yaw-only quaternion;
- ``points[i].time_from_start`` is the touch-down time of step i relative to
  ``header.stamp``; steps 0 and 1 are the feet on the ground (the current stance feet), and
  step 1's time is the plan start (the begin of its double support); step 0's time is not used
  (written as step 1's time);
- the double support after a touch-down lasts ``gait.double_support_duration`` and the single
  support lasts until the next touch-down, so single-support durations are free per step:
  ss_i = t_{i+1} - t_i - ds. The last step's single support is the gait default (unused).

Times are integer nanoseconds internally; a negative ``time_from_start`` (a touch-down in the
past, as in ``footsteps/actual``) is a normalised Duration (sec < 0, 0 <= nanosec < 1e9).

CoM trajectory convention (``com_trajectory``; joint ``com``): points j = 0..N at
``time_from_start`` j T after ``header.stamp``, ``transforms[0].translation`` = (x, y, c_z),
``velocities[0].linear`` and ``accelerations[0].linear`` the CoM velocity and acceleration. The
jerk is constant between points, so a consumer interpolates exactly (the ``lipm_simulator``).
"""
from __future__ import annotations

import math
from typing import Sequence

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import (Point, PointStamped, PoseStamped, Quaternion, Transform, Twist)
from nav_msgs.msg import Odometry, Path
import numpy as np
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

from walking_mpc.exceptions import PlanError, StateError
from walking_mpc.footsteps import Footstep, FootstepPlan, rotation, safety_zone_box
from walking_mpc.params import GaitParams, WalkingConfig
from walking_mpc.geometry import Rectangle, convex_hull
from walking_mpc.window import DOUBLE

#: Joint name of each side in footstep trajectories, and back.
SOLE_NAMES = {'left': 'left_sole', 'right': 'right_sole'}
SIDES_OF = {v: k for k, v in SOLE_NAMES.items()}

#: Largest roll/pitch component and unit-norm error accepted in a yaw-only quaternion.
QUATERNION_TOLERANCE = 1e-6

NS = 1_000_000_000


# ---------------------------------------------------------------------------- time
def stamp_to_ns(stamp: Time) -> int:
    """
    Convert a ``builtin_interfaces/Time`` to integer nanoseconds.

    :param stamp: The stamp.
    :return: sec * 1e9 + nanosec.
    """
    return int(stamp.sec) * NS + int(stamp.nanosec)


def checked_stamp_ns(stamp: Time) -> int:
    """
    Nanoseconds of a normalised ``builtin_interfaces/Time`` (sec >= 0, 0 <= nanosec < 1e9).

    :raises StateError: If the stamp is not normalised.
    """
    if stamp.sec < 0 or not 0 <= stamp.nanosec < NS:
        raise StateError(f'stamp ({stamp.sec} s, {stamp.nanosec} ns) is not normalised '
                         '(0 <= nanosec < 1e9, sec >= 0)')
    return stamp_to_ns(stamp)


def ns_to_stamp(t_ns: int) -> Time:
    """
    Convert integer nanoseconds (>= 0) to a ``builtin_interfaces/Time``.

    :param t_ns: Time [ns].
    :return: The stamp.
    """
    sec, nanosec = divmod(int(t_ns), NS)
    return Time(sec=sec, nanosec=nanosec)


def duration_to_ns(duration: Duration) -> int:
    """
    Convert a ``builtin_interfaces/Duration`` (possibly negative) to nanoseconds.

    :param duration: The duration.
    :return: sec * 1e9 + nanosec.
    """
    return int(duration.sec) * NS + int(duration.nanosec)


def ns_to_duration(d_ns: int) -> Duration:
    """
    Convert nanoseconds (any sign) to a normalised ``builtin_interfaces/Duration``.

    :param d_ns: Duration [ns].
    :return: Duration with 0 <= nanosec < 1e9.
    """
    sec, nanosec = divmod(int(d_ns), NS)
    return Duration(sec=sec, nanosec=nanosec)


def fill_stamp(stamp, t_ns: int):
    """
    Set a ``builtin_interfaces/Time`` or ``Duration`` in place (normalised, 0 <= nanosec < 1e9).

    :param stamp: The Time or Duration to update.
    :param t_ns: Time [ns] (>= 0 for a Time, any sign for a Duration).
    :return: ``stamp``.
    """
    stamp.sec, stamp.nanosec = divmod(int(t_ns), NS)
    return stamp


def seconds_to_ns(t: float) -> int:
    """
    Round seconds to integer nanoseconds.

    :param t: Time [s].
    :return: Time [ns].
    """
    return int(round(t * NS))


# ---------------------------------------------------------------------------- orientation
def yaw_to_quaternion(yaw: float) -> Quaternion:
    """
    Quaternion of a rotation ``yaw`` [rad] about z.

    :param yaw: Angle [rad].
    :return: (x, y, z, w) = (0, 0, sin(yaw / 2), cos(yaw / 2)).
    """
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def quaternion_to_yaw(q: Quaternion) -> float:
    """
    Yaw of a yaw-only unit quaternion.

    :param q: The quaternion.
    :return: Yaw [rad] in (-pi, pi].
    :raises ValueError: If it is not finite, not unit, or rotates about x or y.
    """
    values = (q.x, q.y, q.z, q.w)
    if not all(math.isfinite(v) for v in values):
        raise ValueError('quaternion is not finite')
    if abs(math.sqrt(sum(v * v for v in values)) - 1.0) > QUATERNION_TOLERANCE:
        raise ValueError(f'quaternion {values} is not unit')
    if abs(q.x) > QUATERNION_TOLERANCE or abs(q.y) > QUATERNION_TOLERANCE:
        raise ValueError(f'quaternion {values} is not a rotation about z only')
    return 2.0 * math.atan2(q.z, q.w) if q.w >= 0 else 2.0 * math.atan2(-q.z, -q.w)


# ---------------------------------------------------------------------------- footsteps
def plan_from_msg(msg: MultiDOFJointTrajectory, gait: GaitParams,
                  now_ns: int | None = None, sampling_period: float | None = None
                  ) -> FootstepPlan:
    """
    Convert a ``footsteps`` message (module convention) to a core :class:`FootstepPlan`.

    ``start_time`` of the plan is the plan start (``header.stamp`` + step 1's time) relative
    to ``now_ns``, rounded to a multiple of ``sampling_period`` and clamped at 0 (the core
    reads it as an offset from now when the robot stands and ignores it while walking); without
    ``now_ns`` it is step 1's time relative to the stamp. Not validated against the gait rules
    here: :meth:`walking_mpc.mpc.WalkingMpc.set_plan` does that.

    :param msg: The trajectory.
    :param gait: Gait parameters (double-support duration, default single support).
    :param now_ns: Current ROS time [ns], or None.
    :param sampling_period: MPC period T [s] used to round the start time, or None.
    :return: The (unvalidated) plan, ``frame_id`` = ``header.frame_id``.
    :raises PlanError: Rule ``structure`` for a malformed message (names, points, transforms,
        quaternions, non-finite values), ``time`` if a step lasts less than its double support.
    """
    names = list(msg.joint_names)
    points = list(msg.points)
    if len(names) != len(points):
        raise PlanError(f'{len(names)} joint_names for {len(points)} points (one point per '
                        'step, joint_names[i] names its side)', None, 'structure')
    if len(points) < 2:
        raise PlanError(f'a plan needs at least the two feet on the ground, got {len(points)} '
                        'step(s)', None, 'length')
    ds_ns = seconds_to_ns(gait.double_support_duration)
    times, poses, sides = [], [], []
    for i, (name, point) in enumerate(zip(names, points)):
        if name not in SIDES_OF:
            raise PlanError(f'step {i}: joint name {name!r} is not left_sole or right_sole',
                            i, 'side')
        if len(point.transforms) < 1:
            raise PlanError(f'step {i}: point has no transform', i, 'structure')
        tr = point.transforms[0]
        x, y = tr.translation.x, tr.translation.y
        if not (math.isfinite(x) and math.isfinite(y)):
            raise PlanError(f'step {i}: non-finite position ({x}, {y})', i, 'finite')
        try:
            yaw = quaternion_to_yaw(tr.rotation)
        except ValueError as exc:
            raise PlanError(f'step {i}: {exc}', i, 'structure') from None
        sides.append(SIDES_OF[name])
        poses.append((float(x), float(y), yaw))
        times.append(duration_to_ns(point.time_from_start))
    steps = []
    for i in range(len(points)):
        if i + 1 < len(points) and i >= 1:
            ss_ns = times[i + 1] - times[i] - ds_ns
            if ss_ns < 0:
                raise PlanError(f'step {i + 1}: touches down {(times[i + 1] - times[i]) / NS}'
                                f' s after step {i}, less than the double support '
                                f'{gait.double_support_duration} s (times must increase)',
                                i + 1, 'time')
            ss = ss_ns / NS
        else:
            ss = gait.single_support_duration
        x, y, yaw = poses[i]
        steps.append(Footstep(sides[i], x, y, yaw, ds_ns / NS, ss))
    start_ns = stamp_to_ns(msg.header.stamp) + times[1]
    if now_ns is None:
        start = times[1] / NS
    else:
        start = max(0.0, (start_ns - now_ns) / NS)
    if sampling_period:
        start = round(start / sampling_period) * sampling_period
    return FootstepPlan(tuple(steps), start, msg.header.frame_id)


def footstep_rows(reports: Sequence, use_actual: bool = True) -> tuple:
    """
    Select the footsteps of a result that ``footsteps_to_msg`` writes, as plain values.

    The rows start at the current stance feet (the last two landed steps). Step 1's time is the
    begin of its double support (``touchdown`` of the next step minus its double and single
    supports). The rows are the whole content of the message apart from its stamps, so they
    are also the key by which :class:`FootstepsBuffer` decides to rebuild.

    :param reports: ``MpcResult.footsteps`` (:class:`~walking_mpc.mpc.StepReport` list).
    :param use_actual: Adapted positions (``actual``) or references (``ref``).
    :return: ``((side, x [m], y [m], yaw [rad], t [ns]), ...)``, t in MPC time.
    """
    if not reports:
        return ()
    by = {r.index: r for r in reports}          # reports cover the steps around the window
    landed = [r.index for r in reports if r.landed]
    last = max(landed[-1] if landed else 1, 1)
    first = last - 1
    start = by[last].touchdown_time
    if last + 1 in by:
        start = by[last + 1].touchdown_time - by[last].ds_duration - by[last].ss_duration
    rows = []
    for r in reports:
        if r.index < first:
            continue
        pose = r.actual if use_actual else r.ref
        t = start if r.index <= last else r.touchdown_time
        rows.append((r.side, float(pose[0]), float(pose[1]), float(pose[2]), seconds_to_ns(t)))
    return tuple(rows)


def _footsteps_rows_msg(rows: tuple, stamp_ns: int, time_ns: int,
                        frame_id: str) -> MultiDOFJointTrajectory:
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = frame_id
    msg.header.stamp = ns_to_stamp(stamp_ns)
    for side, x, y, yaw, t_ns in rows:
        tr = Transform()
        tr.translation.x, tr.translation.y = x, y
        tr.rotation = yaw_to_quaternion(yaw)
        msg.joint_names.append(SOLE_NAMES[side])
        msg.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tr], time_from_start=ns_to_duration(time_ns + t_ns - stamp_ns)))
    return msg


def footsteps_to_msg(reports: Sequence, stamp_ns: int, time_ns: int, frame_id: str,
                     use_actual: bool = True) -> MultiDOFJointTrajectory:
    """
    Convert the footsteps of a result to a ``footsteps/ref`` or ``footsteps/actual`` message.

    The message starts at the current stance feet (the last two landed steps), so it has the
    input convention and can be sent back as a plan. Step 1's time is the begin of its double
    support (``touchdown`` of the next step minus its double and single supports).

    :param reports: ``MpcResult.footsteps`` (:class:`~walking_mpc.mpc.StepReport` list).
    :param stamp_ns: ``header.stamp`` [ns].
    :param time_ns: ROS time [ns] of MPC time 0 (touch-down t [s] is at time_ns + t).
    :param frame_id: World frame.
    :param use_actual: Adapted positions (``actual``) or references (``ref``).
    :return: The trajectory.
    """
    return _footsteps_rows_msg(footstep_rows(reports, use_actual), stamp_ns, time_ns, frame_id)


class FootstepsBuffer:
    """
    A ``footsteps/ref`` or ``footsteps/actual`` message kept between ticks.

    :meth:`fill` compares the rows (:func:`footstep_rows`: sides, poses, touch-down times in
    MPC time) with the previous ones: the same rows only update the stamp and each point's
    ``time_from_start`` in place; the same sides (steps moved by the adaptation) also rewrite
    the poses in place; other sides or another frame rebuild the message. The content equals
    :func:`footsteps_to_msg`. Publishing the same object again is safe: rclpy serialises the
    message at ``publish()``.
    """

    def __init__(self, use_actual: bool = True):
        """:param use_actual: Adapted positions (``actual``) or references (``ref``)."""
        self.use_actual = use_actual
        self.msg: MultiDOFJointTrajectory | None = None
        self.rebuilds = 0                    # messages built from scratch (tests, profiling)
        self._rows: tuple | None = None
        self._sides: tuple | None = None
        self._frame_id: str | None = None

    def fill(self, reports: Sequence, stamp_ns: int, time_ns: int,
             frame_id: str) -> MultiDOFJointTrajectory:
        """
        Update the message to the footsteps of a result (arguments of :func:`footsteps_to_msg`).

        :return: The message (the same object while the rows stay the same).
        """
        rows = footstep_rows(reports, self.use_actual)
        if rows == self._rows and frame_id == self._frame_id and self.msg is not None:
            return self._fill_times(rows, stamp_ns, time_ns)
        sides = tuple(row[0] for row in rows)
        if sides != self._sides or frame_id != self._frame_id or self.msg is None:
            self.msg = _footsteps_rows_msg(rows, stamp_ns, time_ns, frame_id)
            self._sides, self._frame_id, self._rows = sides, frame_id, rows
            self.rebuilds += 1
            return self.msg
        for point, (_, x, y, yaw, _) in zip(self.msg.points, rows):   # same steps, moved
            tr = point.transforms[0]
            tr.translation.x, tr.translation.y = x, y
            tr.rotation.z, tr.rotation.w = math.sin(yaw / 2.0), math.cos(yaw / 2.0)
        self._rows = rows
        return self._fill_times(rows, stamp_ns, time_ns)

    def _fill_times(self, rows: tuple, stamp_ns: int, time_ns: int) -> MultiDOFJointTrajectory:
        fill_stamp(self.msg.header.stamp, stamp_ns)
        offset = time_ns - stamp_ns
        for point, row in zip(self.msg.points, rows):
            fill_stamp(point.time_from_start, offset + row[4])
        return self.msg


def footsteps_msg(steps: Sequence[Footstep], stamp_ns: int, start_time: float,
                  frame_id: str) -> MultiDOFJointTrajectory:
    """
    Build a ``footsteps`` message from footsteps (tests, tools, other nodes).

    Step 1 touches down at ``start_time`` after the stamp and step i + 1 at t_i + ds_i + ss_i
    (the plan's own durations; the receiver applies ``gait.double_support_duration``).

    :param steps: Footsteps; steps 0 and 1 are the stance feet.
    :param stamp_ns: ``header.stamp`` [ns].
    :param start_time: Step 1's time after the stamp [s].
    :param frame_id: World frame.
    :return: The trajectory.
    """
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = frame_id
    msg.header.stamp = ns_to_stamp(stamp_ns)
    t_ns = seconds_to_ns(start_time)
    for i, s in enumerate(steps):
        if i >= 2:
            prev = steps[i - 1]
            t_ns += seconds_to_ns(prev.ds_duration) + seconds_to_ns(prev.ss_duration)
        tr = Transform()
        tr.translation.x, tr.translation.y = float(s.x), float(s.y)
        tr.rotation = yaw_to_quaternion(float(s.yaw))
        msg.joint_names.append(SOLE_NAMES.get(s.side, s.side))
        msg.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tr], time_from_start=ns_to_duration(t_ns)))
    return msg


# ---------------------------------------------------------------------------- CoM state
def com_from_odometry(msg: Odometry) -> np.ndarray:
    """
    Read the CoM position and velocity of a ``com_state`` message.

    :param msg: Odometry: pose.position x, y and twist.twist.linear x, y, world frame.
    :return: (2, 2) rows position, velocity; columns x, y.
    :raises StateError: If a value is not finite.
    """
    p, v = msg.pose.pose.position, msg.twist.twist.linear
    arr = np.array([[p.x, p.y], [v.x, v.y]], dtype=float)
    if not np.all(np.isfinite(arr)):
        raise StateError('com_state has non-finite position or velocity')
    return arr


def zmp_from_point(msg: PointStamped) -> np.ndarray:
    """
    ZMP (x, y) of a ``zmp_measured`` message.

    :param msg: The point (z ignored).
    :return: (2,) ZMP [m].
    :raises StateError: If a value is not finite.
    """
    z = np.array([msg.point.x, msg.point.y], dtype=float)
    if not np.all(np.isfinite(z)):
        raise StateError('zmp_measured is not finite')
    return z


def acceleration_from_zmp(com: np.ndarray, zmp: np.ndarray, com_height: float,
                          gravity: float) -> np.ndarray:
    """
    Compute the CoM acceleration c'' = g / c_z (c - z) of the LIPM (1) for a measured ZMP.

    :param com: (2,) CoM position [m].
    :param zmp: (2,) ZMP [m].
    :param com_height: c_z [m].
    :param gravity: g [m/s^2].
    :return: (2,) acceleration [m/s^2].
    """
    return gravity / com_height * (np.asarray(com, dtype=float) - np.asarray(zmp, dtype=float))


def velocity_goal_from_twist(msg: Twist) -> tuple[float, float, float]:
    """
    Velocity goal (vx, vy, wz) of a ``cmd_vel`` message.

    :param msg: The twist (linear x, y [m/s], angular z [rad/s]).
    :return: The goal (the core checks finiteness).
    """
    return float(msg.linear.x), float(msg.linear.y), float(msg.angular.z)


# ---------------------------------------------------------------------------- outputs
def fill_point(msg: PointStamped, stamp_ns: int, frame_id: str, xy) -> PointStamped:
    """
    Fill a PointStamped in place with a ground point (z = 0).

    :return: ``msg``.
    """
    fill_stamp(msg.header.stamp, stamp_ns)
    msg.header.frame_id = frame_id
    msg.point.x, msg.point.y, msg.point.z = float(xy[0]), float(xy[1]), 0.0
    return msg


def fill_com_odometry(msg: Odometry, stamp_ns: int, frame_id: str, state: np.ndarray,
                      com_height: float) -> Odometry:
    """
    Fill an Odometry in place with a CoM state (pose (x, y, c_z), twist the velocity).

    :param state: (3, 2) CoM state (the acceleration is not part of Odometry).
    :return: ``msg``.
    """
    fill_stamp(msg.header.stamp, stamp_ns)
    msg.header.frame_id = frame_id
    msg.child_frame_id = 'com'
    msg.pose.pose.position.x = float(state[0, 0])
    msg.pose.pose.position.y = float(state[0, 1])
    msg.pose.pose.position.z = float(com_height)
    msg.pose.pose.orientation.w = 1.0
    msg.twist.twist.linear.x = float(state[1, 0])
    msg.twist.twist.linear.y = float(state[1, 1])
    return msg


def com_trajectory_msg(com: np.ndarray, stamp_ns: int, frame_id: str, period: float,
                       com_height: float) -> MultiDOFJointTrajectory:
    """
    Build the CoM trajectory message (module convention) of a predicted state sequence.

    :param com: (N + 1, 3, 2) states c_k .. c_{k+N}.
    :param stamp_ns: ``header.stamp`` [ns], the time of c_k.
    :param frame_id: World frame.
    :param period: T [s]; point j is at j T.
    :param com_height: c_z [m].
    :return: The trajectory.
    """
    msg = MultiDOFJointTrajectory()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    msg.joint_names = ['com']
    T_ns = seconds_to_ns(period)
    for j, c in enumerate(com):
        tr, vel, acc = Transform(), Twist(), Twist()
        tr.translation.x, tr.translation.y = float(c[0, 0]), float(c[0, 1])
        tr.translation.z = float(com_height)
        tr.rotation.w = 1.0
        vel.linear.x, vel.linear.y = float(c[1, 0]), float(c[1, 1])
        acc.linear.x, acc.linear.y = float(c[2, 0]), float(c[2, 1])
        msg.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tr], velocities=[vel], accelerations=[acc],
            time_from_start=ns_to_duration(j * T_ns)))
    return msg


def path_msg(points: np.ndarray, stamp_ns: int, frame_id: str, period: float,
             z: float = 0.0) -> Path:
    """
    Path of planar points, pose j stamped ``stamp + (j + 1) T`` (a preview z_{k+1..k+N}).

    :param points: (N, 2) points [m].
    :param stamp_ns: Time of sample k [ns].
    :param frame_id: World frame.
    :param period: T [s].
    :param z: Height of every pose [m].
    :return: The path.
    """
    msg = Path()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    T_ns = seconds_to_ns(period)
    for j, p in enumerate(points):
        pose = PoseStamped()
        pose.header.frame_id = frame_id
        pose.header.stamp = ns_to_stamp(stamp_ns + (j + 1) * T_ns)
        pose.pose.position.x, pose.pose.position.y = float(p[0]), float(p[1])
        pose.pose.position.z = float(z)
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


class ComTrajectoryBuffer:
    """
    A ``com_trajectory`` message of a fixed number of points, allocated once, filled per tick.

    The points, their Transform/Twist objects and ``time_from_start`` are created at
    construction; :meth:`fill` writes the stamp and the states in place (the times and c_z only
    when the period or the height changed). The content equals :func:`com_trajectory_msg`.
    Publishing the same object again is safe: rclpy serialises the message at ``publish()``,
    so a message received earlier never changes.
    """

    def __init__(self, n_points: int):
        """:param n_points: N + 1, the number of states c_k .. c_{k+N}."""
        self.msg = MultiDOFJointTrajectory()
        self.msg.joint_names = ['com']
        self._translations, self._velocities, self._accelerations = [], [], []
        self._times = []
        for _ in range(n_points):
            tr, vel, acc = Transform(), Twist(), Twist()
            tr.rotation.w = 1.0
            point = MultiDOFJointTrajectoryPoint(transforms=[tr], velocities=[vel],
                                                 accelerations=[acc])
            self.msg.points.append(point)
            self._translations.append(tr.translation)
            self._velocities.append(vel.linear)
            self._accelerations.append(acc.linear)
            self._times.append(point.time_from_start)
        self._period_ns: int | None = None
        self._com_height: float | None = None

    @property
    def n_points(self) -> int:
        """Number of points N + 1."""
        return len(self._times)

    def fill(self, com: np.ndarray, stamp_ns: int, frame_id: str, period: float,
             com_height: float) -> MultiDOFJointTrajectory:
        """
        Write a predicted state sequence (arguments of :func:`com_trajectory_msg`).

        :param com: (N + 1, 3, 2) states c_k .. c_{k+N}; N + 1 must be ``n_points``.
        :return: The message (always the same object).
        :raises ValueError: If ``com`` has another number of points.
        """
        if len(com) != self.n_points:
            raise ValueError(f'com has {len(com)} points, the buffer {self.n_points}')
        msg = self.msg
        fill_stamp(msg.header.stamp, stamp_ns)
        msg.header.frame_id = frame_id
        T_ns = seconds_to_ns(period)
        if T_ns != self._period_ns:
            for j, duration in enumerate(self._times):
                fill_stamp(duration, j * T_ns)
            self._period_ns = T_ns
        c_z = float(com_height)
        if c_z != self._com_height:
            for tr in self._translations:
                tr.z = c_z
            self._com_height = c_z
        values = np.asarray(com, dtype=float).reshape(len(com), 6).tolist()
        for (px, py, vx, vy, ax, ay), tr, vel, acc in zip(
                values, self._translations, self._velocities, self._accelerations):
            tr.x, tr.y = px, py
            vel.x, vel.y = vx, vy
            acc.x, acc.y = ax, ay
        return msg


class PathBuffer:
    """
    A ``nav_msgs/Path`` of a fixed number of planar points, allocated once, filled per tick.

    Pose j is stamped ``stamp + (j + 1) T`` as in :func:`path_msg`, whose content :meth:`fill`
    reproduces; the PoseStamped objects are reused (rclpy serialises at ``publish()``).
    """

    def __init__(self, n_points: int):
        """:param n_points: N, the number of points z_{k+1} .. z_{k+N}."""
        self.msg = Path()
        self._headers, self._positions = [], []
        for _ in range(n_points):
            pose = PoseStamped()
            pose.pose.orientation.w = 1.0
            self.msg.poses.append(pose)
            self._headers.append(pose.header)
            self._positions.append(pose.pose.position)
        self._frame_id: str | None = None
        self._z: float | None = None

    @property
    def n_points(self) -> int:
        """Number of poses N."""
        return len(self._positions)

    def fill(self, points: np.ndarray, stamp_ns: int, frame_id: str, period: float,
             z: float = 0.0) -> Path:
        """
        Write planar points (arguments of :func:`path_msg`).

        :param points: (N, 2) points [m]; N must be ``n_points``.
        :return: The message (always the same object).
        :raises ValueError: If ``points`` has another number of points.
        """
        if len(points) != self.n_points:
            raise ValueError(f'{len(points)} points, the buffer has {self.n_points}')
        msg = self.msg
        fill_stamp(msg.header.stamp, stamp_ns)
        msg.header.frame_id = frame_id
        if frame_id != self._frame_id:
            for header in self._headers:
                header.frame_id = frame_id
            self._frame_id = frame_id
        z = float(z)
        if z != self._z:
            for position in self._positions:
                position.z = z
            self._z = z
        T_ns = seconds_to_ns(period)
        n = self.n_points
        secs, nanosecs = divmod(int(stamp_ns) + T_ns * np.arange(1, n + 1, dtype=np.int64), NS)
        xy = np.asarray(points, dtype=float).reshape(n, 2).tolist()
        for header, position, sec, nanosec, (x, y) in zip(
                self._headers, self._positions, secs.tolist(), nanosecs.tolist(), xy):
            stamp = header.stamp
            stamp.sec, stamp.nanosec = sec, nanosec
            position.x, position.y = x, y
        return msg


def points_msg(points: np.ndarray, z: float = 0.0) -> list[Point]:
    """
    Convert (k, 2) planar points to ``geometry_msgs/Point`` at height ``z``.

    :return: The points.
    """
    return [Point(x=float(p[0]), y=float(p[1]), z=float(z)) for p in points]


# ---------------------------------------------------------------------------- markers
#: RGBA colours of the marker namespaces.
MARKER_COLOURS = {
    'footsteps/ref': (0.6, 0.6, 0.6, 0.8),
    'footsteps/actual/left': (0.1, 0.4, 1.0, 1.0),
    'footsteps/actual/right': (1.0, 0.3, 0.1, 1.0),
    'double_support': (0.8, 0.2, 0.8, 0.6),
    'ff_polygon': (1.0, 0.8, 0.0, 0.9),
    'safety_zones': (0.2, 0.8, 0.2, 0.5),
    'zmp_preview': (1.0, 0.0, 0.0, 1.0),
    'com_preview': (0.0, 0.0, 1.0, 1.0),
}


def _strip(ns: str, marker_id: int, stamp_ns: int, frame_id: str, points: np.ndarray,
           z: float, closed: bool, width: float = 0.003) -> Marker:
    m = Marker()
    m.header.stamp = ns_to_stamp(stamp_ns)
    m.header.frame_id = frame_id
    colour = MARKER_COLOURS[ns if ns in MARKER_COLOURS else ns.rsplit('/', 1)[0]]
    m.ns = ns.rsplit('/', 1)[0] if ns.startswith('footsteps/actual') else ns
    m.id = marker_id
    m.type = Marker.LINE_STRIP
    m.action = Marker.ADD
    m.pose.orientation.w = 1.0
    m.scale.x = width
    m.color.r, m.color.g, m.color.b, m.color.a = colour
    pts = np.asarray(points, dtype=float)
    if closed and len(pts):
        pts = np.vstack([pts, pts[:1]])
    m.points = points_msg(pts, z)
    return m


def markers_msg(result, config: WalkingConfig, stamp_ns: int) -> MarkerArray:
    """
    Build the RViz markers of a result, all LINE_STRIPs in ``gait.frame_id`` after one DELETEALL.

    Namespaces: ``footsteps/ref`` (reference ZMP rectangles d_z of the steps from the stance
    feet on), ``footsteps/actual`` (adapted rectangles, blue left, red right), ``double_support``
    (the rectangle of each double-support sample of the window at p(theta) (10), shrunk by
    ``ds_margin``), ``ff_polygon`` (hull of the two feet of the F-F double support), ``safety_
    zones`` (box (13) of each step that is not landed, in its predecessor's frame),
    ``zmp_preview`` (z_k .. z_{k+N} on the ground) and ``com_preview`` (CoM at height c_z).

    :param result: An :class:`~walking_mpc.mpc.MpcResult`.
    :param config: The configuration in force.
    :param stamp_ns: Stamp [ns].
    :return: The marker array.
    """
    frame = config.gait.frame_id
    bounds = config.mpc.zmp_bounds
    out = MarkerArray()
    clear = Marker()
    clear.header.frame_id = frame
    clear.header.stamp = ns_to_stamp(stamp_ns)
    clear.action = Marker.DELETEALL
    out.markers.append(clear)
    reports = result.footsteps
    by = {r.index: r for r in reports}
    landed = [r.index for r in reports if r.landed]
    first = max((landed[-1] if landed else 1) - 1, 0)
    for r in reports:
        if r.index < first:
            continue
        out.markers.append(_strip('footsteps/ref', r.index, stamp_ns, frame,
                                  Rectangle.from_bounds(bounds).corners(r.ref[:2], r.ref[2]),
                                  0.0, True))
        out.markers.append(_strip(f'footsteps/actual/{r.side}', r.index, stamp_ns, frame,
                                  Rectangle.from_bounds(bounds).corners(r.actual[:2],
                                                                        r.actual[2]),
                                  0.001, True, 0.005 if r.variable else 0.003))
        if r.index - 1 in by and not r.landed:
            prev = by[r.index - 1]
            lo, hi = safety_zone_box(config.gait, prev.side)
            box = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
            corners = prev.actual[:2] + box @ rotation(float(prev.actual[2])).T
            out.markers.append(_strip('safety_zones', r.index, stamp_ns, frame, corners, 0.0,
                                      True))
    win = result.window
    if win is not None and reports:
        margin = config.mpc.ds_margin
        shrunk = tuple(max(b - margin, 0.0) for b in bounds)
        by_index = {r.index: r for r in reports}
        for j in range(win.N):
            if win.kind[j] != DOUBLE:
                continue
            if win.ff[j]:
                a, b = by_index.get(int(win.step_a[j])), by_index.get(int(win.step_b[j]))
                if a is None or b is None:
                    continue
                hull = convex_hull(np.vstack([
                    Rectangle.from_bounds(bounds).corners(a.actual[:2], a.actual[2]),
                    Rectangle.from_bounds(bounds).corners(b.actual[:2], b.actual[2])]))
                out.markers.append(_strip('ff_polygon', j, stamp_ns, frame, hull, 0.002, True))
            else:
                out.markers.append(_strip('double_support', j, stamp_ns, frame,
                                          Rectangle.from_bounds(shrunk).corners(
                                              win.centres[j], float(win.yaw[j])), 0.002, True))
    zmp = np.vstack([result.zmp_now[None, :], result.zmp])
    out.markers.append(_strip('zmp_preview', 0, stamp_ns, frame, zmp, 0.003, False))
    out.markers.append(_strip('com_preview', 0, stamp_ns, frame, result.com[:, 0],
                              config.lipm.com_height, False))
    return out
