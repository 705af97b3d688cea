# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""Closed-loop walks and an independent check of a window's solution, shared by the core tests."""
import math

import numpy as np

from geometry_check import corners, in_hull, in_rectangle
from walking_mpc.footsteps import safety_zone_box
from walking_mpc.lipm import integrate
from walking_mpc.mpc import WalkingMpc
from walking_mpc.window import SINGLE


def walk_windows(cfg, plan, ticks, push=None):
    """States and windows along a closed-loop walk (push: (fy, k0, k1))."""
    mpc = WalkingMpc(cfg, plan)
    state = np.zeros((3, 2))
    out = []
    for k in range(ticks):
        res = mpc.step(state)
        out.append((mpc, state.copy(), res))
        e = np.array([0.0, push[0] / cfg.lipm.mass]) if push and push[1] <= k < push[2] \
            else None
        state = integrate(state, res.plan.jerk[0], cfg.mpc.sampling_period, e)
    return out


def check_window_solution(cfg, mpc, res):
    """Every sample of the predicted ZMP is in its (adapted) support: independent geometry."""
    win = res.plan.window
    d = np.array(cfg.mpc.zmp_bounds)
    ds = d - cfg.mpc.ds_margin
    steps = mpc.timeline.steps
    pos = {s: win.nominal[s] + res.plan.foot_displacement.get(s, 0.0) for s in win.nominal}
    for j in range(win.N):
        z = res.plan.zmp[j]
        a, b = int(win.step_a[j]), int(win.step_b[j])
        if win.ff[j]:
            if cfg.mpc.ff_mode == 'hull':
                assert in_hull(z, [corners(*pos[a], steps[a].yaw, d),
                                   corners(*pos[b], steps[b].yaw, d)]), (j, z)
            elif cfg.mpc.ff_mode == 'theta':   # exists theta in [0, theta_max]
                thetas = np.linspace(0.0, cfg.mpc.theta_max, 2001)
                assert any(in_rectangle(z, *(pos[a] + t * (pos[b] - pos[a])), steps[a].yaw,
                                        ds, tol=2e-5) for t in thetas), (j, z)
        elif win.kind[j] == SINGLE:
            assert in_rectangle(z, *pos[a], steps[a].yaw, d), (j, z, pos[a])
        else:
            t = win.theta[j]
            p = (1 - t) * pos[a] + t * pos[b]
            assert in_rectangle(z, *p, steps[a].yaw, ds), (j, z, p)
    for s in res.plan.foot_displacement:        # safety zones (13)
        prev = s - 1
        lo, hi = safety_zone_box(cfg.gait, steps[prev].side)
        c, sn = math.cos(steps[prev].yaw), math.sin(steps[prev].yaw)
        rel = pos[s] - pos[prev]
        local = np.array([c * rel[0] + sn * rel[1], -sn * rel[0] + c * rel[1]])
        assert np.all(local >= lo - 1e-7) and np.all(local <= hi + 1e-7), (s, local, lo, hi)
