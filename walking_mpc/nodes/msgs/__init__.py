# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Message conventions of walking_mpc, in one place: every node reads and writes them from here.

- :mod:`.time`: Time/Duration as integer nanoseconds;
- :mod:`.footsteps`: the footsteps convention (plans in, ``footsteps/ref``/``actual`` out,
  swing targets for the IK), yaw quaternions;
- :mod:`.com`: CoM estimates in, ``com_trajectory``/``zmp_preview`` out, the plant's and the IK's
  readers of ``com_trajectory``, pushes;
- :mod:`.markers`: RViz markers of the supports;
- :mod:`.diagnostics`: ``/diagnostics`` with one key style.

Readers raise :class:`~walking_mpc.exceptions.StateError` or
:class:`~walking_mpc.exceptions.PlanError`; writers fill preallocated messages in place.
"""
from .com import (acceleration_from_zmp, check_com, com_from_odometry, com_plan_from_msg,
                  ComTrajectoryBuffer, fill_com_odometry, fill_point, jerk_plan_from_msg,
                  PathBuffer, push_from_msg, read_com_trajectory, velocity_goal_from_twist,
                  odometry_fields, zmp_from_point)
from .diagnostics import check_key, DiagnosticsBuffer
from .footsteps import (footstep_rows, footsteps_msg, FootstepsBuffer, plan_from_msg,
                        pose_from_msg, pose_from_transform, QUATERNION_TOLERANCE,
                        quaternion_to_yaw, SIDES_OF, SOLE_NAMES, sole_poses_from_msg,
                        steps_from_msg, yaw_to_quaternion)
from .markers import MARKER_COLOURS, markers_cdr, markers_msg, points_msg, support_outlines
from .time import (checked_stamp_ns, duration_to_ns, fill_stamp, NS, ns_to_duration,
                   ns_to_stamp, seconds_to_ns, stamp_to_ns)

__all__ = [
    'acceleration_from_zmp', 'check_com', 'check_key', 'checked_stamp_ns', 'com_from_odometry',
    'com_plan_from_msg', 'ComTrajectoryBuffer', 'DiagnosticsBuffer', 'duration_to_ns',
    'fill_com_odometry', 'fill_point', 'fill_stamp', 'footstep_rows', 'footsteps_msg',
    'FootstepsBuffer', 'jerk_plan_from_msg', 'MARKER_COLOURS', 'markers_cdr', 'markers_msg', 'NS',
    'ns_to_duration', 'ns_to_stamp', 'odometry_fields', 'PathBuffer', 'plan_from_msg',
    'points_msg', 'pose_from_msg', 'pose_from_transform', 'push_from_msg', 'quaternion_to_yaw',
    'QUATERNION_TOLERANCE', 'read_com_trajectory', 'seconds_to_ns', 'SIDES_OF', 'SOLE_NAMES',
    'sole_poses_from_msg', 'stamp_to_ns', 'steps_from_msg', 'support_outlines',
    'velocity_goal_from_twist', 'yaw_to_quaternion', 'zmp_from_point',
]
