# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The README's topic tables match the topics each node really creates (name, type, direction)."""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
IGNORED = {'parameter_events', 'rosout'}


def readme_topics(node_name):
    text = (ROOT / 'README.md').read_text(encoding='utf-8')
    section = text.split(f'### {node_name}\n', 1)[1].split('\n### ', 1)[0]
    rows = {}
    for m in re.finditer(r'^\| `([^`]+)` \| ([\w/]+)[^|]*\| (in|out) \|', section, re.M):
        rows[m.group(1).lstrip('/')] = (m.group(2), m.group(3))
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


@pytest.mark.parametrize('name', ['walking_pattern_generator', 'lipm_simulator',
                                  'whole_body_ik'])
def test_readme_topic_table_matches_node(name, ros_context):
    if name == 'walking_pattern_generator':
        from walking_mpc.nodes.pattern_generator import PatternGenerator as Cls
    elif name == 'lipm_simulator':
        from walking_mpc.nodes.simulator import LipmSimulator as Cls
    else:
        from walking_mpc.nodes.ik import WholeBodyIkNode as Cls
    node = Cls(context=ros_context)
    try:
        assert node_topics(node) == readme_topics(name)
    finally:
        node.destroy_node()
