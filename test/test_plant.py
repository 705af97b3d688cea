# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The LIPM plant's fall rule, without ROS: a fall stops the plant until reset.

Before this rule a plan stamped before the fall redid the integration from the last state
before it up to the current time (a late plan replayed), and the fallen LIPM's CoM ran away
exponentially (0.43 m -> 9289 m within 5 s of the demo's 6 N push). The fall instant is
computed independently: without a plan c'' = 0, so the ZMP is the CoM and the capture point
is c + c' / omega with c' = a t under a constant push acceleration a.
"""
import math

import numpy as np
import pytest

from helpers.core import C_Z, G
from walking_mpc.lipm_plant import Disturbance, JerkPlan, LipmPlant

NS = 1_000_000_000
T0 = 100 * NS
STEP = 10_000_000       # [ns] 10 ms ticks
FALL_DISTANCE = 0.15


def _plan(stamp_ns, jerk=(0.0, 50.0), n=16):
    times = stamp_ns + np.arange(n, dtype=np.int64) * 100_000_000
    acc = np.outer(np.arange(n) * 0.1, jerk)
    return JerkPlan.from_accelerations(times, acc, stamp_ns)


def _pushed_plant():
    plant = LipmPlant((0.1, -0.05))
    plant.advance_to(T0)
    a = np.array([0.0, 8.0])          # [m/s^2] F / m
    plant.add_push(Disturbance(T0, T0 + NS, a))
    return plant, a


def test_fall_is_detected_when_the_capture_point_leaves_fall_distance():
    plant, a = _pushed_plant()
    omega = math.sqrt(G / C_Z)
    expected = next(k for k in range(1, 100) if a[1] * k * STEP * 1e-9 / omega > FALL_DISTANCE)
    for k in range(1, 100):
        plant.advance_to(T0 + k * STEP)
        if plant.check_fall(FALL_DISTANCE, C_Z, G):
            break
    assert k == expected
    assert plant.fallen and plant.fallen_ns == T0 + k * STEP
    assert 'fall_distance' in plant.fall_reason
    # the fallen state is the state at the fall tick: c' = a t, c = c0 + a t^2 / 2
    t = k * STEP * 1e-9
    np.testing.assert_allclose(plant.state[1], a * t, atol=1e-12)
    np.testing.assert_allclose(plant.state[0], np.array([0.1, -0.05]) + a * t * t / 2,
                               atol=1e-12)


def test_after_a_fall_nothing_moves_the_plant_until_reset():
    plant, _ = _pushed_plant()
    k = 0
    while not plant.check_fall(FALL_DISTANCE, C_Z, G):
        k += 1
        plant.advance_to(T0 + k * STEP)
    fallen = plant.state.copy()
    t_fall = plant.t_ns
    # a late plan stamped before the fall (what the simulator replayed), a new push, 5 s
    assert plant.set_plan(_plan(T0), replay=True) is False
    assert plant.add_push(Disturbance(t_fall, t_fall + NS, np.array([50.0, 0.0]))) is False
    for j in range(1, 501):
        assert plant.advance_to(t_fall + j * STEP)
        assert plant.set_plan(_plan(t_fall + (j - 5) * STEP), replay=True) is False
    assert plant.t_ns == t_fall + 500 * STEP
    assert np.array_equal(plant.state, fallen)
    assert plant.plan is None and plant.pushes == []
    # reset: standing at rest again, integrating the next plan
    plant.reset((0.2, 0.0))
    assert not plant.fallen and plant.fall_reason == ''
    plant.advance_to(T0 + 600 * STEP)
    plant.set_plan(_plan(T0 + 600 * STEP, jerk=(1.0, 0.0)))
    plant.advance_to(T0 + 610 * STEP)
    t = 10 * STEP * 1e-9
    assert plant.state[0, 0] == pytest.approx(0.2 + t ** 3 / 6, abs=1e-12)


def test_a_non_finite_state_is_a_fall():
    plant = LipmPlant((0.0, 0.0))
    plant.advance_to(T0)
    plant.state[1, 0] = float('nan')
    assert plant.check_fall(FALL_DISTANCE, C_Z, G)


def test_walking_state_is_not_a_fall():
    plant = LipmPlant((0.0, 0.0))
    plant.advance_to(T0)
    plant.set_plan(_plan(T0, jerk=(0.1, 0.1)))
    for k in range(1, 11):
        plant.advance_to(T0 + k * STEP)
        assert not plant.check_fall(FALL_DISTANCE, C_Z, G)
    assert np.all(plant.state[0] != 0.0)        # it did integrate
