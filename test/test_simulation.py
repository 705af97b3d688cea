# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Closed-loop simulations: the paper's Section VI claims and plant consistency.

The support checks use geometry_check (independent of the constraint builder).
"""
import json
import subprocess
import sys

import numpy as np
import pytest

from geometry_check import corners, in_hull, in_rectangle
from walking_mpc.footsteps import straight_plan
from walking_mpc.params import WalkingConfig
from walking_mpc.simulation import Push, simulate

PUSH = Push(0.0, 1.0, 0.4, 0.4)      # +y, during the first (right) single support


def run(formulation, push=None, **plan_kw):
    cfg = WalkingConfig().replace(mpc={'formulation': formulation})
    plan = straight_plan(plan_kw.pop('steps', 10), plan_kw.pop('step_length', 0.04), cfg.gait,
                         **plan_kw)
    return simulate(cfg, plan, push=push)


def displacement(log):
    return np.array([np.hypot(*(np.array(f['actual'][:2]) - f['ref'][:2]))
                     for f in log.footsteps])


@pytest.mark.parametrize('formulation, push', [('bounded', None), ('l1', None), ('linf', None),
                                               ('l2', None), ('l1', PUSH), ('linf', PUSH),
                                               ('l2', PUSH)])
@pytest.mark.parametrize('yaw_rate', [0.0, 0.2])
def test_zmp_in_support_polygon_every_sample(formulation, yaw_rate, push):
    """
    Without push the plant's ZMP; with a push the planned ZMP z_{k+1} (the force shifts the
    plant's CoM, hence its C_z ZMP, between samples: the MPC only sees it at the next tick).
    """
    log = run(formulation, push, yaw_rate=yaw_rate)
    d = log.config.mpc.zmp_bounds
    feet = {f['index']: f['actual'] for f in log.footsteps}
    for k, s in enumerate(log.samples):
        if push is None:
            z = s['zmp']
        elif k == 0:
            continue
        else:
            z = log.results[k - 1].plan.zmp[0]
        if s['phase'] == 'single':
            (i,) = s['support']
            assert in_rectangle(z, *feet[i], d), (s['t'], z, feet[i])
        else:
            a, b = s['support']
            assert in_hull(z, [corners(*feet[a], d), corners(*feet[b], d)]), (s['t'], z)


def test_plant_zmp_matches_model_and_prediction():
    log = run('bounded')
    cfg = log.config
    k = cfg.lipm.com_height / cfg.lipm.gravity
    for s, s_next, r in zip(log.samples[:-1], log.samples[1:], log.results[:-1]):
        np.testing.assert_allclose(s['zmp'], np.array(s['com']) - k * np.array(s['com_acc']),
                                   atol=1e-12)
        np.testing.assert_allclose(r.plan.zmp[0], s_next['zmp'], atol=1e-9)   # z_{k+1} predicted


def test_steady_walking_is_periodic():
    log = run('bounded', steps=24)
    com = np.array([s['com'] for s in log.samples])
    period = 12                        # two steps of 0.6 s
    k0 = 40
    np.testing.assert_allclose(com[k0 + period, 1], com[k0, 1], atol=1e-4)
    np.testing.assert_allclose(com[k0 + period, 0] - com[k0, 0], 2 * 0.04, atol=1e-4)


def test_bounded_reports_divergence_under_push():
    log = run('bounded', PUSH)
    s = log.summary()
    assert s['diverged'] and s['max_foot_displacement'] == 0.0
    assert s['first_divergence_at'] is not None and s['first_divergence_at'] > PUSH.start


def test_l1_linf_without_push_never_move():
    for f in ('l1', 'linf'):
        assert displacement(run(f)).max() < 1e-9, f


def test_l2_moves_inward_without_push():
    log = run('l2')
    moved = [(f['ref'], f['actual']) for f in log.footsteps if f['index'] >= 2]
    inward = [abs(a[1]) < abs(r[1]) - 1e-5 for r, a in moved[:-1]]
    assert sum(inward) >= len(inward) - 1, moved


@pytest.mark.parametrize('formulation', ['l1', 'linf'])
def test_push_recovered_and_feet_back_on_references(formulation):
    log = run(formulation, PUSH)
    s = log.summary()
    assert not s['diverged']
    disp = displacement(log)
    assert disp.max() > 1e-3                      # the push moved a foot
    late = [f for f in log.footsteps if f['index'] >= 4]
    assert max(np.hypot(*(np.array(f['actual'][:2]) - f['ref'][:2])) for f in late) < 1e-9
    # and l2 under the same push keeps moving feet long after it
    l2 = displacement(run('l2', PUSH))
    assert l2[6:-1].min() > 1e-5


def test_cli_simulate_json(tmp_path):
    out = tmp_path / 'sim.json'
    png = tmp_path / 'sim.png'
    cmd = [sys.executable, '-m', 'walking_mpc.cli', 'simulate', '--formulation', 'l1',
           '--steps', '6', '--push', '0', '1', '0.4', '0.4', '--json', str(out), '--plot',
           str(png)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert {'params', 'samples', 'footsteps', 'ticks'} <= set(data)
    assert 'mpc.zmp_bounds_convention' in data['params']
    sample = data['samples'][0]
    assert {'t', 'com', 'com_vel', 'com_acc', 'zmp', 'jerk', 'phase', 'support'} <= set(sample)
    step = data['footsteps'][2]
    assert {'index', 'side', 'ref', 'actual', 'first_contact_sample',
            'last_contact_sample'} <= set(step)
    assert {'status', 'iterations', 'solve_time'} <= set(data['ticks'][0])
    # step 0 was down before the start: no synthetic touch-down time; step 1 "lands" as the
    # initial double support begins, at t = 0
    assert [f['touchdown_time'] for f in data['footsteps'][:2]] == [None, 0.0]
    assert data['footsteps'][2]['touchdown_time'] > 0.0
    assert png.stat().st_size > 10000
    assert 'largest foot displacement' in proc.stdout


def test_xi_bounds_are_not_computed_for_bounded_and_l2():
    """Section V-E bounds concern l1/linf; elsewhere they are NaN / None, never a fake 0."""
    import math
    from walking_mpc.params import WalkingConfig
    from walking_mpc.simulation import simulate
    for formulation, computed in (('bounded', False), ('l2', False), ('l1', True)):
        log = simulate(WalkingConfig().replace(mpc={'formulation': formulation}))
        s = log.summary()
        assert (s['max_xi_bound_l1'] is not None) == computed, formulation
        if computed:        # every tick with a foot that may move has its bound
            assert all(math.isfinite(r.report.xi_bound_l1) for r in log.results
                       if r.plan.window.variable)
        else:
            assert all(math.isnan(r.report.xi_bound_l1) and math.isnan(r.report.xi_bound_linf)
                       for r in log.results), formulation


@pytest.mark.parametrize('ff_mode', ['theta', 'two_theta', 'hull'])
@pytest.mark.parametrize('initial_ds', [0.4, 0.6])
def test_exact_penalties_never_move_a_foot_without_a_push(ff_mode, initial_ds):
    """l1 (20) and l-inf (21) are exact: without a push every foot lands on its reference."""
    from walking_mpc.footsteps import straight_plan
    from walking_mpc.params import WalkingConfig
    from walking_mpc.simulation import simulate
    for formulation in ('l1', 'linf'):
        cfg = WalkingConfig().replace(mpc={'formulation': formulation, 'ff_mode': ff_mode},
                                      gait={'initial_double_support_duration': initial_ds})
        log = simulate(cfg, straight_plan(15, 0.04, cfg.gait))
        s = log.summary()
        assert not s['fallen'] and s['steps_taken'] == 15
        assert s['max_foot_displacement'] < 1e-7, (formulation, s['max_foot_displacement'])
        # with a margin: the final double support ramps to the mid-point (its reference used
        # to overshoot to theta 2/3 and come back, which lifted the l-inf bound to 3552)
        assert s['max_xi_bound_linf'] < 0.85 * cfg.penalty.linf_xi, s['max_xi_bound_linf']
        assert s['max_xi_bound_l1'] < 0.85 * cfg.penalty.l1_xi, s['max_xi_bound_l1']


def test_steps_taken_stop_at_the_fall():
    """A walk that falls (3 N on fixed feet) counts the steps landed before the fall only."""
    log = run('bounded', Push(0.0, 3.0, 1.0, 0.4))
    s = log.summary()
    assert s['fallen'] and s['fall_time'] is not None
    T = log.config.mpc.sampling_period
    # a step touched down at the very tick the robot was taken as fallen: it is not taken
    assert any(f['landed'] and f['index'] >= 2 and f['touchdown_time'] >= s['fall_time'] - 1e-9
               for f in log.footsteps)
    # independently: steps (after the two initial feet) in the support of a plant sample
    # strictly before the fall
    before = {i for x in log.samples if x['t'] < s['fall_time'] - 1e-9 for i in x['support']}
    assert s['steps_taken'] == len({i for i in before if i >= 2})
    assert s['steps_taken'] == sum(1 for f in log.footsteps if f['first_contact_sample'] is not
                                   None and f['index'] >= 2 and
                                   f['first_contact_sample'] * T < s['fall_time'] - 1e-9)


def test_feet_back_on_reference_only_before_the_fall():
    """The feet are "back" only if the step that lands on its reference does so before a fall."""
    from walking_mpc.simulation import SimulationLog
    log = SimulationLog(WalkingConfig(), 'l1')

    def step(i, td, dy):
        return {'index': i, 'side': 'left' if i % 2 else 'right', 'ref': [0.04 * i, 0.05, 0.0],
                'actual': [0.04 * i, 0.05 + dy, 0.0], 'landed': True,
                'touchdown_time': None if i < 2 else td}
    log.footsteps = [step(0, None, 0.0), step(1, None, 0.0), step(2, 0.8, 0.01),
                     step(3, 1.5, 0.0)]
    s = log.summary()
    assert s['feet_back_on_reference_at'] == 1.5 and s['steps_taken'] == 2
    log.fall_time = 1.5            # fell as step 3 touched down
    s = log.summary()
    assert s['feet_back_on_reference_at'] is None and s['steps_taken'] == 1
    log.fall_time = 1.6
    assert log.summary()['feet_back_on_reference_at'] == 1.5
