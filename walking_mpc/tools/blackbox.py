# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
``walking-mpc blackbox``: the installed nodes as separate processes, with a faulty estimator.

Each run starts fresh ``lipm_simulator`` and ``walking_pattern_generator`` processes (the
installed executables, wall time, a private DDS domain on this machine). The simulator's
estimates go out on ``plant/com_state`` and ``plant/zmp_measured``; a relay in this process
forwards them to the generator's ``com_state`` and ``zmp_measured``, applying one fault
(drop, delay, thin, corrupt) at about ``FAULT_AT`` s of the walk (``plans/forward.yaml``). A
walk is *lost* when the simulator reports a fall, the generator's ``com`` is more than
``LOST_DISTANCE`` from the plant state of the same time, or the generator reports
``diverging``; a run *crashed* when a process died, *hung* when the generator published
nothing for 1 s; a corrupted estimate (NaN, future stamp, wrong position or velocity:
every message of one generator period) that the generator reported (a drop reason, a
rejected or blended estimate, a WARN/ERROR on ``/diagnostics``) is a *clear error*.

Process faults (``--process``, :data:`PROCESS_FAULTS`, issue 21), velocity mode (``cmd_vel``
0.08 m/s from the relay at 10 Hz, no plan file): the generator killed (SIGKILL) and started
again at once, the generator or the simulator stopped (SIGSTOP) for 2 s, the IK (started for
these cases only) stopped for 0.5 s, ROS time (``/clock``, published by the relay; every
node with ``use_sim_time``) jumping 5 s forward or back to 0. A process-fault walk is also
*lost* when the plant has not walked on by 5 cm in the last 2.5 s observed; *hung* does not
count the fault's own silence (up to 30 s for a restart); *reported* when a node said so on
``/diagnostics`` (a status naming a stale plan, a stall or a time jump). The IK cases measure
the largest joint step between consecutive ``joint_targets`` before and after the fault.
"""
from __future__ import annotations

import argparse
import json
import os
import time

from walking_mpc.tools.domain import ros_domain_id
from walking_mpc.tools.blackbox_process import PROCESS_FAULTS, run_process
from walking_mpc.tools.blackbox_relay import CORRUPT, hung_or_crashed, Relay, RUN_FOR, \
    shut_down, start_nodes

# name: (topic, what the relay does) -- see Relay.forward
FAULTS = {
    'none': None,
    'drop_1_zmp': ('zmp', 'drop', 1),
    'drop_5_zmp': ('zmp', 'drop', 5),
    'drop_5_com': ('com', 'drop', 5),
    'silent_1s': ('both', 'drop_for', 1.0),
    'zmp_10hz': ('zmp', 'thin', 10),
    'delay_zmp_30ms': ('zmp', 'delay', 0.03),
    'nan_zmp': ('zmp', 'nan', 1),
    'future_zmp': ('zmp', 'future', 0.3),
    'future_com': ('com', 'future', 0.3),
    'com_off_1cm': ('com', 'offset', 0.01),
    'com_off_3cm': ('com', 'offset', 0.03),
    'com_off_10cm': ('com', 'offset', 0.1),
    'com_off_10m': ('com', 'offset', 10.0),
    'vel_off_0.05': ('com', 'velocity', 0.05),
    'vel_off_0.5': ('com', 'velocity', 0.5),
    'vel_90': ('com', 'velocity', 90.0),
    'zmp_off_10m': ('zmp', 'offset', 10.0),
}


def run_case(name: str, fault, log_dir: str) -> dict:
    """One fresh start of both nodes with one fault."""
    import rclpy
    domain = ros_domain_id()     # the user's ROS_DOMAIN_ID, else random in 1..101
    os.makedirs(log_dir, exist_ok=True)
    procs = start_nodes(domain, log_dir)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('blackbox_relay', context=ctx)
    relay = Relay(node, fault)
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    result = {'case': name, 'crashed': False, 'hung': False}
    try:
        deadline = time.monotonic() + 30.0          # start-up (imports) included
        while relay.start is None and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.01)
        if relay.start is None:
            result['hung'] = True
        else:
            while time.monotonic() - relay.start < RUN_FOR:
                ex.spin_once(timeout_sec=0.005)
                relay.flush()
                verdict = hung_or_crashed(relay, procs, time.monotonic())
                if verdict:
                    result[verdict] = True
                    break
    finally:
        shut_down(ex, node, ctx, procs)
    corrupt = fault is not None and fault[1] in CORRUPT
    result.update({'lost': bool(relay.lost), 'why': relay.lost,
                   'clear_error': relay.reported if corrupt else None,
                   'exit_codes': [p.returncode for p in procs]})
    return result


def run_all(baseline: int = 20, log=print, out_dir: str = 'blackbox_logs') -> list[dict]:
    """``baseline`` fault-free fresh starts, then each fault of FAULTS once."""
    rows = []
    cases = [('none', None)] * baseline + [(k, v) for k, v in FAULTS.items() if v is not None]
    for i, (name, fault) in enumerate(cases):
        row = run_case(name, fault, os.path.join(out_dir, f'{i:02d}_{name}'))
        rows.append(row)
        log(f"{name:16s} lost={row['lost']!s:5s} crashed={row['crashed']!s:5s} "
            f"hung={row['hung']!s:5s} clear_error={row['clear_error']}  {row['why']}")
    return rows


def table(rows: list[dict]) -> str:
    """Markdown table: per case, tries, crashes, hangs, walks lost, clear error (and more)."""
    process = any('restart_to_output' in r for r in rows)
    lines = ['| case | tries | crashed | hung | walks lost | clear error |' +
             (' restart -> output [s] | joint step before / after [rad] |' if process else ''),
             '|---|---|---|---|---|---|' + ('---|---|' if process else '')]
    for name in dict.fromkeys(r['case'] for r in rows):
        rs = [r for r in rows if r['case'] == name]
        clear = ('-' if rs[0]['clear_error'] is None else
                 f"{sum(bool(r['clear_error']) for r in rs)}/{len(rs)}")
        line = (f"| {name} | {len(rs)} | {sum(r['crashed'] for r in rs)} | "
                f"{sum(r['hung'] for r in rs)} | {sum(r['lost'] for r in rs)} | {clear} |")
        if process:
            restart = [f"{r['restart_to_output']:.1f}" for r in rs
                       if r.get('restart_to_output') is not None]
            steps = [f"{r['joint_step_before']:.3f} / {r['joint_step_after']:.3f}" for r in rs
                     if r.get('joint_step_after') is not None
                     and r.get('joint_step_before') is not None]
            line += f" {', '.join(restart) or '-'} | {', '.join(steps) or '-'} |"
        lines.append(line)
    return '\n'.join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``blackbox`` options."""
    parser.add_argument('--baseline', type=int, default=20, help='fault-free fresh starts')
    parser.add_argument('--json', help='write the rows as JSON')
    parser.add_argument('--logs', default='blackbox_logs', help='node logs per run')
    parser.add_argument('--process', action='store_true',
                        help='the process faults (kill + restart, SIGSTOP, /clock jumps) instead')
    parser.add_argument('--repeats', type=int, default=3, help='--process: runs per fault')
    parser.add_argument('--only', nargs='*', choices=sorted(PROCESS_FAULTS),
                        help='--process: only these faults')


def run(args: argparse.Namespace) -> int:
    """Run the cases, print the table; 1 if a walk was lost, a node crashed or hung."""
    if getattr(args, 'process', False):
        rows = run_process(args.repeats, out_dir=args.logs, only=args.only)
    else:
        rows = run_all(args.baseline, out_dir=args.logs)
    print(table(rows))
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as fh:
            json.dump(rows, fh, indent=1)
    bad = any(r['lost'] or r['crashed'] or r['hung'] for r in rows)
    return 1 if bad else 0
