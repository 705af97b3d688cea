# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The package's executables as subprocesses of a test: environment, start, output, stop.

A subprocess imports this checkout's ``walking_mpc`` (``PYTHONPATH`` first), runs on the
test's private DDS domain and discovers only this machine.
"""
import os
from pathlib import Path
import signal
import subprocess
import sys

REPO = Path(__file__).resolve().parents[2]


def subprocess_env(domain_id: int | None = None, **extra: str) -> dict:
    """
    Environment of a subprocess: this checkout first on ``PYTHONPATH``, DDS on this machine.

    :param domain_id: ``ROS_DOMAIN_ID`` to set (the test's private domain); None leaves it.
    :param extra: Further variables (``PYTHONHASHSEED='0'``, ``PYTHONUNBUFFERED='1'``).
    :return: A copy of ``os.environ`` with these set.
    """
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONPATH=os.pathsep.join([str(REPO), os.environ.get('PYTHONPATH', '')]))
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(domain_id)
    env.update(extra)
    return env


def start_module(module: str, domain_id: int, *args: str, **popen) -> subprocess.Popen:
    """
    Start ``python -m walking_mpc.<module> args`` with stdout and stderr captured together.

    :param module: Module under ``walking_mpc`` (``nodes.simulator``, ``tools.recorder``).
    :param domain_id: The test's DDS domain.
    :param popen: Further ``subprocess.Popen`` arguments (``preexec_fn``).
    :return: The process, text mode, unbuffered Python output.
    """
    return subprocess.Popen([sys.executable, '-m', f'walking_mpc.{module}', *args],
                            env=subprocess_env(domain_id, PYTHONUNBUFFERED='1'), cwd=REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **popen)


def output_of(proc: subprocess.Popen) -> str:
    """Return what a finished process printed (empty if its output was not captured)."""
    return proc.stdout.read() if proc.stdout else ''


def stop_process(proc: subprocess.Popen) -> None:
    """Stop a node started as a subprocess: SIGINT (its clean shutdown), then kill after 10 s."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)


def bag_count(bag: Path) -> int:
    """Messages in the bag's last checkpoint (its metadata.yaml), -1 before the first."""
    import yaml
    try:
        meta = yaml.safe_load((bag / 'metadata.yaml').read_text())
    except (OSError, yaml.YAMLError):
        return -1
    return meta['rosbag2_bagfile_information']['message_count']


def demo_summary(out: Path, duration: float, push: float, timeout: float, **options) -> dict:
    """
    Run ``walking_mpc.tools.demo.run_demo`` (l1) in a subprocess on a fresh domain; its summary.

    :param out: Output directory of the demo.
    :param duration: Walk duration [s].
    :param push: Push force [N].
    :param timeout: Wall-time limit of the subprocess [s].
    :param options: Further ``run_demo`` keywords (``plant='mujoco'``), as Python literals.
    :return: The summary dictionary the demo returned (JSON round trip).
    """
    import json

    from helpers.ros import next_domain_id
    extra = ''.join(f', {k}={v!r}' for k, v in options.items())
    code = ('import json; from walking_mpc.tools.demo import run_demo; '
            f's = run_demo({str(out)!r}, "l1", {duration!r}, {push!r}, {next_domain_id()}, '
            f'log=lambda *a: None{extra}); print("SUMMARY", json.dumps(s, default=str))')
    proc = subprocess.run([sys.executable, '-c', code], env=subprocess_env(MPLBACKEND='Agg'),
                          capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-2000:]
    line = next(ln for ln in proc.stdout.splitlines() if ln.startswith('SUMMARY '))
    return json.loads(line[len('SUMMARY '):])
