# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Tests of walking_mpc.tools.param_docs: the README parameter tables.

Each node's table lists exactly what the node declares; the README's marked tables equal the
rendering; ``--check`` and ``--update-readme`` behave.
"""
import os
from pathlib import Path

import pytest

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

ROOT = Path(__file__).resolve().parents[1]
RCLPY_PARAMETERS = {'use_sim_time', 'start_type_description_service'}   # every node's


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


@pytest.mark.ros
def test_node_tables_render_what_each_node_declares(ros_context, tmp_path, nao_types):
    """Each README table lists exactly the parameters its node declares, once each."""
    from walking_mpc.nodes.ik import WholeBodyIkNode
    from walking_mpc.nodes.mujoco_simulator import MujocoSimulator
    from walking_mpc.nodes.nao_controller import NaoController
    from walking_mpc.nodes.nao_estimator import NaoEstimator
    from walking_mpc.nodes.pattern_generator import PatternGenerator
    from walking_mpc.nodes.simulator import LipmSimulator
    from walking_mpc.tools import param_docs
    from walking_mpc.tools.recorder import BagRecorder

    factories = [PatternGenerator, LipmSimulator, WholeBodyIkNode, MujocoSimulator,
                 NaoEstimator, NaoController,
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
