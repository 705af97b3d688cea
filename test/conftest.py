"""
Shared pytest fixtures: a private rclpy context per test, its executor, bounded spinning.

Every test gets its own ``rclpy.Context`` on a test-unique DDS domain id (1..230, derived from
the process id and a per-process counter), and discovery is limited to this machine, so tests
never hear each other nor the network. The ROS imports stay inside the fixtures: core tests that
never request them never import ``rclpy``.
"""
import itertools
import os
import time

import pytest

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['MPLBACKEND'] = 'Agg'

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


@pytest.fixture
def domain_id() -> int:
    """Return a fresh test-unique DDS domain id."""
    return next_domain_id()


@pytest.fixture
def ros_context(domain_id):
    """Yield a private, initialised ``rclpy.Context`` on a test-unique domain; shut it down."""
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain_id)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


@pytest.fixture
def executor(ros_context):
    """Yield a ``SingleThreadedExecutor`` bound to the private context; shut it down."""
    from rclpy.executors import SingleThreadedExecutor

    ex = SingleThreadedExecutor(context=ros_context)
    try:
        yield ex
    finally:
        ex.shutdown(timeout_sec=1.0)


@pytest.fixture(name='spin_until')
def spin_until_fixture():
    """Return :func:`spin_until`, for tests that prefer a fixture to an import."""
    return spin_until


def stop_process(proc) -> None:
    """Stop a node started as a subprocess: SIGINT (its clean shutdown), then kill after 10 s."""
    import signal
    import subprocess
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)


SIM_START_NS = 2_000_000 * 1_000_000_000   # simulated ROS time of clock-driven tests (23 days)


def use_sim_time(node, t_ns: int = SIM_START_NS) -> None:
    """Switch a node to simulated ROS time (``use_sim_time``) and set it to ``t_ns``."""
    from rclpy.parameter import Parameter
    from rclpy.time import Time

    clock = node.get_clock()
    if not clock.ros_time_is_active:
        node.set_parameters([Parameter('use_sim_time', value=True)])
    clock.set_ros_time_override(Time(nanoseconds=int(t_ns)))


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
    period_ns = (int(round(mpc.T * 1e9)) if mpc is not None else node._timer.timer_period_ns)
    t = clock.now().nanoseconds + periods * period_ns
    clock.set_ros_time_override(Time(nanoseconds=t))
    node._on_tick()


class SimClock:
    """
    A ``/clock`` publisher: simulated ROS time that the test advances, never the wall clock.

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
        self._pub = self.node.create_publisher(Clock, '/clock', 10)
        self._msg = Clock()
        executor.add_node(self.node)
        self.now_ns = int(t0_ns)
        assert spin_until(executor, lambda: self._pub.get_subscription_count() >= len(self.nodes),
                          10.0), 'the nodes do not subscribe to /clock (use_sim_time?)'
        self._publish_until_seen(self.now_ns)

    def _publish_until_seen(self, t_ns: int) -> None:
        self._msg.clock.sec, self._msg.clock.nanosec = divmod(t_ns, 1_000_000_000)

        def seen():
            self._pub.publish(self._msg)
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
