"""
ROS 2 node ``lipm_simulator``: closes the walking loop on the LIPM, without a robot.

Plant: per axis the state (c, c', c'') of eq. (1), integrated exactly by
:func:`walking_mpc.lipm.integrate` with the piecewise-constant jerk of the latest plan.

Input ``com_trajectory`` (trajectory_msgs/MultiDOFJointTrajectory, joint ``com``, frame
``frame_id``): point j at ``header.stamp + time_from_start_j`` holds the planned CoM position,
velocity and acceleration a_j; on [t_j, t_{j+1}) the jerk is (a_{j+1} - a_j) / (t_{j+1} - t_j).
A new plan applies from its ``header.stamp`` on: before that stamp the previous plan's jerk
still acts (:func:`splice_plans`), so a plan stamped between two ticks does not zero the jerk
of the stretch from the last tick to the stamp. Outside the (spliced) plan the jerk is zero.
A plan that arrives after the simulator has already integrated past its stamp (the
generator's computation and the delivery take a few milliseconds, more than a 10 ms tick at
times) still applies from its stamp: the integration is redone from the last tick at or
before the stamp (the states of the last ``HISTORY_DURATION`` are kept). This is what the
generator assumes when it advances an estimate with the jerk it commanded; the com_state
already published for the ticks in between are those of the old plan, the next ones are
exact.

Input ``push`` (geometry_msgs/WrenchStamped, frame ``frame_id``): the force F (x, y) acts on the
CoM from ``header.stamp`` (or the reception time if the stamp is zero or already past) for
``push_duration`` seconds. F / m is integrated into velocity and position only, so the
commanded acceleration and the ZMP are unchanged (an unmodelled disturbance). Refused with a
reason (counted in ``dropped['push']``): a wrong frame, a non-normalised stamp, a non-finite
force or torque, |F| above ``push_max_force``, a stamp more than ``push_future_tolerance``
ahead of the clock, and any push beyond ``push_max_pending`` kept at once; a push is
forgotten ``HISTORY_DURATION`` after it ended.

Outputs, every ``period / substeps`` seconds of ROS time (``use_sim_time`` works):
``com_state`` (nav_msgs/Odometry, pose.position = (c_x, c_y, c_z), twist.linear = CoM velocity,
child frame ``com`` axis-aligned with the world) and ``zmp_measured``
(geometry_msgs/PointStamped, z = c - c_z / g c'' on the ground). Each tick integrates from the
previous tick to now, splitting the interval at plan knots and push edges so the integration
stays exact. Bad messages (non-finite values, wrong frame, malformed plans) are dropped with a
throttled warning.

Falls: when the capture point xi = c + c'/omega is more than ``fall_distance`` from the ZMP
z = c - c_z / g c'' (the LIPM diverges from there: xi' = omega (xi - z), and no ZMP inside the
feet brings it back), the robot has fallen: the integration stops, the fall is logged once,
``/diagnostics`` says ERROR, and the node keeps publishing the state it fell in. A message on
``reset`` (std_msgs/Empty) restarts it standing at rest at ``initial_com``.
"""
from __future__ import annotations

from collections import deque
import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.time import Time
from std_msgs.msg import Empty
from trajectory_msgs.msg import MultiDOFJointTrajectory

from walking_mpc.exceptions import ConfigError
from walking_mpc.lipm import integrate, zmp_from_state
from walking_mpc.nodes import ros_params, spin_node
from walking_mpc.nodes.conversions import checked_stamp_ns
from walking_mpc.params import _Validated, param, WalkingConfig

NODE_NAME = 'lipm_simulator'
WARN_PERIOD = 1.0  # [s] throttle of the dropped-message warnings
HISTORY_DURATION = 1.0  # [s] past tick states kept to apply a plan stamped before the last tick


@dataclass(frozen=True)
class SimulatorParams(_Validated):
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

    def _validate_cross(self) -> None:
        if len(self.initial_com) != 2:
            raise ConfigError('initial_com', self.initial_com, 'needs exactly (x, y)')
        if not self.frame_id:
            raise ConfigError('frame_id', self.frame_id, 'must not be empty')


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


@dataclass
class JerkPlan:
    """
    Piecewise-constant jerk of a CoM plan.

    ``times_ns`` (K,) are absolute knot times [ns]; ``jerks`` (K - 1, 2) the jerk [m/s^3] on
    [t_j, t_{j+1}).
    """

    times_ns: np.ndarray
    jerks: np.ndarray
    stamp_ns: int | None = None  # [ns] header.stamp: the plan applies from here on

    def jerk_at(self, t_ns: float) -> np.ndarray:
        """
        Jerk of the segment covering ``t_ns``; zero outside the plan.

        :param t_ns: Absolute time [ns].
        :return: Jerk (2,).
        """
        if t_ns < self.times_ns[0] or t_ns >= self.times_ns[-1]:
            return np.zeros(2)
        j = int(np.searchsorted(self.times_ns, t_ns, side='right')) - 1
        return self.jerks[j]


def plan_from_msg(msg: MultiDOFJointTrajectory, frame_id: str) -> JerkPlan:
    """
    Check a ``com_trajectory`` message and extract its jerk profile.

    :param msg: The trajectory.
    :param frame_id: The expected ``header.frame_id``.
    :return: The plan.
    :raises ValueError: If the frame, joint names, sizes, times or values are wrong.
    """
    if msg.header.frame_id != frame_id:
        raise ValueError(f'frame {msg.header.frame_id!r} is not {frame_id!r}')
    if list(msg.joint_names) != ['com']:
        raise ValueError(f'joint_names {list(msg.joint_names)} is not [\'com\']')
    if len(msg.points) < 2:
        raise ValueError('needs at least 2 points')
    stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
    times, accs = [], []
    for k, point in enumerate(msg.points):
        if not point.transforms or not point.accelerations:
            raise ValueError(f'point {k} lacks a transform or an acceleration')
        tr = point.transforms[0].translation
        values = [tr.x, tr.y, tr.z]
        if point.velocities:
            lin = point.velocities[0].linear
            values += [lin.x, lin.y, lin.z]
        acc = point.accelerations[0].linear
        values += [acc.x, acc.y, acc.z]
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f'point {k} has non-finite values')
        times.append(stamp + point.time_from_start.sec * 1_000_000_000
                     + point.time_from_start.nanosec)
        accs.append((acc.x, acc.y))
    times_ns = np.array(times, dtype=np.int64)
    dt = np.diff(times_ns)
    if np.any(dt <= 0):
        raise ValueError('time_from_start must be strictly increasing')
    accs_arr = np.array(accs, dtype=float)
    jerks = np.diff(accs_arr, axis=0) / (dt[:, None] * 1e-9)
    return JerkPlan(times_ns, jerks, stamp)


def splice_plans(old: JerkPlan | None, new: JerkPlan, start_ns: int | None = None) -> JerkPlan:
    """
    Piecewise plan: ``old`` before the new plan's stamp s, ``new`` from s on.

    The jerk of the result is ``old.jerk_at(t)`` for t < s and ``new.jerk_at(t)`` for t >= s
    (each zero outside its own knots). Its knots are the old knots before s, s itself and the
    new knots after s, so every segment has one constant jerk and the integration split at
    the knots stays exact. Old knots before ``start_ns`` (already integrated) are dropped.

    :param old: The plan in force, or None (zero jerk before s).
    :param new: The plan just received; s = ``new.stamp_ns`` (default its first knot).
    :param start_ns: Time [ns] from which the result is needed (the last tick), or None.
    :return: The spliced plan, with ``stamp_ns`` = s.
    """
    s = int(new.times_ns[0] if new.stamp_ns is None else new.stamp_ns)
    if old is None:
        return new
    lo = s if start_ns is None else min(int(start_ns), s)
    before = [int(t) for t in old.times_ns if lo <= t < s]
    if start_ns is not None and start_ns < s and (not before or before[0] > start_ns):
        before.insert(0, int(start_ns))   # the old segment covering the last tick
    after = [int(t) for t in new.times_ns if t > s]
    knots = before + [s] + after
    if len(knots) < 2:
        return new
    times_ns = np.array(knots, dtype=np.int64)
    mids = 0.5 * (times_ns[:-1] + times_ns[1:])
    jerks = np.array([old.jerk_at(m) if m < s else new.jerk_at(m) for m in mids])
    return JerkPlan(times_ns, jerks.reshape(-1, 2), s)


def push_from_msg(msg: WrenchStamped, frame_id: str, mass: float,
                  max_force: float = math.inf) -> np.ndarray:
    """
    Check a ``push`` message and convert its force to an acceleration F / m.

    :param msg: The wrench; only force x, y act on the LIPM (force z and the torque are
        checked, then ignored).
    :param frame_id: The expected ``header.frame_id``.
    :param mass: Robot mass m [kg].
    :param max_force: Plausibility bound on |F| (x, y, z) [N].
    :return: Acceleration (2,) [m/s^2].
    :raises ValueError: If the frame is wrong, the stamp is not normalised, the force or the
        torque is not finite, or |F| exceeds ``max_force``.
    """
    if msg.header.frame_id != frame_id:
        raise ValueError(f'frame {msg.header.frame_id!r} is not {frame_id!r}')
    checked_stamp_ns(msg.header.stamp)          # StateError is a ValueError
    f, m = msg.wrench.force, msg.wrench.torque
    if not all(math.isfinite(v) for v in (f.x, f.y, f.z)):
        raise ValueError('force is not finite')
    if not all(math.isfinite(v) for v in (m.x, m.y, m.z)):
        raise ValueError('torque is not finite')
    norm = math.sqrt(f.x * f.x + f.y * f.y + f.z * f.z)
    if norm > max_force:
        raise ValueError(f'|force| {norm:.6g} N exceeds push_max_force {max_force:g} N')
    return np.array([f.x, f.y]) / mass


def advance(state: np.ndarray, t0_ns: int, t1_ns: int, plan: JerkPlan | None,
            pushes: list[tuple[int, int, np.ndarray]]) -> np.ndarray:
    """
    Integrate the LIPM exactly from ``t0_ns`` to ``t1_ns``.

    The interval is split at plan knots and push edges, so jerk and push are constant on each
    piece and :func:`walking_mpc.lipm.integrate` is exact.

    :param state: (3, 2) state at ``t0_ns``: rows position, velocity, acceleration.
    :param t0_ns: Start time [ns].
    :param t1_ns: End time [ns], >= ``t0_ns``.
    :param plan: Jerk plan, or None (zero jerk).
    :param pushes: ``[(start_ns, end_ns, acceleration (2,))]``.
    :return: (3, 2) state at ``t1_ns``.
    """
    cuts = {t0_ns, t1_ns}
    if plan is not None:
        cuts.update(int(t) for t in plan.times_ns if t0_ns < t < t1_ns)
    for start, end, _ in pushes:
        cuts.update(t for t in (start, end) if t0_ns < t < t1_ns)
    edges = sorted(cuts)
    for a, b in zip(edges[:-1], edges[1:]):
        mid = 0.5 * (a + b)
        jerk = plan.jerk_at(mid) if plan is not None else np.zeros(2)
        extra = np.zeros(2)
        for start, end, acc in pushes:
            if start <= mid < end:
                extra += acc
        state = integrate(state, jerk, (b - a) * 1e-9, extra)
    return state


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

        self._state = np.zeros((3, 2))
        self._state[0] = self._sim.initial_com
        self._t_ns: int | None = None
        self._plan: JerkPlan | None = None
        self._pushes: list[tuple[int, int, np.ndarray]] = []
        self._history: deque[tuple[int, np.ndarray]] = deque()  # (t [ns], (3, 2) state)
        self.dropped = {'com_trajectory': 0, 'push': 0}
        self.replayed_plans = 0     # plans that arrived after their stamp had been integrated
        self.fallen_at: int | None = None   # ROS time [ns] of the fall, None while standing
        self.fall_reason = ''
        self.resets = 0
        self._ticks = 0

        self._odom_pub = self.create_publisher(Odometry, 'com_state', 10)
        self._zmp_pub = self.create_publisher(PointStamped, 'zmp_measured', 10)
        self.create_subscription(MultiDOFJointTrajectory, 'com_trajectory',
                                 self._on_com_trajectory, 10)   # every plan, in order
        self.create_subscription(WrenchStamped, 'push', self._on_push, 10)
        self.create_subscription(Empty, 'reset', self._on_reset, 1)
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._odom = Odometry()
        self._odom.header.frame_id = self._sim.frame_id
        self._odom.child_frame_id = 'com'
        self._odom.pose.pose.orientation.w = 1.0
        self._zmp = PointStamped()
        self._zmp.header.frame_id = self._sim.frame_id
        self._timer = self.create_timer(self._sim.period / self._sim.substeps, self._on_tick)

    @property
    def state(self) -> np.ndarray:
        """Copy of the current (3, 2) CoM state."""
        return self._state.copy()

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

    def _drop(self, topic: str, reason: str) -> None:
        self.dropped[topic] += 1
        self.get_logger().warning(f'dropped {topic} message: {reason}',
                                  throttle_duration_sec=WARN_PERIOD)

    def _on_com_trajectory(self, msg: MultiDOFJointTrajectory) -> None:
        try:
            plan = plan_from_msg(msg, self._sim.frame_id)
        except ValueError as exc:
            self._drop('com_trajectory', str(exc))
            return
        stamp = plan.stamp_ns
        base = None
        if self._t_ns is not None and stamp is not None and stamp < self._t_ns and \
                self._sim.replay_late_plans:
            base = next((h for h in reversed(self._history) if h[0] <= stamp), None)
        if base is None:
            self._plan = splice_plans(self._plan, plan, self._t_ns)
            return
        # the plan applies from its stamp: integrate again from the last tick before it
        t_base, state = base
        self._plan = splice_plans(self._plan, plan, t_base)
        self._state = advance(state, t_base, self._t_ns, self._plan, self._pushes)
        while self._history and self._history[-1][0] > t_base:
            self._history.pop()
        self._history.append((self._t_ns, self._state.copy()))
        self.replayed_plans += 1

    def _on_push(self, msg: WrenchStamped) -> None:
        sim = self._sim
        try:
            acc = push_from_msg(msg, sim.frame_id, self._lipm.mass, sim.push_max_force)
        except ValueError as exc:
            self._drop('push', str(exc))
            return
        now = self.get_clock().now().nanoseconds
        start = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        ahead = (start - now) * 1e-9
        if ahead > sim.push_future_tolerance:
            self._drop('push', f'stamp {start * 1e-9:.3f} s is {ahead:.3f} s in the future '
                       f'(now {now * 1e-9:.3f} s, push_future_tolerance '
                       f'{sim.push_future_tolerance:g} s)')
            return
        floor = self._t_ns if self._t_ns is not None else now
        self._expire_pushes(max(floor, now))
        if len(self._pushes) >= sim.push_max_pending:
            self._drop('push', f'{len(self._pushes)} pushes pending or acting already '
                       f'(push_max_pending)')
            return
        start = max(start, floor)
        self._pushes.append((start, start + int(round(sim.push_duration * 1e9)), acc))

    def _expire_pushes(self, now: int) -> None:
        """Forget pushes that ended before the replay history (they can no longer act)."""
        oldest = now - int(HISTORY_DURATION * 1e9)
        self._pushes = [p for p in self._pushes if p[1] > oldest]

    @property
    def fallen(self) -> bool:
        """Tell whether the robot is down (integration stopped until a reset)."""
        return self.fallen_at is not None

    def _on_reset(self, msg: Empty) -> None:
        """Restart standing at rest at ``initial_com``: no plan, no push, not fallen."""
        self._state = np.zeros((3, 2))
        self._state[0] = self._sim.initial_com
        self._plan = None
        self._pushes.clear()
        self._history.clear()
        self._t_ns = None
        self.fallen_at, self.fall_reason = None, ''
        self.resets += 1
        self.get_logger().info(f'reset: standing at {list(self._sim.initial_com)}')

    def _check_fall(self, now: int) -> None:
        lp = self._lipm
        c = self._state
        xi = c[0] + c[1] / math.sqrt(lp.gravity / lp.com_height)
        distance = float(np.hypot(*(xi - zmp_from_state(c, lp.com_height, lp.gravity))))
        if distance > self._sim.fall_distance:
            self.fallen_at = now
            self.fall_reason = (f'fallen at t={now * 1e-9:.3f} s: capture point {distance:.3f} m '
                                f'from the ZMP > fall_distance {self._sim.fall_distance} m; '
                                'integration stopped (reset to restart)')
            self.get_logger().error(self.fall_reason)

    def _on_tick(self) -> None:
        now = self.get_clock().now().nanoseconds
        if now == 0:
            return  # simulated time not received yet
        if self.fallen:
            self._t_ns = max(self._t_ns, now)
            self._publish()
            return
        if self._t_ns is None or now < self._t_ns:
            if self._t_ns is not None:
                self.get_logger().warning('time jumped back: restarting the integration',
                                          throttle_duration_sec=WARN_PERIOD)
                self._pushes.clear()
            self._history.clear()
            self._t_ns = now
        else:
            self._state = advance(self._state, self._t_ns, now, self._plan, self._pushes)
            self._t_ns = now
            oldest = now - int(HISTORY_DURATION * 1e9)
            self._expire_pushes(now)
            while self._history and self._history[0][0] < oldest:
                self._history.popleft()
        self._history.append((now, self._state.copy()))
        self._check_fall(now)
        self._publish()

    def _publish(self) -> None:
        stamp = Time(nanoseconds=self._t_ns).to_msg()
        c = self._state
        odom = self._odom
        odom.header.stamp = stamp
        odom.pose.pose.position.x = float(c[0, 0])
        odom.pose.pose.position.y = float(c[0, 1])
        odom.pose.pose.position.z = self._lipm.com_height
        odom.twist.twist.linear.x = float(c[1, 0])
        odom.twist.twist.linear.y = float(c[1, 1])
        self._odom_pub.publish(odom)
        z = zmp_from_state(c, self._lipm.com_height, self._lipm.gravity)
        self._zmp.header.stamp = stamp
        self._zmp.point.x = float(z[0])
        self._zmp.point.y = float(z[1])
        self._zmp_pub.publish(self._zmp)
        self._ticks += 1
        if self.fallen or self._ticks % self._sim.substeps == 0:    # once per period
            self._diagnostics_pub.publish(self._diagnostics(stamp))

    def _diagnostics(self, stamp) -> DiagnosticArray:
        status = DiagnosticStatus(name=f'{self.get_name()}: plant', hardware_id='walking_mpc')
        if self.fallen:
            status.level, status.message = DiagnosticStatus.ERROR, self.fall_reason
        else:
            status.level, status.message = DiagnosticStatus.OK, 'standing or walking'
        values = {'fallen': self.fallen, 'resets': self.resets,
                  'dropped.com_trajectory': self.dropped['com_trajectory'],
                  'dropped.push': self.dropped['push'], 'replayed_plans': self.replayed_plans}
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        array = DiagnosticArray(status=[status])
        array.header.stamp = stamp
        return array


def main(args: list[str] | None = None) -> None:
    """
    Run the ``lipm_simulator`` node until shutdown.

    :param args: ROS command-line arguments (default ``sys.argv``).
    """
    spin_node(LipmSimulator, args)


if __name__ == '__main__':
    main()
