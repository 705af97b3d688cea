# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Input faults of issue 21 on the installed nodes, as separate processes (wall time).

Each case starts fresh ``lipm_simulator`` and ``walking_pattern_generator`` processes (a
private DDS domain on this host) and a probe in this process that subscribes to the
generator's ``com`` and every ``/diagnostics``, publishes the fault and measures:

* ``estimator_1khz``: the simulator at 100 substeps (``com_state`` and ``zmp_measured`` at
  1 kHz) while the generator walks ``plans/forward.yaml``;
* ``quiet``: the same at 10 substeps (100 Hz), the reference;
* ``stall``: walking on a ``cmd_vel`` stream (10 Hz), the generator stopped (SIGSTOP) for 1 s;
* ``flood``: on the ``cmd_vel`` stream, a flood of stale ``com_state`` (stamped 1 s ago);
* ``oversized``: a ``footsteps`` message with 10^6 joint names;
* ``cmd_vel_huge``: one ``cmd_vel`` of 1e3 m/s and 1e3 rad/s in the stream;
* ``plan_during_cmd_vel``: a footstep plan published while ``cmd_vel`` streams;
* ``param_change``: ``estimator.innovation_position:=10`` and ``cmd_vel_timeout:=0`` set
  over the parameter service.

Per case: walk lost (the plant fell, ``diverging``, or the generator's ``com`` more than 5 cm
from the plant), crashed (a process died), hung (no ``com`` for 1 s beyond a stall), the
generator's CPU (user + system time over the observed wall time), its RSS before and after
the fault, the largest interval between two ``com`` (wall), ``late_ticks`` of the ticks,
spurious ``cmd_vel`` timeouts (a stream that never stopped), and whether the fault was
reported (a ``/diagnostics`` status of the generator above OK whose message names it).

Run: ``python3 -m walking_mpc.tools.faults [--cases ...] [--json out.json]``.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time

from walking_mpc.tools.blackbox_relay import com_off_plant, status_lost
from walking_mpc.tools.domain import ros_domain_id

RUN_FOR = 10.0          # [s] observed after the first generator output
FAULT_AT = 3.0          # [s] after the first generator output
CASES = ('quiet', 'estimator_1khz', 'stall', 'flood', 'oversized', 'cmd_vel_huge',
         'plan_during_cmd_vel', 'param_change')
VELOCITY_CASES = ('stall', 'flood', 'cmd_vel_huge', 'plan_during_cmd_vel', 'param_change')
#: Words of the generator's /diagnostics message that report each fault.
REPORTED_BY = {'stall': 'stall', 'flood': 'dropped.com_state', 'oversized': 'dropped.footsteps',
               'cmd_vel_huge': 'dropped.cmd_vel', 'plan_during_cmd_vel': 'dropped.footsteps',
               'param_change': 'safety parameters changed'}


def _executable(name: str, module: str) -> list[str]:
    path = shutil.which(name)
    return [path] if path else [sys.executable, '-m', module]


def proc_cpu_s(pid: int) -> float:
    """User + system CPU time [s] of a process (``/proc/<pid>/stat``)."""
    with open(f'/proc/{pid}/stat', encoding='ascii') as fh:
        fields = fh.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def proc_rss_mib(pid: int) -> float:
    """Resident set size [MiB] of a process (``VmRSS``)."""
    with open(f'/proc/{pid}/status', encoding='ascii') as fh:
        for line in fh:
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    return float('nan')


def start_nodes(case: str, domain: int, log_dir: str) -> dict:
    """Start the simulator (1 kHz for ``estimator_1khz``, else 100 Hz) and the generator."""
    from walking_mpc.params import find_config
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    substeps = 100 if case == 'estimator_1khz' else 10
    sim = _executable('lipm_simulator', 'walking_mpc.nodes.simulator') + [
        '--ros-args', '-p', f'substeps:={substeps}']
    gen = _executable('walking_pattern_generator', 'walking_mpc.nodes.pattern_generator') + [
        '--ros-args', '--params-file', find_config()]
    if case not in VELOCITY_CASES:
        gen += ['-p', 'plan_file:=plans/forward.yaml']
    os.makedirs(log_dir, exist_ok=True)
    procs = {}
    for name, cmd in (('sim', sim), ('gen', gen)):
        out = open(os.path.join(log_dir, f'{name}.log'), 'w', encoding='utf-8')
        procs[name] = subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT)
    return procs


def stop(procs) -> None:
    """SIGCONT (after a stall), SIGINT, then kill what is left 10 s later."""
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGCONT)
            p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=5)


class Probe:
    """Watches the generator and the plant; publishes the faults."""

    def __init__(self, node, case: str):
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import Odometry
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from trajectory_msgs.msg import MultiDOFJointTrajectory

        self.node, self.case = node, case
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50,
                         reliability=ReliabilityPolicy.RELIABLE)
        self.start = None
        self.last_com = None
        self.gaps: list[float] = []
        self.plant: list = []
        self.lost = ''
        self.reported = ''
        self.timeouts = 0
        self.late = (0, 0)
        self.warn_messages: list[str] = []
        self.cmd_pub = node.create_publisher(Twist, 'cmd_vel', 10)
        self.state_pub = node.create_publisher(Odometry, 'com_state', 10)
        self.plan_pub = node.create_publisher(MultiDOFJointTrajectory, 'footsteps', 5)
        node.create_subscription(Odometry, 'com', self.on_com, qos)
        node.create_subscription(Odometry, 'com_state', self.on_plant, qos)
        node.create_subscription(DiagnosticArray, '/diagnostics', self.on_diagnostics, qos)

    def on_plant(self, msg) -> None:
        if msg.child_frame_id == 'probe':
            return
        p = msg.pose.pose.position
        self.plant.append((msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, p.x, p.y))
        self.plant = self.plant[-3000:]

    def on_com(self, msg) -> None:
        now = time.monotonic()
        if self.start is None:
            self.start = now
        elif self.last_com is not None:
            self.gaps.append(now - self.last_com)
        self.last_com = now
        if not self.lost:
            self.lost = com_off_plant(self.plant[-400:], msg)

    def on_diagnostics(self, msg) -> None:
        for st in msg.status:
            values = {kv.key: kv.value for kv in st.values}
            if not self.lost:
                self.lost = status_lost(st, values)
            if 'mpc' not in st.name:
                continue
            if values.get('cmd_vel', '').startswith('timeout'):
                self.timeouts += 1
            if 'late_ticks' in values:
                self.late = (int(values['late_ticks']), int(values['tick']) + 1)
            if ord(st.level) > 0 and self.start is not None:
                self.warn_messages.append(st.message)
                word = REPORTED_BY.get(self.case)
                if word and not self.reported and (
                        word in st.message or values.get(f'notices.{word}', '0') != '0'):
                    self.reported = st.message[:300]


def _twist(vx=0.0, wz=0.0):
    from geometry_msgs.msg import Twist
    t = Twist()
    t.linear.x, t.angular.z = float(vx), float(wz)
    return t


def _huge_plan(node):
    from trajectory_msgs.msg import MultiDOFJointTrajectory
    msg = MultiDOFJointTrajectory()
    msg.header.frame_id = 'world'
    msg.header.stamp = node.get_clock().now().to_msg()
    msg.joint_names = ['left_sole'] * 1_000_000
    return msg


def _small_plan(node):
    from walking_mpc.footsteps import straight_plan
    from walking_mpc.nodes.msgs import footsteps_msg
    from walking_mpc.params import WalkingConfig
    cfg = WalkingConfig()
    plan = straight_plan(4, 0.04, cfg.gait)
    return footsteps_msg(plan.steps, node.get_clock().now().nanoseconds, 0.0, 'world')


def _set_parameters(node, values: dict):
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    client = node.create_client(SetParameters, '/walking_pattern_generator/set_parameters')
    req = SetParameters.Request()
    req.parameters = [Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]
    return client, client.call_async(req)


def run_case(case: str, log_dir: str) -> dict:
    """One fresh start of both nodes with one fault (module docstring)."""
    import rclpy
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor

    domain = ros_domain_id()
    procs = start_nodes(case, domain, log_dir)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('faults_probe', context=ctx)
    probe = Probe(node, case)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    gen = procs['gen']
    row = {'case': case, 'crashed': False, 'hung': False}
    futures = []
    try:
        deadline = time.monotonic() + 40.0
        next_cmd = time.monotonic()
        while probe.start is None and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.01)
            if case in VELOCITY_CASES and time.monotonic() >= next_cmd:
                probe.cmd_pub.publish(_twist(0.05))
                next_cmd += 0.1
        if probe.start is None:
            row['hung'] = True
            return row
        plan = _small_plan(node) if case == 'plan_during_cmd_vel' else None
        cpu0, t0 = proc_cpu_s(gen.pid), time.monotonic()
        rss_before = rss_after = proc_rss_mib(gen.pid)
        done = False
        stale = Odometry()
        stale.header.frame_id, stale.child_frame_id = 'world', 'probe'
        stale.pose.pose.position.z = 0.26
        while time.monotonic() - probe.start < RUN_FOR:
            ex.spin_once(timeout_sec=0.002)
            now = time.monotonic()
            since = now - probe.start
            if case in VELOCITY_CASES and now >= next_cmd:
                probe.cmd_pub.publish(_twist(0.05))
                next_cmd += 0.1
            if since >= FAULT_AT and not done:
                done = True
                rss_before = proc_rss_mib(gen.pid)
                if case == 'stall':
                    gen.send_signal(signal.SIGSTOP)
                    time.sleep(1.0)
                    gen.send_signal(signal.SIGCONT)
                    probe.last_com = time.monotonic()
                elif case == 'oversized':
                    probe.plan_pub.publish(_huge_plan(node))
                elif case == 'cmd_vel_huge':
                    probe.cmd_pub.publish(_twist(1e3, 1e3))
                elif case == 'plan_during_cmd_vel':
                    plan.header.stamp = node.get_clock().now().to_msg()
                    probe.plan_pub.publish(plan)
                elif case == 'param_change':
                    client, fut = _set_parameters(node, {'estimator.innovation_position': 10.0,
                                                         'cmd_vel_timeout': 0.0})
                    futures.append((client, fut))
            if case == 'flood' and FAULT_AT <= since < FAULT_AT + 2.0:
                t = node.get_clock().now().nanoseconds - 1_000_000_000
                stale.header.stamp.sec, stale.header.stamp.nanosec = divmod(t, 1_000_000_000)
                for _ in range(20):
                    probe.state_pub.publish(stale)
            if probe.last_com is not None and now - probe.last_com > 1.0:
                row['hung'] = True
                break
            if any(p.poll() is not None for p in procs.values()):
                row['crashed'] = True
                break
        if done:
            rss_after = proc_rss_mib(gen.pid)
        wall = time.monotonic() - t0
        cpu = (proc_cpu_s(gen.pid) - cpu0) / wall if gen.poll() is None else float('nan')
        row.update({
            'lost': bool(probe.lost), 'why': probe.lost,
            'reported': probe.reported if case in REPORTED_BY else None,
            'cpu_percent': round(100 * cpu, 1),
            'rss_before_mib': round(rss_before, 1), 'rss_after_mib': round(rss_after, 1),
            'max_gap_s': round(max(probe.gaps, default=0.0), 3),
            'late_ticks': probe.late[0], 'ticks': probe.late[1],
            'spurious_cmd_vel_timeouts': probe.timeouts if case in VELOCITY_CASES else None,
            'warn_messages': len(probe.warn_messages),
        })
        return row
    finally:
        ex.shutdown(timeout_sec=1.0)
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        stop(list(procs.values()))
        row['exit_codes'] = [p.returncode for p in procs.values()]


def main(argv: list[str] | None = None) -> int:
    """Run the cases, print one line each; 1 if a walk was lost, a node crashed or hung."""
    p = argparse.ArgumentParser(prog='python3 -m walking_mpc.tools.faults',
                                description=__doc__.split('\n\n')[0])
    p.add_argument('--cases', nargs='+', choices=CASES, default=list(CASES))
    p.add_argument('--json', help='write the rows as JSON')
    p.add_argument('--logs', default='faults_logs', help='node logs per case')
    args = p.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    rows = []
    for i, case in enumerate(args.cases):
        row = run_case(case, os.path.join(args.logs, f'{i:02d}_{case}'))
        rows.append(row)
        print(json.dumps(row), flush=True)
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as fh:
            json.dump(rows, fh, indent=1)
    bad = any(r.get('lost') or r['crashed'] or r['hung'] for r in rows)
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
