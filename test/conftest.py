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
