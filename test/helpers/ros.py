# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
ROS test helpers: bounded spinning, simulated time, publisher captures, message builders.

Every ROS import is inside a function, so that importing this module (``conftest.py`` does)
never imports ``rclpy`` in a core test. Stamps are built here from integers, independently of
:mod:`walking_mpc.nodes.msgs`, the code under test.
"""
import copy
import itertools
import os
import time

from helpers.core import C_Z

NS = 1_000_000_000
SIM_START_NS = 2_000_000 * NS   # simulated ROS time of clock-driven tests (23 days)

_COUNTER = itertools.count()


def next_domain_id() -> int:
    """
    Return a DDS domain id in 1..230 unique to this test within the process.

    :return: The domain id; it also differs between concurrent pytest processes (pid based).
    """
    return (os.getpid() * 37 + next(_COUNTER)) % 230 + 1


def spin_until(executor, predicate, timeout: float = 5.0, period: float = 0.01) -> bool:
    """
    Spin ``executor`` in bounded ``spin_once`` steps until ``predicate()`` holds.

    :param executor: An rclpy executor with the nodes added.
    :param predicate: Callable returning a truthy value when done.
    :param timeout: Deadline on the monotonic clock [s].
    :param period: Upper bound of one ``spin_once`` wait [s].
    :return: Whether the predicate held before the deadline.
    """
    deadline = time.monotonic() + timeout
    while True:
        if predicate():
            return True
        remaining = deadline - time.monotonic()
        if remaining <= 0.0:
            return bool(predicate())
        executor.spin_once(timeout_sec=min(period, remaining))


# ------------------------------------------------------------------------- simulated time
def use_sim_time(node, t_ns: int = SIM_START_NS) -> None:
    """Switch a node to simulated ROS time (``use_sim_time``) and set it to ``t_ns``."""
    from rclpy.parameter import Parameter
    from rclpy.time import Time

    clock = node.get_clock()
    if not clock.ros_time_is_active:
        node.set_parameters([Parameter('use_sim_time', value=True)])
    clock.set_ros_time_override(Time(nanoseconds=int(t_ns)))


def set_time(node, t_ns: int) -> None:
    """Set the node's simulated ROS time (the node runs with ``use_sim_time``)."""
    from rclpy.time import Time
    node.get_clock().set_ros_time_override(Time(nanoseconds=int(t_ns)))


def tick(node, periods: int = 1) -> None:
    """
    Advance a node's simulated ROS time by ``periods`` timer periods, then run its tick.

    Clock-driven nodes (the generator takes its sample index from ROS time) are ticked as
    their timer would: once per period of simulated time, whatever the wall clock does.
    """
    from rclpy.time import Time

    clock = node.get_clock()
    if not clock.ros_time_is_active:
        use_sim_time(node)
    mpc = getattr(node, 'mpc', None)
    period_ns = (int(round(mpc.T * 1e9)) if mpc is not None else node.tick_timer.timer_period_ns)
    t = clock.now().nanoseconds + periods * period_ns
    clock.set_ros_time_override(Time(nanoseconds=t))
    node.on_tick()


class SimClock:
    """
    A ``/clock`` publisher (:attr:`publisher`): simulated ROS time that the test advances.

    The nodes must run with ``use_sim_time``. :meth:`advance` publishes each step of time,
    waits (spinning, bounded) until every node's clock has it, then spins a few more times
    so that the timers due and the messages they publish are processed. Rates, stamps and
    durations seen by the nodes then do not depend on how busy the CPU is.
    """

    def __init__(self, ctx, executor, nodes, t0_ns: int = SIM_START_NS):
        from rclpy.node import Node
        from rosgraph_msgs.msg import Clock

        self.executor = executor
        self.nodes = list(nodes)
        self.node = Node('sim_clock', context=ctx)
        self.publisher = self.node.create_publisher(Clock, '/clock', 10)
        self._msg = Clock()
        executor.add_node(self.node)
        self.now_ns = int(t0_ns)
        pub = self.publisher
        assert spin_until(executor, lambda: pub.get_subscription_count() >= len(self.nodes),
                          10.0), 'the nodes do not subscribe to /clock (use_sim_time?)'
        self._publish_until_seen(self.now_ns)

    def _publish_until_seen(self, t_ns: int) -> None:
        self._msg.clock.sec, self._msg.clock.nanosec = divmod(t_ns, NS)

        def seen():
            self.publisher.publish(self._msg)
            return all(n.get_clock().now().nanoseconds >= t_ns for n in self.nodes)

        assert spin_until(self.executor, seen, 10.0), f'/clock {t_ns} ns not received'

    def advance(self, seconds: float, step: float = 0.005, predicate=None, spins: int = 4):
        """
        Advance simulated time by ``seconds`` in ``step`` increments.

        :param predicate: Stop early once it holds (checked after each step).
        :return: Whether ``predicate`` held (True without a predicate).
        """
        end = self.now_ns + int(round(seconds * 1e9))
        step_ns = int(round(step * 1e9))
        while self.now_ns < end:
            self.now_ns = min(self.now_ns + step_ns, end)
            self._publish_until_seen(self.now_ns)
            for _ in range(spins):
                self.executor.spin_once(timeout_sec=0.0)
            if predicate is not None and predicate():
                return True
        return predicate is None or bool(predicate())

    def close(self) -> None:
        """Remove and destroy the clock node."""
        self.executor.remove_node(self.node)
        self.node.destroy_node()


# ------------------------------------------------------------------------------ captures
class Capture:
    """
    Stands in for a publisher: keeps deep copies of what is published (bytes deserialized).

    :param subscriptions: What ``get_subscription_count`` answers (the generator builds its
        markers only for a subscriber).
    """

    def __init__(self, subscriptions: int = 0, msg_type=None):
        self.msgs = []
        self.subscriptions = subscriptions
        self.msg_type = msg_type
        self.serialized = 0             # messages published as CDR bytes (the byte path)

    def publish(self, msg):
        """Keep a copy; serialized bytes are deserialized by rclpy (they must be valid)."""
        if isinstance(msg, (bytes, bytearray)):
            from rclpy.serialization import deserialize_message
            assert self.msg_type is not None, 'a capture of serialized messages needs its type'
            self.serialized += 1
            self.msgs.append(deserialize_message(bytes(msg), self.msg_type))
        else:
            self.msgs.append(copy.deepcopy(msg))

    def get_subscription_count(self):
        return self.subscriptions

    @property
    def count(self) -> int:
        """Messages published so far."""
        return len(self.msgs)

    @property
    def last(self):
        """The last message published, None before the first."""
        return self.msgs[-1] if self.msgs else None


#: The generator's outputs and the attributes holding their publishers.
GENERATOR_PUBLISHERS = {
    'zmp': '_zmp_pub', 'zmp_preview': '_preview_pub', 'com': '_com_pub',
    'com_trajectory': '_trajectory_pub', 'footsteps/ref': '_ref_pub',
    'footsteps/actual': '_actual_pub', 'markers': '_markers_pub',
    '/diagnostics': '_diagnostics_pub'}


def capture_publishers(node, subscriptions: int = 1) -> dict:
    """
    Replace the generator's publishers by captures.

    A node with an ``outputs`` mapping (``{topic: publisher}``) has its entries swapped;
    otherwise the publisher attributes of :data:`GENERATOR_PUBLISHERS` are.

    :param node: The pattern generator.
    :param subscriptions: Subscriber count each capture reports.
    :return: ``{topic: Capture}``.
    """
    outputs = getattr(node, 'outputs', None)
    if isinstance(outputs, dict):
        caps = {topic: Capture(subscriptions, getattr(pub, 'msg_type', None))
                for topic, pub in outputs.items()}
        outputs.update(caps)
        return caps
    caps = {}
    for topic, attr in GENERATOR_PUBLISHERS.items():
        caps[topic] = Capture(subscriptions)
        setattr(node, attr, caps[topic])
    return caps


capture = capture_publishers


# ----------------------------------------------------------------------------- generator
def make_generator(ctx, overrides=(), plan=None, clock=False, capture=False,
                   subscriptions=1):
    """
    Build the generator from the production parameter file, open loop from start-up.

    :param ctx: The test's private context.
    :param overrides: ``rclpy.parameter.Parameter`` overrides; ``wait_for_estimate`` is false
        unless given.
    :param plan: ``plan_file`` to walk (``'plans/forward.yaml'``); None or ``''``: stand.
    :param clock: Follow a :class:`SimClock` (``use_sim_time`` from start-up); otherwise the
        node is switched to simulated time set by :func:`tick`, unless ``use_sim_time`` is
        among the overrides.
    :param capture: Replace the publishers by captures, kept as ``node.caps``
        (``{topic: Capture}``).
    :param subscriptions: Subscriber count the captures report.
    :return: The node.
    """
    from rclpy.parameter import Parameter
    from walking_mpc.nodes.pattern_generator import PatternGenerator
    from walking_mpc.params import find_config

    overrides = list(overrides)
    names = {p.name for p in overrides}
    if plan:
        overrides.append(Parameter('plan_file', value=plan))
    if 'wait_for_estimate' not in names:
        overrides.append(Parameter('wait_for_estimate', value=False))
    if clock:
        overrides.append(Parameter('use_sim_time', value=True))
    node = PatternGenerator(context=ctx, cli_args=['--ros-args', '--params-file', find_config()],
                            parameter_overrides=overrides)
    if not clock and 'use_sim_time' not in names:
        use_sim_time(node)      # ticks follow a simulated clock (tick())
    if capture:
        node.caps = capture_publishers(node, subscriptions)
    return node


# ------------------------------------------------------------------------------ messages
def now_ns(node) -> int:
    """Return the node's ROS time [ns]."""
    return node.get_clock().now().nanoseconds


def stamp(t_ns: int):
    """Return a ``builtin_interfaces/Time`` of ``t_ns`` nanoseconds."""
    from builtin_interfaces.msg import Time
    sec, nanosec = divmod(int(t_ns), NS)
    return Time(sec=sec, nanosec=nanosec)


def stamp_ns(msg) -> int:
    """Return a stamped message's header stamp [ns]."""
    return msg.header.stamp.sec * NS + msg.header.stamp.nanosec


def stamp_s(msg) -> float:
    """Return a stamped message's header stamp [s]."""
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def odometry_msg(pos, vel, t_ns: int, frame: str = 'world'):
    """
    Build a ``com_state``: CoM position and velocity (x, y) at height ``C_Z``, at ``t_ns``.

    :param pos: (x, y) [m].
    :param vel: (x', y') [m/s].
    :return: ``nav_msgs/Odometry``.
    """
    from nav_msgs.msg import Odometry
    msg = Odometry()
    msg.header.frame_id = frame
    msg.header.stamp = stamp(t_ns)
    msg.pose.pose.position.x, msg.pose.pose.position.y = (float(v) for v in pos)
    msg.pose.pose.position.z = C_Z
    msg.pose.pose.orientation.w = 1.0
    msg.twist.twist.linear.x, msg.twist.twist.linear.y = (float(v) for v in vel)
    return msg


def odometry(node, pos, vel, stamp=None, frame='world'):
    """Build a ``com_state`` for ``node``, stamped ``stamp`` [ns] or the node's now."""
    return odometry_msg(pos, vel, now_ns(node) if stamp is None else stamp, frame)


def estimate(node, offset=(0.0, 0.0)):
    """Build a com_state: the generator's prediction for now plus ``offset``, stamped now."""
    c = node.mpc.state_at((now_ns(node) - node.epoch_ns) * 1e-9)
    return odometry(node, (c[0, 0] + offset[0], c[0, 1] + offset[1]), c[1])


def point_msg(xy, t_ns: int, frame: str = 'world'):
    """Build a ``geometry_msgs/PointStamped`` at (x, y), stamped ``t_ns``."""
    from geometry_msgs.msg import PointStamped
    msg = PointStamped()
    msg.header.frame_id = frame
    msg.header.stamp = stamp(t_ns)
    msg.point.x, msg.point.y = (float(v) for v in xy)
    return msg


def zmp_point(node, xy, stamp=None, frame='world'):
    """Build a ``zmp_measured`` for ``node``, stamped ``stamp`` [ns] or the node's now."""
    return point_msg(xy, now_ns(node) if stamp is None else stamp, frame)


def twist(vx, vy=0.0, wz=0.0):
    """Build a ``cmd_vel``: forward, lateral [m/s] and yaw rate [rad/s]."""
    from geometry_msgs.msg import Twist
    msg = Twist()
    msg.linear.x, msg.linear.y, msg.angular.z = vx, vy, wz
    return msg


def diag_values(array):
    """Return the first status of a ``DiagnosticArray`` and its ``{key: value}``."""
    status = array.status[0]
    return status, {kv.key: kv.value for kv in status.values}


# ---------------------------------------------------------------------------- parameters
def declare_config(node, groups=None) -> list:
    """
    Declare every field of the given groups of ``WalkingConfig`` as ``group.field`` parameters.

    :param node: An ``rclpy.node.Node``.
    :param groups: Group names; default all.
    :return: The declared names.
    """
    from walking_mpc.nodes import ros_params
    return ros_params.declare_specs(node, _config_specs(groups))


def read_config(node, groups=None):
    """
    Build the validated ``WalkingConfig`` from the node's ``group.field`` parameters.

    :param node: The node :func:`declare_config` ran on.
    :param groups: The groups to read (the others take their defaults); default all.
    :return: The configuration.
    :raises ConfigError: If a value breaks a dataclass or cross-group rule.
    """
    from walking_mpc.nodes import ros_params
    from walking_mpc.params import WalkingConfig
    return WalkingConfig.from_flat(ros_params.read_values(node, _config_specs(groups)))


def _config_specs(groups):
    from walking_mpc.nodes import ros_params
    from walking_mpc.params import WalkingConfig
    return ros_params.config_specs(WalkingConfig.GROUPS if groups is None else groups)


def wait_queued(node, topic: str, timeout: float = 5.0) -> bool:
    """
    Wait (bounded) until a polled input of ``node`` has a message queued, without taking it.

    The generator takes its inputs at the tick (``nodes/polled.py``); a test that published one
    over DDS waits here for the middleware to have it, then ticks.

    :param node: A node with ``_polled`` = ``[(subscription, handler, depth)]``.
    :param topic: The input topic (relative name).
    :param timeout: Longest wait [s].
    :return: Whether a message is queued.
    """
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

    sub = next(s for s, _, _ in node._polled if s.topic_name.rsplit('/', 1)[-1] == topic)
    wait_set = _rclpy.WaitSet(1, 0, 0, 0, 0, 0, node.context.handle)
    wait_set.clear_entities()
    with sub.handle:
        wait_set.add_subscription(sub.handle)
        wait_set.wait(int(timeout * 1e9))
        return sub.handle.pointer in wait_set.get_ready_entities('subscription')
