# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Soak test of the ROS nodes under input load: tick jitter, deadline misses, queues, memory.

One process, one private context, one ``SingleThreadedExecutor`` spun in the main thread with
the nodes under test; a second thread publishes the load from its own node on the same
context: ``com_state`` (nav_msgs/Odometry, the generator's own CoM c_k, stamped now) at
``--state-rate`` (1 kHz) and ``footsteps`` (the generator's last ``footsteps/actual``, sent
back as a plan) at ``--plan-rate`` (50 Hz).

Phase ``generator``: ``walking_pattern_generator`` walking ``plans/forward.yaml`` then standing,
ticking at 10 Hz. Phase ``ik``: the generator and ``whole_body_ik`` (100 Hz) together, under
the same load, the IK fed by the generator. Per timer: the tick period (mean, standard
deviation, worst deviation from the nominal period), the tick execution time (median, p99,
max), deadline misses (an interval longer than 1.5 periods, or a tick longer than its period),
the subscription QoS depths (keep-last, bounded), the messages received versus sent, and the
resident memory (``VmRSS`` of ``/proc/self/status``) after warm-up and at the end, with its
slope (MB/min, least squares over samples every ``RSS_SAMPLE`` s after the warm-up).

Phase ``processes`` (``--processes``): the installed ``lipm_simulator``,
``walking_pattern_generator`` (walking ``plans/forward.yaml``, then standing, closed loop) and
``whole_body_ik`` as separate processes on a private domain, no extra load (a quiet soak):
the RSS slope of each node [MB/min], fitted over the run after the warm-up.

Run::

    python3 -m walking_mpc.tools.soak --duration 20
    python3 -m walking_mpc.tools.soak --processes --duration 600
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import threading
import time

from walking_mpc.tools.domain import ros_domain_id

WARMUP = 2.0   # [s] before the first RSS sample and the statistics
PROCESS_WARMUP = 30.0   # [s] of the processes phase before the RSS fit (imports, first walk)
RSS_SAMPLE = 1.0        # [s] between two RSS samples


def rss_slope(samples: list[tuple[float, float]]) -> float:
    """
    Least-squares slope of RSS samples.

    :param samples: ``[(time [s], RSS [MiB])]``.
    :return: MiB per minute (nan with fewer than 2 samples).
    """
    if len(samples) < 2:
        return float('nan')
    n = len(samples)
    mt = sum(t for t, _ in samples) / n
    mr = sum(r for _, r in samples) / n
    var = sum((t - mt) ** 2 for t, _ in samples)
    if var == 0.0:
        return float('nan')
    return 60.0 * sum((t - mt) * (r - mr) for t, r in samples) / var


def pid_rss_mib(pid: int | str = 'self') -> float:
    """Return the resident set size (VmRSS) of a process [MiB], nan when it is gone."""
    try:
        with open(f'/proc/{pid}/status', encoding='ascii') as fh:
            for line in fh:
                if line.startswith('VmRSS:'):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float('nan')


def rss_kib() -> int:
    """Resident set size of this process [KiB] (``VmRSS`` of ``/proc/self/status``)."""
    with open('/proc/self/status', encoding='ascii') as fh:
        for line in fh:
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    return -1


class TimerProbe:
    """Wraps a timer callback: start times and durations on the monotonic clock."""

    def __init__(self, timer, period: float):
        self.period = period
        self.starts: list[float] = []
        self.durations: list[float] = []
        self._callback = timer.callback
        timer.callback = self

    def __call__(self):
        t0 = time.monotonic()
        self._callback()
        self.starts.append(t0)
        self.durations.append(time.monotonic() - t0)

    def stats(self, since: float) -> dict:
        """Figures of the ticks started after ``since`` (monotonic time)."""
        idx = [i for i, t in enumerate(self.starts) if t >= since]
        starts = [self.starts[i] for i in idx]
        durations = [self.durations[i] for i in idx]
        intervals = [b - a for a, b in zip(starts[:-1], starts[1:])]
        if len(intervals) < 2:
            return {'ticks': len(starts)}
        T = self.period
        misses = sum(dt > 1.5 * T for dt in intervals) + sum(d > T for d in durations)
        durations_sorted = sorted(durations)
        return {
            'ticks': len(starts),
            'expected_ticks': int((starts[-1] - starts[0]) / T) + 1,
            'period_nominal_ms': 1e3 * T,
            'period_mean_ms': 1e3 * statistics.fmean(intervals),
            'period_std_ms': 1e3 * statistics.pstdev(intervals),
            'jitter_max_ms': 1e3 * max(abs(dt - T) for dt in intervals),
            'tick_median_ms': 1e3 * statistics.median(durations),
            'tick_p99_ms': 1e3 * durations_sorted[int(0.99 * (len(durations) - 1))],
            'tick_max_ms': 1e3 * durations_sorted[-1],
            'deadline_misses': misses,
            'miss_fraction': misses / max(1, len(intervals)),
        }


class Counter:
    """Wraps a subscription callback and counts the messages taken."""

    def __init__(self, subscription):
        self.count = 0
        self._callback = subscription.callback
        subscription.callback = self

    def __call__(self, msg):
        self.count += 1
        self._callback(msg)


def _load(ctx, gen, state_rate: float, plan_rate: float, stop: threading.Event, sent: dict):
    """Publish com_state at ``state_rate`` and footsteps at ``plan_rate`` until ``stop``."""
    from nav_msgs.msg import Odometry
    from rclpy.node import Node
    from trajectory_msgs.msg import MultiDOFJointTrajectory
    from walking_mpc.nodes import msgs as conv

    node = Node('soak_load', context=ctx)
    state_pub = node.create_publisher(Odometry, 'com_state', 1)
    plan_pub = node.create_publisher(MultiDOFJointTrajectory, 'footsteps', 5)
    msg = Odometry()
    msg.header.frame_id = gen.config.gait.frame_id
    msg.pose.pose.orientation.w = 1.0
    msg.pose.pose.position.z = gen.config.lipm.com_height
    t0 = time.monotonic()
    n_state = n_plan = 0
    try:
        while not stop.is_set():
            now = time.monotonic() - t0
            while n_state < now * state_rate:
                res = gen.last_result
                if res is not None:
                    c = res.plan.com[0]
                    msg.header.stamp = conv.ns_to_stamp(gen.get_clock().now().nanoseconds)
                    msg.pose.pose.position.x = float(c[0, 0])
                    msg.pose.pose.position.y = float(c[0, 1])
                    msg.twist.twist.linear.x = float(c[1, 0])
                    msg.twist.twist.linear.y = float(c[1, 1])
                    state_pub.publish(msg)
                n_state += 1
            while n_plan < now * plan_rate:
                plan = sent.get('last_actual')
                if plan is not None:
                    plan_pub.publish(plan)
                n_plan += 1
            time.sleep(min(1.0 / state_rate, 0.001))
    finally:
        sent['com_state'] = n_state
        sent['footsteps'] = n_plan
        sent['elapsed'] = time.monotonic() - t0
        node.destroy_node()


def run_phase(phase: str, duration: float, state_rate: float = 1000.0,
              plan_rate: float = 50.0, domain_id: int | None = None) -> dict:
    """
    Run one soak phase and return its figures.

    :param phase: ``generator`` or ``ik`` (generator + IK node).
    :param duration: Time under load after the warm-up [s].
    :return: ``{'phase', 'duration_s', 'rates', 'timers': {name: stats}, 'received', 'sent',
        'qos', 'rss_kib': (warm-up, end), 'rss_growth_kib', 'errors'}``.
    """
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from trajectory_msgs.msg import MultiDOFJointTrajectory
    from walking_mpc.nodes.pattern_generator import PatternGenerator
    from walking_mpc.params import find_config

    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_domain_id(domain_id))
    executor = SingleThreadedExecutor(context=ctx)
    nodes, errors = [], []
    stop = threading.Event()
    sent: dict = {}
    try:
        gen = PatternGenerator(
            context=ctx, cli_args=['--ros-args', '--params-file', find_config()],
            parameter_overrides=[Parameter('plan_file', value='plans/forward.yaml'),
                                 # the load echoes the generator's own state back
                                 Parameter('wait_for_estimate', value=False)])
        nodes.append(gen)
        probes = {'generator': TimerProbe(gen._timer, gen.config.mpc.sampling_period)}
        counters = {}
        if not hasattr(gen, 'taken'):       # a generator whose inputs are callbacks
            for sub in gen.subscriptions:
                if sub.topic_name.endswith(('/com_state', '/footsteps')):
                    counters[sub.topic_name.rsplit('/', 1)[-1]] = Counter(sub)
        if phase == 'ik':
            from walking_mpc.nodes.ik import WholeBodyIkNode
            ik = WholeBodyIkNode(context=ctx)
            nodes.append(ik)
            probes['ik'] = TimerProbe(ik._timer, ik.dt)
        echo = rclpy.create_node('soak_echo', context=ctx)
        nodes.append(echo)
        echo.create_subscription(MultiDOFJointTrajectory, 'footsteps/actual',
                                 lambda m: sent.__setitem__('last_actual', m), 1)
        for n in nodes:
            executor.add_node(n)
        qos = {f'{n.get_name()}:{s.topic_name}':
               (s.qos_profile.history.name, s.qos_profile.depth)
               for n in nodes for s in n.subscriptions}
        thread = threading.Thread(target=_load, args=(ctx, gen, state_rate, plan_rate, stop,
                                                      sent), daemon=True)
        thread.start()
        t_start = time.monotonic()
        rss = []
        samples: list[tuple[float, float]] = []
        warm_at = t_start + WARMUP
        end = warm_at + duration
        while time.monotonic() < end:
            try:
                executor.spin_once(timeout_sec=0.01)
            except Exception as exc:   # noqa: B902 - a soak reports, it does not stop
                errors.append(repr(exc))
                break
            now = time.monotonic()
            if not rss and now >= warm_at:
                rss.append(rss_kib())
            if now >= warm_at and (not samples or now - samples[-1][0] >= RSS_SAMPLE):
                samples.append((now, pid_rss_mib()))
        rss.append(rss_kib())
        samples.append((time.monotonic(), pid_rss_mib()))
        received = ({k: gen.taken[k] for k in ('com_state', 'footsteps')}
                    if hasattr(gen, 'taken') else {k: c.count for k, c in counters.items()})
        stop.set()
        thread.join(timeout=5.0)
        return {
            'phase': phase, 'duration_s': duration,
            'rates_hz': {'com_state': state_rate, 'footsteps': plan_rate},
            'timers': {k: p.stats(warm_at) for k, p in probes.items()},
            'received': received,
            'sent': {k: sent.get(k, 0) for k in ('com_state', 'footsteps')},
            'load_elapsed_s': sent.get('elapsed', 0.0),
            'dropped': dict(gen.dropped), 'fallbacks': gen.mpc.fallbacks,
            'qos': qos, 'rss_kib': rss, 'rss_growth_kib': rss[-1] - rss[0],
            'rss_slope_mib_per_min': {'process': rss_slope(samples)},
            'errors': errors,
        }
    finally:
        stop.set()
        for n in nodes:
            executor.remove_node(n)
            n.destroy_node()
        executor.shutdown(timeout_sec=1.0)
        rclpy.try_shutdown(context=ctx)


def run_processes(duration: float, warmup: float = PROCESS_WARMUP,
                  domain_id: int | None = None, log_dir: str | None = None,
                  substeps: int = 10) -> dict:
    """
    Quiet soak of the installed nodes as separate processes: the RSS slope of each.

    :param duration: Observed time after the warm-up [s].
    :param warmup: Time before the first RSS sample [s].
    :param substeps: The simulator's ``substeps`` (10: estimates at 100 Hz, 100: 1 kHz).
    :return: ``{'phase': 'processes', 'duration_s', 'rss_mib': {node: (first, last)},
        'rss_slope_mib_per_min': {node: slope}, 'exit_codes', 'errors'}``.
    """
    import shutil
    import signal
    import subprocess
    from walking_mpc.params import find_config

    domain = domain_id or (os.getpid() * 7 + 31) % 230 + 1
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')

    def exe(name, module):
        path = shutil.which(name)
        return [path] if path else [sys.executable, '-m', module]

    commands = {
        'lipm_simulator': exe('lipm_simulator', 'walking_mpc.nodes.simulator') + [
            '--ros-args', '-p', f'substeps:={substeps}'],
        'walking_pattern_generator': exe('walking_pattern_generator',
                                         'walking_mpc.nodes.pattern_generator') + [
            '--ros-args', '--params-file', find_config(), '-p', 'plan_file:=plans/forward.yaml'],
        'whole_body_ik': exe('whole_body_ik', 'walking_mpc.nodes.ik'),
    }
    procs, errors = {}, []
    samples: dict[str, list] = {name: [] for name in commands}
    try:
        for name, cmd in commands.items():
            out = (open(os.path.join(log_dir, f'{name}.log'), 'w', encoding='utf-8')
                   if log_dir else subprocess.DEVNULL)
            procs[name] = subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT)
        t0 = time.monotonic()
        while time.monotonic() - t0 < warmup + duration:
            time.sleep(RSS_SAMPLE)
            now = time.monotonic()
            for name, p in procs.items():
                if p.poll() is not None:
                    errors.append(f'{name} exited with {p.returncode}')
                elif now - t0 >= warmup:
                    samples[name].append((now, pid_rss_mib(p.pid)))
            if errors:
                break
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        for p in procs.values():
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=5)
    return {
        'phase': 'processes', 'duration_s': duration, 'warmup_s': warmup, 'substeps': substeps,
        'rss_mib': {k: (v[0][1], v[-1][1]) if v else None for k, v in samples.items()},
        'rss_slope_mib_per_min': {k: rss_slope(v) for k, v in samples.items()},
        'exit_codes': {k: p.returncode for k, p in procs.items()},
        'errors': errors,
    }


def format_processes(figures: dict) -> str:
    """Human-readable lines of the processes phase."""
    lines = [f"phase processes: {figures['duration_s']:.0f} s after {figures['warmup_s']:.0f} s "
             f"of warm-up, no extra load, simulator substeps {figures['substeps']}"]
    for name, slope in figures['rss_slope_mib_per_min'].items():
        first_last = figures['rss_mib'][name]
        span = (f'{first_last[0]:.1f} -> {first_last[1]:.1f} MiB' if first_last else 'no sample')
        lines.append(f'  {name}: RSS {span}, slope {slope:+.4f} MiB/min')
    lines.append(f"  exit codes {figures['exit_codes']}, errors {figures['errors'] or 'none'}")
    return '\n'.join(lines)


def format_report(figures: dict) -> str:
    """Human-readable lines of one phase's figures."""
    if figures['phase'] == 'processes':
        return format_processes(figures)
    lines = [f"phase {figures['phase']}: {figures['duration_s']:.0f} s under com_state "
             f"{figures['rates_hz']['com_state']:.0f} Hz + footsteps "
             f"{figures['rates_hz']['footsteps']:.0f} Hz"]
    el = max(figures['load_elapsed_s'], 1e-9)
    lines.append('  load sent: ' + ', '.join(f'{k} {v} ({v / el:.0f} Hz)'
                                             for k, v in figures['sent'].items()))
    lines.append('  taken by the generator: ' + ', '.join(
        f'{k} {v}' for k, v in figures['received'].items()))
    for name, s in figures['timers'].items():
        if 'period_mean_ms' not in s:
            lines.append(f'  {name}: {s["ticks"]} ticks')
            continue
        lines.append(
            f"  {name}: {s['ticks']}/{s['expected_ticks']} ticks, period "
            f"{s['period_mean_ms']:.2f} ms (nominal {s['period_nominal_ms']:.1f}, std "
            f"{s['period_std_ms']:.2f}, worst jitter {s['jitter_max_ms']:.2f}), tick "
            f"median {s['tick_median_ms']:.2f} / p99 {s['tick_p99_ms']:.2f} / max "
            f"{s['tick_max_ms']:.2f} ms, deadline misses {s['deadline_misses']} "
            f"({100 * s['miss_fraction']:.1f} %)")
    lines.append('  subscription QoS: ' + ', '.join(f'{k} {h} {d}'
                                                    for k, (h, d) in figures['qos'].items()))
    lines.append(f"  RSS {figures['rss_kib'][0] / 1024:.1f} MiB after warm-up, "
                 f"{figures['rss_kib'][-1] / 1024:.1f} MiB at the end (growth "
                 f"{figures['rss_growth_kib'] / 1024:+.2f} MiB, slope "
                 f"{figures['rss_slope_mib_per_min']['process']:+.3f} MiB/min)")
    lines.append(f"  dropped {figures['dropped']}, fallbacks {figures['fallbacks']}, "
                 f"errors {figures['errors'] or 'none'}")
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    """Command line: run the phases and print the figures (``--json`` for machine output)."""
    p = argparse.ArgumentParser(prog='python3 -m walking_mpc.tools.soak',
                                description=__doc__.split('\n\n')[0])
    p.add_argument('--duration', type=float, default=20.0, help='seconds under load per phase')
    p.add_argument('--phase', choices=('generator', 'ik', 'both'), default='both')
    p.add_argument('--state-rate', type=float, default=1000.0, help='com_state rate [Hz]')
    p.add_argument('--plan-rate', type=float, default=50.0, help='footsteps rate [Hz]')
    p.add_argument('--json', action='store_true', help='print JSON instead of text')
    p.add_argument('--processes', action='store_true',
                   help='quiet soak of the installed nodes as separate processes: RSS slope per '
                   'node (instead of the in-process phases)')
    p.add_argument('--warmup', type=float, default=PROCESS_WARMUP,
                   help='--processes: seconds before the RSS fit')
    p.add_argument('--substeps', type=int, default=10,
                   help='--processes: simulator substeps (100: a 1 kHz estimator)')
    args = p.parse_args(argv)
    phases = ('generator', 'ik') if args.phase == 'both' else (args.phase,)
    results = []
    if args.processes:
        figures = run_processes(args.duration, args.warmup, substeps=args.substeps)
        print(json.dumps(figures, indent=2) if args.json else format_report(figures))
        return 1 if figures['errors'] else 0
    for phase in phases:
        figures = run_phase(phase, args.duration, args.state_rate, args.plan_rate)
        results.append(figures)
        if not args.json:
            print(format_report(figures), flush=True)
    if args.json:
        print(json.dumps(results, indent=2))
    return 1 if any(r['errors'] for r in results) else 0


if __name__ == '__main__':
    sys.exit(main())
