# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Identical inputs give identical outputs, bit for bit, whatever the hash seed (issue 11, item 5).

The same whole-body IK scenario (an unreachable CoM clamped at the limits: 200 ticks of bounded
QPs, ProxQP then the active-set polish) and the same closed-loop MPC scenarios (l1 and l-inf
with a push: foot adaptation, daqp warm starts; bounded in velocity mode) run in two fresh
interpreters with different ``PYTHONHASHSEED`` values; every float array they produce is
written as the ``float.hex`` of its elements and must be identical. ``PYTHONHASHSEED`` changes
the iteration order of sets of strings and, through the allocations it causes, the heap layout:
ProxQP's own points differ in their last bits with the heap layout (its vectorised kernels
depend on the alignment of its workspace), which once turned ``limited`` into
``solver_failed``.
"""
import json
import subprocess
import sys

import pytest

from helpers.process import REPO, subprocess_env


SCRIPT = r'''
import json, math, sys
import numpy as np
import pinocchio as pin
from walking_mpc.ik.model import load_robot
from walking_mpc.ik.solver import WholeBodyIk
from walking_mpc.params import WalkingConfig
from walking_mpc.simulation import Push, simulate


def hexes(values):
    return [float(v).hex() for v in np.asarray(values, dtype=float).reshape(-1)]


out = {}
nao = load_robot('nao')
ik = WholeBodyIk(nao)
q = nao.q_nominal
pin.framesForwardKinematics(nao.model, nao.data, q)
left = pin.SE3(nao.data.oMf[nao.left_sole_id])
right = pin.SE3(nao.data.oMf[nao.right_sole_id])
R = nao.data.oMf[nao.torso_id].rotation
yaw = math.atan2(R[1, 0], R[0, 0])
com = nao.com(q)
ik.initialize(com, left, right, yaw)
far = com + np.array([0.5, 0.0, 0.0])
statuses, qs = [], []
for _ in range(200):
    res = ik.solve(far, left, right, yaw, 0.01)
    statuses.append(res.status)
    qs.append(res.q)
out['ik'] = {'status': statuses, 'q': hexes(qs), 'limits': list(res.limits_active),
             'counts': dict(ik.qp_counts)}
for name, kwargs in [('l1', dict(push=Push(0.0, 1.0, 0.4, 0.4), duration=4.0)),
                     ('linf', dict(push=Push(0.0, 1.0, 0.4, 0.4), duration=4.0)),
                     ('bounded', dict(velocity_goal=(0.08, 0.0, 0.2), duration=4.0))]:
    cfg = WalkingConfig().replace(mpc={'formulation': name})
    log = simulate(cfg, **kwargs)
    out['mpc ' + name] = {
        'samples': hexes([s['com'] + s['com_vel'] + s['zmp'] + s['jerk'] for s in log.samples]),
        'zmp_plans': hexes([r.plan.zmp for r in log.results]),
        'feet': hexes([f['actual'] for f in log.footsteps]),
        'status': [t['status'] for t in log.ticks]}
json.dump(out, sys.stdout)
'''


def run(seed: int) -> dict:
    env = subprocess_env(PYTHONHASHSEED=str(seed))
    proc = subprocess.run([sys.executable, '-c', SCRIPT], cwd=REPO, env=env, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return json.loads(proc.stdout)


@pytest.mark.slow
def test_ik_and_mpc_are_bit_identical_across_hash_seeds():
    a, b = run(0), run(1)     # these two differed before the polish (solver_failed/limited)
    assert sorted(a) == sorted(b) == ['ik', 'mpc bounded', 'mpc l1', 'mpc linf']
    # the IK scenario exercises the bounded (ProxQP) path and is clamped, not failed
    assert a['ik']['counts']['proxqp'] > 100
    assert set(a['ik']['status'][-50:]) == {'limited'}
    for key in a:
        for field, values in a[key].items():
            assert len(values) > 0, (key, field)
            first = next((k for k, (x, y) in enumerate(zip(values, b[key][field])) if x != y),
                         None)
            assert values == b[key][field], (
                f'{key} {field}: differs first at element {first}: '
                f'{values[first] if first is not None else ""} vs '
                f'{b[key][field][first] if first is not None else ""}')


@pytest.mark.parametrize('seed', range(6))
def test_polish_box_qp_matches_quadprog_and_ignores_the_last_bits_of_the_start(seed):
    import numpy as np
    import quadprog

    from walking_mpc.ik.solver import polish_box_qp

    rng = np.random.default_rng(seed)
    n = 25
    A = rng.standard_normal((n, n))
    H = A @ A.T + 1e-3 * np.eye(n)
    g = 10.0 * rng.standard_normal(n)
    lo = -rng.uniform(0.01, 1.0, n)
    hi = rng.uniform(0.01, 1.0, n)
    # quadprog: min 1/2 x^T G x - a^T x s.t. C^T x >= b
    C = np.hstack([np.eye(n), -np.eye(n)])
    ref = quadprog.solve_qp(H, -g, C, np.concatenate([lo, -hi]))[0]
    active = np.sum((ref <= lo + 1e-9) | (ref >= hi - 1e-9))
    assert 0 < active < n                      # a real active-set problem
    starts = [ref + 1e-9 * rng.standard_normal(n) for _ in range(3)]
    starts.append(np.clip(ref + 1e-3 * rng.standard_normal(n), lo, hi))
    sols = [polish_box_qp(H, g, lo, hi, u0) for u0 in starts]
    for u in sols:
        assert u is not None
        np.testing.assert_allclose(u, ref, atol=1e-8)
        assert np.all(u >= lo) and np.all(u <= hi)
    assert len({u.tobytes() for u in sols}) == 1   # bit-identical from every start
