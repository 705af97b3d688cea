# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The LIPM capturability bound of a push: the largest impulse any controller could survive.

For the LIPM (1) with a force f on the CoM the capture point xi = c + c'/omega obeys

    xi' = omega (xi - z) + f / (m omega) = omega (xi - z_eff),   z_eff = z - f / (m omega^2),

so over an interval dt with constant z and f, xi_{k+1} = a xi_k + (1 - a) z_eff_k with
a = exp(omega dt). Given the state when the push starts (from the unpushed walk), the timeline's
step timing and the step limits (the ZMP rectangle d_z of each foot, the safety zones (13) of
each step not landed yet relative to its predecessor), the push J d (J >= 0 [N s] over
``duration``) is *capturable* when there exist ZMP values z_k in the support of each interval
and footstep positions in their safety zones such that, at the touch-down of the last step
considered (``steps_ahead`` steps after the swing in progress), the capture point lies in the
hull of the last two feet: the robot can then stand (Koolen et al. 2012, N-step capturability).

The ZMP is a free piecewise-constant signal here (the MPC's is the output of piecewise-constant
jerks, lagging the state's acceleration), which is why this is an *upper* bound on what the
LMPC can survive. Straight walks only (every yaw 0): the rectangles and safety zones are then
axis-aligned boxes; the double-support hull (and the final one) is relaxed to its bounding box
(a larger set: the bound stays an upper bound), so x and y decouple, and each is one linear
program ``max J`` (scipy's HiGHS): the
capturable J of an axis form an interval [0, J_axis] (a convex set containing 0), and
J_max = min over the axes. In x the double-support hull of two feet is [min - back, max +
front]: the program is solved with every step forward of its predecessor and with every step
backward and the better one kept (a mixed order is not tried). In y the safety zone's inner
bound keeps each foot on its side (no crossing), so the order is known.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import linprog

from .footsteps import safety_zone_box
from .footsteps.timeline import Support, Timeline
from .lipm import omega as lipm_omega
from .params import WalkingConfig

J_CAP = 1e3          # [N s] J is bounded by this in the LP (a push beyond is never asked)
SUBSTEPS = 5         # grid intervals per MPC sample


def capture_bound(timeline: Timeline, config: WalkingConfig, t0: float, state: np.ndarray,
                  direction, duration: float, steps_ahead: int = 3,
                  substeps: int = SUBSTEPS, reaction=None, steps_out: dict | None = None,
                  fraction: float = 0.5) -> float:
    """
    Largest impulse [N s] along ``direction`` from ``t0`` that the LIPM can still capture.

    :param timeline: The walk's timeline at t0 (its steps with touch-down <= t0 are landed
        at their actual positions; the others are free within their safety zones).
    :param config: Configuration (LIPM, ZMP rectangle d_z, safety zone, sampling period).
    :param t0: Push start [s], a multiple of T / ``substeps``.
    :param state: (>= 2, 2) CoM position and velocity at t0 (unpushed).
    :param direction: (2,) push direction (normalised here).
    :param duration: Push duration [s] (the force is J / duration).
    :param steps_ahead: Steps considered after the first one not landed at t0.
    :param reaction: None: the ZMP and the steps react at t0 (the free bound). Or (t1,
        state1): the *sampled* bound of a controller that sees the state at the samples only,
        with t1 the first sample after t0 and state1 the unpushed state then; until t1 the
        plant runs on the jerk planned before the push (the unpushed walk's), so at t1 the
        push has added J d / (m D) (tau^2 / 2 + tau (t1 - t0 - tau)) to the CoM and
        J d / (m D) tau to its velocity, tau = min(t1, t0 + D) - t0 (exact: the plant adds
        the push's acceleration to the commanded one); from t1 on as the free bound, the
        steps landed by t1 fixed at their positions.
    :return: J_max [N s] (0 if even the unpushed state is not capturable; ``J_CAP`` if no
        limit was found below it).
    :raises ValueError: On a turning walk (some yaw not 0) or a malformed input.
    """
    T = config.mpc.sampling_period
    dt = T / substeps
    if any(abs(float(s.ref[2])) > 1e-12 for s in timeline.steps):
        raise ValueError('the capturability bound is computed for straight walks (yaw 0)')
    d = np.asarray(direction, dtype=float)
    if d.shape != (2,) or not np.linalg.norm(d) > 0 or not duration > 0:
        raise ValueError('direction must be a non-zero (2,) vector and duration > 0')
    d = d / np.linalg.norm(d)
    state = np.asarray(state, dtype=float)
    w = lipm_omega(config.lipm.com_height, config.lipm.gravity)
    m = config.lipm.mass
    # xi at the start of the LP (t0, or t1 for the sampled bound) and its part per unit J
    extra = 0.0
    start, xi0 = t0, state[0] + state[1] / w
    if reaction is not None:
        t1, state1 = float(reaction[0]), np.asarray(reaction[1], dtype=float)
        if not t0 - 1e-9 <= t1:
            raise ValueError(f'reaction time {t1} is before the push start {t0}')
        tau = min(t1, t0 + duration) - t0
        a = 1.0 / (m * duration)                     # acceleration per unit J [1/(kg s)]
        extra = a * (0.5 * tau * tau + tau * (t1 - t0 - tau) + tau / w) * d
        start, xi0 = t1, state1[0] + state1[1] / w
    k0 = int(round(start / dt))
    if abs(k0 * dt - start) > 1e-9 or abs(round(t0 / dt) * dt - t0) > 1e-9:
        raise ValueError(f'push start {t0} is not on the grid of {dt} s')
    n_push = max(0, int(round((t0 + duration - start) / dt))) if reaction is not None else \
        max(1, int(round(duration / dt)))
    steps = timeline.steps
    tick0 = int(math.floor(start / T + 1e-9))
    first_free = next((i for i, s in enumerate(steps) if s.touchdown > tick0), None)
    if first_free is None:
        last = len(steps) - 1
        end_tick = tick0 + 1
    else:
        last = min(first_free + steps_ahead, len(steps) - 1)
        end_tick = steps[last].touchdown
    n = max(end_tick * substeps - k0, n_push, 1)
    free = [] if first_free is None else list(range(first_free, last + 1))
    phases = timeline.phases(tick0, (k0 + n) // substeps - tick0 + 1)
    kinds = []
    for k in range(k0, k0 + n):
        ph = phases[k // substeps - tick0]
        kinds.append((ph.support, ph.a, ph.b))
    out = math.inf
    extra = np.broadcast_to(np.asarray(extra, dtype=float), (2,))
    rect = config.mpc.zmp_rectangle
    args = []
    for ax in range(2):
        lo_edge = -(rect.back if ax == 0 else rect.right)
        hi_edge = rect.front if ax == 0 else rect.left
        best = 0.0
        orders = (1.0, -1.0) if ax == 0 else (None,)
        for order in orders:
            a_ = (ax, order, steps, free, last, kinds, n, n_push, dt, w, m, xi0[ax], d[ax],
                  duration, lo_edge, hi_edge, config, extra[ax])
            jm = _axis_lp(*a_)
            args.append((jm, a_))
            best = max(best, jm)
        out = min(out, best)
    if steps_out is not None and out > 0:
        # the footsteps that capture fraction * J_max with the least l1 change per axis
        J = min(out, J_CAP) * fraction
        for ax in range(2):
            sols = [_axis_lp(*a_, fix_j=J) for jm, a_ in args if a_[0] == ax and jm >= J]
            sols = [r for r in sols if r is not None]
            if not sols:
                return float(out)
            _, xy = min(sols, key=lambda r: r[0])
            for st, v in xy.items():
                steps_out.setdefault(st, [0.0, 0.0])[ax] = v
    return float(out)


def _axis_lp(ax, order, steps, free, last, kinds, n, n_push, dt, w, m, xi0, dax, duration,
             lo_edge, hi_edge, config, extra=0.0, fix_j=None):
    """Solve max J on one axis (see the module docstring); 0 if infeasible even at J = 0."""
    nf = len(free)
    col = {s: n + i for i, s in enumerate(free)}
    nv = n + nf + 1
    jc = nv - 1
    A, b = [], []

    def pos(s):
        """Return (coefficients, constant) of F_s on this axis."""
        if s in col:
            return {col[s]: 1.0}, 0.0
        return {}, float(steps[s].actual[ax])

    def row(terms: dict, const: float, upper: float):
        """Add the row sum(terms) + const <= upper."""
        r = np.zeros(nv)
        for c, v in terms.items():
            r[c] += v
        A.append(r)
        b.append(upper - const)

    def lin(*parts):
        """Sum (sign, (coefficients, constant)) parts."""
        terms, const = {}, 0.0
        for sign, (t, c) in parts:
            for key, v in t.items():
                terms[key] = terms.get(key, 0.0) + sign * v
            const += sign * c
        return terms, const

    zk = lambda k: ({k: 1.0}, 0.0)      # noqa: E731
    for k, (support, a_, b_) in enumerate(kinds):
        if support == Support.SINGLE or a_ == b_:
            lo_feet, hi_feet = [a_], [a_]
        elif ax == 1:           # y: the left foot is the upper one (no crossing)
            left = a_ if steps[a_].side == 'left' else b_
            right = b_ if left == a_ else a_
            lo_feet, hi_feet = [right], [left]
        else:                   # x: the order chosen for this program
            back, front = (a_, b_) if order > 0 else (b_, a_)
            lo_feet, hi_feet = [back], [front]
        for s in lo_feet:       # z_k >= F_s + lo_edge
            t, c = lin((1, pos(s)), (-1, zk(k)))
            row(t, c + lo_edge, 0.0)
        for s in hi_feet:       # z_k <= F_s + hi_edge
            t, c = lin((1, zk(k)), (-1, pos(s)))
            row(t, c - hi_edge, 0.0)
    # safety zones (13) of the free steps (yaw 0: R = I) and the order of the x program
    for s in free:
        flo, fhi = safety_zone_box(config.gait, steps[s - 1].side)
        t, c = lin((1, pos(s)), (-1, pos(s - 1)))
        row(t, c, fhi[ax])
        row({key: -v for key, v in t.items()}, -c, -flo[ax])
        if ax == 0 and order is not None:     # order (F_s - F_{s-1}) >= 0
            row({key: -order * v for key, v in t.items()}, -order * c, 0.0)
    # xi_n = a^n xi0 + sum_k a^(n-1-k) (1 - a) (z_k - f_k / (m w^2)), f_k = J dax / duration
    a = math.exp(w * dt)
    coef = a ** np.arange(n - 1, -1, -1) * (1.0 - a)     # weights of z_k
    xi_terms = {k: float(coef[k]) for k in range(n)}
    xi_terms[jc] = -float(coef[:n_push].sum()) * dax / (duration * m * w * w) + \
        a ** n * extra                    # the sampled bound: xi(t1) moved by J extra
    xi_const = a ** n * xi0
    # terminal: xi_n in the hull of the last two feet on this axis
    pa, pb = last - 1, last
    if ax == 1:
        left = pa if steps[pa].side == 'left' else pb
        lo_f, hi_f = (pb if left == pa else pa), left
    else:
        lo_f, hi_f = (pa, pb) if (order or 1.0) > 0 else (pb, pa)
    t, c = lin((1, (xi_terms, xi_const)), (-1, pos(hi_f)))
    row(t, c - hi_edge, 0.0)
    t, c = lin((1, pos(lo_f)), (-1, (xi_terms, xi_const)))
    row(t, c + lo_edge, 0.0)
    cost = np.zeros(nv)
    cost[jc] = -1.0
    bounds = [(None, None)] * (nv - 1) + [(0.0, J_CAP)]
    if fix_j is None:
        res = linprog(cost, A_ub=np.array(A), b_ub=np.array(b), bounds=bounds, method='highs')
        if res.status != 0:
            return 0.0
        return float(res.x[jc])
    # the footsteps of least l1 change from their references that capture J = fix_j:
    # min sum t_s, t_s >= +-(F_s - ref_s), J fixed
    A = np.array(A)
    A = np.hstack([A, np.zeros((A.shape[0], nf))])
    extra_rows, extra_b = [], []
    for i, st in enumerate(free):
        for sign in (1.0, -1.0):
            r = np.zeros(nv + nf)
            r[col[st]] = sign
            r[nv + i] = -1.0
            extra_rows.append(r)
            extra_b.append(sign * float(steps[st].ref[ax]))
    A = np.vstack([A] + extra_rows) if extra_rows else A
    b = list(b) + extra_b
    cost = np.zeros(nv + nf)
    cost[nv:] = 1.0
    bounds = [(None, None)] * (nv - 1) + [(fix_j, fix_j)] + [(0.0, None)] * nf
    res = linprog(cost, A_ub=A, b_ub=np.array(b), bounds=bounds, method='highs')
    if res.status != 0:
        return None
    return float(res.fun), {st: float(res.x[col[st]]) for st in free}


__all__ = ['capture_bound', 'J_CAP', 'SUBSTEPS']
