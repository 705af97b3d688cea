"""
The ``walking-mpc`` command: simulate, demo, plot, bench, physics.

``simulate`` runs the closed loop on the LIPM in plain Python (no ROS); ``demo`` runs the ROS 2
nodes in one process; ``plot`` draws figures from a rosbag2 bag; ``bench`` times the
formulations and solver backends; ``physics`` walks NAO closed loop in MuJoCo (no ROS). Each
subcommand lives in its own module and is imported only
when used, so ``simulate`` never imports rclpy.
"""
from __future__ import annotations

import argparse
import sys

from .exceptions import WalkingMpcError


def build_parser() -> argparse.ArgumentParser:
    """Argument parser of every subcommand."""
    parser = argparse.ArgumentParser(prog='walking-mpc', description=__doc__.split('\n\n')[0])
    sub = parser.add_subparsers(dest='command', required=True)
    from .simulation import add_arguments as sim_args
    sim_args(sub.add_parser('simulate', help='closed-loop LIPM simulation (no ROS)'))
    for name, module, text in (('demo', 'walking_mpc.tools.demo', 'ROS 2 demo in one process'),
                               ('plot', 'walking_mpc.tools.plot', 'plots from a rosbag2 bag'),
                               ('bench', 'walking_mpc.tools.bench', 'benchmark'),
                               ('jitter', 'walking_mpc.tools.jitter',
                                'closed loop under late and skipped ticks (simulated clock)'),
                               ('blackbox', 'walking_mpc.tools.blackbox',
                                'installed nodes with a faulty estimator relay'),
                               ('physics', 'walking_mpc.physics.report',
                                'closed-loop walk of NAO in MuJoCo (no ROS)')):
        p = sub.add_parser(name, help=text)
        p.set_defaults(module=module)
        try:
            mod = __import__(module, fromlist=['add_arguments'])
            mod.add_arguments(p)
        except ImportError as exc:   # optional parts (ROS) missing: say so when used
            p.set_defaults(import_error=str(exc))
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``walking-mpc``."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, 'import_error', None):
        print(f'walking-mpc {args.command}: unavailable ({args.import_error})', file=sys.stderr)
        return 2
    try:
        if args.command == 'simulate':
            from .simulation import run_cli
            return run_cli(args)
        mod = __import__(args.module, fromlist=['run'])
        return int(mod.run(args) or 0)
    except (OSError, WalkingMpcError) as exc:      # bad paths, full disks, refused inputs
        print(f'walking-mpc {args.command}: error: {exc}', file=sys.stderr)
        return 1


if __name__ == '__main__':
    sys.exit(main())
