# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Planar geometry of the supports: named rectangles, safety zones, hulls and angles.

One definition for every consumer (QP rows, fallback clipping, divergence check, markers, plots,
the multibody ZMP check). Frames: world x forward, y left; a sole frame is the world frame
rotated by the foot's yaw about its centre. Polygons are (k, 2) arrays of counter-clockwise
vertices.

Conventions of the 4-float ROS parameters, decoded here only:

* ``mpc.zmp_bounds`` = (front, left, back, right): ``Rectangle`` of d_z in Fig. 1, distances
  [m] from the sole centre, all >= 0;
* ``gait.safety_zone`` = (front, outer, back, inner): ``SafetyZone`` of d_f in (13), "outer"
  pointing away from the previous foot.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

HULL_TOLERANCE = 1e-15   # [m^2] cross products at or below this drop the middle point
HULL_ROUNDING = 12       # decimals points are rounded to before the hull (merges duplicates)


def rotation(yaw: float) -> np.ndarray:
    """(2, 2) planar rotation matrix of angle ``yaw`` [rad]."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def wrap_angle(a: float) -> float:
    """Wrap an angle [rad] to [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def yaw_of(R) -> float:
    """Yaw [rad] of a rotation matrix R (3, 3): its angle about z in the z-y-x convention."""
    return math.atan2(R[1, 0], R[0, 0])


def yaw_of_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Yaw [rad] (rotation about z of the z-y-x Euler angles) of a unit quaternion."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def mean_angle(a: float, b: float) -> float:
    """Circular mean [rad] of two angles (correct across +-pi, unlike (a + b) / 2)."""
    return math.atan2(math.sin(a) + math.sin(b), math.cos(a) + math.cos(b))


@dataclass(frozen=True)
class Rectangle:
    """A sole-frame rectangle: distances [m] from the centre to each edge, all >= 0."""

    front: float
    left: float
    back: float
    right: float

    @classmethod
    def from_bounds(cls, bounds) -> 'Rectangle':
        """Decode the (front, left, back, right) tuple of ``mpc.zmp_bounds``."""
        front, left, back, right = (float(v) for v in bounds)
        return cls(front, left, back, right)

    def as_tuple(self) -> tuple[float, float, float, float]:
        """(front, left, back, right) [m], the order of ``mpc.zmp_bounds``."""
        return (self.front, self.left, self.back, self.right)

    def local_corners(self) -> np.ndarray:
        """(4, 2) counter-clockwise corners in the sole frame, front-left first."""
        return np.array([[self.front, self.left], [-self.back, self.left],
                         [-self.back, -self.right], [self.front, -self.right]])

    def corners(self, centre, yaw: float) -> np.ndarray:
        """(4, 2) ccw world corners of the rectangle placed at ``centre``, ``yaw``."""
        return np.asarray(centre, dtype=float) + self.local_corners() @ rotation(yaw).T

    def corners_many(self, centres: np.ndarray, yaws: np.ndarray) -> np.ndarray:
        """(4 m, 2) world corners of m placements (centres (m, 2), yaws (m,)), 4 per foot."""
        local = self.local_corners()
        c, s = np.cos(yaws), np.sin(yaws)
        x = centres[:, None, 0] + c[:, None] * local[:, 0] - s[:, None] * local[:, 1]
        y = centres[:, None, 1] + s[:, None] * local[:, 0] + c[:, None] * local[:, 1]
        return np.stack([x.ravel(), y.ravel()], axis=1)

    def shrunk(self, margin: float) -> 'Rectangle':
        """Move every edge in by ``margin`` [m] (d_z^s, never below 0)."""
        return Rectangle(*(max(v - margin, 0.0) for v in self.as_tuple()))

    def clip(self, local) -> np.ndarray:
        """Clip a sole-frame point (2,) into the rectangle."""
        return np.array([min(max(local[0], -self.back), self.front),
                         min(max(local[1], -self.right), self.left)])

    def mirrored(self) -> 'Rectangle':
        """Mirror about the sole's x axis (left sole <-> right sole)."""
        return Rectangle(self.front, self.right, self.back, self.left)

    @classmethod
    def from_sole(cls, front: float, back: float, outer: float, inner: float,
                  side: str) -> 'Rectangle':
        """Rectangle of a sole given outer/inner extents [m] (outer = away from the other foot)."""
        if side == 'left':
            return cls(front, outer, back, inner)
        return cls(front, inner, back, outer)


@dataclass(frozen=True)
class SafetyZone:
    """Safety zone d_f of (13): distances [m] around O_L in the previous foot's frame."""

    front: float
    outer: float
    back: float
    inner: float

    @classmethod
    def from_bounds(cls, bounds) -> 'SafetyZone':
        """Decode the (front, outer, back, inner) tuple of ``gait.safety_zone``."""
        front, outer, back, inner = (float(v) for v in bounds)
        return cls(front, outer, back, inner)

    def box(self, offset_x: float, width: float, side_prev: str) -> tuple[np.ndarray, np.ndarray]:
        """
        Box lo <= R_i^T (F_{i+1} - F_i) <= hi of (13) for the step after ``side_prev``.

        O_L = (offset_x, -width) after a left foot and (offset_x, +width) after a right foot
        (mirrored), so "outer" always points away from the previous foot.

        :return: lo (2,), hi (2,) in the frame of the previous foot [m].
        """
        if side_prev == 'left':     # next foot to the right (-y): outer is more negative y
            o = np.array([offset_x, -width])
            return o + np.array([-self.back, -self.outer]), o + np.array([self.front, self.inner])
        o = np.array([offset_x, width])
        return o + np.array([-self.back, -self.inner]), o + np.array([self.front, self.outer])


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (k, 2) of planar points (Andrew's monotone chain)."""
    pts = sorted(map(tuple, np.round(np.asarray(points, dtype=float), HULL_ROUNDING)))
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= HULL_TOLERANCE:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= HULL_TOLERANCE:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def halfplanes(polygon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Facets n_f^T z <= b_f of a ccw convex polygon: unit outward normals (k, 2), offsets (k,)."""
    P = np.asarray(polygon, dtype=float)
    edge = np.roll(P, -1, axis=0) - P
    normals = np.stack([edge[:, 1], -edge[:, 0]], axis=1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return normals, np.einsum('ij,ij->i', normals, P)


def signed_distance(point, polygon: np.ndarray) -> float:
    """Signed distance [m] from ``point`` to the nearest facet line (ccw polygon), > 0 inside."""
    normals, offsets = halfplanes(polygon)
    return float(np.min(offsets - normals @ np.asarray(point, dtype=float)))


def inside_by_angles(vectors: np.ndarray) -> bool:
    """
    Tell whether the origin is strictly inside the cone of the vectors (k, 2).

    True iff the angular gaps between the sorted vector angles are all < pi: then no unit u has
    u^T v <= 0 for every v, i.e. the vectors positively span the plane (and the origin is
    strictly inside the hull of points whose offsets from it are ``vectors``).
    """
    v = np.asarray(vectors, dtype=float)
    if len(v) < 3:
        return False
    angles = np.sort(np.arctan2(v[:, 1], v[:, 0]))
    gaps = np.diff(np.concatenate([angles, angles[:1] + 2 * math.pi]))
    return bool(np.all(gaps < math.pi))


__all__ = ['Rectangle', 'SafetyZone', 'rotation', 'wrap_angle', 'mean_angle', 'convex_hull',
           'halfplanes', 'signed_distance', 'inside_by_angles', 'HULL_TOLERANCE']
