# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The ``walking-mpc`` command: simulate, demo, plot, bench, physics, campaign, pushmap.

``simulate`` runs the closed loop on the LIPM in plain Python (no ROS); ``demo`` runs the ROS 2
nodes in one process; ``plot`` draws figures from a rosbag2 bag; ``bench`` times the
formulations and solver backends; ``physics`` walks NAO closed loop in MuJoCo (no ROS);
``campaign`` runs many such walks with random pushes on dask.distributed; ``pushmap`` finds the
largest survivable push per phase and direction by bisection on the same engine.
``simulate``'s options and printout are here (its loop is :mod:`walking_mpc.simulation`, its
figures :mod:`walking_mpc.tools.figures`); every other subcommand lives in its own module and
is imported only when used, so ``simulate`` never imports rclpy, MuJoCo or Pinocchio (nor
matplotlib without ``--plot``/``--compare``).
"""
from __future__ import annotations

import argparse
import json
import math
import sys

from .exceptions import ConfigError, WalkingMpcError
from .params import FORMULATIONS, SOLVERS
from .simulation import Push, simulate
from .walk_options import add_walk_arguments, walk_from_args

#: ``simulate --compare``: the paper's Fig. 3-5 (``jerk`` is ``bounded`` in another variable)
COMPARED = tuple(f for f in FORMULATIONS if f != 'jerk')


def add_simulate_arguments(p) -> None:
    """Add the options of ``walking-mpc simulate`` to ``p``."""
    add_walk_arguments(p)
    p.add_argument('--solver', choices=SOLVERS)
    p.add_argument('--duration', type=float, help='[s] simulated time')
    p.add_argument('--push', nargs=4, type=float, metavar=('FX', 'FY', 'START', 'DURATION'),
                   help='force [N] on the CoM from START for DURATION [s]')
    p.add_argument('--json', help='write the log as JSON')
    p.add_argument('--plot', help='write the paper-style figure (PNG)')
    p.add_argument('--compare', help='write a comparison PNG of all formulations on the push')


def run_simulate(args) -> int:
    """Run ``walking-mpc simulate``; prints a summary, returns 0 (1 on a config error)."""
    try:
        if args.duration is not None and not 0.0 < args.duration < float('inf'):
            raise ConfigError('--duration', args.duration, 'a positive number of seconds')
        if args.push and not (all(map(math.isfinite, args.push)) and args.push[2] >= 0.0
                              and args.push[3] > 0.0):
            raise ConfigError('--push', args.push, 'finite FX FY [N], START >= 0 and '
                              'DURATION > 0 [s]')
        config, plan, goal = walk_from_args(args, solver=args.solver)
        push = Push(*args.push) if args.push else None
        log = simulate(config, plan, goal, args.duration, push)
    except (OSError, WalkingMpcError) as exc:
        print(f'walking-mpc simulate: error: {exc}', file=sys.stderr)
        return 1
    s = log.summary()
    print(f'formulation {s["formulation"]}: {s["steps_taken"]} steps, '
          f'{len(log.samples)} samples of {config.mpc.sampling_period} s')
    back = s['feet_back_on_reference_at']
    print(f'  largest foot displacement {1000 * s["max_foot_displacement"]:.2f} mm; '
          + ('feet never moved' if s['max_foot_displacement'] <= 1e-6 else
             'feet not back on the references' if back is None else
             f'every step from t = {back:.1f} s on lands on its reference'))
    print(f'  diverged: {s["diverged"]}'
          + (f' (from t = {s["first_divergence_at"]:.1f} s: the fixed feet cannot absorb the '
             'push)' if s['diverged'] else ''))
    if s['fallen']:
        print(f'  fallen at t = {s["fall_time"]:.1f} s: {s["fall_reason"]}')
    if config.mpc.step_timing:
        print(f'  step timing: {s["retimed_ticks"]} tick(s) landed a swing sooner')
    print(f'  fallbacks {s["fallbacks"]}; solve median {s["solve_ms_median"]:.3f} ms, max '
          f'{s["solve_ms_max"]:.3f} ms; tick median {s["tick_ms_median"]:.3f} ms')
    if s['max_xi_bound_l1'] is None:
        print('  exact-penalty bound on xi (Section V-E): not computed (l1 and linf only)')
    else:
        print(f'  exact-penalty bound on xi (Section V-E), median / max over ticks: l1 '
              f'{s["median_xi_bound_l1"]:.0f} / {s["max_xi_bound_l1"]:.3g}, linf '
              f'{s["median_xi_bound_linf"]:.0f} / {s["max_xi_bound_linf"]:.3g} (feet move only '
              'where the bound exceeds xi)')
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as fh:
            json.dump(log.to_json(), fh, indent=1)
        print(f'  wrote {args.json}')
    if args.plot:
        from .tools.figures import save_plot
        save_plot(log, args.plot)
        print(f'  wrote {args.plot}')
    if args.compare:
        from .tools.figures import save_comparison
        logs = []
        for f in COMPARED:
            logs.append(simulate(config.replace(mpc={'formulation': f}), plan, goal,
                                 args.duration, push))
        save_comparison(logs, args.compare)
        print(f'  wrote {args.compare}')
    return 0


#: subcommand -> (module with ``add_arguments(parser)`` and ``run(args)``, help)
SUBCOMMANDS = {
    'demo': ('walking_mpc.tools.demo', 'ROS 2 demo in one process'),
    'plot': ('walking_mpc.tools.plot', 'plots from a rosbag2 bag'),
    'bench': ('walking_mpc.tools.bench', 'benchmark'),
    'jitter': ('walking_mpc.tools.jitter',
               'closed loop under late and skipped ticks (simulated clock)'),
    'blackbox': ('walking_mpc.tools.blackbox', 'installed nodes with a faulty estimator relay'),
    'physics': ('walking_mpc.physics.report', 'closed-loop walk of NAO in MuJoCo (no ROS)'),
    'campaign': ('walking_mpc.campaign.report',
                 'many physics walks with random pushes (dask.distributed)'),
    'interfaces': ('walking_mpc.tools.interfaces',
                   'build the nao_lola / biped_interfaces message packages (pip-only machines)'),
    'pushmap': ('walking_mpc.pushmap.report',
                'largest survivable push per phase and direction, by bisection (LIPM or '
                'MuJoCo, dask.distributed)'),
    'config': ('walking_mpc.tools.config_path',
               'print the path of an installed configuration file (for --params-file)'),
}


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """
    Argument parser of every subcommand.

    :param command: The subcommand about to run: only its module is imported (MuJoCo, rclpy
        and matplotlib load only for the subcommands that use them); None imports every one.
    """
    parser = argparse.ArgumentParser(prog='walking-mpc', description=__doc__.split('\n\n')[0])
    sub = parser.add_subparsers(dest='command', required=True)
    add_simulate_arguments(sub.add_parser('simulate',
                                          help='closed-loop LIPM simulation (no ROS)'))
    for name, (module, text) in SUBCOMMANDS.items():
        p = sub.add_parser(name, help=text)
        p.set_defaults(module=module)
        if command not in (None, name):
            continue
        try:
            mod = __import__(module, fromlist=['add_arguments'])
            mod.add_arguments(p)
        except ImportError as exc:   # optional parts (ROS, MuJoCo) missing: say so when used
            p.set_defaults(import_error=str(exc))
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``walking-mpc``."""
    argv = sys.argv[1:] if argv is None else list(argv)
    command = next((a for a in argv if not a.startswith('-')), None)
    args = build_parser(command).parse_args(argv)
    if getattr(args, 'import_error', None):
        print(f'walking-mpc {args.command}: unavailable ({args.import_error})', file=sys.stderr)
        return 2
    try:
        if args.command == 'simulate':
            return run_simulate(args)
        mod = __import__(args.module, fromlist=['run'])
        return int(mod.run(args) or 0)
    except (OSError, WalkingMpcError) as exc:      # bad paths, full disks, refused inputs
        print(f'walking-mpc {args.command}: error: {exc}', file=sys.stderr)
        return 1


__all__ = ['add_simulate_arguments', 'add_walk_arguments', 'build_parser', 'main',
           'run_simulate', 'walk_from_args']

if __name__ == '__main__':
    sys.exit(main())
