# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The ``walking-mpc`` command: errors are one line and an exit status, never a traceback."""
import subprocess
import sys

from walking_mpc.cli import main


def test_an_unwritable_output_path_is_one_line_and_exit_1(capsys, tmp_path):
    bad = tmp_path / 'no' / 'such' / 'dir' / 'sim.json'
    assert main(['simulate', '--steps', '2', '--json', str(bad)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f'walking-mpc simulate: error: [Errno 2] No such file or directory: '
                   f"'{bad}'"]


def test_the_demo_with_a_bad_output_folder_exits_1_without_a_traceback(tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('not a folder')
    proc = subprocess.run([sys.executable, '-m', 'walking_mpc.cli', 'demo', '-o',
                           str(blocker / 'out'), '--duration', '1', '--quiet'],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1
    assert 'Traceback' not in proc.stderr and 'walking-mpc demo: error:' in proc.stderr
