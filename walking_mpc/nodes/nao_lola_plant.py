# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The nao_lola side of the ``mujoco_simulator`` node (``interface: nao_lola``).

:class:`NaoLolaPlant` subscribes to ``effectors/*``, turns the LoLA-indexed commands and
stiffnesses into the plant's servo targets and publishes ``sensors/*`` through NAO's sensor
model (:mod:`walking_mpc.physics.sensors`); the node (:mod:`walking_mpc.nodes.mujoco_simulator`)
owns the plant, the clock and the input gate.
"""
from __future__ import annotations

import numpy as np

from walking_mpc.nodes.msgs import nao as nao_msgs
from walking_mpc.physics.runner import PlantRunner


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
        sensors = SensorParams() if params.sensor_noise else SensorParams.ideal()
        self.sensor_model = SensorModel(sensors, np.random.default_rng(params.seed),
                                        len(runner.joint_names))
        self.stiffness = np.zeros(nao_msgs.NUM_JOINTS)
        self._command = None                # (indexes, positions) of the last command
        self.commands = 0
        self._commands_at_step = 0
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

    def waiting(self) -> bool:
        """Lockstep: no command since the last period (free-running before the first)."""
        return self.commands > 0 and self.commands == self._commands_at_step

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

    def publish(self, out) -> None:
        """Publish one period's readings through the sensor model."""
        from walking_mpc.physics.sensors import fsr_cells, FSR_POSITIONS, FSR_SHARE, quat_to_rpy
        t = self.types
        m = self.sensor_model.measure(out.sensors)
        roll, pitch, _ = quat_to_rpy(m.imu_quat)
        self.outputs['sensors/accelerometer'].publish(t.Accelerometer(
            x=float(m.accelerometer[0]), y=float(m.accelerometer[1]), z=float(m.accelerometer[2])))
        self.outputs['sensors/angle'].publish(t.Angle(x=float(roll), y=float(pitch)))
        cells = m.cells or {s: fsr_cells(m.feet[s].force, m.feet[s].cop, FSR_POSITIONS[s],
                                         share=FSR_SHARE[s])
                            for s in ('left', 'right')}
        fsr = t.FSR()
        for side, names in nao_msgs.FSR_FIELDS.items():
            for name, value in zip(names, cells[side]):
                setattr(fsr, name, float(value))
        self.outputs['sensors/fsr'].publish(fsr)
        self.outputs['sensors/gyroscope'].publish(t.Gyroscope(
            x=float(m.gyro[0]), y=float(m.gyro[1]), z=float(m.gyro[2])))
        self.outputs['sensors/joint_stiffnesses'].publish(t.JointStiffnesses(
            stiffnesses=[float(v) for v in self.stiffness]))
        self.outputs['sensors/joint_positions'].publish(t.JointPositions(
            positions=[float(v) for v in self.map.lola(m.encoders)]))

    def values(self) -> dict:
        """Diagnostics of the nao_lola side."""
        return {'nao_lola.commands': self.commands,
                'nao_lola.stiff_joints': int(np.sum(self.stiffness > 0.0))}
