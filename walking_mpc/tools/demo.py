# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
``walking-mpc demo``: the whole stack in one process, recorded and plotted.

(``--plant mujoco --robot-graph``: the NAO robot graph as separate processes instead,
:mod:`walking_mpc.tools.robot_graph`.)

One private ``rclpy.Context`` (on ``ROS_DOMAIN_ID`` when set, else a random domain in
1..101: :mod:`walking_mpc.tools.domain`; discovery limited to this machine) and one
``SingleThreadedExecutor`` run ``lipm_simulator`` (the plant), ``walking_pattern_generator``
(``l1`` (20) by default, velocity mode), ``whole_body_ik`` (NAO joint targets) and the
``BagRecorder``, in simulated time: ``lipm_simulator`` is the time source (``clock``,
publishing ``/clock``) and runs in ``lockstep`` with the generator (it advances past a sample
only once the generator's plan for it has arrived), the other nodes run with
``use_sim_time``. A busy machine then slows the simulated time down instead of delaying the
plans, the estimates or the push relative to the plant: the walk, and where the push lands in
the gait, do not depend on the CPU load (at most a ``cmd_vel`` or a ``com_state`` is taken one
tick apart). A small driver node plays the scenario in simulated time from the generator's
sample 0, scaled to ``--duration`` (15 s by default), each event half a sample before the
nearest sample boundary (:func:`mid_sample`: the generator takes it at that boundary's tick,
whatever the load):

* 0.5 s: walk forward, ``cmd_vel`` vx = 0.08 m/s;
* about 4 s: a lateral push of ``--push-force`` N over one whole single support of 0.4 s
  (``push``, WrenchStamped): the first single support that begins after 4 s, read from the
  generator's window, and the push is stamped with that support's start, so the simulator
  applies it exactly from there for 0.4 s; the generator repositions the feet;
* 8 s: turn, vx = 0.05 m/s and wz = 0.3 rad/s;
* 11.5 s: stop, zero ``cmd_vel``.

``--plant mujoco``: ``mujoco_simulator`` (NAO in MuJoCo) replaces ``lipm_simulator`` and
``whole_body_ik``: with ``controller`` it runs the stabilizer, the anchored stance feet and
the IK of ``walking-mpc physics`` on the generator's plan, in ``lockstep`` (it waits for each
tick's plan), and publishes ``/clock``. The generator takes c'' from its plan
(``zmp_measured`` remapped away) and small innovation gates with every excess blended
(``MUJOCO_ESTIMATOR``; with its defaults its plan runs away within 0.5 s). The summary adds
whether the plant fell, from its ``/diagnostics`` (either plant: a fall stops it, and the
figures mark it).

The push is stamped, not sent "now": the recovery depends strongly on the phase of the gait
at which the push starts. With the default 1.2 N (+y), ``simulate`` (the core loop, l1)
absorbs it from the start of a single support (16 mm of foot repositioning on the right foot,
7 mm on the left one) or 0.1 s into a left one (42 mm), but diverges when it starts 0.15 s or
more into a left single support (the push then also covers the double support and the next
single support, and the adapted steps hit their bounds). A push sent when the driver loop
noticed the window, and started by the simulator at its last tick, began anywhere from the
end of the double support to about 0.2 s into the single support, so the demo diverged or
not from run to run; in wall time a stamped push could still arrive after its stamp on a
busy machine (the simulator then starts it late: ``late_pushes`` on its ``/diagnostics`` and
in the summary), which lockstep rules out.

``com_state`` is published at 100 Hz (``substeps`` 10): the generator advances each estimate
to its tick with the jerk it commanded, which cannot include the push acting in between, so
the estimator's latency (up to one simulator period, 31 ms with 20 Hz) is kept small.

Afterwards the bag is read back, the figures of :mod:`walking_mpc.tools.plot` are written
next to it, and a summary is printed: steps taken, the largest foot displacement |actual -
ref| and when the feet were back on their references, whether the generator reported a
divergence (capture point outside the supports), solve-time median and maximum, and
deadline misses (ticks whose processing took longer than their period, measured around each
node's ``on_tick``).
"""
from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
import shutil
import time

import numpy as np

from walking_mpc.params import FORMULATIONS
from walking_mpc.tools import plot
from walking_mpc.tools.domain import ros_domain_id
from walking_mpc.tools.topics import DEMO_TOPICS

# (time of the 15 s scenario [s], vx [m/s], wz [rad/s])
SCENARIO = ((0.5, 0.08, 0.0), (8.0, 0.05, 0.3), (11.5, 0.0, 0.0))
PUSH_AT = 4.0           # [s] of the 15 s scenario; the push waits for a single support
PUSH_DURATION = 0.4     # [s] one single support (gait.single_support_duration)
SUBSTEPS = 10           # simulator ticks per MPC period: com_state at 100 Hz
BACK_TOLERANCE = 1e-3   # [m] a foot this close to its reference is "back"
CMD_VEL_PERIOD = 0.1    # [s] the driver repeats its goal, as a teleop does
MUJOCO_SETTLE = 0.3     # [s] the MuJoCo NAO stands before time 0 (as walking-mpc physics)
# --plant mujoco: the generator's c'' comes from its plan, not from the FSR ZMP
MUJOCO_GENERATOR_ARGS = ['--ros-args', '-r', 'zmp_measured:=zmp_measured_unused']
# --plant mujoco: small innovation gates, every estimate beyond them blended, none believed
# outright: the generator's state follows the estimate by a bounded step per tick
MUJOCO_ESTIMATOR = {'estimator.innovation_position': 0.002,
                    'estimator.innovation_velocity': 0.02,
                    'estimator.innovation_reject_ratio': 1e6,
                    'estimator.innovation_timeout': 10.0}


class CmdVelSchedule:
    """
    The scenario's ``cmd_vel`` goals, as a teleop sends them.

    Each event ``(t, vx, wz)`` is the goal from time ``t`` on; the current goal is sent again
    every :data:`CMD_VEL_PERIOD` (the generator's ``cmd_vel_timeout`` needs a repeated goal).
    """

    def __init__(self, events, log=print):
        from geometry_msgs.msg import Twist     # ROS messages load with the demo, not the CLI
        self.twist = Twist
        self.events = list(events)
        self.goal = Twist()
        self.next_send = 0.0
        self.log = log

    def due(self, now: float):
        """Return the goal to publish at scenario time ``now`` [s], or None."""
        while self.events and now >= self.events[0][0]:
            _, vx, wz = self.events.pop(0)
            self.goal = self.twist()
            self.goal.linear.x, self.goal.angular.z = float(vx), float(wz)
            self.next_send = now
            self.log(f'  t={now:5.2f} s  cmd_vel vx={vx:.2f} m/s wz={wz:.2f} rad/s')
        if now < self.next_send:
            return None
        self.next_send = now + CMD_VEL_PERIOD
        return self.goal


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``demo`` options to ``parser``."""
    parser.add_argument('-o', '--output', default='walking_mpc_demo',
                        help='output folder (bag in OUTDIR/bag, PNG files in OUTDIR)')
    parser.add_argument('--formulation', default='l1', choices=FORMULATIONS)
    parser.add_argument('--duration', type=float, default=15.0,
                        help='walk duration [s] of simulated time (about as much wall time on an '
                             'idle machine); the scenario is scaled to it')
    parser.add_argument('--push-force', type=float, default=1.2, help='lateral push [N]')
    parser.add_argument('--domain-id', type=int, default=None,
                        help='DDS domain (default: ROS_DOMAIN_ID if set, else random in 1..101)')
    parser.add_argument('--quiet', action='store_true', help='no progress lines')
    parser.add_argument('--plant', default='lipm', choices=('lipm', 'mujoco'),
                        help='lipm_simulator, or mujoco_simulator: NAO in MuJoCo with its '
                             'stabilizer, anchored feet and IK; either in lockstep with the '
                             'generator on its /clock (simulated time)')
    # the robot graph runs from its own module (walking-mpc's module table: args.module)
    parser.add_argument('--robot-graph', dest='module', action='store_const',
                        const='walking_mpc.tools.robot_graph',
                        default=parser.get_default('module'),
                        help='with --plant mujoco: the NAO robot graph (nao_estimator, '
                             'walking_pattern_generator, nao_controller) as separate processes '
                             'against mujoco_simulator interface:=nao_lola, lockstep over DDS '
                             '(walking_mpc.tools.robot_graph)')
    parser.add_argument('--sensor-models', action='store_true',
                        help='with --robot-graph: NAO\'s sensor models (noise, biases) in '
                             'mujoco_simulator instead of exact readings')
    parser.add_argument('--layout', default='single', choices=('single', 'threads'),
                        help='one SingleThreadedExecutor for all nodes, or a '
                             'MultiThreadedExecutor with a thread per node')


def _timed(cls):
    """
    Subclass of a node class whose ``on_tick`` records its duration and its start times.

    The intervals between successive starts (wall clock) show how long other callbacks (or
    other processes) kept the timer waiting: the period when nothing did.
    """
    class Timed(cls):
        """The node, with ``tick_times`` [s] and ``starts`` [s] of every ``on_tick``."""

        def __init__(self, **kwargs):
            """Create the node; ``kwargs`` go to the node class."""
            self.tick_times: list[float] = []
            self.starts: list[float] = []
            super().__init__(**kwargs)

        def on_tick(self, *args, **kwargs) -> None:
            t0 = time.perf_counter()
            self.starts.append(t0)
            super().on_tick(*args, **kwargs)       # the generator's takes its nominal time
            self.tick_times.append(time.perf_counter() - t0)
    Timed.__name__ = f'Timed{cls.__name__}'
    return Timed


def mid_sample(t: float, period: float) -> float:
    """
    Half a sample before the sample boundary nearest ``t`` [s]: when the driver acts.

    In lockstep the generator has then solved the sample that began half a sample ago (the
    plant cannot pass the next boundary without its plan) and will solve the next one only
    after the plant has advanced another half sample: a ``cmd_vel`` sent then is taken at
    that next tick, and the window read then is that of the last tick, whatever the load.
    """
    return (round(t / period) - 0.5) * period


def single_support_start(window, tick_ns: int, period: float) -> int | None:
    """
    ROS time [ns] at which the next single support of a generator window begins.

    :param window: ``MpcResult.window``: ``kind[j]`` is the phase of sample k + 1 + j.
    :param tick_ns: ROS time of sample k [ns].
    :param period: Sampling period T [s].
    :return: The time of the first single-support sample that follows a double-support one,
        or None if the window holds no such start.
    """
    from walking_mpc.window import SINGLE
    kind = np.asarray(window.kind)
    for j in range(1, len(kind)):
        if kind[j] == SINGLE and kind[j - 1] != SINGLE:
            return int(tick_ns) + int(round((j + 1) * period * 1e9))
    return None


def run_demo(output: str | os.PathLike, formulation: str = 'l1', duration: float = 15.0,
             push_force: float = 1.2, domain_id: int | None = None, log=print,
             layout: str = 'single', plant: str = 'lipm') -> dict:
    """
    Run the closed loop, record it, plot it and summarise it.

    :param output: Output folder (replaced if it holds a previous demo bag).
    :return: The summary dict (also has ``bag`` and ``plots``).
    """
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    import rclpy
    from geometry_msgs.msg import Twist, WrenchStamped
    from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from walking_mpc.nodes.msgs import ns_to_stamp
    from walking_mpc.nodes.guard import guard_node
    from walking_mpc.nodes.ik import WholeBodyIkNode
    from walking_mpc.nodes.mujoco_simulator import MujocoSimulator
    from walking_mpc.nodes.pattern_generator import PatternGenerator
    from walking_mpc.nodes.simulator import LipmSimulator
    from walking_mpc.tools.recorder import BagRecorder, read_bag

    out = Path(output)
    bag = out / 'bag'
    if bag.exists():
        shutil.rmtree(bag)
    out.mkdir(parents=True, exist_ok=True)
    domain = ros_domain_id(domain_id)    # --domain-id, else ROS_DOMAIN_ID, else random
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    scale = duration / 15.0
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    nodes = []
    mujoco = plant == 'mujoco'
    sim_time = [Parameter('use_sim_time', value=True)]   # the plant publishes /clock
    try:
        if mujoco:      # the plant node also runs stabilizer, anchored feet and IK
            sim = _timed(MujocoSimulator)(context=ctx, parameter_overrides=[
                Parameter('push_duration', value=PUSH_DURATION),
                Parameter('controller', value=True), Parameter('lockstep', value=True),
                Parameter('settle_duration', value=MUJOCO_SETTLE)])
        else:
            sim = LipmSimulator(context=ctx, parameter_overrides=[
                Parameter('push_duration', value=PUSH_DURATION),
                Parameter('substeps', value=SUBSTEPS), Parameter('clock', value=True),
                Parameter('lockstep', value=True)])
        gen = _timed(PatternGenerator)(context=ctx, parameter_overrides=[
            Parameter('mpc.formulation', value=formulation)] + sim_time + (
                [Parameter(k, value=v) for k, v in MUJOCO_ESTIMATOR.items()] if mujoco else []),
            cli_args=MUJOCO_GENERATOR_ARGS if mujoco else None)
        ik = None if mujoco else _timed(WholeBodyIkNode)(context=ctx,
                                                         parameter_overrides=sim_time)
        rec = BagRecorder(bag, DEMO_TOPICS, context=ctx)
        driver = rclpy.create_node('demo_driver', context=ctx, parameter_overrides=sim_time)
        nodes = [n for n in (sim, gen, ik, rec, driver) if n is not None]
        for n in nodes[:-1]:    # a callback exception is logged and survived, as in spin_node
            guard_node(n)
        cmd_pub = driver.create_publisher(Twist, 'cmd_vel', 10)
        push_pub = driver.create_publisher(WrenchStamped, 'push', 10)
        if layout == 'threads':     # one thread per node (each its own callback group)
            ex = MultiThreadedExecutor(num_threads=len(nodes), context=ctx)
        else:
            ex = SingleThreadedExecutor(context=ctx)
        for n in nodes:
            ex.add_node(n)
        log(f'demo: domain {domain}, formulation {formulation}, {duration:.1f} s, plant {plant}, '
            f'bag {bag}')
        period = gen.config.mpc.sampling_period
        schedule = CmdVelSchedule(((mid_sample(t * scale, period), vx, wz)
                                   for t, vx, wz in SCENARIO), log)
        push_at = mid_sample(PUSH_AT * scale, period)
        pushed = None       # ROS time [s] at which the push begins
        next_progress = 0.0
        while True:
            if gen.epoch_ns is None:        # the generator waits for the first estimate
                ex.spin_once(timeout_sec=0.002)
                continue
            # simulated time from the generator's sample 0: the scenario does not depend on
            # the load, nor on when the generator started
            now = sim.time - gen.epoch_ns * 1e-9
            if now >= duration:
                break
            goal = schedule.due(now)
            if goal is not None:
                cmd_pub.publish(goal)
            res = gen.last_result
            if (pushed is None and now >= push_at and res is not None
                    and res.plan.window is not None and gen.tick_time_ns is not None):
                begin = single_support_start(res.plan.window, gen.tick_time_ns,
                                             gen.config.mpc.sampling_period)
                if begin is not None:
                    w = WrenchStamped()
                    w.header.stamp = ns_to_stamp(begin)
                    w.header.frame_id = gen.config.gait.frame_id
                    w.wrench.force.y = float(push_force)
                    push_pub.publish(w)
                    pushed = begin * 1e-9
                    ahead = pushed - driver.get_clock().now().nanoseconds * 1e-9
                    log(f'  t={now:5.2f} s  push {push_force:.2f} N along y for '
                        f'{PUSH_DURATION:.1f} s from t={now + ahead:5.2f} s (the next single '
                        'support)')
            if now >= next_progress and res is not None:
                next_progress += 1.0
                # steps are reported around the window only: count by step index
                landed = 1 + max((s.index for s in res.plan.footsteps if s.landed), default=-1)
                c = sim.runner.filter.state[0] if mujoco else sim.state[0]
                rep, k = res.report, res.plan.tick
                log(f'  t={now:5.2f} s  tick {k:4d}  CoM ({c[0]:+.3f}, {c[1]:+.3f}) m  '
                    f'landed {landed:2d}  solve {1e3 * rep.solve_time:6.3f} ms  {rep.status}')
            ex.spin_once(timeout_sec=0.002)
        cmd_pub.publish(Twist())
        period = gen.config.mpc.sampling_period
        timing = {'generator': (list(gen.tick_times), period, np.diff(gen.starts))}
        if mujoco:
            timing['plant'] = (list(sim.tick_times), sim.params.control_period,
                               np.diff(sim.starts))
        else:
            timing['ik'] = (list(ik.tick_times), ik.dt, np.diff(ik.starts))
        fallbacks = gen.mpc.fallbacks
        ex.shutdown(timeout_sec=1.0)    # no callback runs (in another thread) any more
        rec.close()
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown(context=ctx)
    data = read_bag(bag)
    plots = plot.plot_data(data, out, gen_bounds(), None)
    summary = summarise(data, timing, pushed)
    summary.update({'bag': str(bag), 'plots': [str(p) for p in plots], 'domain_id': domain,
                    'layout': layout, 'formulation': formulation, 'fallbacks': fallbacks,
                    'plant': plant})
    return summary


def gen_bounds():
    """ZMP rectangle of the default configuration (what the generator used)."""
    from walking_mpc.params import MpcParams
    return MpcParams().zmp_bounds


def summarise(data: dict, timing: dict, pushed: float | None) -> dict:
    """
    Summarise a recorded demo: steps, foot displacement, solve times, deadline misses.

    Steps count (and the feet are "back on the references") only before the plant's first
    ERROR (``plant_fall_time``, either simulator), as in ``simulate``.

    :param data: ``read_bag`` output.
    :param timing: ``{node: (tick durations [s], period [s])}``.
    :param pushed: ROS time at which the push began [s], or None.
    """
    t0 = plot.start_time(data)
    diverging, cp_error = [], 0.0
    plant_fallen, fall_message, lockstep_timeouts = None, None, 0
    late_pushes, push_delay = 0, 0.0    # pushes the plant applied later than stamped
    implausible, implausible_reason = 0, None   # plans the generator replaced (stand-still)
    fall_time = None        # [s from t0] first ERROR of either plant: the steps stop there
    for _, msg in plot.topic_messages(data, 'diagnostics'):
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if status.name.endswith(': plant') and _level(status.level) >= 2 and \
                    fall_time is None:
                fall_time = plot.header_seconds(msg.header) - t0
            if status.name.endswith(': plant'):
                late_pushes = max(late_pushes, int(values.get('late_pushes', 0)))
                push_delay = max(push_delay, float(values.get('push.last_delay', 0.0)))
                lockstep_timeouts = max(lockstep_timeouts,
                                        int(values.get('lockstep_timeouts', 0)))
            if status.name.endswith(': plant'):     # lipm_simulator or mujoco_simulator
                fell = _level(status.level) >= 2
                if fell and not plant_fallen:
                    fall_message = status.message
                plant_fallen = bool(plant_fallen) or fell
            if 'pattern' in status.name:
                implausible = max(implausible, int(values.get('implausible_plans', 0)))
                if values.get('implausible.reason') and implausible_reason is None:
                    implausible_reason = status.message
            if 'pattern' in status.name and 'diverging' in values:
                if values['diverging'] == 'True':
                    diverging.append(plot.header_seconds(msg.header) - t0)
                cp_error = max(cp_error, float(values.get('capture_point_error', 0.0)))
    all_pairs = plot.paired_steps(plot.topic_messages(data, 'footsteps/ref'),
                                  plot.topic_messages(data, 'footsteps/actual'))
    pairs = [p for p in all_pairs if fall_time is None or p['t'] - t0 < fall_time]
    # the gait phase of the push: time since the last touch-down (a step's first tick in
    # stance) before it
    touchdowns = [p['t'] for p in all_pairs[2:] if pushed is not None and p['t'] <= pushed]
    after_touchdown = pushed - max(touchdowns) if touchdowns else None
    com_t, _ = plot.extract_points(plot.topic_messages(data, 'com', 'com_state'), True)
    t_end = float(com_t.max()) if len(com_t) else t0
    disp = [(p['t'] - t0, math.hypot(p['actual'][0] - p['ref'][0],
                                     p['actual'][1] - p['ref'][1])) for p in pairs]
    largest, largest_t, back_t = 0.0, None, None
    if disp:
        k = int(np.argmax([d for _, d in disp]))
        largest_t, largest = disp[k]
        back_t = next((t for t, d in disp[k + 1:] if d < BACK_TOLERANCE), None)
    solve = []
    for label, (_, v) in plot.diagnostics_series(data).items():
        if label.endswith(' solve_time') and 'pattern' in label:
            solve.extend(v.tolist())
    out = {'steps_taken': max(len(pairs) - 2, 0), 'duration': t_end - t0,
           'largest_foot_displacement_m': largest, 'largest_displacement_step_time': largest_t,
           'feet_back_on_reference_time': back_t,
           'push_time': None if pushed is None else pushed - t0,
           'push_after_touchdown': after_touchdown, 'late_pushes': late_pushes,
           'push_delay_max': push_delay,
           'diverged': bool(diverging), 'first_divergence_time': diverging[0] if diverging
           else None, 'max_capture_point_error_m': cp_error,
           'solve_time_ms': {'median': 1e3 * float(np.median(solve)) if solve else float('nan'),
                             'max': 1e3 * float(np.max(solve)) if solve else float('nan')},
           'ticks': len(solve), 'deadline_misses': {}, 'plant_fallen': plant_fallen,
           'plant_fall': fall_message, 'plant_fall_time': fall_time,
           'lockstep_timeouts': lockstep_timeouts, 'implausible_plans': implausible,
           'implausible_plan': implausible_reason}
    for name, (times, period, gaps) in timing.items():
        arr, gaps = np.asarray(times), np.asarray(gaps)
        out['deadline_misses'][name] = {
            'ticks': int(arr.size), 'period_ms': 1e3 * period,
            'misses': int(np.sum(arr > period)),
            'median_ms': 1e3 * float(np.median(arr)) if arr.size else float('nan'),
            'max_ms': 1e3 * float(np.max(arr)) if arr.size else float('nan'),
            'interval_p50_ms': 1e3 * float(np.median(gaps)) if gaps.size else float('nan'),
            'interval_p99_ms': 1e3 * float(np.percentile(gaps, 99)) if gaps.size
            else float('nan'),
            'interval_max_ms': 1e3 * float(np.max(gaps)) if gaps.size else float('nan'),
            'intervals_over_2_periods': int(np.sum(gaps > 2 * period))}
    return out


def _level(level) -> int:
    """Return a DiagnosticStatus level as an int (rclpy gives a one-byte ``bytes``)."""
    return ord(level) if isinstance(level, (bytes, str)) else int(level)


def format_summary(s: dict) -> str:
    """Human-readable summary lines."""
    lines = [f"steps taken: {s['steps_taken']} in {s['duration']:.1f} s "
             f"({s['formulation']}, {s['fallbacks']} fallback ticks)"]
    if s['largest_displacement_step_time'] is not None:
        back = s['feet_back_on_reference_time']
        lines.append(f"largest foot displacement |actual - ref|: "
                     f"{1e3 * s['largest_foot_displacement_m']:.1f} mm (step landed at "
                     f"t={s['largest_displacement_step_time']:.2f} s); feet back on the "
                     f"references: " + (f't={back:.2f} s' if back is not None else 'not yet'))
    if s['push_time'] is not None:
        lines.append(f"push at t={s['push_time']:.2f} s, {PUSH_DURATION:.1f} s from the start "
                     "of a single support")
    lines.append('diverged: ' + (f"yes, from t={s['first_divergence_time']:.2f} s (capture "
                                 f"point up to {1e3 * s['max_capture_point_error_m']:.0f} mm "
                                 "outside the supports)" if s['diverged'] else 'no'))
    if s.get('plant_fallen') is not None:
        fell = f"yes, {s['plant_fall']}" if s['plant_fallen'] else 'no'
        lines.append(f"plant ({s.get('plant', 'lipm')}) fell: {fell}; lockstep timeouts "
                     f"{s['lockstep_timeouts']}")
    if s.get('implausible_plans'):
        lines.append(f"implausible plans replaced by the stand-still plan: "
                     f"{s['implausible_plans']} (first: {s['implausible_plan']})")
    st = s['solve_time_ms']
    lines.append(f"solve time: median {st['median']:.3f} ms, max {st['max']:.3f} ms over "
                 f"{s['ticks']} ticks")
    for name, d in s['deadline_misses'].items():
        lines.append(f"{name} tick: median {d['median_ms']:.3f} ms, max {d['max_ms']:.3f} ms; "
                     f"deadline misses {d['misses']} of {d['ticks']} (period "
                     f"{d['period_ms']:.0f} ms); interval between ticks p50 "
                     f"{d['interval_p50_ms']:.1f} / p99 {d['interval_p99_ms']:.1f} / max "
                     f"{d['interval_max_ms']:.1f} ms, {d['intervals_over_2_periods']} over two "
                     "periods")
    lines.append(f"bag: {s['bag']}")
    lines += [f'plot: {p}' for p in s['plots']]
    return '\n'.join(lines)


def run(args: argparse.Namespace) -> int:
    """Run the demo from parsed arguments and print the summary."""
    log = (lambda *a, **k: None) if args.quiet else print
    summary = run_demo(args.output, args.formulation, args.duration, args.push_force,
                       args.domain_id, log, args.layout, args.plant)
    print(format_summary(summary))
    return 0 if summary['steps_taken'] > 0 and not summary['diverged'] and \
        not summary.get('plant_fallen') else 1
