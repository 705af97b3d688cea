# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
What the ``whole_body_ik`` node decides around the IK, without ROS (pure, no rclpy).

The feet a walk starts from, the time step of an IK on ``motion/sole_poses`` (which carry no
stamp), the yaw the torso follows and the /diagnostics status of a tick as a typed
:class:`~walking_mpc.verdicts.Level` with its values. The node
(:mod:`walking_mpc.nodes.ik`) converts messages and calls these.
"""
from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ..geometry import mean_angle, yaw_of
from ..verdicts import Level
from .solver import STATUS_CONVERGED, STATUS_SOLVER_FAILED

MAX_SOLE_POSES_GAP = 1.0   # [s] a longer gap between sole_poses restarts without velocity bounds

#: Where whole_body_ik's ``ik.*`` defaults differ from the core's
#: (:class:`~walking_mpc.ik.solver.IkParams`, which ``walking-mpc physics`` and MuJoCo's plan
#: follower use): the upper-body posture task holds
#: the arms and head, so that the joint targets do not swing them at their velocity limits
#: (after a 0.3-1 s stall the largest step went 0.16-0.25 rad, the wrists, -> 0.063 rad, a leg
#: at its limit: test/test_ik_stall.py). The MuJoCo controller keeps 0: with its sensor noise
#: and model error the arms' motion helps it balance (the first 13 nominal campaign episodes:
#: 3 walks fewer with the task).
IK_NODE_DEFAULTS = {'upper_body_posture_weight': 1e-3}


def torso_yaw(left: pin.SE3, right: pin.SE3) -> float:
    """Yaw [rad] the torso follows: the mean of the soles' yaws."""
    return mean_angle(yaw_of(left.rotation), yaw_of(right.rotation))


def initial_soles(robot, q, steps) -> dict:
    """
    Soles a walk starts from: those of the configuration ``q``, else each side's first step.

    :param robot: The :class:`~walking_mpc.ik.model.RobotModel` (``q`` given).
    :param q: The IK's configuration, None before its first solve.
    :param steps: The scheduled steps (``side``, ``pose``).
    :return: ``{side: SE3}``; a side without a step is missing.
    """
    if q is not None:
        d = robot.data
        pin.framesForwardKinematics(robot.model, d, q)
        return {'left': pin.SE3(d.oMf[robot.left_sole_id]),
                'right': pin.SE3(d.oMf[robot.right_sole_id])}
    out = {}
    for step in steps:
        out.setdefault(step.side, step.pose)
    return out


def sole_poses_dt(last_ns: int | None, stamp_ns: int, dt: float) -> float | None:
    """
    Time step [s] of an IK on ``motion/sole_poses`` received at ``stamp_ns``.

    None (no velocity bound: a restart) for the first one or after a gap above
    ``MAX_SOLE_POSES_GAP``; the reception gap when time went forward, else ``dt``.
    """
    if last_ns is None or (stamp_ns - last_ns) * 1e-9 > MAX_SOLE_POSES_GAP:
        return None
    return (stamp_ns - last_ns) * 1e-9 if stamp_ns > last_ns else dt


def stall_notice(gap: float, limit: float) -> str | None:
    """
    Say a stall: a gap [s] of ROS time between two ticks above ``limit``, or negative.

    :return: The WARN text, None without a stall.
    """
    if 0.0 <= gap <= limit:
        return None
    return (f'stalled {gap:.3f} s (> stall_warning {limit} s): joint targets caught up '
            'within the velocity and acceleration limits')


def joint_targets(limiter, res) -> tuple[np.ndarray, np.ndarray]:
    """
    Joint targets and velocities of an IK result, through ``limiter`` when it has its joints.

    :param limiter: The :class:`~walking_mpc.ik.rate_limit.JointRateLimiter` (called once).
    :param res: The IK result (``q`` with the 7 base coordinates first, ``velocity`` 6).
    :return: ``(q, v)`` of the actuated joints.
    """
    q = limiter(res.q[7:]) if len(limiter.v_max) == len(res.q) - 7 else res.q[7:]
    v = limiter.v if limiter.v is not None and len(limiter.v) == len(q) else res.velocity[6:]
    return np.asarray(q), np.asarray(v)


def result_values(res) -> dict[str, Any]:
    """Diagnostics values of an IK result: its status, task errors, limits and cost."""
    return {
        'status': res.status,
        'com_error': float(np.linalg.norm(res.com_error)),
        'left_sole.position_error': float(np.linalg.norm(res.left_sole_error[:3])),
        'left_sole.orientation_error': float(np.linalg.norm(res.left_sole_error[3:])),
        'right_sole.position_error': float(np.linalg.norm(res.right_sole_error[:3])),
        'right_sole.orientation_error': float(np.linalg.norm(res.right_sole_error[3:])),
        'torso_error': float(np.linalg.norm(res.torso_error)),
        'limits_active': ','.join(res.limits_active),
        'limits_active_count': len(res.limits_active),
        'iterations': res.iterations,
        'solve_time': res.solve_time,
    }


def diagnose(res, message: str, notice: str, stopping: bool,
             degraded: bool) -> tuple[Level, str]:
    """
    Level and message of a tick's /diagnostics.

    ERROR when the QP failed; OK only when it converged and ``message`` is its status (no
    stale plan, no failure text); WARN without a result. A ``notice`` (said once) replaces the
    message at WARN or above; a safe stop says so at WARN; ``degraded`` (the interop off
    though asked for) raises the level to WARN.
    """
    if res is None:
        level = Level.WARN
    elif res.status == STATUS_SOLVER_FAILED:
        level = Level.ERROR
    else:
        level = Level.OK if res.status == STATUS_CONVERGED and message == res.status \
            else Level.WARN
    if notice:
        return max(level, Level.WARN), notice
    if stopping:
        return max(level, Level.WARN), 'plan stale: safe stop'
    return (max(level, Level.WARN) if degraded else level), message
