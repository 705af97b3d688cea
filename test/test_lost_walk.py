# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The one lost-walk check of the black-box tools (blackbox, faults), against hand-made inputs."""
from types import SimpleNamespace as NS

import pytest

pytestmark = pytest.mark.ros


def _com(t, x, y):
    from nav_msgs.msg import Odometry
    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    return msg


def test_com_off_plant_compares_with_the_plant_state_of_the_same_time():
    from walking_mpc.tools.blackbox_relay import com_off_plant, LOST_DISTANCE
    plant = [(10.00, 0.0, 0.0), (10.01, 0.001, 0.0), (10.50, 1.0, 0.0)]
    assert com_off_plant(plant, _com(10.01, 0.001 + 0.9 * LOST_DISTANCE, 0.0)) == ''
    assert com_off_plant(plant, _com(10.01, 0.001, 1.1 * LOST_DISTANCE)).startswith(
        'generator com 0.055 m')
    assert com_off_plant(plant, _com(11.0, 5.0, 5.0)) == ''          # no plant state then


def test_status_lost_names_a_fall_and_a_divergence_only():
    from walking_mpc.tools.blackbox_relay import status_lost
    assert status_lost(NS(name='lipm_simulator: plant'), {'fallen': 'True'}) == 'the plant fell'
    assert status_lost(NS(name='walking_pattern_generator: mpc'), {'diverging': 'True'}) == \
        'generator reports diverging'
    assert status_lost(NS(name='walking_pattern_generator: mpc'), {'fallen': 'True'}) == ''
    assert status_lost(NS(name='lipm_simulator: plant'), {'fallen': 'False'}) == ''
