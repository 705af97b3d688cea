# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
A NAO's sensor samples from the nao_lola topics, for ``nao_estimator`` and ``nao_controller``.

``nao_lola_client`` publishes, once per LoLA cycle, ``sensors/accelerometer``, ``sensors/angle``,
``sensors/fsr``, ``sensors/gyroscope`` and then ``sensors/joint_positions`` (nao_lola_sensor_msgs,
no header). :class:`LolaSampler` keeps the latest of the first four with their reception time;
each ``sensors/joint_positions`` completes a sample (:func:`walking_mpc.nodes.msgs.nao.
sensors_from_lola`), stamped with its reception time on the node's clock (simulated time under
``use_sim_time``), and hands it to the caller. DDS does not order messages across topics: joint
positions received before some reading of their cycle wait for it (the sample is taken when
every reading has been received since the last sample, stamped with the joint positions'
reception; the next joint positions take a waiting sample with the readings as they are).
A reading older than ``max_age`` or missing, a non-finite value, joint positions of the wrong
size, a message received before the clock runs (time 0: no ``/clock`` yet), or the previous
sample again (the same time and readings: a simulator publishing its first sample again until
a controller answers) drop the sample or reading with the reason (counted on the node's
``InputGate``).
"""
from __future__ import annotations

import math

from walking_mpc.nodes.msgs import nao as nao_msgs

#: The readings a sample needs besides the joint positions, and their message fields.
READINGS = {
    'sensors/accelerometer': ('Accelerometer', ('x', 'y', 'z')),
    'sensors/angle': ('Angle', ('x', 'y')),
    'sensors/gyroscope': ('Gyroscope', ('x', 'y', 'z')),
    'sensors/fsr': ('FSR', nao_msgs.FSR_FIELDS['left'] + nao_msgs.FSR_FIELDS['right']),
}
JOINTS = 'sensors/joint_positions'
NO_CLOCK = 'no clock yet (use_sim_time and no /clock received)'

#: ``estimator.sigma_cop`` of the nao nodes [m] by default (exact readings through the cells):
#: measured on the robot graph against ``mujoco_simulator`` (nao_lola, exact readings, cmd_vel
#: 0.08 m/s): 0.01 fell at 1.4-3.0 s in 5 of 5 runs, 0.05 walked 12 s without a fall.
LOLA_SIGMA_COP = 0.05


def nao_estimator_params():
    """
    Return the ``estimator.*`` of the nao nodes under NAO's sensors: ``run_physics``'s choice.

    :meth:`walking_mpc.physics.estimator.EstimatorParams.from_sensors` of NAO's sensor model
    (``SensorParams()``: noise, FSR cells, 10 + 10 ms delays): the attitude filter (gyro +
    accelerometer + the stance leg's tilt, calibrated standing: ``calibration_samples``) and
    the noise model of those sensors. The board's attitude (its 0.5 deg noise, 0.2 deg offset)
    with a 0.05 m FSR ZMP noise, the nodes' defaults, let the in-process robot graph fall
    2-3 s into the walk under NAO's sensor models (issue 24; README "Running on a NAO").
    """
    from walking_mpc.physics.estimator import EstimatorParams
    from walking_mpc.physics.sensors import SensorParams
    return EstimatorParams.from_sensors(SensorParams())


def nao_stabilizer_params():
    """
    Return ``nao_controller``'s ``stabilizer.*`` under NAO's sensors: ``run_physics``'s choice.

    :meth:`walking_mpc.physics.stabilizer.StabilizerParams.from_sensors` (CoM admittance
    0.5 / s under the sensing and actuation delays), without its foot damping (``cop_gain``
    0: the plan follower has no per-foot CoP control; the graph walks without it, measured).
    """
    from walking_mpc.physics.sensors import SensorParams
    from walking_mpc.physics.stabilizer import StabilizerParams
    return StabilizerParams.from_sensors(SensorParams(), cop_gain=0.0)


class LolaSampler:
    """
    Samples of the nao_lola sensor topics (see the module docstring).

    :param node: The node (its clock, subscriptions).
    :param types: :func:`walking_mpc.nodes.msgs.nao.types`.
    :param joint_map: :class:`walking_mpc.nodes.msgs.nao.LolaJointMap` of the model.
    :param gate: The node's ``InputGate`` (drops are counted there).
    :param on_sample: Called with (:class:`~walking_mpc.physics.plant.Sensors`, t [ns]).
    :param max_age: Largest age [s] of a reading at the joint positions' arrival.
    """

    def __init__(self, node, types, joint_map, gate, on_sample, max_age: float):
        self.node = node
        self.joint_map = joint_map
        self.gate = gate
        self.on_sample = on_sample
        self.max_age = max_age
        self.latest: dict[str, tuple] = {}
        self.samples = 0
        self._last: tuple | None = None     # (time [ns], messages) of the last sample
        self.fresh: set[str] = set()        # readings received since the last sample
        self._pending: tuple | None = None  # (joint positions, time) waiting for readings
        for topic, (kind, _) in READINGS.items():
            node.create_subscription(getattr(types, kind), topic,
                                     lambda msg, topic=topic: self._store(topic, msg), 10)
        node.create_subscription(types.JointPositions, JOINTS, self.on_joints, 10)

    def _now(self) -> int:
        return self.node.get_clock().now().nanoseconds

    def _store(self, topic: str, msg) -> None:
        fields = READINGS[topic][1]
        if not all(math.isfinite(getattr(msg, f)) for f in fields):
            self.gate.drop(topic, 'non-finite value')
            return
        now = self._now()
        if now == 0:
            self.gate.drop(topic, NO_CLOCK)
            return
        self.latest[topic] = (msg, now)
        self.fresh.add(topic)
        if self._pending is not None and self.fresh.issuperset(READINGS):
            self._take(*self._pending)      # the cycle's last reading came after its joints

    def on_joints(self, msg) -> None:
        now = self._now()
        if now == 0:
            self.gate.drop(JOINTS, NO_CLOCK)
            return
        if self._pending is not None:       # the last cycle never completed: as it is
            self._take(*self._pending)
        stale = [t for t in READINGS if t not in self.latest
                 or (now - self.latest[t][1]) * 1e-9 > self.max_age]
        if stale:
            ages = ', '.join(f'{t} {(now - self.latest[t][1]) * 1e-9:.3f} s ago' if t in
                             self.latest else f'no {t}' for t in stale)
            self.gate.drop(JOINTS, f'a reading older than max_age {self.max_age} s: {ages}')
            self.fresh.clear()
            return
        if self.fresh.issuperset(READINGS):
            self._take(msg, now)
        else:                               # wait for this cycle's other readings
            self._pending = (msg, now)

    def _take(self, msg, now: int) -> None:
        self._pending = None
        self.fresh.clear()
        readings = [msg] + [self.latest[t][0] for t in READINGS]
        if self._last == (now, readings):
            self.gate.drop(JOINTS, 'the previous sample again (same time, same readings)')
            return
        try:
            q = self.joint_map.model(msg.positions)
        except ValueError as exc:
            self.gate.drop(JOINTS, str(exc))
            return
        if not all(math.isfinite(v) for v in q):
            self.gate.drop(JOINTS, 'non-finite joint position')
            return
        r = {t: self.latest[t][0] for t in READINGS}
        sample = nao_msgs.sensors_from_lola(now * 1e-9, q, r['sensors/angle'],
                                            r['sensors/gyroscope'], r['sensors/accelerometer'],
                                            r['sensors/fsr'])
        self.samples += 1
        self._last = (now, readings)
        self.on_sample(sample, now)


__all__ = ['JOINTS', 'LolaSampler', 'nao_estimator_params', 'nao_stabilizer_params', 'READINGS']
