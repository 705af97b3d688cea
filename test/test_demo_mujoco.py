# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""``walking-mpc demo --plant mujoco``: the ROS demo walking NAO in MuJoCo, in lockstep."""
import pytest

from helpers.process import demo_summary

pytestmark = [pytest.mark.slow, pytest.mark.ros]


def test_demo_mujoco_walks(tmp_path):
    """
    A 5 s demo on the MuJoCo plant walks steps and the plant does not fall.

    The plant waits for each tick's plan (lockstep), so the result does not depend on the
    CPU load: no wall-clock figure is asserted, and no lockstep wait may time out.
    """
    out = tmp_path / 'demo'
    summary = demo_summary(out, 5.0, 1.2, timeout=120, plant='mujoco')
    assert summary['plant'] == 'mujoco'
    assert summary['plant_fallen'] is False, summary
    assert summary['steps_taken'] >= 4, summary
    assert not summary['diverged'], summary
    assert summary['fallbacks'] == 0, summary
    assert summary['lockstep_timeouts'] == 0, summary
    assert (out / 'bag').exists()
