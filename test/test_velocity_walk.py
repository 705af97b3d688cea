# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Closed-loop velocity-mode walking: WalkingMpc + VelocityPlanner on the exact LIPM plant.

Each run starts at rest, CoM above the midpoint of the feet, and integrates the first jerk of
every solve over T = 0.1 s (``lipm.integrate``). Velocities are measured over whole gait cycles
(two steps, 1.2 s = 12 ticks) so the lateral sway averages out: the CoM velocity of each tick
is expressed in the robot frame of the heading h_k, v_k = R(h_k)^T c'_k, and the mean of v_k
is compared with the goal (on a straight line this is the displacement over the time).
"""
import math

import numpy as np
import pytest

from walking_mpc.footsteps import Support
from walking_mpc.lipm import integrate
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import WalkingConfig

T = 0.1
CYCLE = 12          # ticks per gait cycle (two steps of 0.6 s)
WARMUP = 24         # ticks: initial double support and the first steps
MEASURE = 9 * CYCLE     # 10.8 s of walking measured

pytestmark = pytest.mark.slow


def run(goal, ticks, formulation='bounded', mpc=None, state=None):
    """Close the loop for ``ticks`` ticks; return the MPC, the CoM states and the headings."""
    if mpc is None:
        mpc = WalkingMpc(WalkingConfig().replace(mpc={'formulation': formulation}))
    mpc.set_velocity_goal(*goal)
    state = np.zeros((3, 2)) if state is None else state
    states, headings = [state], [mpc.timeline.headings(mpc.tick, 1)[0]]
    for _ in range(ticks):
        res = mpc.step(state)
        assert res.report.found, res.report.status
        state = integrate(state, res.plan.jerk[0], T)
        states.append(state)
        headings.append(mpc.timeline.headings(mpc.tick, 1)[0])
    return mpc, np.array(states), np.array(headings)


def local_velocity(states, headings, start, cycles):
    """Mean CoM velocity in the robot frame over whole cycles, (2,)."""
    out = []
    for k in range(start, start + cycles * CYCLE):
        h = headings[k]
        R = np.array([[math.cos(h), -math.sin(h)], [math.sin(h), math.cos(h)]])
        out.append(R.T @ states[k, 1])
    return np.mean(out, axis=0)


@pytest.mark.parametrize('goal, formulation', [
    ((0.08, 0.0, 0.0), 'bounded'),
    ((0.08, 0.0, 0.0), 'l1'),
    ((0.08, 0.0, 0.0), 'jerk'),
    ((-0.04, 0.0, 0.0), 'bounded'),
    ((0.0, 0.02, 0.0), 'bounded'),
    ((0.0, -0.02, 0.0), 'linf'),
    ((0.05, 0.015, 0.0), 'bounded'),
    ((0.06, 0.0, 0.2), 'bounded'),
    ((0.06, 0.0, -0.3), 'l2'),
])
def test_average_velocity_follows_goal(goal, formulation):
    mpc, states, headings = run(goal, WARMUP + MEASURE, formulation)
    v = local_velocity(states, headings, WARMUP, MEASURE // CYCLE)
    target = np.array(goal[:2])
    assert np.linalg.norm(v - target) <= 0.05 * np.linalg.norm(target), v
    # heading: turned by wz over the measured 10.8 s; straight walking keeps heading 0
    turned = headings[WARMUP + MEASURE] - headings[WARMUP]
    if goal[2] == 0.0:
        assert abs(turned) < 1e-9
        assert np.max(np.abs(headings)) < 1e-9
    else:
        assert turned == pytest.approx(goal[2] * MEASURE * T, rel=0.05)
    # world-frame direction of travel over the last cycle agrees with the heading
    d = states[-1, 0] - states[-1 - CYCLE, 0]
    h = headings[-1 - CYCLE // 2]
    direction = math.atan2(d[1], d[0]) - math.atan2(goal[1], goal[0])
    assert abs((direction - h + math.pi) % (2 * math.pi) - math.pi) < 0.15


def test_turning_on_the_spot_turns():
    mpc, states, headings = run((0.0, 0.0, 0.4), WARMUP + MEASURE)
    turned = headings[WARMUP + MEASURE] - headings[WARMUP]
    assert turned == pytest.approx(0.4 * MEASURE * T, rel=0.05)
    # feet yaw turned as well, and the CoM stayed near the spot
    assert mpc.timeline.steps[-1].yaw > 4.0
    assert np.max(np.linalg.norm(states[:, 0], axis=1)) < 0.03


def test_stop_ends_in_double_support_with_com_still():
    mpc, states, _ = run((0.08, 0.0, 0.2), 40)
    mpc, states, _ = run((0.0, 0.0, 0.0), 40, mpc=mpc, state=states[-1])
    tl = mpc.timeline
    assert tl.standing(mpc.tick)
    kind, a, b, j, n = tl.phase_at(mpc.tick)
    assert (kind, n) == (Support.DOUBLE, 0)
    fa, fb = tl.steps[a], tl.steps[b]
    n_steps = len(tl.steps)
    assert abs(fa.yaw - fb.yaw) < 1e-12
    assert np.linalg.norm(fa.actual - fb.actual) == pytest.approx(0.1, abs=1e-3)
    # CoM still, above the midpoint of the feet (ZMP centred)
    final = states[-1]
    assert np.linalg.norm(final[1]) < 2e-3
    assert np.linalg.norm(final[2]) < 2e-2
    assert np.linalg.norm(final[0] - (fa.actual + fb.actual) / 2) < 5e-3
    # and it stays there
    mpc, more, _ = run((0.0, 0.0, 0.0), 20, mpc=mpc, state=final)
    assert np.max(np.linalg.norm(more[:, 0] - final[0], axis=1)) < 2e-3
    assert len(mpc.timeline.steps) == n_steps


def test_restart_after_stop():
    mpc, states, _ = run((0.08, 0.0, 0.0), 40)
    mpc, states, _ = run((0.0, 0.0, 0.0), 40, mpc=mpc, state=states[-1])
    x_stop = states[-1, 0, 0]
    mpc, states, headings = run((0.08, 0.0, 0.0), WARMUP + 5 * CYCLE, mpc=mpc,
                                state=states[-1])
    v = local_velocity(states, headings, WARMUP, 5)
    assert v == pytest.approx([0.08, 0.0], abs=0.004)
    assert states[-1, 0, 0] > x_stop + 0.3


def test_goal_change_mid_walk_keeps_current_steps():
    mpc, states, _ = run((0.08, 0.0, 0.0), 33, 'l1')
    tl = mpc.timeline
    target = tl.swing_target(mpc.tick)
    kept = [(s.side, s.ref.tolist(), s.touchdown) for s in tl.steps[:target + 1]]
    mpc, more, headings = run((0.03, 0.0, 0.3), WARMUP + 4 * CYCLE, mpc=mpc, state=states[-1])
    assert [(s.side, s.ref.tolist(), s.touchdown) for s in mpc.timeline.steps[:target + 1]] == kept
    # the CoM state is continuous across the change and the new goal is followed
    assert np.linalg.norm(more[1, 1] - states[-1, 1]) < 0.05
    v = local_velocity(more, headings, WARMUP, 4)
    assert np.linalg.norm(v - [0.03, 0.0]) <= 0.05 * 0.03
