# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Shared pytest fixtures: a private rclpy context per test, its executor, bounded spinning.

Every test gets its own ``rclpy.Context`` on a test-unique DDS domain id (1..230, derived from
the process id and a per-process counter), and discovery is limited to this machine, so tests
never hear each other nor the network. The ROS imports stay inside the fixtures: core tests that
never request them never import ``rclpy``. The helper functions live in :mod:`helpers`; the
names below are re-exported for the tests that import them from here.
"""
import os

import pytest

from helpers.process import stop_process
from helpers.ros import next_domain_id, SIM_START_NS, SimClock, spin_until, tick, use_sim_time

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['MPLBACKEND'] = 'Agg'

__all__ = ['next_domain_id', 'SIM_START_NS', 'SimClock', 'spin_until', 'stop_process', 'tick',
           'use_sim_time']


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


@pytest.fixture(scope='session')
def nao_types():
    """
    The nao_lola and biped_interfaces message types (installed, or built into the user cache).

    The first run on a machine builds them with colcon (about 95 s on a loaded 2 vCPU machine,
    ``walking-mpc interfaces build``); later runs find the cache.
    """
    from walking_mpc.nodes.msgs.nao import types
    return types(build_missing=True)
