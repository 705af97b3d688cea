"""The ``walking-mpc demo`` end to end, as a subprocess on its own DDS domain (slow)."""
import json
import os
import subprocess
import sys

import pytest

from conftest import next_domain_id

pytestmark = [pytest.mark.slow, pytest.mark.ros]


def test_demo_short_run(tmp_path):
    """A 6 s demo writes the bag and the plots and reports steps taken."""
    out = tmp_path / 'demo'
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', MPLBACKEND='Agg')
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env['PYTHONPATH'] = os.pathsep.join([root, env.get('PYTHONPATH', '')])
    code = ('import json, sys; from walking_mpc.tools.demo import run_demo; '
            f's = run_demo({str(out)!r}, "l1", 6.0, 1.2, {next_domain_id()}, '
            'log=lambda *a: None); print("SUMMARY", json.dumps(s, default=str))')
    proc = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                          text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr[-2000:]
    line = next(ln for ln in proc.stdout.splitlines() if ln.startswith('SUMMARY '))
    summary = json.loads(line[len('SUMMARY '):])
    assert summary['steps_taken'] > 0
    assert (out / 'bag' / 'metadata.yaml').is_file()
    for name in ('top_view.png', 'zmp_com_time.png', 'joint_angles.png', 'solve_time.png'):
        assert (out / name).stat().st_size > 10_000, name
    assert summary['deadline_misses']['generator']['ticks'] > 0
