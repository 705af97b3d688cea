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
