# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Uneven floor: a walk down a 10 mm floor step, the landed feet vs MuJoCo.

The floor beyond x = 0.06 m is 10 mm lower (``ModelError.step_height``); the controller is
not told. The feet that land beyond it land late (no contact at the planned touch-down) and
keep descending until they touch; they must end in contact at the lower floor's height
(MuJoCo's sole sites). The rules of ``TerrainAdapter`` (a late foot descends, a touched one
is held at its anchor, early contact holds only a descending foot) against their definition.
"""
import dataclasses
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from walking_mpc.footsteps import straight_plan
from walking_mpc.params import WalkingConfig
from walking_mpc.physics.model_error import ModelError
from walking_mpc.physics.sensors import SensorParams
from walking_mpc.physics.walk import PhysicsParams, run_physics, TerrainAdapter

CFG = WalkingConfig()
PLAN = straight_plan(8, 0.04, CFG.gait)
STEP = dataclasses.replace(ModelError.none(), step_height=-0.01, step_x=0.06)


@pytest.fixture(scope='module')
def down():
    return run_physics(CFG, PLAN, sensors=SensorParams.ideal(), model_error=STEP)


def test_walks_down_a_step_and_lands_at_the_lower_floor(down):
    assert down.outcome == 'walked'
    soles = down.soles_true[-1]
    for side in ('left', 'right'):
        pos, contact = soles[side]
        assert pos[0] > STEP.step_x + 0.05          # the whole foot beyond the edge
        assert contact
        assert abs(pos[2] - STEP.step_height) < 0.002     # sole site on the lower floor


def _estimate(contacts, stance='right'):
    return SimpleNamespace(loaded=contacts, contacts=contacts, stance=stance)


def test_late_foot_descends_at_the_speed_up_to_the_depth_then_holds_at_its_anchor():
    p = PhysicsParams()
    ad = TerrainAdapter(p)
    anchor = {s: pin.SE3(np.eye(3), np.array([0.0, y, -0.01])) for s, y in
              (('left', 0.05), ('right', -0.05))}
    target = pin.SE3(np.eye(3), np.array([0.04, 0.05, 0.0]))
    targets = {'left': (target, True), 'right': (anchor['right'], True)}
    sched = SimpleNamespace(swings={})
    ad.touched['left'] = False                  # the left foot has just swung
    dt = 0.01
    for k in range(1, 31):                      # planned touch-down passed, no contact
        soles = {'left': target, 'right': anchor['right']}
        ad.adapt(k * dt, dt, soles, targets, sched, _estimate({'left': False, 'right': True}),
                 anchor)
        expected = min(k * dt * p.late_contact_speed, p.late_contact_depth)
        assert soles['left'].translation[2] == pytest.approx(-expected)
        assert soles['left'].translation[:2] == pytest.approx(target.translation[:2])
    soles = {'left': target, 'right': anchor['right']}
    ad.adapt(0.31, dt, soles, targets, sched, _estimate({'left': True, 'right': True}), anchor)
    assert soles['left'] is anchor['left']      # touched: held where it was anchored
    soles = {'left': target, 'right': anchor['right']}      # contact lost again: still held
    ad.adapt(0.32, dt, soles, targets, sched, _estimate({'left': False, 'right': True}), anchor)
    assert soles['left'] is anchor['left']


@pytest.mark.parametrize('t, held', [(0.15, False), (0.35, True)])
def test_early_contact_holds_the_foot_only_in_the_second_half_of_its_swing(t, held):
    ad = TerrainAdapter(PhysicsParams())
    anchor = {s: pin.SE3.Identity() for s in ('left', 'right')}
    swing_pose = pin.SE3(np.eye(3), np.array([0.02, 0.05, 0.005]))
    targets = {'left': (swing_pose, False), 'right': (anchor['right'], True)}
    sched = SimpleNamespace(swings={'left': SimpleNamespace(t0=0.0, t1=0.4)})
    soles = {'left': swing_pose, 'right': anchor['right']}
    ad.adapt(t, 0.01, soles, targets, sched, _estimate({'left': True, 'right': True}), anchor)
    assert (soles['left'] is anchor['left']) == held


def _pitched(pitch: float, xyz) -> pin.SE3:
    """Sole pose rotated about its y axis by ``pitch`` (negative: toe up) at ``xyz``."""
    c, s = np.cos(pitch), np.sin(pitch)
    return pin.SE3(np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]), np.array(xyz))


@pytest.mark.parametrize('mode, expected', [('pressure', 0.008), ('measured', None)])
def test_pressure_floor_height_is_the_floor_under_the_cop_of_a_heel_landing(mode, expected):
    """
    A foot lands on its heel, 5 deg toe up, on a floor 8 mm above the stance foot's.

    The geometry written out: the rear cells (x = -0.03 m in the sole frame) touch the floor
    at h = 8 mm, so the sole origin is h + 0.03 sin(5 deg) = 10.6 mm high. 'pressure'
    anchors the foot at the floor (h), 'measured' at its origin's height.
    """
    from walking_mpc.ik.model import load_robot
    from walking_mpc.physics.estimator import EstimatorParams, KinematicEstimator
    from walking_mpc.physics.plant import FootPressure
    h, theta = 0.008, np.radians(5.0)
    soles0 = {'left': pin.SE3(np.eye(3), np.array([0.0, 0.05, 0.0])),
              'right': pin.SE3(np.eye(3), np.array([0.0, -0.05, 0.0]))}
    est = KinematicEstimator(load_robot('nao'), EstimatorParams(floor_height=mode), soles0,
                             'right')
    origin_z = h + 0.03 * np.sin(theta)
    landing = _pitched(-theta, [0.04, 0.05, origin_z])
    heel = landing.act(np.array([-0.03, 0.0, 0.0]))
    assert heel[2] == pytest.approx(h, abs=1e-12)      # the construction itself
    soles = {'left': landing, 'right': soles0['right']}
    feet = {'left': FootPressure(10.0, np.array([-0.03, 0.0])),
            'right': FootPressure(40.0, np.array([0.02, 0.0]))}
    anchor = est._touchdown(landing, 'left', soles, feet)
    assert anchor.translation[2] == pytest.approx(origin_z if expected is None else expected,
                                                  abs=1e-12)
    assert np.allclose(anchor.rotation[2], [0.0, 0.0, 1.0])        # flat


def test_pressure_floor_height_under_a_stance_foot_tipped_over_an_edge():
    """
    The stance foot rests 3 deg toe down across a step's edge (its heel on the 10 mm upper
    level, its toe on the lower floor at 0); the other foot lands flat on the lower floor.

    The estimator places the stance sole origin at its anchor (z = 0.010) with its true
    tilt; its CoP (at its toe, x = +0.07 m) is then 0.07 sin(3 deg) = 3.7 mm below the
    anchor. The landing foot's floor is 10 mm below the upper level, and the stance foot's
    CoP is on the lower floor: the landing foot is anchored at the stance anchor's 10 mm
    minus the CoP difference (lower floor, at the CoP) and not at its own origin's height.
    """
    from walking_mpc.ik.model import load_robot
    from walking_mpc.physics.estimator import EstimatorParams, KinematicEstimator
    from walking_mpc.physics.plant import FootPressure
    theta = np.radians(3.0)
    soles0 = {'left': pin.SE3(np.eye(3), np.array([0.0, 0.05, 0.0])),
              'right': pin.SE3(np.eye(3), np.array([0.0, -0.05, 0.0]))}
    est = KinematicEstimator(load_robot('nao'), EstimatorParams(floor_height='pressure'),
                             soles0, 'right')
    est.anchor['right'] = pin.SE3(np.eye(3), np.array([0.0, -0.05, 0.010]))
    stance = _pitched(theta, [0.0, -0.05, 0.010])       # toe down
    toe = stance.act(np.array([0.07, 0.0, 0.0]))
    landing = pin.SE3(np.eye(3), np.array([0.04, 0.05, toe[2]]))   # flat, at the toe's level
    soles = {'left': landing, 'right': stance}
    feet = {'left': FootPressure(10.0, np.array([0.02, 0.0])),
            'right': FootPressure(40.0, np.array([0.07, 0.0]))}
    anchor = est._touchdown(landing, 'left', soles, feet)
    # both CoPs at the same height (the lower floor): the same floor as the stance foot's
    assert anchor.translation[2] == pytest.approx(0.010, abs=1e-12)
