# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The closed loop under late and skipped generator ticks, on a simulated clock (no wall time)."""
import pytest

pytestmark = pytest.mark.ros


@pytest.fixture(scope='module')
def ctx():
    import random

    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=random.randint(1, 230))
    yield context
    rclpy.try_shutdown(context=context)


def test_late_and_skipped_ticks_keep_the_pushed_walk(ctx):
    from walking_mpc.tools.jitter import run_once
    # ticks up to 80 ms late and 10 % of the periods skipped, pushed: the robot walks on
    row = run_once(ctx, 0.08, 0.10, True, seed=2)
    assert row['skipped'] > 5 and row['max_lateness_ms'] > 50.0
    assert row['skipped_samples'] > 0          # the timeline advanced over the skipped periods
    assert row['steps'] >= 20 and not row['fallen'] and not row['diverged'], row
    assert row['walked']


def test_the_same_faults_without_the_clock_rules_lose_the_walk(ctx):
    """Negative control: planning late ticks for their own sample only (lead_lateness 1)."""
    from walking_mpc.tools.jitter import run_once
    rows = [run_once(ctx, 0.099, 0.0, True, seed=s, lead_lateness=1.0) for s in (1, 3)]
    assert not all(r['walked'] for r in rows), rows
    assert any(r['fallen'] or r['diverged'] for r in rows)
