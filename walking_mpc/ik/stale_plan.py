# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The safe stop of a plan follower whose CoM plan went stale (``plan_timeout``).

What ``whole_body_ik`` and ``nao_controller`` do when ``com_trajectory`` stops arriving: the CoM
plan is replaced by :func:`walking_mpc.safe_stop.stop_plan` from the plan's state at t (the ZMP
driven to the capture point inside the stance foot and the swing target, the CoM to rest), as
a :class:`~walking_mpc.ik.com_plan.CubicComPlan`; no new step starts: the steps landed by t are
kept and the swing in progress (if any) ends on its target. When the capture point is outside
the feet the CoM is held at its projection on them. No ROS here.
"""
from __future__ import annotations

import math

import numpy as np

from ..exceptions import StateError
from ..geometry import yaw_of
from ..safe_stop import plan_knots, project_to_hull, stop_plan, stop_soles, support_polygon
from .com_plan import CubicComPlan


def stop_following(com_plan: CubicComPlan, steps: list, t: float, double_support: float,
                   zmp_bounds, gravity: float) -> tuple[CubicComPlan, list | None]:
    """
    Return the stopping CoM plan from time t [s] and the steps still to follow.

    :param com_plan: The stale plan (its state at t is where the stop starts).
    :param steps: The scheduler's steps (``StepTarget``: side, pose, touchdown).
    :param double_support: Double support duration after a touch-down [s].
    :param zmp_bounds: ZMP rectangle of a foot (front, left, back, right) [m].
    :param gravity: g [m/s^2].
    :return: (plan, steps to keep, or None when the feet are not known: keep them as they are).
    """
    com = com_plan.sample(t)
    state = np.array([com.position[:2], com.velocity[:2], com.acceleration[:2]])
    soles = stop_soles([(s.touchdown, s.pose.translation[0], s.pose.translation[1],
                         yaw_of(s.pose.rotation)) for s in steps], t, double_support)
    support = None if soles is None else support_polygon(soles, zmp_bounds)
    c_z = float(com.position[2])
    plan = stop_plan(state, int(round(t * 1e9)), c_z, gravity, support)
    times, x = plan_knots(plan, state)
    z = np.full((len(times), 1), c_z)
    zero = np.zeros((len(times), 1))
    try:
        stopping = CubicComPlan(times, np.hstack([x[:, 0], z]), np.hstack([x[:, 1], zero]),
                                np.hstack([x[:, 2], zero]))
    except StateError:  # the capture point was outside the feet: hold the CoM over them
        xi = state[0] + state[1] / math.sqrt(gravity / c_z)
        p = xi if support is None else project_to_hull(xi, support)
        stopping = CubicComPlan(np.array([t]), np.array([[p[0], p[1], c_z]]),
                                np.zeros((1, 3)), np.zeros((1, 3)))
    if soles is None:
        return stopping, None
    keep = [s for s in steps if s.touchdown <= t]
    later = [s for s in steps if s.touchdown > t]
    if later and (not keep or t >= keep[-1].touchdown + double_support):
        keep.append(later[0])
    return stopping, keep


__all__ = ['stop_following']
