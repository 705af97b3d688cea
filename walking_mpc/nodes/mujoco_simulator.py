# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
ROS 2 node ``mujoco_simulator``: NAO in MuJoCo, a drop-in for ``lipm_simulator``.

The plant, its sensors and the state estimator are :class:`walking_mpc.physics.runner.
PlantRunner` (no ROS there); this node converts messages and keeps the clock. It is the time
source: every ``control_period`` of simulated time it publishes ``/clock``, so the other nodes
run with ``use_sim_time``. Its own timer is a steady (wall) timer, one simulated period per
``control_period / real_time_factor`` of wall time.

Inputs: ``joint_targets`` (sensor_msgs/JointState from ``whole_body_ik``; names matched, the
servos ramp to the latest positions over the next period), ``push`` (geometry_msgs/
WrenchStamped, force on the torso for ``push_duration`` from its stamp, or from reception if
the stamp is zero or past), ``com_trajectory`` (optional: its jerk drives the filter's
prediction, as in ``lipm_simulator``).

Outputs, stamped with the simulated time: ``joint_states`` (encoder positions, velocities),
``imu`` (sensor_msgs/Imu, frame ``torso``: orientation, angular velocity, linear
acceleration), ``com_state`` (nav_msgs/Odometry, the estimate from encoders + IMU + FSR, not
MuJoCo's ground truth), ``zmp_measured`` (geometry_msgs/PointStamped, the FSR ZMP),
``/diagnostics`` (ERROR once fallen, the fall time). A fall stops the plant: the clock goes on,
the physics is no longer stepped, and the outputs of the fall instant are published again.

Controller (``controller: true``): the node also runs what ``walking-mpc physics`` runs below
the MPC (:class:`walking_mpc.physics.controller.PlanFollower`: DCM stabilizer, stance feet held
at their measured poses, whole-body IK) on ``com_trajectory`` and ``footsteps/actual`` from
``walking_pattern_generator``, every period, and publishes the ``joint_targets`` it applies
(``whole_body_ik`` is then not needed; its ``joint_targets`` are ignored). Before the first
plan the robot stands on its initial posture.

NAO interface (``interface: nao_lola``): the simulator is a drop-in NAO for the robot graph
(``nao_estimator``, ``walking_pattern_generator``, ``nao_controller``): it speaks the topics and
types of ``nao_lola_client`` instead. Outputs, every period after the plant step:
``sensors/accelerometer``, ``sensors/angle`` (the board's roll and pitch), ``sensors/fsr``
(four cells per foot), ``sensors/gyroscope``, ``sensors/joint_stiffnesses``, then
``sensors/joint_positions`` (nao_lola_sensor_msgs, in nao_lola_client's order, which completes
a sample), all read through NAO's sensor models (:class:`walking_mpc.physics.sensors.
SensorModel`: ``sensor_noise`` true, seeded by ``seed``; exact sensors otherwise; with
``sensor_delays`` also its sensing and actuation delays, :class:`walking_mpc.physics.
sensors.DelayLine` of the physics loop at the plant's 1 ms step), and ``joint_states``; no
``com_state``/``zmp_measured``
(``nao_estimator`` estimates). Inputs: ``effectors/joint_positions`` (nao_lola_command_msgs/
JointPositions: the servo targets of the given LoLA indexes; LHipYawPitch drives both hip
yaw-pitch joints, the hands are ignored) and ``effectors/joint_stiffnesses``: a joint's
position command is applied once its stiffness is above 0 (MuJoCo's servos keep their gains:
the stiffness only gates the commands, a released joint's servo holds its last target). In
lockstep the plant advances once an ``effectors/joint_positions`` answered the last sample and,
at each ``plan_period``, the generator's ``com_trajectory`` of that period arrived (over DDS:
the robot graph may run as separate processes; the first sample waits for the controller
without a time limit, published again meanwhile: :mod:`walking_mpc.nodes.nao_lola_plant`).

Lockstep (``lockstep: true``): the plant advances from t to t + dt only after a
``joint_targets`` stamped at t or later has arrived (the controller has answered the clock
t); with ``controller: true``, only while a ``com_trajectory`` stamped later than
t - ``plan_period`` has arrived (the generator has answered its last tick), the plant running
free until the first plan (the generator waits for an estimate). The run is then independent
of CPU load. A plant that waited ``lockstep_timeout`` of wall time advances anyway (counted on
``/diagnostics``: a generator that stopped does not freeze the clock). A free-running plant
holds the last targets.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState
from trajectory_msgs.msg import MultiDOFJointTrajectory

from walking_mpc.exceptions import ConfigError, WalkingMpcError
from walking_mpc.lockstep import LockstepWait, plan_late
from walking_mpc.nodes import ros_params, spin_node
from walking_mpc.nodes.input_gate import InputGate, WARN_PERIOD
from walking_mpc.nodes.msgs.com import (com_plan_from_msg, fill_com_odometry, fill_point,
                                        jerk_plan_from_msg)
from walking_mpc.nodes.msgs.diagnostics import DiagnosticsBuffer
from walking_mpc.nodes.msgs.footsteps import steps_from_msg
from walking_mpc.nodes.msgs.sensors import fill_imu, fill_joint_state
from walking_mpc.nodes.msgs.time import fill_stamp
from walking_mpc.nodes.nao_lola_plant import NaoLolaPlant
from walking_mpc.params import ParamGroup, param, WalkingConfig
from walking_mpc.physics.controller import PlanFollower
from walking_mpc.physics.model import PlantParams
from walking_mpc.physics.push_schedule import plant_status, PushSchedule
from walking_mpc.physics.runner import PlantRunner

NODE_NAME = 'mujoco_simulator'
INTERFACES = ('walking_mpc', 'nao_lola')


@dataclass(frozen=True)
class MujocoSimulatorParams(ParamGroup):
    """Parameters of the ``mujoco_simulator`` node."""

    control_period: float = param(0.01, 'Simulated time per step and /clock period', 's',
                                  0.001, 0.1, read_only=True, positive=True)
    real_time_factor: float = param(1.0, 'Simulated seconds per wall second (free-running)',
                                    '', 0.01, 100.0, read_only=True, positive=True)
    lockstep: bool = param(False, 'Advance only when joint_targets for the current time '
                           'arrived', '', read_only=True)
    controller: bool = param(False, 'Run stabilizer, anchored feet and IK on com_trajectory '
                             'and footsteps/actual; publish joint_targets', '', read_only=True)
    plan_horizon: float = param(0.3, 'controller: com_trajectory kept, checked and executed up '
                                'to this time after its first point (the preview\'s tail may '
                                'diverge in walks that recover)', 's', 0.1, 10.0, positive=True,
                                read_only=True)
    plan_timeout: float = param(1.0, 'controller: a com_trajectory older than this is out of '
                                'date: safe stop (the swing ends on its target, no new step, the '
                                'CoM comes to rest over the feet); 0 = never', 's', 0.0, 60.0,
                                read_only=True)
    plan_period: float = param(0.1, 'controller + lockstep: period of the com_trajectory '
                               '(mpc.sampling_period)', 's', 0.001, 10.0, read_only=True,
                               positive=True)
    lockstep_timeout: float = param(2.0, 'lockstep: wall time waited before advancing anyway',
                                    's', 0.01, 1000.0, read_only=True, positive=True)
    settle_duration: float = param(0.0, 'Standing time before the first /clock (the servos '
                                   'holding the initial posture)', 's', 0.0, 10.0,
                                   read_only=True)
    start_time: float = param(100.0, 'Simulated time of the first /clock', 's', 0.0, 1e6,
                              read_only=True)
    leg_kp: float = param(200.0, 'Position gain of the leg servos', 'N m/rad', 1.0, 1e4,
                          read_only=True, positive=True)
    push_duration: float = param(0.1, 'Duration a push force acts on the torso', 's', 0.0,
                                 10.0, positive=True)
    initial_com: tuple = param((0.0, 0.0), 'Midpoint (x, y) of the initial feet, world', 'm',
                               -1000.0, 1000.0, read_only=True)
    frame_id: str = param('world', 'World frame of push, com_trajectory and the outputs',
                          read_only=True)
    interface: str = param('walking_mpc', 'Topics and types: walking_mpc (joint_targets in, '
                           'com_state out) or nao_lola (a drop-in NAO: effectors/* in, '
                           'sensors/* out)', '', choices=INTERFACES, read_only=True)
    sensor_noise: bool = param(False, 'nao_lola: NAO\'s sensor models (noise, biases, '
                               'quantisation, FSR cells) on every reading; false: exact',
                               '', read_only=True)
    seed: int = param(0, 'nao_lola + sensor_noise: seed of the sensor model', '', 0,
                      2 ** 31 - 1, read_only=True)
    sensor_delays: bool = param(False, 'nao_lola + sensor_noise: also the sensor model\'s '
                                'sensing and actuation delays (10 + 10 ms)', '', read_only=True)

    def _validate_cross(self) -> None:
        if self.interface == 'nao_lola' and self.controller:
            raise ConfigError('controller', self.controller, 'the nao_lola interface takes '
                              'its joint commands from outside (nao_controller)')
        if len(self.initial_com) != 2:
            raise ConfigError('initial_com', self.initial_com, 'needs exactly (x, y)')


def specs() -> list[ros_params.Spec]:
    """Parameter specifications: the node's fields, then the ``lipm`` group."""
    defaults = MujocoSimulatorParams()
    return [(f.name, getattr(defaults, f.name), dict(f.metadata))
            for f in dataclasses.fields(MujocoSimulatorParams)] + ros_params.group_specs('lipm')


#: The parameters the node declares (its README table: :mod:`walking_mpc.tools.param_docs`).
SPECS: list[ros_params.Spec] = specs()


class MujocoSimulator(Node):
    """MuJoCo plant in the loop: joint targets in, sensors and the estimate out."""

    def __init__(self, **kwargs: Any):
        """
        Declare the parameters, build the plant, create the interfaces and the steady timer.

        :param kwargs: Forwarded to ``rclpy.node.Node`` (``context``, ``parameter_overrides``).
        """
        super().__init__(NODE_NAME, **kwargs)
        self._specs = specs()
        ros_params.declare_specs(self, self._specs)
        values = ros_params.read_values(self, self._specs)
        self.params = MujocoSimulatorParams.from_dict(
            {k: v for k, v in values.items() if '.' not in k})
        lipm = WalkingConfig.from_flat(
            {k: v for k, v in values.items() if k.startswith('lipm.')}).lipm
        self.add_on_set_parameters_callback(self.on_set_parameters)
        p = self.params
        self.runner = PlantRunner(lipm, plant_params=PlantParams(leg_kp=p.leg_kp),
                                  filter_period=p.control_period, initial_com=p.initial_com,
                                  settle_duration=p.settle_duration)
        self._index = {n: i for i, n in enumerate(self.runner.joint_names)}
        self._targets = self.runner.initial_targets
        self._targets_ns = -1
        self._plan = None
        self.pushes = PushSchedule()
        self._dt_ns, self._t_ns = (int(round(v * 1e9)) for v in (p.control_period, p.start_time))
        topics = ('joint_targets', 'push', 'com_trajectory', 'footsteps/actual')
        self.inputs = InputGate(p.frame_id, None, self.get_logger(), topics, ordered=False)
        self.steps, self._lipm = 0, lipm
        self.follower = (PlanFollower(self.runner, dt=p.control_period,
                                      plan_timeout=p.plan_timeout) if p.controller else None)
        self._plan_ns = None        # stamp of the last com_trajectory
        self.lockstep = LockstepWait(p.lockstep_timeout)
        self.ik_failures = 0
        self._fallen_out = None     # the outputs of the fall instant: the plant stopped there
        self.steps_after_fall = 0   # periods the clock went on with the plant stopped

        self.outputs = {
            '/clock': self.create_publisher(ClockMsg, '/clock', 10),
            'joint_states': self.create_publisher(JointState, 'joint_states', 10),
            '/diagnostics': self.create_publisher(DiagnosticArray, '/diagnostics', 10),
        }
        self._diagnostics = DiagnosticsBuffer(f'{NODE_NAME}: plant', hardware_id='mujoco')
        self.nao = None
        if p.interface == 'nao_lola':
            self.nao = NaoLolaPlant(self, self.runner, p)   # nodes/nao_lola_plant.py
        else:
            self.outputs.update({
                'imu': self.create_publisher(Imu, 'imu', 10),
                'com_state': self.create_publisher(Odometry, 'com_state', 10),
                'zmp_measured': self.create_publisher(PointStamped, 'zmp_measured', 10)})
        if p.controller:
            self.outputs['joint_targets'] = self.create_publisher(JointState, 'joint_targets',
                                                                  10)
            self.create_subscription(MultiDOFJointTrajectory, 'footsteps/actual',
                                     self.on_footsteps, 1)
        elif self.nao is None:
            self.create_subscription(JointState, 'joint_targets', self.on_joint_targets, 10)
        self.create_subscription(WrenchStamped, 'push', self.on_push, 10)
        self.create_subscription(MultiDOFJointTrajectory, 'com_trajectory',
                                 self.on_com_trajectory, 1)
        self._odom, self._zmp, self._imu = Odometry(), PointStamped(), Imu()
        self._joints = JointState(name=list(self.runner.joint_names))
        self._publish_clock()
        self.tick_timer = self.create_timer(p.control_period / p.real_time_factor, self.on_tick,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))

    @property
    def time(self) -> float:
        """Simulated time [s] of the last /clock."""
        return self._t_ns * 1e-9

    def on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        """Validate a change (push_duration is the only dynamic one) and apply it."""
        try:
            values = ros_params.proposed_values(self, self._specs, parameters)
            params = MujocoSimulatorParams.from_dict(
                {k: v for k, v in values.items() if '.' not in k})
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.params = params
        return SetParametersResult(successful=True)

    @property
    def dropped(self) -> dict[str, int]:
        """Dropped messages per input topic."""
        return self.inputs.dropped

    def on_joint_targets(self, msg: JointState) -> None:
        stamp = self.inputs.accept('joint_targets', msg.header, self._t_ns, aged=False,
                                   framed=False)        # joint targets carry no frame
        if stamp is None:
            return
        if len(msg.name) != len(msg.position) or not all(math.isfinite(v)
                                                         for v in msg.position):
            self.inputs.drop('joint_targets', 'names and positions differ or are not finite')
            return
        targets = self._targets.copy()
        for name, value in zip(msg.name, msg.position):
            if name in self._index:
                targets[self._index[name]] = value
        self._targets = targets
        self._targets_ns = max(self._targets_ns, stamp)

    def on_push(self, msg: WrenchStamped) -> None:
        stamp = self.inputs.accept('push', msg.header, self._t_ns, aged=False)
        if stamp is None:
            return
        f = msg.wrench.force
        if not all(math.isfinite(v) for v in (f.x, f.y, f.z)):
            self.inputs.drop('push', 'non-finite force')
            return
        self.pushes.add(stamp, self._t_ns, self.params.push_duration, (f.x, f.y, f.z))

    def on_com_trajectory(self, msg: MultiDOFJointTrajectory) -> None:
        stamp = self.inputs.accept('com_trajectory', msg.header, self._t_ns, aged=False)
        if stamp is None:
            return
        try:
            plan = jerk_plan_from_msg(msg)
            if self.follower is not None:
                self.follower.set_plan(com_plan=com_plan_from_msg(
                    msg, horizon=self.params.plan_horizon))
            self._plan_ns = stamp
            self._plan = plan
        except WalkingMpcError as exc:
            self.inputs.drop('com_trajectory', str(exc))

    def on_footsteps(self, msg: MultiDOFJointTrajectory) -> None:
        if self.inputs.accept('footsteps/actual', msg.header, self._t_ns, aged=False) is None:
            return
        try:
            self.follower.set_plan(steps=steps_from_msg(msg))
        except WalkingMpcError as exc:
            self.inputs.drop('footsteps/actual', str(exc))

    def _late(self) -> bool:
        """Lockstep: the generator's plan for the current time has not arrived."""
        return plan_late(self._plan_ns, int(round(self.params.plan_period * 1e9)), self._t_ns)

    def on_tick(self) -> None:
        """Advance one period (in lockstep only once the input for now arrived)."""
        if self.nao is not None and self.params.lockstep:   # nodes/nao_lola_plant.py
            if not self.nao.hold(self.lockstep, self.steps, self._late(), self._publish_clock):
                self.step()
            return
        # the controller answered the clock; with ours, stand until the generator starts
        waiting = self._late() if self.follower else self._targets_ns < self._t_ns
        if self.lockstep.hold(self.params.lockstep and waiting, time.monotonic()):
            self._publish_clock()        # ask again: the controller may have missed it
            return
        self.step()

    def step(self) -> None:
        """
        Advance the plant by one period, publish the outputs and the new /clock.

        After a fall the plant stops: the clock goes on (the other nodes keep their time) but
        the physics is no longer stepped, and the outputs of the fall instant are published
        again, stamped with the new time (ERROR on ``/diagnostics``).
        """
        t0, t1 = self._t_ns, self._t_ns + self._dt_ns
        if self.runner.plant.fallen and self._fallen_out is not None:
            self._t_ns = t1
            self.pushes.clear()
            self.steps_after_fall += 1
            self._publish_outputs(self._fallen_out)
            return
        mid = 0.5 * (t0 + t1)
        force = self.pushes.force(mid)
        jerk = None if self._plan is None else self._plan.jerk_at(mid)
        if self.nao is not None:
            self._targets = self.nao.targets(self._targets)
        if self.follower is not None and self.follower.ready and not self.runner.plant.fallen:
            try:
                self._targets, jerk = self.follower.command(t0 * 1e-9)
            except WalkingMpcError as exc:    # refused plan: hold the last targets
                self.ik_failures += 1
                self.get_logger().warning(f'controller: {exc}', throttle_duration_sec=WARN_PERIOD)
            else:
                msg = JointState(name=list(self.runner.joint_names))
                fill_stamp(msg.header.stamp, t0)
                msg.position = [float(v) for v in self._targets]
                self.outputs['joint_targets'].publish(msg)
        out = self.runner.advance(self.params.control_period, self._targets, jerk, force)
        if self.follower is not None and self.follower.ready:
            self.follower.after_step()
        self._t_ns = t1
        self.pushes.expire(t1)
        self.steps += 1
        if out.fallen:
            self._fallen_out = out      # the state it fell in, published from now on
        self._publish_outputs(out)

    def _publish_outputs(self, out) -> None:
        """
        Publish the period's outputs and the new /clock.

        nao_lola: the clock first, as a robot's readings arrive at their time (no stamp).
        """
        if self.nao is not None:
            self._publish_clock()
            self._publish(out)
        else:
            self._publish(out)
            self._publish_clock()

    def _publish_clock(self) -> None:
        msg = ClockMsg()
        fill_stamp(msg.clock, self._t_ns)
        self.outputs['/clock'].publish(msg)

    def _publish(self, out) -> None:
        t, frame = self._t_ns, self.params.frame_id
        self.outputs['joint_states'].publish(fill_joint_state(
            self._joints, t, out.sensors.encoders, out.joint_velocities))
        if self.nao is not None:
            self.nao.publish(out)
            self._publish_diagnostics(out)
            return
        r = out.sensors
        self.outputs['imu'].publish(fill_imu(self._imu, t, 'torso', r.imu_quat, r.gyro,
                                             r.accelerometer))
        self.outputs['com_state'].publish(fill_com_odometry(self._odom, t, frame, out.com_state,
                                                            self._lipm.com_height))
        if out.zmp is not None:
            self.outputs['zmp_measured'].publish(fill_point(self._zmp, t, frame, out.zmp))
        self._publish_diagnostics(out)

    def _publish_diagnostics(self, out) -> None:
        t = self._t_ns
        level, message = plant_status(
            self.runner.plant.fall_time - self.runner.t0 if out.fallen else None,
            bool(self.follower and self.follower.stopping))
        values = {'time': f'{out.time:.3f}', 'steps': self.steps,
                  'safe_stop': bool(self.follower and self.follower.stopping),
                  'safe_stops': self.follower.safe_stops if self.follower else 0,
                  'steps_after_fall': self.steps_after_fall,
                  'lockstep_timeouts': self.lockstep.timeouts, 'ik_failures': self.ik_failures,
                  **self.inputs.values(), **({} if self.nao is None else self.nao.values())}
        self.outputs['/diagnostics'].publish(
            self._diagnostics.fill(t, bytes([level]), message, values))


def main(args: list[str] | None = None) -> None:
    """
    Run the ``mujoco_simulator`` node until shutdown.

    :param args: ROS command-line arguments (default ``sys.argv``).
    """
    spin_node(MujocoSimulator, args)


if __name__ == '__main__':
    main()
