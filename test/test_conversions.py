# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Tests of :mod:`walking_mpc.nodes.msgs`: message conventions shared by the nodes.

No node is created: the conversions are pure functions of messages and core objects. Checked:
times and quaternions, the footstep convention both ways (a core result written as
``footsteps/actual`` reads back as a plan the core accepts), malformed plans refused with a
rule, the CoM trajectory read back by the plant's parser gives the core's jerks, the
ZMP/acceleration relation, and the marker array. The buffers filled in place are compared with
the independent writers of ``msgs_oracle`` (one message built from scratch per call).
"""
import math

import msgs_oracle as oracle
import numpy as np
import pytest

pytestmark = pytest.mark.ros


@pytest.fixture
def config():
    from walking_mpc.params import find_config, WalkingConfig
    return WalkingConfig.from_yaml(find_config())


def test_time_conversions_round_trip_and_normalise_negative_durations():
    from walking_mpc.nodes import msgs as conv

    for t in (0, 1, 999_999_999, 1_000_000_000, 1234_567_890_123):
        assert conv.stamp_to_ns(conv.ns_to_stamp(t)) == t
    for d in (-1, -1_000_000_000, -1_500_000_000, 0, 2_300_000_000):
        msg = conv.ns_to_duration(d)
        assert 0 <= msg.nanosec < 1_000_000_000
        assert conv.duration_to_ns(msg) == d
    assert conv.seconds_to_ns(0.3) == 300_000_000


@pytest.mark.parametrize('yaw', [0.0, 0.3, -1.2, math.pi - 1e-9, -math.pi + 1e-6])
def test_yaw_quaternion_round_trip(yaw):
    from walking_mpc.nodes import msgs as conv

    assert conv.quaternion_to_yaw(conv.yaw_to_quaternion(yaw)) == pytest.approx(yaw, abs=1e-9)


@pytest.mark.parametrize('q', [(0.1, 0.0, 0.0, 0.995), (0.0, 0.0, 0.0, 0.5),
                               (0.0, 0.0, float('nan'), 1.0), (0.0, 0.0, 0.0, 0.0)])
def test_non_yaw_quaternion_refused(q):
    from geometry_msgs.msg import Quaternion
    from walking_mpc.nodes import msgs as conv

    with pytest.raises(ValueError):
        conv.quaternion_to_yaw(Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]))


def forward_steps(gait, n=4):
    from walking_mpc.footsteps import straight_plan
    from dataclasses import replace
    plan = straight_plan(n, 0.05, gait)
    return [replace(s, ds_duration=gait.double_support_duration) for s in plan.steps]


def test_plan_from_msg_reads_the_convention(config):
    from walking_mpc.footsteps import validate_plan
    from walking_mpc.nodes import msgs as conv

    gait, T = config.gait, config.mpc.sampling_period
    steps = forward_steps(gait)
    stamp = 50 * conv.NS
    msg = conv.footsteps_msg(steps, stamp, 0.4, 'world')
    assert list(msg.joint_names) == ['left_sole', 'right_sole'] * 3
    times = [conv.duration_to_ns(p.time_from_start) for p in msg.points]
    assert times[1] == 400_000_000 and times[2] == 1_000_000_000
    plan = conv.plan_from_msg(msg, gait, now_ns=stamp + 100_000_000, sampling_period=T)
    assert plan.start_time == pytest.approx(0.3)
    assert plan.frame_id == 'world'
    validate_plan(plan, gait, T)
    for a, b in zip(plan.steps, steps):
        assert (a.side, a.x, a.y) == (b.side, pytest.approx(b.x), pytest.approx(b.y))
        assert a.yaw == pytest.approx(b.yaw, abs=1e-12)
        assert a.ds_duration == gait.double_support_duration
    for a in plan.steps[1:-1]:
        assert a.ss_duration == pytest.approx(gait.single_support_duration)
    # a start in the past is clamped to now
    late = conv.plan_from_msg(msg, gait, now_ns=stamp + 5 * conv.NS, sampling_period=T)
    assert late.start_time == 0.0


def test_free_single_support_durations(config):
    from walking_mpc.nodes import msgs as conv

    gait = config.gait
    msg = conv.footsteps_msg(forward_steps(gait, 3), 0, 0.0, 'world')
    for point in msg.points[3:]:   # step 2's single support lasts 0.8 s instead of 0.4 s
        point.time_from_start = conv.ns_to_duration(
            conv.duration_to_ns(point.time_from_start) + 400_000_000)
    plan = conv.plan_from_msg(msg, gait)
    assert plan.steps[2].ss_duration == pytest.approx(0.8)
    assert plan.steps[3].ss_duration == pytest.approx(0.4)


def _bad_side(msg):
    msg.joint_names[2] = 'left_foot'


def _no_transform(msg):
    msg.points[2].transforms = []


def _nan(msg):
    msg.points[3].transforms[0].translation.x = float('nan')


def _tilted(msg):
    msg.points[2].transforms[0].rotation.x = 0.3


def _names(msg):
    msg.joint_names.pop()


def _too_soon(msg):
    from walking_mpc.nodes import msgs as conv
    msg.points[3].time_from_start = conv.ns_to_duration(
        conv.duration_to_ns(msg.points[2].time_from_start) + 100_000_000)


def _one_step(msg):
    del msg.points[1:]
    del msg.joint_names[1:]


@pytest.mark.parametrize('corrupt, rule', [
    (_bad_side, 'side'), (_no_transform, 'structure'), (_nan, 'finite'),
    (_tilted, 'structure'), (_names, 'structure'), (_too_soon, 'time'), (_one_step, 'length')])
def test_malformed_plan_messages_raise_plan_error(config, corrupt, rule):
    from walking_mpc.exceptions import PlanError
    from walking_mpc.nodes import msgs as conv

    msg = conv.footsteps_msg(forward_steps(config.gait), 0, 0.0, 'world')
    corrupt(msg)
    with pytest.raises(PlanError) as info:
        conv.plan_from_msg(msg, config.gait)
    assert info.value.rule == rule


def test_footsteps_to_msg_starts_at_stance_feet_and_reads_back(config):
    from walking_mpc.footsteps import load_plan
    from walking_mpc.mpc import WalkingMpc
    from walking_mpc.nodes import msgs as conv
    from walking_mpc.params import find_config

    mpc = WalkingMpc(config, load_plan(find_config('plans/forward.yaml'), config.gait))
    for _ in range(9):    # step 2 has landed at tick 8 (0.4 s initial DS + 0.4 s SS)
        res = mpc.step(None)
    stamp = 7 * conv.NS
    origin = stamp - conv.seconds_to_ns(res.plan.time)
    msg = conv.FootstepsBuffer(use_actual=True).fill(res.plan.footsteps, stamp, origin, 'world')
    assert msg == oracle.footsteps_to_msg(res.plan.footsteps, stamp, origin, 'world', True)
    landed = [r.index for r in res.plan.footsteps if r.landed]
    first = landed[-1] - 1
    assert len(msg.points) == len(res.plan.footsteps) - first
    assert msg.joint_names[0] == conv.SOLE_NAMES[res.plan.footsteps[first].side]
    p0 = msg.points[0].transforms[0].translation
    assert (p0.x, p0.y) == pytest.approx(tuple(res.plan.footsteps[first].actual[:2]))
    # step 1 of the message is the begin of its double support; later ones the touch-downs
    t = [conv.duration_to_ns(p.time_from_start) * 1e-9 for p in msg.points]
    assert t[1] == pytest.approx(res.plan.footsteps[first + 1].touchdown_time - res.plan.time)
    assert t[2] == pytest.approx(res.plan.footsteps[first + 2].touchdown_time - res.plan.time)
    # the message is a valid plan connecting to the current feet
    plan = conv.plan_from_msg(msg, config.gait, stamp, config.mpc.sampling_period)
    before = [s.ref.copy() for s in mpc.timeline.steps]
    mpc.set_plan(plan)
    after = [s.ref for s in mpc.timeline.steps]
    assert len(before) == len(after)
    for a, b in zip(before, after):
        np.testing.assert_allclose(a, b, atol=1e-9)


def test_com_trajectory_read_by_the_plant_gives_the_core_jerks(config):
    from walking_mpc.mpc import WalkingMpc
    from walking_mpc.nodes import msgs as conv

    mpc = WalkingMpc(config)
    mpc.set_velocity_goal(0.05, 0.0, 0.0)
    res = mpc.step(None)
    res = mpc.step(None)
    com = res.plan.com
    msg = conv.ComTrajectoryBuffer(len(com)).fill(com, 10 * conv.NS, 'world', 0.1, 0.26)
    assert msg == oracle.com_trajectory_msg(res.plan.com, 10 * conv.NS, 'world', 0.1, 0.26)
    assert len(msg.points) == config.mpc.horizon_steps + 1
    assert msg.points[3].transforms[0].translation.z == 0.26
    jp = conv.jerk_plan_from_msg(msg, 'world')
    np.testing.assert_allclose(jp.jerks, res.plan.jerk, atol=1e-6)
    np.testing.assert_array_equal(jp.times_ns, 10 * conv.NS + np.arange(16) * 100_000_000)


def test_acceleration_from_zmp_inverts_the_lipm():
    from walking_mpc.lipm import zmp_from_state
    from walking_mpc.nodes import msgs as conv

    state = np.array([[0.1, -0.02], [0.3, 0.1], [0.5, -0.7]])
    z = zmp_from_state(state, 0.26, 9.8)
    np.testing.assert_allclose(conv.acceleration_from_zmp(state[0], z, 0.26, 9.8), state[2],
                               atol=1e-12)


def test_state_inputs_refuse_non_finite():
    from geometry_msgs.msg import PointStamped
    from nav_msgs.msg import Odometry
    from walking_mpc.exceptions import StateError
    from walking_mpc.nodes import msgs as conv

    odom = Odometry()
    odom.twist.twist.linear.y = float('inf')
    with pytest.raises(StateError):
        conv.com_from_odometry(odom)
    point = PointStamped()
    point.point.x = float('nan')
    with pytest.raises(StateError):
        conv.zmp_from_point(point)


def test_markers(config):
    from visualization_msgs.msg import Marker
    from walking_mpc.footsteps import load_plan
    from walking_mpc.mpc import WalkingMpc
    from walking_mpc.nodes import msgs as conv
    from walking_mpc.params import find_config

    mpc = WalkingMpc(config, load_plan(find_config('plans/forward.yaml'), config.gait))
    for _ in range(3):
        res = mpc.step(None)
    msg = conv.markers_msg(res, config, 5 * conv.NS)
    assert msg.markers[0].action == Marker.DELETEALL
    rest = msg.markers[1:]
    assert all(m.type == Marker.LINE_STRIP and m.header.frame_id == 'world' for m in rest)
    namespaces = {m.ns for m in rest}
    assert {'footsteps/ref', 'footsteps/actual', 'safety_zones', 'zmp_preview',
            'com_preview', 'ff_polygon', 'double_support'} <= namespaces
    keys = [(m.ns, m.id) for m in rest]
    assert len(keys) == len(set(keys))
    com = [m for m in rest if m.ns == 'com_preview'][0]
    assert len(com.points) == config.mpc.horizon_steps + 1
    assert com.points[0].z == config.lipm.com_height


@pytest.mark.parametrize('mode', ['velocity', 'plan'])
def test_markers_written_as_cdr_read_back_as_the_message(config, mode):
    from rclpy.serialization import deserialize_message, serialize_message
    from visualization_msgs.msg import MarkerArray
    from walking_mpc.footsteps import load_plan
    from walking_mpc.mpc import WalkingMpc
    from walking_mpc.nodes import msgs as conv
    from walking_mpc.params import find_config

    plan = load_plan(find_config('plans/forward.yaml'), config.gait) if mode == 'plan' else None
    mpc = WalkingMpc(config, plan)
    if mode == 'velocity':
        mpc.set_velocity_goal(0.08, 0.02, 0.1)
    for k in range(40):        # standing, starting, walking, turning: every namespace
        res = mpc.step(None)
        stamp = 5 * conv.NS + k * 100_000_007
        direct = deserialize_message(conv.markers_cdr(res, config, stamp), MarkerArray)
        # as received: rclpy's serialization of the message objects (colours to float32)
        expected = deserialize_message(serialize_message(conv.markers_msg(res, config, stamp)),
                                       MarkerArray)
        assert direct == expected, k


@pytest.mark.parametrize('mode', ['velocity', 'plan'])
def test_reused_output_buffers_equal_the_builders_every_tick(config, mode):
    from nav_msgs.msg import Path
    from rclpy.serialization import deserialize_message
    from trajectory_msgs.msg import MultiDOFJointTrajectory
    from walking_mpc.footsteps import load_plan
    from walking_mpc.mpc import WalkingMpc
    from walking_mpc.nodes import msgs as conv
    from walking_mpc.params import find_config

    plan = load_plan(find_config('plans/forward.yaml'), config.gait) if mode == 'plan' else None
    mpc = WalkingMpc(config, plan)
    if mode == 'velocity':
        mpc.set_velocity_goal(0.08, 0.02, 0.1)
    N = config.mpc.horizon_steps
    preview, trajectory = conv.PathBuffer(N), conv.ComTrajectoryBuffer(N + 1)
    ref, actual = conv.FootstepsBuffer(False), conv.FootstepsBuffer(True)
    objects = None
    for k in range(40):
        res = mpc.step(None)
        now = 3 * conv.NS + k * 100_000_000
        T, c_z = (0.1, 0.26) if k < 30 else (0.2, 0.3)     # period and height changes apply
        frame = 'world' if k < 35 else 'odom'
        origin = now - conv.seconds_to_ns(res.plan.time)
        zmp = res.plan.zmp
        assert preview.fill(zmp, now, frame, T) == oracle.path_msg(zmp, now, frame, T)
        assert (trajectory.fill(res.plan.com, now, frame, T, c_z)
                == oracle.com_trajectory_msg(res.plan.com, now, frame, T, c_z))
        for buf, use_actual in ((ref, False), (actual, True)):
            assert (buf.fill(res.plan.footsteps, now, origin, frame)
                    == oracle.footsteps_to_msg(res.plan.footsteps, now, origin, frame, use_actual))
        # the serialized images (published without conversion) read back as the same messages
        for buf, msg_type in ((preview, Path), (trajectory, MultiDOFJointTrajectory),
                              (ref, MultiDOFJointTrajectory), (actual, MultiDOFJointTrajectory)):
            data = buf.serialized()
            if data is None:                     # a rebuilt message: its image comes next
                assert buf in (ref, actual)
                data = buf.serialized()
            assert deserialize_message(data, msg_type) == buf.msg
        if objects is None:
            objects = (preview.msg, trajectory.msg, trajectory.msg.points[0])
        # fixed-size messages are the same objects every tick (no per-tick allocation)
        assert preview.msg is objects[0] and trajectory.msg is objects[1]
        assert trajectory.msg.points[0] is objects[2]
    assert 1 <= actual.rebuilds < 40 and 1 <= ref.rebuilds < 40
    with pytest.raises(ValueError):
        trajectory.fill(res.plan.com[:-1], 0, 'world', 0.1, 0.26)
    with pytest.raises(ValueError):
        preview.fill(res.plan.zmp[:-1], 0, 'world', 0.1)


def test_fill_stamp_normalises_like_the_builders():
    from builtin_interfaces.msg import Duration, Time
    from walking_mpc.nodes import msgs as conv

    for t_ns in (0, 1, conv.NS - 1, conv.NS, 12 * conv.NS + 345):
        assert conv.fill_stamp(Time(sec=9, nanosec=9), t_ns) == conv.ns_to_stamp(t_ns)
    for d_ns in (-1, -conv.NS, -conv.NS - 7, 0, 5 * conv.NS + 3):
        assert conv.fill_stamp(Duration(sec=9, nanosec=9), d_ns) == conv.ns_to_duration(d_ns)


def test_serialized_image_refuses_a_field_it_cannot_locate():
    from geometry_msgs.msg import PointStamped
    from walking_mpc.nodes.msgs.serialized import SerializedImage

    msg = PointStamped()
    msg.point.x = 0.5
    image = SerializedImage(msg, [(msg.point, 'x'), (msg.point, 'y')],
                            [(msg.header.stamp, 'sec')])
    image.write(np.array([1.5, -2.0]), np.array([7]))
    from rclpy.serialization import deserialize_message
    back = deserialize_message(image.to_bytes(), PointStamped)
    assert (back.point.x, back.point.y, back.header.stamp.sec) == (1.5, -2.0, 7)
    with pytest.raises(ValueError):
        SerializedImage(msg, [(msg.point, 'x'), (msg.point, 'x')])   # one field, two slots


@pytest.mark.parametrize('frame, child', [('world', 'com'), ('', ''), ('w', 'c'),
                                          ('odom1', 'x' * 7), ('map_with_a_long_name', 'com')])
def test_com_state_read_from_cdr_bytes_equals_the_message(frame, child):
    """The raw com_state subscription reads the same header and values as the message."""
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message
    from walking_mpc.exceptions import StateError
    from walking_mpc.nodes import msgs as conv

    rng = np.random.default_rng(len(frame) + 3 * len(child))
    for values in [rng.normal(size=4) for _ in range(5)] + [[float('nan'), 0.0, float('inf'),
                                                            -1e300]]:
        msg = Odometry()
        msg.header.frame_id, msg.child_frame_id = frame, child
        msg.header.stamp.sec, msg.header.stamp.nanosec = 1234, 999_999_999
        msg.pose.pose.position.x, msg.pose.pose.position.y = float(values[0]), float(values[1])
        msg.pose.pose.position.z = 0.26
        msg.pose.pose.orientation.w = 1.0
        msg.pose.covariance[0] = msg.twist.covariance[35] = 7.0
        msg.twist.twist.linear.x, msg.twist.twist.linear.y = float(values[2]), float(values[3])
        msg.twist.twist.angular.z = 0.5
        header, com = conv.odometry_fields(serialize_message(msg))
        assert header.frame_id == frame
        assert (header.stamp.sec, header.stamp.nanosec) == (1234, 999_999_999)
        np.testing.assert_array_equal(com, [[msg.pose.pose.position.x, msg.pose.pose.position.y],
                                            [msg.twist.twist.linear.x, msg.twist.twist.linear.y]])
        if np.all(np.isfinite(values)):
            np.testing.assert_array_equal(conv.com_from_odometry(serialize_message(msg)),
                                          conv.com_from_odometry(msg))
        else:
            with pytest.raises(StateError):
                conv.com_from_odometry(serialize_message(msg))
    with pytest.raises(StateError):
        conv.odometry_fields(serialize_message(Odometry())[:40])        # truncated


def test_readers_agree_with_the_independent_reader(config):
    """plan_from_msg, steps_from_msg, jerk_plan_from_msg and com_plan_from_msg vs msgs_oracle."""
    import math as m

    from walking_mpc.footsteps import load_plan
    from walking_mpc.mpc import WalkingMpc
    from walking_mpc.nodes import msgs as conv
    from walking_mpc.params import find_config

    mpc = WalkingMpc(config, load_plan(find_config('plans/forward.yaml'), config.gait))
    buf = conv.FootstepsBuffer(use_actual=True)
    trajectory = conv.ComTrajectoryBuffer(config.mpc.horizon_steps + 1)
    for k in range(25):
        res = mpc.step(None)
        stamp = 40 * conv.NS + k * 100_000_000
        msg = buf.fill(res.plan.footsteps, stamp, stamp - conv.seconds_to_ns(res.plan.time),
                       'world')
        rows = oracle.read_footsteps(msg)
        plan = conv.plan_from_msg(msg, config.gait)
        targets = conv.steps_from_msg(msg, 'world')
        for (side, x, y, yaw, t_ns), step, target in zip(rows, plan.steps, targets):
            assert (step.side, target.side) == (side, side)
            assert (step.x, step.y) == pytest.approx((x, y), abs=1e-12)
            assert m.cos(step.yaw - yaw) == pytest.approx(1.0, abs=1e-12)
            np.testing.assert_allclose(target.pose.translation[:2], [x, y], atol=1e-12)
            assert target.touchdown == pytest.approx(t_ns * 1e-9, abs=1e-9)
        com = oracle.read_com_trajectory(trajectory.fill(res.plan.com, stamp, 'world', 0.1, 0.26))
        jerks = conv.jerk_plan_from_msg(trajectory.msg, 'world')
        cubic = conv.com_plan_from_msg(trajectory.msg, 'world')
        for j, ((t0, _, _, a0), (t1, _, _, a1)) in enumerate(zip(com[:-1], com[1:])):
            assert jerks.times_ns[j] == t0
            np.testing.assert_allclose(jerks.jerks[j], (np.array(a1[:2]) - a0[:2])
                                       / ((t1 - t0) * 1e-9), rtol=1e-9, atol=1e-9)
            sample = cubic.sample(t0 * 1e-9)
            np.testing.assert_allclose(sample.position, com[j][1], atol=1e-9)


def test_diagnostics_written_as_cdr_read_back_as_the_message():
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.serialization import deserialize_message
    from walking_mpc.nodes.msgs.diagnostics import DiagnosticsBuffer, ERROR, OK, WARN

    buf = DiagnosticsBuffer('walking_pattern_generator: mpc')
    values = {'tick': 3, 'state': 'estimate (paired acceleration)', 'dropped.com_state': 0,
              'dropped.com_state.reason': '', 'xi_bound_l1': 'nan', 'x': 'é' * 3}
    for k, level in enumerate((OK, WARN, ERROR, OK)):
        values['tick'] = k
        values['state'] = 'x' * k
        if k == 3:                                   # another key set: rebuilt
            values = {'fallen': False, 'dropped.push': 2}
        buf.update(1_000_000_000 * k + 7, level, f'message {"." * k}', values)
        back = deserialize_message(buf.serialized(), DiagnosticArray)
        assert back == buf.msg
        assert [kv.key for kv in back.status[0].values] == list(values)
        assert back.status[0].values[0].value == str(list(values.values())[0])
        assert (back.header.stamp.sec, back.header.stamp.nanosec) == (k, 7)


@pytest.mark.parametrize('ff_mode', ['theta', 'two_theta', 'hull'])
def test_markers_draw_the_ff_region_the_qp_uses(config, ff_mode):
    """Issue 14 change 2: the ``ff_polygon`` markers are the QP's F-F polygons, per ff_mode."""
    from walking_mpc.footsteps import load_plan
    from walking_mpc.geometry import Rectangle
    from walking_mpc.mpc import WalkingMpc
    from walking_mpc.nodes import msgs as conv
    from walking_mpc.params import find_config
    from walking_mpc.supports import support_polygons

    cfg = config.replace(mpc={'ff_mode': ff_mode})
    mpc = WalkingMpc(cfg, load_plan(find_config('plans/forward.yaml'), cfg.gait))
    seen = 0
    for _ in range(30):
        res = mpc.step(None)
        win = res.plan.window
        markers = conv.markers_msg(res, cfg, 0)
        drawn = {m.id: np.array([[p.x, p.y] for p in m.points[:-1]])
                 for m in markers.markers if m.ns == 'ff_polygon'}
        ff = [j for j in range(win.N) if win.ff[j]]
        regions = support_polygons(win, cfg)     # the constraint in force (test_supports)
        expected = {j + i * win.N: polygon for j in ff for i, polygon in enumerate(regions[j])}
        assert drawn.keys() == expected.keys()
        for key, polygon in expected.items():
            np.testing.assert_allclose(drawn[key], polygon, atol=1e-12)
        seen += len(ff)
        ds = [m for m in markers.markers if m.ns == 'double_support']
        d_s = Rectangle.from_bounds(cfg.mpc.zmp_bounds).shrunk(cfg.mpc.ds_margin)
        for m in ds:
            np.testing.assert_allclose([[p.x, p.y] for p in m.points[:-1]],
                                       d_s.corners(win.centres[m.id], float(win.yaw[m.id])),
                                       atol=1e-12)
    assert seen > 0


def _halfspaces_of(polygon):
    """Rows [a, -b] of a ccw polygon's edges (a^T z <= b), computed here from its vertices."""
    P = np.asarray(polygon, dtype=float)
    edge = np.roll(P, -1, axis=0) - P
    a = np.stack([edge[:, 1], -edge[:, 0]], axis=1)
    return np.hstack([a, -np.einsum('ij,ij->i', a, P)[:, None]])


@pytest.mark.parametrize('ff_mode', ['theta', 'two_theta', 'hull'])
def test_markers_ff_region_is_the_region_the_qp_rows_allow(config, ff_mode):
    """
    Issue 14 change 2: the drawn F-F region equals the set the solved QP's rows allow for z_j.

    The QP side is read from the rows handed to the solver (l2, general rows of (18)): the rows
    whose only non-zero columns are z_j's x and y. Both regions are intersected with scipy
    (no walking_mpc geometry), then each is checked to contain the other's vertices.
    """
    from scipy.optimize import linprog
    from scipy.spatial import HalfspaceIntersection

    from walking_mpc.footsteps import load_plan
    from walking_mpc.mpc import WalkingMpc
    from walking_mpc.nodes import msgs as conv
    from walking_mpc.params import find_config
    from walking_mpc.qp.solvers import make_backend

    solved = []

    class Recording:
        def __init__(self, backend):
            self.backend = backend
            self.wants_jerk_variable = backend.wants_jerk_variable
            self.keeps_workspace = getattr(backend, 'keeps_workspace', False)

        def solve(self, qp, warm=None, change=None):
            solved.append((qp.A.copy(), qp.lo.copy(), qp.hi.copy()))
            return self.backend.solve(qp, warm=warm, change=change)

    cfg = config.replace(mpc={'ff_mode': ff_mode, 'formulation': 'l2'})
    # a turning plan: with parallel feet two_theta and hull are the same region
    mpc = WalkingMpc(cfg, load_plan(find_config('plans/turn.json'), cfg.gait),
                     backend_factory=lambda *a: Recording(make_backend(*a)))
    checked = 0
    for _ in range(60):
        solved.clear()
        res = mpc.step(None)
        win = res.plan.window
        N = win.N
        drawn = {}
        for m in conv.markers_msg(res, cfg, 0).markers:
            if m.ns == 'ff_polygon':
                drawn.setdefault(m.id % N, []).append([[p.x, p.y] for p in m.points[:-1]])
        assert sorted(drawn) == [j for j in range(N) if win.ff[j]]
        if not drawn:
            continue
        A, lo, hi = solved[-1]
        for j, polygons in drawn.items():
            others = np.ones(A.shape[1], dtype=bool)
            others[[j, N + j]] = False
            rows = (np.abs(A[:, [j, N + j]]).sum(axis=1) > 0) & \
                (np.abs(A[:, others]).sum(axis=1) == 0)
            a = A[rows][:, [j, N + j]]
            qp_hs = np.vstack([np.hstack([a[np.isfinite(hi[rows])],
                                          -hi[rows][np.isfinite(hi[rows]), None]]),
                               np.hstack([-a[np.isfinite(lo[rows])],
                                          lo[rows][np.isfinite(lo[rows]), None]])])
            drawn_hs = np.vstack([_halfspaces_of(p) for p in polygons])
            vertices = []
            for hs in (qp_hs, drawn_hs):
                norm = np.linalg.norm(hs[:, :2], axis=1)
                lp = linprog([0, 0, -1], A_ub=np.hstack([hs[:, :2], norm[:, None]]),
                             b_ub=-hs[:, 2], bounds=[(None, None)] * 2 + [(0, None)])
                assert lp.status == 0 and lp.x[2] > 1e-4       # a region with an interior
                vertices.append(HalfspaceIntersection(hs, lp.x[:2]).intersections)
            for pts, hs in ((vertices[0], drawn_hs), (vertices[1], qp_hs)):
                scale = np.linalg.norm(hs[:, :2], axis=1)
                assert np.all((pts @ hs[:, :2].T + hs[:, 2]) / scale <= 1e-9)
            checked += 1
    assert checked > 0
