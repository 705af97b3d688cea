# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The estimate rules (walking_mpc.estimation): pairing by stamp, selection, innovation gate."""
import numpy as np
import pytest

from helpers.core import C_Z, G
from walking_mpc.estimation import ACCEPT, BLEND, Estimator, EstimateGateParams, REINITIALISE, \
    REJECT, RESYNC, SUSPECT

W2 = G / C_Z


def make(**changes):
    return Estimator(EstimateGateParams().replace(**changes) if changes else EstimateGateParams(),
                     C_Z, G, state_timeout=0.3)


def com(x, y=0.0, vx=0.0, vy=0.0):
    return np.array([[x, y], [vx, vy]])


def test_the_zmp_of_the_same_instant_is_paired_never_an_older_one():
    est = make()
    est.add_zmp(0.00, np.array([0.01, 0.0]))
    est.add_com(0.10, com(0.02))
    # the only ZMP is 0.1 s older: not paired, the prediction's acceleration is used
    predicted = np.array([[0.02, 0.0], [0.0, 0.0], [0.5, -0.2]])
    e = est.estimate(0.1, 0.1, lambda s: predicted)
    assert e.zmp_source == 'predicted'
    np.testing.assert_allclose(e.state[2], predicted[2])
    # a ZMP within zmp_pair_tolerance of the stamp: c'' = g / c_z (c - z)
    est.add_zmp(0.201, np.array([0.015, 0.001]))
    est.add_com(0.20, com(0.02))
    e = est.estimate(0.2, 0.2, lambda s: None)
    assert e.zmp_source == 'paired'
    np.testing.assert_allclose(e.state[2], W2 * (np.array([0.02, 0.0]) - [0.015, 0.001]))
    # between two ZMPs 40 ms apart: linear interpolation at the stamp
    est.add_zmp(0.28, np.array([0.0, 0.0]))
    est.add_com(0.30, com(0.01))
    est.add_zmp(0.32, np.array([0.004, 0.002]))
    e = est.estimate(0.3, 0.33, lambda s: None)
    assert e.zmp_source == 'interpolated'
    np.testing.assert_allclose(e.state[2], W2 * (np.array([0.01, 0.0]) - [0.002, 0.001]))
    # ZMPs farther apart than zmp_max_gap are not interpolated
    est.add_zmp(0.50, np.array([0.0, 0.0]))
    est.add_com(0.55, com(0.01))
    est.add_zmp(0.61, np.array([0.0, 0.0]))
    assert est.estimate(0.6, 0.61, lambda s: None).zmp_source == 'predicted'


def test_the_newest_unused_estimate_at_or_before_the_sample_is_chosen_once():
    est = make()
    for s in (0.00, 0.01, 0.02, 0.13):
        est.add_com(s, com(s))
    e = est.estimate(0.1, 0.13, lambda s: None)
    assert e.stamp == pytest.approx(0.02)          # 0.13 is after the sample
    assert est.estimate(0.1, 0.13, lambda s: None).stamp == pytest.approx(0.13)  # used after
    assert est.estimate(0.2, 0.2, lambda s: None) is None                     # nothing new
    # unused estimates older than state_timeout are counted as stale, never used
    est.add_com(0.3, com(0.3))
    assert est.estimate(0.7, 0.7, lambda s: None) is None and est.stale == 1


def test_gate_accepts_blends_rejects_and_believes_a_lasting_disagreement():
    p = EstimateGateParams()
    est = make()

    def predicted(s):
        return np.zeros((3, 2))

    # within the gate: accepted as it is
    est.add_com(0.0, com(0.5 * p.innovation_position))
    e = est.estimate(0.0, 0.0, predicted)
    assert e.verdict == ACCEPT and e.state[0, 0] == pytest.approx(0.5 * p.innovation_position)
    # 2 gates: blended, saturated to innovation_blend gates
    est.add_com(0.1, com(2.0 * p.innovation_position))
    e = est.estimate(0.1, 0.1, predicted)
    assert e.verdict == BLEND
    assert e.state[0, 0] == pytest.approx(p.innovation_blend * p.innovation_position)
    # 100 gates: rejected (open loop), counted
    est.add_com(0.2, com(100 * p.innovation_position))
    assert est.estimate(0.2, 0.2, predicted).verdict == REJECT and est.rejected == 1
    # the same disagreement for innovation_timeout: believed; at rest and beyond
    # reinit_distance it re-initialises
    t = 0.2
    verdicts = []
    while t < 0.2 + p.innovation_timeout + 0.15:
        t += 0.1
        est.add_com(t, com(100 * p.innovation_position))
        verdicts.append(est.estimate(t, t, predicted).verdict)
    assert 100 * p.innovation_position > p.reinit_distance
    assert verdicts[0] == REJECT and REINITIALISE in verdicts   # (disagreeing since 0.1 s)
    # a moving robot that disagrees as long is accepted, not re-initialised
    est = make()
    t = 0.0
    verdicts = []
    while t < p.innovation_timeout + 0.15:
        est.add_com(t, com(0.2 + 0.3 * t, vx=0.3))     # moving (rule 5: consistently)
        verdicts.append(est.estimate(t, t, predicted).verdict)
        t += 0.1
    # (the constant prediction here never follows: after being believed it disagrees again)
    assert REINITIALISE not in verdicts and verdicts[:3] == [REJECT] * 3
    assert verdicts[3] == ACCEPT


def test_after_an_estimate_gap_a_disagreement_is_suspect_and_two_resynchronise():
    """Rule 4: the gap is between the estimates chosen; one outlier after it is forgiven."""
    p = EstimateGateParams()
    off = 100 * p.innovation_position           # a stopped plant: far beyond the gate

    def predicted(s):
        return np.zeros((3, 2))

    def verdicts(stamps_offsets):
        est = make()
        out = []
        for s, x in stamps_offsets:
            est.add_com(s, com(x))
            out.append(est.estimate(s, s, predicted).verdict)
        return est, out

    gap = p.resync_gap + 0.1
    # after the gap: disagreeing twice -> suspect, then resync (counted once each)
    est, v = verdicts([(0.0, 0.0), (gap, off), (gap + 0.1, off), (gap + 0.2, off)])
    assert v == [ACCEPT, SUSPECT, RESYNC, REJECT] and (est.suspects, est.resyncs) == (1, 1)
    # an outlier after the gap, then agreement: suspect, then accepted (no resync)
    est, v = verdicts([(0.0, 0.0), (gap, off), (gap + 0.1, 0.0)])
    assert v == [ACCEPT, SUSPECT, ACCEPT] and est.resyncs == 0
    # agreement after the gap (the plant followed the plans): accepted as usual
    assert verdicts([(0.0, 0.0), (gap, 0.0)])[1] == [ACCEPT, ACCEPT]
    # the same disagreement without a gap (stamps resync_gap apart at most): the gate's rules
    step = p.resync_gap
    assert verdicts([(0.0, 0.0), (step, off), (step + 0.1, 2 * p.innovation_position)])[1] == [
        ACCEPT, REJECT, BLEND]
    # the reason names the gap and the disagreement
    est = make()
    est.add_com(0.0, com(0.0))
    est.estimate(0.0, 0.0, predicted)
    est.add_com(gap, com(off))
    e = est.estimate(gap, gap, predicted)
    assert e.gap == pytest.approx(gap)
    assert f'{gap:.3f} s' in e.reason and f'{off:.4f} m' in e.reason
    # no previous estimate (the first, or after a reset): never suspect
    est.reset()
    est.add_com(2 * gap, com(off))
    assert est.estimate(2 * gap, 2 * gap, predicted).verdict == REJECT


def test_a_velocity_the_positions_contradict_is_replaced_by_theirs():
    """Rule 5 on a constant-acceleration motion (closed form), the ZMP of the same instants."""
    p = EstimateGateParams()
    c0, v0, a = np.array([0.1, -0.02]), np.array([0.08, 0.05]), np.array([0.3, -0.6])

    def truth(t):
        return c0 + v0 * t + 0.5 * a * t * t, v0 + a * t

    def run(error, until=0.3, since=0.0):
        est = make()
        out = []
        for i in range(int(round(until / 0.01)) + 1):
            t = round(i * 0.01, 10)
            c, v = truth(t)
            est.add_zmp(t, c - a / W2)                    # c'' = g / c_z (c - z) = a
            est.add_com(t, np.array([c, v + (error if t >= since else 0.0)]))
            out.append(est.estimate(t, t, predicted))
        return est, out

    def predicted(s):                                   # the plan the robot follows
        c, v = truth(s)
        return np.array([c, v, a])

    est, out = run(np.zeros(2))
    assert est.inconsistent == 0 and all(e.velocity_source == 'estimate' for e in out)
    # 0.2 m/s off from 0.15 s on: the positions' velocity (exact here) replaces it
    est, out = run(np.array([0.0, 0.2]), since=0.15)
    assert all(e.velocity_source == 'estimate' for e in out[:15])
    assert all(e.velocity_source == 'positions' for e in out[15:])
    for i, e in enumerate(out[15:], 15):
        np.testing.assert_allclose(e.state[1], truth(0.01 * i)[1], atol=1e-9)
    assert est.inconsistent == len(out) - 15 and '0.2' not in out[-1].velocity_reason[:9]
    # an error the window cannot tell (below tolerance / window) is kept as it is
    small = 0.5 * p.consistency_tolerance / p.consistency_window
    est, out = run(np.array([small, 0.0]))
    assert est.inconsistent == 0
    # before a window of positions exists the check is skipped
    est, out = run(np.array([0.0, 0.2]), until=p.consistency_window - 0.02)
    assert est.inconsistent == 0
    # off (consistency_window 0), or the window's older position outside the gate of the
    # prediction (an outlier there), or no prediction: no check
    for params, off, prediction in ((EstimateGateParams().replace(consistency_window=0.0), 0.0,
                                     predicted),
                                    (EstimateGateParams(), 2 * p.innovation_position, predicted),
                                    (EstimateGateParams(), 0.0, lambda s: None)):
        est = Estimator(params, C_Z, G, 0.3)
        for t in (0.0, 0.1):
            c, v = truth(t)
            est.add_com(t, np.array([c + (off if t == 0.0 else 0.0), v + 1.0]))
            est.estimate(t, t, prediction)
        assert est.inconsistent == 0
    # the newest position itself off (beyond the gate): rule 3 judges it, its velocity is kept
    est = make()
    for t in (0.0, 0.1):
        c, v = truth(t)
        est.add_com(t, np.array([c + (0.0 if t == 0.0 else 2 * p.innovation_position), v]))
        e = est.estimate(t, t, predicted)
    assert est.inconsistent == 0 and e.verdict == BLEND
    est = make()                                # control: the same with the check on
    for t in (0.0, 0.1):
        c, v = truth(t)
        est.add_com(t, np.array([c, v + 1.0]))
        est.estimate(t, t, predicted)
    assert est.inconsistent == 1


def test_a_position_error_moves_the_paired_acceleration_by_g_over_cz():
    """Why the acceleration is gated: c'' = g / c_z (c - z) carries a CoM error e as g/c_z e."""
    est = make()
    est.add_zmp(0.0, np.array([0.0, 0.0]))
    est.add_com(0.0, com(0.0, 0.009))
    e = est.estimate(0.0, 0.0, lambda s: np.zeros((3, 2)))
    ratio = max(0.009 / EstimateGateParams().innovation_position,
                W2 * 0.009 / EstimateGateParams().innovation_acceleration)
    assert e.verdict == BLEND and e.innovation[0] == pytest.approx(0.009)
    np.testing.assert_allclose(e.state[2, 1], EstimateGateParams().innovation_blend / ratio
                               * W2 * 0.009)


def test_estimates_discarded_at_the_start_are_neither_used_nor_stale():
    est = make()
    for s in (0.0, 0.1, 0.2, 0.5):
        est.add_com(s, com(s))
    est.discard_until(0.25)                         # kept while waiting for the first tick
    e = est.estimate(0.55, 0.6, lambda s: None)
    assert e.stamp == pytest.approx(0.5) and est.stale == 0
    est2 = make()
    for s in (0.0, 0.1, 0.2, 0.5):
        est2.add_com(s, com(s))
    est2.estimate(0.55, 0.6, lambda s: None)
    assert est2.stale == 1                          # without it: counted stale once
