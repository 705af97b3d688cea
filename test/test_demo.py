# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The ``walking-mpc demo`` end to end, as a subprocess on its own DDS domain (slow)."""
import pytest

from helpers.process import demo_summary

pytestmark = [pytest.mark.slow, pytest.mark.ros]


def test_demo_short_run(tmp_path):
    """
    A 6 s demo writes the bag and the plots, walks, and recovers from the push.

    The push (1.2 N over one single support) must not make the generator report a divergence;
    it moves a foot that lands after it by more than 1 mm, and the later feet are back on
    their references.
    """
    out = tmp_path / 'demo'
    summary = demo_summary(out, 6.0, 1.2, timeout=180)
    assert summary['steps_taken'] > 0
    # the push happened, the walk recovered by repositioning the feet, and came back
    assert summary['push_time'] is not None
    assert not summary['diverged'], summary
    assert summary['fallbacks'] == 0, summary
    assert summary['largest_foot_displacement_m'] > 1e-3, summary
    assert summary['largest_displacement_step_time'] > summary['push_time'], summary
    assert summary['feet_back_on_reference_time'] is not None, summary
    assert (summary['feet_back_on_reference_time']
            > summary['largest_displacement_step_time']), summary
    assert (out / 'bag' / 'metadata.yaml').is_file()
    for name in ('top_view.png', 'zmp_com_time.png', 'joint_angles.png', 'solve_time.png'):
        assert (out / name).stat().st_size > 10_000, name
    assert summary['deadline_misses']['generator']['ticks'] > 0


@pytest.mark.parametrize('fall, steps, back', [(None, 10, 1.8), (3.0, 4, 1.8), (1.5, 2, None)])
def test_demo_summary_counts_steps_until_the_plant_falls(fall, steps, back):
    """Steps landed (and feet back on their references) after the plant fell do not count."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from nav_msgs.msg import Odometry
    from test_plot import _footsteps, _stamp
    from walking_mpc.tools.demo import summarise
    ticks = [0.1 * k for k in range(61)]
    data = {'footsteps/ref': [], 'footsteps/actual': [], 'com': [], '/diagnostics': []}
    for t in ticks:         # step i enters the stance at t = 0.6 (i - 1); step 3 moved by 2 cm
        data['footsteps/ref'].append((t, _footsteps(t, 0.0)))
        data['footsteps/actual'].append((t, _footsteps(t, 0.02)))
        com = Odometry()
        com.header.stamp = _stamp(t)
        data['com'].append((t, com))
        fallen = fall is not None and t >= fall - 1e-9
        diag = DiagnosticArray(status=[DiagnosticStatus(
            name='lipm_simulator: plant', level=DiagnosticStatus.ERROR if fallen else
            DiagnosticStatus.OK)])
        diag.header.stamp = _stamp(t)
        data['/diagnostics'].append((t, diag))
    s = summarise(data, {}, None)
    assert s['plant_fall_time'] == (None if fall is None else pytest.approx(fall))
    assert s['steps_taken'] == steps
    assert s['largest_foot_displacement_m'] == pytest.approx(0.02)
    assert s['feet_back_on_reference_time'] == (None if back is None else pytest.approx(back))
