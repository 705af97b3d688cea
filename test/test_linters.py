"""Static checks: flake8 (ament's 99 columns), package.xml well-formed, no ROS in the core."""
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CORE = ['walking_mpc', 'walking_mpc.lipm', 'walking_mpc.params', 'walking_mpc.footsteps',
        'walking_mpc.window', 'walking_mpc.velocity', 'walking_mpc.mpc',
        'walking_mpc.qp.formulations', 'walking_mpc.qp.solvers', 'walking_mpc.supports',
        'walking_mpc.result', 'walking_mpc.simulation', 'walking_mpc.cli',
        'walking_mpc.ik.model', 'walking_mpc.ik.solver', 'walking_mpc.ik.swing',
        'walking_mpc.ik.zmp', 'walking_mpc.physics.walk', 'walking_mpc.physics.report']


@pytest.mark.linter
def test_flake8():
    proc = subprocess.run([sys.executable, '-m', 'flake8', 'walking_mpc', 'test', 'setup.py'],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.linter
def test_package_xml_is_format_3_with_dependencies():
    root = ET.parse(ROOT / 'package.xml').getroot()
    assert root.tag == 'package' and root.get('format') == '3'
    assert root.findtext('name') == 'walking_mpc'
    deps = {e.text for e in root.findall('exec_depend')}
    assert {'rclpy', 'geometry_msgs', 'nav_msgs', 'trajectory_msgs', 'pinocchio',
            'proxsuite', 'python3-numpy', 'python3-scipy'} <= deps
    assert root.find('export/build_type').text == 'ament_python'


@pytest.mark.linter
def test_core_imports_no_ros():
    code = ('import sys\n' + ''.join(f'import {m}\n' for m in CORE) +
            "bad = [m for m in sys.modules if m.split('.')[0] in ('rclpy', 'rosbags') or "
            "m.endswith('_msgs') or '_msgs.' in m]\n"
            'print(bad)\nsys.exit(1 if bad else 0)\n')
    proc = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.linter
def test_pep257():
    """ament_pep257's checks (pydocstyle with ament's ignore list)."""
    ignore = 'D100,D101,D102,D103,D104,D105,D106,D107,D203,D212,D404'
    proc = subprocess.run([sys.executable, '-m', 'pydocstyle', f'--ignore={ignore}',
                           'walking_mpc'], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
