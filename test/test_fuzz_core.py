# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Property tests of the core's public API under bad input (issue 8), with Hypothesis.

Every entry point is fed generated malformed input: ``WalkingMpc.step`` (non-finite, wrong
shape, non-numeric states), ``WalkingMpc.set_plan`` and ``validate_plan`` (plans whose sides do
not alternate, steps out of reach, times going backwards, NaN, wrong frame, too short, huge
offsets), ``WalkingMpc.set_velocity_goal`` (non-finite), ``WalkingConfig.replace`` /
``from_flat`` and ``update_config`` (out of range, non-finite, wrong type) and ``check_state``.
Each must raise its documented exception (a ``WalkingMpcError``) with a message and change
nothing: the next good call returns exactly (1e-12) what an untouched twin returns.

The last section holds the minimal reproducers of the bugs this fuzzing found (huge or
complex states, short zmp_bounds, unknown names, negative start times, steps=None), now fixed:
each must be refused with the documented exception.
"""
import math
import warnings

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from walking_mpc.exceptions import ConfigError, PlanError, StateError, WalkingMpcError
from walking_mpc.footsteps import Footstep, FootstepPlan, straight_plan, validate_plan
from walking_mpc.lipm import check_state
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import field_metadata, WalkingConfig

EXAMPLES = 40
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])
TOL = 1e-12
WARM_TICKS = 3
CONFIG = WalkingConfig()
GOOD_STATE = np.array([[0.002, -0.001], [0.01, 0.0], [0.0, 0.02]])
NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])
FINITE = st.floats(-1.0, 1.0, allow_nan=False)


def twins(ticks: int = WARM_TICKS, plan=None):
    """Two cores walked identically for ``ticks`` ticks: the one under test and its twin."""
    pair = []
    for _ in range(2):
        core = WalkingMpc(CONFIG, plan)
        for _ in range(ticks):
            core.step(None)
        pair.append(core)
    return pair


def snapshot(core: WalkingMpc):
    """Everything a refused call must leave as it was."""
    tl = core.timeline
    goal = core.velocity_goal
    return (core.tick, core.failures, core.fallbacks,
            [(s.side, tuple(s.ref), tuple(s.actual), s.touchdown, s.ds_ticks, s.ss_ticks,
              s.landed) for s in tl.steps],
            None if goal is None else tuple(goal),
            None if core.predicted_state() is None else core.predicted_state().tobytes())


def assert_same_next_step(core: WalkingMpc, twin: WalkingMpc, state=GOOD_STATE):
    """The next good tick of ``core`` equals the twin's to 1e-12 (open loop, then closed)."""
    for s in (None, state):
        a, b = core.step(s), twin.step(s)
        assert a.report.found and b.report.found
        np.testing.assert_allclose(a.plan.zmp, b.plan.zmp, atol=TOL, rtol=0)
        np.testing.assert_allclose(a.plan.jerk, b.plan.jerk, atol=TOL, rtol=0)


def assert_refused(exc_type, call):
    with pytest.raises(exc_type) as info:
        call()
    assert isinstance(info.value, WalkingMpcError)
    assert str(info.value)
    return info.value


# ------------------------------------------------------------------------------ states
def _with_non_finite(draw_index, value):
    arr = GOOD_STATE.copy().ravel()
    arr[draw_index % 6] = value
    return arr.reshape(3, 2)


non_finite_states = st.builds(_with_non_finite, st.integers(0, 5), NON_FINITE)
wrong_shapes = st.sampled_from([(0,), (6,), (2, 3), (3, 3), (2, 2), (3, 2, 1), (1, 3, 2),
                                (0, 2), (1000, 2)]).map(lambda s: np.zeros(s))
non_numeric = st.sampled_from(['state', [[0.0, 0.0], [0.0], [0.0, 0.0]], {'x': 1.0},
                               [[0.0, 'a'], [0.0, 0.0], [0.0, 0.0]], object()])
bad_states = st.one_of(non_finite_states, wrong_shapes, non_numeric)


@FUZZ
@given(bad=bad_states)
def test_check_state_refuses(bad):
    assert_refused(StateError, lambda: check_state(bad))


@FUZZ
@given(bad=bad_states)
def test_step_refuses_a_bad_state_and_changes_nothing(bad):
    core, twin = twins()
    before = snapshot(core)
    assert_refused(StateError, lambda: core.step(bad))
    assert snapshot(core) == before
    assert_same_next_step(core, twin)


@FUZZ
@given(state=st.lists(FINITE, min_size=6, max_size=6).map(
    lambda v: 0.05 * np.array(v).reshape(3, 2)))
def test_check_state_accepts_and_copies_finite_states(state):
    out = check_state(state)
    assert out.shape == (3, 2) and out is not state
    np.testing.assert_array_equal(out, state)


# ------------------------------------------------------------------------------ plans
BASE = straight_plan(6, 0.03, CONFIG.gait)   # starts from the standing feet of WalkingMpc()


def _mutate_plan(kind: str, i: int, value: float) -> FootstepPlan:
    """The good plan BASE with one rule broken at step ``i`` (2 <= i < len)."""
    steps = list(BASE.steps)
    s = steps[i]
    frame, start = BASE.frame_id, BASE.start_time
    if kind == 'alternate':
        steps[i] = Footstep(steps[i - 1].side, s.x, s.y, s.yaw, s.ds_duration, s.ss_duration)
    elif kind == 'reach':
        steps[i] = Footstep(s.side, s.x + math.copysign(0.2 + abs(value), value), s.y)
    elif kind == 'reach_lateral':
        steps[i] = Footstep(s.side, s.x, s.y + math.copysign(0.3 + abs(value), value))
    elif kind == 'huge':
        steps[i] = Footstep(s.side, s.x + 1e12 * (1 + abs(value)), s.y)
    elif kind == 'yaw':
        steps[i] = Footstep(s.side, s.x, s.y, 0.6 + abs(value))
    elif kind == 'time_negative':
        steps[i] = Footstep(s.side, s.x, s.y, s.yaw, -0.1 * (1 + int(abs(value) * 5)),
                            s.ss_duration)
    elif kind == 'time_not_multiple':
        steps[i] = Footstep(s.side, s.x, s.y, s.yaw, s.ds_duration + 0.01 + 0.03 * abs(value),
                            s.ss_duration)
    elif kind == 'time_zero_step':
        steps[i] = Footstep(s.side, s.x, s.y, s.yaw, 0.0, 0.0)
        steps = steps if i < len(steps) - 1 else steps + [BASE.steps[-1]]
    elif kind == 'nan':
        field = ('x', 'y', 'yaw', 'ds_duration', 'ss_duration')[i % 5]
        values = dict(side=s.side, x=s.x, y=s.y, yaw=s.yaw, ds_duration=s.ds_duration,
                      ss_duration=s.ss_duration)
        values[field] = (math.nan, math.inf, -math.inf)[i % 3]
        steps[i] = Footstep(**values)
    elif kind == 'side':
        steps[i] = Footstep(('', 'Left', 'centre', 'left_sole')[i % 4], s.x, s.y)
    elif kind == 'type':
        steps[i] = (s.side, s.x, s.y)
    elif kind == 'frame':
        frame = ('', 'map', 'odom', 'World', 'world ')[i % 5]
    elif kind == 'empty':
        steps = steps[:i % 2]
    elif kind == 'start_nan':
        start = (math.nan, math.inf, -math.inf)[i % 3]
    elif kind == 'start_not_multiple':
        start = 0.05 + 0.1 * (i % 3)
    return FootstepPlan(tuple(steps), start, frame)


PLAN_RULES = {'alternate': 'alternate', 'reach': 'reach', 'reach_lateral': 'reach',
              'huge': 'reach', 'yaw': 'yaw', 'time_negative': 'time',
              'time_not_multiple': 'time', 'time_zero_step': 'time', 'nan': 'finite',
              'side': 'side', 'type': 'type', 'frame': 'frame', 'empty': 'length',
              'start_nan': 'finite', 'start_not_multiple': 'time'}
bad_plans = st.tuples(st.sampled_from(sorted(PLAN_RULES)), st.integers(2, len(BASE.steps) - 1),
                      FINITE)


@FUZZ
@given(case=bad_plans)
def test_validate_plan_names_the_rule(case):
    kind, i, value = case
    exc = assert_refused(PlanError, lambda: validate_plan(_mutate_plan(kind, i, value),
                                                          CONFIG.gait, 0.1))
    assert exc.rule == PLAN_RULES[kind], (kind, exc)


@FUZZ
@given(case=bad_plans, ticks=st.integers(0, 8))
def test_set_plan_refuses_a_bad_plan_and_changes_nothing(case, ticks):
    kind, i, value = case
    core, twin = twins(ticks, plan=BASE)
    before = snapshot(core)
    assert_refused(PlanError, lambda: core.set_plan(_mutate_plan(kind, i, value)))
    assert snapshot(core) == before
    assert_same_next_step(core, twin)


@FUZZ
@given(shift=st.floats(0.002, 0.5), ticks=st.integers(0, 4))
def test_set_plan_refuses_a_plan_not_connected_to_the_feet(shift, ticks):
    core, twin = twins(ticks)
    plan = FootstepPlan(tuple(Footstep(s.side, s.x, s.y + shift, s.yaw, s.ds_duration,
                                       s.ss_duration) for s in BASE.steps))
    before = snapshot(core)
    exc = assert_refused(PlanError, lambda: core.set_plan(plan))
    assert exc.rule == 'connect'
    assert snapshot(core) == before
    assert_same_next_step(core, twin)


def test_good_plan_is_used_after_refusals():
    core, twin = twins()
    for kind in sorted(PLAN_RULES):
        with pytest.raises(PlanError):
            core.set_plan(_mutate_plan(kind, 3, 0.5))
    core.set_plan(BASE)
    twin.set_plan(BASE)
    assert_same_next_step(core, twin)
    assert len(core.timeline.steps) == len(BASE.steps)


# ------------------------------------------------------------------------------ velocity
@FUZZ
@given(goal=st.lists(st.one_of(FINITE, NON_FINITE), min_size=3, max_size=3).filter(
    lambda g: not all(math.isfinite(v) for v in g)), velocity_mode=st.booleans())
def test_set_velocity_goal_refuses_non_finite(goal, velocity_mode):
    core, twin = twins()
    if velocity_mode:
        for c in (core, twin):
            c.set_velocity_goal(0.05, 0.0, 0.0)
    before = snapshot(core)
    assert_refused(StateError, lambda: core.set_velocity_goal(*goal))
    assert snapshot(core) == before
    assert_same_next_step(core, twin)


@settings(max_examples=10, deadline=None, derandomize=True)
@given(goal=st.lists(st.floats(-1e300, 1e300, allow_nan=False, allow_infinity=False)
                     .filter(lambda v: abs(v) > 10.0), min_size=3, max_size=3))
def test_huge_velocity_goal_is_clamped_to_reachable_steps(goal):
    """A finite but absurd goal is not an error (the planner clamps steps): steps stay valid."""
    core = WalkingMpc(CONFIG)
    core.set_velocity_goal(*goal)
    for _ in range(25):
        res = core.step(None)
        assert res.report.found and np.all(np.isfinite(res.plan.zmp))
    steps = core.timeline.steps
    plan = FootstepPlan(tuple(s.footstep() for s in steps), 0.0)
    validate_plan(plan, CONFIG.gait, 0.1, max_relative_yaw=math.radians(30.0))


# ------------------------------------------------------------------------------ config
def _range_fields():
    out = []
    for group in WalkingConfig.GROUPS:
        for name, default, meta in field_metadata(group):
            if isinstance(default, (bool, str)):
                continue
            out.append((group, name, default, meta))
    return out


RANGE_FIELDS = _range_fields()


def _bad_value(draw):
    group, name, default, meta = draw(st.sampled_from(RANGE_FIELDS))
    kind = draw(st.sampled_from(['low', 'high', 'nan', 'inf', 'str', 'none', 'nested']))
    low, high = meta.get('low'), meta.get('high')
    if kind == 'low' and low is not None:
        v = low - draw(st.floats(1e-3, 1e12)) * max(1.0, abs(low))
    elif kind == 'high' and high is not None:
        v = high + draw(st.floats(1e-3, 1e12)) * max(1.0, abs(high))
    elif kind == 'inf':
        v = draw(st.sampled_from([math.inf, -math.inf]))
    elif kind == 'str':
        v = draw(st.text(max_size=5))
    elif kind == 'none':
        v = None
    elif kind == 'nested':
        v = {'value': 1.0}
    else:
        v = math.nan
    if isinstance(default, int) and kind in ('low', 'high'):
        v = int(v) - 1 if kind == 'low' else int(v) + 1
    if isinstance(default, tuple) and kind in ('low', 'high', 'nan', 'inf'):
        v = tuple(v for _ in range(max(len(default), 1)))
    return group, name, v


bad_values = st.composite(_bad_value)()


@FUZZ
@given(case=bad_values)
def test_config_replace_and_from_flat_refuse(case):
    group, name, value = case
    exc = assert_refused(ConfigError, lambda: CONFIG.replace(**{group: {name: value}}))
    assert name in exc.name
    flat = CONFIG.flat()
    flat[f'{group}.{name}'] = value
    assert_refused(ConfigError, lambda: WalkingConfig.from_flat(flat))
    assert CONFIG == WalkingConfig()


@FUZZ
@given(case=bad_values)
def test_update_config_after_a_refusal_changes_nothing(case):
    group, name, value = case
    core, twin = twins()
    before = (snapshot(core), core.config)
    with pytest.raises(ConfigError):
        core.update_config(CONFIG.replace(**{group: {name: value}}))
    assert (snapshot(core), core.config) == before
    assert_same_next_step(core, twin)


@FUZZ
@given(key=st.sampled_from(['mpc', 'alpha', 'mpc.', '.alpha', 'nope.alpha', 'mpc.alphaa',
                            'gait.frame', 'lipm.mass.x']))
def test_from_flat_refuses_unknown_names(key):
    assert_refused(ConfigError, lambda: WalkingConfig.from_flat({key: 1.0}))


@FUZZ
@given(name=st.sampled_from(['horizon_steps', 'sampling_period']),
       factor=st.sampled_from([0.5, 2.0]))
def test_update_config_refuses_read_only_changes(name, factor):
    core, twin = twins()
    before = (snapshot(core), core.config)
    value = getattr(CONFIG.mpc, name) * factor
    value = int(value) if name == 'horizon_steps' else value
    assert_refused(ConfigError, lambda: core.update_config(CONFIG.replace(mpc={name: value})))
    assert (snapshot(core), core.config) == before
    assert_same_next_step(core, twin)


# ------------------------------------------------------------------------------ fixed bugs
def test_bug_huge_finite_state_poisons_the_open_loop_prediction():
    """A 1e200 state is refused and the open-loop prediction stays the untouched twin's."""
    core, twin = twins()
    with pytest.raises(StateError):
        core.step(np.full((3, 2), 1e200))
    assert_same_next_step(core, twin)


def test_step_refuses_a_huge_state_and_changes_nothing():
    core, twin = twins()
    before = snapshot(core)
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', RuntimeWarning)
        with pytest.raises(StateError):
            core.step(np.full((3, 2), 1e200))
    assert snapshot(core) == before


def test_check_state_refuses_complex():
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        with pytest.raises(StateError):
            check_state(np.full((3, 2), 1.0 + 1.0j))


@pytest.mark.parametrize('bounds', [(), (0.04,), (0.04, 0.015, 0.02)])
def test_replace_refuses_short_zmp_bounds(bounds):
    with pytest.raises(ConfigError):
        CONFIG.replace(mpc={'zmp_bounds': bounds})


def test_replace_refuses_an_unknown_field():
    with pytest.raises(ConfigError):
        CONFIG.replace(mpc={'alphaa': 1.0})


def test_from_flat_refuses_a_non_string_key():
    with pytest.raises(ConfigError):
        WalkingConfig.from_flat({None: 1.0})


def test_validate_plan_refuses_a_negative_start_time():
    with pytest.raises(PlanError):
        validate_plan(FootstepPlan(BASE.steps, -0.3), CONFIG.gait, 0.1)


def test_validate_plan_refuses_steps_none():
    with pytest.raises(PlanError):
        validate_plan(FootstepPlan(None), CONFIG.gait, 0.1)
