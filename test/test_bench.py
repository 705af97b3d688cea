# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""Tests of ``walking-mpc bench``: JSON structure, bounded = jerk on recorded instances."""
import argparse
import json

import numpy as np

from walking_mpc.qp.formulations import Bounded, Jerk
from walking_mpc.qp.objective import LmpcObjective
from walking_mpc.qp.solvers import make_backend
from walking_mpc.tools import bench, bench_loops, bench_report
from walking_mpc.window import build_window


def test_bench_json_structure(tmp_path):
    """A tiny run (N=15, 3 repeats) writes the documented JSON and markdown."""
    parser = argparse.ArgumentParser()
    bench.add_arguments(parser)
    out, md = tmp_path / 'bench.json', tmp_path / 'bench.md'
    args = parser.parse_args(['--n', '15', '--repeats', '3', '--ticks', '40', '--budget', '1',
                              '--formulations', 'bounded', 'jerk', 'l1', '--backends', 'daqp',
                              'quadprog', '--no-node', '--no-ik', '--no-physics', '--no-profile',
                              '--json', str(out), '--markdown', str(md)])
    assert bench.run(args) == 0
    data = json.loads(out.read_text())
    assert {'machine', 'settings', 'results', 'cross', 'targets'} <= set(data)
    assert data['machine']['python'] and data['machine']['numpy']
    combos = {(r['N'], r['formulation'], r['backend'], r['mode']) for r in data['results']}
    assert (15, 'bounded', 'daqp', 'warm') in combos
    assert (15, 'bounded', 'daqp', 'cold') in combos
    assert (15, 'l1', 'quadprog', 'cold') in combos
    for r in data['results']:
        keys = ('tick_ms', 'update_ms', 'solve_ms')
        if (r['formulation'], r['backend']) == ('bounded', 'daqp'):
            keys += ('bare_ms',)         # the bare daqp.solve of the same QP
        for key in keys:
            assert set(r[key]) == {'median', 'p90', 'max'}
        assert r['samples'] >= r['instances'] > 0
        assert 0.0 <= r['success'] <= 1.0
    assert '| N | formulation |' in md.read_text()
    assert '| N | tick | bare solve | tick / bare |' in md.read_text()
    assert any('bare daqp.solve' in t['target'] for t in data['targets'])


def test_bench_physics_reports_cpu_time_per_simulated_second():
    """The MuJoCo walk figure: its fields, the ratio it reports, its target and report line."""
    lines = []
    out = bench_loops.bench_physics(steps=2, repeats=1, log=lines.append)
    assert out['available'] and not out['fallen'] and out['formulation'] == 'bounded'
    assert out['sim_time_s'] > 1.0 and len(out['cpu_s']) == 1
    cpu = out['cpu_s'][0]
    assert out['real_time_factor'] == out['sim_time_s'] / cpu
    assert out['cpu_ms_per_sim_s'] == 1e3 * cpu / out['sim_time_s']
    assert 'ms CPU per simulated second' in lines[0]
    targets = bench_report.check_targets({'results': [], 'physics': out})
    assert [t['target'] for t in targets] == ['physics walk >= 10x real time per core '
                                              '(CPU time)']
    assert targets[0]['value'] == out['real_time_factor']
    data = {'machine': bench.machine_info(), 'results': [], 'physics': out, 'targets': targets,
            'settings': {'ticks': 0, 'push': 0.0, 'push_ticks': (0, 0), 'repeats': 1,
                         'budget': 0.0}}
    assert 'MuJoCo walk (2 steps of 0.04 m, bounded)' in bench_report.markdown_report(data)


def test_bounded_equals_jerk_on_recorded_instances():
    """
    Independent check: the bounded (16) and jerk QPs give the same ZMP on the same windows.

    Built and solved here directly (not through the bench's replay), with quadprog.
    """
    instances = bench.record_instances(15, ticks=40)
    cfg = bench.make_config(15, 'bounded')
    objective = LmpcObjective.from_config(cfg)
    bounded, jerk = Bounded(objective, cfg), Jerk(objective, cfg)
    qp_solver = make_backend('quadprog')
    worst = 0.0
    for inst in instances[::3]:
        tl = inst['timeline'].copy()
        tl.land(inst['tick'])
        win = build_window(tl, inst['tick'], 15, cfg.mpc, adapt_feet=False)
        g = objective.gradient(inst['state'], win.zmp_ref)
        qb = bounded.build(win, inst['state'], g)
        sb = qp_solver.solve(qb)
        qj = jerk.build(win, inst['state'], g)
        sj = qp_solver.solve(qj)
        assert sb.found and sj.found
        worst = max(worst, float(np.max(np.abs(bounded.decode(qb, sb.x)[0]
                                               - jerk.decode(qj, sj.x)[0]))))
    assert worst < 1e-6
