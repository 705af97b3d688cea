# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The push map: its bisection against functions of known threshold, a tiny map on 1 and 2
workers, the LIPM capturability bound against the closed form of a standing robot, and the
command line.
"""
import json
import math

import numpy as np
import pytest

from walking_mpc.campaign.engine import Engine
from walking_mpc.capturability import capture_bound
from walking_mpc.cli import main as cli_main
from walking_mpc.footsteps import Footstep, FootstepPlan
from walking_mpc.footsteps.timeline import Timeline
from walking_mpc.params import WalkingConfig
from walking_mpc.pushmap import bisect, capture_bounds, phases_of, run_pushmap
from walking_mpc.pushmap.grid import direction_vector


# ---------------------------------------------------------------------- bisection
@pytest.mark.parametrize('steps', [0, 1, 5, 12])
def test_bisection_brackets_a_known_threshold(steps):
    thresholds = {'a': 3.3, 'b': 0.0, 'c': 17.9, 'd': 25.0, 'e': 31.99}
    calls = []

    def evaluate(batch):
        calls.append(len(batch))
        return [F <= thresholds[c] for c, F in batch]
    res = bisect(evaluate, list(thresholds), 25.0, steps)
    width = 25.0 / 2 ** steps
    for c, thr in thresholds.items():
        r = res[c]
        if thr >= 25.0:                     # survives the largest force: censored at it
            assert r == {'survived': 25.0, 'failed': None, 'censored': True}
            continue
        assert not r['censored']
        assert r['survived'] <= thr < r['failed']
        assert r['failed'] - r['survived'] == pytest.approx(width, rel=1e-12)
    assert len(calls) == 1 + steps if steps else len(calls) == 1
    assert calls[0] == len(thresholds)


def test_bisection_refuses_bad_arguments():
    with pytest.raises(ValueError):
        bisect(lambda b: [], ['a'], 0.0, 3)
    with pytest.raises(ValueError):
        bisect(lambda b: [], ['a'], 1.0, -1)


# ---------------------------------------------------------------------- the map on the engine
def _tiny(workers: int):
    with Engine(workers) as engine:
        return run_pushmap(engine, 'lipm', ('bounded', 'l1'), n_phases=2, directions=(90, 180),
                           duration=0.1, high=32.0, steps=2)


def test_tiny_pushmap_is_the_same_on_one_and_two_workers():
    one, two = _tiny(1), _tiny(2)
    assert one.to_json() == two.to_json()
    inline = _tiny(0)
    assert inline.to_json() == one.to_json()
    # the values are forces of the bisection grid 0, 8, 16, 24, 32
    for f in ('bounded', 'l1'):
        assert set(one.survived[f].ravel()) <= {0.0, 8.0, 16.0, 24.0, 32.0}
    # l1 moves its feet: never below the fixed feet
    assert np.all(one.survived['l1'] >= one.survived['bounded'])


# ---------------------------------------------------------------------- capturability bound
def _standing(config):
    half = config.gait.step_width / 2
    plan = FootstepPlan((Footstep('left', 0.0, half), Footstep('right', 0.0, -half)), 0.0)
    return Timeline.from_plan(plan, config.mpc.sampling_period, config.gait)


def _standing_case(direction, axis: int, land: int):
    """
    The standing robot of the closed-form tests, landed at sample ``land``.

    :return: config, timeline, state (c, c'), xi0, the push's sign on ``axis``, the hull's edge
        e on that side, omega, m.
    """
    config = WalkingConfig()
    tl = _standing(config)
    tl.land(land)
    xi0 = np.array([0.004, -0.002])
    state = np.array([xi0, [0.0, 0.0]])
    rect = config.mpc.zmp_rectangle
    half = config.gait.step_width / 2
    edges = {(0, 1): rect.front, (0, -1): rect.back, (1, 1): half + rect.left}
    sign = int(np.sign(direction[axis]))
    w = math.sqrt(config.lipm.gravity / config.lipm.com_height)
    return config, tl, state, xi0, sign, edges[(axis, sign)], w, config.lipm.mass


@pytest.mark.parametrize('direction,axis', [((1.0, 0.0), 0), ((0.0, 1.0), 1),
                                            ((-1.0, 0.0), 0)])
@pytest.mark.parametrize('duration', [0.1, 0.3])
def test_bound_of_a_standing_robot_is_the_closed_form(direction, axis, duration):
    """
    Standing on both feet, no step: the push is survived iff the capture point can be kept in
    the hull with the ZMP held at its edge e: xi(D) = e + (xi0 - e) E - f (E - 1)/(m w^2) <= e,
    E = exp(w D), i.e. f <= m w^2 E (e - xi0) / (E - 1).
    """
    config, tl, state, xi0, sign, e, w, m = _standing_case(direction, axis, 30)
    E = math.exp(w * duration)
    f = m * w * w * E * (e - sign * xi0[axis]) / (E - 1.0)
    J = capture_bound(tl, config, 3.0, state, direction, duration)
    assert J == pytest.approx(f * duration, rel=1e-6)


@pytest.mark.parametrize('direction,axis', [((1.0, 0.0), 0), ((0.0, 1.0), 1),
                                            ((-1.0, 0.0), 0)])
@pytest.mark.parametrize('duration', [0.04, 0.1, 0.3])
def test_sampled_bound_of_a_standing_robot_is_the_closed_form(direction, axis, duration):
    """
    The sampled bound: the push starts at t0 = 3.04 s, the controller reacts at t1 = 3.1 s.

    At rest (c = xi0, z = c) the plant keeps the zero jerk until t1, so the push f alone
    moves the capture point by f/m (tau^2 / 2 + tau (t1 - t0 - tau) + tau / w), tau =
    min(t1 - t0, D); then the ZMP at the edge e holds xi - z_eff, z_eff = e - f / (m w^2)
    while the push lasts, growing by E' = exp(w (D - tau)): capturable iff
    e - f/(m w^2) + (xi(t1) - e + f/(m w^2)) E' <= e, i.e.
    f <= (e - xi0) E' m / ((tau^2 / 2 + tau (t1 - t0 - tau) + tau / w + 1 / w^2) E' - 1 / w^2).
    """
    config, tl, state, xi0, sign, e, w, m = _standing_case(direction, axis, 31)
    t0, t1 = 3.04, 3.1
    tau = min(t1 - t0, duration)
    Ep = math.exp(w * (duration - tau))
    lever = 0.5 * tau * tau + tau * (t1 - t0 - tau) + tau / w
    f = (e - sign * xi0[axis]) * Ep * m / ((lever + 1 / w ** 2) * Ep - 1 / w ** 2)
    J = capture_bound(tl, config, t0, state, direction, duration, reaction=(t1, state))
    assert J == pytest.approx(f * duration, rel=1e-6)
    # reacting at once is the free bound; reacting later never helps
    free = capture_bound(tl, config, t0, state, direction, duration)
    assert capture_bound(tl, config, t0, state, direction, duration,
                         reaction=(t0, state)) == pytest.approx(free, rel=1e-9)
    assert J < free


def test_sampled_bound_is_below_the_free_one_on_the_walk():
    config = WalkingConfig()
    phases = phases_of(config, 4)
    dirs = (0, 90, 180, 270)
    for timing in (False, True):
        free = capture_bounds(config, phases, dirs, 0.1, timing=timing)
        sampled = capture_bounds(config, phases, dirs, 0.1, timing=timing, sampled=True)
        assert np.all(sampled <= free + 1e-9)
        assert np.all(sampled > 0)


def test_bound_refuses_a_turning_walk_and_bad_input():
    from walking_mpc.footsteps import straight_plan
    config = WalkingConfig()
    tl = Timeline.from_plan(straight_plan(4, 0.04, config.gait, yaw_rate=0.1),
                            config.mpc.sampling_period, config.gait)
    with pytest.raises(ValueError):
        capture_bound(tl, config, 1.0, np.zeros((2, 2)), (1.0, 0.0), 0.1)
    tl = _standing(config)
    with pytest.raises(ValueError):
        capture_bound(tl, config, 1.0, np.zeros((2, 2)), (0.0, 0.0), 0.1)
    with pytest.raises(ValueError):
        capture_bound(tl, config, 1.013, np.zeros((2, 2)), (1.0, 0.0), 0.1)
    with pytest.raises(ValueError):          # reacting before the push starts
        capture_bound(tl, config, 1.0, np.zeros((2, 2)), (1.0, 0.0), 0.1,
                      reaction=(0.9, np.zeros((2, 2))))


def test_bound_with_step_timing_is_at_least_the_fixed_one_and_mirrors():
    config = WalkingConfig()
    phases = phases_of(config, 4)
    dirs = (0, 90, 180, 270)
    fixed = capture_bounds(config, phases, dirs, 0.1)
    timed = capture_bounds(config, phases, dirs, 0.1, timing=True)
    assert np.all(timed >= fixed - 1e-9)
    assert np.all(fixed > 0)
    # half a cycle later the other foot is in the same phase: left and right swap (the walk
    # moves forward, so x differs a little: only the lateral columns are compared)
    np.testing.assert_allclose(fixed[2:, 1], fixed[:2, 3], rtol=1e-3)
    np.testing.assert_allclose(fixed[2:, 3], fixed[:2, 1], rtol=1e-3)


def test_direction_vectors_are_exact_on_the_axes():
    assert direction_vector(90) == (0.0, 1.0)
    assert direction_vector(180) == (-1.0, 0.0)
    assert direction_vector(45) == pytest.approx((math.sqrt(0.5), math.sqrt(0.5)))


# ---------------------------------------------------------------------- command line
def test_pushmap_command_writes_json_table_and_heat_maps(tmp_path):
    out = tmp_path / 'pm.json'
    rc = cli_main(['pushmap', '--phases', '2', '--directions', '0', '180', '--formulations',
                   'bounded', 'l1', '--step-timing', '--high', '16', '--bisection-steps', '1',
                   '--workers', '0', '--json', str(out), '--table', str(tmp_path / 'pm.md'),
                   '--plot', str(tmp_path / 'pm.png')])
    assert rc == 0
    data = json.loads(out.read_text())
    assert data['formulations'] == ['bounded', 'l1', 'l1+timing']
    assert np.array(data['survived']['l1']).shape == (2, 2)
    assert np.array(data['capture_bound']).shape == (2, 2)
    assert (tmp_path / 'pm.png').stat().st_size > 0
    assert '| l1+timing |' in (tmp_path / 'pm.md').read_text()


def test_pushmap_command_refuses_an_unknown_formulation(capsys):
    assert cli_main(['pushmap', '--formulations', 'l3', '--workers', '0']) == 1
    assert 'l3' in capsys.readouterr().err
