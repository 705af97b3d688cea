# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
ROS 2 node ``walking_pattern_generator``: the LMPC walking pattern generator on ROS topics.

Every ``mpc.sampling_period`` T of ROS time (``use_sim_time`` works) the node calls
:meth:`walking_mpc.generator.Generator.tick` once and publishes the result. All policy is in
the core (:mod:`walking_mpc.generator`: the state fallback, the estimate verdicts, the cmd_vel
timeout and arbitration, plausibility, the diagnostics level); the node gates the inputs
(:class:`~walking_mpc.nodes.input_gate.InputGate`), converts messages
(:mod:`walking_mpc.nodes.msgs`, which also documents the footstep and CoM trajectory
conventions), calls, publishes and logs the core's events.

Clock: the tick index comes from ROS time (``use_sim_time`` works), not from a call counter.
The first tick fixes the epoch t_0 at the *nominal* time of that timer call (the timer's grid,
:func:`~walking_mpc.estimation.grid_time`), not at the call time with its lateness; a timer
callback at time t solves sample
k = floor((t - t_0) / T) (:meth:`~walking_mpc.mpc.WalkingMpc.tick_at`), so a late tick solves
the sample it runs in and a skipped period advances the timeline (the core lands the steps
that touched down meanwhile). A callback more than ``lead_lateness`` T after t_k plans sample
k + 1 instead: the robot has run most of sample k on the previous plan, which cannot be
changed after the fact, and the new plan is then out before its first sample starts; that
sample's own tick solves it again with a newer estimate. Every output is stamped
t_k = t_0 + k T, and the footsteps' times are relative to that stamp, whatever the
callback's lateness.

State at sample k (rows position, velocity, acceleration; columns x, y; world frame
``gait.frame_id``): :class:`walking_mpc.estimation.Estimator` pairs each ``com_state`` with
the ``zmp_measured`` of the same instant (c'' = g / c_z (c - z), (1)), picks the newest unused
estimate stamped at or before t_k, and gates it against the previous plan's prediction for its
stamp (``estimator.*`` parameters; rejected estimates run the tick open loop, estimates that
keep disagreeing for ``estimator.innovation_timeout`` are believed, and a believed jump beyond
``estimator.reinit_distance`` restarts the generator standing at the estimate). The chosen
estimate is advanced from its stamp to t_k along the jerk the node commanded
(:meth:`~walking_mpc.mpc.WalkingMpc.advance_state`). A tick without a new estimate runs open
loop on the prediction (``step(None)``). The first estimate after start-up re-initialises the
feet under the robot when it is more than ``estimator.reinit_distance`` from them (a restarted
generator). When neither an estimate nor the prediction is plausible (state lost) the tick
publishes the stand-still plan over the current supports and an ERROR: every tick publishes.

Every plan is checked before it is published (:func:`walking_mpc.plausibility.check_plan`,
``plausibility.*`` parameters: finite, the CoM of the first ``plausibility.horizon`` seconds
near the feet on the ground and not too fast, consecutive footsteps not too far apart): an
implausible plan is replaced by the core's stand-still plan
(:meth:`~walking_mpc.mpc.WalkingMpc.stand_still`: no more steps, rest above the feet), and
``/diagnostics`` says ERROR with the reason (``implausible.reason``, ``implausible_plans``); if
the stand-still plan is implausible too (the feet themselves), only ``/diagnostics`` is
published. The stand-still plan is then held (``implausible.holding``; a ``cmd_vel`` does not
release it) until the generator is re-initialised (the estimate jumped to a CoM at rest: a
plant reset) or given a new footstep plan. The tail of the preview is not bounded: it
diverges in walks that recover (see :mod:`walking_mpc.plausibility`).

Inputs are taken at the tick, not by the executor (:mod:`walking_mpc.nodes.polled`): each
tick first takes what is queued, at most ``input_depth`` messages per estimate topic (keep-last,
so the newest), serialized, and reads them without rclpy building the messages; an estimator at
any rate costs at most that per tick and never delays a tick. A ``footsteps`` message's sizes
(``joint_names``, ``points``, bytes) are checked on its CDR bytes before it is deserialised.

A velocity goal (``cmd_vel``) older than ``cmd_vel_timeout`` (ROS time, from the tick that took
it) brings the robot to a stop: the current step is finished, the feet are closed, the robot
stands (diagnostics say why); the next ``cmd_vel`` walks again. A goal beyond
``cmd_vel_max_linear`` / ``cmd_vel_max_angular`` is refused as implausible, one within them but
beyond the step limits is followed clamped and reported. The live ``cmd_vel`` stream wins over
a plan (:class:`walking_mpc.commands.CommandArbiter`): a plan arriving while it streams is
refused with the reason, a ``cmd_vel`` overriding a plan is reported.

Never silent: every drop, open-loop tick, stall (a late tick, skipped samples), time jump,
clamp and override keeps ``/diagnostics`` at WARN with its reason for ``notice_hold``
(:class:`walking_mpc.commands.Notices`); a safety parameter (``SAFETY_PARAMETERS``) changed at
runtime is logged and keeps it at WARN while it differs from its start-up value.

Topics (relative names; inputs keep the latest, reliable, volatile; 50 = ``input_depth``):

======================  =========================================  =========  ============
topic                   type                                       rate       QoS
======================  =========================================  =========  ============
``com_state``           nav_msgs/Odometry (in)                     estimator  keep last 50
``zmp_measured``        geometry_msgs/PointStamped (in)            estimator  keep last 50
``cmd_vel``             geometry_msgs/Twist (in): velocity mode    any        keep last 10
``footsteps``           trajectory_msgs/MultiDOFJointTrajectory    on change  keep last 5
                        (in): footstep plan
``zmp``                 geometry_msgs/PointStamped: ZMP of c_k     1 / T      keep last 10
``zmp_preview``         nav_msgs/Path: z_{k+1} .. z_{k+N}          1 / T      keep last 10
``com``                 nav_msgs/Odometry: CoM state c_k           1 / T      keep last 10
``com_trajectory``      trajectory_msgs/MultiDOFJointTrajectory:   1 / T      keep last 10
                        c_k .. c_{k+N}, constant jerk in between
``footsteps/ref``       MultiDOFJointTrajectory: reference steps   1 / T      keep last 10
``footsteps/actual``    MultiDOFJointTrajectory: adapted steps     1 / T      keep last 10
``markers``             visualization_msgs/MarkerArray             1 / T      keep last 10
``/diagnostics``        diagnostic_msgs/DiagnosticArray            1 / T      keep last 10
======================  =========================================  =========  ============

An output is built and published only while someone subscribes to it (``outputs`` maps each
topic to its publisher; the markers alone cost about half of a tick); the topics always exist.

Robustness: a message with non-finite values, a frame other than ``gait.frame_id``, a stamp
older than the last accepted one on its topic, older than ``state_timeout`` (estimates) or
more than ``state_timeout`` in the future (so that one badly stamped message cannot block a
topic), or a plan the
core refuses (:class:`~walking_mpc.exceptions.PlanError`; the previous plan stays) is dropped
with a throttled warning and counted in the diagnostics with its reason; the node keeps
ticking. A failed solve yields the core's fallback (the previous plan shifted), which is
published, logged and reported (diagnostics level ERROR). A ``footsteps`` message stamped
zero is taken as stamped at its reception. When ROS time jumps back (a simulation or a bag
restarted) the last accepted stamps and the pending estimates are forgotten.

Managed node (:mod:`walking_mpc.nodes.managed`, the ROS 2 lifecycle: ``ros2 lifecycle set
/walking_pattern_generator configure`` ...): configure reads and validates the parameters and
builds the core, its inputs and the tick timer (an invalid value or plan file refuses the
transition with the reason, logged); activate enables the outputs (lifecycle publishers) and
starts ticking; deactivate stops ticking and every output, so each consumer of
``com_trajectory`` (``nao_controller``, ``whole_body_ik``, ``lipm_simulator``) brings the robot
to a stand with its safe stop after its ``plan_timeout``, and the core restarts: activated
again it re-initialises standing at the first estimate at rest (a new plan or ``cmd_vel``
walks); cleanup drops the core. ``autostart`` (default true) configures and activates at
start-up, raising a configure error: the plain node of ``ros2 run``.

Parameters: every field of :class:`~walking_mpc.params.WalkingConfig` as ``group.field``
(:mod:`walking_mpc.nodes.ros_params`; QP sizes and the model are read-only), plus the node's
own ``state_timeout`` and ``plan_file``. Changes are validated like the YAML and applied with
:meth:`~walking_mpc.mpc.WalkingMpc.update_config` at the next tick; refusals return
``SetParametersResult(successful=False, reason=...)``.

Run::

    walking_pattern_generator --ros-args \
        --params-file <share>/walking_mpc/config/walking_mpc.yaml \
        --params-file <share>/walking_mpc/config/walking_pattern_generator.yaml
"""
from __future__ import annotations

import os
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, Twist
from nav_msgs.msg import Odometry, Path
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.timer import Timer
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from walking_mpc.estimation import EstimateGateParams, grid_time
from walking_mpc.exceptions import ConfigError, PlanError, StateError
from walking_mpc.footsteps import load_plan
from walking_mpc.generator import Generator
from walking_mpc.generator_params import (GeneratorParams, SAFETY_PARAMETERS, settings_specs,
                                          split_values)
from walking_mpc.lipm import check_state
from walking_mpc.mpc import MpcResult, WalkingMpc
from walking_mpc.nodes import ros_params, spin_node
from walking_mpc.nodes.input_gate import InputGate
from walking_mpc.nodes.managed import ManagedNode
from walking_mpc.nodes.msgs import com as com_msgs
from walking_mpc.nodes.msgs import footsteps as footstep_msgs
from walking_mpc.nodes.msgs import markers as marker_msgs
from walking_mpc.nodes.msgs.diagnostics import DiagnosticsBuffer, WARN
from walking_mpc.nodes.msgs.serialized import CheckedWriter
from walking_mpc.nodes.msgs.time import ns_to_stamp, stamp_to_ns
from walking_mpc.nodes.polled import PolledGroup, take_raw
from walking_mpc.params import find_config, WalkingConfig
from walking_mpc.plausibility import PlanLimits
from walking_mpc.verdicts import Tick, TickKind

NODE_NAME = 'walking_pattern_generator'
INPUTS = ('com_state', 'zmp_measured', 'cmd_vel', 'footsteps')
#: Output topics and their types (``PatternGenerator.outputs`` maps them to the publishers).
OUTPUTS = {'zmp': PointStamped, 'zmp_preview': Path, 'com': Odometry,
           'com_trajectory': MultiDOFJointTrajectory, 'footsteps/ref': MultiDOFJointTrajectory,
           'footsteps/actual': MultiDOFJointTrajectory, 'markers': MarkerArray,
           '/diagnostics': DiagnosticArray}
#: cmd_vel kept between two ticks: each is checked in order (an implausible one is reported
#: even when a good one follows it), the last plausible one is the goal.
CMD_VEL_DEPTH = 10


def generator_specs() -> list[ros_params.Spec]:
    """
    Parameter specifications of the node: the generator's own, then every WalkingConfig group.

    :return: ``[(name, default, metadata)]``.
    """
    return settings_specs() + ros_params.config_specs()


#: The parameters the node declares (its README table: :mod:`walking_mpc.tools.param_docs`).
SPECS: list[ros_params.Spec] = generator_specs()


def _input_qos(depth: int) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE)


class PatternGenerator(ManagedNode):
    """Walking pattern generator: estimates, velocity goals and plans in; plans out."""

    def __init__(self, **kwargs: Any):
        """
        Declare the parameters and the lifecycle outputs; configure and activate (autostart).

        :param kwargs: Forwarded to ``rclpy.node.Node`` (``context``, ``parameter_overrides``).
        :raises ConfigError: If the parameters break a validation rule or the plan file is
            not found (``autostart``: the configure transition failed).
        :raises PlanError: If the plan file is malformed or breaks a plan rule (``autostart``).
        :raises rclpy.exceptions.InvalidParameterValueException: For an out-of-range override.
        """
        super().__init__(NODE_NAME, **kwargs)
        ros_params.declare_specs(self, generator_specs())
        self.core: Generator | None = None      # built by the configure transition
        # com_trajectory keeps 3 s of plans: a consumer that stalled gets every plan in order;
        # lifecycle publishers: they publish only while the node is active
        self.outputs = {topic: self.create_lifecycle_publisher(
            kind, topic, 30 if topic == 'com_trajectory' else 10)
            for topic, kind in OUTPUTS.items()}
        self.autostart()        # configure and activate now, unless autostart is false

    # ------------------------------------------------------------------ lifecycle
    def deactivated(self, reason: str) -> None:
        """
        Say so on /diagnostics (WARN, the last message) and restart the core.

        Reactivated, the generator re-initialises at the robot at rest, not on the old plan.
        """
        self.core.restart(reason)
        self.outputs['/diagnostics'].publish(self._diagnostics.fill(
            self._now(), WARN, f'{reason}: no output until activated', self.inputs.values()))

    def unconfigure(self) -> None:
        """Drop the core, the inputs and the parameter callback."""
        for sub, _, _ in self._polled:
            self.destroy_subscription(sub)
        self.remove_on_set_parameters_callback(self.on_set_parameters)
        self.core = None

    def configure(self) -> Timer:
        """Read and validate the parameters; build the core, the inputs, the tick timer."""
        values = ros_params.read_values(self, generator_specs())
        own, gate, limits, flat = split_values(values)
        params, config = GeneratorParams.from_dict(own), WalkingConfig.from_flat(flat)
        #: The generator (:mod:`walking_mpc.generator`): all the policy; the node wires it.
        self.core = Generator(config, params, EstimateGateParams.from_dict(gate),
                              PlanLimits.from_dict(limits), self._initial_plan(params, config),
                              {k: values[k] for k in SAFETY_PARAMETERS})
        self._staged: WalkingConfig | None = None
        self._check_parameters = ros_params.make_on_set_parameters_callback(
            self, on_change=lambda config: setattr(self, '_staged', config),
            extra_check=lambda changes: self.core.check(*split_values(changes)[:3]))
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.inputs = InputGate(config.gait.frame_id, params.state_timeout,
                                self.get_logger(), INPUTS,
                                self.core.estimator.params.future_tolerance,
                                timeout_name='state_timeout',
                                future_name='estimator.future_tolerance',
                                on_drop=self.on_drop)
        self.taken = {topic: 0 for topic in INPUTS}     # messages taken at the ticks
        self.queue_full = {topic: 0 for topic in INPUTS}    # ticks that found a full queue

        # Inputs are taken at the tick (nodes/polled.py), serialized: the executor never runs
        # a callback per message, the CDR bytes are read without rclpy building the message
        # (an Odometry's covariances, a plan's every element), and a size is known first.
        group, depth = PolledGroup(), params.input_depth
        self._polled = [
            (self.create_subscription(kind, topic, handler, _input_qos(n), raw=True,
                                      callback_group=group), handler, n)
            for kind, topic, handler, n in (
                (Odometry, 'com_state', self.on_com_state, depth),
                (PointStamped, 'zmp_measured', self.on_zmp_measured, depth),
                (Twist, 'cmd_vel', self.on_cmd_vel, CMD_VEL_DEPTH),
                (MultiDOFJointTrajectory, 'footsteps', self.on_footsteps, 5))]
        # outputs allocated once and updated in place every tick (rclpy serialises a message
        # at publish(), so reusing the object never changes a message already sent)
        self._zmp_msg, self._com_msg = PointStamped(), Odometry()
        n = config.mpc.horizon_steps                        # read-only: sizes are fixed
        self._preview_buf = com_msgs.PathBuffer(n)
        self._trajectory_buf = com_msgs.ComTrajectoryBuffer(n + 1)
        self._ref_buf = footstep_msgs.FootstepsBuffer(use_actual=False)
        self._actual_buf = footstep_msgs.FootstepsBuffer(use_actual=True)
        self._diagnostics = DiagnosticsBuffer(f'{self.get_name()}: mpc')
        # the two hand-written CDR writers, used once checked against rclpy (serialized.py)
        self._markers_writer = CheckedWriter(MarkerArray)
        self._diagnostics_writer = CheckedWriter(DiagnosticArray)
        return self.create_timer(config.mpc.sampling_period, self.on_timer,
                                 autostart=False)    # ticks while active

    def _initial_plan(self, params: GeneratorParams, config: WalkingConfig):
        path = params.plan_file
        if not path:
            return None
        if not os.path.isfile(path):
            path = find_config(path, 'plan_file')
        self.get_logger().info(f'walking the plan {path}')
        return load_plan(path, config.gait)

    # ------------------------------------------------------------------ properties
    @property
    def mpc(self) -> WalkingMpc:
        """The core pattern generator (read it, do not drive it from outside the node)."""
        return self.core.mpc

    @property
    def config(self) -> WalkingConfig:
        """The configuration in force."""
        return self.core.config

    @property
    def params(self) -> GeneratorParams:
        """The node's own parameters."""
        return self.core.params

    @property
    def last_result(self) -> MpcResult | None:
        """The plan of the last tick (None before)."""
        return self.core.last_result

    @property
    def dropped(self) -> dict[str, int]:
        """Dropped messages per input topic (the input gate's counters)."""
        return self.inputs.dropped

    @property
    def drop_reasons(self) -> dict[str, str]:
        """Reason of the last drop per input topic."""
        return self.inputs.reasons

    @property
    def tick_time_ns(self) -> int | None:
        """ROS time [ns] t_k of the last tick's sample k (``last_result``; None before)."""
        return self.core.tick_ns

    @property
    def epoch_ns(self) -> int | None:
        """ROS time [ns] of sample 0 (None before the first tick)."""
        return self.core.clock.epoch_ns

    # ------------------------------------------------------------------ parameters
    def on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        self._staged = None
        result = self._check_parameters(parameters)
        if not result.successful:
            return result
        try:
            self.core.update({p.name: ros_params.to_python(p.value) for p in parameters},
                             self._staged)
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        finally:
            self._staged = None
        self.inputs.timeout = self.params.state_timeout
        self.inputs.future_tolerance = self.core.estimator.params.future_tolerance
        self.inputs.log(self.core.take_events())
        return result

    # ------------------------------------------------------------------ inputs
    def _now(self) -> int:
        return self.get_clock().now().nanoseconds

    def on_drop(self, topic: str, reason: str) -> None:
        """Every drop the input gate counts is also a notice on /diagnostics."""
        self.core.notices.note(f'dropped.{topic}', reason, self._now())

    def _take_inputs(self) -> None:
        """Take the queued inputs, oldest first, topic by topic (estimates, cmd_vel, plans)."""
        for sub, handler, depth in self._polled:
            taken = take_raw(sub, depth)
            topic = sub.topic_name.rsplit('/', 1)[-1]
            self.taken[topic] = self.taken.get(topic, 0) + len(taken)
            if depth > 1 and len(taken) == depth:
                self.queue_full[topic] = self.queue_full.get(topic, 0) + 1
            for data, _ in taken:
                try:
                    handler(data)
                except Exception as exc:    # noqa: B902 -- one bad message never costs a tick
                    self.inputs.drop(topic, f'unreadable: {type(exc).__name__}: {exc}')

    def on_com_state(self, msg: Odometry | bytes) -> None:
        try:
            header, com = com_msgs.odometry_fields(msg)    # raw subscription: CDR bytes
            stamp = self.inputs.accept('com_state', header, self._now())
            if stamp is None:
                return
            com_msgs.check_com(com)
            check_state(np.vstack([com, np.zeros((1, 2))]))      # plausible magnitudes
        except StateError as exc:
            self.inputs.drop('com_state', str(exc))
            return
        self.inputs.commit('com_state', stamp)
        self.core.add_com(stamp, com)

    def on_zmp_measured(self, msg: PointStamped | bytes) -> None:
        try:
            header, zmp = com_msgs.point_fields(msg)       # raw: CDR bytes
            stamp = self.inputs.accept('zmp_measured', header, self._now())
            if stamp is None:
                return
            if not np.all(np.isfinite(zmp)):
                raise StateError('zmp_measured is not finite')
        except StateError as exc:
            self.inputs.drop('zmp_measured', str(exc))
            return
        self.inputs.commit('zmp_measured', stamp)
        self.core.add_zmp(stamp, zmp)

    def on_cmd_vel(self, msg: Twist | bytes) -> None:
        try:    # taken at the tick (or by a direct call): its arrival counts from now
            self.core.command_velocity(com_msgs.twist_fields(msg), self._now())
        except StateError as exc:
            self.inputs.drop('cmd_vel', str(exc))
        self.inputs.log(self.core.take_events())

    def on_footsteps(self, msg: MultiDOFJointTrajectory | bytes) -> None:
        now = self._now()
        try:    # the sizes are checked on the CDR bytes, before deserialisation
            msg = (footstep_msgs.trajectory_from_cdr(msg, self.params.max_plan_steps)
                   if isinstance(msg, bytes) else msg)
            stamp = self.inputs.accept('footsteps', msg.header, now, zero_is_now=True,
                                       aged=False)
            if stamp is None:
                return
            footstep_msgs.check_trajectory_size(msg, self.params.max_plan_steps)
        except PlanError as exc:
            self.inputs.drop('footsteps', str(exc))
            return
        refusal = self.core.plan_refusal(now)
        if refusal is not None:
            self.inputs.drop('footsteps', f'plan refused (rule source): {refusal}')
            return
        try:
            if stamp_to_ns(msg.header.stamp) == 0:
                msg.header.stamp = ns_to_stamp(stamp)
            plan = footstep_msgs.plan_from_msg(msg, self.config.gait,
                                               self.core.next_sample_ns(now),
                                               self.config.mpc.sampling_period)
            self.core.set_plan(plan)
        except PlanError as exc:
            self.inputs.drop('footsteps', f'plan refused (rule {exc.rule or "?"}): {exc}')
            return
        self.inputs.commit('footsteps', stamp)
        self.get_logger().info(f'new footstep plan of {len(plan.steps)} steps')

    # ------------------------------------------------------------------ the tick
    def on_timer(self) -> None:
        """Run the tick from the timer, with the nominal time of this call (its grid)."""
        now = self._now()
        until = self.tick_timer.time_until_next_call()
        self.on_tick(grid_time(now, None if until is None else now + until,
                               self.tick_timer.timer_period_ns))

    def on_tick(self, nominal_ns: int | None = None) -> None:
        """
        Take the queued inputs, solve the sample of this time, publish.

        :param nominal_ns: The timer's nominal time of this call (the epoch is the first
            one's); None for a direct call, whose first time is then the epoch.
        """
        if self._now() == 0 or not self.active:
            return  # simulated time not received yet, or not active
        self._take_inputs()
        now = self._now()
        tick = self.core.tick(now, nominal_ns,
                              self.outputs['com_trajectory'].get_subscription_count() > 0)
        if tick.time_jump:
            self.inputs.reset()
        self.inputs.log(self.core.take_events())
        if tick.kind is TickKind.PLAN:
            self._publish(tick, tick.t_ns)
        elif tick.kind is not TickKind.SOLVED_EARLIER:  # waiting: /diagnostics only
            d = self.core.diagnosis(now, tick)
            self.outputs['/diagnostics'].publish(self._diagnostics.fill(
                now, bytes([d.level]), d.message, {**d.values, **self.inputs.values()}))

    def _publish(self, tick: Tick, now: int) -> None:
        """Publish every output that has a subscriber (the others are not even built)."""
        res, cfg = tick.result, self.config
        plan, frame = res.plan, cfg.gait.frame_id
        T, c_z = cfg.mpc.sampling_period, cfg.lipm.com_height
        out = self.outputs
        wanted = {topic for topic, pub in out.items() if pub.get_subscription_count() > 0}
        if not tick.publish_plan:
            wanted &= {'/diagnostics'}
        if 'zmp' in wanted:
            out['zmp'].publish(com_msgs.fill_point(self._zmp_msg, now, frame, plan.zmp_now))
        if 'zmp_preview' in wanted:
            if self._preview_buf.n_points != len(plan.zmp):
                self._preview_buf = com_msgs.PathBuffer(len(plan.zmp))
            self._preview_buf.fill(plan.zmp, now, frame, T)
            _send(out['zmp_preview'], self._preview_buf)
        if 'com' in wanted:
            out['com'].publish(com_msgs.fill_com_odometry(self._com_msg, now, frame,
                                                          plan.com[0], c_z))
        if 'com_trajectory' in wanted:
            if self._trajectory_buf.n_points != len(plan.com):
                self._trajectory_buf = com_msgs.ComTrajectoryBuffer(len(plan.com))
            self._trajectory_buf.fill(plan.com, now, frame, T, c_z)
            _send(out['com_trajectory'], self._trajectory_buf)
        for topic, buf in (('footsteps/ref', self._ref_buf),
                           ('footsteps/actual', self._actual_buf)):
            if topic in wanted:     # footstep times count from sample 0
                buf.fill(plan.footsteps, now, self.epoch_ns, frame)
                _send(out[topic], buf)
        if 'markers' in wanted:                  # the costliest message: CDR straight
            out['markers'].publish(self._markers_writer.publishable(
                lambda: marker_msgs.markers_cdr(res, cfg, now),
                lambda: marker_msgs.markers_msg(res, cfg, now)))
        if '/diagnostics' in wanted:
            # degraded when refused: the messages go through rclpy's conversion
            refused = self._markers_writer.refused or self._diagnostics_writer.refused
            d = self.core.diagnosis(now, tick, refused)
            values = {'wire': refused or 'checked CDR writers', **d.values}
            values.update({f'taken.{k}': n for k, n in self.taken.items()})
            values.update({f'queue_full.{k}': n for k, n in self.queue_full.items() if n})
            values.update(self.inputs.values())
            buf = self._diagnostics.update(now, bytes([d.level]), d.message, values)
            out['/diagnostics'].publish(self._diagnostics_writer.publishable(
                buf.serialized, lambda: buf.msg))


def _send(publisher, buf) -> None:
    """
    Publish a buffer's message serialized (its self-checked image: no conversion at publish).

    The message object when the buffer has no image yet (a layout :mod:`serialized` cannot
    patch).
    """
    data = buf.serialized()
    publisher.publish(buf.msg if data is None else data)


def main(args: list[str] | None = None) -> None:
    """
    Run the ``walking_pattern_generator`` node until shutdown.

    :param args: ROS command-line arguments (default ``sys.argv``).
    """
    spin_node(PatternGenerator, args)


if __name__ == '__main__':
    main()
