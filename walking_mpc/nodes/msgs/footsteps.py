# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The footsteps convention: ``footsteps``, ``footsteps/ref``, ``footsteps/actual``.

trajectory_msgs/MultiDOFJointTrajectory, one point per step:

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

A negative ``time_from_start`` (a touch-down in the past, as in ``footsteps/actual``) is a
normalised Duration (sec < 0, 0 <= nanosec < 1e9). Readers raise
:class:`~walking_mpc.exceptions.PlanError` (the generator's plan input) or
:class:`~walking_mpc.exceptions.StateError` (the IK's swing targets).
"""
from __future__ import annotations

import math
from typing import Sequence

from geometry_msgs.msg import Quaternion, Transform
import numpy as np
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from walking_mpc.exceptions import PlanError, StateError
from walking_mpc.footsteps import Footstep, FootstepPlan
from walking_mpc.lipm import MAX_POSITION
from walking_mpc.params import GaitParams

from .serialized import SerializedImage
from .time import duration_to_ns, fill_stamp, NS, ns_to_duration, ns_to_stamp, seconds_to_ns
from .time import stamp_to_ns

#: Joint name of each side in footstep trajectories, and back.
SOLE_NAMES = {'left': 'left_sole', 'right': 'right_sole'}
SIDES_OF = {v: k for k, v in SOLE_NAMES.items()}

#: Largest unit-norm error of any quaternion read, and largest roll/pitch component of a
#: yaw-only one (footsteps); one tolerance for every pose input.
QUATERNION_TOLERANCE = 1e-6


# ---------------------------------------------------------------------------- orientation
def yaw_to_quaternion(yaw: float) -> Quaternion:
    """
    Quaternion of a rotation ``yaw`` [rad] about z.

    :param yaw: Angle [rad].
    :return: (x, y, z, w) = (0, 0, sin(yaw / 2), cos(yaw / 2)).
    """
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def check_unit_quaternion(q) -> tuple[float, float, float, float]:
    """
    Check that a quaternion is finite and of unit norm (within ``QUATERNION_TOLERANCE``).

    :param q: A ``geometry_msgs/Quaternion``.
    :return: (x, y, z, w).
    :raises StateError: If it is not finite or not unit.
    """
    values = (q.x, q.y, q.z, q.w)
    if not all(math.isfinite(v) for v in values):
        raise StateError('quaternion is not finite')
    if abs(math.sqrt(sum(v * v for v in values)) - 1.0) > QUATERNION_TOLERANCE:
        raise StateError(f'quaternion {values} is not unit')
    return values


def quaternion_to_yaw(q: Quaternion) -> float:
    """
    Yaw of a yaw-only unit quaternion.

    :param q: The quaternion.
    :return: Yaw [rad] in (-pi, pi].
    :raises StateError: If it is not finite, not unit, or rotates about x or y.
    """
    values = check_unit_quaternion(q)
    if abs(q.x) > QUATERNION_TOLERANCE or abs(q.y) > QUATERNION_TOLERANCE:
        raise StateError(f'quaternion {values} is not a rotation about z only')
    return 2.0 * math.atan2(q.z, q.w) if q.w >= 0 else 2.0 * math.atan2(-q.z, -q.w)


def pose_from_transform(transform):
    """
    Read a pose (translation, unit quaternion) as a ``pinocchio.SE3``.

    :param transform: A ``geometry_msgs/Transform`` (or anything with ``translation`` and
        ``rotation``, such as a Pose seen through :func:`pose_from_msg`).
    :return: The pose.
    :raises StateError: If the rotation is not a unit quaternion, or the translation is not
        finite or beyond ``lipm.MAX_POSITION``.
    """
    import pinocchio as pin     # only the IK side needs it

    x, y, z, w = check_unit_quaternion(transform.rotation)
    tr = transform.translation
    p = np.array([tr.x, tr.y, tr.z], dtype=float)
    if not np.all(np.isfinite(p)):
        raise StateError('translation is not finite')
    if np.abs(p).max() > MAX_POSITION:
        raise StateError(f'translation {p.tolist()} exceeds {MAX_POSITION:g} m')
    q = pin.Quaternion(w, x, y, z)
    q.normalize()
    return pin.SE3(q.matrix(), p)


class _PoseAsTransform:
    """geometry_msgs/Pose seen as a Transform (translation, rotation)."""

    def __init__(self, pose):
        self.translation, self.rotation = pose.position, pose.orientation


def pose_from_msg(pose):
    """
    Read a ``geometry_msgs/Pose`` as a ``pinocchio.SE3`` (rules of :func:`pose_from_transform`).

    :raises StateError: If it is not finite, not unit or too far.
    """
    return pose_from_transform(_PoseAsTransform(pose))


# ---------------------------------------------------------------------------- readers
def _check_size(msg, max_points: int | None) -> None:
    if max_points is not None and (len(msg.points) > max_points
                                   or len(msg.joint_names) > max_points):
        raise PlanError(f'{len(msg.points)} points exceed max_points {max_points}', None,
                        'size')


def trajectory_sizes(data: bytes, max_names: int) -> tuple[int, int | None]:
    """
    Lengths of ``joint_names`` and ``points`` of a serialized MultiDOFJointTrajectory.

    Read from the CDR bytes, before any deserialisation (which would build every element):
    the names are walked only when there are at most ``max_names`` of them.

    :param data: CDR bytes (a raw subscription).
    :param max_names: Most names walked to reach the length of ``points``.
    :return: (len(joint_names), len(points)), the second None when not reached (too many
        names).
    :raises PlanError: If the bytes are not a MultiDOFJointTrajectory (rule ``size``).
    """
    import struct
    try:
        order = '<' if data[1] == 1 else '>'
        (n_frame,) = struct.unpack_from(order + 'I', data, 12)
        at = 16 + n_frame
        at += -(at - 4) % 4
        (n_names,) = struct.unpack_from(order + 'I', data, at)
        at += 4
        if n_names > max_names:
            return n_names, None
        for _ in range(n_names):
            (n,) = struct.unpack_from(order + 'I', data, at)
            at += 4 + n
            at += -(at - 4) % 4
        (n_points,) = struct.unpack_from(order + 'I', data, at)
    except (struct.error, IndexError) as exc:
        raise PlanError(f'not a serialized MultiDOFJointTrajectory: {exc}', rule='size') \
            from None
    return n_names, n_points


#: Serialized bytes allowed per plan step (a step with a transform, a velocity and an
#: acceleration and its name takes about 200), plus a fixed allowance for the header.
PLAN_BYTES_PER_STEP, PLAN_BYTES_FIXED = 1024, 4096


def trajectory_from_cdr(data: bytes, max_steps: int) -> MultiDOFJointTrajectory:
    """
    Deserialise a footstep plan once its sizes are checked on its CDR bytes.

    :param max_steps: Most entries of ``joint_names`` and ``points``; at most
        ``PLAN_BYTES_FIXED + PLAN_BYTES_PER_STEP * max_steps`` bytes.
    :raises PlanError: With the refusal (rule ``size``), before deserialisation when it can.
    """
    from rclpy.serialization import deserialize_message
    max_bytes = PLAN_BYTES_FIXED + PLAN_BYTES_PER_STEP * max_steps
    try:
        n_names, n_points = trajectory_sizes(data, max_steps)
    except PlanError as exc:
        raise PlanError(f'plan refused (rule size): {exc}', rule='size') from None
    too_many = [f'{field} has {n} entries > max_plan_steps {max_steps}'
                for field, n in (('joint_names', n_names), ('points', n_points))
                if n is not None and n > max_steps]
    if len(data) > max_bytes:
        too_many.append(f'{len(data)} bytes serialized > {max_bytes} '
                        f'({PLAN_BYTES_PER_STEP} per step of max_plan_steps)')
    if too_many:
        raise PlanError('plan refused before deserialisation (rule size): '
                        + '; '.join(too_many), rule='size')
    try:
        msg = deserialize_message(data, MultiDOFJointTrajectory)
    except Exception as exc:            # noqa: B902 -- rclpy's errors are not typed
        raise PlanError(f'plan refused (rule size): not a serialized MultiDOFJointTrajectory: '
                        f'{type(exc).__name__}: {exc}', rule='size') from None
    return msg


def check_trajectory_size(msg: MultiDOFJointTrajectory, max_steps: int) -> None:
    """
    Refuse a plan message with more than ``max_steps`` names or points.

    :raises PlanError: With the refusal (rule ``size``).
    """
    too_many = [f'{field} has {n} entries > max_plan_steps {max_steps}'
                for field, n in (('joint_names', len(msg.joint_names)),
                                 ('points', len(msg.points))) if n > max_steps]
    if too_many:
        raise PlanError('plan refused (rule size): ' + '; '.join(too_many), rule='size')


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
        except StateError as exc:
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


def steps_from_msg(msg: MultiDOFJointTrajectory, frame_id: str | None = None,
                   max_points: int | None = 10000) -> list:
    """
    Check a ``footsteps/actual`` message and convert it to swing targets (absolute times [s]).

    :param msg: The trajectory.
    :param frame_id: The expected ``header.frame_id`` (None: not checked here).
    :param max_points: Size bound of the message (None: no bound).
    :return: ``[walking_mpc.ik.swing.StepTarget]``, touch-down times non-decreasing.
    :raises PlanError: If the frame, names, sizes, times or values are wrong, or a position
        exceeds ``lipm.MAX_POSITION``.
    """
    from walking_mpc.ik.swing import StepTarget     # pinocchio: the IK side only

    if frame_id is not None and msg.header.frame_id != frame_id:
        raise PlanError(f'frame {msg.header.frame_id!r} is not {frame_id!r}', None, 'frame')
    if not msg.points:
        raise PlanError('no footsteps', None, 'length')
    _check_size(msg, max_points)
    if len(msg.joint_names) != len(msg.points):
        raise PlanError(f'{len(msg.joint_names)} names for {len(msg.points)} steps', None,
                        'structure')
    t0_ns = stamp_to_ns(msg.header.stamp)
    steps = []
    last = -math.inf
    for i, (name, pt) in enumerate(zip(msg.joint_names, msg.points)):
        if name not in SIDES_OF:
            raise PlanError(f'step {i}: side {name!r} is not left_sole or right_sole', i, 'side')
        if not pt.transforms:
            raise PlanError(f'step {i} has no transform', i, 'structure')
        t = (t0_ns + duration_to_ns(pt.time_from_start)) * 1e-9
        if t < last:
            raise PlanError(f'step {i}: touch-down times must not decrease', i, 'time')
        last = t
        try:
            pose = pose_from_transform(pt.transforms[0])
        except StateError as exc:
            raise PlanError(f'step {i}: {exc}', i, 'structure') from None
        steps.append(StepTarget(SIDES_OF[name], pose, t))
    return steps


# ---------------------------------------------------------------------------- writers
def footstep_rows(reports: Sequence, use_actual: bool = True) -> tuple:
    """
    Select the footsteps of a result that :class:`FootstepsBuffer` writes, as plain values.

    The rows start at the current stance feet (the last two landed steps). Step 1's time is the
    begin of its double support (``touchdown`` of the next step minus its double and single
    supports). The rows are the whole content of the message apart from its stamps, so they
    are also the key by which :class:`FootstepsBuffer` decides to rebuild.

    :param reports: The step reports of a tick (``StepReport`` list: ``index``, ``side``,
        ``ref``, ``actual``, ``landed``, ``touchdown_time``, ``ds_duration``,
        ``ss_duration``).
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


def _rows_msg(rows, stamp_ns: int, frame_id: str) -> MultiDOFJointTrajectory:
    """Build a trajectory of ``(side, x, y, yaw, time_from_start [ns])`` rows."""
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = frame_id
    msg.header.stamp = ns_to_stamp(stamp_ns)
    for side, x, y, yaw, d_ns in rows:
        tr = Transform()
        tr.translation.x, tr.translation.y = float(x), float(y)
        tr.rotation = yaw_to_quaternion(float(yaw))
        msg.joint_names.append(SOLE_NAMES.get(side, side))
        msg.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tr], time_from_start=ns_to_duration(d_ns)))
    return msg


class FootstepsBuffer:
    """
    A ``footsteps/ref`` or ``footsteps/actual`` message kept between ticks.

    The message starts at the current stance feet (the last two landed steps), so it has the
    input convention and can be sent back as a plan. Step 1's time is the begin of its double
    support. :meth:`fill` compares the rows (:func:`footstep_rows`: sides, poses, touch-down
    times in MPC time) with the previous ones: the same rows only update the stamp and each
    point's ``time_from_start`` in place; the same sides (steps moved by the adaptation) also
    rewrite the poses in place; other sides or another frame rebuild the message. Publishing
    the same object again is safe: rclpy serialises the message at ``publish()``.
    """

    def __init__(self, use_actual: bool = True):
        """:param use_actual: Adapted positions (``actual``) or references (``ref``)."""
        self.use_actual = use_actual
        self.msg: MultiDOFJointTrajectory | None = None
        self.rebuilds = 0                    # messages built from scratch (tests, profiling)
        self._rows: tuple | None = None
        self._sides: tuple | None = None
        self._frame_id: str | None = None
        self._image: SerializedImage | None = None
        self._image_of: MultiDOFJointTrajectory | None = None
        self._seen: MultiDOFJointTrajectory | None = None

    def serialized(self) -> bytes | None:
        """
        Return the CDR image of :attr:`msg` as last filled (``publish()`` without conversion).

        :return: ``serialize_message(msg)``, patched in place until the message is rebuilt;
            None the first time a rebuilt message is asked for (publish the message itself:
            the image is made only for a layout that lasts, a step is several ticks).
        """
        msg = self.msg
        if self._image_of is not msg and self._seen is not msg:
            self._seen = msg
            return None
        floats, ints = [], [(msg.header.stamp, 'sec'), (msg.header.stamp, 'nanosec')]
        for point in msg.points:
            tr = point.transforms[0]
            floats += [(tr.translation, 'x'), (tr.translation, 'y'), (tr.rotation, 'z'),
                       (tr.rotation, 'w')]
            ints += [(point.time_from_start, 'sec'), (point.time_from_start, 'nanosec')]
        if self._image is None or self._image_of is not msg:
            self._image = SerializedImage(msg, floats, ints)
            self._image_of = msg
        self._image.write(np.array([getattr(o, a) for o, a in floats]),
                          np.array([getattr(o, a) for o, a in ints]))
        return self._image.to_bytes()

    def fill(self, reports: Sequence, stamp_ns: int, time_ns: int,
             frame_id: str) -> MultiDOFJointTrajectory:
        """
        Update the message to the footsteps of a result.

        :param reports: The step reports of a tick (:func:`footstep_rows`).
        :param stamp_ns: ``header.stamp`` [ns].
        :param time_ns: ROS time [ns] of MPC time 0 (touch-down t [s] is at time_ns + t).
        :param frame_id: World frame.
        :return: The message (the same object while the rows stay the same).
        """
        rows = footstep_rows(reports, self.use_actual)
        if rows == self._rows and frame_id == self._frame_id and self.msg is not None:
            return self._fill_times(rows, stamp_ns, time_ns)
        sides = tuple(row[0] for row in rows)
        if sides != self._sides or frame_id != self._frame_id or self.msg is None:
            offset = time_ns - stamp_ns
            self.msg = _rows_msg([(s, x, y, yaw, offset + t) for s, x, y, yaw, t in rows],
                                 stamp_ns, frame_id)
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
    Build a ``footsteps`` plan message from footsteps (tools, other nodes).

    Step 1 touches down at ``start_time`` after the stamp and step i + 1 at t_i + ds_i + ss_i
    (the plan's own durations; the receiver applies ``gait.double_support_duration``).

    :param steps: Footsteps; steps 0 and 1 are the stance feet.
    :param stamp_ns: ``header.stamp`` [ns].
    :param start_time: Step 1's time after the stamp [s].
    :param frame_id: World frame.
    :return: The trajectory.
    """
    rows = []
    t_ns = seconds_to_ns(start_time)
    for i, s in enumerate(steps):
        if i >= 2:
            prev = steps[i - 1]
            t_ns += seconds_to_ns(prev.ds_duration) + seconds_to_ns(prev.ss_duration)
        rows.append((s.side, s.x, s.y, s.yaw, t_ns))
    return _rows_msg(rows, stamp_ns, frame_id)


def sole_poses_from_poses(poses) -> tuple:
    """
    Check the two sole poses of a ``motion/sole_poses`` message (ros-sports), torso frame.

    :param poses: (left, right) geometry_msgs/Pose (biped_interfaces/SolePoses ``l_sole``,
        ``r_sole``; a PoseArray's ``poses``).
    :return: (left, right) ``pinocchio.SE3``.
    :raises StateError: If it does not hold exactly two finite poses with unit quaternions.
    """
    if len(poses) != 2:
        raise StateError(f'needs 2 poses [left_sole, right_sole], got {len(poses)}')
    out = []
    for name, pose in zip(('left_sole', 'right_sole'), poses):
        try:
            out.append(pose_from_msg(pose))
        except StateError as exc:
            raise StateError(f'{name}: {exc}') from None
    return out[0], out[1]


def sole_poses_from_msg(msg) -> tuple:
    """:func:`sole_poses_from_poses` of a biped_interfaces/SolePoses or a PoseArray."""
    if hasattr(msg, 'l_sole'):
        return sole_poses_from_poses((msg.l_sole, msg.r_sole))
    return sole_poses_from_poses(msg.poses)
