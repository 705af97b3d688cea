# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The IK resumes a stall without an arm or head jump (issue 21 item 4): the upper-body posture.

The targets of a 6-step MPC walk (CoM plan, sole schedule; :func:`walking_mpc.tools.ik_demo.
run_mpc_walk`) are tracked again at 10 ms by a fresh IK and the node's joint rate limiter
(URDF velocity limits, 0.03 s ramp). At 3 s the IK stalls for 0.3, 0.5 or 1 s (no solve while
the targets move on) and resumes from rest, as ``whole_body_ik`` does. The bound checked is
computed here from the URDF: the legs' velocity limit times the period (6.40 rad/s x 10 ms),
what catching up the CoM with the legs alone takes; without the upper-body task (weight 0)
the wrists take up to their own 24.6 rad/s x 10 ms. The weight is ``whole_body_ik``'s default
(the core's is 0: see ``walking_mpc.nodes.ik.IK_NODE_DEFAULTS``).
"""
import numpy as np
import pytest

from walking_mpc.tools.ik_demo import _mean_yaw, run_mpc_walk
from walking_mpc.ik.model import load_robot
from walking_mpc.ik.rate_limit import JointRateLimiter
from walking_mpc.ik.solver import IkParams, WholeBodyIk

STALL_AT = 300          # [ticks] 3 s into the walk


@pytest.fixture(scope='module')
def walk():
    return run_mpc_walk(n_steps=6, push_time=None)


def steps_after_a_stall(log, robot, stall: int, weight: float):
    """Largest output step per joint: of normal walking (1-3 s), and in the 1 s after."""
    ik = WholeBodyIk(robot, IkParams(upper_body_posture_weight=weight))
    v_max = np.asarray(robot.model.velocityLimit, dtype=float)[6:]
    limiter = JointRateLimiter(v_max, log.dt, 0.03)
    normal, after = np.zeros(len(v_max)), np.zeros(len(v_max))
    prev, i, errors = None, 0, []
    while i < min(len(log.t), STALL_AT + stall + 100):
        if i == STALL_AT:
            i += stall
            limiter.stop()              # the servos held the last target
        left, right = log.sole_targets[i]
        res = ik.solve(log.com_target[i], left, right, _mean_yaw(left, right), log.dt)
        q = limiter(res.q[7:])
        if prev is not None:
            step = np.abs(q - prev)
            if 100 <= i < STALL_AT:
                normal = np.maximum(normal, step)
                errors.append(np.linalg.norm(res.com_error))
            elif i >= STALL_AT + stall:
                after = np.maximum(after, step)
        prev, i = q, i + 1
    return normal, after, max(errors)


@pytest.mark.slow
@pytest.mark.parametrize('stall', (30, 50, 100))
def test_after_a_stall_the_arms_and_head_do_not_jump(walk, stall):
    robot = load_robot('nao')
    names = np.array(robot.joint_names)             # the joint_targets order (24)
    upper = np.zeros(len(names), dtype=bool)        # the task's joints, from its reduced mask
    upper[robot.reduced_v[6:] - 6] = robot.upper_body_joints
    assert set(names[upper]) == {'HeadYaw', 'HeadPitch'} | {
        f'{s}{j}' for s in 'LR' for j in ('ShoulderPitch', 'ShoulderRoll', 'ElbowYaw',
                                          'ElbowRoll', 'WristYaw')}
    v_max = np.asarray(robot.model.velocityLimit, dtype=float)[6:]
    legs_bound = float(np.max(v_max[~upper])) * walk.dt          # 0.064 rad
    from walking_mpc.nodes.ik import SPECS      # whole_body_ik's default of the weight
    weight = next(d for name, d, _ in SPECS if name == 'ik.upper_body_posture_weight')
    assert weight > 0.0
    normal, after, com_error = steps_after_a_stall(walk, robot, stall, weight)
    assert np.max(after) <= legs_bound + 1e-9, dict(zip(names, after))
    assert com_error < 1e-4                                        # the CoM is still tracked
    # negative control: without the task the upper body catches up at its own limits
    _, after0, _ = steps_after_a_stall(walk, robot, stall, 0.0)
    assert np.max(after0[upper]) > 2.0 * legs_bound
