"""The ``walking-mpc demo`` end to end, as a subprocess on its own DDS domain (slow)."""
import json
import subprocess
import sys

import pytest

from helpers.process import subprocess_env
from helpers.ros import next_domain_id

pytestmark = [pytest.mark.slow, pytest.mark.ros]


def test_demo_short_run(tmp_path):
    """
    A 6 s demo writes the bag and the plots, walks, and recovers from the push.

    The push (1.2 N over one single support) must not make the generator report a divergence;
    it moves a foot that lands after it by more than 1 mm, and the later feet are back on
    their references.
    """
    out = tmp_path / 'demo'
    env = subprocess_env(MPLBACKEND='Agg')
    code = ('import json, sys; from walking_mpc.tools.demo import run_demo; '
            f's = run_demo({str(out)!r}, "l1", 6.0, 1.2, {next_domain_id()}, '
            'log=lambda *a: None); print("SUMMARY", json.dumps(s, default=str))')
    proc = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                          text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr[-2000:]
    line = next(ln for ln in proc.stdout.splitlines() if ln.startswith('SUMMARY '))
    summary = json.loads(line[len('SUMMARY '):])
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
