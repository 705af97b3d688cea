# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
NAO in physics: a MuJoCo plant, state estimation from its sensors, a stabilizer, closed loop.

``mujoco`` is imported only in this subpackage (``model``, ``plant``, and ``report`` for the
GIF). No ROS here.
"""
import os

# Headless rendering (GIFs): MuJoCo picks its GL backend when it is first imported.
os.environ.setdefault('MUJOCO_GL', 'egl')
