# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Whole-body inverse kinematics for walking: robot models, swing feet, the IK QP, the ZMP check.

- :mod:`.model`: :func:`load_robot` (NAO from our URDF; Talos, Romeo from example-robot-data),
  checked frame lookup, the coupled NAO hip yaw-pitch (one DoF).
- :mod:`.swing`: quintic swing-foot trajectories, re-plannable mid-swing; the sole scheduler.
- :mod:`.com_plan`: exact constant-jerk interpolation of CoM knots.
- :mod:`.solver`: :class:`WholeBodyIk`, a Gauss-Newton IK whose steps are ProxQP box QPs;
  :mod:`.tasks` linearises its tasks, :mod:`.box_qp` builds and polishes its box QP.
- :mod:`.zmp`: multibody ZMP (RNEA or centroidal), LIPM comparison, support polygons.

The 10-step walk with a push and its figures is a tool: :mod:`walking_mpc.tools.ik_demo`
(``python3 -m walking_mpc.tools.ik_demo``).
"""
from .com_plan import CubicComPlan
from .model import load_robot, RobotModel, ROBOTS
from .solver import IkParams, IkResult, WholeBodyIk
from .swing import SoleScheduler, StepTarget, SwingTrajectory
from .zmp import compare_zmp, lipm_zmp, multibody_zmp, support_polygon

__all__ = [
    'CubicComPlan', 'load_robot', 'RobotModel', 'ROBOTS', 'IkParams', 'IkResult', 'WholeBodyIk',
    'SoleScheduler', 'StepTarget', 'SwingTrajectory', 'compare_zmp', 'lipm_zmp',
    'multibody_zmp', 'support_polygon',
]
