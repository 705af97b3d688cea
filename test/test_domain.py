# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The tools keep a set ROS_DOMAIN_ID and draw a random one in 1..101 only when it is unset."""
import random

import pytest

from walking_mpc.tools.domain import MAX_DOMAIN_ID, RANDOM_RANGE, ros_domain_id


@pytest.mark.parametrize('value', ['0', '42', ' 101 ', '215', '232'])
def test_a_set_ros_domain_id_is_kept(value):
    assert ros_domain_id(environ={'ROS_DOMAIN_ID': value}) == int(value)


@pytest.mark.parametrize('environ', [{}, {'ROS_DOMAIN_ID': ''}, {'ROS_DOMAIN_ID': '  '}])
def test_unset_draws_within_the_safe_range(environ):
    rng = random.Random(7)
    drawn = [ros_domain_id(environ=environ, rng=rng) for _ in range(2000)]
    assert RANDOM_RANGE == (1, 101)
    assert all(1 <= d <= 101 for d in drawn)
    assert min(drawn) == 1 and max(drawn) == 101          # the whole range, random
    assert len(set(drawn)) == 101


def test_the_command_line_wins_over_the_environment():
    assert ros_domain_id(17, environ={'ROS_DOMAIN_ID': '42'}) == 17


@pytest.mark.parametrize('explicit,value', [(None, 'abc'), (None, '233'), (None, '-1'),
                                            (None, '1.5'), (233, ''), (-1, ''), (True, '')])
def test_an_invalid_domain_is_refused_with_its_origin(explicit, value):
    with pytest.raises(ValueError, match=f'0..{MAX_DOMAIN_ID}'):
        ros_domain_id(explicit, environ={'ROS_DOMAIN_ID': value})


def test_tools_use_it(monkeypatch):
    """demo, blackbox and jitter start their nodes on ros_domain_id() (no random 1..230)."""
    import inspect

    from walking_mpc.tools import bench_loops, blackbox, blackbox_process, demo, jitter, soak
    for module in (bench_loops, blackbox, blackbox_process, demo, jitter, soak):
        source = inspect.getsource(module)
        assert 'ros_domain_id(' in source, module.__name__
        assert 'randint(1, 230)' not in source, module.__name__
