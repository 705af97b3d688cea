# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The recorded reference walks are reproduced to 1e-9 m (issue 15: speed work keeps results)."""
import os

import numpy as np
import pytest

from make_reference_walks import WALKS, run_walk

DATA = os.path.join(os.path.dirname(__file__), 'data', 'reference_walks.npz')
TOL = 1e-9   # [m]
# ProxQP's last bits depend on memory layout (measured: 1.0e-9 m between two processes on the
# same code, see test_determinism.py); it stops at eps_abs = 1e-9 in the jerk variable
TOL_PROXSUITE = 1e-7   # [m]


@pytest.fixture(scope='module')
def reference():
    with np.load(DATA) as data:
        return {key: data[key] for key in data.files}


@pytest.mark.parametrize('name', list(WALKS))
def test_walk_reproduces_the_recorded_zmp_com_and_footsteps(reference, name):
    walk = run_walk(name)
    for key in ('zmp', 'com', 'feet'):
        ref = reference[f'{name}/{key}']
        assert walk[key].shape == ref.shape, key
        assert np.array_equal(np.isnan(walk[key]), np.isnan(ref)), key
        err = float(np.nanmax(np.abs(walk[key] - ref)))
        tol = TOL_PROXSUITE if WALKS[name][1] == 'proxsuite' else TOL
        assert err <= tol, (name, key, err)


def test_the_pushed_walks_move_a_foot_and_the_fixed_feet_ones_do_not(reference):
    for name, (formulation, *_) in WALKS.items():
        moved = float(reference[f'{name}/moved'])
        if formulation in ('l1', 'linf', 'l2'):
            assert moved > 1e-4, name
        else:
            assert moved == 0.0, name
