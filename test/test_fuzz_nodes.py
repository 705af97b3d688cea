# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Hypothesis-generated bad messages and parameters for every subscription of every node (issue 8).

Nodes and subscriptions: ``walking_pattern_generator`` (``com_state``, ``zmp_measured``,
``cmd_vel``, ``footsteps``), ``lipm_simulator`` (``com_trajectory``, ``push``) and
``whole_body_ik`` (``com_trajectory``, ``footsteps/actual``). Each test builds one node on the
private context of ``conftest.py`` and runs its Hypothesis examples in a loop on that node: a
bad message (non-finite numbers, empty and huge arrays, unknown frames, stamps in the future
and in the past, malformed footstep plans) goes to the callback, the tick is called directly;
the message must be counted as dropped, the tick must not raise, and the plan / state in use
must stay as it was. After the examples a good message must be used normally.

Parameters: values out of the declared range or of the wrong type must be refused
(``set_parameters`` returns ``successful=False``) and the old value must stay.
"""
import copy
import math

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from helpers import ros
from helpers.core import C_Z, G
from helpers.ros import (Capture as Last, GENERATOR_PUBLISHERS, now_ns, NS,
                         odometry_msg as odometry, point_msg as point, stamp, stamp_ns, tick)

pytestmark = pytest.mark.ros

EXAMPLES = 30
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                suppress_health_check=list(HealthCheck))
NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])
BAD_FRAMES = st.sampled_from(['', 'map', 'odom', 'World', ' world', 'world/', 'base_link'])


def run_examples(strategy, body, examples=EXAMPLES):
    """Run ``body(example)`` on ``examples`` Hypothesis examples of ``strategy``."""
    seen = []

    @settings(FUZZ, max_examples=examples)
    @given(example=strategy)
    def inner(example):
        seen.append(example)
        body(example)

    inner()
    return len(seen)


# ============================================================================ generator
def make_generator(ctx):
    """The generator walking the forward plan after 3 ticks; its captures by attribute."""
    node = ros.make_generator(ctx, plan='plans/forward.yaml', capture=True, subscriptions=1)
    node.caps['markers'].subscriptions = 0      # every output subscribed but the markers
    for _ in range(3):
        tick(node)
    return node, {GENERATOR_PUBLISHERS[topic]: cap for topic, cap in node.caps.items()}


def plan_snapshot(node):
    tl = node.mpc.timeline
    goal = node.mpc.velocity_goal
    return ([(s.side, tuple(s.ref), tuple(s.actual), s.touchdown, s.ds_ticks, s.ss_ticks)
             for s in tl.steps], None if goal is None else tuple(goal))


def good_estimate(node, topic):
    """An estimate equal to the node's own prediction for now, stamped now (accepted)."""
    c = node.mpc.state_at((now_ns(node) - node.epoch_ns) * 1e-9)
    if topic == 'com_state':
        return odometry(c[0], c[1], now_ns(node))
    return point(c[0] - C_Z / G * c[2], now_ns(node))


# stamp offsets relative to now [s]; the node's state_timeout is 0.3 s
FUTURE = st.floats(0.021, 1e6)      # estimator.future_tolerance is 0.02 s
PAST = st.floats(0.31, 1e6)
estimate_cases = st.one_of(
    st.tuples(st.just('non_finite'), st.integers(0, 3), NON_FINITE),
    st.tuples(st.just('frame'), BAD_FRAMES, st.just(0.0)),
    st.tuples(st.just('future'), st.just(0), FUTURE),
    st.tuples(st.just('stale'), st.just(0), PAST),
    st.tuples(st.just('out_of_order'), st.just(0), st.floats(1e-6, 0.25)),
)
ESTIMATE_REASONS = {'non_finite': ('finite',), 'frame': ('frame',),
                    'future': ('in the future',), 'stale': ('stale', 'out of order'),
                    'out_of_order': ('out of order',)}


def _bad_estimate(topic, node, case, last_ns):
    kind, a, b = case
    values = [0.001, -0.002, 0.01, 0.0]
    t = now_ns(node)
    frame = 'world'
    if kind == 'non_finite':
        values[a if topic == 'com_state' else a % 2] = b
    elif kind == 'frame':
        frame = a
    elif kind == 'future':
        t += int(b * NS)
    elif kind == 'stale':
        t -= int(b * NS)
    elif kind == 'out_of_order':
        t = last_ns - max(1, int(b * NS))
    if topic == 'com_state':
        return odometry(values[:2], values[2:], t, frame)
    return point(values[:2], t, frame)


@pytest.mark.parametrize('topic', ['com_state', 'zmp_measured'])
def test_generator_refuses_bad_estimates(ros_context, topic):
    node, pubs = make_generator(ros_context)
    try:
        callback = getattr(node, f'_on_{topic}')
        callback(good_estimate(node, topic))
        assert node.dropped[topic] == 0
        tick(node)
        before = plan_snapshot(node)

        def body(case):
            count = node.dropped[topic]
            ticks = node.mpc.tick
            callback(_bad_estimate(topic, node, case, node.inputs.last_stamp[topic]))
            assert node.dropped[topic] == count + 1, (case, node.drop_reasons[topic])
            reason = node.drop_reasons[topic]
            tick(node)   # may also drop the kept zmp_measured once it is stale
            assert any(r in reason for r in ESTIMATE_REASONS[case[0]]), (case, reason)
            assert node.mpc.tick == ticks + 1
            assert node.last_result.report.found and not node.last_result.report.fallback
            assert np.all(np.isfinite(node.last_result.plan.com))
            assert plan_snapshot(node) == before

        n = run_examples(estimate_cases, body)
        diag = {kv.key: kv.value for kv in pubs['_diagnostics_pub'].last.status[0].values}
        assert diag[f'dropped.{topic}'] == str(node.dropped[topic])
        assert node.dropped[topic] >= n
        n = node.dropped[topic]
        # the next good estimate is used (closed loop, position within the latency advance)
        open_loop = node.core.open_loop_ticks
        predicted = node.mpc.predicted_state()
        callback(good_estimate(node, topic))
        if topic == 'zmp_measured':
            node._on_com_state(good_estimate(node, 'com_state'))
        tick(node)
        assert node.dropped[topic] == n
        assert node.core.open_loop_ticks == open_loop
        np.testing.assert_allclose(node.last_result.plan.com[0], predicted, atol=2e-3)
    finally:
        node.destroy_node()


def test_generator_refuses_bad_cmd_vel(ros_context):
    from geometry_msgs.msg import Twist
    node, pubs = make_generator(ros_context)
    try:
        before = plan_snapshot(node)

        def body(values):
            count = node.dropped['cmd_vel']
            msg = Twist()
            msg.linear.x, msg.linear.y, msg.angular.z = values
            node._on_cmd_vel(msg)
            tick(node)
            assert node.dropped['cmd_vel'] == count + 1
            assert 'not finite' in node.drop_reasons['cmd_vel']
            assert node.last_result.report.found
            assert plan_snapshot(node) == before

        goals = st.lists(st.one_of(st.floats(-1.0, 1.0), NON_FINITE), min_size=3,
                         max_size=3).filter(lambda g: not all(map(math.isfinite, g)))
        n = run_examples(goals, body)
        assert node.dropped['cmd_vel'] == n
        msg = Twist()
        msg.linear.x = 0.05
        node._on_cmd_vel(msg)
        tick(node)
        assert node.mpc.velocity_goal is not None and node.mpc.velocity_goal[0] == 0.05
        assert node.dropped['cmd_vel'] == n and node.last_result.report.found
    finally:
        node.destroy_node()


FOOTSTEP_KINDS = ['frame', 'side', 'nan', 'reach', 'huge', 'alternate', 'backwards', 'empty',
                  'one', 'sizes', 'quaternion', 'future', 'past', 'no_transform', 'long']


def _bad_footsteps(node, good, kind, i, value):
    from geometry_msgs.msg import Transform
    msg = copy.deepcopy(good)
    msg.header.stamp = stamp(now_ns(node))
    n = len(msg.points)
    i = 2 + i % (n - 2)
    if kind == 'frame':
        msg.header.frame_id = ('', 'map', 'odom', 'World')[i % 4]
    elif kind == 'side':
        msg.joint_names[i] = ('left_hand', '', 'left', 'RIGHT_SOLE')[i % 4]
    elif kind == 'nan':
        setattr(msg.points[i].transforms[0].translation, 'xy'[i % 2], value)
    elif kind == 'reach':
        msg.points[i].transforms[0].translation.x += 0.3 + abs(value if math.isfinite(value)
                                                               else 1.0)
    elif kind == 'huge':
        msg.points[i].transforms[0].translation.y = 1e300
    elif kind == 'alternate':
        msg.joint_names[i] = msg.joint_names[i - 1]
    elif kind == 'backwards':
        a, b = msg.points[i - 1].time_from_start, msg.points[i].time_from_start
        msg.points[i - 1].time_from_start, msg.points[i].time_from_start = b, a
    elif kind == 'empty':
        del msg.points[:]
        del msg.joint_names[:]
    elif kind == 'one':
        del msg.points[1:]
        del msg.joint_names[1:]
    elif kind == 'sizes':
        msg.joint_names.pop()
    elif kind == 'quaternion':
        msg.points[i].transforms[0].rotation.x = 0.5
    elif kind == 'future':
        msg.header.stamp = stamp(now_ns(node) + int((1.0 + abs(value) if math.isfinite(value)
                                                     else 3600.0) * NS))
    elif kind == 'past':
        msg.header.stamp = stamp(max(1, node.inputs.last_stamp['footsteps'] - NS))
    elif kind == 'no_transform':
        msg.points[i].transforms = []
    elif kind == 'long':   # a huge array: 2000 copies of one step (sides repeat)
        msg.points.extend([copy.deepcopy(msg.points[i]) for _ in range(2000)])
        msg.joint_names.extend([msg.joint_names[i]] * 2000)
    del Transform
    return msg


def test_generator_refuses_bad_footsteps(ros_context):
    node, pubs = make_generator(ros_context)
    try:
        good = copy.deepcopy(pubs['_actual_pub'].last)
        good.header.stamp = stamp(now_ns(node))
        node._on_footsteps(copy.deepcopy(good))
        assert node.dropped['footsteps'] == 0, node.drop_reasons
        before = plan_snapshot(node)

        def body(case):
            kind, i, value = case
            count = node.dropped['footsteps']
            node._on_footsteps(_bad_footsteps(node, good, kind, i, value))
            tick(node)
            assert node.dropped['footsteps'] == count + 1, (case, node.drop_reasons)
            assert node.last_result.report.found and not node.last_result.report.fallback
            assert plan_snapshot(node) == before, case

        cases = st.tuples(st.sampled_from(FOOTSTEP_KINDS), st.integers(0, 20),
                          st.one_of(NON_FINITE, st.floats(-1.0, 1.0)))
        n = run_examples(cases, body, examples=45)
        assert node.dropped['footsteps'] == n
        # the next good plan is used: the node's own footsteps/actual with two steps cut
        msg = copy.deepcopy(pubs['_actual_pub'].last)
        msg.header.stamp = stamp(now_ns(node))
        steps = len(node.mpc.timeline.steps)
        cut = 2 if len(msg.points) >= 4 else 0   # the walk may be over: then only the feet
        del msg.points[len(msg.points) - cut:]
        del msg.joint_names[len(msg.joint_names) - cut:]
        node._on_footsteps(msg)
        tick(node)
        assert node.dropped['footsteps'] == n, node.drop_reasons
        assert len(node.mpc.timeline.steps) == steps - cut
        assert node.inputs.last_stamp['footsteps'] == stamp_ns(msg)
        assert node.last_result.report.found
    finally:
        node.destroy_node()


def test_generator_refuses_a_huge_com_state(ros_context):
    import warnings
    node, pubs = make_generator(ros_context)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter('ignore', RuntimeWarning)
            node._on_com_state(odometry((1e200, 0.0), (0.0, 0.0), now_ns(node)))
            tick(node)
            tick(node)
        assert node.dropped['com_state'] == 1
        assert np.max(np.abs(node.last_result.plan.com)) < 10.0
    finally:
        node.destroy_node()


# ============================================================================ simulator
def com_trajectory(t_ns, n=10, frame='world', jerk=(0.1, 0.0)):
    from builtin_interfaces.msg import Duration
    from geometry_msgs.msg import Transform, Twist
    from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = frame
    msg.header.stamp = stamp(t_ns)
    msg.joint_names = ['com']
    for k in range(n):
        t = 0.1 * k
        tr, vel, acc = Transform(), Twist(), Twist()
        tr.translation.x = jerk[0] * t ** 3 / 6
        tr.translation.y = jerk[1] * t ** 3 / 6
        tr.translation.z = C_Z
        tr.rotation.w = 1.0
        vel.linear.x, vel.linear.y = jerk[0] * t * t / 2, jerk[1] * t * t / 2
        acc.linear.x, acc.linear.y = jerk[0] * t, jerk[1] * t
        msg.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tr], velocities=[vel], accelerations=[acc],
            time_from_start=Duration(sec=int(t), nanosec=int(round((t - int(t)) * 1e9)))))
    return msg


TRAJ_KINDS = ['nan_position', 'nan_velocity', 'nan_acceleration', 'frame', 'name', 'empty',
              'one', 'times_equal', 'times_backwards', 'no_acceleration', 'no_transform',
              'long_equal_times']


def _bad_trajectory(t_ns, kind, j, value, require_velocity=False):
    from builtin_interfaces.msg import Duration
    msg = com_trajectory(t_ns)
    j = j % len(msg.points)
    p = msg.points[j]
    if kind == 'nan_position':
        setattr(p.transforms[0].translation, 'xyz'[j % 3], value)
    elif kind == 'nan_velocity':
        setattr(p.velocities[0].linear, 'xyz'[j % 3], value)
    elif kind == 'nan_acceleration':
        setattr(p.accelerations[0].linear, 'xy'[j % 2], value)
    elif kind == 'frame':
        msg.header.frame_id = ('', 'map', 'odom')[j % 3]
    elif kind == 'name':
        msg.joint_names = [['base'], [], ['com', 'com'], ['COM']][j % 4]
    elif kind == 'empty':
        del msg.points[:]
    elif kind == 'one':
        del msg.points[1:]
        if not require_velocity:
            pass
    elif kind == 'times_equal':
        msg.points[max(j, 1)].time_from_start = copy.deepcopy(
            msg.points[max(j, 1) - 1].time_from_start)
    elif kind == 'times_backwards':
        msg.points[-1].time_from_start = Duration(sec=0, nanosec=0)
    elif kind == 'no_acceleration':
        p.accelerations = []
    elif kind == 'no_transform':
        p.transforms = []
    elif kind == 'long_equal_times':   # a huge array, all at one time
        msg.points.extend([copy.deepcopy(msg.points[0]) for _ in range(5000)])
    return msg


def test_simulator_refuses_bad_com_trajectory_and_push(ros_context):
    from geometry_msgs.msg import WrenchStamped
    from walking_mpc.nodes.simulator import LipmSimulator
    from rclpy.parameter import Parameter
    # plan_timeout 0: the hypothesis examples take longer than the safe stop's 1 s, which
    # would replace the plan kept (a stale plan is not what is tested here)
    sim = LipmSimulator(context=ros_context,
                        parameter_overrides=[Parameter('plan_timeout', value=0.0)])
    try:
        sim.outputs.update({'com_state': Last(1), 'zmp_measured': Last(1),
                            '/diagnostics': Last(1)})
        sim._on_tick()
        sim._on_com_trajectory(com_trajectory(now_ns(sim)))
        assert sim.dropped['com_trajectory'] == 0
        plan = sim.plant.plan

        def body(case):
            kind, j, value = case
            count = sim.dropped['com_trajectory']
            sim._on_com_trajectory(_bad_trajectory(now_ns(sim), kind, j, value))
            sim._on_tick()
            if kind == 'one':   # the simulator needs 2 points (one is refused too)
                pass
            assert sim.dropped['com_trajectory'] == count + 1, case
            assert sim.plant.plan is plan
            assert np.all(np.isfinite(sim.state))

        cases = st.tuples(st.sampled_from(TRAJ_KINDS), st.integers(0, 20), NON_FINITE)
        n = run_examples(cases, body)
        assert sim.dropped['com_trajectory'] == n
        pushes = list(sim.plant.pushes)

        def push_body(case):
            kind, value = case
            count = sim.dropped['push']
            msg = WrenchStamped()
            msg.header.stamp = stamp(now_ns(sim))
            msg.header.frame_id = 'world'
            if kind == 'frame':
                msg.header.frame_id = 'odom'
            else:
                setattr(msg.wrench.force, kind, value)
            sim._on_push(msg)
            sim._on_tick()
            assert sim.dropped['push'] == count + 1
            assert sim.plant.pushes == pushes or len(sim.plant.pushes) <= len(pushes)
            assert np.all(np.isfinite(sim.state))

        m = run_examples(st.tuples(st.sampled_from(['x', 'y', 'z', 'frame']), NON_FINITE),
                         push_body)
        assert sim.dropped['push'] == m
        # good messages are used
        sim._on_com_trajectory(com_trajectory(now_ns(sim), jerk=(0.2, 0.1)))
        assert sim.plant.plan is not plan and sim.dropped['com_trajectory'] == n
        good = WrenchStamped()
        good.header.frame_id = 'world'
        good.header.stamp = stamp(now_ns(sim))
        good.wrench.force.x = 1.0
        sim._on_push(good)
        assert len(sim.plant.pushes) == 1 + len([p for p in sim.plant.pushes[:-1]])
        assert sim.dropped['push'] == m
        sim._on_tick()
        assert sim.outputs['com_state'].count > 0 and np.all(np.isfinite(sim.state))
    finally:
        sim.destroy_node()


# ============================================================================ IK
def ik_steps(frame='world', t0=0.0):
    from builtin_interfaces.msg import Duration
    from geometry_msgs.msg import Transform
    from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = frame
    for name, y, t in (('left_sole', 0.05, 0.0), ('right_sole', -0.05, 0.0),
                       ('left_sole', 0.05, 1.0)):
        tr = Transform()
        tr.translation.y = y
        tr.rotation.w = 1.0
        msg.joint_names.append(name)
        msg.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tr], time_from_start=Duration(sec=int(t + t0), nanosec=0)))
    return msg


IK_STEP_KINDS = ['nan', 'frame', 'empty', 'side', 'sizes', 'quaternion', 'order',
                 'no_transform', 'huge_quaternion']


def _bad_ik_steps(kind, i, value):
    from builtin_interfaces.msg import Duration
    msg = ik_steps()
    i = i % len(msg.points)
    p = msg.points[i]
    if kind == 'nan':
        setattr(p.transforms[0].translation, 'xyz'[i], value)
    elif kind == 'frame':
        msg.header.frame_id = ('', 'odom', 'map')[i]
    elif kind == 'empty':
        del msg.points[:]
        del msg.joint_names[:]
    elif kind == 'side':
        msg.joint_names[i] = ('left', 'left_foot', '')[i]
    elif kind == 'sizes':
        msg.joint_names.pop()
    elif kind == 'quaternion':
        p.transforms[0].rotation.w = 0.5
    elif kind == 'order':
        msg.points[-1].time_from_start = Duration(sec=-5, nanosec=0)
    elif kind == 'no_transform':
        p.transforms = []
    elif kind == 'huge_quaternion':
        p.transforms[0].rotation.z = value
    return msg


def test_ik_refuses_bad_com_trajectory_and_footsteps(ros_context):
    from walking_mpc.nodes.ik import WholeBodyIkNode
    from rclpy.parameter import Parameter
    # plan_timeout 0: the examples take longer than the safe stop's 1 s (not tested here)
    node = WholeBodyIkNode(context=ros_context,
                           parameter_overrides=[Parameter('plan_timeout', value=0.0)])
    try:
        node.outputs.update({'joint_targets': Last(1), '/diagnostics': Last(1)})
        t = now_ns(node)
        node._on_com_trajectory(com_trajectory(t, n=20, jerk=(0.0, 0.0)))
        node._on_footsteps(ik_steps(t0=t / NS))
        node._on_tick()
        assert node.dropped == {'com_trajectory': 0, 'footsteps/actual': 0}
        assert node.outputs['joint_targets'].count == 1
        plan, steps = node.com_plan, list(node.scheduler.steps)

        def com_body(case):
            kind, j, value = case
            count = node.dropped['com_trajectory']
            node._on_com_trajectory(_bad_trajectory(now_ns(node), kind, j, value))
            node._on_tick()
            # a single point is a valid constant plan for the IK node
            assert node.dropped['com_trajectory'] == count + (kind != 'one'), case
            if kind != 'one':
                assert node.com_plan is plan
            assert node.failures == 0
            assert np.all(np.isfinite(node.outputs['joint_targets'].last.position))

        def steps_body(case):
            kind, i, value = case
            count = node.dropped['footsteps/actual']
            node._on_footsteps(_bad_ik_steps(kind, i, value))
            node._on_tick()
            assert node.dropped['footsteps/actual'] == count + 1, case
            assert node.scheduler.steps == steps
            assert np.all(np.isfinite(node.outputs['joint_targets'].last.position))

        kinds = [k for k in TRAJ_KINDS if k != 'one']
        n = run_examples(st.tuples(st.sampled_from(kinds), st.integers(0, 20), NON_FINITE),
                         com_body)
        m = run_examples(st.tuples(st.sampled_from(IK_STEP_KINDS), st.integers(0, 20),
                                   NON_FINITE), steps_body)
        assert node.dropped == {'com_trajectory': n, 'footsteps/actual': m}
        # good messages are used
        node._on_com_trajectory(com_trajectory(now_ns(node), n=20, jerk=(0.05, 0.0)))
        assert node.com_plan is not plan
        node._on_footsteps(ik_steps(t0=now_ns(node) / NS))
        assert node.scheduler.steps != steps
        published = node.outputs['joint_targets'].count
        node._on_tick()
        assert node.outputs['joint_targets'].count == published + 1
        assert node.dropped == {'com_trajectory': n, 'footsteps/actual': m}
    finally:
        node.destroy_node()


# ============================================================================ parameters
def _bad_parameter_values(node, names):
    """Strategy of (name, value) out of range or of the wrong type for declared ``names``."""
    from rcl_interfaces.msg import ParameterType
    descriptors = dict(zip(names, node.describe_parameters(names)))
    cases = []
    for name, d in descriptors.items():
        current = node.get_parameter(name).value
        if d.floating_point_range:
            r = d.floating_point_range[0]
            cases += [(name, r.from_value - 1.0 - abs(r.from_value)),
                      (name, r.to_value + 1.0 + abs(r.to_value))]
        if d.integer_range:
            r = d.integer_range[0]
            cases += [(name, r.from_value - 1), (name, r.to_value + 1)]
        if d.type == ParameterType.PARAMETER_DOUBLE:
            cases += [(name, 'fast'), (name, [1.0, 2.0]), (name, True)]
        elif d.type == ParameterType.PARAMETER_INTEGER:
            cases += [(name, 'ten'), (name, 2.5)]
        elif d.type == ParameterType.PARAMETER_STRING:
            cases += [(name, 3), (name, 1.5)]
        elif d.type == ParameterType.PARAMETER_DOUBLE_ARRAY and current:
            cases += [(name, ['a'] * len(current)), (name, 7.0)]
        if d.read_only:
            cases += [(name, current)]
    return cases


@pytest.mark.parametrize('which', ['generator', 'simulator', 'ik'])
def test_parameters_out_of_range_or_wrong_type_are_refused(ros_context, which):
    from rclpy.parameter import Parameter
    if which == 'generator':
        node, _ = make_generator(ros_context)
    elif which == 'simulator':
        from walking_mpc.nodes.simulator import LipmSimulator
        node = LipmSimulator(context=ros_context)
    else:
        from walking_mpc.nodes.ik import WholeBodyIkNode
        node = WholeBodyIkNode(context=ros_context)
    try:
        names = [n for n in node._parameters if n != 'use_sim_time']
        cases = _bad_parameter_values(node, names)
        assert len(cases) > 10
        refused = []

        def body(case):
            name, value = case
            old = node.get_parameter(name).value
            try:
                result = node.set_parameters([Parameter(name, value=value)])[0]
            except Exception as exc:   # noqa: B902 - reported with its type below
                pytest.fail(f'set_parameters({name}={value!r}) raised {exc!r}')
            assert not result.successful, (name, value)
            assert result.reason
            new = node.get_parameter(name).value
            assert new == old or (isinstance(old, float) and math.isnan(old)), (name, value)
            refused.append(name)

        run_examples(st.sampled_from(cases), body, examples=40)
        assert len(set(refused)) >= 5
        if which == 'generator':
            tick(node)
            assert node.last_result.report.found
    finally:
        node.destroy_node()
