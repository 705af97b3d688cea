# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Push scan and ablation of the physics closed loop: ``python3 -m walking_mpc.physics.scan``.

Push scan: for each formulation (bounded, l1, l-inf), each push start t0 over one gait cycle
(one single + double support per foot, 1.2 s at the default gait) and each lateral force
F_y on a grid, one closed-loop 10-step walk in MuJoCo (:func:`run_physics`, push duration
``--push-duration``). The largest force survived at a phase is the largest F such that every
grid force up to F walked without a fall. Writes a markdown table and a figure.

Ablation: the same walk with the pieces of the loop switched off one at a time, unpushed and
pushed, to measure what each changes.

``--sensors ablation`` / ``--sensors targets``: NAO's sensors (``SENSOR_VARIANTS``, 10-step
walks; ``TARGETS``, the walks of issue 20's targets) over ``--seeds``, a table of outcomes and
medians.

Runs use a process pool (``--jobs``); every run is deterministic. Both run on ideal sensors
(``SensorParams.ideal()``, the loop the tables of docs/physics.md were measured on) unless
a job says ``'sensors': 'nao'``.
"""
from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from ..footsteps import straight_plan
from ..params import WalkingConfig
from ..simulation import Push
from .estimator import EstimatorParams
from .model_error import ModelError
from .report import summary
from .sensors import SensorParams
from .stabilizer import StabilizerParams
from .walk import PhysicsParams, run_physics

FORMULATIONS = ('bounded', 'l1', 'linf')
# lines of the scan: name -> (formulation, variant); the last is the baseline of PHYSICS
# measurements: the plan ignores the push (open loop), no stabilizer
LINES = {'bounded': ('bounded', 'full (default)'), 'l1': ('l1', 'full (default)'),
         'linf': ('linf', 'full (default)'),
         'bounded, gated admittance': ('bounded', 'admittance gated by the force estimate'),
         'l1, gated admittance': ('l1', 'admittance gated by the force estimate'),
         'linf, gated admittance': ('linf', 'admittance gated by the force estimate'),
         'bounded, open loop': ('bounded', 'open loop, no stabilizer')}

# name -> (PhysicsParams changes, EstimatorParams changes, StabilizerParams changes)
VARIANTS = {
    'full (default)': ({}, {}, {}),
    'MPC from the estimate itself (lambda = 1)': ({'state_gain': 1.0}, {}, {}),
    'open loop, no stabilizer': ({'feedback': 'open_loop', 'stabilizer': False}, {}, {}),
    'open loop + stabilizer': ({'feedback': 'open_loop'}, {}, {}),
    'raw state + stabilizer': ({'feedback': 'raw'}, {}, {}),
    'no stabilizer': ({'stabilizer': False}, {}, {}),
    'lambda = 1, no stabilizer': ({'stabilizer': False, 'state_gain': 1.0}, {}, {}),
    'no DCM feedback (k_xi = 0)': ({}, {}, {'dcm_gain': 0.0}),
    'no CoM admittance': ({}, {}, {'com_admittance': 0.0}),
    'no servo-sag compensation': ({}, {}, {'sag_time_constant': 0.0}),
    'feet not anchored': ({'anchor_stance': False}, {}, {}),
    'no force state in the filter': ({}, {'sigma_force': 0.0}, {}),
    'force given to the MPC': ({'force_to_mpc': True}, {}, {}),
    'CoM plan blended over 0.1 s': ({'blend_duration': 0.1}, {}, {}),
    'admittance gated by the force estimate': ({}, {}, {'force_gate': 0.5}),
    'lambda = 1, no force state': ({'state_gain': 1.0}, {'sigma_force': 0.0}, {}),
    'lambda = 1, force given to the MPC': ({'state_gain': 1.0, 'force_to_mpc': True}, {}, {}),
    'lambda = 1, CoM plan blended': ({'state_gain': 1.0, 'blend_duration': 0.1}, {}, {}),
}


# NAO's sensors (``--sensors``): name -> (SensorParams changes, EstimatorParams changes on
# EstimatorParams.from_sensors, StabilizerParams changes on StabilizerParams.from_sensors);
# 'today' runs EstimatorParams() and StabilizerParams() (the settings made for ideal sensors)
SENSOR_VARIANTS = {
    'NAO sensors, new default': ({}, {}, {}),
    'attitude from the IMU board': ({}, {'attitude': 'board', 'kinematic_time_constant': 0.0,
                                         'sigma_com': 0.0024}, {}),
    'gyro + accelerometer only (no kinematic tilt)': ({}, {'kinematic_time_constant': 0.0}, {}),
    'no delay compensation': ({}, {'delay_compensation': False}, {}),
    'sigma_com 1 mm (not from the sensors)': ({}, {'sigma_com': 0.001}, {}),
    'CoM admittance 3 / s (the ideal default)': ({}, {}, {'com_admittance': 3.0}),
    'CoM admittance 0': ({}, {}, {'com_admittance': 0.0}),
    'today\'s estimator and stabilizer': ({}, 'today', {}),
    'no delay, new default': ({'sensing_delay': 0.0, 'actuation_delay': 0.0}, {}, {}),
    'no delay, gyro + accelerometer only': ({'sensing_delay': 0.0, 'actuation_delay': 0.0},
                                            {'kinematic_time_constant': 0.0}, {}),
    'no delay, today\'s estimator and stabilizer': ({'sensing_delay': 0.0,
                                                     'actuation_delay': 0.0}, 'today', {}),
}
# the targets: name -> (SensorParams changes, steps, yaw rate per step, model error)
TARGETS = {
    'ideal sensors (previous loop), 10 steps': ('ideal', 10, 0.0, False),
    'NAO sensors, 10 steps': ({}, 10, 0.0, False),
    'NAO sensors, 20 steps, turn 0.1 rad/step': ({}, 20, 0.1, False),
    'NAO sensors + model error, 20 steps, turn': ({}, 20, 0.1, True),
    '2 x noise + model error, 20 steps, turn': ({'noise_scale': 2.0}, 20, 0.1, True),
    '20 + 20 ms delay, 10 steps': ({'sensing_delay': 0.02, 'actuation_delay': 0.02}, 10, 0.0,
                                   False),
}


def _run_sensors(job: dict) -> dict:
    """One walk under NAO's sensors (a ``SENSOR_VARIANTS`` or ``TARGETS`` job)."""
    config = WalkingConfig()
    plan = straight_plan(job['steps'], 0.04, config.gait, job.get('yaw_rate', 0.0))
    seed = job['seed']
    if job['sensors'] == 'ideal':
        sensors = SensorParams.ideal()
    else:
        sensors = SensorParams().replace(**job['sensors'])
    est, stab = job.get('estimator', {}), job.get('stabilizer', {})
    if est == 'today':
        est, stab = EstimatorParams(), StabilizerParams()
    else:
        est = EstimatorParams.from_sensors(sensors, **est)
        stab = StabilizerParams.from_sensors(sensors, **stab)
    error = ModelError.draw(np.random.default_rng([seed, 1])) if job.get('model_error') \
        else None
    log = run_physics(config, plan, sensors=sensors, seed=seed, model_error=error,
                      estimator_params=est, stabilizer_params=stab)
    out = summary(log)
    out.pop('push')
    return {**{k: v for k, v in job.items() if k not in ('sensors', 'estimator',
                                                         'stabilizer')}, **out}


def sensor_table(rows: list, names) -> str:
    """Markdown table per name: walks, outcomes, medians over the seeds."""
    lines = ['| variant | walked | fell / controller loss | CoP - ZMP RMS median (range) [mm] '
             '| servo demand max, median (range) | slip max [mm] |',
             '|---|---|---|---|---|---|']
    for name in names:
        rs = [r for r in rows if r['name'] == name]
        walked = sum(r['outcome'] == 'walked' for r in rs)
        fell = sum(r['outcome'] == 'fell' for r in rs)
        loss = sum(r['outcome'] == 'controller_loss' for r in rs)
        cop = [1000 * r['cop_zmp_rms_m'] for r in rs]
        tau = [r['max_torque_ratio'] for r in rs]
        lines.append(f'| {name} | {walked} / {len(rs)} | {fell} / {loss} | '
                     f'{np.median(cop):.1f} ({min(cop):.1f}-{max(cop):.1f}) | '
                     f'{np.median(tau):.2f} ({min(tau):.2f}-{max(tau):.2f}) | '
                     f'{1000 * max(r["max_slip_m"] for r in rs):.1f} |')
    return '\n'.join(lines)


def sensor_runs(kind: str, seeds, jobs: int) -> tuple[list, list]:
    """Run the ``SENSOR_VARIANTS`` (kind 'ablation', 10 steps) or the ``TARGETS``."""
    grid = []
    if kind == 'ablation':
        for name, (sens, est, stab) in SENSOR_VARIANTS.items():
            grid += [{'name': name, 'sensors': sens, 'estimator': est, 'stabilizer': stab,
                      'steps': 10, 'seed': s} for s in seeds]
        names = list(SENSOR_VARIANTS)
    else:
        for name, (sens, steps, yaw, error) in TARGETS.items():
            grid += [{'name': name, 'sensors': sens, 'steps': steps, 'yaw_rate': yaw,
                      'model_error': error, 'seed': s} for s in seeds]
        names = list(TARGETS)
    with ProcessPoolExecutor(jobs) as pool:
        return list(pool.map(_run_sensors, grid)), names


def _run(job: dict) -> dict:
    config = WalkingConfig().replace(mpc={'formulation': job['formulation']})
    plan = straight_plan(job.get('steps', 10), 0.04, config.gait)
    push = None if job.get('force', 0.0) == 0.0 else \
        Push(0.0, job['force'], job['t0'], job['duration'])
    p, e, s = VARIANTS[job.get('variant', 'full (default)')]
    sensors = SensorParams.ideal() if job.get('sensors', 'ideal') == 'ideal' else \
        SensorParams().scaled(job.get('noise_scale', 1.0))
    est = EstimatorParams(**e) if job.get('sensors', 'ideal') == 'ideal' else \
        EstimatorParams.from_sensors(sensors, **e)
    log = run_physics(config, plan, push=push, params=PhysicsParams(**p),
                      estimator_params=est, stabilizer_params=StabilizerParams(**s),
                      sensors=sensors, seed=job.get('seed', 0))
    out = summary(log)
    out.pop('push')
    return {**job, **out}


def push_scan(forces, phases, duration: float, jobs: int, t_start: float) -> list:
    """Run every (formulation, phase, force) walk; return the rows."""
    grid = [{'line': name, 'formulation': f, 'variant': v, 't0': round(t_start + ph, 3),
             'force': float(F), 'duration': duration}
            for name, (f, v) in LINES.items() for ph in phases for F in forces]
    with ProcessPoolExecutor(jobs) as pool:
        return list(pool.map(_run, grid))


def largest_survived(rows: list, line: str, t0: float) -> float:
    """Largest F such that every grid force up to F walked (0 if the first fell)."""
    best = 0.0
    for r in sorted((r for r in rows if r['line'] == line
                     and r['t0'] == t0), key=lambda r: r['force']):
        if r['fallen']:
            break
        best = r['force']
    return best


def scan_table(rows: list, phases, t_start: float) -> str:
    """Markdown table: largest survived force per formulation and push start."""
    t0s = [round(t_start + p, 3) for p in phases]
    lines = ['| formulation | ' + ' | '.join(f't0 = {t:.1f} s' for t in t0s) + ' |',
             '|---|' + '---|' * len(t0s)]
    for f in LINES:
        lines.append(f'| {f} | ' + ' | '.join(f'{largest_survived(rows, f, t):.1f} N'
                                              for t in t0s) + ' |')
    return '\n'.join(lines)


def save_scan_figure(rows: list, phases, t_start: float, path: str, duration: float) -> None:
    """Largest survived force against push start, one line per formulation."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    t0s = [round(t_start + p, 3) for p in phases]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    styles = {'bounded': 'tab:blue', 'l1': 'tab:orange', 'linf': 'tab:green'}
    for f, m in zip(LINES, 'os^os^x'):
        colour = 'tab:red' if 'open' in f else styles[f.split(',')[0]]
        ax.plot(t0s, [largest_survived(rows, f, t) for t in t0s], marker=m, label=f,
                color=colour, ls=':' if 'open' in f else '--' if 'gated' in f else '-')
    ax.set_xlabel('push start t0 [s] (touch-downs at 0.8 + 0.6 k s)')
    ax.set_ylabel('largest lateral force survived [N]')
    ax.set_title(f'NAO in MuJoCo: lateral push (+y) of {duration} s on the torso')
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def ablation(jobs: int, force: float, t0: float, duration: float) -> list:
    """Every variant unpushed and pushed (bounded)."""
    grid = [{'formulation': 'bounded', 'variant': v, 'force': F, 't0': t0,
             'duration': duration} for v in VARIANTS for F in (0.0, force)]
    with ProcessPoolExecutor(jobs) as pool:
        return list(pool.map(_run, grid))


def ablation_table(rows: list) -> str:
    """Markdown table of the ablation."""
    lines = ['| variant | push [N] | fell at [s] | distance - plan [mm] | CoP - ZMP RMS [mm] | '
             'max slip [mm] | max tilt [deg] | torque demand max | saturated |',
             '|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        fell = f'{r["fall_time"]:.2f}' if r['fallen'] else 'no fall'
        lines.append(f'| {r["variant"]} | {r["force"]:.0f} | {fell} | '
                     f'{1000 * (r["distance"] - r["planned_distance"]):+.1f} | '
                     f'{1000 * r["cop_zmp_rms_m"]:.1f} | {1000 * r["max_slip_m"]:.1f} | '
                     f'{r["max_tilt_deg"]:.1f} | {r["max_torque_ratio"]:.2f} | '
                     f'{100 * r["torque_saturated_fraction"]:.0f} % |')
    return '\n'.join(lines)


def main(argv=None) -> int:
    """Run the scan and/or the ablation; print markdown; write figure and JSON."""
    p = argparse.ArgumentParser(prog='python3 -m walking_mpc.physics.scan',
                                description=__doc__.split('\n\n')[0])
    p.add_argument('--forces', type=float, nargs='+', default=[1, 2, 3, 4, 5, 6, 7, 8, 9, 10])
    p.add_argument('--phases', type=float, nargs='+', default=[0.0, 0.2, 0.4, 0.6, 0.8, 1.0],
                   help='push starts after --t-start [s]')
    p.add_argument('--t-start', type=float, default=2.0, help='[s] start of the gait cycle')
    p.add_argument('--push-duration', type=float, default=0.4, help='[s]')
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--figure', default='docs/physics_push_scan.png')
    p.add_argument('--json', help='write every run as JSON')
    p.add_argument('--ablation', action='store_true', help='run the ablation instead')
    p.add_argument('--ablation-force', type=float, default=4.0, help='[N]')
    p.add_argument('--sensors', choices=('ablation', 'targets'),
                   help='NAO\'s sensors instead: the estimator/stabilizer ablation (10 steps) '
                   'or the issue\'s target walks, over --seeds')
    p.add_argument('--seeds', type=int, nargs='+', default=[0, 1, 2])
    args = p.parse_args(argv)
    if args.sensors:
        rows, names = sensor_runs(args.sensors, args.seeds, args.jobs)
        print(sensor_table(rows, names))
    elif args.ablation:
        rows = ablation(args.jobs, args.ablation_force, args.t_start, args.push_duration)
        print(ablation_table(rows))
    else:
        rows = push_scan(args.forces, args.phases, args.push_duration, args.jobs, args.t_start)
        print(scan_table(rows, args.phases, args.t_start))
        save_scan_figure(rows, args.phases, args.t_start, args.figure, args.push_duration)
        print(f'wrote {args.figure}')
        moved = {f: max((r['max_foot_displacement_m'] for r in rows
                         if r['line'] == f and not r['fallen']), default=0.0)
                 for f in LINES}
        print('largest foot displacement in a walk that did not fall [m]: '
              + ', '.join(f'{f} {v:.3f}' for f, v in moved.items()))
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as fh:
            json.dump(rows, fh, indent=1, default=lambda o: np.asarray(o).tolist())
    return 0


if __name__ == '__main__':
    sys.exit(main())
