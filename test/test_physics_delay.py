# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The loop under a sensing + actuation delay: the MPC's state gain scheduled by the delay.

The rule is restated here (lambda D held at ``state_gain`` x ``state_gain_delay`` beyond that
delay) and the walk run with the scheduled gain is compared with the same walk run with that
gain set by hand and the schedule off.
"""
import numpy as np
import pytest

from walking_mpc.footsteps import straight_plan
from walking_mpc.params import WalkingConfig
from walking_mpc.physics.sensors import SensorParams
from walking_mpc.physics.walk import PhysicsParams, run_physics, scheduled_state_gain

CFG = WalkingConfig()


@pytest.mark.parametrize('sensing, actuation', [(0.0, 0.0), (0.01, 0.0), (0.01, 0.01),
                                                (0.02, 0.01), (0.02, 0.02), (0.05, 0.03)])
def test_state_gain_times_delay_is_held_beyond_the_schedule_delay(sensing, actuation):
    params = PhysicsParams()
    sensors = SensorParams(sensing_delay=sensing, actuation_delay=actuation)
    gain = scheduled_state_gain(params, sensors)
    delay = sensing + actuation
    if delay <= params.state_gain_delay:
        assert gain == params.state_gain
    else:
        assert gain * delay == pytest.approx(params.state_gain * params.state_gain_delay,
                                             rel=1e-12)
        assert gain < params.state_gain
    off = params.replace(state_gain_delay=0.0)
    assert scheduled_state_gain(off, sensors) == params.state_gain


def test_delayed_walk_runs_with_the_scheduled_gain_nominal_walk_unchanged():
    plan = straight_plan(2, 0.04, CFG.gait)
    late = SensorParams(sensing_delay=0.02, actuation_delay=0.02)
    by_hand = PhysicsParams(state_gain=0.3 * 0.02 / 0.04, state_gain_delay=0.0)
    a = run_physics(CFG, plan, sensors=late, seed=2)
    b = run_physics(CFG, plan, sensors=late, seed=2, params=by_hand)
    c = run_physics(CFG, plan, sensors=late, seed=2, params=PhysicsParams(state_gain_delay=0.0))
    assert np.array_equal(np.array(a.com_true), np.array(b.com_true))
    assert not np.array_equal(np.array(a.com_true), np.array(c.com_true))
    # NAO's nominal 10 + 10 ms: the schedule leaves the gain as it is
    d = run_physics(CFG, plan, seed=2)
    e = run_physics(CFG, plan, seed=2, params=PhysicsParams(state_gain_delay=0.0))
    assert np.array_equal(np.array(d.com_true), np.array(e.com_true))
