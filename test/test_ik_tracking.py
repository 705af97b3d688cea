# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The whole_body_ik node's decisions without ROS (:mod:`walking_mpc.ik.tracking`)."""
import math
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from walking_mpc.ik.solver import STATUS_CONVERGED, STATUS_SOLVER_FAILED
from walking_mpc.ik.tracking import (diagnose, initial_soles, joint_targets, MAX_SOLE_POSES_GAP,
                                     sole_poses_dt, stall_notice, torso_yaw)
from walking_mpc.verdicts import Level

NS = 10 ** 9


def yawed(yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return pin.SE3(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), np.zeros(3))


def test_yaws_of_poses_and_their_mean_across_pi():
    assert torso_yaw(yawed(0.3), yawed(0.3)) == pytest.approx(0.3)
    assert torso_yaw(yawed(0.2), yawed(0.4)) == pytest.approx(0.3)
    # 3.1 and -3.1 are 0.083 rad apart across pi: their mean is pi, not 0
    assert abs(abs(torso_yaw(yawed(3.1), yawed(-3.1))) - math.pi) < 1e-12


def test_sole_poses_time_step():
    assert sole_poses_dt(None, 5 * NS, 0.01) is None                    # the first
    assert sole_poses_dt(0, int((MAX_SOLE_POSES_GAP + 0.1) * NS), 0.01) is None
    assert sole_poses_dt(0, NS // 50, 0.01) == pytest.approx(0.02)      # the gap
    assert sole_poses_dt(NS, NS, 0.01) == 0.01                          # no time went by


def test_stall_notice_for_long_or_negative_gaps():
    assert stall_notice(0.05, 0.05) is None and stall_notice(0.0, 0.05) is None
    assert stall_notice(0.2, 0.05).startswith('stalled 0.200 s (> stall_warning 0.05 s)')
    assert stall_notice(-0.1, 0.05) is not None


def test_diagnose_levels():
    ok = SimpleNamespace(status=STATUS_CONVERGED)
    failed = SimpleNamespace(status=STATUS_SOLVER_FAILED)
    other = SimpleNamespace(status='max iterations')
    assert diagnose(ok, STATUS_CONVERGED, '', False, False) == (Level.OK, STATUS_CONVERGED)
    assert diagnose(ok, 'stale CoM plan', '', False, False) == (Level.WARN, 'stale CoM plan')
    assert diagnose(other, 'max iterations', '', False, False)[0] == Level.WARN
    assert diagnose(failed, STATUS_SOLVER_FAILED, '', False, False)[0] == Level.ERROR
    assert diagnose(None, 'waiting', '', False, False) == (Level.WARN, 'waiting')
    assert diagnose(ok, STATUS_CONVERGED, 'stalled', True, False) == (Level.WARN, 'stalled')
    assert diagnose(failed, 'x', 'stalled', False, False) == (Level.ERROR, 'stalled')
    stop = (Level.WARN, 'plan stale: safe stop')
    assert diagnose(ok, STATUS_CONVERGED, '', True, False) == stop
    assert diagnose(ok, STATUS_CONVERGED, '', False, True) == (Level.WARN, STATUS_CONVERGED)


def test_initial_soles_without_a_configuration_are_each_sides_first_step():
    a, b, c = (SimpleNamespace(side=s, pose=yawed(y)) for s, y in
               (('left', 0.1), ('right', 0.2), ('left', 0.3)))
    soles = initial_soles(None, None, [a, b, c])
    assert soles == {'left': a.pose, 'right': b.pose}
    assert set(initial_soles(None, None, [a])) == {'left'}


def test_joint_targets_go_through_the_limiter_when_it_has_the_joints():
    calls = []

    class Limiter:
        v_max = np.ones(2)
        v = None

        def __call__(self, q):
            calls.append(q.copy())
            self.v = np.array([9.0, 9.0])
            return q * 0.5

    res = SimpleNamespace(q=np.arange(9.0), velocity=np.arange(8.0))
    q, v = joint_targets(Limiter(), res)
    np.testing.assert_array_equal(q, [3.5, 4.0])
    np.testing.assert_array_equal(v, [9.0, 9.0])
    np.testing.assert_array_equal(calls[0], [7.0, 8.0])
    other = Limiter()
    other.v_max = np.ones(3)        # another robot's joints: the IK's own
    q, v = joint_targets(other, res)
    np.testing.assert_array_equal(q, [7.0, 8.0])
    np.testing.assert_array_equal(v, [6.0, 7.0])
