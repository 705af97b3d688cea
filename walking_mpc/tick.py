# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
One tick of :class:`~walking_mpc.mpc.WalkingMpc`: window -> QP -> plan, and what follows it.

:class:`TickSolver` solves the tick's QP(s) (the formulation's and, for the Section V-E
bounds or ``bounded`` itself, the fixed-feet (16) warm from the shifted active set), builds
the :class:`~walking_mpc.result.Plan` or the fallback, and finishes the tick (adapted feet,
footstep reports, divergence, kept plans). Everything it works on is given to its constructor
or to the call; ``mpc.py`` keeps the API, the timeline, the counters and the state handling.
"""
from __future__ import annotations

from functools import partial
import time

import numpy as np

from .history import PlanHistory
from .lipm import omega, zmp_from_state
from .params import WalkingConfig
from .qp.formulations import Bounded, Formulation
from .qp.objective import LmpcObjective
from .qp.qp import ActiveSet
from .qp.rows import t_matrix
from .qp.solvers.base import Backend
from .result import MpcResult, Plan, TickReport, step_reports
from .supports import clip_into_samples, SupportCache
from .window import Window

REPORT_AHEAD = 8    # steps reported beyond the window


class TickSolver:
    """
    The solve and the finish of one tick.

    :param config: The configuration in force.
    :param objective: H, g of (14) (:class:`~walking_mpc.qp.objective.LmpcObjective`).
    :param formulation: The formulation solved each tick.
    :param fixed_feet: The fixed-feet (16): ``formulation`` itself when it is ``bounded``,
        else the problem of the Section V-E bounds.
    :param backend: The formulation's solver; ``bound_backend`` the one of (16), kept warm.
    :param supports: The MPC's :class:`~walking_mpc.supports.SupportCache` (support hulls).
    :param plans: The MPC's kept plans: read for the warm start and the fallback, added to by
        :meth:`finish`.

    State: the active set of the last (16) (:attr:`bounded_active`, the warm start).
    """

    def __init__(self, config: WalkingConfig, objective: LmpcObjective,
                 formulation: Formulation, fixed_feet: Bounded, backend: Backend,
                 bound_backend: Backend, supports: SupportCache, plans: PlanHistory):
        self.config = config
        self.objective = objective
        self.formulation = formulation
        self.fixed_feet = fixed_feet
        self.backend = backend
        self.bound_backend = bound_backend
        self.supports = supports
        self.plans = plans
        self.N = objective.N
        self.T = config.mpc.sampling_period
        self.omega = omega(config.lipm.com_height, config.lipm.gravity)
        self.rectangle = config.mpc.zmp_rectangle
        self.directions = (config.penalty.directions('l1'), config.penalty.directions('linf'))
        fixed_feet.steady_rows = getattr(bound_backend, 'keeps_workspace', False)
        self.bounded_active: ActiveSet | None = None

    def solve(self, tick: int, win: Window, state, g, velocity_ref, t_start) -> MpcResult:
        """
        Window -> formulation.build -> backend.solve -> formulation.decode, for sample ``tick``.

        :return: The plan, or the fallback when no solution was accepted (``report.found``).
        """
        return self._solve(tick, win, state, g, velocity_ref, t_start)

    def _solve(self, tick, win, state, g, velocity_ref, t_start) -> MpcResult:
        form, fixed = self.formulation, self.fixed_feet
        sols, Z_fixed = [], None
        if form is fixed or form.exact_penalty:   # (16): itself, or the V-E bound's problem
            qp, sol = self._solve_fixed_feet(tick, win, state, g)
            sols.append(sol)
            if sol.found and form is not fixed:
                Z_fixed = fixed.decode(qp, sol.x)[0]
        if form is not fixed:
            qp = form.build(win, state, g, velocity_ref)
            sol = self.backend.solve(qp, change=self._jerk_variable(self.backend, form, qp,
                                                                    state))
            sols.append(sol)
        solve_time = sols[0].solve_time if len(sols) == 1 else sols[0].solve_time + \
            sols[1].solve_time
        update_time = time.perf_counter() - t_start - solve_time
        if sol.found:
            Z, dF = form.decode(qp, sol.x)
            res = self._result(tick, win, state, Z, self.objective.jerk(Z, state),
                               TickReport(True, sol.status, residual=sol.residual))
            res.plan.foot_displacement = dF
            if form.exact_penalty and Z_fixed is not None:     # NaN (not computed) otherwise
                res.report.set_xi_bounds(partial(exact_penalty_bounds, self.objective.Hh,
                                                 self.directions, win, Z_fixed, g))
        else:
            res = self.fallback(tick, win, state, sol.status, f'solver {sol.status} (residual '
                                f'{sol.residual:.2e})')
        rep = res.report
        rep.solve_time, rep.update_time = solve_time, update_time
        rep.iterations = sols[0].iterations if len(sols) == 1 else sols[0].iterations + \
            sols[1].iterations
        return res

    def _solve_fixed_feet(self, tick, win, state, g):
        """Solve (16) warm from the shifted active set; keep its active set for the next tick."""
        fixed, backend = self.fixed_feet, self.bound_backend
        qp = fixed.build(win, state, g)
        sol = backend.solve(qp, warm=self._shifted_active_set(tick, qp),
                            change=self._jerk_variable(backend, fixed, qp, state))
        # the bounds active at the optimum, also after F-F rows (their samples are free): the
        # first box QP after a double support then starts warm in DAQP's kept workspace
        ok = sol.found and sol.z_box is not None
        self.bounded_active = ActiveSet.from_multipliers(sol.z_box) if ok else None
        return qp, sol

    @staticmethod
    def _jerk_variable(backend, form, qp, state):
        """Offer the jerk as a better-conditioned variable to the backends that want it."""
        return form.jerk_variable(qp, state) if backend.wants_jerk_variable else None

    def _shifted_active_set(self, tick: int, qp) -> ActiveSet | None:
        """
        Warm start of (16): the previous tick's active bounds shifted by the samples since.

        Sample j now is sample j + 1 of the previous window, the last sample repeats. Only for
        the pure box QP of unchanged size (F-F rows change the structure).
        """
        active = self.bounded_active
        last = self.plans.last
        if active is None or qp.has_rows or len(active.state) != qp.n or \
                not self.config.mpc.warm_start or last is None:
            return None
        N = self.N
        gap = tick - last.tick                      # every gap >= N shifts to the last sample
        shift = np.minimum(np.arange(N) + gap, N - 1)
        return ActiveSet(active.state[np.concatenate([shift, N + shift])])

    def _rollout(self, state, jerk) -> np.ndarray:
        """States c_k .. c_{k+N} (N + 1, 3, 2) from the preview matrices (5), (6)."""
        pv = self.objective.pv
        com = np.empty((self.N + 1, 3, 2))
        com[0] = state
        com[1:, 0] = pv.P_ps @ state + pv.P_pu @ jerk      # (5), both axes at once
        com[1:, 1] = pv.P_vs @ state + pv.P_vu @ jerk      # (6)
        com[1:, 2] = pv.P_as @ state + pv.P_au @ jerk
        return com

    def _result(self, tick, win, state, Z, jerk, report: TickReport) -> MpcResult:
        lp = self.config.lipm
        plan = Plan(tick, tick * self.T, self.formulation.name, Z,
                    zmp_from_state(state, lp.com_height, lp.gravity), jerk, win,
                    lambda: self._rollout(state, jerk))
        return MpcResult(plan, report)

    def fallback(self, tick: int, win, state, status: str, reason: str) -> MpcResult:
        """
        Shift the previous ZMP plan by one sample, kept inside this window's supports.

        Each shifted sample is clipped into its support rectangle (single support: the foot;
        double support: the rectangle (11) at the predefined theta with margin d_z^s, inside
        the hull), then the jerks follow from U = P_zu^-1 (Z - P_zs c_k). So the published
        ZMP never leaves the support it reports, whatever the state. Without a previous plan
        the reference ZMP is used.
        """
        N = self.N
        last = self.plans.last
        if last is not None:              # sample k + 1 + j was sample j + gap of that plan
            gap = tick - last.tick
            Z = last.zmp[np.minimum(np.arange(N) + gap, N - 1)]
        else:
            Z = win.zmp_ref
        Z = clip_into_samples(Z, win, self.config)
        jerk = np.stack([self.objective.pv.jerk_from_zmp(Z[:, ax], state[:, ax])
                         for ax in range(2)], axis=1)
        return self._result(tick, win, state, Z, jerk,
                            TickReport(False, status, message=reason))

    def finish(self, res: MpcResult, win: Window, state, timeline) -> None:
        """Adapt the feet of ``timeline``, report footsteps and divergence, keep the plan."""
        tl = timeline
        for st, dF in res.plan.foot_displacement.items():
            step = tl.steps[st]
            xy = win.nominal[st] + dF     # F_i = F_hat_i + S dV_i (8)
            if xy[0] != step.actual[0] or xy[1] != step.actual[1]:   # else nothing changes
                tl.set_adapted(st, xy)
        steps = tl.steps           # an immutable tuple of frozen steps: the tick's snapshot
        first, last = int(win.step_a[0]), int(win.step_b[-1])
        # the steps around the window: the feet on the ground and REPORT_AHEAD beyond it,
        # reported from the snapshot when first read
        var = win.variable if self.formulation.adapts_feet else ()
        res.plan.set_footsteps(partial(step_reports, steps, first - 1, last + REPORT_AHEAD,
                                       self.T, var))
        # Divergence: the ZMP can only be in the window's supports and the capture point
        # runs away from it (xi' = omega (xi - z)); once xi is outside the hull of every
        # support of the window, no ZMP plan of this window brings the CoM back.
        cp = state[0] + state[1] / self.omega           # capture point
        outside = self._outside_support_hull(cp, steps, first, last)
        rep = res.report
        rep.capture_point_error = outside
        rep.diverging = outside > self.config.mpc.divergence_margin
        if rep.found or self.plans:
            self.plans.add(res.plan)

    def _outside_support_hull(self, cp, steps: tuple, first: int, last: int) -> float:
        """
        Compute how far [m] the capture point is outside the hull of the feet first..last.

        0 when inside (:meth:`~walking_mpc.supports.SupportCache.capture_point_outside`, which
        keeps the hull of each feet configuration).
        """
        sel = steps[first:last + 1]
        return self.supports.capture_point_outside(
            cp, np.array([s.actual for s in sel], dtype=float),
            np.array([s.ref[2] for s in sel], dtype=float), self.rectangle)[0]


def exact_penalty_bounds(Hh, directions: tuple, win: Window, Zfixed, g) -> tuple:
    """Section V-E bounds (l1, linf) on xi from the fixed-feet optimum (module docstring)."""
    if not win.variable:          # no variable foot: nothing can move, the bounds are 0
        return 0.0, 0.0
    grad = Hh @ Zfixed + g.reshape(2, -1).T                     # (H Z* + g)_j, (N, 2)
    T = t_matrix(win, win.variable)                             # (17)
    G = T[~win.ff].T @ grad[~win.ff]                            # per variable foot
    S1, Sinf = directions
    return float(max(0.0, np.max(-(G @ S1)))), float(np.sum(np.abs(G @ Sinf)))


__all__ = ['TickSolver', 'exact_penalty_bounds', 'REPORT_AHEAD']
