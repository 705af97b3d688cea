# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
ROS 2 node ``lipm_simulator``: closes the walking loop on the LIPM, without a robot.

Plant: :class:`walking_mpc.lipm_plant.LipmPlant` (the maths, no ROS); per axis the state
(c, c', c'') of eq. (1), integrated exactly with the piecewise-constant jerk of the latest
plan. The node gates the inputs (:class:`~walking_mpc.nodes.input_gate.InputGate`), reads them
(:mod:`walking_mpc.nodes.msgs.com`), calls the plant once per callback and publishes.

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

from collections import deque
import dataclasses
from dataclasses import dataclass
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
from walking_mpc.lipm import zmp_from_state
from walking_mpc.nodes import ros_params, spin_node
from walking_mpc.nodes.input_gate import InputGate, WARN_PERIOD
from walking_mpc.nodes.msgs import com as com_msgs
from walking_mpc.nodes.msgs.diagnostics import DiagnosticsBuffer, ERROR, OK, WARN
from walking_mpc.nodes.msgs.footsteps import quaternion_to_yaw
from walking_mpc.nodes.msgs.time import duration_to_ns, seconds_to_ns
from walking_mpc.params import ParamGroup, param, WalkingConfig
from walking_mpc.lipm_plant import Disturbance, LipmPlant
from walking_mpc.safe_stop import stop_soles, support_polygon

NODE_NAME = 'lipm_simulator'
HISTORY_DURATION = 1.0  # [s] past tick states kept to apply a plan stamped before the last tick
STALL_WAIT = 0.3        # [s] of wall time a stalled simulator waits for the plans sent meanwhile


@dataclass(frozen=True)
class SimulatorParams(ParamGroup):
    """Parameters of the LIPM simulator node itself (the plant uses the ``lipm`` group)."""

    period: float = param(0.1, 'Publication period of com_state (default: the MPC period T)',
                          's', 0.001, 10.0, read_only=True, positive=True)
    substeps: int = param(1, 'Ticks per period: integrate and publish every period / substeps',
                          '', 1, 1000, read_only=True)
    initial_com: tuple = param((0.0, 0.0), 'Initial CoM position (x, y), world frame; at rest',
                               'm', -1000.0, 1000.0, read_only=True)
    push_duration: float = param(0.1, 'Duration a push force acts on the CoM', 's', 0.0, 10.0,
                                 positive=True)
    push_max_force: float = param(
        100.0, 'Plausibility bound on the push force norm |F| (x, y, z); a stronger push is '
        'refused (100 N is 1.9 g on the 5.3 kg NAO)', 'N', 0.0, 1e6, positive=True)
    push_future_tolerance: float = param(
        2.0, 'A push stamped further ahead than this is refused (the generator plans 1.5 s)',
        's', 0.0, 60.0)
    push_max_pending: int = param(
        100, 'Most pushes kept at once (pending or acting); more are refused until some end',
        '', 1, 100000)
    frame_id: str = param('world', 'World frame of com_trajectory, push and the outputs',
                          read_only=True)
    replay_late_plans: bool = param(True, 'A plan that arrives after its stamp applies from its '
                                    'stamp (integration redone); false: from its arrival, as '
                                    'on a robot')
    fall_distance: float = param(0.15, 'Fall criterion: the capture point c + c\'/omega this far '
                                 'from the ZMP (normal walking: < 0.05 m)', 'm', 0.01, 10.0,
                                 positive=True)
    clock: bool = param(False, 'Be the time source: publish /clock (simulated time from '
                        'start_time, advanced by period / substeps per tick of a wall timer); '
                        'the other nodes run with use_sim_time', '', read_only=True)
    real_time_factor: float = param(1.0, 'clock: simulated seconds per wall second (at most)',
                                    '', 0.01, 100.0, read_only=True, positive=True)
    start_time: float = param(100.0, 'clock: simulated time of the first /clock', 's', 0.0, 1e6,
                              read_only=True)
    lockstep: bool = param(False, 'clock: advance from t only once a com_trajectory stamped '
                           'later than t - plan_period has arrived (free until the first plan)',
                           '', read_only=True)
    plan_period: float = param(0.1, 'lockstep: period of the com_trajectory '
                               '(mpc.sampling_period)', 's', 0.001, 10.0, read_only=True,
                               positive=True)
    lockstep_timeout: float = param(2.0, 'lockstep: wall time waited for a plan before '
                                    'advancing anyway', 's', 0.01, 1000.0, read_only=True,
                                    positive=True)
    plan_timeout: float = param(1.0, 'A com_trajectory older than this is out of date: safe stop '
                                '(the swing ends on its target, the ZMP holds the capture point '
                                'inside the feet of footsteps/actual, the robot stands) until a '
                                'fresh plan; 0 = never', 's', 0.0, 60.0, read_only=True)
    resume_tolerance: float = param(0.02, 'Safe stop: a plan ends it only if its capture point '
                                    'at the current time is this close to the plant\'s (a '
                                    'generator that has not seen the stop plans for another '
                                    'state)', 'm',
                                    0.001, 10.0, read_only=True, positive=True)
    stall_warning: float = param(0.25, 'A gap between two ticks longer than this is reported as '
                                 'a stall (WARN)', 's', 0.001, 60.0, positive=True)
    stop_zmp_bounds: tuple = param((0.04, 0.015, 0.02, 0.015), 'Safe stop: ZMP rectangle of a '
                                   'foot (front, left, back, right) around its sole point',
                                   'm', 0.0, 0.5)
    double_support_duration: float = param(0.2, 'Safe stop: double support after a touch-down '
                                           '(no swing to end before it is over)', 's', 0.0,
                                           10.0)

    def _validate_cross(self) -> None:
        if len(self.initial_com) != 2:
            raise ConfigError('initial_com', self.initial_com, 'needs exactly (x, y)')
        if not self.frame_id:
            raise ConfigError('frame_id', self.frame_id, 'must not be empty')
        if len(self.stop_zmp_bounds) != 4:
            raise ConfigError('stop_zmp_bounds', self.stop_zmp_bounds,
                              'needs (front, left, back, right)')
        if self.lockstep and not self.clock:
            raise ConfigError('lockstep', self.lockstep, 'needs clock: true (the simulator '
                              'must own the time to wait for the plans)')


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
        values = ros_params.read_values(self, self._specs)
        self._sim = SimulatorParams.from_dict(
            {k: v for k, v in values.items() if '.' not in k})
        self._lipm = WalkingConfig.from_flat(
            {k: v for k, v in values.items() if k.startswith('lipm.')}).lipm
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self.plant = LipmPlant(self._sim.initial_com, HISTORY_DURATION, self._sim.plan_timeout,
                               self._lipm.com_height, self._lipm.gravity,
                               self._sim.resume_tolerance)
        self.inputs = InputGate(self._sim.frame_id, None, self.get_logger(),
                                ('com_trajectory', 'push', 'footsteps/actual'), ordered=False)
        self._steps: list = []          # footsteps/actual: [(touch-down [s], x, y, yaw)]
        self._steps_history: deque = deque(maxlen=50)   # (stamp [ns], steps), 5 s of them
        self.plant.support = self._stop_support     # the feet at the stop's start
        self.stalls = 0                 # gaps between ticks longer than stall_warning
        self.last_stall = 0.0           # [s] the longest gap of the last stall
        self.time_jumps = 0
        self._last_tick_ns: int | None = None
        self._notice = ''               # a WARN to say once on /diagnostics
        self._deferred: tuple | None = None    # (plant time [ns], wall time) of a stall
        self.replayed_plans = 0     # plans that arrived after their stamp had been integrated
        self.ignored_while_fallen = 0   # plans and pushes received while fallen (not applied)
        self.pushes_applied = 0
        self.late_pushes = 0            # pushes that arrived after their stamp (start shifted)
        self.last_push_delay = 0.0      # [s] how much later than its stamp the last one began
        self.resets = 0
        self._ticks = 0
        sim = self._sim
        self._dt_ns = seconds_to_ns(sim.period / sim.substeps)
        self._t_ns = seconds_to_ns(sim.start_time)    # clock: the simulated time
        self._plan_ns: int | None = None              # stamp of the latest plan
        self._wait_since: float | None = None         # lockstep: wall time the wait began
        self.lockstep_timeouts = 0

        self.outputs = {
            'com_state': self.create_publisher(Odometry, 'com_state', 10),
            'zmp_measured': self.create_publisher(PointStamped, 'zmp_measured', 10),
            '/diagnostics': self.create_publisher(DiagnosticArray, '/diagnostics', 10),
        }
        if sim.clock:
            self.outputs['/clock'] = self.create_publisher(ClockMsg, '/clock', 10)
        self.create_subscription(MultiDOFJointTrajectory, 'com_trajectory',
                                 self._on_com_trajectory, 30)   # every plan, in order (3 s)
        self.create_subscription(MultiDOFJointTrajectory, 'footsteps/actual',
                                 self._on_footsteps, 10)    # the feet of the safe stop
        self.create_subscription(WrenchStamped, 'push', self._on_push, 10)
        self.create_subscription(Empty, 'reset', self._on_reset, 1)
        self._odom, self._zmp = Odometry(), PointStamped()
        self._diagnostics = DiagnosticsBuffer(f'{self.get_name()}: plant')
        if sim.clock:        # the time source: a wall timer, one step of simulated time each
            self._clock_msg = ClockMsg()
            self._publish_clock()
            self._timer = self.create_timer(sim.period / sim.substeps / sim.real_time_factor,
                                            self._on_clock_tick,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))
        else:
            self._timer = self.create_timer(sim.period / sim.substeps, self._on_tick)

    # ------------------------------------------------------------------ read-only views
    @property
    def state(self) -> np.ndarray:
        """Copy of the current (3, 2) CoM state."""
        return self.plant.state.copy()

    @property
    def time(self) -> float:
        """Simulated time [s] of the last tick (``clock``), else of the last integration."""
        if self._sim.clock:
            return self._t_ns * 1e-9
        return (self.plant.t_ns or 0) * 1e-9

    def _now(self) -> int:
        """ROS time [ns]: the simulator's own with ``clock``, else the node clock's."""
        return self._t_ns if self._sim.clock else self.get_clock().now().nanoseconds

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

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        try:
            values = ros_params.proposed_values(self, self._specs, parameters)
            sim = SimulatorParams.from_dict({k: v for k, v in values.items()
                                             if '.' not in k})
            lipm = WalkingConfig.from_flat(
                {k: v for k, v in values.items() if k.startswith('lipm.')}).lipm
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self._sim, self._lipm = sim, lipm
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------------ inputs
    def _on_com_trajectory(self, msg: MultiDOFJointTrajectory) -> None:
        now = self._now()
        stamp = self.inputs.accept('com_trajectory', msg.header, now, aged=False)
        if stamp is None:
            return
        try:
            plan = com_msgs.jerk_plan_from_msg(msg)
        except StateError as exc:
            self.inputs.drop('com_trajectory', str(exc))
            return
        self._plan_ns = stamp if self._plan_ns is None else max(self._plan_ns, stamp)
        if self.plant.fallen:       # a fall stops the plant: nothing replays past it
            self.ignored_while_fallen += 1
            return
        if self.plant.set_plan(plan, self._sim.replay_late_plans):
            self.replayed_plans += 1

    def _on_footsteps(self, msg: MultiDOFJointTrajectory) -> None:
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
        self._steps = steps
        self._steps_history.append((stamp, steps))

    def _stop_support(self, t_ns: int):
        """
        Support polygon of the safe stop at ``t_ns`` (None without footsteps).

        The feet are those of the newest ``footsteps/actual`` stamped at or before ``t_ns``:
        a newer one (sent while this simulator stalled) starts with the feet of a later time.
        None stamped before (time jumped back): the newest, its feet on the ground.
        """
        steps = next((st for stamp, st in reversed(self._steps_history) if stamp <= t_ns),
                     self._steps_history[-1][1] if self._steps_history else [])   # time back
        soles = stop_soles(steps, t_ns * 1e-9, self._sim.double_support_duration)
        return None if soles is None else support_polygon(soles, self._sim.stop_zmp_bounds)

    def _on_push(self, msg: WrenchStamped) -> None:
        sim = self._sim
        now = self._now()
        start = self.inputs.accept('push', msg.header, now, aged=False,
                                   future_tolerance=sim.push_future_tolerance)
        if start is None:
            return
        try:
            acc = com_msgs.push_from_msg(msg, self._lipm.mass, sim.push_max_force)
        except StateError as exc:
            self.inputs.drop('push', str(exc))
            return
        floor = self.plant.t_ns if self.plant.t_ns is not None else now
        self.plant.expire_pushes(max(floor, now))
        if len(self.plant.pushes) >= sim.push_max_pending:
            self.inputs.drop('push', f'{len(self.plant.pushes)} pushes pending or acting '
                             'already (push_max_pending)')
            return
        stamped = start > 0
        delay = max(floor - start, 0) if stamped else 0
        start = max(start, floor)       # a zero or past stamp: from now
        if not self.plant.add_push(Disturbance(start, start + seconds_to_ns(sim.push_duration),
                                               acc)):
            self.ignored_while_fallen += 1      # fallen: the plant takes no push
            return
        self.pushes_applied += 1
        self.last_push_delay = delay * 1e-9
        if delay > 0:   # arrived after its stamp: acts from the last tick on, shifted
            self.late_pushes += 1
            self.get_logger().warning(f'push stamped {start * 1e-9 - self.last_push_delay:.3f} '
                                      f's arrived {self.last_push_delay:.3f} s late: it acts '
                                      'from the last tick on', throttle_duration_sec=WARN_PERIOD)

    def _on_reset(self, msg: Empty) -> None:
        """Restart standing at rest at ``initial_com``: no plan, no push, not fallen."""
        self.plant.reset(self._sim.initial_com)
        self.resets += 1
        self.get_logger().info(f'reset: standing at {list(self._sim.initial_com)}')

    # ------------------------------------------------------------------ tick
    def _waiting(self) -> bool:
        """Lockstep: the plan for the current time has not arrived (free before the first)."""
        if self._plan_ns is None:
            return False
        return self._plan_ns + seconds_to_ns(self._sim.plan_period) <= self._t_ns

    def _on_clock_tick(self) -> None:
        """``clock``: advance the simulated time by one step (lockstep: once the plan is in)."""
        if self._sim.lockstep and self._waiting():
            now = time.monotonic()
            if self._wait_since is None:
                self._wait_since = now
            if now - self._wait_since < self._sim.lockstep_timeout:
                return
            self.lockstep_timeouts += 1
            self.get_logger().warning(f'lockstep: no plan for {self._sim.lockstep_timeout} s '
                                      'of wall time, advancing anyway',
                                      throttle_duration_sec=WARN_PERIOD)
        self._wait_since = None
        self._t_ns += self._dt_ns
        self._advance(self._t_ns)
        self._publish_clock()

    def _publish_clock(self) -> None:
        self._clock_msg.clock.sec, self._clock_msg.clock.nanosec = divmod(self._t_ns, 10 ** 9)
        self.outputs['/clock'].publish(self._clock_msg)

    def _on_tick(self) -> None:
        now = self.get_clock().now().nanoseconds
        if now == 0:
            return  # simulated time not received yet
        gap = 0.0 if self._last_tick_ns is None else (now - self._last_tick_ns) * 1e-9
        self._last_tick_ns = now
        if self._deferred is not None:
            # after a stall of this process the plans sent meanwhile are taken first (DDS
            # delivers the missed ones within a few heartbeats): up to STALL_WAIT of wall time
            stall_ns, since = self._deferred
            if (self._plan_ns is None or self._plan_ns <= stall_ns) and (
                    time.monotonic() - since < STALL_WAIT):
                return
        elif gap > self._sim.stall_warning:
            self.stalls += 1
            self.last_stall = gap
            if self.get_parameter('use_sim_time').value:
                self.time_jumps += 1
                self._say(f'time jumped forward {gap:.3f} s (> stall_warning '
                          f'{self._sim.stall_warning} s)')
            else:
                self._deferred = (self.plant.t_ns or now, time.monotonic())
                self._say(f'stalled {gap:.3f} s (time between two ticks > stall_warning '
                          f'{self._sim.stall_warning} s)')
                return
        self._deferred = None
        self._advance(now)

    def _say(self, notice: str) -> None:
        """Log a WARN and say it on the next /diagnostics."""
        self._notice = notice
        self.get_logger().warning(notice)

    def _advance(self, now: int) -> None:
        """Integrate up to ``now`` [ns] (nothing after a fall), check for a fall, publish."""
        if self.fallen:                 # stopped: only the time moves, the state stays
            self.plant.advance_to(now)
            self._publish()
            return
        stopping = self.plant.stopping
        if not self.plant.advance_to(now):
            self.time_jumps += 1
            self._say('time jumped back: restarting the integration' + (
                ', safe stop at the current state' if self.plant.stopping else ''))
        elif self.plant.stopping and not stopping:
            self._say(self.plant.stop_reason)
        lp = self._lipm
        if self.plant.check_fall(self._sim.fall_distance, lp.com_height, lp.gravity):
            self.get_logger().error(self.fall_reason)
        self._publish()

    def _publish(self) -> None:
        t, frame, c = self.plant.t_ns, self._sim.frame_id, self.plant.state
        lp = self._lipm
        out = self.outputs
        out['com_state'].publish(com_msgs.fill_com_odometry(self._odom, t, frame, c,
                                                            lp.com_height))
        z = zmp_from_state(c, lp.com_height, lp.gravity)
        out['zmp_measured'].publish(com_msgs.fill_point(self._zmp, t, frame, z))
        self._ticks += 1
        if self.fallen or self._ticks % self._sim.substeps == 0:    # once per period
            if self.fallen:
                level, message = ERROR, self.fall_reason
            elif self._notice:
                level, message = WARN, self._notice
            elif self.plant.stopping:
                level, message = WARN, 'plan stale: safe stop'
            else:
                level, message = OK, 'standing or walking'
            self._notice = ''
            plan_age = (-1.0 if self.plant.plan_ns is None or t is None
                        else (t - self.plant.plan_ns) * 1e-9)
            values = {'fallen': self.fallen, 'resets': self.resets,
                      'safe_stop': self.plant.stopping, 'safe_stops': self.plant.stops,
                      'plan.age': f'{plan_age:.3f}', 'stale_plans': self.plant.stale_plans,
                      'refused_plans': self.plant.refused_plans,
                      'stalls': self.stalls, 'stall.last': f'{self.last_stall:.3f}',
                      'time_jumps': self.time_jumps,
                      'lockstep_timeouts': self.lockstep_timeouts,
                      'pushes': self.pushes_applied, 'late_pushes': self.late_pushes,
                      'push.last_delay': f'{self.last_push_delay:.6f}',
                      'replayed_plans': self.replayed_plans,
                      'ignored_while_fallen': self.ignored_while_fallen,
                      **self.inputs.values()}
            out['/diagnostics'].publish(self._diagnostics.fill(t, level, message, values))


def main(args: list[str] | None = None) -> None:
    """
    Run the ``lipm_simulator`` node until shutdown.

    :param args: ROS command-line arguments (default ``sys.argv``).
    """
    spin_node(LipmSimulator, args)


if __name__ == '__main__':
    main()
