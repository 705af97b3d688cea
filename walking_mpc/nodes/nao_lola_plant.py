# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The nao_lola side of the ``mujoco_simulator`` node (``interface: nao_lola``).

:class:`NaoLolaPlant` subscribes to ``effectors/*``, turns the LoLA-indexed commands and
stiffnesses into the plant's servo targets and publishes ``sensors/*`` through NAO's sensor
model (:mod:`walking_mpc.physics.sensors`); the node (:mod:`walking_mpc.nodes.mujoco_simulator`)
owns the plant, the clock and the input gate.

Lockstep (:meth:`NaoLolaPlant.hold`, over DDS: the controller and the generator may be other
processes): the plant publishes a sample and waits for its answer, one
``effectors/joint_positions`` per sample; at each generator period it also waits for that
period's ``com_trajectory`` (once the generator has started: it waits for an estimate first).
The first sample waits for the controller without a time limit (its process may start later),
and is published again, the same messages, every :data:`ASK_PERIOD` of wall time meanwhile
(``nao_lola.waiting_for_controller`` on ``/diagnostics``); later waits are bounded by
``lockstep_timeout`` (the plant then advances, counted). The walk then does not depend on the
CPU load.
"""
from __future__ import annotations

import time

import numpy as np

from walking_mpc.nodes.msgs import nao as nao_msgs
from walking_mpc.lockstep import LockstepWait
from walking_mpc.physics.runner import PlantRunner

#: Wall time [s] between two publications of the first sample while no controller answered.
ASK_PERIOD = 0.2


class NaoLolaPlant:
    """
    The nao_lola side of :class:`~walking_mpc.nodes.mujoco_simulator.MujocoSimulator`.

    :param node: The simulator node (its publishers, subscriptions, input gate).
    :param runner: The plant runner.
    :param params: :class:`~walking_mpc.nodes.mujoco_simulator.MujocoSimulatorParams`.
    """

    def __init__(self, node, runner: PlantRunner, params):
        from walking_mpc.physics.sensors import SensorModel, SensorParams
        self.node = node
        self.types = t = nao_msgs.types()
        self.map = nao_msgs.LolaJointMap(runner.joint_names)
        from walking_mpc.physics.sensors import DelayLine
        sensors = SensorParams() if params.sensor_noise else SensorParams.ideal()
        self.sensor_model = SensorModel(sensors, np.random.default_rng(params.seed),
                                        len(runner.joint_names))
        self.delays = None          # the sensor model's sensing and actuation delays
        self._measured = None       # the delayed sample of the last period
        if params.sensor_delays and sensors.sensing_delay + sensors.actuation_delay > 0.0:
            self.delays = DelayLine(sensors, params.control_period,
                                    runner.plant.model.opt.timestep, runner.initial_targets,
                                    self.sensor_model.measure(runner.plant.sensors()))
            runner.stepper = self._step_delayed
        self.stiffness = np.zeros(nao_msgs.NUM_JOINTS)
        self._command = None                # (indexes, positions) of the last command
        self.commands = 0
        self._commands_at_step = 0
        self._sent: list = []               # the last sample's (publisher, message) pairs
        self._asked = -float('inf')         # wall time the first sample was last published
        self.waiting_for_controller = False
        self.outputs = {topic: node.create_publisher(kind, topic, 10) for topic, kind in (
            ('sensors/accelerometer', t.Accelerometer), ('sensors/angle', t.Angle),
            ('sensors/fsr', t.FSR), ('sensors/gyroscope', t.Gyroscope),
            ('sensors/joint_stiffnesses', t.JointStiffnesses),
            ('sensors/joint_positions', t.JointPositions))}
        node.inputs.dropped.setdefault('effectors/joint_positions', 0)
        node.inputs.dropped.setdefault('effectors/joint_stiffnesses', 0)
        node.create_subscription(t.JointPositionsCommand, 'effectors/joint_positions',
                                 self.on_positions, 10)
        node.create_subscription(t.JointStiffnessesCommand, 'effectors/joint_stiffnesses',
                                 self.on_stiffnesses, 10)

    def _indexed(self, topic: str, indexes, values) -> tuple | None:
        idx, val = np.asarray(indexes, dtype=int), np.asarray(values, dtype=float)
        if idx.shape != val.shape or np.any(idx >= nao_msgs.NUM_JOINTS) \
                or not np.all(np.isfinite(val)):
            self.node.inputs.drop(topic, 'indexes and values differ in size, an index is '
                                  'beyond 24 or a value is not finite')
            return None
        return idx, val

    def on_positions(self, msg) -> None:
        got = self._indexed('effectors/joint_positions', msg.indexes, msg.positions)
        if got is not None:
            self._command = got
            self.commands += 1

    def on_stiffnesses(self, msg) -> None:
        got = self._indexed('effectors/joint_stiffnesses', msg.indexes, msg.stiffnesses)
        if got is not None:
            self.stiffness[got[0]] = np.clip(got[1], 0.0, 1.0)

    def hold(self, lockstep: LockstepWait, steps: int, late: bool, publish_clock) -> bool:
        """
        Lockstep: tell whether the plant must wait now (see the module docstring).

        :param lockstep: The node's wall-time bound on a wait (counts the timeouts).
        :param steps: Periods the plant has advanced (the first sample is published by one).
        :param late: The generator's plan for the current time has not arrived.
        :param publish_clock: Publishes the current /clock (before the first sample again).
        """
        wall = time.monotonic()
        self.waiting_for_controller = steps > 0 and self.commands == 0
        if self.waiting_for_controller:
            if wall - self._asked >= ASK_PERIOD:
                self._asked = wall
                publish_clock()
                for publisher, msg in self._sent:
                    publisher.publish(msg)
            return True
        return lockstep.hold(steps > 0 and (self.commands == self._commands_at_step or late),
                             wall)

    def targets(self, current: np.ndarray) -> np.ndarray:
        """Servo targets: the last command on the joints with stiffness, else ``current``."""
        self._commands_at_step = self.commands
        if self._command is None:
            return current
        lola = self.map.lola(current)
        idx, val = self._command
        on = self.stiffness[idx] > 0.0
        lola[idx[on]] = val[on]
        out = self.map.model(lola)
        keep = np.array([self.stiffness[i] <= 0.0 for i in self.map.lola_of])
        out[keep] = current[keep]
        return out

    def _step_delayed(self, plant, targets) -> None:
        """One period through the delays: the sample is the one taken ``sensing_delay`` ago."""
        self._measured = self.delays.advance(plant, targets, self.sensor_model.measure)

    def publish(self, out) -> None:
        """Publish one period's readings through the sensor model (joint positions last)."""
        from walking_mpc.physics.sensors import fsr_cells, FSR_POSITIONS, FSR_SHARE, quat_to_rpy
        t = self.types
        m = self._measured if self.delays is not None and self._measured is not None \
            else self.sensor_model.measure(out.sensors)
        roll, pitch, _ = quat_to_rpy(m.imu_quat)
        cells = m.cells or {s: fsr_cells(m.feet[s].force, m.feet[s].cop, FSR_POSITIONS[s],
                                         share=FSR_SHARE[s])
                            for s in ('left', 'right')}
        fsr = t.FSR()
        for side, names in nao_msgs.FSR_FIELDS.items():
            for name, value in zip(names, cells[side]):
                setattr(fsr, name, float(value))
        msgs = {'sensors/accelerometer': t.Accelerometer(
                    x=float(m.accelerometer[0]), y=float(m.accelerometer[1]),
                    z=float(m.accelerometer[2])),
                'sensors/angle': t.Angle(x=float(roll), y=float(pitch)),
                'sensors/fsr': fsr,
                'sensors/gyroscope': t.Gyroscope(x=float(m.gyro[0]), y=float(m.gyro[1]),
                                                 z=float(m.gyro[2])),
                'sensors/joint_stiffnesses': t.JointStiffnesses(
                    stiffnesses=[float(v) for v in self.stiffness]),
                'sensors/joint_positions': t.JointPositions(
                    positions=[float(v) for v in self.map.lola(m.encoders)])}
        self._sent = [(self.outputs[topic], msg) for topic, msg in msgs.items()]
        for publisher, msg in self._sent:
            publisher.publish(msg)

    def values(self) -> dict:
        """Diagnostics of the nao_lola side."""
        return {'nao_lola.commands': self.commands,
                'nao_lola.waiting_for_controller': self.waiting_for_controller,
                'nao_lola.stiff_joints': int(np.sum(self.stiffness > 0.0))}
