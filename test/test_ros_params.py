# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Tests of walking_mpc.nodes.ros_params (declaration, read-back, on-set validation) and of
walking_mpc.tools.param_docs (the README tables); the package has no import cycle.

Every group field is declared on a node in a private context; overrides come in through
``parameter_overrides``; out-of-range overrides raise; a bad ``set_parameters`` is refused by
the dataclass validation with ``successful=False``.
"""
import ast
import os
from pathlib import Path

import pytest

from helpers.package import package_modules
from helpers.ros import declare_config, read_config

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[1]
RCLPY_PARAMETERS = {'use_sim_time', 'start_type_description_service'}   # every node's


def _node(ctx, overrides=None, name='params_probe'):
    from rclpy.node import Node
    return Node(name, context=ctx, parameter_overrides=overrides or [])


def test_declare_all_groups_types_and_descriptors(ros_context):
    from rcl_interfaces.msg import ParameterType
    from walking_mpc.params import WalkingConfig

    node = _node(ros_context)
    try:
        names = declare_config(node)
        assert names == list(WalkingConfig().flat())
        described = {d.name: d for d in node.describe_parameters(names)}
        assert described['mpc.alpha'].type == ParameterType.PARAMETER_DOUBLE
        assert described['mpc.horizon_steps'].type == ParameterType.PARAMETER_INTEGER
        assert described['mpc.horizon_steps'].read_only
        assert described['mpc.horizon_steps'].integer_range[0].from_value == 2
        assert described['mpc.formulation'].type == ParameterType.PARAMETER_STRING
        assert described['mpc.zmp_bounds'].type == ParameterType.PARAMETER_DOUBLE_ARRAY
        assert described['mpc.theta_profile'].type == ParameterType.PARAMETER_DOUBLE_ARRAY
        assert described['lipm.gravity'].read_only
        assert '[m/s^2]' in described['lipm.gravity'].description
        fpr = described['lipm.com_height'].floating_point_range[0]
        assert (fpr.from_value, fpr.to_value) == (0.01, 5.0)
        assert read_config(node) == WalkingConfig()
        assert list(node.get_parameter('mpc.theta_profile').value) == []
    finally:
        node.destroy_node()


def test_overrides_read_back(ros_context):
    from rclpy.parameter import Parameter

    overrides = [Parameter('mpc.alpha', value=10.0),
                 Parameter('mpc.horizon_steps', value=20),
                 Parameter('mpc.theta_profile', value=[0.3, 0.6]),
                 Parameter('mpc.formulation', value='l1')]
    node = _node(ros_context, overrides)
    try:
        declare_config(node)
        cfg = read_config(node)
        assert cfg.mpc.alpha == 10.0
        assert cfg.mpc.horizon_steps == 20
        assert cfg.mpc.theta_profile == (0.3, 0.6)
        assert cfg.mpc.formulation == 'l1'
    finally:
        node.destroy_node()


@pytest.mark.parametrize('name, value', [
    ('mpc.alpha', -1.0),
    ('mpc.horizon_steps', 1),
    ('lipm.com_height', 10.0),
])
def test_out_of_range_override_raises(ros_context, name, value):
    from rclpy.exceptions import InvalidParameterValueException
    from rclpy.parameter import Parameter

    node = _node(ros_context, [Parameter(name, value=value)])
    try:
        with pytest.raises(InvalidParameterValueException):
            declare_config(node)
    finally:
        node.destroy_node()


def test_invalid_string_choice_raises_config_error_on_read(ros_context):
    from rclpy.parameter import Parameter
    from walking_mpc.exceptions import ConfigError

    node = _node(ros_context, [Parameter('mpc.solver', value='nope')])
    try:
        declare_config(node)
        with pytest.raises(ConfigError):
            read_config(node)
    finally:
        node.destroy_node()


@pytest.mark.parametrize('name, value, ok', [
    ('mpc.alpha', 10.0, True),
    ('mpc.gamma', 0.0, False),                          # strictly positive: not a range rule
    ('mpc.formulation', 'qp', False),                   # choices
    ('mpc.zmp_bounds', [0.04, 0.015, 0.02, 0.9], False),  # element out of range
    ('mpc.ds_margin', 0.05, False),                     # cross-field rule
    ('gait.single_support_duration', 0.45, False),      # cross-group: multiple of T
    ('mpc.theta_profile', [0.5], True),
    ('penalty.l1_directions', [1.0, 0.0, 0.0, 1.0], False),
])
def test_on_set_callback_validates(ros_context, name, value, ok):
    from rclpy.parameter import Parameter
    from walking_mpc.nodes import ros_params

    node = _node(ros_context)
    seen = []
    try:
        declare_config(node)
        node.add_on_set_parameters_callback(
            ros_params.make_on_set_parameters_callback(node, on_change=seen.append))
        result = node.set_parameters([Parameter(name, value=value)])[0]
        assert result.successful == ok, result.reason
        if ok:
            assert len(seen) == 1
            group, _, field = name.partition('.')
            got = getattr(getattr(seen[0], group), field)
            assert got == (tuple(value) if isinstance(value, list) else value)
        else:
            assert name.split('.')[1] in result.reason or 'refused' in result.reason
            assert not seen
    finally:
        node.destroy_node()


def test_read_only_refused(ros_context):
    from rclpy.parameter import Parameter

    node = _node(ros_context)
    try:
        declare_config(node)
        result = node.set_parameters([Parameter('mpc.horizon_steps', value=20)])[0]
        assert not result.successful
    finally:
        node.destroy_node()


def test_parameter_table_has_every_field():
    from walking_mpc.params import WalkingConfig
    from walking_mpc.tools import param_docs

    table = param_docs.render_parameter_table()
    rows = [line for line in table.splitlines() if line.startswith('| `')]
    assert len(rows) == len(WalkingConfig().flat())
    assert all(len(r.split(' | ')) == 7 for r in rows)
    assert '| `mpc.horizon_steps` | integer | `15` |  | [2, 200] | yes |' in table
    assert '| `mpc.theta_profile` | double[] | `[]` |' in table


def test_update_readme_regenerates_marked_tables():
    from walking_mpc.tools import param_docs

    text = ('# x\n<!-- BEGIN PARAMETERS lipm_simulator -->\nstale\n'
            '<!-- END PARAMETERS lipm_simulator -->\ntail\n')
    new = param_docs.update_readme(text)
    assert 'stale' not in new and '| `push_duration` | double | `0.1` | s |' in new
    assert '| `lipm.mass` |' in new and new.endswith('tail\n')
    assert param_docs.update_readme(new) == new
    assert param_docs.update_readme('no markers\n') == 'no markers\n'
    with pytest.raises(ValueError, match='no matching'):
        param_docs.update_readme('<!-- BEGIN PARAMETERS lipm_simulator -->\nstale\n')
    with pytest.raises(ValueError, match='no parameter table'):
        param_docs.update_readme('<!-- BEGIN PARAMETERS nobody -->\n'
                                 '<!-- END PARAMETERS nobody -->\n')


def test_generator_table_lists_node_and_core_parameters():
    """Moved from test_node_generator: the table now comes from tools.param_docs."""
    from walking_mpc.tools.param_docs import render_node_table

    table = render_node_table('walking_pattern_generator')
    for name in ('`state_timeout`', '`plan_file`', '`mpc.formulation`', '`gait.frame_id`'):
        assert name in table
    assert '| `mpc.horizon_steps` | integer | `15` |' in table


def test_node_tables_render_what_each_node_declares(ros_context, tmp_path):
    """Each README table lists exactly the parameters its node declares, once each."""
    from walking_mpc.nodes.ik import WholeBodyIkNode
    from walking_mpc.nodes.mujoco_simulator import MujocoSimulator
    from walking_mpc.nodes.pattern_generator import PatternGenerator
    from walking_mpc.nodes.simulator import LipmSimulator
    from walking_mpc.tools import param_docs
    from walking_mpc.tools.recorder import BagRecorder

    factories = [PatternGenerator, LipmSimulator, WholeBodyIkNode, MujocoSimulator,
                 lambda context: BagRecorder(tmp_path / 'bag', {}, context=context)]
    names = set()
    for factory in factories:
        node = factory(context=ros_context)
        try:
            names.add(node.get_name())
            declared = set(node.list_parameters([], 0).names) - RCLPY_PARAMETERS
            table = param_docs.render_node_table(node.get_name())
            rows = [line.split('`')[1] for line in table.splitlines() if line.startswith('| `')]
            assert len(rows) == len(set(rows)) and set(rows) == declared, node.get_name()
        finally:
            node.destroy_node()
    assert set(param_docs.NODE_SPECS) == names


def test_param_docs_check_and_update_readme(tmp_path, capsys):
    from walking_mpc.tools import param_docs

    readme = tmp_path / 'README.md'
    readme.write_text('<!-- BEGIN PARAMETERS whole_body_ik -->\nstale\n'
                      '<!-- END PARAMETERS whole_body_ik -->\n', encoding='utf-8')
    assert param_docs.main(['--check', str(readme)]) == 1
    assert 'stale' in readme.read_text(encoding='utf-8')
    assert param_docs.main(['--update-readme', str(readme)]) == 0
    assert '| `ik.' in readme.read_text(encoding='utf-8')
    assert param_docs.main(['--check', str(readme)]) == 0
    capsys.readouterr()
    assert param_docs.main(['--node', 'lipm_simulator']) == 0
    assert capsys.readouterr().out == param_docs.render_node_table('lipm_simulator')
    assert param_docs.main(['lipm']) == 0
    assert '| `lipm.gravity` |' in capsys.readouterr().out


def test_readme_parameter_tables_in_sync():
    """README tables between the markers must equal the rendering from the dataclasses."""
    from walking_mpc.tools import param_docs

    text = (ROOT / 'README.md').read_text(encoding='utf-8')
    assert text.count('<!-- BEGIN PARAMETERS') == len(param_docs.NODE_SPECS)
    assert param_docs.update_readme(text) == text, (
        'README parameter tables are stale: run '
        'python3 -m walking_mpc.tools.param_docs --update-readme README.md')


# ------------------------------------------------------------------------- import graph
def import_graph(lazy: bool = False) -> dict[str, set[str]]:
    """
    Imports between the modules of walking_mpc, read with ``ast`` (nothing runs).

    Without ``lazy``, only the imports that run at import time (the module body's, not those
    inside functions nor under ``if TYPE_CHECKING``); with ``lazy``, every import statement.
    ``from pkg import mod`` is an edge to ``pkg.mod`` when that is a module, to ``pkg``
    otherwise. The implicit import
    of a module's parent package is no edge: Python runs the parent's ``__init__`` first, so a
    package importing its own submodules forms no cycle.
    """
    paths = package_modules()
    modules = set(paths)
    graph = {}
    for name, path in paths.items():
        package = name if path.name == '__init__.py' else name.rpartition('.')[0]
        edges = set()
        tree = ast.parse(path.read_text(encoding='utf-8'))
        statements = (n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom)))
        for node in statements if lazy else _top_level(tree):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                base = node.module or ''
                if node.level:
                    parts = package.split('.')
                    parent = '.'.join(parts[:len(parts) - node.level + 1])
                    base = f'{parent}.{base}' if base else parent
                targets = [f'{base}.{a.name}' if f'{base}.{a.name}' in modules else base
                           for a in node.names]
            for target in targets:
                while target and target not in modules:    # 'walking_mpc.x.Name' -> module
                    target = target.rpartition('.')[0]
                if target:
                    edges.add(target)
        edges.discard(name)
        graph[name] = edges
    return graph


def _top_level(tree: ast.Module):
    """The import statements run at import time: module body, try/except, non-typing ifs."""
    stack = list(tree.body)
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        elif isinstance(node, ast.Try):
            stack.extend(node.body + node.orelse + node.finalbody
                         + [n for h in node.handlers for n in h.body])
        elif isinstance(node, ast.If) and 'TYPE_CHECKING' not in ast.unparse(node.test):
            stack.extend(node.body + node.orelse)


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """Return one import cycle of ``graph`` (depth-first search), or None."""
    state, path = {}, []

    def visit(name):
        state[name] = 'open'
        path.append(name)
        for dep in sorted(graph.get(name, ())):
            if state.get(dep) == 'open':
                return path[path.index(dep):] + [dep]
            if dep not in state:
                cycle = visit(dep)
                if cycle:
                    return cycle
        state[name] = 'done'
        path.pop()
        return None

    for name in sorted(graph):
        if name not in state:
            cycle = visit(name)
            if cycle:
                return cycle
    return None


def test_find_cycle_finds_a_cycle():
    assert find_cycle({'a': {'b'}, 'b': {'c'}, 'c': {'a'}, 'd': {'a'}}) == ['a', 'b', 'c', 'a']
    assert find_cycle({'a': {'b'}, 'b': {'c'}, 'c': set()}) is None


@pytest.mark.linter
@pytest.mark.parametrize('lazy', [False, True], ids=['top-level', 'with-lazy-imports'])
def test_package_has_no_import_cycle(lazy):
    """No import cycle, not even through an import inside a function (REVIEW 1.2)."""
    graph = import_graph(lazy)
    assert {'walking_mpc.mpc', 'walking_mpc.nodes.ros_params', 'walking_mpc.tools.param_docs',
            'walking_mpc.qp.problem', 'walking_mpc.physics.walk'} <= set(graph)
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
