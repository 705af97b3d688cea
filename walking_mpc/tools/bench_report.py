# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The bench's speed targets and its report.

Which figure of :mod:`walking_mpc.tools.bench` meets which target, the Markdown table of a run.
"""
from __future__ import annotations

import numpy as np


def stats(values) -> dict:
    """Summary (median, p90, max, ...) of timings; the same keys for every figure."""
    a = np.asarray(values, dtype=float)
    if not a.size:
        return {'median': float('nan'), 'p90': float('nan'), 'max': float('nan')}
    return {'median': float(np.median(a)), 'p90': float(np.percentile(a, 90)),
            'max': float(np.max(a))}


TARGETS = {'bounded_tick_ms': 0.1, 'bounded_tick_over_bare': 12.0, 'adaptive_tick_ms': 0.3,
           'node_latency_ms': 1.0, 'ik_tick_ms': 1.0, 'bounded_growth_exponent': 1.0,
           'physics_real_time_factor': 10.0}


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


def result_row(rows, N, f, b, mode):
    """Return the result of horizon N, formulation f, backend b, mode (None if not run)."""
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
    b0 = result_row(rows, n0, 'bounded', 'daqp', 'warm')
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
            rb = result_row(rows, N, 'bounded', b, 'cold')
            rj = result_row(rows, N, 'jerk', b, 'cold')
            if rb and rj:
                ratio = rj['tick_ms']['median'] / max(rb['tick_ms']['median'], 1e-12)
                out.append({'target': f'bounded faster than jerk (N={N}, {b}, cold): '
                            'jerk/bounded tick', 'value': ratio, 'met': ratio > 1.0,
                            'combination': (N, 'bounded', b, 'cold')})
    for f in ('l1', 'linf'):
        r = result_row(rows, n0, f, 'daqp', 'warm')
        if r:
            out.append({'target': f'{f} tick <= 0.3 ms median (N={n0}, daqp warm)',
                        'value': r['tick_ms']['median'],
                        'met': r['tick_ms']['median'] <= TARGETS['adaptive_tick_ms'],
                        'combination': (n0, f, 'daqp', 'warm')})
    if len(ns) >= 2:
        for b in {r['backend'] for r in rows}:
            mode = 'warm' if b == 'daqp' else 'cold'
            lo = result_row(rows, ns[0], 'bounded', b, mode)
            hi = result_row(rows, ns[-1], 'bounded', b, mode)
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
                     f"(p90 {node['latency_ms']['p90']:.3f}); `on_tick` "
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
