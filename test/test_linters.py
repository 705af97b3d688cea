# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Static checks: flake8 (ament's 99 columns), pep257, copyright headers, package.xml, no ROS in
the core.

The core is every module of the package outside ``nodes/`` and ``tools/``, found by walking
the source tree, so a new core module is checked without being listed here.
"""
import importlib.util
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from helpers.package import package_modules
from helpers.process import REPO as ROOT

ROS_LAYERS = ('walking_mpc.nodes', 'walking_mpc.tools')


def core_modules() -> list[str]:
    """Every module of walking_mpc except ``nodes`` and ``tools`` and what is below them."""
    return list(package_modules(exclude=ROS_LAYERS))


def _headers():
    spec = importlib.util.spec_from_file_location('add_headers', ROOT / '.ci' / 'add_headers.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.linter
def test_flake8():
    proc = subprocess.run([sys.executable, '-m', 'flake8', 'walking_mpc', 'test', 'setup.py',
                           '.ci'], cwd=ROOT, capture_output=True, text=True)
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


def test_core_module_list_is_walked_from_the_package():
    core = core_modules()
    assert {'walking_mpc', 'walking_mpc.lipm', 'walking_mpc.mpc', 'walking_mpc.qp.problem',
            'walking_mpc.qp.solvers', 'walking_mpc.geometry', 'walking_mpc.ik.com_plan',
            'walking_mpc.ik.demo', 'walking_mpc.physics.walk', 'walking_mpc.cli'} <= set(core)
    assert not [m for m in core if m.startswith(ROS_LAYERS)]
    every = package_modules()
    assert 'walking_mpc.nodes.ros_params' in every and 'walking_mpc.tools.recorder' in every
    assert len(every) > len(core)


@pytest.mark.linter
def test_core_imports_no_ros():
    code = ('import sys\n' + ''.join(f'import {m}\n' for m in core_modules()) +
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


def test_add_headers_inserts_after_the_shebang_once():
    headers = _headers()
    text = '#!/usr/bin/env python3\n"""Doc."""\nx = 1\n'
    new = headers.add_header(text)
    assert new == '#!/usr/bin/env python3\n' + headers.HEADER + '"""Doc."""\nx = 1\n'
    assert headers.has_header(new) and not headers.has_header(text)
    assert headers.add_header(new) == new
    assert headers.add_header('x = 1\n') == headers.HEADER + 'x = 1\n'
    assert not headers.has_header('"""Doc."""\n' + headers.HEADER)   # not at the top
    assert not headers.has_header('# Copyright 2026 someone\n# SPDX-License-Identifier: MIT\n')
