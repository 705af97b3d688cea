# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Bounded inputs for the whole-body IK (issue 12, item 5): huge finite values are refused fast,
and the IK never keeps a poisoned configuration.

Before: one ``com_trajectory`` with x = 1e300 made one IK tick take 13 s (ProxQP on a gradient
of 1e300) and ``com_error_m`` stayed inf. Each refusal here must be a documented exception or
a counted drop, and the next good input must give exactly what an untouched twin gives (the
IK is deterministic bit for bit, see test_determinism.py).
"""
import math

import numpy as np
import pinocchio as pin
import pytest

from walking_mpc.exceptions import StateError
from walking_mpc.ik.com_plan import CubicComPlan
from walking_mpc.ik.model import load_robot
from walking_mpc.ik.solver import IkParams, STATUS_CONVERGED, STATUS_SOLVER_FAILED, WholeBodyIk
from walking_mpc.lipm import MAX_ACCELERATION, MAX_POSITION, MAX_VELOCITY


@pytest.fixture(scope='module')
def nao():
    return load_robot('nao')


def standing(robot):
    q = robot.q_nominal
    pin.framesForwardKinematics(robot.model, robot.data, q)
    left = pin.SE3(robot.data.oMf[robot.left_sole_id])
    right = pin.SE3(robot.data.oMf[robot.right_sole_id])
    return robot.com(q), left, right


def moved(pose, dx):
    return pin.SE3(pose.rotation, pose.translation + np.asarray(dx, dtype=float))


HUGE = [1e300, 1e20, MAX_POSITION * (1 + 1e-9), -2 * MAX_POSITION]


@pytest.mark.parametrize('x', HUGE)
@pytest.mark.parametrize('what', ['com', 'left', 'right'])
def test_huge_world_target_refused_and_next_tick_equals_an_untouched_twin(nao, what, x):
    com, left, right = standing(nao)
    ik, twin = WholeBodyIk(nao), WholeBodyIk(nao)
    for s in (ik, twin):
        s.initialize(com, left, right, 0.0)
        s.solve(com + [0.01, 0.0, 0.0], left, right, 0.0, 0.01)
    args = {'com': com, 'left': left, 'right': right}
    if what == 'com':
        args['com'] = np.array([x, com[1], com[2]])
    else:
        args[what] = pin.SE3(args[what].rotation, np.array([x, 0.0, 0.0]))
    q_before = ik.q.copy()
    with pytest.raises(StateError, match='exceeds'):
        ik.solve(args['com'], args['left'], args['right'], 0.0, 0.01)
    assert ik.q.tobytes() == q_before.tobytes()      # nothing changed
    a = ik.solve(com + [0.02, 0.0, 0.0], left, right, 0.0, 0.01)
    b = twin.solve(com + [0.02, 0.0, 0.0], left, right, 0.0, 0.01)
    assert a.q.tobytes() == b.q.tobytes() and a.status == b.status


def test_targets_farther_apart_than_max_target_spread_are_refused(nao):
    com, left, right = standing(nao)
    ik = WholeBodyIk(nao, IkParams(max_target_spread=2.0))
    ik.initialize(com, left, right, 0.0)
    with pytest.raises(StateError, match='CoM and left sole.*max_target_spread'):
        ik.solve(com + [2.1, 0.0, 0.0], left, right, 0.0, 0.01)
    with pytest.raises(StateError, match='left and right soles'):     # CoM in between
        ik.solve(com, moved(left, [0.0, 1.05, 0.0]), moved(right, [0.0, -1.05, 0.0]), 0.0,
                 0.01)
    # within the spread an unreachable target is clamped, as before: not an error
    res = ik.solve(com + [1.9, 0.0, 0.0], left, right, 0.0, 0.01)
    assert res.status != STATUS_SOLVER_FAILED and np.all(np.isfinite(res.q))
    with pytest.raises(StateError, match='max_target_spread'):
        ik.solve_in_base(pin.SE3(np.eye(3), np.array([0.0, 0.0, -2.5])), right, None)


@pytest.mark.parametrize('poison', [np.nan, np.inf, 1e300])
def test_poisoned_configuration_is_dropped_and_the_ik_starts_again(nao, poison):
    com, left, right = standing(nao)
    ik, fresh = WholeBodyIk(nao), WholeBodyIk(nao)
    ik.initialize(com, left, right, 0.0)
    ik.q[0] = poison                               # e.g. a bug upstream wrote into it
    a = ik.solve(com, left, right, 0.0, 0.01)
    b = fresh.solve(com, left, right, 0.0, 0.01)   # a fresh IK starts from the posture too
    assert ik.poisoned_resets == 1
    assert a.q.tobytes() == b.q.tobytes()
    assert a.status == STATUS_CONVERGED and np.all(np.isfinite(a.com_error))
    assert np.linalg.norm(a.com_error) < 1e-3


def test_cubic_com_plan_bounds(nao):
    t = np.array([0.0, 0.1])
    z = np.zeros((2, 3))
    CubicComPlan(t, z + MAX_POSITION, z + MAX_VELOCITY, z + MAX_ACCELERATION)   # at the bounds
    for k, name in enumerate(('position', 'velocity', 'acceleration')):
        arrays = [z.copy(), z.copy(), z.copy()]
        arrays[k][1, 0] = (MAX_POSITION, MAX_VELOCITY, MAX_ACCELERATION)[k] * 1.001
        with pytest.raises(StateError, match=f'CoM plan {name}'):
            CubicComPlan(t, *arrays)


# ------------------------------------------------------------------------------- the node
@pytest.fixture
def node(ros_context):
    from walking_mpc.nodes.ik import WholeBodyIkNode
    n = WholeBodyIkNode(context=ros_context)
    try:
        yield n
    finally:
        n.destroy_node()


def _com_msg(x=0.01, v=0.0, a=0.0, n=2):
    from test_node_ik import com_msg, COM_HEIGHT
    return com_msg([((x, 0.0, COM_HEIGHT), (v, 0.0, 0.0), (a, 0.0, 0.0))] * n)


@pytest.mark.parametrize('kwargs', [dict(x=1e300), dict(x=-1e20), dict(v=1e300), dict(v=101.0),
                                    dict(a=1e300), dict(a=-1.1e4), dict(n=10001)],
                         ids=['x', 'x20', 'v', 'v101', 'a', 'a1e4', 'size'])
def test_implausible_com_trajectory_dropped_and_ik_keeps_publishing(node, kwargs):
    from test_node_ik import STANDING, steps_msg
    published = []
    node.outputs['joint_targets'].publish = published.append
    node._on_com_trajectory(_com_msg())
    node._on_footsteps(steps_msg(STANDING))
    node._on_tick()
    plan = node.com_plan
    node._on_com_trajectory(_com_msg(**kwargs))
    assert node.dropped['com_trajectory'] == 1 and node.com_plan is plan
    for _ in range(3):
        node._on_tick()
    assert len(published) == 4 and node.failures == 0
    assert all(np.all(np.isfinite(m.position)) for m in published)
    assert np.linalg.norm(node.last_result.com_error) < 1e-3


@pytest.mark.parametrize('where', ['translation', 'size'])
def test_implausible_footsteps_dropped(node, where):
    from test_node_ik import steps_msg
    good = [('left_sole', 0.0, 0.05, 0.0, 0.0), ('right_sole', 0.0, -0.05, 0.0, 0.5)]
    node._on_footsteps(steps_msg(good))
    kept = list(node.scheduler.steps)
    if where == 'size':
        bad = steps_msg(good * 5001)               # 10002 points > max_points 10000
    else:
        bad = steps_msg([('left_sole', 1e300, 0.05, 0.0, 0.0), good[1]])
    node._on_footsteps(bad)
    assert node.dropped['footsteps/actual'] == 1 and node.scheduler.steps == kept


def test_huge_sole_poses_dropped_and_interop_keeps_answering(nao_types, node):
    from test_node_ik import model_q_from_lola, reachable_sole_poses, sole_poses_msg
    published = []
    node.outputs['effectors/joint_positions'].publish = published.append
    left, right = reachable_sole_poses(node.robot, 3)
    for x in (1e300, 20.0):
        node._on_sole_poses(sole_poses_msg(
            nao_types, pin.SE3(left.rotation, np.array([x, 0.0, -0.3])), right))
    assert node.interop_dropped['motion/sole_poses'] == 2 and not published
    good = sole_poses_msg(nao_types, left, right)
    node._on_sole_poses(good)
    assert len(published) == 1
    from walking_mpc.nodes.msgs.footsteps import sole_poses_from_msg
    twin = WholeBodyIk(load_robot('nao'))
    res = twin.solve_in_base(*sole_poses_from_msg(good), None)    # the same decoded poses
    # float32 on the wire (nao_lola_command_msgs/JointPositions)
    np.testing.assert_array_equal(model_q_from_lola(node.robot, published[0]),
                                  np.float32(res.q[7:]))
    assert math.isfinite(node.last_interop_result.sole_position_error)
