# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The ``walking-mpc demo`` end to end, as a subprocess on its own DDS domain (slow)."""
import numpy as np
import pytest

from helpers.process import demo_summary

pytestmark = [pytest.mark.slow, pytest.mark.ros]


def test_demo_short_run(tmp_path):
    """
    A 6 s demo writes the bag and the plots, walks, and recovers from the push.

    The demo runs in simulated time, the LIPM plant in lockstep with the generator's plans, so
    where the push lands in the gait does not depend on the CPU load: it is stamped with the
    start of a single support read from the generator's window and must act from that stamp
    (no late push), 0.2 s (the double support) after a touch-down. There the 1.2 N push moves
    a foot by 7 mm (left single support) or 16 mm (right) in ``simulate`` (l1); it must move
    one by more than 5 mm here, without a divergence, and the later feet are back on their
    references.
    """
    out = tmp_path / 'demo'
    summary = demo_summary(out, 6.0, 1.2, timeout=240)
    assert summary['steps_taken'] > 0
    # the push landed where it was stamped: the start of a single support
    assert summary['push_time'] is not None
    assert summary['late_pushes'] == 0 and summary['push_delay_max'] == 0.0, summary
    assert summary['push_after_touchdown'] == pytest.approx(0.2, abs=1e-6), summary
    assert summary['lockstep_timeouts'] == 0, summary
    # the walk recovered by repositioning the feet, and came back
    assert not summary['diverged'], summary
    assert summary['plant_fallen'] is False, summary
    assert summary['fallbacks'] == 0, summary
    assert summary['implausible_plans'] == 0, summary
    assert summary['largest_foot_displacement_m'] > 5e-3, summary
    assert summary['largest_displacement_step_time'] > summary['push_time'], summary
    assert summary['feet_back_on_reference_time'] is not None, summary
    assert (summary['feet_back_on_reference_time']
            > summary['largest_displacement_step_time']), summary
    assert (out / 'bag' / 'metadata.yaml').is_file()
    for name in ('top_view.png', 'zmp_com_time.png', 'joint_angles.png', 'solve_time.png'):
        assert (out / name).stat().st_size > 10_000, name
    assert summary['deadline_misses']['generator']['ticks'] > 0


def _plans(data):
    """(stamp, positions (K, 2), velocities (K, 2), times from the stamp (K,)) per plan."""
    from walking_mpc.tools import plot
    for _, msg in plot.topic_messages(data, 'com_trajectory'):
        pos = np.array([(p.transforms[0].translation.x, p.transforms[0].translation.y)
                        for p in msg.points])
        vel = np.array([(p.velocities[0].linear.x, p.velocities[0].linear.y)
                        for p in msg.points])
        times = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec
                          for p in msg.points])
        yield plot.header_seconds(msg.header), pos, vel, times


def test_demo_6n_push_the_plant_stops_and_no_implausible_plan_is_published(tmp_path):
    """
    Issue 19: a 6 N push over a single support makes the LIPM fall.

    The plant stops: from the fall on the CoM it publishes is the one it fell in, within 1 m
    of the start (it ran to 9289 m before). The generator publishes no implausible plan: every
    com_trajectory, read from the bag and checked here, is finite and within its first 0.3 s
    at most 2 m/s and 0.5 m from the feet on the ground (the two stance entries of
    footsteps/actual of the same stamp); it reports ERROR with the reason, and from then on
    holds the stand-still plan (every plan starts at rest, within 1e4 m and 100 m/s).
    """
    from walking_mpc.tools import plot
    from walking_mpc.tools.recorder import read_bag

    out = tmp_path / 'demo'
    summary = demo_summary(out, 6.0, 6.0, timeout=240)
    data = read_bag(out / 'bag')
    fall = plot.fall_time(data)
    assert summary['plant_fallen'] is True and fall is not None, summary
    t, com = plot.extract_points(plot.topic_messages(data, 'com_state'), True)
    after = com[t >= fall]
    assert len(after) > 50                           # the plant kept publishing
    assert np.all(after == after[0])                 # unchanged (no reset in the demo)
    assert np.abs(com).max() < 1.0
    # the plans: independent of plausibility.check_plan, from the messages
    feet = {}
    for _, msg in plot.topic_messages(data, 'footsteps/actual'):
        feet[plot.header_seconds(msg.header)] = np.array(
            [(p.transforms[0].translation.x, p.transforms[0].translation.y)
             for p in msg.points[:2]])
    errors = [(plot.header_seconds(msg.header), st)
              for _, msg in plot.topic_messages(data, 'diagnostics')
              for st in msg.status if 'pattern' in st.name and 'implausible plan' in st.message]
    assert errors
    held = errors[0][0]
    n = 0
    for stamp, pos, vel, times in _plans(data):
        n += 1
        assert np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))
        if stamp >= held:
            assert np.all(vel[0] == 0.0), stamp
            assert np.abs(pos).max() <= 1e4 and np.abs(vel).max() <= 100.0, stamp
        head = times <= 0.3 + 1e-9
        assert np.hypot(*vel[head].T).max() <= 2.0, stamp
        ground = feet[stamp]
        dist = np.min(np.hypot(*(pos[head, None, :] - ground[None]).transpose(2, 0, 1)), axis=1)
        assert dist.max() <= 0.5, stamp
    assert n > 50
    assert summary['implausible_plans'] > 0, summary
    assert 'implausible plan' in summary['implausible_plan']
    assert 'exceeds' in summary['implausible_plan'] or 'max_' in summary['implausible_plan']
    assert all(ord(st.level) == 2 if isinstance(st.level, bytes) else st.level == 2
               for _, st in errors)


@pytest.mark.parametrize('fall, steps, back', [(None, 10, 1.8), (3.0, 4, 1.8), (1.5, 2, None)])
def test_demo_summary_counts_steps_until_the_plant_falls(fall, steps, back):
    """Steps landed (and feet back on their references) after the plant fell do not count."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from nav_msgs.msg import Odometry
    from test_plot import _footsteps, _stamp
    from walking_mpc.tools.demo import summarise
    ticks = [0.1 * k for k in range(61)]
    data = {'footsteps/ref': [], 'footsteps/actual': [], 'com': [], '/diagnostics': []}
    for t in ticks:         # step i enters the stance at t = 0.6 (i - 1); step 3 moved by 2 cm
        data['footsteps/ref'].append((t, _footsteps(t, 0.0)))
        data['footsteps/actual'].append((t, _footsteps(t, 0.02)))
        com = Odometry()
        com.header.stamp = _stamp(t)
        data['com'].append((t, com))
        fallen = fall is not None and t >= fall - 1e-9
        diag = DiagnosticArray(status=[DiagnosticStatus(
            name='lipm_simulator: plant', level=DiagnosticStatus.ERROR if fallen else
            DiagnosticStatus.OK)])
        diag.header.stamp = _stamp(t)
        data['/diagnostics'].append((t, diag))
    s = summarise(data, {}, None)
    assert s['plant_fall_time'] == (None if fall is None else pytest.approx(fall))
    assert s['steps_taken'] == steps
    assert s['largest_foot_displacement_m'] == pytest.approx(0.02)
    assert s['feet_back_on_reference_time'] == (None if back is None else pytest.approx(back))


def test_cmd_vel_schedule_sends_each_goal_from_its_time_and_repeats_it_at_10_hz():
    from walking_mpc.tools.demo import CMD_VEL_PERIOD, CmdVelSchedule
    events = [(0.5, 0.08, 0.0), (1.05, 0.05, 0.3)]
    schedule = CmdVelSchedule(events, log=lambda *a: None)
    sent = []
    for k in range(151):                   # 10 ms samples of 0 .. 1.5 s
        now = 0.01 * k
        goal = schedule.due(now)
        if goal is not None:
            sent.append((round(now, 2), goal.linear.x, goal.angular.z))
    # written out: before 0.5 s nothing (no goal yet: the zero Twist at 0 s only), then the
    # first goal every CMD_VEL_PERIOD, the second at once at 1.05 s and then every period
    assert CMD_VEL_PERIOD == pytest.approx(0.1)
    times = [t for t, _, _ in sent]
    assert times[0] == 0.0 and sent[0][1:] == (0.0, 0.0)
    first = [t for t, vx, _ in sent if vx == pytest.approx(0.08)]
    second = [t for t, vx, wz in sent if vx == pytest.approx(0.05) and wz == pytest.approx(0.3)]
    assert first[0] == 0.5 and second[0] == 1.05
    assert np.allclose(np.diff(first), 0.1, atol=0.011)
    assert np.allclose(np.diff(second), 0.1, atol=0.011)
    assert first[-1] < 1.05 <= second[0] and len(sent) == len(first) + len(second) + \
        sum(1 for t in times if t < 0.5)
