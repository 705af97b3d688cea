# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Tests of :class:`walking_mpc.nodes.input_gate.InputGate` and the diagnostics key style.

The gate is exercised without a node (a recording logger): every refusal is counted with its
reason and warned about, an accepted header returns its stamp, and the drop counters render
as ``dropped.<topic>`` diagnostics in the one key style of every node.
"""
import pytest

pytestmark = pytest.mark.ros

NS = 1_000_000_000


class Logger:
    def __init__(self):
        self.warnings = []

    def warning(self, text, throttle_duration_sec=None):
        self.warnings.append(text)


def header(t_ns, frame='world', nanosec=None):
    from std_msgs.msg import Header
    h = Header(frame_id=frame)
    h.stamp.sec, h.stamp.nanosec = divmod(int(t_ns), NS)
    if nanosec is not None:
        h.stamp.nanosec = nanosec
    return h


@pytest.fixture
def gate():
    from walking_mpc.nodes.input_gate import InputGate
    return InputGate('world', 0.3, Logger(), ('com_state', 'footsteps'), future_tolerance=0.02,
                     timeout_name='state_timeout', future_name='estimator.future_tolerance')


NOW = 100 * NS


@pytest.mark.parametrize('h, reason', [
    (header(NOW, frame='odom'), "frame 'odom' is not 'world'"),
    (header(NOW, nanosec=NS), 'not normalised'),
    (header(NOW + 21_000_000), 'estimator.future_tolerance 0.02'),
    (header(NOW - 301_000_000), 'state_timeout 0.3'),
])
def test_refusals_are_counted_with_their_reason(gate, h, reason):
    assert gate.accept('com_state', h, NOW) is None
    assert gate.dropped == {'com_state': 1, 'footsteps': 0}
    assert reason in gate.reasons['com_state']
    assert len(gate._logger.warnings) == 1 and reason in gate._logger.warnings[0]


def test_accepted_stamps_order_and_reset(gate):
    assert gate.accept('com_state', header(NOW + 20_000_000), NOW) == NOW + 20_000_000
    assert gate.accept('com_state', header(NOW - 299_000_000), NOW) == NOW - 299_000_000
    gate.commit('com_state', NOW)
    assert gate.accept('com_state', header(NOW - 1), NOW) is None         # out of order
    assert 'out of order' in gate.reasons['com_state']
    assert gate.accept('footsteps', header(NOW - 1), NOW) == NOW - 1      # per topic
    gate.reset()
    assert gate.accept('com_state', header(NOW - 1), NOW) == NOW - 1
    assert gate.dropped['com_state'] == 1


def test_options_per_call(gate):
    old = header(NOW - 10 * NS)
    assert gate.accept('footsteps', old, NOW, aged=False) == NOW - 10 * NS
    assert gate.accept('footsteps', header(0), NOW, zero_is_now=True, aged=False) == NOW
    far = header(NOW + 5 * NS)
    assert gate.accept('footsteps', far, NOW, future_tolerance=10.0) == NOW + 5 * NS
    assert gate.accept('footsteps', far, NOW, future_tolerance=None) == NOW + 5 * NS
    assert gate.accept('joint_targets', header(NOW, frame=''), NOW, framed=False) == NOW
    assert gate.dropped == {'com_state': 0, 'footsteps': 0}


def test_values_follow_the_key_style(gate):
    from walking_mpc.nodes.msgs.diagnostics import check_key
    gate.accept('com_state', header(NOW, frame='x'), NOW)
    gate.drop('motion/sole_poses', 'needs 2 poses')
    values = gate.values()
    assert values['dropped.com_state'] == 1 and 'frame' in values['dropped.com_state.reason']
    assert values['dropped.motion/sole_poses'] == 1
    assert all(check_key(k) == k for k in values)


@pytest.mark.parametrize('key', ['com_error', 'left_sole.position_error', 'dropped.a/b',
                                 'estimate.verdict', 'dropped.footsteps/actual.reason'])
def test_key_style_accepts_the_house_keys(key):
    from walking_mpc.nodes.msgs.diagnostics import check_key
    assert check_key(key) == key


@pytest.mark.parametrize('key', ['Solve time', 'solveTime', '.x', 'a..b', '', 'dropped-x'])
def test_key_style_refuses_other_keys(key):
    from walking_mpc.nodes.msgs.diagnostics import check_key
    with pytest.raises(ValueError):
        check_key(key)
