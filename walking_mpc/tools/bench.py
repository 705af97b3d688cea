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
``on_tick`` computed and every output published), the whole-body IK tick and the closed-loop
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
from walking_mpc.qp.solvers import make_backend
from walking_mpc.tools.bench_loops import bench_ik, bench_node, bench_physics
from walking_mpc.tools.bench_report import (check_targets, format_row, markdown_report,
                                            result_row, stats)

BACKENDS = SOLVERS


PUSH_TICKS = (30, 34)         # push on [3.0, 3.4) s: the single support of step 5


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
                            row[key + '_ms'] = {k: v * 1e3 for k, v in stats(r[key]).items()}
                    row['iterations'] = {k: v for k, v in stats(r['iterations']).items()}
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
        r = result_row(data['results'], N, f, b, mode)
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
