# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The process faults of ``walking-mpc blackbox --process`` (issue 21).

See :mod:`walking_mpc.tools.blackbox`.

A process killed and restarted or stopped, ROS time jumping: :func:`run_process_case` runs one,
:func:`run_process` each of :data:`PROCESS_FAULTS`.
"""
from __future__ import annotations

import os
import time

from walking_mpc.tools.domain import ros_domain_id
from walking_mpc.tools.blackbox_relay import FAULT_AT, hung_or_crashed, Relay, shut_down, \
    start_node, start_nodes

# name: (what, target process, argument) -- see ProcessFault
PROCESS_FAULTS = {
    'kill_restart_gen': ('kill_restart', 'gen', 0.0),
    'stop_gen_2s': ('stop', 'gen', 2.0),
    'stop_sim_2s': ('stop', 'sim', 2.0),
    'stop_ik_0.5s': ('stop', 'ik', 0.5),
    'clock_jump_5s': ('clock_jump', None, 5.0),
    'clock_reset_0': ('clock_reset', None, 0.0),
}


PROCESS_OBSERVE = 4.0   # [s] observed after the fault is over (after the first new output)
RESUME_WINDOW = 2.5     # [s] the plant must walk on within the last this many seconds...
RESUME_DISTANCE = 0.05  # [m] ... by this much
CLOCK_START = 100.0     # [s] simulated time of the relay's first /clock
REPORT_WORDS = ('stale', 'stall', 'jumped', 'time jump')


class ProcessRelay(Relay):
    """The relay of the process faults: also cmd_vel, /clock, the plant's path, the joints."""

    def __init__(self, node, sim_time: bool):
        super().__init__(node, None)
        from geometry_msgs.msg import Twist
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState
        self.sim_time = sim_time
        self.clock_offset = CLOCK_START - time.monotonic()     # sim time = wall + offset
        self.fault_at: float | None = None      # monotonic time of the injection
        self.path: list = []                    # (monotonic, x) of the plant
        self.words: list = []                   # reporting status messages after the fault
        self.joints = None
        self.steps: list = []                   # (monotonic, largest joint step [rad])
        self.cmd = Twist()
        self.cmd.linear.x = 0.08
        self.cmd_pub = node.create_publisher(Twist, 'cmd_vel', 10)
        self.clock_pub = node.create_publisher(Clock, '/clock', 10) if sim_time else None
        self._clock_msg = Clock()
        node.create_subscription(JointState, 'joint_targets', self.on_joints, 200)
        node.create_timer(0.1, lambda: self.cmd_pub.publish(self.cmd))
        if sim_time:
            node.create_timer(0.01, self.publish_clock)
            self.publish_clock()

    def now(self) -> float:
        """Return the simulated time [s] of the relay's /clock."""
        return max(time.monotonic() + self.clock_offset, 1e-3)

    def publish_clock(self) -> None:
        t_ns = int(self.now() * 1e9)
        self._clock_msg.clock.sec, self._clock_msg.clock.nanosec = divmod(t_ns, 10 ** 9)
        self.clock_pub.publish(self._clock_msg)

    def forward(self, topic: str, msg) -> None:
        if topic == 'com':
            self.path.append((time.monotonic(), msg.pose.pose.position.x))
            self.path = self.path[-3000:]
        super().forward(topic, msg)

    def on_joints(self, msg) -> None:
        """Largest joint step between consecutive targets (stamps 1 tick apart, or a stall)."""
        import numpy as np
        q = np.asarray(msg.position, dtype=float)
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        if self.joints is not None and len(q) == len(self.joints[1]):
            gap = t - self.joints[0]
            # a gap of 1.5..5 ticks is a message this relay missed (not one step): skipped
            if gap <= 0.015 or gap >= 0.05:
                d = np.abs(q - self.joints[1])
                i = int(np.argmax(d))
                self.steps.append((time.monotonic(), float(d[i]),
                                   msg.name[i] if msg.name else i))
        self.joints = (t, q)

    def on_diagnostics(self, msg) -> None:
        super().on_diagnostics(msg)
        if self.fault_at is None:
            return
        for st in msg.status:
            if ord(st.level) > 0 and any(w in st.message for w in REPORT_WORDS):
                self.words.append(f'{st.name}: {st.message}')

    def resumed(self) -> float:
        """How far [m] the plant walked in the last ``RESUME_WINDOW`` seconds."""
        if not self.path:
            return 0.0
        end = self.path[-1][0]
        xs = [x for t, x in self.path if t >= end - RESUME_WINDOW]
        return max(xs) - min(xs)


def run_process_case(name: str, fault, log_dir: str) -> dict:
    """One fresh start of the nodes (velocity mode) and one process fault."""
    import signal

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    kind, target, arg = fault
    sim_time = kind.startswith('clock')
    ik = target == 'ik'
    domain = ros_domain_id()
    os.makedirs(log_dir, exist_ok=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('blackbox_relay', context=ctx)
    relay = ProcessRelay(node, sim_time)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    procs = start_nodes(domain, log_dir, velocity=True, sim_time=sim_time, ik=ik)
    names = ['sim', 'gen', 'ik'][:len(procs)]
    result = {'case': name, 'crashed': False, 'hung': False, 'restart_to_output': None,
              'joint_step_before': None, 'joint_step_after': None, 'lost': False, 'why': '',
              'clear_error': False, 'reports': [], 'exit_codes': []}
    spin = lambda dt: (ex.spin_once(timeout_sec=dt), relay.flush())     # noqa: E731
    try:
        deadline = time.monotonic() + 60.0          # start-up (imports) included
        while relay.start is None and time.monotonic() < deadline:
            spin(0.01)
        if ik:      # the IK's start-up is slower: its joint targets before the fault
            while not relay.steps and time.monotonic() < deadline:
                spin(0.01)
            relay.start = time.monotonic()      # the fault 1.5 s into the IK's output
        if relay.start is None or (ik and not relay.steps):
            result['hung'] = True
            return result
        start = time.monotonic()
        while time.monotonic() - start < FAULT_AT:
            spin(0.005)
        relay.fault_at = time.monotonic()
        proc = procs[names.index(target)] if target else None
        quiet_until = relay.fault_at + arg + 1.0
        if kind == 'kill_restart':
            proc.send_signal(signal.SIGKILL)
            proc.wait(timeout=10)
            t_exec = time.monotonic()
            procs[1] = start_node('gen', domain, log_dir, velocity=True, tag='_restarted')
            while time.monotonic() - t_exec < 0.2:     # the old process's last messages
                spin(0.005)
            relay.last_output = None
            while relay.last_output is None and time.monotonic() - t_exec < 30.0:
                spin(0.005)
            if relay.last_output is None:
                result['hung'] = True
                return result
            result['restart_to_output'] = relay.last_output - t_exec
            quiet_until = time.monotonic()
        elif kind == 'stop':
            proc.send_signal(signal.SIGSTOP)
            try:
                while time.monotonic() - relay.fault_at < arg:
                    spin(0.005)
            finally:
                proc.send_signal(signal.SIGCONT)
        elif kind == 'clock_jump':
            relay.clock_offset += arg
        elif kind == 'clock_reset':
            relay.clock_offset = -time.monotonic()
        end = max(time.monotonic(), quiet_until - 1.0) + PROCESS_OBSERVE
        while time.monotonic() < end:
            spin(0.005)
            verdict = hung_or_crashed(relay, procs, time.monotonic(), quiet_until)
            if verdict:
                result[verdict] = True
                break
    finally:
        shut_down(ex, node, ctx, procs)
        if ik and relay.fault_at is not None:
            before = [(d, j) for t, d, j in relay.steps    # the last second of walking
                      if relay.fault_at - 1.0 <= t < relay.fault_at]
            after = [(d, j) for t, d, j in relay.steps if t >= relay.fault_at]
            if before:
                result['joint_step_before'], result['joint_before'] = max(before)
            if after:
                result['joint_step_after'], result['joint_after'] = max(after)
    walked = relay.resumed()
    if not relay.lost and walked < RESUME_DISTANCE and not result['hung']:
        relay.lost = f'the walk did not resume ({walked:.3f} m in the last {RESUME_WINDOW} s)'
    result.update({'lost': bool(relay.lost), 'why': relay.lost,
                   'clear_error': bool(relay.words), 'reports': sorted(set(relay.words))[:6],
                   'exit_codes': [p.returncode for p in procs]})
    return result


def run_process(repeats: int = 3, log=print, out_dir: str = 'blackbox_logs',
                only=None) -> list[dict]:
    """Each process fault of :data:`PROCESS_FAULTS` ``repeats`` times."""
    rows = []
    cases = [(k, v) for k, v in PROCESS_FAULTS.items() if not only or k in only]
    for r in range(repeats):
        for name, fault in cases:
            row = run_process_case(name, fault, os.path.join(out_dir, f'{name}_{r}'))
            rows.append(row)
            extra = ''
            if row['restart_to_output'] is not None:
                extra += f" restart->output {row['restart_to_output']:.2f} s"
            if row['joint_step_after'] is not None:
                extra += (f" joint step before {row['joint_step_before']:.4f} after "
                          f"{row['joint_step_after']:.4f} rad")
            log(f"{name:16s} lost={row['lost']!s:5s} crashed={row['crashed']!s:5s} "
                f"hung={row['hung']!s:5s} reported={row['clear_error']}{extra}  {row['why']}")
    return rows
