# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
``walking-mpc bench``: time the LMPC formulations and QP backends on recorded walking windows.

Instances: for each horizon N a closed-loop walk is simulated once (``WalkingMpc`` with the
``l1`` formulation and quadprog, the plant :func:`walking_mpc.lipm.integrate`, 10 steps of
4 cm, a lateral push of ``--push`` N during 0.4 s of a single support). At every tick k the
timeline (a deep copy) and the CoM state c_k are stored. The same instances are then replayed,
in walking order, through ``WalkingMpc.step`` for every formulation (bounded (16), the jerk
reference, l2 (18), l1 (20), linf (21)) and every backend (daqp, proxsuite, quadprog):

* ``tick``: wall time of ``step`` (window, QP update, solve, decoding, divergence check);
* ``update``: building the QP from window and state (``MpcResult.update_time``);
* ``solve``: the backend call(s) (``MpcResult.solve_time``), the bare solver cost;
* ``bare`` (bounded on daqp): a bare ``daqp.solve`` of the same QP (16) right after each tick,
  in the same run; the targets compare the tick with it (ratio) and the growth of the tick
  from the smallest to the largest N (exponent of N);
* ``warm``: one backend kept across ticks (daqp updates its workspace and keeps its active
  set); ``cold``: a fresh backend for every tick (daqp sets up from scratch). proxsuite and
  quadprog are re-initialised on every call by design, so they are measured cold only;
* accuracy: max |Z - Z_ref| [m] of the ZMP against quadprog on the same formulation, plus
  bounded vs jerk on the same instance (two different QPs with the same optimum).

Optionally the node latency (``walking_pattern_generator``: ``com_state`` received ->
``_on_tick`` computed and every output published), the whole-body IK tick and the closed-loop
MuJoCo walk (:func:`bench_physics`: CPU time per simulated second and the real-time factor of
the nominal 10-step walk) are timed.
Run on one core for stable figures: ``taskset -c 0 walking-mpc bench`` or ``--pin-core``.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import platform
import pstats
import sys
import time

import numpy as np

from walking_mpc.exceptions import StateError
from walking_mpc.footsteps import straight_plan
from walking_mpc.lipm import integrate
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import FORMULATIONS, SOLVERS, WalkingConfig
from walking_mpc.tools.domain import ros_domain_id
from walking_mpc.qp.solvers import make_backend

BACKENDS = SOLVERS
PUSH_TICKS = (30, 34)         # push on [3.0, 3.4) s: the single support of step 5
TARGETS = {'bounded_tick_ms': 0.1, 'bounded_tick_over_bare': 12.0, 'adaptive_tick_ms': 0.3,
           'node_latency_ms': 1.0, 'ik_tick_ms': 1.0, 'bounded_growth_exponent': 1.0,
           'physics_real_time_factor': 10.0}


class RecordingBackend:
    """A backend wrapper (``WalkingMpc(backend_factory=...)``) that keeps the QPs it solved."""

    def __init__(self, backend):
        self.backend = backend
        self.wants_jerk_variable = backend.wants_jerk_variable
        self.keeps_workspace = getattr(backend, 'keeps_workspace', False)
        self.solved = []

    def solve(self, qp, warm=None, change=None):
        """Solve with the wrapped backend and remember ``qp``."""
        self.solved.append(qp)
        return self.backend.solve(qp, warm=warm, change=change)


def bare_daqp_time(qp) -> float:
    """Wall time [s] of one ``daqp.solve`` call (cold, no checks) on the QP as given."""
    import daqp
    n = qp.n
    if qp.has_rows:
        A = np.ascontiguousarray(qp.A)
        bu = np.minimum(np.concatenate([qp.ub, qp.hi]), 1e20)
        bl = np.maximum(np.concatenate([qp.lb, qp.lo]), -1e20)
    else:
        A = np.zeros((0, n))
        bu, bl = np.minimum(qp.ub, 1e20), np.maximum(qp.lb, -1e20)
    H = np.ascontiguousarray(qp.P)
    t0 = time.perf_counter()
    daqp.solve(H, qp.q, A, bu, bl)
    return time.perf_counter() - t0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``bench`` options to ``parser``."""
    parser.add_argument('--n', type=int, nargs='+', default=[15, 30, 60],
                        help='horizon lengths N (default 15 30 60)')
    parser.add_argument('--repeats', type=int, default=3,
                        help='replays of the instance sequence per combination')
    parser.add_argument('--ticks', type=int, default=80, help='ticks of the recorded walk')
    parser.add_argument('--budget', type=float, default=4.0,
                        help='seconds per combination at most (slow solvers replay fewer '
                        'instances)')
    parser.add_argument('--formulations', nargs='+', default=list(FORMULATIONS),
                        choices=FORMULATIONS)
    parser.add_argument('--backends', nargs='+', default=list(BACKENDS), choices=BACKENDS)
    parser.add_argument('--proxsuite-max-n', type=int, default=15,
                        help='largest N for proxsuite (it needs seconds per solve beyond)')
    parser.add_argument('--push', type=float, default=1.5, help='lateral push force [N]')
    parser.add_argument('--json', metavar='OUT', help='write the results as JSON')
    parser.add_argument('--markdown', metavar='OUT', help='write a markdown report')
    parser.add_argument('--pin-core', action='store_true', help='run on CPU 0 only')
    parser.add_argument('--no-node', action='store_true', help='skip the node latency')
    parser.add_argument('--no-ik', action='store_true', help='skip the IK tick')
    parser.add_argument('--no-physics', action='store_true',
                        help='skip the MuJoCo walk (CPU time per simulated second)')
    parser.add_argument('--physics-repeats', type=int, default=3,
                        help='runs of the MuJoCo walk (the median is reported)')
    parser.add_argument('--no-profile', action='store_true',
                        help='do not profile the combinations that miss a target')


# ---------------------------------------------------------------------- instances
PREVIEW_DURATION = 1.5   # [s] N T of the paper (N = 15, T = 0.1), kept for every N


def make_config(N: int, formulation: str = 'l1', solver: str = 'quadprog') -> WalkingConfig:
    """
    Return the default configuration with horizon ``N`` over a 1.5 s preview (T = 1.5 / N).

    The growth of the cost with N is measured at a constant preview duration: the condition
    number of the ZMP-variable Hessian grows as exp(2 omega N T), so N = 60 at T = 0.1 (6 s)
    is refused by the configuration check, while N = 60 at T = 0.025 is as well conditioned as
    the paper's N = 15.
    """
    return WalkingConfig().replace(mpc={'horizon_steps': N, 'formulation': formulation,
                                        'solver': solver,
                                        'sampling_period': PREVIEW_DURATION / N})


def record_instances(N: int, ticks: int = 80, push: float = 1.5) -> list[dict]:
    """
    Simulate a closed-loop walk with a push and store every tick's timeline and state.

    :param N: Horizon length.
    :param ticks: Number of ticks.
    :param push: Lateral force [N] on the CoM during ``PUSH_TICKS``.
    :return: ``[{'tick', 'timeline', 'state'}]`` in walking order.
    """
    cfg = make_config(N)
    mpc = WalkingMpc(cfg, straight_plan(10, 0.04, cfg.gait))
    T = cfg.mpc.sampling_period
    scale = int(round(0.1 / T))          # ticks and push window are given at T = 0.1
    acc = np.array([0.0, push / cfg.lipm.mass])
    state = None
    out = []
    for k in range(ticks * scale):
        timeline = mpc.timeline.copy()
        try:
            res = mpc.step(state)
        except StateError:      # the walk diverged (gains tuned for T = 0.1): stop recording
            break
        out.append({'tick': k, 'timeline': timeline, 'state': res.plan.com[0].copy()})
        extra = acc if PUSH_TICKS[0] * scale <= k < PUSH_TICKS[1] * scale else None
        state = integrate(res.plan.com[0], res.plan.jerk[0], T, extra)
    return out


def replay(instances: list[dict], formulation: str, backend: str, cold: bool,
           repeats: int = 1, budget: float = float('inf')) -> dict:
    """
    Replay instances through ``WalkingMpc.step``; collect times, iterations and ZMPs.

    For ``bounded`` on daqp, ``bare`` is the time of a bare ``daqp.solve`` of the same QP (16)
    right after each tick (:func:`bare_daqp_time`), the floor the tick is compared with.

    :return: ``{'tick', 'update', 'solve', 'bare': [s], 'iterations': [int], 'ok': [bool],
        'zmp': {tick: (N, 2)}, 'instances': int}``.
    """
    cfg = make_config(len_of(instances), formulation, backend)
    backends = []

    def factory(*args):
        backends.append(RecordingBackend(make_backend(*args)))
        return backends[-1]
    mpc = WalkingMpc(cfg, backend_factory=factory)
    bare = formulation == 'bounded' and backend == 'daqp'
    out = {'tick': [], 'update': [], 'solve': [], 'bare': [], 'iterations': [], 'ok': [],
           'zmp': {}, 'instances': 0}
    t_end = time.perf_counter() + budget
    for _ in range(max(1, repeats)):
        for inst in instances:
            if time.perf_counter() > t_end:
                break
            mpc.restore(inst['timeline'], inst['tick'], cold=cold)
            for b in backends:
                b.solved.clear()
            t0 = time.perf_counter()
            res = mpc.step(inst['state'])
            elapsed = time.perf_counter() - t0
            if bare:
                out['bare'].append(sum(bare_daqp_time(qp) for b in backends
                                       for qp in b.solved))
            out['tick'].append(elapsed)
            out['update'].append(res.report.update_time)
            out['solve'].append(res.report.solve_time)
            out['iterations'].append(res.report.iterations)
            out['ok'].append(bool(res.report.found))
            if res.report.found:
                out['zmp'][inst['tick']] = res.plan.zmp.copy()
        out['instances'] = max(out['instances'], len(out['zmp']))
    return out


def len_of(instances: list[dict]) -> int:
    """Horizon N the instances were recorded with (stored on the first one)."""
    return instances[0]['N']


def _stats(values) -> dict:
    a = np.asarray(values, dtype=float)
    if not a.size:
        return {'median': float('nan'), 'p90': float('nan'), 'max': float('nan')}
    return {'median': float(np.median(a)), 'p90': float(np.percentile(a, 90)),
            'max': float(np.max(a))}


def zmp_error(a: dict, b: dict) -> float:
    """Max |Z_a - Z_b| [m] over the instances both solved (nan if none)."""
    common = sorted(set(a) & set(b))
    if not common:
        return float('nan')
    return float(max(np.max(np.abs(a[k] - b[k])) for k in common))


# ---------------------------------------------------------------------- the runs
def machine_info() -> dict:
    """CPU model, core count, Python and NumPy versions, affinity."""
    cpu = platform.processor() or platform.machine()
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as fh:
            for line in fh:
                if line.startswith('model name'):
                    cpu = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        affinity = sorted(os.sched_getaffinity(0))
    except AttributeError:
        affinity = []
    return {'cpu': cpu, 'cores': os.cpu_count(), 'affinity': affinity,
            'python': platform.python_version(), 'numpy': np.__version__,
            'platform': platform.platform()}


def modes_of(backend: str) -> tuple[str, ...]:
    """Start modes measured for a backend (only daqp keeps a warm workspace)."""
    return ('warm', 'cold') if backend == 'daqp' else ('cold',)


def run_bench(ns=(15, 30, 60), repeats: int = 3, ticks: int = 80, budget: float = 4.0,
              formulations=FORMULATIONS, backends=BACKENDS, push: float = 1.5,
              proxsuite_max_n: int = 1000, log=print) -> dict:
    """
    Record the instances and time every (N, formulation, backend, mode).

    :return: ``{'machine', 'settings', 'results': [row], 'cross': [row]}``; each row has the
        N, formulation, backend, mode, instances, success rate, tick/update/solve statistics
        [ms], iterations and accuracy [m].
    """
    rows, cross = [], []
    for N in ns:
        t0 = time.perf_counter()
        instances = record_instances(N, ticks, push)
        for inst in instances:
            inst['N'] = N
        log(f'N={N}: recorded {len(instances)} instances in {time.perf_counter() - t0:.1f} s')
        reference = {}
        for f in formulations:
            reference[f] = replay(instances, f, 'quadprog', True, 1, budget)['zmp']
        if 'bounded' in formulations and 'jerk' in formulations:
            cross.append({'N': N, 'backend': 'quadprog',
                          'bounded_vs_jerk_zmp': zmp_error(reference['bounded'],
                                                           reference['jerk'])})
        for f in formulations:
            for b in backends:
                if b == 'proxsuite' and N > proxsuite_max_n:
                    continue
                for mode in modes_of(b):
                    r = replay(instances, f, b, mode == 'cold', repeats, budget)
                    row = {'N': N, 'formulation': f, 'backend': b, 'mode': mode,
                           'instances': r['instances'], 'samples': len(r['tick']),
                           'success': float(np.mean(r['ok'])) if r['ok'] else 0.0}
                    for key in ('tick', 'update', 'solve', 'bare'):
                        if r[key]:
                            row[key + '_ms'] = {k: v * 1e3 for k, v in _stats(r[key]).items()}
                    row['iterations'] = {k: v for k, v in _stats(r['iterations']).items()}
                    row['zmp_error_vs_quadprog'] = zmp_error(r['zmp'], reference[f])
                    row['_zmp'] = r['zmp']
                    rows.append(row)
                    log(format_row(row))
        for b in backends:
            zb = next((r['_zmp'] for r in rows if (r['N'], r['formulation'], r['backend'],
                                                   r['mode']) == (N, 'bounded', b, 'cold')),
                      None)
            zj = next((r['_zmp'] for r in rows if (r['N'], r['formulation'], r['backend'],
                                                   r['mode']) == (N, 'jerk', b, 'cold')),
                      None)
            if zb is not None and zj is not None:
                cross.append({'N': N, 'backend': b, 'bounded_vs_jerk_zmp': zmp_error(zb, zj)})
    for r in rows:
        r.pop('_zmp', None)
    return {'machine': machine_info(),
            'settings': {'n': list(ns), 'repeats': repeats, 'ticks': ticks, 'budget': budget,
                         'push': push, 'push_ticks': list(PUSH_TICKS),
                         'proxsuite_max_n': proxsuite_max_n},
            'results': rows, 'cross': cross}


def format_row(r: dict) -> str:
    """One terminal line of a result row."""
    bare = f" bare {r['bare_ms']['median']:7.3f}" if 'bare_ms' in r else ''
    return (f"N={r['N']:<3d} {r['formulation']:<8s} {r['backend']:<9s} {r['mode']:<4s} "
            f"tick {r['tick_ms']['median']:8.3f} ms (p90 {r['tick_ms']['p90']:8.3f}) "
            f"update {r['update_ms']['median']:7.3f} solve {r['solve_ms']['median']:8.3f}"
            f"{bare} it {r['iterations']['median']:5.0f} ok {100 * r['success']:5.1f}% "
            f"err {r['zmp_error_vs_quadprog']:.1e} m  n={r['instances']}")


# ---------------------------------------------------------------------- node and IK
#: Outputs subscribed in the node benchmark: the closed loop's consumers (plant, IK, a
#: diagnostics monitor) or every output (a recorder of everything, RViz).
NODE_SUBSCRIBERS = {
    'loop': ('com_trajectory', 'footsteps/actual', '/diagnostics'),
    'all': ('zmp', 'zmp_preview', 'com', 'com_trajectory', 'footsteps/ref', 'footsteps/actual',
            'markers', '/diagnostics'),
}


def bench_node(formulation: str = 'bounded', ticks: int = 200, log=print,
               subscribers: str = 'loop') -> dict:
    """
    Time the latency of ``walking_pattern_generator``: ``com_state`` in -> all outputs out.

    The node runs on simulated time (one period T per tick, so every call solves a new
    sample) in one process with a helper node that publishes ``com_state`` (the state the
    node planned, stamped now) and subscribes to ``NODE_SUBSCRIBERS[subscribers]``. Per tick:
    the ``com_state`` is published, the executor spins until the node has accepted it (its
    input gate holds the stamp), then ``_on_tick`` (estimate, step, every publish) runs. The
    latency is publish -> ``_on_tick`` returned (transport, reception callback, tick,
    publishing of every subscribed output); ``tick_ms`` is ``_on_tick`` alone.

    :param subscribers: ``'loop'`` or ``'all'`` (``NODE_SUBSCRIBERS``).
    :return: ``{'available', 'latency_ms': stats, 'tick_ms': stats, 'receive_ms': stats}``
        (``available`` False with ``reason`` if the node or ROS is missing).
    """
    try:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from nav_msgs.msg import Odometry
        from rclpy.parameter import Parameter
        from rclpy.time import Time
        from walking_mpc.nodes.msgs.time import fill_stamp
        from walking_mpc.nodes.pattern_generator import OUTPUTS, PatternGenerator
    except ImportError as exc:
        return {'available': False, 'reason': str(exc)}
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_domain_id())
    latencies, tick_times, receive = [], [], []
    topics = NODE_SUBSCRIBERS[subscribers]
    try:
        gen = PatternGenerator(context=ctx, parameter_overrides=[
            Parameter('mpc.formulation', value=formulation),
            Parameter('use_sim_time', value=True)])
        gen.destroy_timer(gen._timer)                    # the loop below runs the ticks
        clock = gen.get_clock()
        t_ns = 100 * 1_000_000_000
        clock.set_ros_time_override(Time(nanoseconds=t_ns))
        helper = rclpy.create_node('bench_helper', context=ctx)
        pub = helper.create_publisher(Odometry, 'com_state', 1)
        for topic in topics:
            helper.create_subscription(OUTPUTS[topic], topic, lambda m: None, 10)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(gen)
        ex.add_node(helper)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and not (
                pub.get_subscription_count() > 0
                and all(gen.outputs[t].get_subscription_count() > 0 for t in topics)):
            ex.spin_once(timeout_sec=0.01)
        period_ns = int(round(gen.config.mpc.sampling_period * 1e9))
        msg = Odometry()
        msg.header.frame_id = gen.config.gait.frame_id
        msg.pose.pose.orientation.w = 1.0
        state = None
        for k in range(ticks):
            t_ns += period_ns
            clock.set_ros_time_override(Time(nanoseconds=t_ns))
            fill_stamp(msg.header.stamp, t_ns)
            if state is not None:
                msg.pose.pose.position.x, msg.pose.pose.position.y = map(float, state[0])
                msg.twist.twist.linear.x, msg.twist.twist.linear.y = map(float, state[1])
            t_pub = time.perf_counter()
            pub.publish(msg)
            deadline = time.monotonic() + 1.0
            while (gen.inputs.last_stamp.get('com_state') != t_ns
                   and time.monotonic() < deadline):
                ex.spin_once(timeout_sec=0.01)
            t0 = time.perf_counter()
            gen._on_tick()
            t1 = time.perf_counter()
            for _ in range(len(topics)):                 # deliver the outputs (not timed)
                ex.spin_once(timeout_sec=0.0)
            res = gen.last_result
            state = integrate(res.plan.com[0], res.plan.jerk[0], gen.config.mpc.sampling_period)
            if k >= 5:
                tick_times.append(t1 - t0)
                latencies.append(t1 - t_pub)
                receive.append(t0 - t_pub)
        ex.shutdown(timeout_sec=1.0)
        gen.destroy_node()
        helper.destroy_node()
    except Exception as exc:   # report, do not crash the solver benchmark
        return {'available': False, 'reason': f'{type(exc).__name__}: {exc}'}
    finally:
        rclpy.try_shutdown(context=ctx)
    out = {'available': True, 'formulation': formulation, 'subscribers': list(topics),
           'latency_ms': {k: v * 1e3 for k, v in _stats(latencies).items()},
           'tick_ms': {k: v * 1e3 for k, v in _stats(tick_times).items()},
           'receive_ms': {k: v * 1e3 for k, v in _stats(receive).items()}}
    log(f"node ({formulation}, {subscribers} subscribers): com_state -> outputs published "
        f"{out['latency_ms']['median']:.3f} ms median (receive "
        f"{out['receive_ms']['median']:.3f}, _on_tick {out['tick_ms']['median']:.3f})")
    return out


def bench_ik(steps: int = 3, log=print) -> dict:
    """Wall time of ``WholeBodyIk.solve`` per 100 Hz tick along a short walk with a push."""
    try:
        from walking_mpc.tools.ik_demo import run_walk
    except ImportError as exc:
        return {'available': False, 'reason': str(exc)}
    walk = run_walk(n_steps=steps, push_time=1.55, settle=0.2)
    times = [r.solve_time for r in walk.results[1:]]
    iters = [r.iterations for r in walk.results[1:]]
    out = {'available': True, 'ticks': len(times),
           'tick_ms': {k: v * 1e3 for k, v in _stats(times).items()},
           'iterations': _stats(iters)}
    log(f"IK tick: {out['tick_ms']['median']:.3f} ms median, p90 {out['tick_ms']['p90']:.3f}, "
        f"max {out['tick_ms']['max']:.3f} ({len(times)} ticks)")
    return out


def bench_physics(steps: int = 10, step_length: float = 0.04, repeats: int = 3,
                  log=print) -> dict:
    """
    CPU time of the nominal closed-loop MuJoCo walk per simulated second.

    ``run_physics`` (MPC every 0.1 s, IK + stabilizer + estimator every 10 ms, MuJoCo every
    1 ms) on a straight plan of ``steps`` steps of ``step_length`` with the default
    configuration (bounded formulation), timed with ``time.process_time`` (CPU time of this
    process: what a core delivers, whatever else runs on the machine) around the whole call,
    so the model build and the 0.3 s of standing before the MPC starts are included while
    the simulated time counts only the walk. ``real_time_factor`` = simulated time / CPU
    time (issue 20: at least 10). Medians over ``repeats`` runs.
    """
    try:
        from walking_mpc.physics.walk import run_physics
    except ImportError as exc:
        return {'available': False, 'reason': str(exc)}
    config = WalkingConfig()
    plan = straight_plan(steps, step_length, config.gait)
    cpu, wall, sim = [], [], []
    for _ in range(max(1, repeats)):
        c0, w0 = time.process_time(), time.perf_counter()
        log_ = run_physics(config, plan)
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
        sim.append(log_.sim_time)
    c, w, t = float(np.median(cpu)), float(np.median(wall)), float(np.median(sim))
    out = {'available': True, 'steps': steps, 'step_length': step_length,
           'formulation': config.mpc.formulation, 'repeats': len(cpu), 'sim_time_s': t,
           'cpu_s': cpu, 'wall_s': wall, 'fallen': bool(log_.fallen),
           'cpu_ms_per_sim_s': 1e3 * c / t, 'wall_ms_per_sim_s': 1e3 * w / t,
           'real_time_factor': t / c, 'real_time_factor_wall': t / w}
    log(f"physics walk ({steps} x {step_length} m, {config.mpc.formulation}): "
        f"{out['cpu_ms_per_sim_s']:.1f} ms CPU per simulated second, real-time factor "
        f"{out['real_time_factor']:.1f} (CPU), {out['real_time_factor_wall']:.1f} (wall); "
        f"median of {len(cpu)}")
    return out


# ---------------------------------------------------------------------- targets, profile
def _row(rows, N, f, b, mode):
    return next((r for r in rows if (r['N'], r['formulation'], r['backend'], r['mode'])
                 == (N, f, b, mode)), None)


def check_targets(data: dict) -> list[dict]:
    """
    Compare the measurements with the targets of issue 7.

    :return: ``[{'target', 'value', 'met', 'combination'}]``.
    """
    rows = data['results']
    out = []
    ns = sorted({r['N'] for r in rows})
    if not ns:
        return out + _other_targets(data)
    n0 = 15 if 15 in ns else ns[0]
    b0 = _row(rows, n0, 'bounded', 'daqp', 'warm')
    if b0:
        tick = b0['tick_ms']['median']
        out.append({'target': f'bounded tick <= 0.1 ms median (N={n0}, daqp warm)',
                    'value': tick, 'met': tick <= TARGETS['bounded_tick_ms'],
                    'combination': (n0, 'bounded', 'daqp', 'warm')})
        if 'bare_ms' in b0:
            ratio = tick / max(b0['bare_ms']['median'], 1e-12)
            out.append({'target': f'bounded tick <= 12x a bare daqp.solve of the same QP '
                        f'(N={n0}, same run)', 'value': ratio,
                        'met': ratio <= TARGETS['bounded_tick_over_bare'],
                        'combination': (n0, 'bounded', 'daqp', 'warm')})
    for b in {r['backend'] for r in rows}:
        for N in ns:
            rb = _row(rows, N, 'bounded', b, 'cold')
            rj = _row(rows, N, 'jerk', b, 'cold')
            if rb and rj:
                ratio = rj['tick_ms']['median'] / max(rb['tick_ms']['median'], 1e-12)
                out.append({'target': f'bounded faster than jerk (N={N}, {b}, cold): '
                            'jerk/bounded tick', 'value': ratio, 'met': ratio > 1.0,
                            'combination': (N, 'bounded', b, 'cold')})
    for f in ('l1', 'linf'):
        r = _row(rows, n0, f, 'daqp', 'warm')
        if r:
            out.append({'target': f'{f} tick <= 0.3 ms median (N={n0}, daqp warm)',
                        'value': r['tick_ms']['median'],
                        'met': r['tick_ms']['median'] <= TARGETS['adaptive_tick_ms'],
                        'combination': (n0, f, 'daqp', 'warm')})
    if len(ns) >= 2:
        for b in {r['backend'] for r in rows}:
            mode = 'warm' if b == 'daqp' else 'cold'
            lo, hi = _row(rows, ns[0], 'bounded', b, mode), _row(rows, ns[-1], 'bounded', b,
                                                                 mode)
            if lo and hi and lo['success'] > 0 and hi['success'] > 0:
                exponent = float(np.log(hi['tick_ms']['median'] / lo['tick_ms']['median'])
                                 / np.log(ns[-1] / ns[0]))
                out.append({'target': f'bounded growth <= O(N) ({b} {mode}, N {ns[0]}..'
                            f'{ns[-1]}): exponent of the median tick', 'value': exponent,
                            'met': exponent <= TARGETS['bounded_growth_exponent'],
                            'combination': (ns[-1], 'bounded', b, mode)})
    return out + _other_targets(data)


def _other_targets(data: dict) -> list[dict]:
    """Return the targets of the node latency, the IK tick and the physics walk, if measured."""
    out = []
    node = data.get('node') or {}
    if node.get('available'):
        v = node['latency_ms']['median']
        out.append({'target': 'node latency <= 1 ms median', 'value': v,
                    'met': v <= TARGETS['node_latency_ms'], 'combination': None})
    ik = data.get('ik') or {}
    if ik.get('available'):
        v = ik['tick_ms']['median']
        out.append({'target': 'IK tick <= 1 ms median', 'value': v,
                    'met': v <= TARGETS['ik_tick_ms'], 'combination': None})
    phys = data.get('physics') or {}
    if phys.get('available'):
        v = phys['real_time_factor']
        out.append({'target': 'physics walk >= 10x real time per core (CPU time)', 'value': v,
                    'met': v >= TARGETS['physics_real_time_factor'], 'combination': None})
    return out


def profile_combination(instances: list[dict], formulation: str, backend: str, cold: bool,
                        top: int = 8) -> str:
    """Profile a replay with cProfile; return the ``top`` functions by own time as text."""
    prof = cProfile.Profile()
    prof.enable()
    replay(instances, formulation, backend, cold, 1, 3.0)
    prof.disable()
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats('tottime').print_stats(top)
    lines = [ln for ln in buf.getvalue().splitlines() if ln.strip()]
    start = next((i for i, ln in enumerate(lines) if 'ncalls' in ln), 0)
    return '\n'.join(lines[start:start + top + 1])


# ---------------------------------------------------------------------- output
def markdown_report(data: dict) -> str:
    """Markdown: machine, the results table, cross-checks, node/IK, targets."""
    m = data['machine']
    s = data['settings']
    lines = [f"Machine: {m['cpu']} ({m['cores']} cores, affinity {m['affinity']}), "
             f"Python {m['python']}, NumPy {m['numpy']}.",
             f"Instances: closed-loop walk of {s['ticks']} ticks, push {s['push']} N on ticks "
             f"{s['push_ticks'][0]}..{s['push_ticks'][1] - 1}; {s['repeats']} replays, at most "
             f"{s['budget']} s per combination. Times in ms (median, p90 in brackets).", '',
             '| N | formulation | backend | start | tick | update | solve | iterations | '
             'solved | max dZ vs quadprog [m] |',
             '|---|---|---|---|---|---|---|---|---|---|']
    for r in data['results']:
        lines.append(
            f"| {r['N']} | {r['formulation']} | {r['backend']} | {r['mode']} | "
            f"{r['tick_ms']['median']:.3f} ({r['tick_ms']['p90']:.3f}) | "
            f"{r['update_ms']['median']:.3f} | {r['solve_ms']['median']:.3f} | "
            f"{r['iterations']['median']:.0f} | {100 * r['success']:.0f} % | "
            f"{r['zmp_error_vs_quadprog']:.1e} |")
    growth = [r for r in data['results'] if (r['formulation'], r['backend'], r['mode']) ==
              ('bounded', 'daqp', 'warm') and 'bare_ms' in r]
    if growth:
        lines += ['', 'Bounded (16), daqp warm, against a bare `daqp.solve` of the same QP in the '
                  'same run:', '', '| N | tick | bare solve | tick / bare |', '|---|---|---|---|']
        lines += [f"| {r['N']} | {r['tick_ms']['median']:.3f} | {r['bare_ms']['median']:.3f} | "
                  f"{r['tick_ms']['median'] / max(r['bare_ms']['median'], 1e-12):.1f} |"
                  for r in growth]
    if data.get('cross'):
        lines += ['', '| N | backend | max dZ bounded vs jerk [m] |', '|---|---|---|']
        lines += [f"| {c['N']} | {c['backend']} | {c['bounded_vs_jerk_zmp']:.1e} |"
                  for c in data['cross']]
    node, ik = data.get('node') or {}, data.get('ik') or {}
    lines.append('')
    if node.get('available'):
        lines.append(f"Node ({node['formulation']}): com_state published -> all outputs "
                     f"published {node['latency_ms']['median']:.3f} ms median "
                     f"(p90 {node['latency_ms']['p90']:.3f}); `_on_tick` "
                     f"{node['tick_ms']['median']:.3f} ms.")
    elif node:
        lines.append(f"Node latency: not measured ({node.get('reason')}).")
    if ik.get('available'):
        lines.append(f"Whole-body IK tick (100 Hz, NAO): {ik['tick_ms']['median']:.3f} ms "
                     f"median (p90 {ik['tick_ms']['p90']:.3f}, max {ik['tick_ms']['max']:.3f}).")
    phys = data.get('physics') or {}
    if phys.get('available'):
        lines.append(f"MuJoCo walk ({phys['steps']} steps of {phys['step_length']} m, "
                     f"{phys['formulation']}): {phys['cpu_ms_per_sim_s']:.1f} ms CPU per "
                     f"simulated second, real-time factor {phys['real_time_factor']:.1f} "
                     f"(CPU; wall {phys['real_time_factor_wall']:.1f}), median of "
                     f"{phys['repeats']}.")
    if data.get('targets'):
        lines += ['', '| target | measured | met |', '|---|---|---|']
        lines += [f"| {t['target']} | {t['value']:.3g} | {'yes' if t['met'] else 'no'} |"
                  for t in data['targets']]
    return '\n'.join(lines) + '\n'


def run(args: argparse.Namespace) -> int:
    """Run the benchmark from parsed arguments; print, and write JSON/markdown if asked."""
    if args.pin_core:
        try:
            os.sched_setaffinity(0, {0})
        except (AttributeError, OSError) as exc:
            print(f'cannot pin to CPU 0: {exc}', file=sys.stderr)
    data = run_bench(args.n, args.repeats, args.ticks, args.budget, args.formulations,
                     args.backends, args.push, args.proxsuite_max_n)
    if not args.no_physics:         # next to the LIPM tick: the whole loop in physics
        data['physics'] = bench_physics(repeats=args.physics_repeats)
    if not args.no_node:
        data['node'] = bench_node('bounded')
        data['node_l1'] = bench_node('l1')
    if not args.no_ik:
        data['ik'] = bench_ik()
    data['targets'] = check_targets(data)
    print('\nTargets:')
    profiled = set()
    for t in data['targets']:
        print(f"  [{'met ' if t['met'] else 'MISS'}] {t['target']}: {t['value']:.3g}")
        combo = t['combination']
        if t['met'] or args.no_profile or combo is None or combo in profiled:
            continue
        profiled.add(combo)
        N, f, b, mode = combo
        r = _row(data['results'], N, f, b, mode)
        if r:
            tick, upd, sol = (r[k]['median'] for k in ('tick_ms', 'update_ms', 'solve_ms'))
            print(f'    split of the median tick {tick:.3f} ms: update (window + QP build) '
                  f'{upd:.3f}, solve {sol:.3f}, rest (decode, rollout, divergence check) '
                  f'{max(tick - upd - sol, 0.0):.3f}')
        instances = record_instances(N, args.ticks, args.push)
        for inst in instances:
            inst['N'] = N
        text = profile_combination(instances, f, b, mode == 'cold')
        t['profile'] = text
        print(f'    profile of {combo} (top functions by own time):')
        print('    ' + text.replace('\n', '\n    '))
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as fh:
            json.dump(data, fh, indent=1, default=str)
    if args.markdown:
        with open(args.markdown, 'w', encoding='utf-8') as fh:
            fh.write(markdown_report(data))
    return 0
