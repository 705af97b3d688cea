# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Tests of footstep plans, their validation, plan files, the timeline phases and replanning.

Expected values are written by hand from the timeline rules (touch-down ticks, double support
then single support), not computed with the code under test.
"""
import dataclasses
import json
import math
import os

import numpy as np
import pytest

from walking_mpc.exceptions import PlanError
from walking_mpc.footsteps import (Footstep, FootstepPlan, INITIAL_TOUCHDOWN_LEAD, load_plan,
                                   Phase, plan_from_dict, safety_zone_box, straight_plan,
                                   Support, Timeline, validate_plan)
from walking_mpc.params import GaitParams

T = 0.1
S, D = Support.SINGLE, Support.DOUBLE
GAIT = GaitParams()
CONFIG_PLANS = os.path.join(os.path.dirname(__file__), '..', 'config', 'plans')


def feet(x=0.0, yaw=0.0):
    """Left and right feet side by side at x (nominal width 0.1 m)."""
    return [Footstep('left', x, 0.05, yaw), Footstep('right', x, -0.05, yaw, ds_duration=0.4)]


def walk_plan():
    """L0, R1 (initial DS 0.4 s), L2, R3, L4 side by side: touch-downs 0, 8, 14, 20 ticks."""
    return FootstepPlan((Footstep('left', 0.0, 0.05), Footstep('right', 0.0, -0.05, 0.0, 0.4),
                         Footstep('left', 0.05, 0.05), Footstep('right', 0.10, -0.05),
                         Footstep('left', 0.10, 0.05)), 0.0)


def right_of(x, y, yaw, new_yaw):
    """Right foot 0.1 m to the right of a left foot at (x, y, yaw): (x, y) + 0.1 (sin, -cos)."""
    return Footstep('right', x + 0.1 * math.sin(yaw), y - 0.1 * math.cos(yaw), new_yaw)


def snapshot(tl):
    """Every field of every timeline step, as plain Python values."""
    return [(s.side, s.ref.tolist(), s.actual.tolist(), s.touchdown, s.ds_ticks, s.ss_ticks,
             s.landed, s.ds_start) for s in tl.steps]


def standing_timeline():
    """Timeline of the two feet only, standing from tick 4 on (initial DS 0..3)."""
    return Timeline.from_plan(FootstepPlan(tuple(feet()), 0.0), T, GAIT)


def walking_timeline():
    tl = Timeline.from_plan(walk_plan(), T, GAIT)
    return tl


# ---------------------------------------------------------------------------- validation
def bad_plans():
    """(name, plan, step index, rule) for each rule of validate_plan."""
    f = feet()
    nxt = Footstep('left', 0.05, 0.05)
    return [
        ('frame', FootstepPlan(tuple(f), 0.0, 'odom'), None, 'frame'),
        ('start not finite', FootstepPlan(tuple(f + [nxt]), float('nan')), None, 'finite'),
        ('start not multiple', FootstepPlan(tuple(f + [nxt]), 0.05), None, 'time'),
        ('too short', FootstepPlan((f[0],), 0.0), None, 'length'),
        ('not a footstep', FootstepPlan((f[0], f[1], (0.05, 0.05))), 2, 'type'),
        ('x nan', FootstepPlan(tuple(f + [Footstep('left', float('nan'), 0.05)])), 2, 'finite'),
        ('yaw inf', FootstepPlan(tuple(f + [Footstep('left', 0.0, 0.05, float('inf'))])), 2,
         'finite'),
        ('side', FootstepPlan(tuple(f + [Footstep('middle', 0.05, 0.05)])), 2, 'side'),
        ('alternate', FootstepPlan(tuple(f + [Footstep('right', 0.05, -0.05)])), 2,
         'alternate'),
        ('negative ds', FootstepPlan(tuple(f + [Footstep('left', 0.05, 0.05, 0.0, -0.2),
                                                Footstep('right', 0.05, -0.05)])), 2, 'time'),
        ('ds not multiple', FootstepPlan(tuple(f + [Footstep('left', 0.05, 0.05, 0.0, 0.15),
                                                    Footstep('right', 0.05, -0.05)])), 2,
         'time'),
        ('ss not multiple', FootstepPlan(tuple(f + [Footstep('left', 0.05, 0.05, 0.0, 0.2,
                                                             0.45),
                                                    Footstep('right', 0.05, -0.05)])), 2,
         'time'),
        ('last ds not multiple', FootstepPlan(tuple(f + [Footstep('left', 0.05, 0.05, 0.0,
                                                                  0.25)])), 2, 'time'),
        ('zero duration', FootstepPlan(tuple(f + [Footstep('left', 0.05, 0.05, 0.0, 0.0, 0.0),
                                                  Footstep('right', 0.05, -0.05)])), 2, 'time'),
        ('initial ds negative', FootstepPlan((f[0], Footstep('right', 0.0, -0.05, 0.0, -0.1),
                                              nxt)), 1, 'time'),
        ('too far forward', FootstepPlan(tuple(f + [Footstep('left', 0.09, 0.05)])), 2,
         'reach'),
        ('too far back', FootstepPlan(tuple(f + [Footstep('left', -0.07, 0.05)])), 2, 'reach'),
        ('too wide', FootstepPlan(tuple(f + [Footstep('left', 0.0, 0.10)])), 2, 'reach'),
        ('crossing', FootstepPlan(tuple(f + [Footstep('left', 0.0, 0.02)])), 2, 'reach'),
        ('second pair too narrow', FootstepPlan((Footstep('left', 0.0, 0.05),
                                                 Footstep('right', 0.0, 0.0))), 1, 'reach'),
        ('yaw', FootstepPlan(tuple(f + [Footstep('left', 0.0, 0.05, math.radians(31.0))])), 2,
         'yaw'),
        ('yaw wraps', FootstepPlan((Footstep('left', 0.0, 0.0, 3.0),
                                    right_of(0.0, 0.0, 3.0, -2.5))), 1, 'yaw'),
    ]


@pytest.mark.parametrize('name, plan, index, rule', bad_plans(), ids=[b[0] for b in bad_plans()])
def test_validate_plan_refuses(name, plan, index, rule):
    with pytest.raises(PlanError) as err:
        validate_plan(plan, GAIT, T)
    assert err.value.rule == rule
    assert err.value.step == index
    if index is not None:
        assert f'step {index}' in str(err.value)


@pytest.mark.parametrize('name, plan, index, rule', bad_plans(), ids=[b[0] for b in bad_plans()])
def test_apply_plan_refuses_and_keeps_timeline(name, plan, index, rule):
    tl = standing_timeline()
    before = snapshot(tl)
    with pytest.raises(PlanError) as err:
        tl.apply_plan(plan, 10, 1)
    assert err.value.rule == rule
    assert err.value.step == index
    assert snapshot(tl) == before


def test_yaw_wrap_is_not_a_big_turn():
    # 179 deg -> -179 deg is a 2 deg turn
    a = math.radians(179.0)
    left = Footstep('left', 0.0, 0.0, a)
    validate_plan(FootstepPlan((left, right_of(0.0, 0.0, a, math.radians(-179.0)))), GAIT, T)


def test_valid_plans_pass():
    validate_plan(walk_plan(), GAIT, T)
    validate_plan(straight_plan(6, 0.05, GAIT, yaw_rate=0.2), GAIT, T)
    validate_plan(straight_plan(6, 0.0, GAIT, first_side='right'), GAIT, T)


def test_safety_zone_box_by_hand():
    # defaults: width 0.1, d_f = (front 0.08, outer 0.04, back 0.06, inner 0.02), O_L x = 0
    lo, hi = safety_zone_box(GAIT, 'left')      # next foot is a right foot at y ~ -0.1
    np.testing.assert_allclose(lo, [-0.06, -0.14])
    np.testing.assert_allclose(hi, [0.08, -0.08])
    lo, hi = safety_zone_box(GAIT, 'right')
    np.testing.assert_allclose(lo, [-0.06, 0.08])
    np.testing.assert_allclose(hi, [0.08, 0.14])


def test_reach_uses_the_previous_foot_frame():
    # previous foot turned by 90 deg: "forward" is +y, the next right foot is at +x
    left = Footstep('left', 0.0, 0.0, math.pi / 2)
    ok = Footstep('right', 0.1, 0.07, math.pi / 2)      # 0.07 forward, 0.1 to the right
    validate_plan(FootstepPlan((left, ok)), GAIT, T)
    bad = Footstep('right', 0.1, 0.09, math.pi / 2)     # 0.09 forward > 0.08
    with pytest.raises(PlanError) as err:
        validate_plan(FootstepPlan((left, bad)), GAIT, T)
    assert (err.value.step, err.value.rule) == (1, 'reach')


# ---------------------------------------------------------------------------- plan files
def test_plan_files_yaml_and_json(tmp_path):
    data = {'start_time': 0.2, 'frame_id': 'world', 'steps': [
        {'side': 'left', 'x': 0.0, 'y': 0.05},
        {'side': 'right', 'x': 0.0, 'y': -0.05},
        {'side': 'left', 'x': 0.04, 'y': 0.05, 'yaw': 0.1, 'ss_duration': 0.5},
        {'side': 'right', 'x': 0.06, 'y': -0.05, 'ds_duration': 0.3}]}
    ypath = tmp_path / 'plan.yaml'
    ypath.write_text('start_time: 0.2\nframe_id: world\nsteps:\n'
                     '  - {side: left, x: 0.0, y: 0.05}\n'
                     '  - {side: right, x: 0.0, y: -0.05}\n'
                     '  - {side: left, x: 0.04, y: 0.05, yaw: 0.1, ss_duration: 0.5}\n'
                     '  - {side: right, x: 0.06, y: -0.05, ds_duration: 0.3}\n')
    jpath = tmp_path / 'plan.json'
    jpath.write_text(json.dumps(data))
    for path in (ypath, jpath):
        plan = load_plan(str(path), GAIT)
        validate_plan(plan, GAIT, T)
        assert plan.start_time == 0.2
        assert [s.side for s in plan.steps] == ['left', 'right', 'left', 'right']
        assert plan.steps[2].yaw == 0.1 and plan.steps[2].ss_duration == 0.5
        assert plan.steps[2].ds_duration == 0.2        # gait default
        assert plan.steps[1].ds_duration == 0.4        # initial double support default
        assert plan.steps[3].ds_duration == 0.3
        np.testing.assert_allclose(plan.touchdown_times()[1:], [0.2, 1.0, 1.7])


@pytest.mark.parametrize('text, suffix', [('steps: 3\n', '.yaml'), ('[1, 2]', '.json'),
                                          ('{"steps": [{"side": "left"}]}', '.json'),
                                          ('steps: [{x: 0, y: 0, side: left}, 5]\n', '.yaml'),
                                          ('{not json', '.json'), ('a: [b\n', '.yaml')])
def test_malformed_plan_files(tmp_path, text, suffix):
    path = tmp_path / f'bad{suffix}'
    path.write_text(text)
    with pytest.raises(PlanError) as err:
        load_plan(str(path), GAIT)
    assert err.value.rule == 'structure'


@pytest.mark.parametrize('name', ['forward.yaml', 'turn.json', 'side.yaml'])
def test_example_plans_are_valid(name):
    plan = load_plan(os.path.join(CONFIG_PLANS, name), GAIT)
    validate_plan(plan, GAIT, T)
    assert len(plan.steps) >= 4
    tl = standing_timeline()
    tl.apply_plan(plan, 10, 1)
    assert len(tl.steps) == len(plan.steps)


def test_plan_from_dict_structure_errors():
    with pytest.raises(PlanError) as err:
        plan_from_dict({'steps': [{'side': 'left', 'x': 0.0}]}, GAIT)
    assert (err.value.step, err.value.rule) == (0, 'structure')
    with pytest.raises(PlanError) as err:
        plan_from_dict({'steps': [], 'start_time': 'soon'}, GAIT)
    assert err.value.rule == 'structure'


# ---------------------------------------------------------------------------- phases
# Default timing (ds 0.2, ss 0.4, initial ds 0.4), start 0: touch-downs R1 0, L2 8, R3 14, L4 20.
DEFAULT_TABLE = (
    [(-2, (D, 0, 1, 0, 0)), (-1, (D, 0, 1, 0, 0))]
    + [(k, (D, 0, 1, k, 4)) for k in range(0, 4)]
    + [(k, (S, 1, 1, 0, 0)) for k in range(4, 8)]
    + [(8, (D, 1, 2, 0, 2)), (9, (D, 1, 2, 1, 2))]
    + [(k, (S, 2, 2, 0, 0)) for k in range(10, 14)]
    + [(14, (D, 2, 3, 0, 2)), (15, (D, 2, 3, 1, 2))]
    + [(k, (S, 3, 3, 0, 0)) for k in range(16, 20)]
    + [(20, (D, 3, 4, 0, 2)), (21, (D, 3, 4, 1, 2))]
    + [(k, (D, 3, 4, 0, 0)) for k in (22, 23, 50, 1000)])


def test_phase_at_default_timing():
    tl = walking_timeline()
    assert [s.touchdown for s in tl.steps[1:]] == [0, 8, 14, 20]
    for tick, expected in DEFAULT_TABLE:
        assert tl.phase_at(tick) == expected, tick
    assert tl.end_tick() == 22
    assert not tl.standing(21) and tl.standing(22)
    assert tl.standing(-1)


def timed_plan(ss, ds, ids, start):
    f = [Footstep('left', 0.0, 0.05, 0.0, ds, ss), Footstep('right', 0.0, -0.05, 0.0, ids, ss)]
    return FootstepPlan(tuple(f + [Footstep('left', 0.04, 0.05, 0.0, ds, ss),
                                   Footstep('right', 0.04, -0.05, 0.0, ds, ss)]), start)


def test_phase_at_ss03_ds01_delayed_start():
    # ss 3 ticks, ds 1 tick, initial ds 2 ticks, start 0.5 s: R1 5, L2 5+2+3 = 10, R3 14
    tl = Timeline.from_plan(timed_plan(0.3, 0.1, 0.2, 0.5), T, GAIT)
    table = {0: (D, 0, 1, 0, 0), 4: (D, 0, 1, 0, 0),
             5: (D, 0, 1, 0, 2), 6: (D, 0, 1, 1, 2),
             7: (S, 1, 1, 0, 0), 8: (S, 1, 1, 0, 0), 9: (S, 1, 1, 0, 0),
             10: (D, 1, 2, 0, 1),
             11: (S, 2, 2, 0, 0), 12: (S, 2, 2, 0, 0), 13: (S, 2, 2, 0, 0),
             14: (D, 2, 3, 0, 1), 15: (D, 2, 3, 0, 0), 30: (D, 2, 3, 0, 0)}
    validate_plan(timed_plan(0.3, 0.1, 0.2, 0.5), GAIT, T)
    for tick, expected in table.items():
        assert tl.phase_at(tick) == expected, tick


def test_phase_at_ss05_ds03():
    # ss 5, ds 3, initial ds 3: R1 0 (DS 0-2, SS 3-7), L2 8 (DS 8-10, SS 11-15), R3 16
    tl = Timeline.from_plan(timed_plan(0.5, 0.3, 0.3, 0.0), T, GAIT)
    expected = ([(D, 0, 1, j, 3) for j in range(3)] + [(S, 1, 1, 0, 0)] * 5
                + [(D, 1, 2, j, 3) for j in range(3)] + [(S, 2, 2, 0, 0)] * 5
                + [(D, 2, 3, j, 3) for j in range(3)] + [(D, 2, 3, 0, 0)] * 3)
    assert [tl.phase_at(k) for k in range(len(expected))] == expected


def test_land_steps_and_swing_target():
    tl = walking_timeline()
    assert tl.swing_target(-1) == 2 and tl.swing_target(7) == 2
    assert tl.land(8) == [2]
    assert tl.swing_target(8) == 3
    assert tl.land(9) == []
    assert tl.land(25) == [3, 4]
    assert tl.swing_target(25) is None


# ---------------------------------------------------------------------------- replanning
def test_fresh_walk_from_standing():
    tl = standing_timeline()
    assert tl.standing(10)
    plan = FootstepPlan(tuple(feet() + [Footstep('left', 0.05, 0.05),
                                        Footstep('right', 0.05, -0.05)]), 0.0)
    tl.apply_plan(plan, 10, 1)
    # the standing DS becomes the initial DS (0.4 s = 4 ticks) from tick 10
    assert [tl.phase_at(k) for k in (9, 10, 13, 14, 17, 18, 19, 20)] == [
        (D, 0, 1, 0, 0), (D, 0, 1, 0, 4), (D, 0, 1, 3, 4),
        (S, 1, 1, 0, 0), (S, 1, 1, 0, 0), (D, 1, 2, 0, 2),
        (D, 1, 2, 1, 2), (S, 2, 2, 0, 0)]
    assert [s.touchdown for s in tl.steps] == [-1, 0, 18, 24]
    assert tl.end_tick() == 26
    # consumers reading touchdown + ds_ticks find the lift-off of the first swing at 14
    assert tl.steps[1].touchdown + tl.steps[1].ds_ticks == 14
    assert tl.steps[1].touchdown + tl.steps[1].ds_ticks + tl.steps[1].ss_ticks == 18


def test_fresh_walk_with_start_offset():
    tl = standing_timeline()
    plan = FootstepPlan(tuple(feet() + [Footstep('left', 0.05, 0.05)]), 0.3)
    tl.apply_plan(plan, 10, 1)
    assert tl.phase_at(12) == (D, 0, 1, 0, 0)
    assert tl.phase_at(13) == (D, 0, 1, 0, 4)
    assert tl.steps[2].touchdown == 21


def test_fresh_walk_cannot_start_in_the_past():
    tl = standing_timeline()
    before = snapshot(tl)
    with pytest.raises(PlanError) as err:
        tl.apply_plan(FootstepPlan(tuple(feet() + [Footstep('left', 0.05, 0.05)]), -0.1), 10, 1)
    assert (err.value.step, err.value.rule) == (None, 'time')
    assert snapshot(tl) == before


def test_fresh_walk_must_match_feet_within_1mm():
    tl = standing_timeline()
    before = snapshot(tl)
    ok = FootstepPlan((Footstep('left', 0.0009, 0.05), Footstep('right', 0.0, -0.0509, 0.0, 0.4),
                       Footstep('left', 0.05, 0.05)), 0.0)
    tl.apply_plan(ok, 10, 1)
    assert len(tl.steps) == 3
    tl = standing_timeline()
    for bad in ((Footstep('left', 0.0011, 0.05), Footstep('right', 0.0, -0.05)),
                (Footstep('right', 0.0, -0.05), Footstep('left', 0.0, 0.05)),   # wrong order
                (Footstep('left', 0.0, 0.05, 0.05), Footstep('right', 0.0, -0.05))):
        plan = FootstepPlan(bad + (Footstep('left' if bad[1].side == 'right' else 'right',
                                            0.03, 0.05 if bad[1].side == 'right' else -0.05),))
        with pytest.raises(PlanError) as err:
            tl.apply_plan(plan, 10, 1)
        assert (err.value.step, err.value.rule) == (0, 'connect')
        assert snapshot(tl) == before


def test_replan_mid_walk_keeps_landed_steps():
    tl = walking_timeline()
    tl.land(11)
    landed = snapshot(tl)[:3]
    # tick 11: single support on L2, swing to R3 (touch-down 14), not locked with lock 1
    plan = FootstepPlan((Footstep('right', 0.0, -0.05), Footstep('left', 0.05, 0.05),
                         Footstep('right', 0.12, -0.06), Footstep('left', 0.12, 0.04)), 0.0)
    tl.apply_plan(plan, 11, 1)
    assert snapshot(tl)[:3] == landed
    assert len(tl.steps) == 5
    np.testing.assert_allclose(tl.steps[3].ref, [0.12, -0.06, 0.0])
    np.testing.assert_allclose(tl.steps[4].actual, [0.12, 0.04])
    assert [s.touchdown for s in tl.steps[3:]] == [14, 20]
    assert not tl.steps[3].landed


def test_replan_refuses_to_change_a_locked_step():
    tl = walking_timeline()
    tl.land(13)
    before = snapshot(tl)
    # R3 touches down at 14 = 13 + lock 1: locked; a plan from (R1, L2) would replace it
    plan = FootstepPlan((Footstep('right', 0.0, -0.05), Footstep('left', 0.05, 0.05),
                         Footstep('right', 0.12, -0.05)), 0.0)
    with pytest.raises(PlanError) as err:
        tl.apply_plan(plan, 13, 1)
    assert (err.value.step, err.value.rule) == (2, 'locked')
    assert snapshot(tl) == before
    # the same plan is accepted one tick earlier with lock 1 (14 > 12 + 1)
    tl.apply_plan(plan, 12, 1)
    assert len(tl.steps) == 4
    # and a plan starting from (L2, R3) connects to the locked step
    tl = walking_timeline()
    plan = FootstepPlan((Footstep('left', 0.05, 0.05), Footstep('right', 0.10, -0.05),
                         Footstep('left', 0.16, 0.05)), 0.0)
    tl.apply_plan(plan, 13, 1)
    assert [s.touchdown for s in tl.steps] == [-1, 0, 8, 14, 20]
    np.testing.assert_allclose(tl.steps[4].actual, [0.16, 0.05])


def test_replan_checks_first_step_against_actual_foot():
    tl = walking_timeline()
    tl.set_adapted(2, [0.05, 0.0509])    # adapted by 0.9 mm to the left before it landed
    tl.land(11)
    np.testing.assert_array_equal(tl.steps[2].actual, [0.05, 0.0509])
    before = snapshot(tl)
    # R3 is 0.08 m ahead of L2's reference (the zone's front edge) and wider by the zone
    # limit from the reference, so it is 0.9 mm outside the zone of the actual L2
    plan = FootstepPlan((Footstep('right', 0.0, -0.05), Footstep('left', 0.05, 0.05),
                         Footstep('right', 0.13, -0.09)), 0.0)
    validate_plan(plan, GAIT, T)
    with pytest.raises(PlanError) as err:
        tl.apply_plan(plan, 11, 1)
    assert (err.value.step, err.value.rule) == (2, 'reach')
    assert 'timeline step 2' in str(err.value)
    assert snapshot(tl) == before


def test_replan_not_connected_mid_walk():
    tl = walking_timeline()
    before = snapshot(tl)
    with pytest.raises(PlanError) as err:
        tl.apply_plan(straight_plan(3, 0.05, GAIT, x0=1.0), 11, 1)
    assert err.value.rule == 'connect'
    assert snapshot(tl) == before


def test_copy_is_independent_and_steps_are_read_only():
    tl = walking_timeline()
    cp = tl.copy()
    cp.set_adapted(2, [9.0, 0.05])
    cp.replace_future(2, [Footstep('right', 0.1, -0.05, 0.0, 0.3, 0.5)])
    cp.land(8)
    assert tl.steps[2].actual[0] == 0.05 and tl.steps[3].touchdown == 14
    assert not tl.steps[2].landed and len(tl.steps) == 5
    assert cp.steps[2].actual[0] == 9.0 and cp.steps[2].landed and len(cp.steps) == 4
    # the steps can only change through the timeline's methods
    with pytest.raises(ValueError):
        cp.steps[2].actual[0] = 1.0
    with pytest.raises(ValueError):
        cp.steps[3].ref[2] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        cp.steps[3].touchdown = 99
    with pytest.raises((AttributeError, TypeError)):
        cp.steps.append(cp.steps[0])
    with pytest.raises(TypeError):
        cp.steps[3] = cp.steps[2]
    with pytest.raises(AttributeError):
        cp.steps = ()
    assert cp.steps[3].touchdown == 14 and cp.steps[2].actual[0] == 9.0


# ---------------------------------------------------------------------------- the timeline's rules
def restarted_timeline():
    """Standing feet, then a fresh walk of three steps from tick 10 (ds 4, ss 4, then 2 + 4)."""
    tl = standing_timeline()
    tl.apply_plan(FootstepPlan(tuple(feet() + [Footstep('left', 0.05, 0.05, 0.1),
                                               Footstep('right', 0.08, -0.05, 0.2),
                                               Footstep('left', 0.08, 0.05, 0.2)]), 0.0), 10, 1)
    return tl


@pytest.mark.parametrize('make', [walking_timeline, restarted_timeline, standing_timeline])
def test_phases_are_typed_and_phase_at_is_one_of_phases(make):
    tl = make()
    ticks = range(-5, 40)
    many = tl.phases(ticks[0], len(ticks))
    for tick, ph in zip(ticks, many):
        assert tl.phase_at(tick) == ph, tick
        assert isinstance(ph, Phase) and isinstance(ph.support, Support)
        assert ph.standing == (ph.support is D and ph.n == 0) == tl.standing(tick)
        if ph.support is S:
            assert ph.a == ph.b and ph.j == ph.n == 0
        else:
            assert ph.b == ph.a + 1 and (0 <= ph.j < ph.n or ph.j == ph.n == 0)
    for t0 in (-3, 0, 7, 13, 21):            # any window start gives the same phases
        assert tl.phases(t0, 10) == many[t0 - ticks[0]:t0 - ticks[0] + 10]


def expected_heading(tl, tick):
    """Heading by the rule, written out: mean yaw of a pair, linear between touch-downs."""
    st = tl.steps
    pair = [None] + [st[i - 1].yaw + math.remainder(st[i].yaw - st[i - 1].yaw, 2 * math.pi) / 2
                     for i in range(1, len(st))]
    down = [i for i in range(1, len(st)) if st[i].touchdown <= tick]
    if not down:
        return pair[1]
    i = down[-1]
    if i == len(st) - 1:
        return pair[i]
    begin = st[i].ds_start if st[i].ds_start is not None else st[i].touchdown
    end = st[i + 1].touchdown
    if tick <= begin:
        return pair[i]
    return pair[i] + (tick - begin) / (end - begin) * (pair[i + 1] - pair[i])


@pytest.mark.parametrize('make', [walking_timeline, restarted_timeline])
def test_headings_by_hand(make):
    tl = make()
    got = tl.headings(-3, 40)
    np.testing.assert_allclose(got, [expected_heading(tl, k) for k in range(-3, 37)],
                               atol=1e-12)
    assert tl.headings(12, 1)[0] == pytest.approx(expected_heading(tl, 12))


def test_land_lands_every_step_of_a_gap_of_ticks():
    tl = walking_timeline()
    assert tl.land(20) == [2, 3, 4]             # skipped ticks: every step touched down since
    assert [s.landed for s in tl.steps] == [True] * 5
    assert tl.land(30) == []


def test_version_changes_with_every_mutation_and_only_then():
    tl = walking_timeline()
    seen = {tl.version}

    def changed(before):
        assert tl.version not in seen and tl.version > before
        seen.add(tl.version)

    v = tl.version
    tl.land(8)
    changed(v)
    v = tl.version
    assert tl.land(9) == [] and tl.version == v                     # nothing landed
    tl.set_adapted(3, [0.11, -0.05])
    changed(v)
    v = tl.version
    tl.set_adapted(3, [0.11, -0.05])                                # same position
    assert tl.version == v
    tl.replace_future(3, [Footstep('left', 0.12, 0.05, 0.0, 0.2, 0.4)])
    changed(v)
    v = tl.version
    tl.land(30)
    changed(v)
    v = tl.version
    tl.restart_double_support(40, 4, 4)
    changed(v)
    v = tl.version
    tl.apply_plan(FootstepPlan((tl.steps[3].footstep(), tl.steps[4].footstep(),
                                Footstep('right', 0.16, -0.05)), 0.0), 41, 1)
    changed(v)
    cp = tl.copy()
    assert cp.version == tl.version                  # same content, same version
    cp.land(60)
    assert cp.version != tl.version and cp.version not in seen
    # a new timeline never reuses a version (the velocity planner's cache key)
    assert walking_timeline().version not in seen | {cp.version}


def test_mutations_that_break_a_rule_are_refused_and_change_nothing():
    tl = walking_timeline()
    tl.land(8)
    before, v = snapshot(tl), tl.version
    refused = [
        (lambda: tl.set_adapted(2, [0.06, 0.05]), 'landed'),     # landed: frozen
        (lambda: tl.set_adapted(3, [np.nan, 0.0]), 'finite'),
        (lambda: tl.set_adapted(3, [0.1, 0.0, 0.0]), 'finite'),
        (lambda: tl.replace_future(1, [Footstep('left', 0.05, 0.05)]), 'landed'),
        (lambda: tl.replace_future(2, [Footstep('left', 0.12, 0.05)]), 'timeline'),  # side
        (lambda: tl.replace_future(9, []), 'timeline'),
        (lambda: tl.restart_double_support(3, 4, 4), 'time'),    # before the last touch-down
    ]
    for call, rule in refused:
        with pytest.raises(PlanError) as err:
            call()
        assert err.value.rule == rule
        assert snapshot(tl) == before and tl.version == v
    with pytest.raises(PlanError) as err:       # steps given directly are checked too
        Timeline(T, list(tl.steps[:2]) + [tl.steps[3]], GAIT)
    assert err.value.rule == 'timeline'


def test_initial_foot_has_no_touchdown_time():
    tl = walking_timeline()
    assert [s.initial for s in tl.steps] == [True] + [False] * 4
    # its touch-down is the placeholder one sample before the initial double support
    assert INITIAL_TOUCHDOWN_LEAD == 1
    assert tl.steps[0].touchdown == tl.steps[1].touchdown - 1 == -1
    tl = Timeline.from_plan(FootstepPlan(tuple(feet()), 0.5), T, GAIT)
    assert tl.steps[0].touchdown == 4 and tl.steps[1].touchdown == 5
    tl.restart_double_support(2, 4, 4)          # started before the plan's start time
    assert tl.steps[0].touchdown == 1 and tl.steps[0].initial


def test_reports_give_no_touchdown_time_for_the_initial_foot():
    from walking_mpc.mpc import WalkingMpc
    from walking_mpc.params import WalkingConfig
    from walking_mpc.simulation import simulate
    mpc = WalkingMpc(WalkingConfig(), walk_plan())
    reports = mpc.report_steps()
    assert [r.initial for r in reports] == [True] + [False] * 4
    assert [r.touchdown_time for r in reports[1:]] == pytest.approx([0.0, 0.8, 1.4, 2.0])
    log = simulate(WalkingConfig(), walk_plan(), duration=1.0)
    times = [f['touchdown_time'] for f in log.footsteps]
    assert times[0] is None
    assert times[1:] == pytest.approx([0.0, 0.8, 1.4, 2.0])


def check_invariants(tl, landed_before):
    """The timeline's rules, written out independently of the class."""
    st = tl.steps
    assert isinstance(st, tuple) and len(st) >= 2
    flags = [s.landed for s in st]
    assert flags[:2] == [True, True] and flags == sorted(flags, reverse=True)   # a prefix
    assert st[0].initial and not any(s.initial for s in st[1:])
    assert st[0].touchdown == st[1].touchdown - 1
    for i in range(1, len(st)):
        assert st[i].side != st[i - 1].side
        assert st[i].touchdown > st[i - 1].touchdown
        if i >= 2:
            assert st[i].touchdown == (st[i - 1].touchdown + st[i - 1].ds_ticks
                                       + st[i - 1].ss_ticks)
    for s in st:
        assert s.ds_ticks >= 0 and s.ss_ticks >= 0
        if s.ds_start is not None:
            assert s.touchdown <= s.ds_start <= s.touchdown + s.ds_ticks
        assert s.ref.shape == (3,) and s.actual.shape == (2,)
        assert np.all(np.isfinite(s.ref)) and np.all(np.isfinite(s.actual))
    # a landed step keeps its pose for ever
    for i, pose in landed_before.items():
        assert (st[i].side, st[i].ref.tolist(), st[i].actual.tolist()) == pose


OPS = ('tick', 'land', 'adapt', 'velocity', 'future', 'plan', 'restart', 'bad')


@pytest.mark.parametrize('seed', range(6))
def test_random_public_mutations_keep_the_invariants(seed):
    from walking_mpc.velocity import VelocityPlanner
    rng = np.random.default_rng(seed)
    planner = VelocityPlanner(GAIT, T)
    tl = walking_timeline() if seed % 2 else standing_timeline()
    tick, landed = 0, {}
    counts = {}
    for _ in range(300):
        op = str(rng.choice(OPS))
        before, version = snapshot(tl), tl.version
        try:
            if op == 'tick':
                tick += int(rng.integers(1, 4))
            elif op == 'land':
                tl.land(tick)
            elif op == 'adapt':
                i = int(rng.integers(0, len(tl.steps)))
                tl.set_adapted(i, tl.steps[i].ref[:2] + rng.normal(0.0, 0.005, 2))
            elif op == 'velocity':
                goal = tuple(rng.uniform([-0.1, -0.05, -0.5], [0.1, 0.05, 0.5]) *
                             rng.integers(0, 2))
                planner.update(tl, tick, goal, 15)
            elif op == 'future':
                keep = int(rng.integers(1, len(tl.steps)))
                prev, new = tl.steps[keep].footstep(), []
                for _ in range(int(rng.integers(0, 4))):
                    prev = planner.next_step(prev, (0.05, 0.0, 0.2))
                    new.append(prev)
                tl.replace_future(keep, new)
            elif op == 'plan':
                k = tl.last_landed(tick)
                if rng.integers(0, 2) and k + 1 < len(tl.steps):
                    k += 1
                first = (tl.steps[k - 1].footstep(), replace_durations(tl.steps[k].footstep()))
                prev, new = first[1], []
                for _ in range(int(rng.integers(0, 4))):
                    prev = planner.next_step(prev, tuple(rng.uniform(-0.1, 0.1, 3)))
                    new.append(prev)
                tl.apply_plan(FootstepPlan(first + tuple(new), 0.1 * int(rng.integers(0, 3))),
                              tick, int(rng.integers(0, 3)))
            elif op == 'restart':
                tl.restart_double_support(tick + int(rng.integers(0, 3)), 4, 4)
            else:
                i = int(rng.integers(0, len(tl.steps)))
                tl.replace_future(i, [Footstep(tl.steps[i].side, 0.0, 0.0)])   # same side
        except PlanError:
            counts['refused ' + op] = counts.get('refused ' + op, 0) + 1
            assert snapshot(tl) == before and tl.version == version, op
        else:
            assert op != 'bad'
            counts[op] = counts.get(op, 0) + 1
            assert (tl.version == version) == (snapshot(tl) == before), op
        check_invariants(tl, landed)
        landed = {i: (s.side, s.ref.tolist(), s.actual.tolist())
                  for i, s in enumerate(tl.steps) if s.landed}
    # the run exercised every mutation, and refusals
    assert set(OPS) - {'bad'} <= set(counts) and counts['refused bad'] > 10, counts
    assert sum(s.landed for s in tl.steps) > 4


def replace_durations(step):
    """The plan's step 1 with the initial double support duration of the gait."""
    return dataclasses.replace(step, ds_duration=GAIT.initial_double_support_duration)


def test_one_multiple_of_T_rule_for_params_velocity_and_plans():
    from walking_mpc.exceptions import ConfigError
    from walking_mpc.params import ticks_of, WalkingConfig
    from walking_mpc.velocity import VelocityPlanner
    assert [ticks_of(d, 0.1) for d in (0.0, 0.4, 0.1 + 0.2, -0.2, 1.00001, 1.0 + 1e-10)] == [
        0, 4, 3, -2, None, 10]
    assert ticks_of(0.45, 0.1) is None and ticks_of(0.01, 0.02) is None
    assert ticks_of(float('nan'), 0.1) is None and ticks_of(float('inf'), 0.1) is None
    assert ticks_of(0.06, 0.02) == 3
    # the three users refuse the same duration
    with pytest.raises(ConfigError):
        WalkingConfig().replace(gait={'single_support_duration': 0.45})
    with pytest.raises(ConfigError):
        VelocityPlanner(GaitParams(single_support_duration=0.45), T)
    with pytest.raises(PlanError) as err:
        validate_plan(FootstepPlan(tuple(feet() + [Footstep('left', 0.05, 0.05, 0.0, 0.2, 0.45),
                                                   Footstep('right', 0.05, -0.05)])), GAIT, T)
    assert err.value.rule == 'time'
