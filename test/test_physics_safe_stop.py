# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The safe stop of MuJoCo's :class:`~walking_mpc.physics.controller.PlanFollower` (issue 21).

What ``mujoco_simulator`` (``controller: true``) runs, in simulated time with no ROS: the core
MPC in velocity mode (0.08 m/s) makes a plan every 0.1 s for the follower, which runs the
stabilizer, the anchored feet and the IK on :class:`~walking_mpc.physics.runner.PlantRunner`
every 10 ms. After 2.5 s the plans stop (a dead generator). The checks are MuJoCo's ground
truth: the torso's fall flag, the CoM's motion over the last second, and its ground
projection inside the convex hull of the feet's floor contacts (scipy, independent of the
stop's own support polygon).
"""
import numpy as np
import pytest
from scipy.spatial import ConvexHull

from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import WalkingConfig
from walking_mpc.physics.controller import PlanFollower
from walking_mpc.physics.runner import PlantRunner
from walking_mpc.physics.walk import _com_plan, _steps_of

CFG = WalkingConfig()
DT = 0.01
PLANS_UNTIL = 2.5       # [s] the generator dies here
DURATION = 6.0          # [s]


def walk_then_lose_the_generator(plan_timeout: float) -> dict:
    T, c_z = CFG.mpc.sampling_period, CFG.lipm.com_height
    mpc = WalkingMpc(CFG)
    mpc.set_velocity_goal(0.08, 0.0, 0.0)
    runner = PlantRunner(CFG.lipm, CFG.gait, settle_duration=0.3)
    follower = PlanFollower(runner, CFG.gait, dt=DT, plan_timeout=plan_timeout)
    coms, fallen_at, ratio = [], None, int(round(T / DT))
    for k in range(int(round(DURATION / DT))):
        t = k * DT
        if k % ratio == 0 and t < PLANS_UNTIL - 1e-9:
            res = mpc.step(runner.filter.state if k == 0 else None)
            follower.set_plan(_com_plan(res, t, T, c_z, 0.3), _steps_of(res))
        targets, jerk = follower.command(t)
        out = runner.advance(DT, targets, jerk)
        follower.after_step()
        coms.append(runner.plant.com())
        if out.fallen:
            fallen_at = t
            break
    feet = np.vstack([runner.plant.contact_points(side)[0] for side in ('left', 'right')])
    return {'fallen_at': fallen_at, 'coms': np.array(coms), 'feet': feet,
            'walked': float(coms[int(PLANS_UNTIL / DT) - 1][0] - coms[0][0]),
            'follower': follower}


def inside_hull(point, points) -> float:
    """Signed distance [m] of ``point`` inside the convex hull of ``points`` (k, 2) (> 0 in)."""
    hull = ConvexHull(points)
    return float(-np.max(hull.equations[:, :2] @ point + hull.equations[:, 2]))


@pytest.mark.slow
def test_a_generator_that_stops_planning_leaves_the_mujoco_nao_standing():
    run = walk_then_lose_the_generator(plan_timeout=1.0)
    follower = run['follower']
    assert run['walked'] > 0.1                  # it was walking when the plans stopped
    assert run['fallen_at'] is None
    assert follower.safe_stops == 1 and 'plan stale' in follower.stopping
    last = run['coms'][-int(1.0 / DT):]         # the last second: at rest
    assert np.max(np.linalg.norm(last[:, :2] - last[-1, :2], axis=1)) < 0.005
    assert last[-1, 2] > 0.2                    # upright (CoM height ~0.26 m)
    # over the feet on the floor: its ground projection inside their contacts' hull
    assert len(run['feet']) >= 3
    assert inside_hull(last[-1, :2], run['feet'][:, :2]) > 0.002


@pytest.mark.slow
def test_without_the_safe_stop_the_same_walk_falls():
    """Negative control: plan_timeout 0, the follower holds the last knot and walks on."""
    run = walk_then_lose_the_generator(plan_timeout=0.0)
    assert run['walked'] > 0.1 and run['fallen_at'] is not None
    assert run['follower'].safe_stops == 0
