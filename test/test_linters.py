# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Static checks: flake8 (ament's 99 columns), pep257, copyright headers, package.xml, no ROS in
the core, no import cycle.

The core is every module of the package outside ``nodes/`` and ``tools/``, found by walking
the source tree, so a new core module is checked without being listed here. The import graph
is read from the sources with ``ast``.
"""
import ast
import importlib.util
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from helpers.package import find_cycle, import_graph, package_modules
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
    assert {'walking_mpc', 'walking_mpc.lipm', 'walking_mpc.mpc', 'walking_mpc.qp.objective',
            'walking_mpc.qp.solvers', 'walking_mpc.geometry', 'walking_mpc.ik.com_plan',
            'walking_mpc.generator', 'walking_mpc.physics.walk', 'walking_mpc.cli'} <= set(core)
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
    """ament_pep257's checks (pydocstyle with ament's ignore list), also on the test helpers."""
    ignore = 'D100,D101,D102,D103,D104,D105,D106,D107,D203,D212,D404'
    proc = subprocess.run([sys.executable, '-m', 'pydocstyle', f'--ignore={ignore}',
                           'walking_mpc', 'test/helpers', '.ci'], cwd=ROOT, capture_output=True,
                          text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.linter
def test_copyright():
    """Every source file opens with the copyright and SPDX lines (``.ci/add_headers.py``)."""
    headers = _headers()
    files = headers.sources()
    assert ROOT / 'walking_mpc' / 'mpc.py' in files and ROOT / 'setup.py' in files
    assert (ROOT / 'test' / 'helpers' / 'ros.py') in files
    missing = [str(p.relative_to(ROOT)) for p in files
               if not headers.has_header(p.read_text(encoding='utf-8'))]
    assert not missing, ('no copyright header (run python3 .ci/add_headers.py): '
                         + ', '.join(missing))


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


def test_find_cycle_finds_a_cycle():
    assert find_cycle({'a': {'b'}, 'b': {'c'}, 'c': {'a'}, 'd': {'a'}}) == ['a', 'b', 'c', 'a']
    assert find_cycle({'a': {'b'}, 'b': {'c'}, 'c': set()}) is None


@pytest.mark.linter
@pytest.mark.parametrize('lazy', [False, True], ids=['top-level', 'with-lazy-imports'])
def test_package_has_no_import_cycle(lazy):
    """No import cycle, not even through an import inside a function (REVIEW 1.2)."""
    graph = import_graph(lazy)
    assert {'walking_mpc.mpc', 'walking_mpc.nodes.ros_params', 'walking_mpc.tools.param_docs',
            'walking_mpc.qp.objective', 'walking_mpc.physics.walk'} <= set(graph)
    assert 'walking_mpc.nodes.ros_params' in graph['walking_mpc.nodes.pattern_generator']
    assert 'walking_mpc.params' in graph['walking_mpc']
    cycle = find_cycle(graph)
    assert cycle is None, ' -> '.join(cycle)


@pytest.mark.linter
def test_ros_params_imports_no_node_module_even_lazily():
    """The runtime parameter module imports no node or tool module, not even in a function."""
    path = package_modules()['walking_mpc.nodes.ros_params']
    imported = set()
    for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
        if isinstance(node, ast.Import):
            imported.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ''
            imported.update(f'{base}.{a.name}' for a in node.names)
            imported.add(base)
    walking = {m for m in imported if m.startswith('walking_mpc')}
    assert walking == {'walking_mpc.exceptions', 'walking_mpc.exceptions.ConfigError',
                       'walking_mpc.params', 'walking_mpc.params.field_metadata',
                       'walking_mpc.params.WalkingConfig'}, walking


def _code_lines(path) -> int:
    """Lines of code: not blank, not a comment, not inside a docstring (found by ast)."""
    text = path.read_text(encoding='utf-8')
    docs = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            first = node.body[0] if node.body else None
            if (isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
                    and isinstance(first.value.value, str)):
                docs.update(range(first.lineno, first.end_lineno + 1))
    return sum(1 for i, line in enumerate(text.splitlines(), 1)
               if line.strip() and not line.strip().startswith('#') and i not in docs)


def test_code_lines_skip_docstrings_comments_and_blank_lines(tmp_path):
    path = tmp_path / 'm.py'
    path.write_text('"""Doc\n\nmore."""\nx = 1  # a\n\n# c\ndef f():\n    """D."""\n'
                    '    return """not a docstring"""\n', encoding='utf-8')
    assert _code_lines(path) == 3


@pytest.mark.linter
def test_the_generator_node_is_wiring_and_its_core_is_sized():
    """Issue 22: the generator node <= 300 lines of code, the modules it drives <= 400."""
    package = ROOT / 'walking_mpc'
    assert _code_lines(package / 'nodes' / 'pattern_generator.py') <= 300
    for name in ('generator.py', 'generator_params.py', 'verdicts.py', 'commands.py'):
        assert _code_lines(package / name) <= 400, name
