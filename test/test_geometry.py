# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""walking_mpc.geometry against independent computations (scipy hulls, test/geometry_check)."""
import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from walking_mpc.geometry import (Rectangle, SafetyZone, convex_hull, halfplanes,
                                  inside_by_angles, mean_angle, signed_distance, wrap_angle)
from geometry_check import corners, in_rectangle

RNG = np.random.default_rng(7)


@pytest.mark.parametrize('yaw', [0.0, 0.4, -2.9, math.pi])
def test_rectangle_corners_match_the_oracle(yaw):
    bounds = (0.03, 0.01, 0.02, 0.015)
    got = Rectangle.from_bounds(bounds).corners(np.array([0.2, -0.1]), yaw)
    np.testing.assert_allclose(got, corners(0.2, -0.1, yaw, bounds), atol=1e-15)
    many = Rectangle.from_bounds(bounds).corners_many(np.array([[0.2, -0.1], [1.0, 2.0]]),
                                                      np.array([yaw, 0.3]))
    np.testing.assert_allclose(many[:4], got, atol=1e-15)
    np.testing.assert_allclose(many[4:], corners(1.0, 2.0, 0.3, bounds), atol=1e-15)


def test_clip_lands_inside_and_keeps_inside_points():
    r = Rectangle(0.03, 0.01, 0.02, 0.015)
    for p in RNG.uniform(-0.1, 0.1, size=(200, 2)):
        c = r.clip(p)
        assert in_rectangle(c, 0.0, 0.0, 0.0, r.as_tuple(), tol=0.0)
        if in_rectangle(p, 0.0, 0.0, 0.0, r.as_tuple(), tol=0.0):
            np.testing.assert_array_equal(c, p)


def test_shrunk_and_mirrored():
    r = Rectangle(0.03, 0.01, 0.02, 0.015)
    assert r.shrunk(0.012).as_tuple() == pytest.approx((0.018, 0.0, 0.008, 0.003))
    assert r.mirrored().as_tuple() == (0.03, 0.015, 0.02, 0.01)
    assert Rectangle.from_sole(0.1, 0.05, 0.052, 0.039, 'right').as_tuple() == \
        (0.1, 0.039, 0.05, 0.052)


def test_safety_zone_outer_points_away_from_the_previous_foot():
    z = SafetyZone(0.1, 0.05, 0.02, 0.01)
    lo, hi = z.box(0.0, 0.1, 'left')          # next foot right of a left foot
    np.testing.assert_allclose(lo, [-0.02, -0.15])
    np.testing.assert_allclose(hi, [0.1, -0.09])
    lo, hi = z.box(0.0, 0.1, 'right')
    np.testing.assert_allclose(lo, [-0.02, 0.09])
    np.testing.assert_allclose(hi, [0.1, 0.15])


def test_hull_facets_and_distance_match_scipy():
    for _ in range(20):
        pts = RNG.normal(size=(12, 2))
        hull = convex_hull(pts)
        ref = ConvexHull(pts)
        assert len(hull) == len(ref.vertices)
        assert abs(ConvexHull(hull).volume - ref.volume) < 1e-10
        normals, offsets = halfplanes(hull)
        for p in RNG.normal(size=(20, 2)):
            d_ref = float(np.min(-(ref.equations[:, :2] @ p + ref.equations[:, 2])))
            assert signed_distance(p, hull) == pytest.approx(d_ref, abs=1e-12)
            assert np.all(normals @ hull.T <= offsets[:, None] + 1e-12)


def test_inside_by_angles_is_hull_membership():
    for _ in range(100):
        pts = RNG.normal(size=(6, 2))
        p = RNG.normal(size=2) * 0.8
        ref = ConvexHull(pts)
        inside = bool(np.all(ref.equations[:, :2] @ p + ref.equations[:, 2] < 0))
        assert inside_by_angles(pts - p) == inside


def test_angles_wrap_and_average_across_pi():
    assert wrap_angle(math.pi) == pytest.approx(-math.pi)
    assert wrap_angle(-3 * math.pi / 2) == pytest.approx(math.pi / 2)
    assert abs(wrap_angle(mean_angle(3.1, -3.1) - math.pi)) < 1e-12
    assert mean_angle(0.2, 0.4) == pytest.approx(0.3)


def test_yaw_of_a_rotation_and_of_a_quaternion_against_pinocchio():
    """geometry.yaw_of / yaw_of_quaternion against rotations pinocchio builds from z-y-x angles."""
    import pinocchio as pin
    from walking_mpc.geometry import yaw_of, yaw_of_quaternion
    rng = np.random.default_rng(7)
    for _ in range(50):
        roll, pitch = rng.uniform(-1.2, 1.2, 2)     # |pitch| < pi / 2: the z-y-x yaw is unique
        yaw = rng.uniform(-np.pi, np.pi)
        R = pin.rpy.rpyToMatrix(roll, pitch, yaw)   # R = Rz(yaw) Ry(pitch) Rx(roll)
        assert yaw_of(R) == pytest.approx(yaw, abs=1e-12)
        q = pin.Quaternion(R)
        assert yaw_of_quaternion(q.x, q.y, q.z, q.w) == pytest.approx(yaw, abs=1e-12)
