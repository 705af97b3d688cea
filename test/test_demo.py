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
