# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Tests of the preview window (samples k+1 .. k+N) against hand-written timelines.

Timeline of ``plan()`` (T = 0.1 s, ds 2, ss 4, initial ds 4 ticks), touch-downs:
R1 0, L2 8, R3 14, L4 20; the last double support ends at 22, then the robot stands.
Predefined theta of double-support sample j of n is (j + 1) / (n + 1) (eq. (12), linear),
0.5 in the standing double support. Steps are variable when not landed and more than
lock_time = 1 tick ahead (set explicitly).
"""
import numpy as np
import pytest

from walking_mpc.footsteps import Footstep, FootstepPlan, Timeline
from walking_mpc.params import GaitParams, MpcParams
from walking_mpc.velocity import VelocityPlanner
from walking_mpc.window import build_window, DOUBLE, SINGLE

T = 0.1
N = 15
MPC = MpcParams(lock_time=0.1)    # one tick
S, D = SINGLE, DOUBLE
F = [np.array([0.0, 0.05]), np.array([0.0, -0.05]), np.array([0.05, 0.06]),
     np.array([0.10, -0.04]), np.array([0.10, 0.06])]
YAW = [0.0, 0.0, 0.1, 0.2, 0.2]


def plan():
    sides = ['left', 'right'] * 3
    steps = [Footstep(sides[i], *F[i], YAW[i]) for i in range(5)]
    steps[1] = Footstep('right', *F[1], YAW[1], ds_duration=0.4)
    return FootstepPlan(tuple(steps), 0.0)


def timed(ss, ds, ids):
    """Four steps with single support ``ss``, double support ``ds``, initial ``ids`` [s]."""
    return (Footstep('left', 0.0, 0.05, 0.0, ds, ss), Footstep('right', 0.0, -0.05, 0.0, ids, ss),
            Footstep('left', 0.04, 0.05, 0.0, ds, ss), Footstep('right', 0.04, -0.05, 0.0, ds, ss))


def timeline():
    return Timeline.from_plan(plan(), T, GaitParams())


def check(win, kind, a, b, theta, ff, yaw):
    np.testing.assert_array_equal(win.kind, kind)
    np.testing.assert_array_equal(win.step_a, a)
    np.testing.assert_array_equal(win.step_b, b)
    np.testing.assert_allclose(win.theta, theta, atol=1e-12)
    np.testing.assert_array_equal(win.ff, ff)
    np.testing.assert_allclose(win.yaw, yaw, atol=1e-12)


def test_window_before_start_in_double_support():
    win = build_window(timeline(), -1, N, MPC)       # samples 0 .. 14
    assert win.standing
    check(win,
          kind=[D] * 4 + [S] * 4 + [D] * 2 + [S] * 4 + [D],
          a=[0] * 4 + [1] * 4 + [1, 1] + [2] * 4 + [2],
          b=[1] * 4 + [1] * 4 + [2, 2] + [2] * 4 + [3],
          theta=[0.2, 0.4, 0.6, 0.8] + [0] * 4 + [1 / 3, 2 / 3] + [0] * 4 + [1 / 3],
          ff=[True] * 4 + [False] * 11,
          yaw=[0.0] * 10 + [0.1] * 5)
    assert win.variable == [2, 3]
    np.testing.assert_allclose(win.zmp_ref[0], 0.8 * F[0] + 0.2 * F[1])
    np.testing.assert_allclose(win.zmp_ref[5], F[1])
    np.testing.assert_allclose(win.zmp_ref[9], F[1] / 3 + 2 * F[2] / 3)
    np.testing.assert_allclose(win.zmp_ref[14], 2 * F[2] / 3 + F[3] / 3)


def test_window_starting_in_double_support_is_ff():
    tl = timeline()
    tl.land(8)
    win = build_window(tl, 8, N, MPC)                # now: DS 1 -> 2, j = 0; samples 9 .. 23
    assert not win.standing
    check(win,
          kind=[D] + [S] * 4 + [D] * 2 + [S] * 4 + [D] * 2 + [D] * 2,
          a=[1] + [2] * 4 + [2, 2] + [3] * 4 + [3] * 4,
          b=[2] + [2] * 4 + [3, 3] + [3] * 4 + [4] * 4,
          theta=[2 / 3] + [0] * 4 + [1 / 3, 2 / 3] + [0] * 4 + [0.25, 0.5, 0.5, 0.5],  # final DS
          ff=[True] + [False] * 14,
          yaw=[0.0] + [0.1] * 6 + [0.2] * 8)
    assert win.variable == [3, 4]
    np.testing.assert_allclose(win.nominal[2], F[2])


def test_locked_step_is_fixed():
    tl = timeline()
    tl.land(13)
    win = build_window(tl, 13, N, MPC)               # R3 touches down at 14 = 13 + lock
    assert win.variable == [4]
    win = build_window(tl, 12, N, MPC)
    assert win.variable == [3, 4]
    assert build_window(tl, 12, N, MPC, adapt_feet=False).variable == []


def test_window_at_stop_ends_centred():
    tl = timeline()
    tl.land(20)
    win = build_window(tl, 20, N, MPC)               # now: DS 3 -> 4 (last), samples 21 ..
    check(win, kind=[D] * N, a=[3] * N, b=[4] * N, theta=[0.5] * N,   # final DS: up to 0.5
          ff=[True] * N, yaw=[0.2] * N)
    np.testing.assert_allclose(win.zmp_ref, np.tile((F[3] + F[4]) / 2, (N, 1)))
    win = build_window(tl, 30, N, MPC)
    assert win.standing and win.variable == []
    np.testing.assert_allclose(win.zmp_ref, np.tile((F[3] + F[4]) / 2, (N, 1)))


def test_window_non_default_timing():
    # ss 0.3 (3 ticks), ds 0.1 (1 tick), initial ds 0.2, start 0.5: R1 5, L2 10, R3 14
    steps = timed(0.3, 0.1, 0.2)
    tl = Timeline.from_plan(FootstepPlan(steps, 0.5), T, GaitParams())
    win = build_window(tl, 3, 12, MPC)               # samples 4 .. 15
    check(win,
          kind=[D, D, D, S, S, S, D, S, S, S, D, D],
          a=[0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 2],
          b=[1, 1, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3],
          theta=[0.5, 1 / 3, 2 / 3, 0, 0, 0, 0.5, 0, 0, 0, 0.5, 0.5],
          ff=[True] * 3 + [False] * 9,
          yaw=[0.0] * 12)


def test_window_ss05_ds03():
    # ss 5, ds 3, initial ds 3, start 0: R1 0 (DS 0-2, SS 3-7), L2 8 (DS 8-10), SS 11-15
    steps = timed(0.5, 0.3, 0.3)
    tl = Timeline.from_plan(FootstepPlan(steps, 0.0), T, GaitParams())
    tl.land(1)
    win = build_window(tl, 1, 10, MPC)               # samples 2 .. 11
    check(win,
          kind=[D] + [S] * 5 + [D] * 3 + [S],
          a=[0] + [1] * 5 + [1] * 3 + [2],
          b=[1] + [1] * 5 + [2] * 3 + [2],
          theta=[0.75] + [0] * 5 + [0.25, 0.5, 0.75] + [0],
          ff=[True] + [False] * 9,
          yaw=[0.0] * 10)


def test_window_after_velocity_start_rotates_rectangles():
    gait = GaitParams()
    tl = Timeline.from_plan(FootstepPlan((Footstep('left', 0.0, 0.05),
                                          Footstep('right', 0.0, -0.05, 0.0, 0.4)), 0.0),
                            T, gait)
    planner = VelocityPlanner(gait, T)
    planner.update(tl, 10, (0.05, 0.0, 0.4), N)       # restart at 10: DS 10-13, L2 at 18
    win = build_window(tl, 10, N, MPC)               # samples 11 .. 25
    check(win,
          kind=[D] * 3 + [S] * 4 + [D] * 2 + [S] * 4 + [D] * 2,
          a=[0] * 3 + [1] * 4 + [1, 1] + [2] * 4 + [2, 2],
          b=[1] * 3 + [1] * 4 + [2, 2] + [2] * 4 + [3, 3],
          theta=[0.4, 0.6, 0.8] + [0] * 4 + [1 / 3, 2 / 3] + [0] * 4 + [1 / 3, 2 / 3],
          ff=[True] * 3 + [False] * 12,
          yaw=[0.0] * 9 + [0.24] * 6)
    assert win.variable == [2, 3]
    assert tl.steps[3].yaw == pytest.approx(0.48)


def test_final_double_support_ramps_monotonically_to_the_mid_point():
    from walking_mpc.footsteps import straight_plan, Timeline
    from walking_mpc.params import MpcParams, GaitParams
    from walking_mpc.window import build_window
    gait = GaitParams()
    tl = Timeline.from_plan(straight_plan(4, 0.04, gait), 0.1, gait)
    last = len(tl.steps) - 1
    td = tl.steps[last].touchdown
    win = build_window(tl, td - 3, 15, MpcParams())
    th = [t for t, b, k in zip(win.theta, win.step_b, win.kind) if b == last and k != 0]
    assert th == sorted(th) and max(th) == pytest.approx(0.5) and th[-1] == 0.5
