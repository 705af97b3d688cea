# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The QP backends (walking_mpc.qp.solvers) agree with each other on the MPC's problems."""
import numpy as np
import pytest

from walking_mpc.footsteps import straight_plan
from walking_mpc.lipm import integrate
from walking_mpc.mpc import WalkingMpc
from walking_mpc.params import WalkingConfig


@pytest.mark.parametrize('formulation', ['bounded', 'l2', 'l1', 'linf'])
def test_proxsuite_in_the_jerk_variable_matches_daqp(formulation):
    """
    proxsuite (given U as the better-conditioned variable) agrees with daqp to 1e-7.

    Not under a push with fixed feet: once the CoM diverges the QP in U has huge values and
    ProxQP reports it (wrongly) infeasible, a fallback, while DAQP still solves it.
    """
    cfg = WalkingConfig().replace(mpc={'formulation': formulation})
    plan = straight_plan(6, 0.04, cfg.gait, yaw_rate=0.1)
    a = WalkingMpc(cfg, plan)
    b = WalkingMpc(cfg.replace(mpc={'solver': 'proxsuite'}), plan)
    state = np.zeros((3, 2))
    solved = 0
    for k in range(30):
        ra, rb = a.step(state), b.step(state)
        assert ra.report.found
        if rb.report.found:
            solved += 1
            np.testing.assert_allclose(rb.plan.zmp, ra.plan.zmp, atol=1e-7)
        b.timeline = a.timeline.copy()          # same adapted feet for the next tick
        pushed = 4 <= k < 8 and formulation != 'bounded'    # fixed feet would diverge
        state = integrate(state, ra.plan.jerk[0], 0.1,
                          np.array([0.0, 1.0 / cfg.lipm.mass]) if pushed else None)
    assert solved == 30
