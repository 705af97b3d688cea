# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""walking_mpc.supports against the independent oracle of test/geometry_check.py."""
import numpy as np
import pytest
from scipy.spatial import ConvexHull

from geometry_check import corners, in_hull
from walking_mpc.footsteps import straight_plan
from walking_mpc.geometry import convex_hull
from walking_mpc.lipm import integrate
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import WalkingConfig
from walking_mpc.supports import capture_point_margin, clip_into_samples, support_polygons
from walking_mpc.window import SINGLE


def windows(cfg, ticks=40):
    mpc = WalkingMpc(cfg, straight_plan(8, 0.04, cfg.gait, yaw_rate=0.2))
    state = None
    for _ in range(ticks):
        res = mpc.step(state)
        yield mpc, res
        state = integrate(res.plan.com[0], res.plan.jerk[0], cfg.mpc.sampling_period)


def same_polygon(p, q):
    """Equal as point sets up to vertex order (both convex and ccw)."""
    p, q = np.round(np.asarray(p), 9), np.round(np.asarray(q), 9)
    return sorted(map(tuple, p)) == sorted(map(tuple, q))


@pytest.mark.parametrize('ff_mode', ['theta', 'two_theta', 'hull'])
def test_support_polygons_equal_the_oracle_rectangles_and_hulls(ff_mode):
    cfg = WalkingConfig().replace(mpc={'formulation': 'bounded', 'ff_mode': ff_mode})
    d = np.array(cfg.mpc.zmp_bounds)
    ds = np.maximum(d - cfg.mpc.ds_margin, 0.0)
    seen_ff = 0
    for mpc, res in windows(cfg):
        win = res.plan.window
        polys = support_polygons(win, cfg)
        assert len(polys) == win.N
        for j in range(win.N):
            a, b = int(win.step_a[j]), int(win.step_b[j])
            ya, yb = win.step_yaw[a], win.step_yaw[b]
            Fa, Fb = win.nominal[a], win.nominal[b]
            if win.ff[j]:
                seen_ff += 1
                if ff_mode == 'theta':
                    t = cfg.mpc.theta_max
                    want = [convex_hull(np.vstack([corners(*Fa, ya, ds),
                                                   corners(*(Fa + t * (Fb - Fa)), ya, ds)]))]
                elif ff_mode == 'two_theta':
                    want = [convex_hull(np.vstack([corners(*Fa, ya, d), corners(*Fb, ya, d)])),
                            convex_hull(np.vstack([corners(*Fb, yb, d), corners(*Fa, yb, d)]))]
                else:
                    want = [convex_hull(np.vstack([corners(*Fa, ya, d), corners(*Fb, yb, d)]))]
                assert len(polys[j]) == len(want)
                assert all(same_polygon(p, w) for p, w in zip(polys[j], want)), j
            else:
                t = 0.0 if win.kind[j] == SINGLE else win.theta[j]
                centre = (1 - t) * Fa + t * Fb
                bounds = d if win.kind[j] == SINGLE else ds
                assert len(polys[j]) == 1
                assert same_polygon(polys[j][0], corners(*centre, ya, bounds)), j
            # the QP's ZMP lies in the region it was constrained to
            assert all(in_hull(res.plan.zmp[j], [p], tol=1e-7) for p in polys[j]), j
    assert seen_ff > 0


def test_clipping_keeps_points_inside_and_leaves_inside_points_alone():
    cfg = WalkingConfig()
    rng = np.random.default_rng(3)
    for mpc, res in windows(cfg, ticks=12):
        win = res.plan.window
        Z = clip_into_samples(res.plan.zmp + rng.normal(0.0, 0.05, res.plan.zmp.shape), win, cfg)
        polys = support_polygons(win, cfg)
        for j in range(win.N):
            if not win.ff[j]:
                assert in_hull(Z[j], polys[j], tol=1e-9), j
        inside = clip_into_samples(win.centres, win, cfg)
        np.testing.assert_allclose(inside, win.centres, atol=1e-15)


def test_capture_point_margin_is_the_distance_outside_the_hull():
    cfg = WalkingConfig()
    rect = cfg.mpc.zmp_rectangle
    pos = np.array([[0.0, 0.05], [0.0, -0.05]])
    yaws = np.array([0.0, 0.3])
    pts = np.vstack([corners(*p, y, cfg.mpc.zmp_bounds) for p, y in zip(pos, yaws)])
    rng = np.random.default_rng(1)
    for cp in rng.uniform(-0.2, 0.2, (200, 2)):
        margin = capture_point_margin(cp, pos, yaws, rect)
        if in_hull(cp, [pts], tol=0.0):
            assert margin == 0.0
        else:           # the largest facet violation (hull points are rounded to 1e-12 m)
            eq = ConvexHull(pts).equations
            assert margin == pytest.approx(float(np.max(eq[:, :2] @ cp + eq[:, 2])), abs=1e-10)
