# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The README's topic tables match the topics each node really creates (name, type, direction).

A node's topic table is the last one before its parameter table marker. A direction cell may
name a boolean parameter: ``in (`controller` only)`` (the topic exists only with it true),
``in (out with `controller`)`` (the direction it then has).
"""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
IGNORED = {'parameter_events', 'rosout'}
ROW = re.compile(r'^\| `([^`]+)` \| ([\w/]+)[^|]*\| ((?:in|out)\b[^|]*)\|', re.M)


def readme_topics(node_name, options=frozenset()):
    """``{topic: (type, direction)}`` of the node's README table, with ``options`` true."""
    text = (ROOT / 'README.md').read_text(encoding='utf-8')
    before = text.split(f'<!-- BEGIN PARAMETERS {node_name} -->', 1)[0]
    table = before.rsplit('| topic | type | direction |', 1)[1].split('\n\n', 1)[0]
    rows = {}
    for m in ROW.finditer(table):
        direction, _, condition = m.group(3).strip().partition(' ')
        only = re.search(r'`(\w+)` only', condition)
        if only and only.group(1) not in options:
            continue
        swap = re.search(r'(in|out) with `(\w+)`', condition)
        if swap and swap.group(2) in options:
            direction = swap.group(1)
        rows[m.group(1).lstrip('/')] = (m.group(2), direction)
    return rows


def node_topics(node):
    out = {}
    for pub in node.publishers:
        out[pub.topic_name.lstrip('/')] = (_type(pub.msg_type), 'out')
    for sub in node.subscriptions:
        out[sub.topic_name.lstrip('/')] = (_type(sub.msg_type), 'in')
    return {k: v for k, v in out.items() if k not in IGNORED}


def _type(msg_type):
    module = msg_type.__module__.split('.')[0]
    return f'{module}/{msg_type.__name__}'


@pytest.mark.parametrize('name, options', [
    ('walking_pattern_generator', ()), ('lipm_simulator', ()), ('whole_body_ik', ()),
    ('mujoco_simulator', ()), ('mujoco_simulator', ('controller',))])
def test_readme_topic_table_matches_node(name, options, ros_context, nao_types):
    from rclpy.parameter import Parameter
    if name == 'walking_pattern_generator':
        from walking_mpc.nodes.pattern_generator import PatternGenerator as Cls
    elif name == 'lipm_simulator':
        from walking_mpc.nodes.simulator import LipmSimulator as Cls
    elif name == 'mujoco_simulator':
        from walking_mpc.nodes.mujoco_simulator import MujocoSimulator as Cls
    else:
        from walking_mpc.nodes.ik import WholeBodyIkNode as Cls
    node = Cls(context=ros_context,
               parameter_overrides=[Parameter(option, value=True) for option in options])
    try:
        assert node_topics(node) == readme_topics(name, frozenset(options))
    finally:
        node.destroy_node()


def test_readme_topic_rows_read_their_conditions():
    rows = readme_topics('mujoco_simulator')
    assert 'footsteps/actual' not in rows and rows['joint_targets'][1] == 'in'
    rows = readme_topics('mujoco_simulator', frozenset({'controller'}))
    assert rows['footsteps/actual'][1] == 'in' and rows['joint_targets'][1] == 'out'
    assert len(readme_topics('walking_pattern_generator')) == 12
