"""``walking-mpc demo --plant mujoco``: the ROS demo walking NAO in MuJoCo, in lockstep."""
import json
import subprocess
import sys

import pytest

from helpers.process import subprocess_env
from helpers.ros import next_domain_id

pytestmark = [pytest.mark.slow, pytest.mark.ros]


def test_demo_mujoco_walks(tmp_path):
    """
    A 5 s demo on the MuJoCo plant walks steps and the plant does not fall.

    The plant waits for each tick's plan (lockstep), so the result does not depend on the
    CPU load: no wall-clock figure is asserted, and no lockstep wait may time out.
    """
    out = tmp_path / 'demo'
    env = subprocess_env(MPLBACKEND='Agg')
    code = ('import json; from walking_mpc.tools.demo import run_demo; '
            f's = run_demo({str(out)!r}, "l1", 5.0, 1.2, {next_domain_id()}, '
            'log=lambda *a: None, plant="mujoco"); print("SUMMARY", json.dumps(s, default=str))')
    proc = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    line = next(ln for ln in proc.stdout.splitlines() if ln.startswith('SUMMARY '))
    summary = json.loads(line[len('SUMMARY '):])
    assert summary['plant'] == 'mujoco'
    assert summary['plant_fallen'] is False, summary
    assert summary['steps_taken'] >= 4, summary
    assert not summary['diverged'], summary
    assert summary['fallbacks'] == 0, summary
    assert summary['lockstep_timeouts'] == 0, summary
    assert (out / 'bag').exists()
