# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Packaging: ``colcon build`` of the package in a temporary workspace, then the installed node.

The repository (without VCS and build directories) is copied to ``tmp_path/src/walking_mpc``
and built with ``colcon --log-level debug build``; the debug log must identify the package as
``ros.ament_python`` (colcon-ros silently falls back to plain Python when package.xml does not
parse). The install must hold the console scripts, the ament index marker, package.xml and the
config files; the installed ``lipm_simulator``, run with the install environment from
``install/setup.bash`` on a private domain, must publish ``com_state``.
"""
import os
from pathlib import Path
import shutil
import signal
import subprocess

import pytest

from conftest import spin_until, stop_process

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

pytestmark = [pytest.mark.slow, pytest.mark.ros]

REPO = Path(__file__).resolve().parents[1]
PACKAGE = 'walking_mpc'
CONSOLE_SCRIPTS = ['walking-mpc', 'walking_pattern_generator', 'lipm_simulator',
                   'whole_body_ik', 'bag_recorder', 'mujoco_simulator', 'nao_estimator',
                   'nao_controller']
IGNORE = shutil.ignore_patterns('.git', 'build', 'install', 'log', '__pycache__', '*.egg-info',
                                '.pytest_cache', '.hypothesis')


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Build the package with colcon once per module; return (workspace, build output)."""
    if shutil.which('colcon') is None:
        pytest.skip('colcon is not installed')
    ws = tmp_path_factory.mktemp('colcon_ws')
    shutil.copytree(REPO, ws / 'src' / PACKAGE, ignore=IGNORE)
    result = subprocess.run(
        ['colcon', '--log-level', 'debug', 'build', '--event-handlers', 'console_direct-'],
        cwd=ws, capture_output=True, text=True, timeout=300)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output[-4000:]
    return ws, output


def install_environment(ws: Path) -> dict:
    """Environment after ``source install/setup.bash``, as ``ros2 run`` would see it."""
    out = subprocess.run(['bash', '-c', 'source install/setup.bash && env -0'], cwd=ws,
                         capture_output=True, timeout=60, check=True).stdout
    env = dict(item.split('=', 1) for item in out.decode().split('\0') if '=' in item)
    return env


def test_package_xml_parsed_as_ament_python(workspace):
    _, output = workspace
    assert 'Failed to parse potential ROS package manifest' not in output, output[-4000:]
    assert f"with type 'ros.ament_python' and name '{PACKAGE}'" in output, output[:4000]


def test_install_layout(workspace):
    ws, _ = workspace
    prefix = ws / 'install' / PACKAGE
    for script in CONSOLE_SCRIPTS:
        assert (prefix / 'lib' / PACKAGE / script).is_file(), script
    assert (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / PACKAGE).is_file()
    assert (prefix / 'share' / PACKAGE / 'package.xml').is_file()
    configs = sorted(p.name for p in (prefix / 'share' / PACKAGE / 'config').glob('*.yaml'))
    assert configs == sorted(p.name for p in (REPO / 'config').glob('*.yaml'))
    assert 'lipm_simulator.yaml' in configs and 'walking_mpc.yaml' in configs
    plans = sorted(p.name for p in (prefix / 'share' / PACKAGE / 'config' / 'plans').iterdir())
    assert plans == sorted(p.name for p in (REPO / 'config' / 'plans').iterdir())


def test_installed_plan_files_resolve_from_the_install(workspace):
    """`plan_file: plans/forward.yaml` is found in the install's share, not the source tree."""
    ws, _ = workspace
    out = subprocess.run(
        ['python3', '-c', 'from walking_mpc.params import find_config; '
         'print(find_config("plans/forward.yaml"))'],
        env=install_environment(ws), cwd=ws, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert Path(out.stdout.strip()) == (ws / 'install' / PACKAGE / 'share' / PACKAGE / 'config'
                                        / 'plans' / 'forward.yaml')


def test_ament_index_finds_package(workspace):
    ws, _ = workspace
    env = install_environment(ws)
    assert str(ws / 'install' / PACKAGE) in env.get('AMENT_PREFIX_PATH', '').split(os.pathsep)
    out = subprocess.run(
        ['python3', '-c', 'from ament_index_python.packages import '
         f'get_package_share_directory as g; print(g("{PACKAGE}"))'],
        env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert Path(out.stdout.strip()) == ws / 'install' / PACKAGE / 'share' / PACKAGE


def receive_from_installed(workspace, ros_context, executor, domain_id, executable,
                           config_files, extra_args, msg_type, topic):
    """
    Run an installed executable as ``ros2 run`` does, with ``--ros-args --params-file``.

    :return: the first (at least 3) messages it published on ``topic``; the process is
        stopped and must have exited cleanly, without a traceback.
    """
    from rclpy.node import Node

    ws, _ = workspace
    prefix = ws / 'install' / PACKAGE
    env = install_environment(ws)
    env.update(ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    config = prefix / 'share' / PACKAGE / 'config'
    cmd = [str(prefix / 'lib' / PACKAGE / executable), '--ros-args']
    for name in config_files:
        cmd += ['--params-file', str(config / name)]
    cmd += extra_args
    listener = Node(f'colcon_listener_{executable}', context=ros_context)
    got = []
    listener.create_subscription(msg_type, topic, got.append, 10)
    executor.add_node(listener)
    proc = subprocess.Popen(cmd, env=env, cwd=ws, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        ok = spin_until(executor, lambda: len(got) >= 3 or proc.poll() is not None, 30.0)
        assert ok and proc.poll() is None, f'{executable} exited: {proc.poll()}'
    finally:
        stop_process(proc)
        output = proc.stdout.read() if proc.stdout else ''
        listener.destroy_node()
    assert proc.returncode in (0, -signal.SIGINT), output
    assert 'Traceback' not in output, output
    assert len(got) >= 3
    return got


def test_installed_simulator_publishes(workspace, ros_context, executor, domain_id):
    from nav_msgs.msg import Odometry

    got = receive_from_installed(
        workspace, ros_context, executor, domain_id, 'lipm_simulator',
        ['walking_mpc.yaml', 'lipm_simulator.yaml'],
        ['-p', 'initial_com:=[0.3, -0.1]', '-p', 'period:=0.05'], Odometry, 'com_state')
    pos = got[-1].pose.pose.position
    assert (pos.x, pos.y, pos.z) == pytest.approx((0.3, -0.1, 0.26))
    assert got[-1].header.frame_id == 'world'


def test_installed_generator_publishes_with_params_file(workspace, ros_context, executor,
                                                        domain_id):
    """What `ros2 run walking_mpc walking_pattern_generator --ros-args --params-file` runs."""
    from geometry_msgs.msg import PointStamped

    got = receive_from_installed(
        workspace, ros_context, executor, domain_id, 'walking_pattern_generator',
        ['walking_mpc.yaml', 'walking_pattern_generator.yaml'],
        ['-p', 'mpc.formulation:=l1', '-p', 'wait_for_estimate:=false'],
        PointStamped, 'zmp')
    assert got[-1].header.frame_id == 'world'
    # standing on the default feet at +-5 cm: the ZMP reference stays between them
    assert abs(got[-1].point.y) <= 0.05 + 1e-9
