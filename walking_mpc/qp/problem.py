# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Former home of the QP builders, kept as a re-export of the geometry it used to hold.

The QPs are in :mod:`walking_mpc.qp.formulations` (with :mod:`~walking_mpc.qp.objective` and
:mod:`~walking_mpc.qp.rows`); planar geometry is in :mod:`walking_mpc.geometry`.
"""
from __future__ import annotations

import numpy as np

from ..geometry import Rectangle, convex_hull, halfplanes as hull_halfplanes
from .qp import INF


def rectangle_corners(centre, yaw: float, bounds) -> np.ndarray:
    """(4, 2) ccw corners of the rectangle (front, left, back, right) around ``centre``."""
    return Rectangle.from_bounds(bounds).corners(centre, yaw)


__all__ = ['convex_hull', 'rectangle_corners', 'hull_halfplanes', 'INF']
