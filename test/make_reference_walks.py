# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Record the reference walks of ``test_reference_walks.py`` (issue 15: identical to 1e-9 m).

Each walk is the closed loop of :class:`walking_mpc.mpc.WalkingMpc` on the exact LIPM
(:func:`walking_mpc.lipm.integrate`) with a lateral push on the CoM; per tick it stores the
planned ZMP Z (N, 2), the CoM positions c_k .. c_{k+N} (N + 1, 2) and the positions of every
timeline step after the tick (NaN-padded), i.e. the adapted footsteps.

The file was recorded from the code before the redesign (main at 96c3117, with this script and
``PYTHONPATH`` pointing there). Regenerate only when a change of results is intended, and say
so in the commit::

    PYTHONPATH=$PWD python3 test/make_reference_walks.py test/data/reference_walks.npz
"""
from __future__ import annotations

import sys

import numpy as np

from walking_mpc.footsteps import straight_plan
from walking_mpc.lipm import integrate
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import WalkingConfig

TICKS = 80
PUSH_TICKS = (30, 34)        # [3.0, 3.4) s: the single support of step 5
MAX_STEPS = 24               # footstep columns stored (NaN-padded)
# name -> (formulation, solver, push [N], velocity goal or None[, yaw rate [rad/step][, ff_mode]])
WALKS = {
    'bounded': ('bounded', 'daqp', 1.2, None),
    'jerk': ('jerk', 'daqp', 1.2, None),
    'l2': ('l2', 'daqp', 1.5, None),
    'l1': ('l1', 'daqp', 1.5, None),
    'linf': ('linf', 'daqp', 1.5, None),
    'l1_proxsuite': ('l1', 'proxsuite', 1.5, None),
    'l1_velocity': ('l1', 'daqp', 1.5, (0.1, 0.0, 0.1)),
    'bounded_turn': ('bounded', 'daqp', 1.2, None, 0.2),
    'linf_turn_hull': ('linf', 'daqp', 1.5, None, 0.2, 'hull'),
    'l2_turn_two_theta': ('l2', 'quadprog', 1.5, None, 0.2, 'two_theta'),
}


def run_walk(name: str) -> dict:
    """Run the walk ``name`` of :data:`WALKS`; return its per-tick arrays."""
    spec = WALKS[name]
    formulation, solver, push, goal = spec[:4]
    yaw_rate = spec[4] if len(spec) > 4 else 0.0
    ff_mode = spec[5] if len(spec) > 5 else 'theta'
    cfg = WalkingConfig().replace(mpc={'formulation': formulation, 'solver': solver,
                                       'ff_mode': ff_mode})
    plan = None if goal is not None else straight_plan(10, 0.04, cfg.gait, yaw_rate=yaw_rate)
    mpc = WalkingMpc(cfg, plan)
    if goal is not None:
        mpc.set_velocity_goal(*goal)
    acc = np.array([0.0, push / cfg.lipm.mass])
    T = cfg.mpc.sampling_period
    state = None
    zmp, com, feet = [], [], []
    for k in range(TICKS):
        res = mpc.step(state)
        zmp.append(res.zmp)
        com.append(res.com[:, 0, :])
        f = np.full((MAX_STEPS, 2), np.nan)
        steps = mpc.timeline.steps[:MAX_STEPS]
        f[:len(steps)] = [s.actual for s in steps]
        feet.append(f)
        extra = acc if PUSH_TICKS[0] <= k < PUSH_TICKS[1] else None
        state = integrate(res.com[0], res.jerk[0], T, extra)
    moved = max(float(np.max(np.abs(s.actual - s.ref[:2]))) for s in mpc.timeline.steps)
    return {'zmp': np.array(zmp), 'com': np.array(com), 'feet': np.array(feet),
            'moved': np.array(moved)}


def main(argv=None) -> int:
    """Write every walk of :data:`WALKS` to the .npz file given as argument."""
    argv = sys.argv[1:] if argv is None else argv
    out = {}
    for name in WALKS:
        walk = run_walk(name)
        for key, value in walk.items():
            out[f'{name}/{key}'] = value
        print(f'{name}: feet moved up to {float(walk["moved"]):.4f} m from their references')
    np.savez_compressed(argv[0], **out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
