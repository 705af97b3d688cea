# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
``walking-mpc jitter``: how late and how often skipped the generator's ticks may be.

The real ``walking_pattern_generator`` and ``lipm_simulator`` nodes run closed loop on a
simulated ROS clock (``use_sim_time``), wired callback to callback in one process, so the
result depends on the injected faults and the seed only, never on the CPU:

* every generator period T, the tick is skipped with probability ``p``, else it runs
  ``U(0, D)`` late (its plan is published then);
* the simulator integrates at 100 Hz and applies a plan from its *arrival*
  (``replay_late_plans`` false), as a robot would: a late plan cannot change the past;
* the demo's scenario: ``cmd_vel`` vx = 0.08 m/s repeated at 10 Hz, optionally a lateral push
  (1.2 N for 0.4 s) from the start of the first single support after 4 s.

A run *walks* when it takes ``--steps`` steps without the generator reporting divergence and
without the simulator falling. The scan reports the largest D (with p = 0) and the largest p
(with D = 0) that walk for every seed, with and without the push, and D and p combined.
"""
from __future__ import annotations

import argparse
import copy
import heapq
import json
import os
import random

from walking_mpc.tools.domain import ros_domain_id

PERIOD_NS = 100_000_000
SIM_STEP_NS = 10_000_000
START_NS = 1_000 * 1_000_000_000
PUSH_FORCE, PUSH_AT, PUSH_DURATION = 1.2, 4.0, 0.4


class _Wire:
    """
    Stands in for a publisher: hands a copy of each message to a callback at once.

    Serialized bytes (the generator publishes its checked CDR images) are deserialized with
    ``msg_type`` first, as a subscription would.
    """

    def __init__(self, deliver=None, msg_type=None):
        self.deliver = deliver
        self.msg_type = msg_type

    def publish(self, msg):
        if self.deliver is None:
            return
        if isinstance(msg, (bytes, bytearray)):
            from rclpy.serialization import deserialize_message
            self.deliver(deserialize_message(bytes(msg), self.msg_type))
        else:
            self.deliver(copy.deepcopy(msg))

    def get_subscription_count(self) -> int:
        return 0 if self.deliver is None else 1


def _set_time(node, t_ns: int) -> None:
    from rclpy.time import Time
    node.get_clock().set_ros_time_override(Time(nanoseconds=int(t_ns)))


def run_once(ctx, delay_max: float, skip: float, push: bool, seed: int,
             formulation: str = 'l1', steps: int = 20, duration: float = 14.5,
             lead_lateness: float | None = None, corrupt=None) -> dict:
    """
    One closed-loop run with injected tick delays and skipped periods.

    :param ctx: An initialised rclpy context (the nodes are created and destroyed on it).
    :param delay_max: D [s]: each tick runs U(0, D) after its sample time.
    :param skip: p: probability that a period's tick does not run at all.
    :param lead_lateness: Override of the generator's ``lead_lateness`` (default: its own).
    :param corrupt: Optional ``f(t_ns, msg) -> msg or None`` applied to every ``com_state``
        on its way to the generator (None drops it): a faulty estimator.
    :return: ``walked``, ``steps``, ``diverged``, ``fallen``, tick statistics.
    """
    from geometry_msgs.msg import Twist, WrenchStamped
    from rclpy.parameter import Parameter
    from walking_mpc.nodes.msgs import ns_to_stamp
    from walking_mpc.nodes.pattern_generator import OUTPUTS as GENERATOR_OUTPUTS
    from walking_mpc.nodes.pattern_generator import PatternGenerator
    from walking_mpc.nodes.simulator import LipmSimulator
    from walking_mpc.tools.demo import single_support_start

    sim_time = Parameter('use_sim_time', value=True)
    overrides = [sim_time, Parameter('mpc.formulation', value=formulation)]
    if lead_lateness is not None:
        overrides.append(Parameter('lead_lateness', value=float(lead_lateness)))
    gen = PatternGenerator(context=ctx, parameter_overrides=overrides)
    sim = LipmSimulator(context=ctx, parameter_overrides=[
        sim_time, Parameter('substeps', value=10), Parameter('push_duration', value=PUSH_DURATION),
        Parameter('replay_late_plans', value=False)])
    try:
        for node in (gen, sim):
            node.destroy_timer(node._timer)          # ticks are run by the event loop below
            node.outputs.update({topic: _Wire() for topic in node.outputs})
        gen.outputs['com_trajectory'] = _Wire(sim._on_com_trajectory,
                                              GENERATOR_OUTPUTS['com_trajectory'])
        if corrupt is None:
            sim.outputs['com_state'] = _Wire(gen._on_com_state)
        else:
            def faulty(msg):
                msg = corrupt(gen.get_clock().now().nanoseconds - START_NS, msg)
                if msg is not None:
                    gen._on_com_state(msg)
            sim.outputs['com_state'] = _Wire(faulty)
        sim.outputs['zmp_measured'] = _Wire(gen._on_zmp_measured)
        rng = random.Random(seed)
        end = START_NS + int(duration * 1e9)
        n_sim = (end - START_NS) // SIM_STEP_NS + 1
        events = [(START_NS + i * SIM_STEP_NS, 0, 'sim') for i in range(n_sim)]
        lateness, ran, skipped = [], 0, 0
        for k in range((end - START_NS) // PERIOD_NS + 1):
            t = START_NS + k * PERIOD_NS
            events.append((t + 1, 2, 'cmd_vel'))
            if k > 0 and rng.random() < skip:
                skipped += 1
                continue
            delay = int(rng.uniform(0.0, delay_max) * 1e9) if k > 0 else 0
            lateness.append(delay)
            events.append((t + 2 + delay, 1, 'gen'))
        heapq.heapify(events)
        goal = Twist()
        goal.linear.x = 0.08
        pushed = None
        diverged = False
        T = gen.config.mpc.sampling_period
        while events:
            t, _, what = heapq.heappop(events)
            for node in (gen, sim):
                _set_time(node, t)
            if what == 'sim':
                sim._on_tick()
            elif what == 'gen':
                gen._on_tick()
                ran += 1
                diverged |= bool(gen.last_result.report.diverging or gen.last_result.report.fallen)
            else:
                gen._on_cmd_vel(goal)
            res = gen.last_result
            if push and pushed is None and res is not None and res.plan.window is not None \
                    and t >= START_NS + int(PUSH_AT * 1e9):
                begin = single_support_start(res.plan.window, gen.tick_time_ns, T)
                if begin is not None and begin > t:
                    msg = WrenchStamped()
                    msg.header.stamp = ns_to_stamp(begin)
                    msg.header.frame_id = 'world'
                    msg.wrench.force.y = PUSH_FORCE
                    sim._on_push(msg)
                    pushed = begin
            if sim.fallen:
                break
        res = gen.last_result
        landed = 1 + max((s.index for s in res.plan.footsteps if s.landed), default=-1)
        taken = max(landed - 2, 0)
        out = {'delay_max_ms': 1e3 * delay_max, 'skip': skip, 'push': push, 'seed': seed,
               'steps': taken, 'fallen': sim.fallen, 'diverged': diverged, 'ticks': ran,
               'skipped': skipped,
               'skipped_samples': gen.core.skipped_samples,
               'open_loop_ticks': gen.core.open_loop_ticks,
               'rejected_estimates': gen.core.estimator.rejected,
               'reinitialisations': gen.core.reinitialisations,
               'max_lateness_ms': 1e-6 * max(lateness, default=0)}
        out['walked'] = bool(taken >= steps and not sim.fallen and not diverged
                             and gen.core.reinitialisations == 0)
        return out
    finally:
        gen.destroy_node()
        sim.destroy_node()


def scan(delays=(0.0, 0.02, 0.04, 0.06, 0.08, 0.09, 0.099), skips=(0.0, 0.05, 0.1, 0.2, 0.3),
         combined=((0.08, 0.1),), seeds=(1, 2, 3), formulation: str = 'l1', log=print) -> dict:
    """Run every (D, p, push, seed) case; return the rows and the largest D and p that walk."""
    import rclpy
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_domain_id())
    rows = []
    walks = {}          # (push, D, p) -> every seed walked
    cases = [(d, 0.0) for d in delays] + [(0.0, p) for p in skips if p > 0] + list(combined)
    try:
        for push in (False, True):
            for d, p in cases:
                for seed in seeds:
                    row = run_once(ctx, d, p, push, seed, formulation)
                    rows.append(row)
                    walks[push, d, p] = walks.get((push, d, p), True) and row['walked']
                    log(f"D {row['delay_max_ms']:5.1f} ms  p {100 * p:4.0f} %  push "
                        f"{'yes' if push else 'no '}  seed {seed}: steps {row['steps']:2d}  "
                        f"{'walks' if row['walked'] else 'LOST'}  (skipped samples "
                        f"{row['skipped_samples']}, rejected {row['rejected_estimates']})")
    finally:
        rclpy.try_shutdown(context=ctx)

    def largest(values, case):
        """Return the largest value such that it and all smaller ones walk for every seed."""
        best = None
        for v in values:
            if not walks[case(v)]:
                break
            best = v
        return best

    summary = {}
    for push in (False, True):
        d = largest(delays, lambda v: (push, v, 0.0))
        summary['push' if push else 'no_push'] = {
            'largest_delay_ms': None if d is None else 1e3 * d,
            'largest_skip': largest(skips, lambda v: (push, 0.0, v)),
            'combined': {f'{1e3 * dd:.0f}ms_{100 * pp:.0f}%': walks[push, dd, pp]
                         for dd, pp in combined}}
    return {'formulation': formulation, 'seeds': list(seeds), 'rows': rows,
            'summary': summary}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``jitter`` options to ``parser``."""
    parser.add_argument('--formulation', default='l1',
                        choices=('bounded', 'jerk', 'l2', 'l1', 'linf'))
    parser.add_argument('--seeds', type=int, default=3, help='runs per case')
    parser.add_argument('--json', help='write the rows and the summary as JSON')


def run(args: argparse.Namespace) -> int:
    """Run the scan and print the summary; 0 when the targets (D >= 80 ms, p >= 10 %) hold."""
    out = scan(seeds=tuple(range(1, args.seeds + 1)), formulation=args.formulation)
    ok = True
    for name, s in out['summary'].items():
        print(f"{name}: largest tick delay D = {s['largest_delay_ms']} ms, largest skip rate "
              f"p = {s['largest_skip']}, combined {s['combined']}")
        ok &= (s['largest_delay_ms'] or 0) >= 80 and (s['largest_skip'] or 0) >= 0.1
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as fh:
            json.dump(out, fh, indent=1)
    print('targets D >= 80 ms and p >= 10 %: ' + ('met' if ok else 'NOT met'))
    return 0 if ok else 1
