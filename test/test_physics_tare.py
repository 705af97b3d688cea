# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The FSR tare (``PhysicsParams.fsr_tare_time_constant``, ``KinematicEstimator.tare``): each
cell's zero offset, learnt while the foot is surely in the air, is subtracted from its readings.

Independent references: the low-pass's closed form c (1 - (1 - a)^n) for a constant reading,
the CoP of the offset-free cells written out here as a force-weighted mean, the rear cells'
x for a load on the heel (the geometry of :data:`FSR_POSITIONS`), the swing's own times for
the window where a foot is in the air.
"""
from types import SimpleNamespace

import numpy as np
import pytest

from walking_mpc.exceptions import ConfigError
from walking_mpc.ik.model import load_robot
from walking_mpc.ik.swing import xyzyaw_to_pose
from walking_mpc.physics.estimator import EstimatorParams, in_air, KinematicEstimator
from walking_mpc.physics.plant import FootPressure, Sensors
from walking_mpc.physics.sensors import FSR_POSITIONS, fsr_cells, SensorModel, SensorParams
from walking_mpc.physics.walk import PhysicsParams

ROBOT = load_robot('nao')
SOLES = {'left': xyzyaw_to_pose(np.array([0.0, 0.05, 0.0, 0.0])),
         'right': xyzyaw_to_pose(np.array([0.0, -0.05, 0.0, 0.0]))}


def sample(cells: dict, t: float = 0.0) -> Sensors:
    """A sample at the nominal posture with these cell readings (the feet from the cells)."""
    feet = {s: FootPressure(float(np.sum(c)), np.zeros(2)) for s, c in cells.items()}
    return Sensors(t, np.array(ROBOT.q_nominal[7:], dtype=float), np.array([0.0, 0.0, 0.0, 1.0]),
                   np.zeros(3), np.array([0.0, 0.0, 9.81]), feet,
                   {s: np.asarray(c, dtype=float) for s, c in cells.items()})


def test_tare_is_a_low_pass_of_the_cells_in_the_air_closed_form():
    est = KinematicEstimator(ROBOT, EstimatorParams(), SOLES)
    reading = np.array([1.3, 0.0, 0.4, 2.1])
    dt, n = 0.01, 17
    for _ in range(n):
        est.tare(dt, 'left', reading, 0.1)
    a = dt / 0.1
    assert np.allclose(est.cell_offset['left'], reading * (1.0 - (1.0 - a) ** n), atol=1e-12)
    assert not est.cell_offset['right'].any()            # only the foot that was tared


def test_tared_cop_is_that_of_the_cells_without_their_offsets():
    offsets = np.array([1.2, 0.8, 1.5, 0.3])
    est = KinematicEstimator(ROBOT, EstimatorParams(), SOLES)
    est.tare(0.01, 'left', offsets, 0.01)           # dt = tau: the offsets at once
    assert np.allclose(est.cell_offset['left'], offsets, atol=1e-15)
    pos = FSR_POSITIONS['left']
    true = fsr_cells(30.0, np.array([0.0, 0.01]), pos)      # 30 N at (0, 10 mm)
    right = fsr_cells(22.0, np.array([0.02, 0.0]), FSR_POSITIONS['right'])
    e = est.update(sample({'left': true + offsets, 'right': right}))
    w = true / true.sum()                                   # the force-weighted mean
    cop = np.array([w @ pos[:, 0], w @ pos[:, 1]])
    assert np.allclose(e.feet['left'].cop, cop, atol=1e-12)
    assert e.feet['left'].force == pytest.approx(30.0, abs=1e-9)
    # negative control: the same readings without the tare
    raw = KinematicEstimator(ROBOT, EstimatorParams(), SOLES).update(
        sample({'left': true + offsets, 'right': right}))
    assert np.linalg.norm(raw.feet['left'].cop - cop) > 0.002


def test_a_heel_load_reads_nearer_the_heel_cells_once_tared():
    """NAO's cells with their drawn offsets and noise: 18 N on the heel edge (x = -50 mm)."""
    p = SensorParams()
    rear_x = FSR_POSITIONS['left'][2:, 0].mean()        # where a heel load must read
    q = np.array(ROBOT.q_nominal[7:], dtype=float)
    air = {s: FootPressure(0.0, np.zeros(2)) for s in ('left', 'right')}
    heel = {'left': FootPressure(18.0, np.array([-0.05, 0.0])),
            'right': FootPressure(34.0, np.array([0.02, 0.0]))}
    tared, untared = [], []
    for seed in range(12):
        model = SensorModel(p, np.random.default_rng(seed), len(q))
        est = KinematicEstimator(ROBOT, EstimatorParams(), SOLES)
        raw = KinematicEstimator(ROBOT, EstimatorParams(), SOLES)
        for k in range(40):                         # 0.4 s in the air: tared
            m = model.measure(Sensors(0.01 * k, q, np.array([0.0, 0.0, 0.0, 1.0]), np.zeros(3),
                                      np.array([0.0, 0.0, 9.81]), air))
            est.tare(0.01, 'left', m.cells['left'], 0.1)
        e_t, e_r = [], []
        for k in range(20):
            m = model.measure(Sensors(0.4 + 0.01 * k, q, np.array([0.0, 0.0, 0.0, 1.0]),
                                      np.zeros(3), np.array([0.0, 0.0, 9.81]), heel))
            e_t.append(est.update(m).feet['left'].cop[0] - rear_x)
            e_r.append(raw.update(m).feet['left'].cop[0] - rear_x)
        tared.append(abs(np.mean(e_t)))
        untared.append(abs(np.mean(e_r)))
    tared, untared = np.array(tared), np.array(untared)
    # the offsets pull a heel load forward; the tare removes the positive ones (a negative
    # one reads 0 in the air and stays), never making it worse by more than the noise
    assert np.all(tared <= untared + 2e-4)
    assert tared.mean() < 0.7 * untared.mean()


@pytest.mark.parametrize('u, air', [(0.1, False), (0.2, False), (0.3, True), (0.4, True),
                                    (0.45, True), (0.55, False), (0.9, False)])
def test_a_foot_is_tared_only_in_the_second_quarter_of_its_swing(u, air):
    swing = SimpleNamespace(t0=1.2, t1=1.6)
    t = swing.t0 + u * (swing.t1 - swing.t0)
    assert in_air(swing, t, (None, False)) is air
    assert in_air(swing, t, (None, True)) is False     # in support: never
    assert in_air(None, t, (None, False)) is False


def test_the_tare_is_off_by_default_and_untared_cells_give_their_raw_cop():
    """Off (0) by default; without a tare the cells' CoP is exactly the raw cells' mean."""
    assert PhysicsParams().fsr_tare_time_constant == 0.0
    with pytest.raises(ConfigError):
        PhysicsParams(fsr_tare_time_constant=-0.1).validate()
    est = KinematicEstimator(ROBOT, EstimatorParams.from_sensors(SensorParams()), SOLES)
    cells = {'left': np.array([3.0, 7.5, 0.0, 11.0]), 'right': np.array([9.0, 2.0, 8.0, 4.0])}
    e = est.update(sample(cells))
    for side, c in cells.items():
        w = c / c.sum()
        assert np.allclose(e.feet[side].cop, w @ FSR_POSITIONS[side], atol=1e-15)
