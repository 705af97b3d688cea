# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The lipm_simulator's policy without ROS (:class:`walking_mpc.lipm_loop.LipmLoop`).

Times are numbers (ROS time in ns, wall time in s): no clock, no executor. Expectations are
written from the parameters' documented meaning, not read back from the loop.
"""
import math

import numpy as np
import pytest

from walking_mpc.jerk_plan import JerkPlan, NS
from walking_mpc.lipm_loop import LipmLoop, SimulatorParams, STALL_WAIT
from walking_mpc.params import LipmParams
from walking_mpc.verdicts import Level

T0 = 100 * NS
MS = NS // 1000


def loop(**params):
    events = []
    sim = LipmLoop(SimulatorParams.from_dict(params), LipmParams(),
                   lambda level, text, throttled: events.append((level, text)))
    sim.events = events     # what it asked to log
    return sim


def still_plan(stamp_ns, seconds=2.0):
    """Zero jerk (the CoM at rest stays at rest) from ``stamp_ns`` for ``seconds``."""
    times = stamp_ns + np.arange(0, int(seconds * 10) + 1) * 100 * MS
    return JerkPlan(times, np.zeros((len(times) - 1, 2)), stamp_ns)


def test_push_schedule_delay_pending_limit_and_reason():
    sim = loop(push_max_pending=2, push_duration=0.1)
    sim.advance(T0)
    acc = np.array([1.0, 0.0])
    assert sim.on_push(0, T0, acc) is None                  # unstamped: from now
    assert sim.plant.pushes[-1].start_ns == T0 and sim.last_push_delay == 0.0
    assert sim.on_push(T0 - 30 * MS, T0, acc) is None       # 30 ms late: shifted to T0
    assert sim.late_pushes == 1 and sim.last_push_delay == pytest.approx(0.03)
    assert sim.plant.pushes[-1].start_ns == T0
    assert sim.plant.pushes[-1].end_ns == T0 + 100 * MS      # push_duration
    assert any(level == Level.WARN and 'late' in text for level, text in sim.events)
    reason = sim.on_push(T0 + 10 * MS, T0, acc)              # a third one: over the limit
    assert reason and 'push_max_pending' in reason and sim.pushes_applied == 2
    # an ended push is forgotten HISTORY_DURATION (1 s) after it ended: room again
    assert sim.on_push(0, T0 + 1200 * MS, acc) is None and sim.pushes_applied == 3


def test_a_stall_defers_the_tick_until_a_newer_plan_or_stall_wait():
    sim = loop(stall_warning=0.25)
    assert sim.tick(T0, wall=0.0, sim_time=False)
    sim.on_plan(T0, still_plan(T0))             # a plan from before the stall does not count
    assert not sim.tick(T0 + 400 * MS, wall=0.4, sim_time=False)      # 0.4 s > 0.25 s
    assert sim.stalls == 1 and sim.last_stall == pytest.approx(0.4)
    assert sim.notice.startswith('stalled 0.400 s')
    assert not sim.tick(T0 + 410 * MS, wall=0.41, sim_time=False)     # no plan yet: wait
    assert sim.plant.t_ns == T0
    sim.on_plan(T0 + 405 * MS, still_plan(T0 + 405 * MS))             # sent meanwhile
    assert sim.tick(T0 + 420 * MS, wall=0.42, sim_time=False)
    assert sim.plant.t_ns == T0 + 420 * MS
    # without a plan the wait ends STALL_WAIT of wall time after the stall
    other = loop(stall_warning=0.25)
    other.tick(T0, 0.0, False)
    other.tick(T0 + 400 * MS, 0.4, False)
    assert not other.tick(T0 + 500 * MS, 0.4 + STALL_WAIT - 0.01, False)
    assert other.tick(T0 + 600 * MS, 0.4 + STALL_WAIT + 0.01, False)


def test_with_simulated_time_a_gap_is_a_time_jump_integrated_at_once():
    sim = loop(stall_warning=0.25)
    sim.tick(T0, 0.0, True)
    assert sim.tick(T0 + NS, 0.0, True)
    assert sim.time_jumps == 1 and sim.stalls == 1 and sim.plant.t_ns == T0 + NS
    assert 'time jumped forward 1.000 s' in sim.notice


def test_lockstep_waits_for_the_plan_then_times_out_on_wall_time():
    sim = loop(clock=True, lockstep=True, period=0.01, plan_period=0.1, lockstep_timeout=2.0,
               start_time=100.0)
    for _ in range(5):                                  # free until the first plan
        assert sim.clock_step(wall=0.0)
    assert sim.t_ns == T0 + 50 * MS
    sim.on_plan(T0, still_plan(T0))
    # waits from t once plan stamp + plan_period <= t: T0 + 100 ms
    steps = sum(sim.clock_step(wall=0.0) for _ in range(20))
    assert steps == 5 and sim.t_ns == T0 + 100 * MS and sim.waiting()
    assert not sim.clock_step(wall=1.99)
    assert sim.clock_step(wall=2.0) and sim.lockstep_timeouts == 1
    sim.on_plan(T0 + 100 * MS, still_plan(T0 + 100 * MS))
    assert not sim.waiting() and sim.clock_step(wall=2.0)


def test_status_levels_and_the_notice_said_once():
    sim = loop()
    sim.advance(T0)
    assert sim.status()[:2] == (Level.OK, 'standing or walking')
    sim.tick(T0, 0.0, True)
    sim.tick(T0 + NS, 0.0, True)
    level, message, values = sim.status()
    assert level == Level.WARN and message.startswith('time jumped forward')
    assert values['time_jumps'] == 1
    assert sim.status()[0] == Level.OK                  # said once
    # a push the LIPM cannot stand: c' = F / m t; xi - z = c' / omega (no plan: z = c)
    lipm = LipmParams()
    omega = math.sqrt(lipm.gravity / lipm.com_height)
    acc = 0.15 * omega / 0.1 * 1.5                      # 1.5 x the fall bound within 0.1 s
    sim.params = SimulatorParams.from_dict({'push_duration': 0.2})
    sim.on_push(0, T0 + NS, np.array([acc, 0.0]))
    sim.advance(T0 + NS + 100 * MS)
    level, message, values = sim.status()
    assert sim.fallen and level == Level.ERROR and message == sim.plant.fall_reason
    assert values['fallen'] is True
    assert sim.on_push(0, T0 + 2 * NS, np.array([0.0, 1.0])) is None
    sim.on_plan(T0 + 2 * NS, still_plan(T0 + 2 * NS))
    assert sim.ignored_while_fallen == 2
    sim.reset()
    assert not sim.fallen and sim.resets == 1 and sim.status()[0] == Level.OK


def test_the_stop_support_uses_the_newest_footsteps_stamped_before_the_time():
    sim = loop(double_support_duration=0.2)
    assert sim.stop_support(T0) is None                 # no footsteps
    old = [(99.0, 0.0, 0.05, 0.0), (99.5, 0.0, -0.05, 0.0)]     # both feet down long ago
    new = [(99.0, 0.5, 0.05, 0.0), (99.5, 0.5, -0.05, 0.0)]     # the same, 0.5 m ahead
    sim.on_footsteps(T0, old)
    sim.on_footsteps(T0 + NS, new)
    front, left, back, right = SimulatorParams().stop_zmp_bounds
    for t, x in ((T0 + 500 * MS, 0.0), (T0 + 2 * NS, 0.5), (T0 - NS, 0.5)):   # last: back
        xs = np.asarray(sim.stop_support(t))[:, 0]
        assert xs.min() == pytest.approx(x - back) and xs.max() == pytest.approx(x + front)


def test_lockstep_wait_holds_until_the_wall_time_bound_and_counts_the_cut():
    from walking_mpc.lockstep import LockstepWait, plan_late
    wait = LockstepWait(2.0)
    assert not wait.hold(False, 0.0)                    # the input is in: advance
    assert wait.hold(True, 10.0) and wait.hold(True, 11.99)     # waits from 10 s on
    assert not wait.hold(True, 12.0) and wait.timeouts == 1     # 2 s later: advance anyway
    assert wait.hold(True, 12.5)                        # a new wait starts from there
    assert not wait.hold(False, 12.6) and wait.timeouts == 1
    assert not plan_late(None, 100, 10 ** 9)            # before the first plan: free
    assert plan_late(900, 100, 1000) and not plan_late(901, 100, 1000)


def test_push_schedule_starts_no_earlier_than_now_and_sums_the_acting_forces():
    from walking_mpc.physics.push_schedule import PushSchedule
    pushes = PushSchedule()
    pushes.add(0, 10 * MS, 0.1, (1.0, 0.0, 0.0))            # stamp 0: from now (10 ms)
    pushes.add(50 * MS, 10 * MS, 0.1, (0.0, 2.0, 0.0))      # stamped ahead: from 50 ms
    np.testing.assert_array_equal(pushes.force(5 * MS), 0.0)
    np.testing.assert_array_equal(pushes.force(20 * MS), (1.0, 0.0, 0.0))
    np.testing.assert_array_equal(pushes.force(60 * MS), (1.0, 2.0, 0.0))
    np.testing.assert_array_equal(pushes.force(110 * MS), (0.0, 2.0, 0.0))   # [10, 110) over
    pushes.expire(110 * MS)
    assert len(pushes.pushes) == 1
    pushes.clear()
    np.testing.assert_array_equal(pushes.force(60 * MS), 0.0)


def test_mujoco_plant_status_levels():
    from walking_mpc.physics.push_schedule import plant_status
    assert plant_status(None, False) == (Level.OK, 'standing')
    assert plant_status(None, True) == (Level.WARN, 'plan stale: safe stop')
    assert plant_status(2.5, True) == (Level.ERROR, 'fallen at t = 2.500 s')
