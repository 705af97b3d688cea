# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The processes of ``walking-mpc blackbox`` and the relay that applies an estimate fault.

:func:`start_nodes` starts the installed nodes on a private domain, :class:`Relay` forwards the
simulator's estimates to the generator with one fault and judges the walk
(:mod:`walking_mpc.tools.blackbox`).
"""
from __future__ import annotations

import copy
import math
import os
import shutil
import subprocess
import sys
import time


FAULT_AT = 1.5          # [s] after the first generator output
RUN_FOR = 5.0           # [s] of walk observed
LOST_DISTANCE = 0.05    # [m]
CORRUPT = ('nan', 'future', 'offset', 'velocity')
CORRUPT_FOR = 0.1       # [s] corrupted estimates: every message of one generator period


def _executable(name: str, module: str) -> list[str]:
    path = shutil.which(name)
    return [path] if path else [sys.executable, '-m', module]


def _env(domain: int) -> dict:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    if os.environ.get('BLACKBOX_NODE_PYTHONPATH'):      # run another tree's nodes (before/after)
        env['PYTHONPATH'] = os.environ['BLACKBOX_NODE_PYTHONPATH']
    return env


def node_command(name: str, velocity: bool = False, sim_time: bool = False) -> list[str]:
    """Command line of one node: ``sim``, ``gen`` or ``ik``."""
    from walking_mpc.params import find_config
    clock = ['-p', 'use_sim_time:=true'] if sim_time else []
    if name == 'sim':
        return _executable('lipm_simulator', 'walking_mpc.nodes.simulator') + [
            '--ros-args', '-p', 'substeps:=10', '-r', 'com_state:=plant/com_state',
            '-r', 'zmp_measured:=plant/zmp_measured'] + clock
    if name == 'gen':
        plan = [] if velocity else ['-p', 'plan_file:=plans/forward.yaml']
        return _executable('walking_pattern_generator',
                           'walking_mpc.nodes.pattern_generator') + [
            '--ros-args', '--params-file', find_config()] + plan + clock
    return _executable('whole_body_ik', 'walking_mpc.nodes.ik') + ['--ros-args'] + clock


def start_node(name: str, domain: int, log_dir: str, velocity: bool = False,
               sim_time: bool = False, tag: str = '') -> subprocess.Popen:
    """Start one node, its output into ``log_dir/<name><tag>.log``."""
    out = open(os.path.join(log_dir, f'{name}{tag}.log'), 'w', encoding='utf-8')
    return subprocess.Popen(node_command(name, velocity, sim_time), env=_env(domain),
                            stdout=out, stderr=subprocess.STDOUT)


def start_nodes(domain: int, log_dir: str, velocity: bool = False, sim_time: bool = False,
                ik: bool = False) -> list[subprocess.Popen]:
    """Start the simulator (estimates remapped to plant/...), the generator (and the IK)."""
    names = ('sim', 'gen', 'ik') if ik else ('sim', 'gen')
    return [start_node(n, domain, log_dir, velocity, sim_time) for n in names]


def stop(procs) -> None:
    """SIGINT; a process still running 10 s later has its stacks dumped, then is killed."""
    import signal
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.send_signal(signal.SIGUSR1)       # its stacks into its log, then kill it
            time.sleep(1.0)
            p.kill()
            p.wait(timeout=5)


def hung_or_crashed(relay, procs, now: float, quiet_until: float = -math.inf) -> str:
    """
    Say whether the generator hung or a node process crashed.

    :return: 'hung' when the generator published nothing for 1 s (after ``quiet_until``, the
        fault's own silence), 'crashed' when a process died, else ''.
    """
    if now > quiet_until and relay.last_output is not None and now - relay.last_output > 1.0:
        return 'hung'
    return 'crashed' if any(p.poll() is not None for p in procs) else ''


def shut_down(ex, node, ctx, procs) -> None:
    """Shut the relay's executor, node and context down, then stop the node processes."""
    import rclpy
    ex.shutdown(timeout_sec=1.0)
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)
    stop(procs)


def com_off_plant(plant: list, msg) -> str:
    """
    Why a generator ``com`` shows the walk lost: more than LOST_DISTANCE from the plant.

    :param plant: (stamp [s], x, y) of the plant states seen.
    :return: The reason, or '' (no plant state of that time, or near it).
    """
    t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
    near = [p for p in plant if abs(p[0] - t) <= 0.0051]
    if not near:
        return ''
    _, x, y = min(near, key=lambda p: abs(p[0] - t))
    p = msg.pose.pose.position
    d = math.hypot(p.x - x, p.y - y)
    return f'generator com {d:.3f} m from the plant' if d > LOST_DISTANCE else ''


def status_lost(status, values: dict) -> str:
    """Why a /diagnostics status shows the walk lost (plant fallen, generator diverging), or ''."""
    if 'plant' in status.name and values.get('fallen') == 'True':
        return 'the plant fell'
    if 'mpc' in status.name and values.get('diverging') == 'True':
        return 'generator reports diverging'
    return ''


class Relay:
    """The estimator link: plant/* -> com_state, zmp_measured, with one fault; a monitor."""

    def __init__(self, node, fault):
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import PointStamped
        from nav_msgs.msg import Odometry
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

        self.node = node
        self.fault = fault
        self.start: float | None = None         # monotonic time of the first generator output
        self.count = {'com': 0, 'zmp': 0}
        self.delayed: list = []
        self.plant: list = []                   # (stamp [s], x, y)
        self.lost = ''
        self.reported = False
        self.last_output = None
        self.injected = False
        self.fallen = False
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50,
                         reliability=ReliabilityPolicy.RELIABLE)
        self.pub = {'com': node.create_publisher(Odometry, 'com_state', qos),
                    'zmp': node.create_publisher(PointStamped, 'zmp_measured', qos)}
        node.create_subscription(Odometry, 'plant/com_state',
                                 lambda m: self.forward('com', m), qos)
        node.create_subscription(PointStamped, 'plant/zmp_measured',
                                 lambda m: self.forward('zmp', m), qos)
        node.create_subscription(Odometry, 'com', self.on_com, qos)
        node.create_subscription(DiagnosticArray, '/diagnostics', self.on_diagnostics, qos)

    def active(self) -> bool:
        return self.start is not None and time.monotonic() - self.start >= FAULT_AT

    def forward(self, topic: str, msg) -> None:
        if topic == 'com':
            p = msg.pose.pose.position
            self.plant.append((msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, p.x, p.y))
            self.plant = self.plant[-300:]
        f = self.fault
        if f is None or not self.active() or f[0] not in (topic, 'both'):
            self.pub[topic].publish(msg)
            return
        _, kind, arg = f
        n = self.count[topic]
        over = (n >= arg if kind == 'drop' else
                kind in CORRUPT and time.monotonic() - self.start >= FAULT_AT + CORRUPT_FOR)
        if over:
            self.pub[topic].publish(msg)      # the fault is over
            return
        self.count[topic] += 1
        self.injected = True
        if kind == 'drop':
            return
        if kind == 'drop_for':
            if time.monotonic() - self.start < FAULT_AT + arg:
                return
            self.pub[topic].publish(msg)
            return
        if kind == 'thin':
            if n % int(100 / arg) == 0:
                self.pub[topic].publish(msg)
            return
        msg = copy.deepcopy(msg)
        if kind == 'delay':
            self.delayed.append((time.monotonic() + arg, topic, msg))
            return
        if kind == 'nan':
            msg.point.x = float('nan')
        elif kind == 'future':
            msg.header.stamp.sec += int(arg) if arg >= 1 else 0
            msg.header.stamp.nanosec += int((arg % 1) * 1e9)
            if msg.header.stamp.nanosec >= 1_000_000_000:
                msg.header.stamp.sec += 1
                msg.header.stamp.nanosec -= 1_000_000_000
        elif kind == 'offset':
            if topic == 'com':
                msg.pose.pose.position.y += arg
            else:
                msg.point.y += arg
        elif kind == 'velocity':
            msg.twist.twist.linear.y += arg
        self.pub[topic].publish(msg)

    def flush(self) -> None:
        now = time.monotonic()
        due = [d for d in self.delayed if d[0] <= now]
        self.delayed = [d for d in self.delayed if d[0] > now]
        for _, topic, msg in due:
            self.pub[topic].publish(msg)

    def on_com(self, msg) -> None:
        if self.start is None:
            self.start = time.monotonic()
        self.last_output = time.monotonic()
        if not self.lost:
            self.lost = com_off_plant(self.plant, msg)

    def on_diagnostics(self, msg) -> None:
        for st in msg.status:
            values = {kv.key: kv.value for kv in st.values}
            if not self.lost:
                self.lost = status_lost(st, values)
            if 'mpc' in st.name:
                if self.injected and (ord(st.level) > 0 or any(
                        int(values.get(k, '0')) > 0 for k in (
                            'dropped.com_state', 'dropped.zmp_measured', 'estimate.rejected',
                            'estimate.blended'))):
                    self.reported = True
