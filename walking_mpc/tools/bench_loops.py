# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The bench's closed-loop timings (:mod:`walking_mpc.tools.bench`).

The generator node's latency (:func:`bench_node`), the whole-body IK tick (:func:`bench_ik`)
and the MuJoCo walk (:func:`bench_physics`).
"""
from __future__ import annotations

import os
import time

import numpy as np

from walking_mpc.footsteps import straight_plan
from walking_mpc.lipm import integrate
from walking_mpc.params import WalkingConfig
from walking_mpc.tools.domain import ros_domain_id

from walking_mpc.tools.bench_report import stats

NODE_SUBSCRIBERS = {
    'loop': ('com_trajectory', 'footsteps/actual', '/diagnostics'),
    'all': ('zmp', 'zmp_preview', 'com', 'com_trajectory', 'footsteps/ref', 'footsteps/actual',
            'markers', '/diagnostics'),
}


def bench_node(formulation: str = 'bounded', ticks: int = 200, log=print,
               subscribers: str = 'loop') -> dict:
    """
    Time the latency of ``walking_pattern_generator``: ``com_state`` in -> all outputs out.

    The node runs on simulated time (one period T per tick, so every call solves a new
    sample) in one process with a helper node that publishes ``com_state`` (the state the
    node planned, stamped now) and subscribes to ``NODE_SUBSCRIBERS[subscribers]``. Per tick:
    the ``com_state`` is published, the executor spins until the node has accepted it (its
    input gate holds the stamp), then ``on_tick`` (estimate, step, every publish) runs. The
    latency is publish -> ``on_tick`` returned (transport, reception callback, tick,
    publishing of every subscribed output); ``tick_ms`` is ``on_tick`` alone.

    :param subscribers: ``'loop'`` or ``'all'`` (``NODE_SUBSCRIBERS``).
    :return: ``{'available', 'latency_ms': stats, 'tick_ms': stats, 'receive_ms': stats}``
        (``available`` False with ``reason`` if the node or ROS is missing).
    """
    try:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from nav_msgs.msg import Odometry
        from rclpy.parameter import Parameter
        from rclpy.time import Time
        from walking_mpc.nodes.msgs.time import fill_stamp
        from walking_mpc.nodes.pattern_generator import OUTPUTS, PatternGenerator
    except ImportError as exc:
        return {'available': False, 'reason': str(exc)}
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_domain_id())
    latencies, tick_times, receive = [], [], []
    topics = NODE_SUBSCRIBERS[subscribers]
    try:
        gen = PatternGenerator(context=ctx, parameter_overrides=[
            Parameter('mpc.formulation', value=formulation),
            Parameter('use_sim_time', value=True)])
        gen.destroy_timer(gen.tick_timer)                    # the loop below runs the ticks
        clock = gen.get_clock()
        t_ns = 100 * 1_000_000_000
        clock.set_ros_time_override(Time(nanoseconds=t_ns))
        helper = rclpy.create_node('bench_helper', context=ctx)
        pub = helper.create_publisher(Odometry, 'com_state', 1)
        for topic in topics:
            helper.create_subscription(OUTPUTS[topic], topic, lambda m: None, 10)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(gen)
        ex.add_node(helper)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and not (
                pub.get_subscription_count() > 0
                and all(gen.outputs[t].get_subscription_count() > 0 for t in topics)):
            ex.spin_once(timeout_sec=0.01)
        period_ns = int(round(gen.config.mpc.sampling_period * 1e9))
        msg = Odometry()
        msg.header.frame_id = gen.config.gait.frame_id
        msg.pose.pose.orientation.w = 1.0
        state = None
        for k in range(ticks):
            t_ns += period_ns
            clock.set_ros_time_override(Time(nanoseconds=t_ns))
            fill_stamp(msg.header.stamp, t_ns)
            if state is not None:
                msg.pose.pose.position.x, msg.pose.pose.position.y = map(float, state[0])
                msg.twist.twist.linear.x, msg.twist.twist.linear.y = map(float, state[1])
            t_pub = time.perf_counter()
            pub.publish(msg)
            deadline = time.monotonic() + 1.0
            while (gen.inputs.last_stamp.get('com_state') != t_ns
                   and time.monotonic() < deadline):
                ex.spin_once(timeout_sec=0.01)
            t0 = time.perf_counter()
            gen.on_tick()
            t1 = time.perf_counter()
            for _ in range(len(topics)):                 # deliver the outputs (not timed)
                ex.spin_once(timeout_sec=0.0)
            res = gen.last_result
            state = integrate(res.plan.com[0], res.plan.jerk[0], gen.config.mpc.sampling_period)
            if k >= 5:
                tick_times.append(t1 - t0)
                latencies.append(t1 - t_pub)
                receive.append(t0 - t_pub)
        ex.shutdown(timeout_sec=1.0)
        gen.destroy_node()
        helper.destroy_node()
    except Exception as exc:   # report, do not crash the solver benchmark
        return {'available': False, 'reason': f'{type(exc).__name__}: {exc}'}
    finally:
        rclpy.try_shutdown(context=ctx)
    out = {'available': True, 'formulation': formulation, 'subscribers': list(topics),
           'latency_ms': {k: v * 1e3 for k, v in stats(latencies).items()},
           'tick_ms': {k: v * 1e3 for k, v in stats(tick_times).items()},
           'receive_ms': {k: v * 1e3 for k, v in stats(receive).items()}}
    log(f"node ({formulation}, {subscribers} subscribers): com_state -> outputs published "
        f"{out['latency_ms']['median']:.3f} ms median (receive "
        f"{out['receive_ms']['median']:.3f}, on_tick {out['tick_ms']['median']:.3f})")
    return out


def bench_ik(steps: int = 3, log=print) -> dict:
    """Wall time of ``WholeBodyIk.solve`` per 100 Hz tick along a short walk with a push."""
    try:
        from walking_mpc.tools.ik_demo import run_walk
    except ImportError as exc:
        return {'available': False, 'reason': str(exc)}
    walk = run_walk(n_steps=steps, push_time=1.55, settle=0.2)
    times = [r.solve_time for r in walk.results[1:]]
    iters = [r.iterations for r in walk.results[1:]]
    out = {'available': True, 'ticks': len(times),
           'tick_ms': {k: v * 1e3 for k, v in stats(times).items()},
           'iterations': stats(iters)}
    log(f"IK tick: {out['tick_ms']['median']:.3f} ms median, p90 {out['tick_ms']['p90']:.3f}, "
        f"max {out['tick_ms']['max']:.3f} ({len(times)} ticks)")
    return out


def bench_physics(steps: int = 10, step_length: float = 0.04, repeats: int = 3,
                  log=print) -> dict:
    """
    CPU time of the nominal closed-loop MuJoCo walk per simulated second.

    ``run_physics`` (MPC every 0.1 s, IK + stabilizer + estimator every 10 ms, MuJoCo every
    1 ms) on a straight plan of ``steps`` steps of ``step_length`` with the default
    configuration (bounded formulation), timed with ``time.process_time`` (CPU time of this
    process: what a core delivers, whatever else runs on the machine) around the whole call,
    so the model build and the 0.3 s of standing before the MPC starts are included while
    the simulated time counts only the walk. ``real_time_factor`` = simulated time / CPU
    time (issue 20: at least 10). Medians over ``repeats`` runs.
    """
    try:
        from walking_mpc.physics.walk import run_physics
    except ImportError as exc:
        return {'available': False, 'reason': str(exc)}
    config = WalkingConfig()
    plan = straight_plan(steps, step_length, config.gait)
    cpu, wall, sim = [], [], []
    for _ in range(max(1, repeats)):
        c0, w0 = time.process_time(), time.perf_counter()
        log_ = run_physics(config, plan)
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
        sim.append(log_.sim_time)
    c, w, t = float(np.median(cpu)), float(np.median(wall)), float(np.median(sim))
    out = {'available': True, 'steps': steps, 'step_length': step_length,
           'formulation': config.mpc.formulation, 'repeats': len(cpu), 'sim_time_s': t,
           'cpu_s': cpu, 'wall_s': wall, 'fallen': bool(log_.fallen),
           'cpu_ms_per_sim_s': 1e3 * c / t, 'wall_ms_per_sim_s': 1e3 * w / t,
           'real_time_factor': t / c, 'real_time_factor_wall': t / w}
    log(f"physics walk ({steps} x {step_length} m, {config.mpc.formulation}): "
        f"{out['cpu_ms_per_sim_s']:.1f} ms CPU per simulated second, real-time factor "
        f"{out['real_time_factor']:.1f} (CPU), {out['real_time_factor_wall']:.1f} (wall); "
        f"median of {len(cpu)}")
    return out


# ---------------------------------------------------------------------- targets, profile
