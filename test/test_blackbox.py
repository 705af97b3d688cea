# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Black box: the installed generator and simulator as processes, a relay that corrupts estimates.

The full table (20 fault-free fresh starts and every fault of ``FAULTS``) is
``walking-mpc blackbox`` (docs/robustness.md); here a fresh start and one plausible-looking
wrong estimate (3 cm off for one generator period) must keep the walk and be reported.
"""
import pytest

pytestmark = [pytest.mark.ros, pytest.mark.slow]


@pytest.mark.parametrize('case', ['none', 'com_off_3cm', 'future_com'])
def test_installed_nodes_keep_walking_through_a_faulty_estimator(case, tmp_path):
    from walking_mpc.tools.blackbox import FAULTS, run_case
    row = run_case(case, FAULTS[case], str(tmp_path))
    assert not row['crashed'] and not row['hung'], row
    assert not row['lost'], row
    assert row['exit_codes'] == [0, 0], row
    if case != 'none':
        assert row['clear_error'], row      # the generator said so on /diagnostics
