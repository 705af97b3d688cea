# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Support-polygon checks written independently of walking_mpc.qp (no import from it).

A point is inside a foot's ZMP rectangle when its coordinates in the foot frame lie within
(front, left, back, right); inside a double support when it lies in the convex hull of the two
rectangles (tested with scipy's ConvexHull facets).
"""
import math

import numpy as np
from scipy.spatial import ConvexHull


def corners(x, y, yaw, bounds):
    front, left, back, right = bounds
    c, s = math.cos(yaw), math.sin(yaw)
    pts = []
    for lx, ly in ((front, left), (-back, left), (-back, -right), (front, -right)):
        pts.append((x + c * lx - s * ly, y + s * lx + c * ly))
    return np.array(pts)


def in_rectangle(z, x, y, yaw, bounds, tol=1e-7):
    front, left, back, right = bounds
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = z[0] - x, z[1] - y
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    return -back - tol <= lx <= front + tol and -right - tol <= ly <= left + tol


def in_hull(z, polys, tol=1e-7):
    pts = np.vstack(polys)
    hull = ConvexHull(pts)
    return bool(np.all(hull.equations[:, :2] @ np.asarray(z) + hull.equations[:, 2] <= tol))
