# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The NAO robot graph as separate processes against MuJoCo: ``demo --plant mujoco --robot-graph``.

The graph a NAO runs (``nao_estimator``, ``walking_pattern_generator``, ``nao_controller``) is
started unchanged, one process per node (``python -m walking_mpc.nodes.<module>``, as the
console entry points run them), against ``mujoco_simulator interface:=nao_lola`` (a drop-in
NAO: nao_lola's topics and types; exact readings through the four FSR cells per foot, or with
``sensor_noise`` NAO's sensor models and with ``sensor_delays`` their delays: the graph does
not walk with those yet, README "Running on a NAO") in a fourth process. Every process runs
on the demo's ``ROS_DOMAIN_ID`` with discovery limited to
this machine, in simulated time (``use_sim_time``, the simulator's ``/clock``).

Lockstep over DDS (:mod:`walking_mpc.nodes.nao_lola_plant`): the simulator advances a sample
only once ``nao_controller`` answered the last one and, at each 100 ms generator period, once
the generator's ``com_trajectory`` of that period arrived. A busy CPU slows the simulated time
down instead of delaying the answers, so the walk does not depend on the load; a wait longer
than ``lockstep_timeout`` (:data:`LOCKSTEP_TIMEOUT` of wall time here) advances anyway, counted
on ``/diagnostics`` and in the summary.

:func:`run_graph_demo` plays the scenario of :mod:`walking_mpc.tools.demo` from the
generator's sample 0 (its first ``com_trajectory`` stamp): ``cmd_vel`` at 10 Hz of simulated
time, the lateral push stamped at the start of the first single support after 4 s (read from
``footsteps/actual``: a touch-down plus ``gait.double_support_duration``), records the bag in
this process (:class:`walking_mpc.tools.recorder.BagRecorder`), reads the graph's topic types
(``get_topic_names_and_types``), stops the processes (SIGINT: the controller releases the
stiffness) and plots and summarises the bag as the in-process demo does.
"""
from __future__ import annotations

import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time

from walking_mpc.tools import demo, plot
from walking_mpc.tools.domain import ros_domain_id
from walking_mpc.tools.topics import DEMO_TOPICS, NAO_TOPICS

#: Node name -> module under walking_mpc.nodes; started in this order, stopped in reverse.
NODES = {'mujoco_simulator': 'mujoco_simulator', 'nao_estimator': 'nao_estimator',
         'walking_pattern_generator': 'pattern_generator', 'nao_controller': 'nao_controller'}
LOCKSTEP_TIMEOUT = 30.0     # [s] of wall time a lockstep wait lasts before the plant advances
WALL_TIMEOUT = 3600.0       # [s] of wall time after which the demo gives up
#: [s] of wall time for the graph's first plan after its start; then it is stopped and started
#: again (at most START_ATTEMPTS starts, each counted in the summary's ``graph_starts``): a
#: Fast DDS start-up where every publish of the simulator fails ("cannot publish data", seen
#: on UDPv4 too, 1 of about 12 start-ups) never recovers by itself
STARTUP_TIMEOUT = 120.0
START_ATTEMPTS = 3
#: [s] of wall time without simulated time advancing, after the first plan: the demo gives up
STALL_TIMEOUT = 120.0
#: Fast DDS's transports for the graph: UDP on the loopback, not its shared-memory transport.
#: With shared memory a process's reader of a sensor topic, matched while the simulator was
#: already publishing its first sample, stopped taking samples in 2 of 5 start-ups here (every
#: later publish then failed with "cannot publish data", the graph stalled); on UDPv4 in none
#: of the 8 start-ups since (1-18 s walks, loaded shared 2 vCPU).
TRANSPORT = {'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}
#: What the robot-graph demo records: the demo's topics (not the simulator's controller's
#: joint_targets, which nao_lola mode does not publish) and the walking odometry.
GRAPH_TOPICS = {**{k: v for k, v in DEMO_TOPICS.items() if k != 'joint_targets'},
                'odom': 'nav_msgs/msg/Odometry'}


def node_arguments(sensor_noise: bool = False, seed: int = 0, formulation: str = 'l1',
                   lockstep_timeout: float = LOCKSTEP_TIMEOUT,
                   sensor_delays: bool = False) -> dict[str, list[str]]:
    """
    Return the ROS arguments (after ``--ros-args``) of each node of the graph.

    :param sensor_noise: NAO's sensor models (noise, biases, FSR cells) in the simulator; else
        exact readings.
    :param seed: Seed of the sensor models.
    :param sensor_delays: With ``sensor_noise``, also the models' 10 + 10 ms sensing and
        actuation delays (the graph does not walk with them yet: README "Running on a NAO").
    """
    sim_time = ['-p', 'use_sim_time:=true']
    generator = sim_time + ['-p', f'mpc.formulation:={formulation}']
    for name, value in demo.MUJOCO_ESTIMATOR.items():
        generator += ['-p', f'{name}:={value}']
    return {
        'mujoco_simulator': [
            '-p', 'interface:=nao_lola', '-p', 'lockstep:=true',
            '-p', f'sensor_noise:={str(bool(sensor_noise)).lower()}', '-p', f'seed:={seed}',
            '-p', f'sensor_delays:={str(bool(sensor_delays)).lower()}',
            '-p', f'settle_duration:={demo.MUJOCO_SETTLE}', '-p', 'real_time_factor:=10.0',
            '-p', f'push_duration:={demo.PUSH_DURATION}',
            '-p', f'lockstep_timeout:={lockstep_timeout}'],
        'nao_estimator': list(sim_time),
        'walking_pattern_generator': generator + demo.MUJOCO_GENERATOR_ARGS[1:],
        'nao_controller': sim_time + (stabilizer_arguments() if sensor_noise and sensor_delays
                                      else []),
    }


def stabilizer_arguments() -> list[str]:
    """
    ``nao_controller``'s stabilizer for NAO's delayed sensors, as the physics loop sets it.

    :func:`walking_mpc.physics.stabilizer.StabilizerParams.from_sensors`: with NAO's sensing
    and actuation delays the CoM admittance is 0.5 / s; its foot damping (``cop_gain``) runs in
    ``run_physics`` only (the plan follower refuses it), so it stays off.
    """
    import dataclasses
    from walking_mpc.physics.sensors import SensorParams
    from walking_mpc.physics.stabilizer import StabilizerParams
    sensors = SensorParams()
    chosen = StabilizerParams.from_sensors(sensors, cop_gain=0.0)
    default = StabilizerParams()
    out = []
    for f in dataclasses.fields(StabilizerParams):
        if getattr(chosen, f.name) != getattr(default, f.name):
            out += ['-p', f'stabilizer.{f.name}:={getattr(chosen, f.name)}']
    return out


def graph_env(domain_id: int) -> dict[str, str]:
    """Environment of a node process: the domain, this machine only, this package first."""
    root = str(Path(__file__).resolve().parents[2])
    path = [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]
    return dict(os.environ, ROS_DOMAIN_ID=str(domain_id), PYTHONUNBUFFERED='1',
                ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', **TRANSPORT,
                PYTHONPATH=os.pathsep.join([root] + [p for p in path if p != root]))


def start_graph(domain_id: int, log_dir: str | os.PathLike, **options) -> dict:
    """
    Start the four nodes as processes, their output in ``log_dir/<node>.log``.

    :param options: :func:`node_arguments` keywords.
    :return: ``{node: subprocess.Popen}``.
    """
    log_dir = Path(log_dir)
    log_dir.mkdir(parents=True, exist_ok=True)
    env = graph_env(domain_id)
    procs = {}
    for name, args in node_arguments(**options).items():
        with open(log_dir / f'{name}.log', 'w') as out:
            procs[name] = subprocess.Popen(
                [sys.executable, '-m', f'walking_mpc.nodes.{NODES[name]}', '--ros-args', *args],
                env=env, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    return procs


def stop_graph(procs: dict, timeout: float = 20.0) -> dict[str, int]:
    """Stop the processes in reverse order (SIGINT, then kill after ``timeout``); exit codes."""
    for proc in reversed(list(procs.values())):
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    codes = {}
    for name, proc in procs.items():
        try:
            codes[name] = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            codes[name] = proc.wait(timeout=timeout)
    return codes


def next_single_support(msg, after_ns: int, double_support: float) -> int | None:
    """
    ROS time [ns] of the first single support of a ``footsteps/actual`` message after ``after_ns``.

    Step i >= 1 touches down at stamp + time_from_start (step 1's is the plan start, the begin
    of its double support: :mod:`walking_mpc.nodes.msgs.footsteps`); its single support begins
    ``double_support`` later.
    """
    from walking_mpc.nodes.msgs.time import duration_to_ns, stamp_to_ns
    stamp, ds = stamp_to_ns(msg.header.stamp), int(round(double_support * 1e9))
    starts = [stamp + duration_to_ns(p.time_from_start) + ds for p in msg.points[1:]]
    return min((t for t in starts if t > after_ns), default=None)


def _plant_status(msg, state: dict) -> None:
    """Keep the simulator's fall and lockstep figures of a /diagnostics message."""
    for status in msg.status:
        if status.name.endswith(': plant'):
            values = {kv.key: kv.value for kv in status.values}
            state['fallen'] = state['fallen'] or demo._level(status.level) >= 2
            state['lockstep_timeouts'] = int(values.get('lockstep_timeouts', 0))


def run_graph_demo(output: str | os.PathLike, formulation: str = 'l1', duration: float = 15.0,
                   push_force: float = 1.2, domain_id: int | None = None, log=print,
                   sensor_noise: bool = False, seed: int = 0,
                   lockstep_timeout: float = LOCKSTEP_TIMEOUT,
                   wall_timeout: float = WALL_TIMEOUT, sensor_delays: bool = False) -> dict:
    """
    Run the robot graph as processes against MuJoCo, record, plot and summarise it.

    :param output: Output folder (bag in ``bag``, node logs in ``logs``, the figures).
    :return: The demo's summary (:func:`walking_mpc.tools.demo.summarise`) with ``topic_types``
        (the graph's NAO topics and their types), ``exit_codes``, ``logs``.
    :raises RuntimeError: If a node process ended early or the wall-time limit passed.
    """
    from walking_mpc.tools import interfaces
    interfaces.ensure(build_missing=True, log=log)      # the nao_lola types, built if needed
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    saved = {k: os.environ.get(k) for k in TRANSPORT}
    os.environ.update(TRANSPORT)        # the driver and the recorder too (restored after)
    try:
        return _run(output, formulation, duration, push_force, domain_id, log,
                    dict(sensor_noise=sensor_noise, seed=seed, formulation=formulation,
                         lockstep_timeout=lockstep_timeout, sensor_delays=sensor_delays),
                    wall_timeout)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _run(output, formulation, duration, push_force, domain_id, log, options: dict,
         wall_timeout) -> dict:
    """:func:`run_graph_demo` once the environment is set."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Twist, WrenchStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from trajectory_msgs.msg import MultiDOFJointTrajectory
    from walking_mpc.nodes.msgs.time import ns_to_stamp, stamp_to_ns
    from walking_mpc.params import GaitParams, MpcParams
    from walking_mpc.tools.recorder import BagRecorder, read_bag

    out = Path(output)
    bag = out / 'bag'
    if bag.exists():
        shutil.rmtree(bag)
    out.mkdir(parents=True, exist_ok=True)
    domain = ros_domain_id(domain_id)
    scale, period = duration / 15.0, MpcParams().sampling_period
    gait = GaitParams()
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    procs, nodes = {}, []
    state = {'epoch': None, 'steps': None, 'fallen': False, 'lockstep_timeouts': 0}
    try:
        rec = BagRecorder(bag, GRAPH_TOPICS, context=ctx)
        driver = rclpy.create_node('demo_driver', context=ctx, parameter_overrides=[
            Parameter('use_sim_time', value=True)])
        nodes = [rec, driver]
        driver.create_subscription(MultiDOFJointTrajectory, 'com_trajectory', lambda m: (
            state['epoch'] is None and state.update(epoch=stamp_to_ns(m.header.stamp))), 10)
        driver.create_subscription(MultiDOFJointTrajectory, 'footsteps/actual',
                                   lambda m: state.update(steps=m), 10)
        driver.create_subscription(DiagnosticArray, '/diagnostics',
                                   lambda m: _plant_status(m, state), 50)
        cmd_pub = driver.create_publisher(Twist, 'cmd_vel', 10)
        push_pub = driver.create_publisher(WrenchStamped, 'push', 10)
        ex = SingleThreadedExecutor(context=ctx)
        for n in nodes:
            ex.add_node(n)
        procs = start_graph(domain, out / 'logs', **options)
        starts, started = 1, time.monotonic()
        log(f'demo: robot graph as processes ({", ".join(procs)}), domain {domain}, '
            f'{duration:.1f} s, sensor models {"on" if options["sensor_noise"] else "off"}'
            f'{", with delays" if options["sensor_delays"] else ""}, bag {bag}')
        schedule = demo.CmdVelSchedule(((demo.mid_sample(t * scale, period), vx, wz)
                                        for t, vx, wz in demo.SCENARIO), log)
        push_at = demo.mid_sample(demo.PUSH_AT * scale, period)
        pushed, next_progress = None, 0.0
        last_ns, moved = None, time.monotonic()
        deadline = time.monotonic() + wall_timeout
        types: dict[str, list[str]] = {}
        while True:
            ex.spin_once(timeout_sec=0.01)
            ended = [n for n, p in procs.items() if p.poll() is not None]
            if ended:
                raise RuntimeError(f'{", ".join(ended)} ended early (logs in {out / "logs"})')
            if time.monotonic() > deadline:
                raise RuntimeError(f'robot graph demo: more than {wall_timeout} s of wall time')
            if state['epoch'] is None:      # the generator waits for the first estimate
                if time.monotonic() > started + STARTUP_TIMEOUT:
                    if starts >= START_ATTEMPTS:
                        raise RuntimeError(f'robot graph demo: no plan after {starts} starts '
                                           f'of {STARTUP_TIMEOUT:.0f} s (logs in {out})')
                    log(f'demo: no plan {STARTUP_TIMEOUT:.0f} s after start {starts}: the graph '
                        'is stopped and started again')
                    stop_graph(procs)
                    (out / 'logs').rename(out / f'logs_start{starts}')
                    procs = start_graph(domain, out / 'logs', **options)
                    starts, started = starts + 1, time.monotonic()
                continue
            now_ns = driver.get_clock().now().nanoseconds
            if now_ns != last_ns:
                last_ns, moved = now_ns, time.monotonic()
            elif time.monotonic() > moved + STALL_TIMEOUT:
                raise RuntimeError(f'robot graph demo: simulated time stalled for '
                                   f'{STALL_TIMEOUT:.0f} s of wall time (logs in {out / "logs"})')
            now = (now_ns - state['epoch']) * 1e-9
            if now >= duration or state['fallen']:
                break
            goal = schedule.due(now)
            if goal is not None:
                cmd_pub.publish(goal)
            if pushed is None and now >= push_at and state['steps'] is not None:
                # ahead of the plant: it may be up to a generator period past the driver
                begin = next_single_support(state['steps'], now_ns + int(2 * period * 1e9),
                                            gait.double_support_duration)
                if begin is not None:
                    w = WrenchStamped()
                    w.header.stamp = ns_to_stamp(begin)
                    w.header.frame_id = gait.frame_id
                    w.wrench.force.y = float(push_force)
                    push_pub.publish(w)
                    pushed = begin * 1e-9
                    log(f'  t={now:5.2f} s  push {push_force:.2f} N along y for '
                        f'{demo.PUSH_DURATION:.1f} s from t={(begin - state["epoch"]) * 1e-9:5.2f}'
                        ' s (the next single support)')
            if now >= next_progress:
                next_progress += 1.0
                types = dict(driver.get_topic_names_and_types())
                log(f'  t={now:5.2f} s  lockstep timeouts {state["lockstep_timeouts"]}')
        cmd_pub.publish(Twist())
        types = dict(driver.get_topic_names_and_types())
        for _ in range(50):         # the recorder takes the last messages (a fall's ERROR)
            ex.spin_once(timeout_sec=0.01)
        codes = stop_graph(procs)
        procs = {}
        ex.spin_once(timeout_sec=0.1)
        ex.shutdown(timeout_sec=1.0)
        rec.close()
    finally:
        if procs:
            stop_graph(procs)
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown(context=ctx)
    data = read_bag(bag)
    plots = plot.plot_data(data, out, demo.gen_bounds(), None)
    summary = demo.summarise(data, {}, pushed)
    nao = {topic: types.get('/' + topic) for topic in NAO_TOPICS if '/' + topic in types}
    summary.update({'bag': str(bag), 'plots': [str(p) for p in plots], 'domain_id': domain,
                    'layout': 'processes', 'formulation': formulation, 'fallbacks': 'n/a',
                    'plant': 'mujoco, robot graph', 'topic_types': nao, 'exit_codes': codes,
                    'logs': str(out / 'logs'), 'sensor_models': bool(options['sensor_noise']),
                    'sensor_delays': bool(options['sensor_delays']),
                    'push_force': push_force, 'graph_starts': starts})
    return summary


def run(args) -> int:
    """Run ``walking-mpc demo --plant mujoco --robot-graph`` (``demo``'s options)."""
    if args.plant != 'mujoco':
        print('demo: --robot-graph needs --plant mujoco (the graph runs against MuJoCo)')
        return 2
    log = (lambda *a, **k: None) if args.quiet else print
    summary = run_graph_demo(args.output, args.formulation, args.duration, args.push_force,
                             args.domain_id, log, sensor_noise=args.sensor_models)
    print(demo.format_summary(summary))
    return 0 if summary['steps_taken'] > 0 and not summary['plant_fallen'] else 1


__all__ = ['GRAPH_TOPICS', 'NODES', 'next_single_support', 'node_arguments', 'run',
           'run_graph_demo', 'start_graph', 'stop_graph']
