# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Tests of walking_mpc.nodes.ros_params: declaration, read-back, on-set validation.

Every group field is declared on a node in a private context; overrides come in through
``parameter_overrides``; out-of-range overrides raise; a bad ``set_parameters`` is refused by
the dataclass validation with ``successful=False``.
"""
import os

import pytest

from helpers.ros import declare_config, read_config

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

pytestmark = pytest.mark.ros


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
