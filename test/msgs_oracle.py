# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Independent writers of the message conventions (the oracle of :mod:`walking_mpc.nodes.msgs`).

Written from the convention in the module docstrings, one message built from scratch per call
and without the runtime helpers (no shared row selection, no buffers), so that a buffer filled
in place can be compared with them tick after tick.
"""
import math

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import PoseStamped, Transform, Twist
from nav_msgs.msg import Path
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

NS = 10 ** 9
SOLE = {'left': 'left_sole', 'right': 'right_sole'}


def time_msg(t_ns):
    return Time(sec=int(t_ns) // NS, nanosec=int(t_ns) % NS)


def duration_msg(d_ns):
    return Duration(sec=int(d_ns) // NS, nanosec=int(d_ns) % NS)


def com_trajectory_msg(com, stamp_ns, frame_id, period, com_height):
    """Point j at j T: translation (x, y, c_z), velocity, acceleration of state j."""
    msg = MultiDOFJointTrajectory()
    msg.header.stamp = time_msg(stamp_ns)
    msg.header.frame_id = frame_id
    msg.joint_names = ['com']
    T_ns = int(round(period * NS))
    for j, c in enumerate(com):
        tr, vel, acc = Transform(), Twist(), Twist()
        tr.translation.x, tr.translation.y = float(c[0][0]), float(c[0][1])
        tr.translation.z = float(com_height)
        tr.rotation.w = 1.0
        vel.linear.x, vel.linear.y = float(c[1][0]), float(c[1][1])
        acc.linear.x, acc.linear.y = float(c[2][0]), float(c[2][1])
        msg.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tr], velocities=[vel], accelerations=[acc],
            time_from_start=duration_msg(j * T_ns)))
    return msg


def path_msg(points, stamp_ns, frame_id, period, z=0.0):
    """Pose j stamped ``stamp + (j + 1) T``."""
    msg = Path()
    msg.header.stamp = time_msg(stamp_ns)
    msg.header.frame_id = frame_id
    T_ns = int(round(period * NS))
    for j, p in enumerate(points):
        pose = PoseStamped()
        pose.header.frame_id = frame_id
        pose.header.stamp = time_msg(stamp_ns + (j + 1) * T_ns)
        pose.pose.position.x, pose.pose.position.y = float(p[0]), float(p[1])
        pose.pose.position.z = float(z)
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


def footsteps_to_msg(reports, stamp_ns, time_ns, frame_id, use_actual=True):
    """
    Footsteps of a tick from the stance feet (the last two landed steps) on.

    Step 1 of the message (the last landed) is at the begin of its double support, the next
    touch-down minus that step's double and single supports; later steps at their touch-down.
    """
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = frame_id
    msg.header.stamp = time_msg(stamp_ns)
    if not reports:
        return msg
    landed = [r.index for r in reports if r.landed]
    last = max(landed[-1] if landed else 1, 1)
    lookup = {r.index: r for r in reports}
    if last + 1 in lookup:
        start = (lookup[last + 1].touchdown_time - lookup[last].ds_duration
                 - lookup[last].ss_duration)
    else:
        start = lookup[last].touchdown_time
    for r in reports:
        if r.index < last - 1:
            continue
        x, y, yaw = (float(v) for v in (r.actual if use_actual else r.ref))
        t = start if r.index <= last else r.touchdown_time
        tr = Transform()
        tr.translation.x, tr.translation.y = x, y
        tr.rotation.z, tr.rotation.w = math.sin(yaw / 2.0), math.cos(yaw / 2.0)
        msg.joint_names.append(SOLE[r.side])
        msg.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tr],
            time_from_start=duration_msg(time_ns + int(round(t * NS)) - stamp_ns)))
    return msg


def read_footsteps(msg):
    """``[(side, x, y, yaw, absolute touch-down time [ns])]`` of a footsteps message."""
    sides = {v: k for k, v in SOLE.items()}
    t0 = msg.header.stamp.sec * NS + msg.header.stamp.nanosec
    rows = []
    for name, point in zip(msg.joint_names, msg.points):
        tr = point.transforms[0]
        yaw = 2.0 * math.atan2(tr.rotation.z, tr.rotation.w)
        yaw = (yaw + math.pi) % (2 * math.pi) - math.pi
        d = point.time_from_start
        rows.append((sides[name], tr.translation.x, tr.translation.y, yaw,
                     t0 + d.sec * NS + d.nanosec))
    return rows


def read_com_trajectory(msg):
    """``[(absolute time [ns], (x, y, z), (vx, vy, vz), (ax, ay, az))]`` of a com_trajectory."""
    t0 = msg.header.stamp.sec * NS + msg.header.stamp.nanosec
    out = []
    for point in msg.points:
        p = point.transforms[0].translation
        v = point.velocities[0].linear
        a = point.accelerations[0].linear
        d = point.time_from_start
        out.append((t0 + d.sec * NS + d.nanosec, (p.x, p.y, p.z), (v.x, v.y, v.z),
                    (a.x, a.y, a.z)))
    return out
