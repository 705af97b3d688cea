# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
ROS 2 node ``lipm_simulator``: closes the walking loop on the LIPM, without a robot.

Plant: :class:`walking_mpc.lipm_plant.LipmPlant` (the maths, no ROS); per axis the state
(c, c', c'') of eq. (1), integrated exactly with the piecewise-constant jerk of the latest
plan. The node gates the inputs (:class:`~walking_mpc.nodes.input_gate.InputGate`), reads them
(:mod:`walking_mpc.nodes.msgs.com`), calls :class:`walking_mpc.lipm_loop.LipmLoop` (the plant
and the policy around it: plans, pushes, the safe stop's feet, stalls, lockstep, falls, the
diagnostics level; no ROS) once per callback and publishes.

Input ``com_trajectory`` (trajectory_msgs/MultiDOFJointTrajectory, joint ``com``, frame
``frame_id``): point j at ``header.stamp + time_from_start_j`` holds the planned CoM position,
velocity and acceleration a_j; on [t_j, t_{j+1}) the jerk is (a_{j+1} - a_j) / (t_{j+1} - t_j).
A new plan applies from its ``header.stamp`` on: before that stamp the previous plan's jerk
still acts (:func:`walking_mpc.lipm_plant.splice_plans`), so a plan stamped between two ticks does
not zero the jerk of the stretch from the last tick to the stamp. Outside the (spliced) plan
the jerk is zero. A plan that arrives after the simulator has already integrated past its stamp
(the generator's computation and the delivery take a few milliseconds, more than a 10 ms tick
at times) still applies from its stamp: the integration is redone from the last tick at or
before the stamp (the states of the last ``HISTORY_DURATION`` are kept). This is what the
generator assumes when it advances an estimate with the jerk it commanded; the com_state
already published for the ticks in between are those of the old plan, the next ones are exact.

Input ``push`` (geometry_msgs/WrenchStamped, frame ``frame_id``): the force F (x, y) acts on the
CoM from ``header.stamp`` (or the reception time if the stamp is zero or already past) for
``push_duration`` seconds. F / m is integrated into velocity and position only, so the
commanded acceleration and the ZMP are unchanged (an unmodelled disturbance). Refused with a
reason (counted in ``dropped['push']`` and on ``/diagnostics``): a wrong frame, a
non-normalised stamp, a non-finite force or torque, |F| above ``push_max_force``, a stamp more
than ``push_future_tolerance`` ahead of the clock, and any push beyond ``push_max_pending``
kept at once; a push is forgotten ``HISTORY_DURATION`` after it ended. A push that arrives
after its (non-zero) stamp acts from the last tick on, later than stamped: counted in
``late_pushes`` with the delay (``push.last_delay``) on ``/diagnostics`` and logged.

Outputs, every ``period / substeps`` seconds of ROS time (``use_sim_time`` works):
``com_state`` (nav_msgs/Odometry, pose.position = (c_x, c_y, c_z), twist.linear = CoM velocity,
child frame ``com`` axis-aligned with the world) and ``zmp_measured``
(geometry_msgs/PointStamped, z = c - c_z / g c'' on the ground). Each tick integrates from the
previous tick to now, splitting the interval at plan knots and push edges so the integration
stays exact. Bad messages (non-finite values, wrong frame, malformed plans) are dropped with a
throttled warning.

Time source (``clock: true``): the simulator then owns the time. A wall (steady) timer
advances the simulated time by ``period / substeps`` per tick, at most ``real_time_factor``
simulated seconds per wall second, from ``start_time``; each step integrates, publishes the
outputs stamped with the new time and then ``/clock``, so the other nodes run with
``use_sim_time``. With ``lockstep: true`` it advances from t only once a ``com_trajectory``
stamped later than t - ``plan_period`` has arrived (the generator has answered its last tick;
free-running until the first plan, since the generator waits for an estimate); a wait longer
than ``lockstep_timeout`` of wall time advances anyway (counted on ``/diagnostics``). The
closed loop is then the same whatever the CPU load: a busy machine slows the simulated time
down instead of making the plans late.

Falls: when the capture point xi = c + c'/omega is more than ``fall_distance`` from the ZMP
z = c - c_z / g c'' (the LIPM diverges from there: xi' = omega (xi - z), and no ZMP inside the
feet brings it back), the robot has fallen: the integration stops, the fall is logged once,
``/diagnostics`` says ERROR, and the node keeps publishing the state it fell in. The plant
(:meth:`walking_mpc.lipm_plant.LipmPlant.check_fall`) then ignores every plan and push (counted in
``ignored_while_fallen``): nothing is replayed past the fall. A message on ``reset``
(std_msgs/Empty) restarts it standing at rest at ``initial_com``.
"""
from __future__ import annotations

import dataclasses
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import Empty
from trajectory_msgs.msg import MultiDOFJointTrajectory

from walking_mpc.exceptions import ConfigError, StateError
from walking_mpc.lipm_loop import LipmLoop, SimulatorParams
from walking_mpc.nodes import ros_params, spin_node
from walking_mpc.nodes.input_gate import InputGate, WARN_PERIOD
from walking_mpc.nodes.msgs import com as com_msgs
from walking_mpc.nodes.msgs.diagnostics import DiagnosticsBuffer
from walking_mpc.nodes.msgs.footsteps import quaternion_to_yaw
from walking_mpc.nodes.msgs.time import duration_to_ns
from walking_mpc.params import WalkingConfig
from walking_mpc.verdicts import Level

NODE_NAME = 'lipm_simulator'


def simulator_specs() -> list[ros_params.Spec]:
    """
    Parameter specifications of the simulator: its own fields, then the ``lipm`` group.

    :return: ``[(name, default, metadata)]``.
    """
    defaults = SimulatorParams()
    own = [(f.name, getattr(defaults, f.name), dict(f.metadata))
           for f in dataclasses.fields(SimulatorParams)]
    return own + ros_params.group_specs('lipm')


#: The parameters the node declares (its README table: :mod:`walking_mpc.tools.param_docs`).
SPECS: list[ros_params.Spec] = simulator_specs()


def _split(values: dict) -> tuple:
    """(SimulatorParams, LipmParams) of the flat parameter values."""
    return (SimulatorParams.from_dict({k: v for k, v in values.items() if '.' not in k}),
            WalkingConfig.from_flat({k: v for k, v in values.items()
                                     if k.startswith('lipm.')}).lipm)


class LipmSimulator(Node):
    """LIPM plant in the loop: plan jerk in, CoM state and measured ZMP out."""

    def __init__(self, **kwargs: Any):
        """
        Declare the parameters, create the interfaces and the tick timer.

        :param kwargs: Forwarded to ``rclpy.node.Node`` (``context``, ``parameter_overrides``).
        :raises ConfigError: If the parameters break a validation rule.
        """
        super().__init__(NODE_NAME, **kwargs)
        self._specs = simulator_specs()
        ros_params.declare_specs(self, self._specs)
        sim, lipm = _split(ros_params.read_values(self, self._specs))
        self.add_on_set_parameters_callback(self.on_set_parameters)
        #: The plant and its policy (:class:`walking_mpc.lipm_loop.LipmLoop`); a test reads
        #: its counters (``replayed_plans``, ``resets``, ...) and ``params`` / ``lipm``.
        self.loop = LipmLoop(sim, lipm, self._log)
        self.plant = self.loop.plant
        self.inputs = InputGate(sim.frame_id, None, self.get_logger(),
                                ('com_trajectory', 'push', 'footsteps/actual'), ordered=False)
        self._ticks = 0
        self.outputs = {
            'com_state': self.create_publisher(Odometry, 'com_state', 10),
            'zmp_measured': self.create_publisher(PointStamped, 'zmp_measured', 10),
            '/diagnostics': self.create_publisher(DiagnosticArray, '/diagnostics', 10),
        }
        if sim.clock:
            self.outputs['/clock'] = self.create_publisher(ClockMsg, '/clock', 10)
        self.create_subscription(MultiDOFJointTrajectory, 'com_trajectory',
                                 self.on_com_trajectory, 30)   # every plan, in order (3 s)
        self.create_subscription(MultiDOFJointTrajectory, 'footsteps/actual',
                                 self.on_footsteps, 10)    # the feet of the safe stop
        self.create_subscription(WrenchStamped, 'push', self.on_push, 10)
        self.create_subscription(Empty, 'reset', self.on_reset, 1)
        self._odom, self._zmp = Odometry(), PointStamped()
        self._diagnostics = DiagnosticsBuffer(f'{self.get_name()}: plant')
        if sim.clock:        # the time source: a wall timer, one step of simulated time each
            self._clock_msg = ClockMsg()
            self._publish_clock()
            self.tick_timer = self.create_timer(
                sim.period / sim.substeps / sim.real_time_factor, self.on_clock_tick,
                clock=Clock(clock_type=ClockType.STEADY_TIME))
        else:
            self.tick_timer = self.create_timer(sim.period / sim.substeps, self.on_tick)

    def _log(self, level: Level, text: str, throttled: bool) -> None:
        # one call site per severity and throttle: rclpy's logger keys its filters by caller
        logger = self.get_logger()
        if level == Level.ERROR:
            logger.error(text)
        elif level == Level.OK:
            logger.info(text)
        elif throttled:
            logger.warning(text, throttle_duration_sec=WARN_PERIOD)
        else:
            logger.warning(text)

    # ------------------------------------------------------------------ read-only views
    @property
    def state(self) -> np.ndarray:
        """Copy of the current (3, 2) CoM state."""
        return self.plant.state.copy()

    @property
    def time(self) -> float:
        """Simulated time [s] of the last tick (``clock``), else of the last integration."""
        if self.loop.params.clock:
            return self.loop.t_ns * 1e-9
        return (self.plant.t_ns or 0) * 1e-9

    def _now(self) -> int:
        """ROS time [ns]: the simulator's own with ``clock``, else the node clock's."""
        return self.loop.t_ns if self.loop.params.clock else self.get_clock().now().nanoseconds

    @property
    def dropped(self) -> dict[str, int]:
        """Dropped messages per input topic."""
        return self.inputs.dropped

    @property
    def fallen(self) -> bool:
        """Tell whether the robot is down (integration stopped until a reset)."""
        return self.plant.fallen

    @property
    def fallen_at(self) -> int | None:
        """ROS time [ns] of the fall, None while standing."""
        return self.plant.fallen_ns

    @property
    def fall_reason(self) -> str:
        """Why the plant stopped ('' while standing)."""
        return self.plant.fall_reason

    def on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        try:
            sim, lipm = _split(ros_params.proposed_values(self, self._specs, parameters))
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.loop.params, self.loop.lipm = sim, lipm
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------------ inputs
    def on_com_trajectory(self, msg: MultiDOFJointTrajectory) -> None:
        stamp = self.inputs.accept('com_trajectory', msg.header, self._now(), aged=False)
        if stamp is None:
            return
        try:
            plan = com_msgs.jerk_plan_from_msg(msg)
        except StateError as exc:
            self.inputs.drop('com_trajectory', str(exc))
            return
        self.loop.on_plan(stamp, plan)

    def on_footsteps(self, msg: MultiDOFJointTrajectory) -> None:
        stamp = self.inputs.accept('footsteps/actual', msg.header, self._now(), aged=False)
        if stamp is None:
            return
        try:
            steps = [((stamp + duration_to_ns(pt.time_from_start)) * 1e-9,
                      pt.transforms[0].translation.x, pt.transforms[0].translation.y,
                      quaternion_to_yaw(pt.transforms[0].rotation)) for pt in msg.points]
        except (StateError, IndexError) as exc:
            self.inputs.drop('footsteps/actual', str(exc) or 'no transform')
            return
        if not steps or not np.all(np.isfinite(np.array(steps, dtype=float))):
            self.inputs.drop('footsteps/actual', 'empty or not finite')
            return
        self.loop.on_footsteps(stamp, steps)

    def on_push(self, msg: WrenchStamped) -> None:
        sim = self.loop.params
        now = self._now()
        start = self.inputs.accept('push', msg.header, now, aged=False,
                                   future_tolerance=sim.push_future_tolerance)
        if start is None:
            return
        try:
            acc = com_msgs.push_from_msg(msg, self.loop.lipm.mass, sim.push_max_force)
        except StateError as exc:
            self.inputs.drop('push', str(exc))
            return
        refused = self.loop.on_push(start, now, acc)
        if refused:
            self.inputs.drop('push', refused)

    def on_reset(self, msg: Empty) -> None:
        """Restart standing at rest at ``initial_com``: no plan, no push, not fallen."""
        self.loop.reset()

    # ------------------------------------------------------------------ tick
    def on_clock_tick(self) -> None:
        """``clock``: advance the simulated time by one step (lockstep: once the plan is in)."""
        if self.loop.clock_step(time.monotonic()):
            self._publish()
            self._publish_clock()

    def _publish_clock(self) -> None:
        clock = self._clock_msg.clock
        clock.sec, clock.nanosec = divmod(self.loop.t_ns, 10 ** 9)
        self.outputs['/clock'].publish(self._clock_msg)

    def on_tick(self) -> None:
        now = self.get_clock().now().nanoseconds
        if now == 0:
            return  # simulated time not received yet
        if self.loop.tick(now, time.monotonic(), self.get_parameter('use_sim_time').value):
            self._publish()

    def _publish(self) -> None:
        t, frame, c = self.plant.t_ns, self.loop.params.frame_id, self.plant.state
        out = self.outputs
        out['com_state'].publish(com_msgs.fill_com_odometry(self._odom, t, frame, c,
                                                            self.loop.lipm.com_height))
        out['zmp_measured'].publish(com_msgs.fill_point(self._zmp, t, frame, self.loop.zmp()))
        self._ticks += 1
        if self.fallen or self._ticks % self.loop.params.substeps == 0:    # once per period
            level, message, values = self.loop.status()
            out['/diagnostics'].publish(self._diagnostics.fill(
                t, bytes([level]), message, {**values, **self.inputs.values()}))


def main(args: list[str] | None = None) -> None:
    """
    Run the ``lipm_simulator`` node until shutdown.

    :param args: ROS command-line arguments (default ``sys.argv``).
    """
    spin_node(LipmSimulator, args)


if __name__ == '__main__':
    main()
