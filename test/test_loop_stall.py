# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
A stalled plant and the generator (issue 21), in lockstep on simulated time.

The production ``lipm_simulator`` and ``walking_pattern_generator`` nodes are driven by
direct calls, on one simulated clock, with no DDS in between: every 10 ms the simulator
takes the plans the generator published and ticks; every 100 ms the generator takes the
estimates, a ``cmd_vel`` (0.08 m/s, a teleop's 10 Hz stream) and ticks. The fault is the one
``walking-mpc blackbox --process`` measures as ``stop_sim_2s``: the simulator stops for 2 s
(SIGSTOP) while the generator runs on open loop; when it resumes it takes the first plan sent
meanwhile, ticks (its plan is then 1.9 s old: safe stop), and only then gets the others.

The checks are independent of the generator's own account: the plant's state (its
``com_state``) at the stamp of every ``com`` the generator publishes, the plant's fall flag
and how far it walks.
"""
import copy

import numpy as np
import pytest

from helpers.ros import capture_publishers, make_generator, set_time, SIM_START_NS, twist

pytestmark = pytest.mark.ros

STEP_NS = 10_000_000            # the simulator's tick (substeps 10)
T_NS = 100_000_000              # the generator's period
LOST_DISTANCE = 0.05            # [m] the blackbox's lost-walk distance (generator com - plant)


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


class Loop:
    """The two nodes in lockstep (module docstring)."""

    def __init__(self, ctx, overrides=()):
        from rclpy.parameter import Parameter
        from walking_mpc.nodes.simulator import LipmSimulator

        self.gen = make_generator(ctx, overrides, capture=True)
        self.sim = LipmSimulator(context=ctx, parameter_overrides=[
            Parameter('use_sim_time', value=True), Parameter('substeps', value=10)])
        self.sim_caps = capture_publishers(self.sim)
        self.t = SIM_START_NS
        self.plans: list = []           # (com_trajectory, footsteps/actual) not yet delivered
        self.estimates: list = []       # (com_state, zmp_measured) not yet taken
        self.coms: list = []            # (stamp, (x, y)) of the generator's com
        self.plant: dict = {}           # stamp -> (x, y) of the plant's com_state
        self.seen = {'gen': {}, 'sim': 0}
        self.offset = 0.0               # [m] added to the y of the estimates the generator takes
        self.link = True                # False: the estimates never reach the generator

    def deliver(self, n=None) -> None:
        """Give the simulator the first ``n`` plans waiting (all by default)."""
        n = len(self.plans) if n is None else n
        for traj, steps in self.plans[:n]:
            if steps is not None:
                self.sim._on_footsteps(steps)
            self.sim._on_com_trajectory(traj)
        del self.plans[:n]

    def step(self, sim_runs: bool = True) -> None:
        """10 ms: the simulator's tick (unless stalled), the generator's on its period."""
        self.t += STEP_NS
        if sim_runs:
            set_time(self.sim, self.t)
            self.sim._on_tick()
            states = self.sim_caps['com_state'].msgs
            zmps = self.sim_caps['zmp_measured'].msgs
            for odom, zmp in zip(states[self.seen['sim']:], zmps[self.seen['sim']:]):
                p = odom.pose.pose.position
                self.plant[_stamp(odom)] = (p.x, p.y)
                if self.link:
                    self.estimates.append((odom, zmp))
            self.seen['sim'] = len(states)
        if (self.t - SIM_START_NS) % T_NS == 0:
            set_time(self.gen, self.t)
            for odom, zmp in self.estimates:
                if self.offset:
                    odom = copy.deepcopy(odom)
                    odom.pose.pose.position.y += self.offset
                self.gen._on_zmp_measured(zmp)
                self.gen._on_com_state(odom)
            self.estimates.clear()
            self.gen._on_cmd_vel(twist(0.08))
            self.gen._on_tick()
            caps = self.gen.caps
            new = {topic: caps[topic].msgs[self.seen['gen'].get(topic, 0):]
                   for topic in ('com_trajectory', 'footsteps/actual', 'com')}
            self.seen['gen'] = {topic: len(caps[topic].msgs) for topic in new}
            steps = new['footsteps/actual'][-1] if new['footsteps/actual'] else None
            for traj in new['com_trajectory']:
                self.plans.append((traj, steps))
            for com in new['com']:
                p = com.pose.pose.position
                self.coms.append((_stamp(com), (p.x, p.y)))
        if sim_runs:
            self.deliver()

    def run(self, seconds: float, sim_runs: bool = True) -> None:
        for _ in range(int(round(seconds * 1e9 / STEP_NS))):
            self.step(sim_runs)

    def worst_com_error(self, since_ns: int) -> float:
        """Largest |generator com - plant com_state of the same stamp| after ``since_ns``."""
        errors = [np.hypot(x - self.plant[s][0], y - self.plant[s][1])
                  for s, (x, y) in self.coms if s >= since_ns and s in self.plant]
        return max(errors, default=0.0)

    def walked(self, since_ns: int) -> float:
        """How far [m] the plant moved forward after ``since_ns``."""
        xs = [x for s, (x, _) in sorted(self.plant.items()) if s >= since_ns]
        return max(xs) - min(xs)

    def close(self) -> None:
        self.gen.destroy_node()
        self.sim.destroy_node()


def stall_the_plant(loop: Loop, seconds: float = 2.0) -> int:
    """Walk 3 s, stall the simulator ``seconds`` (as SIGSTOP), resume as measured; its end."""
    loop.run(3.0)
    assert loop.walked(SIM_START_NS) > 0.1 and not loop.sim.fallen
    loop.run(seconds, sim_runs=False)
    resumed = loop.t
    loop.step(sim_runs=False)           # the first tick after the stall takes one plan ...
    loop.deliver(1)
    set_time(loop.sim, loop.t)
    loop.sim._on_tick()
    loop.deliver()                      # ... the others arrive after it
    return resumed


def test_a_stalled_plant_safe_stops_and_the_generator_resynchronises(ros_context):
    """The generator stands with the stopped plant, re-initialises there and walks on."""
    loop = Loop(ros_context)
    try:
        resumed = stall_the_plant(loop)
        assert loop.sim.plant.stopping          # the plant's own safe stop (plan 1.9 s old)
        loop.run(6.0)
        gen, sim = loop.gen, loop.sim
        assert not sim.fallen
        assert gen.core.estimator.resyncs == 1 and gen.core.reinitialisations == 1
        # never more than the blackbox's distance from the plant, at every com published
        assert loop.worst_com_error(resumed) < LOST_DISTANCE, loop.worst_com_error(resumed)
        # the stop ended (a plan that starts where the plant is) and the walk went on
        assert not sim.plant.stopping and sim.plant.refused_plans >= 1
        assert loop.walked(loop.t - 2_500_000_000) > 0.1
        # reported: the resync notice on /diagnostics, WARN with its reason
        messages = [(ord(d.status[0].level), d.status[0].message)
                    for d in gen.caps['/diagnostics'].msgs]
        assert any(level == 1 and 'resync' in m and 'did not follow the plans' in m
                   for level, m in messages)
    finally:
        loop.close()


def test_without_the_resync_the_generator_plans_off_the_stopped_plant(ros_context):
    """Negative control: the same stall, resync_gap beyond it: the walk is lost (as measured)."""
    from rclpy.parameter import Parameter
    loop = Loop(ros_context, [Parameter('estimator.resync_gap', value=3600.0)])
    try:
        resumed = stall_the_plant(loop)
        loop.run(2.0)
        assert loop.gen.core.estimator.resyncs == 0
        assert loop.worst_com_error(resumed) > LOST_DISTANCE
    finally:
        loop.close()


def test_estimates_missing_while_the_plant_follows_are_accepted_after_the_gap(ros_context):
    """Only the estimates stop for 2 s (the plant walks on the plans): no resync, no stand."""
    loop = Loop(ros_context)
    try:
        loop.run(3.0)
        loop.link = False                       # the estimator link is down for 2 s
        before = loop.gen.core.open_loop_ticks
        loop.run(2.0)
        loop.link = True
        assert loop.gen.core.open_loop_ticks - before == 20
        since = loop.t
        loop.run(3.0)
        assert loop.gen.core.estimator.resyncs == 0 and loop.gen.core.reinitialisations == 0
        assert loop.worst_com_error(since) < 0.005 and not loop.sim.fallen
        assert loop.walked(since) > 0.15
    finally:
        loop.close()


def test_one_outlier_after_an_estimate_gap_costs_one_plan_and_no_stand(ros_context):
    """The first estimates after a 2 s gap are 10 cm off, the next ones right: walk on."""
    loop = Loop(ros_context)
    try:
        loop.run(3.0)
        loop.link = False                       # the estimator link is down for 2 s
        before = loop.gen.core.open_loop_ticks
        loop.run(2.0)
        loop.link = True
        assert loop.gen.core.open_loop_ticks - before == 20
        plans = loop.gen.caps['com_trajectory'].count
        loop.offset = 0.1
        for _ in range(10):                     # one generator period: one tick takes them
            loop.step()
        loop.offset = 0.0
        gen = loop.gen
        assert gen.core.estimator.suspects == 1 and gen.caps['com_trajectory'].count == plans
        status = gen.caps['/diagnostics'].last.status[0]
        assert ord(status.level) == 1 and 'no plan until the next estimate' in status.message
        since = loop.t
        loop.run(3.0)
        assert gen.core.estimator.resyncs == 0 and gen.core.reinitialisations == 0
        assert gen.caps['com_trajectory'].count == plans + 30
        assert loop.worst_com_error(since) < 0.005 and not loop.sim.fallen
        assert loop.walked(since) > 0.15 and not loop.sim.plant.stopping
    finally:
        loop.close()
