# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The CoM conventions: estimates in (``com_state``, ``zmp_measured``), plans out and back in.

``com_state`` (nav_msgs/Odometry): pose.position = (c_x, c_y, c_z), twist.linear = CoM velocity,
child frame ``com`` axis-aligned with the world. ``zmp_measured``/``zmp`` (PointStamped): the
ZMP on the ground. The only formula is the LIPM relation (1) read backwards,
c'' = g / c_z (c - z), which turns a measured ZMP z into the CoM acceleration.

``com_trajectory`` (trajectory_msgs/MultiDOFJointTrajectory, joint ``com``): points
j = 0..N at ``time_from_start`` j T after ``header.stamp``, ``transforms[0].translation`` =
(x, y, c_z), ``velocities[0].linear`` and ``accelerations[0].linear`` the CoM velocity and
acceleration. The jerk is constant between points, so a consumer interpolates exactly: the
plant reads the jerks (:func:`jerk_plan_from_msg`), the IK the cubic
(:func:`com_plan_from_msg`). ``zmp_preview`` (nav_msgs/Path): z_{k+1} .. z_{k+N}, pose j stamped
``header.stamp + (j + 1) T``. ``push`` (geometry_msgs/WrenchStamped): a force on the CoM.

Readers raise :class:`~walking_mpc.exceptions.StateError`; writers fill preallocated messages
in place (rclpy serialises at ``publish()``, so reusing the object never changes a message
already sent).
"""
from __future__ import annotations

import math
import struct
from typing import NamedTuple

from geometry_msgs.msg import PointStamped, PoseStamped, Transform, Twist, WrenchStamped
from nav_msgs.msg import Odometry, Path
import numpy as np
from rclpy.serialization import deserialize_message
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from walking_mpc.exceptions import StateError, WalkingMpcError
from walking_mpc.lipm_plant import JerkPlan

from .serialized import SerializedImage
from .time import duration_to_ns, fill_stamp, NS, seconds_to_ns, stamp_to_ns


# ---------------------------------------------------------------------------- estimates in
class Stamp(NamedTuple):
    """``builtin_interfaces/Time`` read from CDR bytes."""

    sec: int
    nanosec: int


class Header(NamedTuple):
    """``std_msgs/Header`` read from CDR bytes (what the input gate checks)."""

    stamp: Stamp
    frame_id: str


#: Bytes from nav_msgs/Odometry's pose.pose.position to its twist.twist.linear: the rest of the
#: pose (position, orientation: 7 float64) and its covariance (36 float64).
_POSE_TO_TWIST = (7 + 36) * 8


#: The CDR encapsulations the byte readers below implement (XCDR1 / plain CDR): the byte
#: order of each. Any other (XCDR2, parameter lists) is read by rclpy's deserializer.
_BYTE_ORDERS = {b'\x00\x01': '<', b'\x00\x00': '>'}


def _order(msg: bytes, msg_type) -> tuple[str | None, object]:
    """(byte order, None) for an encapsulation read here, else (None, the rclpy message)."""
    order = _BYTE_ORDERS.get(bytes(msg[:2]))
    if order is not None:
        return order, None
    try:
        return None, deserialize_message(bytes(msg), msg_type)
    except Exception as exc:                            # noqa: BLE001 (any decoding error)
        raise StateError(f'not a serialized {msg_type.__name__} (encapsulation '
                         f'{bytes(msg[:2]).hex()}: {exc})') from None


def odometry_fields(msg) -> tuple:
    """
    Read the header, CoM position and velocity of a ``com_state``, unchecked.

    :param msg: nav_msgs/Odometry, or its serialized CDR bytes (a raw subscription: read here
        without rclpy's conversion of the whole message, two covariance matrices included).
    :return: (header, (2, 2) rows position, velocity; columns x, y).
    :raises StateError: If the bytes are not an Odometry.
    """
    if isinstance(msg, bytes):
        order, decoded = _order(msg, Odometry)
        msg = msg if decoded is None else decoded
    if not isinstance(msg, bytes):
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        return msg.header, np.array([[p.x, p.y], [v.x, v.y]], dtype=float)
    try:
        sec, nanosec, n = struct.unpack_from(order + 'iII', msg, 4)
        frame_id = msg[16:15 + n].decode()
        at = 16 + n
        at += -(at - 4) % 4                         # CDR aligns from the end of the 4-byte
        (n_child,) = struct.unpack_from(order + 'I', msg, at)    # encapsulation header
        at += 4 + n_child
        at += -(at - 4) % 8
        px, py = struct.unpack_from(order + '2d', msg, at)
        vx, vy = struct.unpack_from(order + '2d', msg, at + _POSE_TO_TWIST)
    except (struct.error, IndexError, UnicodeDecodeError) as exc:
        raise StateError(f'com_state is not a serialized nav_msgs/Odometry: {exc}') from None
    return Header(Stamp(sec, nanosec), frame_id), np.array([[px, py], [vx, vy]])


def _header_end(msg: bytes, order: str) -> tuple[Header, int]:
    """Header of a CDR message that starts with one, and the offset after its frame_id."""
    sec, nanosec, n = struct.unpack_from(order + 'iII', msg, 4)
    if n == 0 or 16 + n > len(msg):
        raise struct.error(f'frame_id of {n} bytes in a {len(msg)}-byte message')
    return Header(Stamp(sec, nanosec), msg[16:15 + n].decode()), 16 + n


def point_fields(msg) -> tuple:
    """
    Read the header and (x, y) of a ``zmp_measured``, unchecked.

    :param msg: geometry_msgs/PointStamped, or its serialized CDR bytes (a raw subscription).
    :return: (header, (2,) x, y).
    :raises StateError: If the bytes are not a PointStamped.
    """
    if isinstance(msg, bytes):
        order, decoded = _order(msg, PointStamped)
        msg = msg if decoded is None else decoded
    if not isinstance(msg, bytes):
        return msg.header, np.array([msg.point.x, msg.point.y], dtype=float)
    try:
        header, at = _header_end(msg, order)
        at += -(at - 4) % 8
        x, y, _ = struct.unpack_from(order + '3d', msg, at)
    except (struct.error, IndexError, UnicodeDecodeError) as exc:
        raise StateError(f'zmp_measured is not a serialized geometry_msgs/PointStamped: '
                         f'{exc}') from None
    return header, np.array([x, y])


def twist_fields(msg) -> tuple[float, float, float]:
    """
    Velocity goal (vx, vy, wz) of a ``cmd_vel``: a Twist or its serialized CDR bytes.

    :raises StateError: If the bytes are not a geometry_msgs/Twist.
    """
    if isinstance(msg, bytes):
        order, decoded = _order(msg, Twist)
        msg = msg if decoded is None else decoded
    if not isinstance(msg, bytes):
        return velocity_goal_from_twist(msg)
    try:
        vx, vy, _, _, _, wz = struct.unpack_from(order + '6d', msg, 4)
    except (struct.error, IndexError) as exc:
        raise StateError(f'cmd_vel is not a serialized geometry_msgs/Twist: {exc}') from None
    return vx, vy, wz


def com_from_odometry(msg) -> np.ndarray:
    """
    Read the CoM position and velocity of a ``com_state`` message.

    :param msg: Odometry (or its CDR bytes): pose.position x, y and twist.twist.linear x, y,
        world frame.
    :return: (2, 2) rows position, velocity; columns x, y.
    :raises StateError: If a value is not finite (or the bytes are not an Odometry).
    """
    return check_com(odometry_fields(msg)[1])


def check_com(arr: np.ndarray) -> np.ndarray:
    """
    Check that a (2, 2) CoM position and velocity is finite.

    :return: ``arr``.
    :raises StateError: If a value is not finite.
    """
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


def push_from_msg(msg: WrenchStamped, mass: float, max_force: float = math.inf) -> np.ndarray:
    """
    Check a ``push`` message and convert its force to an acceleration F / m.

    :param msg: The wrench; only force x, y act on the LIPM (force z and the torque are
        checked, then ignored). The header is the input gate's business.
    :param mass: Robot mass m [kg].
    :param max_force: Plausibility bound on |F| (x, y, z) [N].
    :return: Acceleration (2,) [m/s^2].
    :raises StateError: If the force or the torque is not finite, or |F| exceeds
        ``max_force``.
    """
    f, m = msg.wrench.force, msg.wrench.torque
    if not all(math.isfinite(v) for v in (f.x, f.y, f.z)):
        raise StateError('force is not finite')
    if not all(math.isfinite(v) for v in (m.x, m.y, m.z)):
        raise StateError('torque is not finite')
    norm = math.sqrt(f.x * f.x + f.y * f.y + f.z * f.z)
    if norm > max_force:
        raise StateError(f'|force| {norm:.6g} N exceeds push_max_force {max_force:g} N')
    return np.array([f.x, f.y]) / mass


# ---------------------------------------------------------------------------- plans in
def _check_frame(msg, frame_id: str | None) -> None:
    if frame_id is not None and msg.header.frame_id != frame_id:
        raise StateError(f'frame {msg.header.frame_id!r} is not {frame_id!r}')


def read_com_trajectory(msg: MultiDOFJointTrajectory, frame_id: str | None = None,
                        max_points: int | None = None, need_velocities: bool = True,
                        min_points: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                      np.ndarray]:
    """
    Check a ``com_trajectory`` message and read its knots.

    :param msg: The trajectory.
    :param frame_id: The expected ``header.frame_id`` (None: not checked here).
    :param max_points: Size bound (None: none).
    :param need_velocities: Refuse points without a velocity (else read as zero).
    :param min_points: Fewest points accepted.
    :return: times (K,) absolute [ns] (int64), positions, velocities, accelerations (K, 3).
    :raises StateError: If the frame, joint names, sizes, times or values are wrong.
    """
    _check_frame(msg, frame_id)
    if list(msg.joint_names) != ['com']:
        raise StateError(f"joint_names must be ['com'], got {list(msg.joint_names)}")
    n = len(msg.points)
    if n < min_points:
        raise StateError(f'needs at least {min_points} point(s), got {n}')
    if max_points is not None and n > max_points:
        raise StateError(f'{n} points exceed max_points {max_points}')
    stamp = stamp_to_ns(msg.header.stamp)
    times = np.empty(n, dtype=np.int64)
    values = np.zeros((n, 3, 3))
    for j, pt in enumerate(msg.points):
        if not pt.transforms or not pt.accelerations or (need_velocities and not pt.velocities):
            raise StateError(f'point {j} needs a transform, a velocity and an acceleration'
                             if need_velocities else
                             f'point {j} lacks a transform or an acceleration')
        tr, acc = pt.transforms[0].translation, pt.accelerations[0].linear
        values[j, 0] = tr.x, tr.y, tr.z
        if pt.velocities:
            lin = pt.velocities[0].linear
            values[j, 1] = lin.x, lin.y, lin.z
        values[j, 2] = acc.x, acc.y, acc.z
        times[j] = stamp + duration_to_ns(pt.time_from_start)
    if not np.all(np.isfinite(values)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(values), axis=(1, 2)))[0])
        raise StateError(f'point {bad} has non-finite values')
    return times, values[:, 0], values[:, 1], values[:, 2]


def jerk_plan_from_msg(msg: MultiDOFJointTrajectory,
                       frame_id: str | None = None) -> JerkPlan:
    """
    Check a ``com_trajectory`` message and extract its jerk profile (the plant's input).

    :param msg: The trajectory (velocities optional).
    :param frame_id: The expected ``header.frame_id`` (None: not checked here).
    :return: The plan, ``stamp_ns`` = ``header.stamp``.
    :raises StateError: If the frame, joint names, sizes, times or values are wrong.
    """
    times, pos, vel, acc = read_com_trajectory(msg, frame_id, need_velocities=False,
                                               min_points=2)
    if np.any(np.diff(times) <= 0):
        raise StateError('time_from_start must be strictly increasing')
    plan = JerkPlan.from_accelerations(times, acc[:, :2], stamp_to_ns(msg.header.stamp))
    if vel is not None and np.all(np.isfinite(vel[0, :2])):    # where the plan starts
        plan.start = np.array([pos[0, :2], vel[0, :2], acc[0, :2]], dtype=float)
    return plan


def com_plan_from_msg(msg: MultiDOFJointTrajectory, frame_id: str | None = None,
                      max_points: int | None = 10000, horizon: float | None = None):
    """
    Check a ``com_trajectory`` message and build its cubic plan (absolute times [s]).

    :param msg: The trajectory.
    :param frame_id: The expected ``header.frame_id`` (None: not checked here).
    :param max_points: Size bound of the message.
    :param horizon: Keep (check, execute) the points up to this time after the first [s]
        (the plan's executed part; None: every point).
    :return: :class:`walking_mpc.ik.com_plan.CubicComPlan`.
    :raises StateError: If the frame, names, sizes, times or values are wrong, or beyond the
        plausibility bounds (|p| <= 1e4 m, |v| <= 100 m/s, |a| <= 1e4 m/s^2).
    """
    from walking_mpc.ik.com_plan import CubicComPlan

    times, p, v, a = read_com_trajectory(msg, frame_id, max_points)
    try:
        return CubicComPlan(times * 1e-9, p, v, a, horizon)
    except WalkingMpcError as exc:
        raise StateError(str(exc)) from None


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

    :param state: (2+, 2) CoM state (the acceleration is not part of Odometry).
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


class ComTrajectoryBuffer:
    """
    A ``com_trajectory`` message of a fixed number of points, allocated once, filled per tick.

    The points, their Transform/Twist objects and ``time_from_start`` are created at
    construction; :meth:`fill` writes the stamp and the states in place (the times and c_z only
    when the period or the height changed).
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
        self._values = np.zeros((n_points, 6))
        self._image: SerializedImage | None = None
        self._image_key: tuple | None = None

    @property
    def n_points(self) -> int:
        """Number of points N + 1."""
        return len(self._times)

    def serialized(self) -> bytes:
        """
        Return the CDR image of :attr:`msg` as last filled (``publish()`` without conversion).

        :return: ``serialize_message(msg)``, patched in place while the frame, the period and
            c_z stay the same.
        """
        msg = self.msg
        key = (msg.header.frame_id, self._period_ns, self._com_height)
        if self._image is None or key != self._image_key:
            floats = []
            for tr, vel, acc in zip(self._translations, self._velocities, self._accelerations):
                floats += [(tr, 'x'), (tr, 'y'), (vel, 'x'), (vel, 'y'), (acc, 'x'), (acc, 'y')]
            stamp = msg.header.stamp
            self._image = SerializedImage(msg, floats, [(stamp, 'sec'), (stamp, 'nanosec')])
            self._image_key = key
        stamp = msg.header.stamp
        self._image.write(self._values.ravel(), np.array([stamp.sec, stamp.nanosec]))
        return self._image.to_bytes()

    def fill(self, com: np.ndarray, stamp_ns: int, frame_id: str, period: float,
             com_height: float) -> MultiDOFJointTrajectory:
        """
        Write a predicted state sequence.

        :param com: (N + 1, 3, 2) states c_k .. c_{k+N}; N + 1 must be ``n_points``.
        :param stamp_ns: ``header.stamp`` [ns], the time of c_k.
        :param frame_id: World frame.
        :param period: T [s]; point j is at j T.
        :param com_height: c_z [m].
        :return: The message (always the same object).
        :raises StateError: If ``com`` has another number of points.
        """
        if len(com) != self.n_points:
            raise StateError(f'com has {len(com)} points, the buffer {self.n_points}')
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
        self._values = np.asarray(com, dtype=float).reshape(len(com), 6)
        for (px, py, vx, vy, ax, ay), tr, vel, acc in zip(
                self._values.tolist(), self._translations, self._velocities,
                self._accelerations):
            tr.x, tr.y = px, py
            vel.x, vel.y = vx, vy
            acc.x, acc.y = ax, ay
        return msg


class PathBuffer:
    """
    A ``nav_msgs/Path`` of a fixed number of planar points, allocated once, filled per tick.

    Pose j is stamped ``stamp + (j + 1) T`` (a preview z_{k+1..k+N}); the PoseStamped objects
    are reused.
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
        self._xy = np.zeros((n_points, 2))
        self._stamps = np.zeros((n_points + 1, 2), dtype=np.int64)
        self._image: SerializedImage | None = None
        self._image_key: tuple | None = None

    @property
    def n_points(self) -> int:
        """Number of poses N."""
        return len(self._positions)

    def serialized(self) -> bytes:
        """
        Return the CDR image of :attr:`msg` as last filled (``publish()`` without conversion).

        :return: ``serialize_message(msg)``, patched in place while the frame and z stay.
        """
        key = (self._frame_id, self._z)
        if self._image is None or key != self._image_key:
            floats = [f for p in self._positions for f in ((p, 'x'), (p, 'y'))]
            ints = [f for st in [self.msg.header.stamp] + [h.stamp for h in self._headers]
                    for f in ((st, 'sec'), (st, 'nanosec'))]
            self._image = SerializedImage(self.msg, floats, ints)
            self._image_key = key
        self._image.write(self._xy.ravel(), self._stamps.ravel())
        return self._image.to_bytes()

    def fill(self, points: np.ndarray, stamp_ns: int, frame_id: str, period: float,
             z: float = 0.0) -> Path:
        """
        Write planar points.

        :param points: (N, 2) points [m]; N must be ``n_points``.
        :param stamp_ns: Time of sample k [ns].
        :param frame_id: World frame.
        :param period: T [s].
        :param z: Height of every pose [m].
        :return: The message (always the same object).
        :raises StateError: If ``points`` has another number of points.
        """
        if len(points) != self.n_points:
            raise StateError(f'{len(points)} points, the buffer has {self.n_points}')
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
        secs, nanosecs = divmod(int(stamp_ns) + T_ns * np.arange(0, n + 1, dtype=np.int64), NS)
        self._stamps[:, 0], self._stamps[:, 1] = secs, nanosecs
        self._xy = np.asarray(points, dtype=float).reshape(n, 2)
        for header, position, sec, nanosec, (x, y) in zip(
                self._headers, self._positions, secs[1:].tolist(), nanosecs[1:].tolist(),
                self._xy.tolist()):
            stamp = header.stamp
            stamp.sec, stamp.nanosec = sec, nanosec
            position.x, position.y = x, y
        return msg
