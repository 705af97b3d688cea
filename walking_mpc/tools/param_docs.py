# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
README parameter tables, rendered from the parameter specifications of the nodes.

Each node module exposes ``SPECS``, the ``(ROS name, default, field metadata)`` list it
declares (:mod:`walking_mpc.nodes.ros_params`); :data:`NODE_SPECS` maps the node names to them.
A table has the columns name, type, default, unit, range, read-only and description, and sits
in the README between ``<!-- BEGIN PARAMETERS <node> -->`` and ``<!-- END PARAMETERS <node> -->``.

``python3 -m walking_mpc.tools.param_docs --update-readme README.md`` regenerates the tables in
place; ``--check README.md`` exits 1 if they are stale; ``--node NAME`` prints one node's table;
group names (default all) print the core groups' table.

This module imports the node modules; the runtime parameter module ``ros_params`` imports none
of them, so documentation and runtime form no import cycle.
"""
from __future__ import annotations

import argparse
import sys
from typing import Sequence

from rcl_interfaces.msg import ParameterType

from walking_mpc.nodes import (ik, mujoco_simulator, nao_controller, nao_estimator,
                               pattern_generator, simulator)
from walking_mpc.nodes.ros_params import config_specs, format_value, parameter_type, Spec
from walking_mpc.params import WalkingConfig
from walking_mpc.tools import recorder

#: Parameter specifications of each node with a README table, by node name.
NODE_SPECS: dict[str, list[Spec]] = {
    pattern_generator.NODE_NAME: pattern_generator.SPECS,
    simulator.NODE_NAME: simulator.SPECS,
    ik.NODE_NAME: ik.SPECS,
    recorder.NODE_NAME: recorder.RECORDER_SPECS,
    mujoco_simulator.NODE_NAME: mujoco_simulator.SPECS,
    nao_estimator.NODE_NAME: nao_estimator.SPECS,
    nao_controller.NODE_NAME: nao_controller.SPECS,
}

README_BEGIN = '<!-- BEGIN PARAMETERS {node} -->'
README_END = '<!-- END PARAMETERS {node} -->'

_TYPE_NAMES = {
    ParameterType.PARAMETER_BOOL: 'bool',
    ParameterType.PARAMETER_INTEGER: 'integer',
    ParameterType.PARAMETER_DOUBLE: 'double',
    ParameterType.PARAMETER_STRING: 'string',
    ParameterType.PARAMETER_DOUBLE_ARRAY: 'double[]',
}


def format_range(meta: dict) -> str:
    """
    Human-readable range of a field for the parameter table.

    :param meta: Field metadata.
    :return: ``[low, high]``, with ``> 0`` or the choices appended; empty if unconstrained.
    """
    parts = []
    if meta.get('low') is not None or meta.get('high') is not None:
        low, high = format_value(meta.get('low')), format_value(meta.get('high'))
        parts.append(f'[{low or "-inf"}, {high or "inf"}]')
    if meta.get('positive'):
        parts.append('> 0')
    if meta.get('choices'):
        parts.append(', '.join(meta['choices']))
    return '; '.join(parts)


def render_parameter_table(specs: Sequence[Spec] | None = None) -> str:
    """
    Render parameters as a markdown table for the README.

    :param specs: Specifications; default all groups of :class:`WalkingConfig`.
    :return: Markdown with columns name, type, default, unit, range, read-only, description,
        ending with a newline.
    """
    if specs is None:
        specs = config_specs()
    lines = ['| name | type | default | unit | range | read-only | description |',
             '|---|---|---|---|---|---|---|']
    for name, default, meta in specs:
        cells = [f'`{name}`', _TYPE_NAMES[parameter_type(default)], f'`{format_value(default)}`',
                 meta.get('unit', ''), format_range(meta),
                 'yes' if meta.get('read_only') else 'no', meta.get('description', '')]
        lines.append('| ' + ' | '.join(c.replace('|', '\\|') for c in cells) + ' |')
    return '\n'.join(lines) + '\n'


def render_node_table(node: str) -> str:
    """
    Parameter table of a node of the package.

    :param node: A key of :data:`NODE_SPECS`.
    :return: Markdown table.
    :raises ValueError: For a node without a table.
    """
    if node not in NODE_SPECS:
        raise ValueError(f'no parameter table for node {node!r}; known: '
                         + ', '.join(sorted(NODE_SPECS)))
    return render_parameter_table(NODE_SPECS[node])


def update_readme(text: str) -> str:
    """
    Replace every marked parameter table of a README by the current rendering.

    A table sits between ``<!-- BEGIN PARAMETERS <node> -->`` and
    ``<!-- END PARAMETERS <node> -->`` lines.

    :param text: README contents.
    :return: The contents with the tables regenerated (unchanged if there is no marker).
    :raises ValueError: For a begin marker without its end marker, or an unknown node.
    """
    lines = text.splitlines(keepends=True)
    prefix = README_BEGIN.split('{node}')[0]
    out, k = [], 0
    while k < len(lines):
        line = lines[k]
        out.append(line)
        stripped = line.strip()
        if stripped.startswith(prefix) and stripped.endswith('-->'):
            node = stripped[len(prefix):-len(' -->')].strip()
            end = README_END.format(node=node)
            j = k + 1
            while j < len(lines) and lines[j].strip() != end:
                j += 1
            if j == len(lines):
                raise ValueError(f'README: {stripped} has no matching {end}')
            out.append(render_node_table(node))
            out.append(lines[j])
            k = j
        k += 1
    return ''.join(out)


def main(argv: list[str] | None = None) -> int:
    """
    Print parameter tables, regenerate the marked tables of a README, or check them.

    :param argv: Arguments; default ``sys.argv[1:]``.
    :return: Exit status: 0, or 1 when ``--check`` finds stale tables.
    """
    parser = argparse.ArgumentParser(prog='python3 -m walking_mpc.tools.param_docs',
                                     description='README parameter tables of walking_mpc')
    action = parser.add_mutually_exclusive_group()
    action.add_argument('--update-readme', metavar='PATH',
                        help='regenerate the marked tables of PATH in place')
    action.add_argument('--check', metavar='PATH',
                        help='exit 1 if the marked tables of PATH are stale')
    action.add_argument('--node', choices=sorted(NODE_SPECS), help="print a node's table")
    parser.add_argument('groups', nargs='*', metavar='GROUP',
                        help=f'print the table of core groups (default: all of '
                        f'{", ".join(WalkingConfig.GROUPS)})')
    args = parser.parse_args(argv)
    path = args.update_readme or args.check
    if path:
        with open(path, encoding='utf-8') as fh:
            text = fh.read()
        new = update_readme(text)
        if args.check:
            if new != text:
                sys.stderr.write(f'{path}: parameter tables are stale; run python3 -m '
                                 f'walking_mpc.tools.param_docs --update-readme {path}\n')
                return 1
            return 0
        with open(path, 'w', encoding='utf-8') as fh:
            fh.write(new)
        return 0
    if args.node:
        sys.stdout.write(render_node_table(args.node))
        return 0
    sys.stdout.write(render_parameter_table(config_specs(args.groups or WalkingConfig.GROUPS)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
