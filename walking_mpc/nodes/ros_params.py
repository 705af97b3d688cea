# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
ROS parameters from the dataclasses of :mod:`walking_mpc.params`.

One ROS parameter per dataclass field, named ``<group>.<field>`` (``mpc.alpha``), declared with a
``ParameterDescriptor`` built from the field metadata: the static type (DOUBLE, INTEGER, STRING,
BOOL or DOUBLE_ARRAY, explicit so that an empty tuple default is a DOUBLE_ARRAY and not a
BYTE_ARRAY), a description with the unit, a closed ``FloatingPointRange``/``IntegerRange`` where
the metadata has both bounds (ROS checks it for scalars; the dataclass validation checks arrays,
strict positivity, choices and cross-field rules) and ``read_only`` for fields that change QP
sizes. The same metadata renders the README parameter tables
(:mod:`walking_mpc.tools.param_docs`), so code, YAML and docs share one source of truth. This
module imports no node module: the nodes import it.
"""
from __future__ import annotations

import array
import math
import sys
from typing import Any, Callable, Iterable, Sequence

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
from rclpy.exceptions import ParameterUninitializedException
from rclpy.parameter import Parameter

from walking_mpc.exceptions import ConfigError
from walking_mpc.params import field_metadata, WalkingConfig

#: A parameter specification: (ROS name, default, field metadata).
Spec = tuple[str, Any, dict]


def group_specs(group: str) -> list[Spec]:
    """
    Parameter specifications of one group of :class:`~walking_mpc.params.WalkingConfig`.

    :param group: One of ``WalkingConfig.GROUPS`` (``lipm``, ``mpc``, ``penalty``, ``gait``).
    :return: ``[('group.field', default, metadata)]`` in field order.
    """
    return [(f'{group}.{name}', default, meta) for name, default, meta in field_metadata(group)]


def config_specs(groups: Iterable[str] = WalkingConfig.GROUPS) -> list[Spec]:
    """
    Parameter specifications of several groups.

    :param groups: Group names, in the order wanted.
    :return: The concatenated specifications.
    """
    return [s for g in groups for s in group_specs(g)]


def parameter_type(default: Any) -> int:
    """
    ROS parameter type of a dataclass default.

    :param default: The field default (bool, int, float, str or tuple of floats).
    :return: A ``ParameterType.PARAMETER_*`` constant.
    :raises TypeError: For an unsupported default.
    """
    if isinstance(default, bool):
        return ParameterType.PARAMETER_BOOL
    if isinstance(default, int):
        return ParameterType.PARAMETER_INTEGER
    if isinstance(default, float):
        return ParameterType.PARAMETER_DOUBLE
    if isinstance(default, str):
        return ParameterType.PARAMETER_STRING
    if isinstance(default, (tuple, list)):
        return ParameterType.PARAMETER_DOUBLE_ARRAY
    raise TypeError(f'unsupported parameter default {default!r}')


def _describe(meta: dict) -> str:
    text = meta.get('description', '')
    if meta.get('unit'):
        text += f' [{meta["unit"]}]'
    if meta.get('choices'):
        text += f'; one of: {", ".join(meta["choices"])}'
    if meta.get('positive'):
        text += '; must be > 0'
    return text


def build_descriptor(name: str, default: Any, meta: dict) -> ParameterDescriptor:
    """
    Build the ``ParameterDescriptor`` of one field.

    :param name: ROS parameter name (``group.field``).
    :param default: Field default, which fixes the static type.
    :param meta: Field metadata (description, unit, low, high, read_only, choices, positive).
    :return: The descriptor; ranges are closed, with step 0 (continuous).
    """
    ptype = parameter_type(default)
    descriptor = ParameterDescriptor(name=name, type=ptype, description=_describe(meta),
                                     read_only=bool(meta.get('read_only', False)))
    low, high = meta.get('low'), meta.get('high')
    if meta.get('choices'):
        descriptor.additional_constraints = 'one of: ' + ', '.join(meta['choices'])
    if low is None and high is None:
        return descriptor
    if ptype == ParameterType.PARAMETER_INTEGER:
        descriptor.integer_range = [IntegerRange(
            from_value=int(low) if low is not None else -2 ** 63,
            to_value=int(high) if high is not None else 2 ** 63 - 1, step=0)]
    elif ptype in (ParameterType.PARAMETER_DOUBLE, ParameterType.PARAMETER_DOUBLE_ARRAY):
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=float(low) if low is not None else -sys.float_info.max,
            to_value=float(high) if high is not None else sys.float_info.max, step=0.0)]
        if ptype == ParameterType.PARAMETER_DOUBLE_ARRAY:
            descriptor.additional_constraints = (
                f'every element in [{format_value(low)}, {format_value(high)}]')
    return descriptor


def declare_specs(node, specs: Sequence[Spec]) -> list[str]:
    """
    Declare parameters on ``node`` from specifications.

    Overrides (``--params-file``, ``parameter_overrides``) apply; ROS rejects an out-of-range
    or mistyped override with ``InvalidParameterValueException``/``InvalidParameterTypeException``.
    An empty array default is declared with the explicit DOUBLE_ARRAY type and then set to ``[]``
    when nothing overrides it, so it reads back as an empty list.

    :param node: An ``rclpy.node.Node``.
    :param specs: ``[(name, default, metadata)]``.
    :return: The declared names.
    """
    names = []
    for name, default, meta in specs:
        descriptor = build_descriptor(name, default, meta)
        if isinstance(default, (tuple, list)) and len(default) == 0:
            node.declare_parameter(name, Parameter.Type.DOUBLE_ARRAY, descriptor)
            if node.get_parameter_types([name])[0] == Parameter.Type.NOT_SET.value \
                    and not descriptor.read_only:
                node.set_parameters([Parameter(name, Parameter.Type.DOUBLE_ARRAY, [])])
        elif isinstance(default, (tuple, list)):
            node.declare_parameter(name, [float(v) for v in default], descriptor)
        else:
            node.declare_parameter(name, default, descriptor)
        names.append(name)
    return names


def to_python(value: Any) -> Any:
    """
    Convert a ROS parameter value to the plain Python value the dataclasses expect.

    :param value: Value of an ``rclpy.parameter.Parameter`` (arrays may be ``array.array``).
    :return: Lists for arrays, the value otherwise.
    """
    if isinstance(value, (array.array, tuple)):
        return list(value)
    return value


def proposed_values(node, specs: Sequence[Spec], parameters) -> dict[str, Any]:
    """
    Merge the current values with the ones an on-set-parameters callback is asked to apply.

    :param node: The node.
    :param specs: Its declared parameters.
    :param parameters: The ``rclpy.parameter.Parameter`` list of the callback (unset ones are
        ignored).
    :return: ``{name: python value}`` as they would be after the change.
    """
    values = read_values(node, specs)
    values.update({p.name: to_python(p.value) for p in parameters
                   if p.type_ != Parameter.Type.NOT_SET})
    return values


def read_values(node, specs: Sequence[Spec]) -> dict[str, Any]:
    """
    Read declared parameters back as ``{name: python value}``.

    :param node: The node the specifications were declared on.
    :param specs: ``[(name, default, metadata)]``.
    :return: Values; an uninitialised parameter reads as its default.
    """
    out = {}
    for name, default, _ in specs:
        try:
            out[name] = to_python(node.get_parameter(name).value)
        except ParameterUninitializedException:
            out[name] = to_python(default)
    return out


def make_on_set_parameters_callback(
        node, groups: Iterable[str] = WalkingConfig.GROUPS,
        on_change: Callable[[WalkingConfig], None] | None = None,
        extra_check: Callable[[dict[str, Any]], None] | None = None):
    """
    Build an on-set-parameters callback that re-runs the dataclass validation.

    The callback overlays the changed parameters on the current values of the groups, builds
    the :class:`~walking_mpc.params.WalkingConfig` (all per-field and cross-field rules) and
    refuses the whole change with ``SetParametersResult(successful=False, reason=...)`` on a
    :class:`~walking_mpc.exceptions.ConfigError`. Parameters outside the groups are left to
    ``extra_check``. On success ``on_change`` receives the new configuration.

    :param node: The node whose parameters are checked.
    :param groups: The groups declared on the node.
    :param on_change: Called with the accepted configuration, before the values are stored.
    :param extra_check: Called with ``{name: value}`` of all changes; raises ``ConfigError``.
    :return: A callable for ``node.add_on_set_parameters_callback``.
    """
    groups = tuple(groups)
    specs = config_specs(groups)
    names = {s[0] for s in specs}

    def callback(parameters: list[Parameter]) -> SetParametersResult:
        changes = {p.name: to_python(p.value) for p in parameters
                   if p.type_ != Parameter.Type.NOT_SET}
        try:
            if extra_check is not None:
                extra_check(changes)
            mine = {k: v for k, v in changes.items() if k in names}
            if not mine:
                return SetParametersResult(successful=True)
            values = read_values(node, specs)
            values.update(mine)
            cfg = WalkingConfig.from_flat(values)
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        if on_change is not None:
            on_change(cfg)
        return SetParametersResult(successful=True)

    return callback


def format_value(value: Any) -> str:
    """
    Format a default or bound as written in YAML (the descriptors and the README tables).

    :param value: None, bool, float, str, or a tuple or list of those.
    :return: ``''`` for None, ``true``/``false``, ``inf``, a quoted string, ``[a, b]``.
    """
    if value is None:
        return ''
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        if math.isinf(value):
            return 'inf' if value > 0 else '-inf'
        return repr(value) if 1e-4 <= abs(value) < 1e7 or value == 0.0 else f'{value:.6g}'
    if isinstance(value, str):
        return f"'{value}'"
    if isinstance(value, (tuple, list)):
        return '[' + ', '.join(format_value(v) for v in value) + ']'
    return str(value)
