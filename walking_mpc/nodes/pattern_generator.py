# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
ROS 2 node ``walking_pattern_generator``: the LMPC walking pattern generator on ROS topics.

Every ``mpc.sampling_period`` T of ROS time (``use_sim_time`` works) the node builds the CoM
state from the latest estimates, calls :meth:`walking_mpc.mpc.WalkingMpc.step` once and
publishes the result. All maths is in the core; the node gates the inputs
(:class:`~walking_mpc.nodes.input_gate.InputGate`), converts messages
(:mod:`walking_mpc.nodes.msgs`, which also documents the footstep and CoM trajectory
conventions), calls, publishes and logs.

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

import dataclasses
import math
from dataclasses import dataclass
import os
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, Twist
from nav_msgs.msg import Odometry, Path
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from walking_mpc.commands import (check_velocity_command, CommandArbiter, describe_clamp,
                                  Notices)
from walking_mpc.estimation import (AT_REST, BLEND, Estimate, Estimator, EstimatorParams,
                                    grid_time,
                                    REINITIALISE, REJECT, RESYNC, SampleClock, SUSPECT)
from walking_mpc.exceptions import ConfigError, PlanError, StateError
from walking_mpc.footsteps import load_plan
from walking_mpc.lipm import capture_point, check_state
from walking_mpc.mpc import MpcResult, WalkingMpc
from walking_mpc.nodes import ros_params, spin_node
from walking_mpc.nodes.input_gate import InputGate, WARN_PERIOD
from walking_mpc.nodes.msgs import com as com_msgs
from walking_mpc.nodes.msgs import footsteps as footstep_msgs
from walking_mpc.nodes.msgs import markers as marker_msgs
from walking_mpc.nodes.msgs.diagnostics import DiagnosticsBuffer, ERROR, OK, WARN
from walking_mpc.nodes.msgs.serialized import CheckedWriter
from walking_mpc.nodes.msgs.time import ns_to_stamp, stamp_to_ns
from walking_mpc.nodes.polled import PolledGroup, take_raw
from walking_mpc.params import ParamGroup, find_config, param, WalkingConfig
from walking_mpc.plausibility import check_plan, PlanLimits

NODE_NAME = 'walking_pattern_generator'
INPUTS = ('com_state', 'zmp_measured', 'cmd_vel', 'footsteps')
#: Output topics and their types (``PatternGenerator.outputs`` maps them to the publishers).
OUTPUTS = {'zmp': PointStamped, 'zmp_preview': Path, 'com': Odometry,
           'com_trajectory': MultiDOFJointTrajectory, 'footsteps/ref': MultiDOFJointTrajectory,
           'footsteps/actual': MultiDOFJointTrajectory, 'markers': MarkerArray,
           '/diagnostics': DiagnosticArray}


@dataclass(frozen=True)
class GeneratorParams(ParamGroup):
    """Parameters of the pattern generator node itself (the core uses WalkingConfig)."""

    state_timeout: float = param(0.3, 'A com_state or zmp_measured older than this is dropped',
                                 's', 0.001, 60.0, positive=True)
    plan_file: str = param('', 'Footstep plan (YAML/JSON) walked from start-up; a relative path '
                           'is looked up in the config directory; empty = stand',
                           read_only=True)
    cmd_vel_timeout: float = param(0.5, 'A velocity goal older than this stops the walk (finish '
                                   'the step, close the feet, stand); 0 = never', 's', 0.0,
                                   3600.0)
    wait_for_estimate: bool = param(True, 'Start ticking (and walking) once a com_state has '
                                    'arrived and com_trajectory has a subscriber; before, only '
                                    '/diagnostics (WARN); false: open loop from start-up')
    lead_lateness: float = param(0.5, 'A tick later than this fraction of T after its sample '
                                 'plans for the next sample (published before that sample '
                                 'starts); 1 = never', '', 0.0, 1.0)
    max_plan_steps: int = param(500, 'Footstep plans with more steps (points or joint_names), or '
                                'more than 1 KiB per step serialized, are refused before they '
                                'are deserialised', '', 2, 100000)
    input_depth: int = param(50, 'com_state and zmp_measured kept between two ticks (keep-last '
                             'QoS depth; inputs are taken at the tick, at most this many per '
                             'topic, whatever their rate)', '', 1, 1000, read_only=True)
    cmd_vel_max_linear: float = param(1.0, 'Plausibility bound on |(linear.x, linear.y)| of a '
                                      'cmd_vel: a larger one is refused (the step limits clamp '
                                      'what is below, reported)', 'm/s', 0.01, 100.0)
    cmd_vel_max_angular: float = param(3.0, 'Plausibility bound on |angular.z| of a cmd_vel: a '
                                       'larger one is refused', 'rad/s', 0.01, 100.0)
    notice_hold: float = param(2.0, 'An event (drop, open-loop tick, stall, time jump, clamp, '
                               'override) keeps /diagnostics at WARN with its reason this long',
                               's', 0.1, 60.0)
    time_jump: float = param(1.0, 'ROS time moving on by more than this between two ticks '
                             '(a stall, a /clock jump), or back, is a time jump: no plan until '
                             'the next estimate, which re-initialises the generator standing '
                             'there (WARN)', 's', 0.01, 3600.0, positive=True)


ESTIMATOR_PREFIX = 'estimator.'
PLAUSIBILITY_PREFIX = 'plausibility.'
#: Parameters that make the robot safe; a change at runtime is logged (WARN) and keeps
#: /diagnostics at WARN while they differ from their start-up values.
SAFETY_PARAMETERS = ('state_timeout', 'cmd_vel_timeout', 'cmd_vel_max_linear',
                     'cmd_vel_max_angular', 'max_plan_steps', 'estimator.future_tolerance',
                     'estimator.innovation_position', 'estimator.innovation_velocity',
                     'estimator.innovation_acceleration', 'estimator.innovation_blend',
                     'estimator.innovation_reject_ratio', 'estimator.innovation_timeout',
                     'estimator.reinit_distance', 'estimator.resync_gap',
                     'estimator.consistency_window', 'estimator.consistency_tolerance',
                     'mpc.fall_timeout',
                     'mpc.stop_after_failures', 'mpc.divergence_margin')
#: Serialized bytes allowed per plan step (a step with a transform, a velocity and an
#: acceleration and its name takes about 200), plus a fixed allowance for the header.
PLAN_BYTES_PER_STEP, PLAN_BYTES_FIXED = 1024, 4096
#: cmd_vel kept between two ticks: each is checked in order (an implausible one is reported
#: even when a good one follows it), the last plausible one is the goal.
CMD_VEL_DEPTH = 10


def generator_specs() -> list[ros_params.Spec]:
    """
    Parameter specifications of the node: its own fields, then every WalkingConfig group.

    :return: ``[(name, default, metadata)]``.
    """
    defaults = GeneratorParams()
    own = [(f.name, getattr(defaults, f.name), dict(f.metadata))
           for f in dataclasses.fields(GeneratorParams)]
    est = EstimatorParams()
    estimator = [(ESTIMATOR_PREFIX + f.name, getattr(est, f.name), dict(f.metadata))
                 for f in dataclasses.fields(EstimatorParams)]
    lim = PlanLimits()
    limits = [(PLAUSIBILITY_PREFIX + f.name, getattr(lim, f.name), dict(f.metadata))
              for f in dataclasses.fields(PlanLimits)]
    return own + estimator + limits + ros_params.config_specs()


#: The parameters the node declares (its README table: :mod:`walking_mpc.tools.param_docs`).
SPECS: list[ros_params.Spec] = generator_specs()


def _input_qos(depth: int) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE)


class PatternGenerator(Node):
    """Walking pattern generator: estimates, velocity goals and plans in; plans out."""

    def __init__(self, **kwargs: Any):
        """
        Declare the parameters, build the core, create the interfaces and the tick timer.

        :param kwargs: Forwarded to ``rclpy.node.Node`` (``context``, ``parameter_overrides``).
        :raises ConfigError: If the parameters break a validation rule or the plan file is
            not found.
        :raises PlanError: If the plan file is malformed or breaks a plan rule.
        :raises rclpy.exceptions.InvalidParameterValueException: For an out-of-range override.
        """
        super().__init__(NODE_NAME, **kwargs)
        self._specs = generator_specs()
        self._own_names = {f.name for f in dataclasses.fields(GeneratorParams)}
        self._estimator_names = {ESTIMATOR_PREFIX + f.name
                                 for f in dataclasses.fields(EstimatorParams)}
        self._limit_names = {PLAUSIBILITY_PREFIX + f.name for f in dataclasses.fields(PlanLimits)}
        ros_params.declare_specs(self, self._specs)
        values = ros_params.read_values(self, self._specs)
        self._params = GeneratorParams.from_dict(
            {k: v for k, v in values.items() if k in self._own_names})
        estimator_params = EstimatorParams.from_dict(
            {k[len(ESTIMATOR_PREFIX):]: v for k, v in values.items()
             if k in self._estimator_names})
        self._limits = PlanLimits.from_dict(
            {k[len(PLAUSIBILITY_PREFIX):]: v for k, v in values.items()
             if k in self._limit_names})
        config = WalkingConfig.from_flat(
            {k: v for k, v in values.items() if k not in self._own_names
             and k not in self._estimator_names and k not in self._limit_names})
        self._mpc = WalkingMpc(config, self._initial_plan(config))
        self._estimator = Estimator(estimator_params, config.lipm.com_height,
                                    config.lipm.gravity, self._params.state_timeout)
        self._staged: WalkingConfig | None = None
        self._check_parameters = ros_params.make_on_set_parameters_callback(
            self, on_change=self._stage_config, extra_check=self._check_own)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self.notices = Notices(self._params.notice_hold)
        self.inputs = InputGate(config.gait.frame_id, self._params.state_timeout,
                                self.get_logger(), INPUTS, estimator_params.future_tolerance,
                                timeout_name='state_timeout',
                                future_name='estimator.future_tolerance',
                                on_drop=self._on_drop)
        self.commands = CommandArbiter(self._params.cmd_vel_timeout)
        if self._params.plan_file:
            self.commands.on_plan()
        self._launch_values = {k: values[k] for k in SAFETY_PARAMETERS}
        self._safety_changed: dict[str, tuple] = {}     # name -> (start-up value, value)
        self.clock = SampleClock(config.mpc.sampling_period, self._params.lead_lateness)
        self._tick_ns: int | None = None                    # ROS time t_k of the last tick
        self._initialised = self._params.plan_file != ''    # feet from a plan: keep them
        self._cmd_vel_ns: int | None = None                 # reception of the last cmd_vel
        self._cmd_vel_status = 'none'
        self.last_result: MpcResult | None = None
        self.open_loop_ticks = 0
        self.skipped_ticks = 0      # neither the estimate nor the prediction was plausible
        self.skipped_samples = 0    # samples the clock passed without a tick
        self.late_ticks = 0         # callbacks later than lead_lateness T: planned ahead
        self.lateness_ns = 0        # of the last callback after its sample's nominal time
        self.max_lateness_ns = 0
        self.taken = {topic: 0 for topic in INPUTS}     # messages taken at the ticks
        self.queue_full = {topic: 0 for topic in INPUTS}    # ticks that found a full queue
        self.reinitialisations = 0
        self.time_jumps = 0
        self._last_tick_ns: int | None = None   # ROS time of the last tick callback
        self._jump = ''                         # a time jump waiting for its estimate
        self._hold = ''
        self.implausible_plans = 0  # plans replaced by the stand-still plan (check_plan)
        self._implausible = ''      # why this tick's plan was replaced ('' if it was not)
        self._replaced: MpcResult | None = None     # the plan replaced (its divergence)
        self._holding = ''          # since when and why the stand-still plan is held
        self._state_source = 'none'

        # Inputs are taken at the tick (nodes/polled.py), serialized: the executor never runs
        # a callback per message, the CDR bytes are read without rclpy building the message
        # (an Odometry's covariances, a plan's every element), and a size is known first.
        group = PolledGroup()
        depth = self._params.input_depth
        self._polled = [
            (self.create_subscription(kind, topic, handler, _input_qos(n), raw=True,
                                      callback_group=group), handler, n)
            for kind, topic, handler, n in (
                (Odometry, 'com_state', self._on_com_state, depth),
                (PointStamped, 'zmp_measured', self._on_zmp_measured, depth),
                (Twist, 'cmd_vel', self._on_cmd_vel, CMD_VEL_DEPTH),
                (MultiDOFJointTrajectory, 'footsteps', self._on_footsteps, 5))]
        # com_trajectory keeps 3 s of plans: a consumer that stalled gets every plan in order
        self.outputs = {topic: self.create_publisher(
            kind, topic, 30 if topic == 'com_trajectory' else 10)
            for topic, kind in OUTPUTS.items()}
        # outputs allocated once and updated in place every tick (rclpy serialises a message
        # at publish(), so reusing the object never changes a message already sent)
        self._zmp_msg = PointStamped()
        self._com_msg = Odometry()
        n = config.mpc.horizon_steps                        # read-only: sizes are fixed
        self._preview_buf = com_msgs.PathBuffer(n)
        self._trajectory_buf = com_msgs.ComTrajectoryBuffer(n + 1)
        self._ref_buf = footstep_msgs.FootstepsBuffer(use_actual=False)
        self._actual_buf = footstep_msgs.FootstepsBuffer(use_actual=True)
        self._diagnostics = DiagnosticsBuffer(f'{self.get_name()}: mpc')
        # the two hand-written CDR writers, used once checked against rclpy (serialized.py)
        self._markers_writer = CheckedWriter(MarkerArray)
        self._diagnostics_writer = CheckedWriter(DiagnosticArray)
        self._timer = self.create_timer(config.mpc.sampling_period, self._on_timer)

    def _initial_plan(self, config: WalkingConfig):
        path = self._params.plan_file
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
        return self._mpc

    @property
    def config(self) -> WalkingConfig:
        """The configuration in force."""
        return self._mpc.config

    @property
    def params(self) -> GeneratorParams:
        """The node's own parameters."""
        return self._params

    @property
    def estimator(self) -> Estimator:
        """The estimate pairing and gating (read it, do not feed it from outside)."""
        return self._estimator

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
        return self._tick_ns

    @property
    def epoch_ns(self) -> int | None:
        """ROS time [ns] of sample 0 (None before the first tick)."""
        return self.clock.epoch_ns

    # ------------------------------------------------------------------ parameters
    def _check_own(self, changes: dict[str, Any]) -> None:
        mine = {k: v for k, v in changes.items() if k in self._own_names}
        if mine:
            GeneratorParams.from_dict({**self._params.to_dict(), **mine})
        est = {k[len(ESTIMATOR_PREFIX):]: v for k, v in changes.items()
               if k in self._estimator_names}
        if est:
            EstimatorParams.from_dict({**self._estimator.params.to_dict(), **est})
        lim = {k[len(PLAUSIBILITY_PREFIX):]: v for k, v in changes.items()
               if k in self._limit_names}
        if lim:
            PlanLimits.from_dict({**self._limits.to_dict(), **lim})

    def _stage_config(self, config: WalkingConfig) -> None:
        self._staged = config

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        self._staged = None
        result = self._check_parameters(parameters)
        if not result.successful:
            return result
        if self._staged is not None:
            try:
                self._mpc.update_config(self._staged)
            except ConfigError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            finally:
                self._staged = None
        changes = {p.name: ros_params.to_python(p.value) for p in parameters}
        self._note_safety_changes(changes)
        mine = {k: v for k, v in changes.items() if k in self._own_names}
        if mine:
            self._params = GeneratorParams.from_dict({**self._params.to_dict(), **mine})
            self._estimator.state_timeout = self._params.state_timeout
            self.inputs.timeout = self._params.state_timeout
            self.clock.lead_lateness = self._params.lead_lateness
            self.commands.timeout = self._params.cmd_vel_timeout
            self.notices.hold_ns = int(round(self._params.notice_hold * 1e9))
        est = {k[len(ESTIMATOR_PREFIX):]: v for k, v in changes.items()
               if k in self._estimator_names}
        if est:
            self._estimator.params = EstimatorParams.from_dict(
                {**self._estimator.params.to_dict(), **est})
            self.inputs.future_tolerance = self._estimator.params.future_tolerance
        lim = {k[len(PLAUSIBILITY_PREFIX):]: v for k, v in changes.items()
               if k in self._limit_names}
        if lim:
            self._limits = PlanLimits.from_dict({**self._limits.to_dict(), **lim})
        return result

    def _note_safety_changes(self, changes: dict[str, Any]) -> None:
        """Log a change of a safety parameter and keep it on /diagnostics (WARN)."""
        for name, value in changes.items():
            if name not in self._launch_values:
                continue
            old = self.get_parameter(name).value
            if value == old:
                continue
            self.get_logger().warning(f'safety parameter {name} changed at runtime: {old} -> '
                                      f'{value} (start-up value {self._launch_values[name]})')
            if value == self._launch_values[name]:
                self._safety_changed.pop(name, None)
            else:
                self._safety_changed[name] = (self._launch_values[name], value)

    # ------------------------------------------------------------------ inputs
    def _on_drop(self, topic: str, reason: str) -> None:
        """Every drop the input gate counts is also a notice on /diagnostics."""
        self.notices.note(f'dropped.{topic}', reason, self.get_clock().now().nanoseconds)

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

    def _on_com_state(self, msg: Odometry | bytes) -> None:
        try:
            header, com = com_msgs.odometry_fields(msg)    # raw subscription: CDR bytes
        except StateError as exc:
            self.inputs.drop('com_state', str(exc))
            return
        stamp = self.inputs.accept('com_state', header, self.get_clock().now().nanoseconds)
        if stamp is None:
            return
        try:
            com_msgs.check_com(com)
            check_state(np.vstack([com, np.zeros((1, 2))]))      # plausible magnitudes
        except StateError as exc:
            self.inputs.drop('com_state', str(exc))
            return
        self.inputs.commit('com_state', stamp)
        self._estimator.add_com(self._estimator.time_of(stamp), com)

    def _on_zmp_measured(self, msg: PointStamped | bytes) -> None:
        try:
            header, zmp = com_msgs.point_fields(msg)       # raw: CDR bytes
        except StateError as exc:
            self.inputs.drop('zmp_measured', str(exc))
            return
        stamp = self.inputs.accept('zmp_measured', header, self.get_clock().now().nanoseconds)
        if stamp is None:
            return
        try:
            if not np.all(np.isfinite(zmp)):
                raise StateError('zmp_measured is not finite')
        except StateError as exc:
            self.inputs.drop('zmp_measured', str(exc))
            return
        self.inputs.commit('zmp_measured', stamp)
        self._estimator.add_zmp(self._estimator.time_of(stamp), zmp)

    def _on_cmd_vel(self, msg: Twist | bytes) -> None:
        p = self._params
        steps_left = self._plan_steps_left()
        try:
            goal = check_velocity_command(com_msgs.twist_fields(msg), p.cmd_vel_max_linear,
                                          p.cmd_vel_max_angular)
            self._mpc.set_velocity_goal(*goal)
        except StateError as exc:
            self.inputs.drop('cmd_vel', str(exc))
            return
        # taken at the tick (or by a direct call): its arrival counts from now
        now = self._cmd_vel_ns = self.get_clock().now().nanoseconds
        self._cmd_vel_status = 'fresh'
        override = self.commands.on_cmd_vel(now, goal, steps_left)
        if override is not None:
            self._notice('override', override, now)
        planner = self._mpc._planner
        clamp = describe_clamp(goal, planner.achievable_goal(goal)) if planner else None
        if clamp is not None:
            self._notice('cmd_vel.clamped', clamp, now)

    def _plan_steps_left(self) -> int:
        """Count the steps of the plan in force that have not landed (0 in velocity mode)."""
        if self._mpc.velocity_goal is not None or self.last_result is None:
            return 0
        return sum(1 for s in self.last_result.footsteps if not s.landed)

    def _notice(self, key: str, reason: str, now: int) -> None:
        """Report an event on /diagnostics (WARN, ``notice_hold``); log it once per hold."""
        if self.notices.note(key, reason, now):
            self.get_logger().warning(f'{key}: {reason}')

    def _footsteps_from_cdr(self, data: bytes) -> MultiDOFJointTrajectory | None:
        """Check a serialized plan's sizes before deserialising it (None: refused)."""
        limit = self._params.max_plan_steps
        max_bytes = PLAN_BYTES_FIXED + PLAN_BYTES_PER_STEP * limit
        try:
            n_names, n_points = footstep_msgs.trajectory_sizes(data, limit)
        except PlanError as exc:
            self.inputs.drop('footsteps', f'plan refused (rule size): {exc}')
            return None
        too_many = [f'{field} has {n} entries > max_plan_steps {limit}'
                    for field, n in (('joint_names', n_names), ('points', n_points))
                    if n is not None and n > limit]
        if len(data) > max_bytes:
            too_many.append(f'{len(data)} bytes serialized > {max_bytes} '
                            f'({PLAN_BYTES_PER_STEP} per step of max_plan_steps)')
        if too_many:
            self.inputs.drop('footsteps', 'plan refused before deserialisation (rule size): '
                             + '; '.join(too_many))
            return None
        try:
            return deserialize_message(data, MultiDOFJointTrajectory)
        except Exception as exc:            # noqa: B902 -- rclpy's errors are not typed
            self.inputs.drop('footsteps', f'plan refused (rule size): not a serialized '
                             f'MultiDOFJointTrajectory: {type(exc).__name__}: {exc}')
            return None

    def _on_footsteps(self, msg: MultiDOFJointTrajectory | bytes) -> None:
        if isinstance(msg, bytes):
            msg = self._footsteps_from_cdr(msg)
            if msg is None:
                return
        now = self.get_clock().now().nanoseconds
        stamp = self.inputs.accept('footsteps', msg.header, now, zero_is_now=True, aged=False)
        if stamp is None:
            return
        limit = self._params.max_plan_steps
        too_many = [f'{field} has {n} entries > max_plan_steps {limit}'
                    for field, n in (('joint_names', len(msg.joint_names)),
                                     ('points', len(msg.points))) if n > limit]
        if too_many:
            self.inputs.drop('footsteps', 'plan refused (rule size): ' + '; '.join(too_many))
            return
        refusal = self.commands.plan_refusal(now)
        if refusal is not None:
            self.inputs.drop('footsteps', f'plan refused (rule source): {refusal}')
            return
        try:
            if stamp_to_ns(msg.header.stamp) == 0:
                msg.header.stamp = ns_to_stamp(stamp)
            plan = footstep_msgs.plan_from_msg(msg, self.config.gait, self._next_sample_ns(),
                                               self.config.mpc.sampling_period)
            self._mpc.set_plan(plan)
        except PlanError as exc:
            self.inputs.drop('footsteps', f'plan refused (rule {exc.rule or "?"}): {exc}')
            return
        self.inputs.commit('footsteps', stamp)
        self._holding = ''          # a new plan: walk it
        self.commands.on_plan()
        self.get_logger().info(f'new footstep plan of {len(plan.steps)} steps')

    def _next_sample_ns(self) -> int:
        """ROS time [ns] of the next sample to solve (now before the first tick)."""
        if not self.clock.started:
            return self.get_clock().now().nanoseconds
        return self.clock.time_of(self._mpc.tick)

    # ------------------------------------------------------------------ the tick
    def _check_cmd_vel(self, now: int) -> None:
        """Stop walking when the velocity goal is older than cmd_vel_timeout."""
        timeout = self._params.cmd_vel_timeout
        goal = self._mpc.velocity_goal
        if timeout <= 0.0 or self._cmd_vel_ns is None or goal is None:
            return
        age = (now - self._cmd_vel_ns) * 1e-9
        if age > timeout and np.any(goal != 0.0):
            self._mpc.set_velocity_goal(0.0, 0.0, 0.0)
            self._cmd_vel_status = (f'timeout: last cmd_vel {age:.2f} s ago > cmd_vel_timeout '
                                    f'{timeout} s, stopping')
            self._notice('cmd_vel', self._cmd_vel_status, now)

    def _state_for(self, k: int, t_k: int, now: int) -> np.ndarray | None:
        """(3, 2) state at sample k from the estimates, or None (open loop)."""
        mpc, estimator = self._mpc, self._estimator
        stale = estimator.stale
        self._hold = ''     # the reason this tick publishes no plan (the estimator's rule 4)
        if estimator.origin_ns is None:
            self._state_source = 'open loop: no estimate yet'
            return None
        off = self.clock.core_time(estimator.origin_ns)     # estimator time -> core time
        predict = ((lambda s: None) if self._jump else    # after a jump: no prediction
                   (lambda s: mpc.state_at(s + off)))
        est: Estimate | None = estimator.estimate(
            estimator.time_of(t_k), estimator.time_of(now), predict)
        if estimator.stale > stale:
            self.inputs.drop('com_state', f'stale: {estimator.stale_age:.3f} s old > '
                             f'state_timeout {self._params.state_timeout} s')
        if est is None:
            self._state_source = 'open loop: no new estimate'
            return None
        if est.velocity_reason:         # the estimator's rule 5: never silent
            self._notice('estimate.velocity', est.velocity_reason, now)
        if self._jump and np.hypot(*est.state[1]) > AT_REST:
            # the consumers stop safely meanwhile: re-initialise once the robot is at rest
            # (from a moving estimate the plan and the stopping plant drift apart)
            self._state_source = f'{self._jump}: waiting for the robot at rest'
            return None
        if self._jump:                  # the first estimate at rest after a time jump
            why, self._jump = self._jump, ''
            self._initialised = True
            return self._reinitialise(k, t_k, est, off, why)
        if not self._initialised:       # the first estimate: the feet go under the robot
            self._initialised = True
            rest = mpc.rest_state()
            if np.hypot(*(est.state[0] - rest[0])) > estimator.params.reinit_distance:
                return self._reinitialise(k, t_k, est, off, 'first estimate far from the feet')
        if est.verdict == REINITIALISE:
            return self._reinitialise(k, t_k, est, off, 'the estimate jumped and stayed there')
        if est.verdict in (SUSPECT, RESYNC):    # RESYNC: stand, re-init as after a time jump
            self._hold, self._jump = est.reason, est.reason if est.verdict == RESYNC else ''
            self._notice('resync', est.reason, now)
            self._state_source = est.reason
            return None
        dp, dv = est.innovation
        if est.verdict == REJECT:
            self._state_source = (f'open loop: estimate rejected (innovation {dp:.4f} m, '
                                  f'{dv:.3f} m/s)')
            self.get_logger().warning(self._state_source, throttle_duration_sec=WARN_PERIOD)
            return None
        if est.verdict == BLEND:
            self._state_source = (f'estimate blended with the prediction (innovation {dp:.4f} '
                                  f'm, {dv:.3f} m/s beyond the gate)')
            self.get_logger().warning(self._state_source, throttle_duration_sec=WARN_PERIOD)
        else:
            self._state_source = f'estimate ({est.zmp_source} acceleration)'
        return mpc.advance_state(est.state, est.stamp + off, self.clock.core_time(t_k))

    def _reinitialise(self, k: int, t_k: int, est: Estimate, off: float,
                      why: str) -> np.ndarray | None:
        try:    # the feet under the capture point: a moving CoM comes to rest over them
            lp = self.config.lipm
            xi = capture_point(est.state, lp.com_height, lp.gravity)
            mpc = self._mpc
            yaw = float(mpc.timeline.headings(max(mpc.tick - 1, 0), 1)[0])
            half = 0.5 * self.config.gait.step_width
            n = np.array([-np.sin(yaw), np.cos(yaw)])
            feet = ((*(xi + half * n), yaw), (*(xi - half * n), yaw))
            self._mpc.reinitialise(est.state, tick=k, feet=feet)
        except StateError as exc:
            self._state_source = f'open loop: re-initialisation refused: {exc}'
            return None
        self.reinitialisations += 1
        self._holding = ''          # restarted standing: plans are plausible again
        self._state_source = f're-initialised: {why}'
        self.get_logger().warning(f'{why}: re-initialised standing at ({est.state[0, 0]:.3f}, '
                                  f'{est.state[0, 1]:.3f}) m')
        # no plan after the restart: zero jerk from the stamp to the sample
        return self._mpc.advance_state(est.state, est.stamp + off, self.clock.core_time(t_k))

    def _on_timer(self) -> None:
        """Run the tick from the timer, with the nominal time of this call (its grid)."""
        now = self.get_clock().now().nanoseconds
        until = self._timer.time_until_next_call()
        self._on_tick(grid_time(now, None if until is None else now + until,
                                self._timer.timer_period_ns))

    def _on_tick(self, nominal_ns: int | None = None) -> None:
        """
        Take the queued inputs, solve the sample of this time, publish.

        :param nominal_ns: The timer's nominal time of this call (the epoch is the first
            one's); None for a direct call, whose first time is then the epoch.
        """
        now = self.get_clock().now().nanoseconds
        if now == 0:
            return  # simulated time not received yet
        self._take_inputs()
        now = self.get_clock().now().nanoseconds
        if not self.clock.started:
            if self._params.wait_for_estimate and (
                    self._estimator.origin_ns is None
                    or self.outputs['com_trajectory'].get_subscription_count() == 0):
                self._publish_waiting(now)          # no robot state yet, or nobody follows
                return
            self.clock.start(now, nominal_ns)       # sample 0: the first tick, on its grid
            if self._estimator.origin_ns is not None:   # kept while waiting: not stale
                self._estimator.discard_until(self._estimator.time_of(now)
                                              - self._params.state_timeout)
        gap = None if self._last_tick_ns is None else (now - self._last_tick_ns) * 1e-9
        self._last_tick_ns = now
        sample = self.clock.schedule(now, self._mpc.tick, self._mpc.tick_at)
        if sample.jumped or (gap is not None and gap > self._params.time_jump):
            self._jump = (f'ROS time jumped back {-gap:.3f} s' if sample.jumped else
                          f'ROS time jumped forward {gap:.3f} s (> time_jump '
                          f'{self._params.time_jump} s)')
            self.time_jumps += 1
            self.get_logger().warning(f'{self._jump}: input stamps and estimates reset, no '
                                      'plan until the next estimate re-initialises')
            self.inputs.reset()
            self._estimator.reset()
            self.notices.reset()
            self._notice('time_jump', f'{self._jump}: input stamps and estimates reset', now)
        self.lateness_ns = max(0, sample.late_ns)
        self.max_lateness_ns = max(self.max_lateness_ns, self.lateness_ns)
        if sample.lead:
            self.late_ticks += 1
            self._notice('stall', f'tick {sample.late_ns * 1e-6:.1f} ms late (> lead_lateness '
                         f'{self._params.lead_lateness} T): planned the next sample', now)
        if not sample.solve:
            return      # this sample was solved by an earlier callback
        k, t_k, replace = sample.k, sample.t_ns, sample.replace
        self._check_cmd_vel(now)
        state = self._state_for(k, t_k, now)
        if self._jump or self._hold:    # no plan from this prediction: the plants stop safely
            self.outputs['/diagnostics'].publish(self._diagnostics.fill(
                now, WARN, self._hold or f'{self._jump}: waiting for an estimate to re-initialise',
                {'state': self._state_source, 'time_jumps': self.time_jumps,
                 **self.inputs.values()}))
            return
        if state is None:
            self.open_loop_ticks += 1
            if self.last_result is not None or self._params.wait_for_estimate:
                self._notice('open_loop', self._state_source, now)
        try:
            result = self._mpc.step(state, tick=k, replace=replace)
        except StateError as exc:
            if state is not None:
                self.inputs.drop('com_state', str(exc))
            try:
                result = self._mpc.step(None, tick=k, replace=replace)
            except StateError as exc_open_loop:   # the prediction left the range as well
                self.skipped_ticks += 1
                self._state_source = f'lost: no plausible state ({exc_open_loop})'
                self.get_logger().error(f'state lost, publishing the stand-still plan: '
                                        f'{exc_open_loop}', throttle_duration_sec=WARN_PERIOD)
                result = self._mpc.step(self._mpc.rest_state(), tick=k, replace=replace)
        self.skipped_samples += result.skipped
        if result.skipped:
            self._notice('stall', f'{result.skipped} samples skipped (no tick ran for them)', now)
        if result.fallback:
            self.get_logger().warning(f'tick {result.tick}: solve failed, publishing the '
                                      f'fallback plan ({result.status})',
                                      throttle_duration_sec=WARN_PERIOD)
        if result.fallen:
            self.get_logger().error(f'tick {result.tick}: {result.message or "fallen"}',
                                    throttle_duration_sec=WARN_PERIOD)
        elif result.diverging:
            self.get_logger().warning(f'tick {result.tick}: diverging, capture point '
                                      f'{result.capture_point_error:.3f} m outside the supports',
                                      throttle_duration_sec=WARN_PERIOD)
        result = self._plausible(result, k)
        self.last_result = result
        self._tick_ns = t_k
        self._publish(result, t_k)

    def _plausible(self, result: MpcResult, k: int) -> MpcResult:
        """
        Replace an implausible plan by the stand-still plan (:mod:`walking_mpc.plausibility`).

        Once a plan was implausible the generator holds the stand-still plan, every tick,
        until it is re-initialised (a plant reset: the estimate jumped to a CoM at rest) or
        given a new footstep plan; a ``cmd_vel`` does not release it.

        :return: ``result`` if plausible and not holding, else the core's stand-still plan of
            sample k (itself checked: the tick then publishes nothing but ``/diagnostics`` if
            the feet are implausible too).
        """
        period = self.config.mpc.sampling_period
        reason = check_plan(result, self._limits, period)
        self._replaced = result if reason or self._holding else None
        if reason:
            self.implausible_plans += 1
            self.get_logger().error(f'tick {result.tick}: implausible plan ({reason}): holding '
                                    'the stand-still plan', throttle_duration_sec=WARN_PERIOD)
            if not self._holding:
                self._holding = f'since tick {result.tick}: {reason}'
        if not self._holding:
            self._implausible = ''
            return result
        self._implausible = reason or f'holding the stand-still plan {self._holding}'
        standing = self._mpc.stand_still(k)
        again = check_plan(standing, self._limits, period)
        if again:
            self._implausible = f'{reason}; the stand-still plan too ({again}): no plan published'
        return standing

    def _publish_waiting(self, now: int) -> None:
        """Diagnostics only, before the first estimate (``wait_for_estimate``)."""
        values = {'state': 'waiting for the first estimate', **self.inputs.values()}
        self.outputs['/diagnostics'].publish(self._diagnostics.fill(
            now, WARN, 'waiting for the first com_state and a com_trajectory subscriber: the '
            'walk starts from the robot\'s state, with a plant that follows it', values))

    def _publish(self, res: MpcResult, now: int) -> None:
        """Publish every output that has a subscriber (the others are not even built)."""
        cfg = self.config
        frame = cfg.gait.frame_id
        T = cfg.mpc.sampling_period
        c_z = cfg.lipm.com_height
        out = self.outputs
        wanted = {topic for topic, pub in out.items() if pub.get_subscription_count() > 0}
        if self._implausible.endswith('no plan published'):
            wanted &= {'/diagnostics'}
        if 'zmp' in wanted:
            out['zmp'].publish(com_msgs.fill_point(self._zmp_msg, now, frame, res.zmp_now))
        if 'zmp_preview' in wanted:
            if self._preview_buf.n_points != len(res.zmp):
                self._preview_buf = com_msgs.PathBuffer(len(res.zmp))
            self._preview_buf.fill(res.zmp, now, frame, T)
            _send(out['zmp_preview'], self._preview_buf)
        if 'com' in wanted:
            out['com'].publish(com_msgs.fill_com_odometry(self._com_msg, now, frame, res.com[0],
                                                          c_z))
        if 'com_trajectory' in wanted:
            if self._trajectory_buf.n_points != len(res.com):
                self._trajectory_buf = com_msgs.ComTrajectoryBuffer(len(res.com))
            self._trajectory_buf.fill(res.com, now, frame, T, c_z)
            _send(out['com_trajectory'], self._trajectory_buf)
        origin = self.clock.epoch_ns     # footstep times count from sample 0
        for topic, buf in (('footsteps/ref', self._ref_buf),
                           ('footsteps/actual', self._actual_buf)):
            if topic in wanted:
                buf.fill(res.footsteps, now, origin, frame)
                _send(out[topic], buf)
        if 'markers' in wanted:                  # the costliest message: CDR straight
            out['markers'].publish(self._markers_writer.publishable(
                lambda: marker_msgs.markers_cdr(res, cfg, now),
                lambda: marker_msgs.markers_msg(res, cfg, now)))
        if '/diagnostics' in wanted:
            buf = self._diagnostics_update(res, now)
            out['/diagnostics'].publish(self._diagnostics_writer.publishable(
                buf.serialized, lambda: buf.msg))

    def _diagnostics_update(self, res: MpcResult, now: int) -> DiagnosticsBuffer:
        pen = self.config.penalty
        level = OK
        message = f'{res.formulation}: {res.status}'
        if self._implausible:
            level = ERROR
            message = (f'{res.formulation}: implausible plan ({self._implausible})'
                       if self._implausible.endswith('no plan published') else
                       f'{res.formulation}: implausible plan ({self._implausible}); stand-still '
                       'plan published')
        elif self._state_source.startswith('lost'):
            level = ERROR
            message = f'state {self._state_source}; stand-still plan published'
        elif res.fallen:
            level = ERROR
            message = f'{res.formulation}: {res.message or "fallen"}'
        elif res.fallback:
            level = ERROR
            message = f'{res.formulation}: solve failed, fallback published ({res.message})'
        elif res.diverging:
            level = WARN
            message += '; diverging'
        elif self._cmd_vel_status.startswith('timeout'):
            level = WARN
            message += f'; cmd_vel {self._cmd_vel_status}'
        elif self._state_source.startswith('re-initialised: ROS time jumped'):
            level = WARN        # once: the tick of the re-initialisation
            message += f'; {self._state_source}'
        elif self._state_source.startswith(('open loop: estimate rejected', 'estimate blended')):
            level = WARN
            message += f'; {self._state_source}'
        notices = self.notices.summary(now)
        if notices:
            level = max(level, WARN)
            message += f'; {notices}'
        if self._safety_changed:
            level = max(level, WARN)
            message += '; safety parameters changed at runtime: ' + ', '.join(
                f'{k} {a} -> {b}' for k, (a, b) in self._safety_changed.items())
        refused = self._markers_writer.refused or self._diagnostics_writer.refused
        if refused:             # degraded: the messages go through rclpy's conversion
            level = max(level, WARN)
            message += f'; {refused}'
        est = self._estimator.last
        values = {
            'wire': refused or 'checked CDR writers',
            'tick': res.tick, 'time': f'{res.time:.3f}', 'formulation': res.formulation,
            'qp_status': res.status, 'ok': res.found, 'fallback': res.fallback,
            'solve_time': f'{res.solve_time:.6f}', 'update_time': f'{res.update_time:.6f}',
            'iterations': res.iterations, 'residual': f'{res.residual:.3e}',
            'xi_bound_l1': f'{res.xi_bound_l1:.6g}', 'l1_xi': pen.l1_xi,
            'l1_exact': (bool(res.xi_bound_l1 <= pen.l1_xi) if math.isfinite(res.xi_bound_l1)
                         else 'not computed'),
            'xi_bound_linf': f'{res.xi_bound_linf:.6g}', 'linf_xi': pen.linf_xi,
            'linf_exact': (bool(res.xi_bound_linf <= pen.linf_xi)
                           if math.isfinite(res.xi_bound_linf) else 'not computed'),
            'fallbacks': self._mpc.fallbacks, 'consecutive_failures': self._mpc.failures,
            'diverging': (self._replaced or res).diverging,
            'capture_point_error': f'{(self._replaced or res).capture_point_error:.6f}',
            'open_loop_ticks': self.open_loop_ticks,
            'mode': 'velocity' if self._mpc.velocity_goal is not None else 'footsteps',
            'fallen': res.fallen,
            'state': self._state_source,
            'estimate.verdict': est.verdict if est is not None else 'none',
            'estimate.innovation_position': f'{est.innovation[0]:.6f}' if est else 'nan',
            'estimate.innovation_velocity': f'{est.innovation[1]:.6f}' if est else 'nan',
            'estimate.rejected': self._estimator.rejected,
            'estimate.blended': self._estimator.blended,
            'estimate.inconsistent': self._estimator.inconsistent,
            'reinitialisations': self.reinitialisations,
            'time_jumps': self.time_jumps,
            'cmd_vel': self._cmd_vel_status,
            'skipped_samples': self.skipped_samples,
            'late_ticks': self.late_ticks,
            'lateness': f'{self.lateness_ns * 1e-9:.6f}',
            'max_lateness': f'{self.max_lateness_ns * 1e-9:.6f}',
            'state_lost_ticks': self.skipped_ticks,
            'implausible_plans': self.implausible_plans,
            'implausible.reason': self._implausible,
            'implausible.holding': self._holding,
            'command_source': self.commands.source,
            'notices': notices or 'none',
        }
        values.update({f'notices.{k}': n for k, n in self.notices.counts.items()})
        values.update({f'safety.{k}': self.get_parameter(k).value for k in SAFETY_PARAMETERS})
        values.update({f'taken.{k}': n for k, n in self.taken.items()})
        values.update({f'queue_full.{k}': n for k, n in self.queue_full.items() if n})
        values.update(self.inputs.values())
        return self._diagnostics.update(now, level, message, values)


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
