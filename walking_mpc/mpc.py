"""
The walking pattern generator: one LMPC solve per tick.

``WalkingMpc.step(state, tick=k)`` takes the CoM state c_k (3 x 2: position, velocity,
acceleration; columns x, y) at sample k (time t_k = k T), builds the preview window from the
timeline, solves the selected formulation, and returns an :class:`MpcResult`: the ZMP
Z = (z_{k+1} .. z_{k+N}), the jerks U = P_zu^-1 (Z - P_zs c_k), the CoM trajectory, the
footsteps with their adapted positions F_i = F_i^ref + S dV_i (8), and the solver report. The
first jerk is the command for [k, k+1].

Time comes from the caller's clock, not from the number of calls: ``tick`` is the sample the
call solves for (:meth:`WalkingMpc.tick_at` maps a time to it); without it the call solves
the sample after the previous one. Skipped samples (a late or missed tick) advance the
timeline as if their ticks had run: steps that touched down meanwhile land at the positions
the last solve adapted them to, and the open-loop prediction and the fallback read the
previous plan at the right sample. Ticks only go forward (:class:`TickError`).

A failed solve never raises out of ``step``: the result is the previous plan shifted by one
sample (``fallback = True``) and says why. With fixed feet (``bounded``/``jerk``) the QP is
always feasible (boxes); a push the feet cannot absorb shows up as divergence: the current
capture point outside the hull of every support of the window (``diverging``), from where no
ZMP plan of this window brings the CoM back.

The tick reads as window -> ``formulation.build`` -> ``backend.solve`` ->
``formulation.decode`` (:mod:`walking_mpc.qp.formulations`, :mod:`walking_mpc.qp.solvers`);
the result is a :class:`~walking_mpc.result.Plan` and a :class:`~walking_mpc.result.TickReport`.

Exact penalty (Section V-E): with the fixed-feet optimum Z*, the gradient of the optimal
value with respect to the centre of sample j's rectangle is (H Z* + g)_j (envelope theorem).
Through T of (17) this gives the gradient G_i with respect to each variable foot; (20) keeps
the feet fixed iff xi >= max_(i, s) -(S^T G_i)_s and (21) iff xi >= sum |S^T G| (the dual
norms of l1 and l-inf). Both bounds are reported each tick.
"""
from __future__ import annotations

from functools import partial
import math
import time

import numpy as np

from .exceptions import ConfigError, StateError, TickError, WalkingMpcError
from .footsteps import Footstep, FootstepPlan, Timeline, straight_plan, validate_plan
from .history import PLANS_KEPT, PlanHistory
from .lipm import check_state, omega, state_matrices
from .params import WalkingConfig
from .qp.formulations import Bounded, make_formulation
from .qp.objective import LmpcObjective
from .qp.qp import ActiveSet
from .qp.rows import t_matrix
from .qp.solvers import make_backend
from .result import MpcResult, Plan, StepReport, TickReport
from .supports import cached_hull_facets, clip_into_samples
from .velocity import VelocityPlanner, reference_velocity
from .window import Window, WindowBuilder

REPORT_AHEAD = 8    # steps reported beyond the window
_SHIFTS: dict = {}  # (N, samples since the last plan) -> index of the shifted active set


class WalkingMpc:
    """
    Walking pattern generator: window -> formulation -> backend -> plan, once per tick.

    :param config: validated configuration.
    :param plan: footstep plan (footstep mode); without plan and goal the robot stands on feet
        placed symmetrically about the origin.
    :param backend_factory: ``factory(name, tolerance, max_iterations) -> Backend`` (default
        :func:`walking_mpc.qp.solvers.make_backend`), the seam to inject a solver.
    """

    def __init__(self, config: WalkingConfig | None = None, plan: FootstepPlan | None = None,
                 backend_factory=make_backend):
        self.config = config or WalkingConfig()
        self.config.validate()
        self.T = self.config.mpc.sampling_period
        self.N = self.config.mpc.horizon_steps
        self.objective = LmpcObjective.from_config(self.config)
        self._backend_factory = backend_factory
        self._make_formulations()
        self._make_backends()
        self.tick = 0               # the next sample to solve
        self.fallen = False
        self._diverging_since: int | None = None
        self.velocity_goal: np.ndarray | None = None
        self._planner = None
        self._plans = PlanHistory(self.N, self.T, PLANS_KEPT)     # the last plans, by tick
        self.failures = 0
        self.fallbacks = 0
        self.stopping = False
        self._bounded_active: ActiveSet | None = None
        A, B, _, _, _ = state_matrices(self.T, self.config.lipm.com_height,
                                       self.config.lipm.gravity)
        self._A, self._B = A, B
        self._omega = omega(self.config.lipm.com_height, self.config.lipm.gravity)
        if plan is None:
            plan = straight_plan(0, 0.0, self.config.gait, start_time=0.0)
            plan = FootstepPlan(plan.steps[:2], 0.0, plan.frame_id)
        self.set_plan(plan, restart=True)

    def _make_formulations(self) -> None:
        """Create the window builder, the formulation and the fixed-feet (16) of Section V-E."""
        self.formulation = make_formulation(self.config.mpc.formulation, self.objective,
                                            self.config)
        self._windows = WindowBuilder(self.N, self.config.mpc)
        self._rectangle = self.config.mpc.zmp_rectangle
        self._hulls = {}            # (timeline version, first, last) -> support hull facets
        self._directions = (self.config.penalty.directions('l1'),
                            self.config.penalty.directions('linf'))
        self._fixed_feet = self.formulation if isinstance(self.formulation, Bounded) else \
            Bounded(self.objective, self.config)

    def _make_backends(self) -> None:
        """Create one backend per QP kept warm: the formulation's and the fixed-feet (16)."""
        m = self.config.mpc
        self._backend = self._backend_factory(m.solver, m.solver_tolerance, m.max_iterations)
        self._bound_backend = self._backend_factory(m.solver, m.solver_tolerance,
                                                    m.max_iterations)

    def restore(self, timeline: Timeline, tick: int, cold: bool = False) -> None:
        """
        Continue from a recorded timeline at sample ``tick`` (a replay, a benchmark instance).

        The timeline is copied. The plans kept stay, so a replay in walking order warm-starts
        as the live loop does; ``cold`` replaces the backends by fresh ones (a cold start).
        """
        self.timeline = timeline.copy()
        self.tick = int(tick)
        if cold:
            self._make_backends()

    # ------------------------------------------------------------------ inputs
    @property
    def time(self) -> float:
        """Time of the next tick to solve [s] (``tick * T``)."""
        return self.tick * self.T

    @property
    def _last(self) -> Plan | None:
        """The last plan kept, None before the first good solve."""
        return self._plans.last

    def tick_at(self, t: float) -> int:
        """
        Sample whose period [k T, (k + 1) T) holds the time ``t`` [s] (a late tick's sample).

        :param t: Time since the timeline's origin (sample 0) [s].
        :return: k = floor(t / T), with 1e-6 T of tolerance for rounding.
        """
        return int(math.floor(t / self.T + 1e-6))

    def set_plan(self, plan: FootstepPlan, restart: bool = False) -> None:
        """
        Use a footstep plan (footstep mode). The previous plan stays if this one is refused.

        :param restart: replace the whole timeline (at construction); otherwise landed steps
            are kept and the plan must connect to the current feet.
        :raises PlanError: If the plan breaks a rule.
        """
        validate_plan(plan, self.config.gait, self.T)
        if restart:
            self.timeline = Timeline.from_plan(plan, self.T, self.config.gait)
        else:
            lock = int(np.floor(self.config.mpc.lock_time / self.T + 1e-9))
            new = self.timeline.copy()
            new.apply_plan(plan, self.tick, lock)
            self.timeline = new
        self.velocity_goal = None
        self.stopping = False

    def set_velocity_goal(self, vx: float, vy: float, wz: float) -> None:
        """
        Follow a velocity goal (velocity mode, Herdt et al. 2010) from the next step on.

        :raises StateError: If a component is not finite.
        """
        goal = np.array([vx, vy, wz], dtype=float)
        if goal.shape != (3,) or not np.all(np.isfinite(goal)):
            raise StateError(f'velocity goal {goal} is not finite')
        if self._planner is None:
            self._planner = VelocityPlanner(self.config.gait, self.T)
        self.velocity_goal = goal
        self.stopping = False

    def update_config(self, config: WalkingConfig) -> None:
        """
        Apply runtime parameter changes (formulation, gains, margins, solver).

        :raises ConfigError: If a read-only parameter (QP sizes, model) changes.
        """
        config.validate()
        for g, name in (('mpc', 'sampling_period'), ('mpc', 'horizon_steps'),
                        ('lipm', 'com_height'), ('lipm', 'gravity')):
            if getattr(getattr(config, g), name) != getattr(getattr(self.config, g), name):
                raise ConfigError(f'{g}.{name}', getattr(getattr(config, g), name),
                                  'read-only: it changes the QP dimensions or model')
        old = self.config
        self.config = config
        m, o = config.mpc, old.mpc
        if (m.alpha, m.beta, m.gamma) != (o.alpha, o.beta, o.gamma):
            self.objective.set_gains(m.alpha, m.beta, m.gamma)
        if config != old:
            self._make_formulations()
        solver_new = (m.solver, m.solver_tolerance, m.max_iterations)
        if solver_new != (o.solver, o.solver_tolerance, o.max_iterations):
            self._make_backends()
        if config.gait != old.gait and self._planner is not None:
            self._planner = VelocityPlanner(config.gait, self.T)

    # ------------------------------------------------------------------ the tick
    def predicted_state(self, tick: int | None = None) -> np.ndarray | None:
        """
        Return the state at sample ``tick`` predicted by the previous plan (open loop).

        :param tick: Sample (default: the next tick, ``self.tick``); beyond the previous
            window the last planned state is integrated with zero jerk.
        :return: (3, 2) state, or None before the first solve.
        """
        return self._plans.predicted_state(self.tick if tick is None else int(tick))

    def state_at(self, t: float) -> np.ndarray | None:
        """
        Return the state at time ``t`` [s] on the plan in force then (piecewise-constant jerk).

        The plan in force at t is the newest of the last few plans that starts at or before
        t (:meth:`PlanHistory.plan_at`); before the oldest one's first sample its first jerk
        is used backwards; beyond a plan's window, zero jerk.

        :return: (3, 2) state, or None before the first solve.
        """
        return self._plans.state_at(t)

    def _plan_at(self, t: float) -> Plan | None:
        """Return the plan in force at time ``t`` [s]: the newest one starting at or before t."""
        return self._plans.plan_at(t)

    def advance_state(self, state, t0: float, t1: float) -> np.ndarray:
        """
        Integrate a state from ``t0`` to ``t1`` [s] along the jerk commanded meanwhile.

        The interval is split at the samples (piecewise-constant jerk, exact for the LIPM);
        each piece takes the jerk of the plan in force then; beyond a plan's window the jerk
        is its last sample's, zero without a plan. ``t1 < t0`` integrates backwards
        (:meth:`PlanHistory.advance_state`).
        """
        return self._plans.advance_state(state, t0, t1)

    def step(self, state=None, tick: int | None = None, replace: bool = False) -> MpcResult:
        """
        Solve the tick of sample ``tick`` (time ``tick * T``); the next call's default is after it.

        :param state: (3, 2) CoM state at that sample; None runs open loop on the previous
            prediction for that sample (or rest at the feet' midpoint at the first tick).
        :param tick: The sample to solve, from the caller's clock (:meth:`tick_at`); default
            the sample after the previous call's. Samples skipped in between advance the
            timeline as if they had been solved (see the module docstring).
        :param replace: Allow ``tick`` to be the sample solved last, solved again with a newer
            state (a tick that planned ahead, then its sample's own tick).
        :return: MpcResult (never raises for solver failures).
        :raises StateError: If ``state`` is malformed (nothing is changed then).
        :raises TickError: If ``tick`` was already solved (nothing is changed then).
        """
        k = self.tick if tick is None else int(tick)
        again = replace and self._last is not None and k == self._last.tick
        if k < self.tick and not again:
            raise TickError(f'sample {k} is already solved: the next sample is {self.tick} '
                            '(ticks only go forward)')
        if again:
            self.tick = k
        if state is None:
            state = self.predicted_state(k)
            if state is None:
                state = self.rest_state()
        state = check_state(state)
        t_start = time.perf_counter()
        skipped = k - self.tick
        self.tick = k
        cfg = self.config
        velocity_ref = None
        self.timeline.land(k)       # before planning: the planner's cache sees the landings
        if self.velocity_goal is not None and not self.fallen:    # no steps while down
            self._planner.update(self.timeline, k, tuple(self.velocity_goal), self.N)
            velocity_ref = reference_velocity(self.timeline, k, self.N,
                                              self._planner.achievable_goal(self.velocity_goal))
        win = self._windows.build(self.timeline, k, adapt_feet=self.formulation.adapts_feet)
        g = self.objective.gradient(state, win.zmp_ref, velocity_ref)
        try:
            result = self._solve(win, state, g, velocity_ref, t_start)
        except WalkingMpcError as exc:
            result = self._fallback(win, state, 'error', f'{type(exc).__name__}: {exc}')
        result.report.skipped = skipped
        self._finish(result, win, state)
        if not result.report.found and self.failures >= cfg.mpc.stop_after_failures and \
                not self.stopping:
            self._stop_walking()
            result.report.message += (f'; {self.failures} consecutive failures: stopping '
                                      '(one final step beside the stance foot)')
        self._check_fall(result, state)
        self.tick += 1
        return result

    def rest_state(self) -> np.ndarray:
        """Return the CoM at rest above the midpoint of the two feet on the ground."""
        state = np.zeros((3, 2))
        st = self.timeline.steps
        i = self.timeline.last_landed(self.tick)
        state[0] = 0.5 * (st[i - 1].actual + st[i].actual)
        return state

    def _check_fall(self, res: MpcResult, state) -> None:
        """
        Fall detection: diverging for ``mpc.fall_timeout`` means the robot is down.

        From then on no step is planned (the feet not yet landed are dropped, the robot
        stands on the last two landed steps) and every tick returns the stand-still plan
        over those supports (the QP over the standing double support), flagged ``fallen``,
        until the capture point is back inside the supports or :meth:`reinitialise` is
        called.
        """
        timeout = self.config.mpc.fall_timeout
        if not res.report.diverging:
            self._diverging_since = None
            self.fallen = False
            return
        if self._diverging_since is None:
            self._diverging_since = res.plan.tick
        res.report.fallen = self.fallen
        if self.fallen or timeout <= 0.0 or \
                (res.plan.tick - self._diverging_since) * self.T + 1e-9 < timeout:
            return
        self.fallen = True
        self._hold_feet()
        res.report.fallen = True
        res.report.message = (f'fallen: diverging since t={self._diverging_since * self.T:.2f} '
                              f's (>= fall_timeout {timeout} s); steps stopped, standing plan '
                              'held')

    def _hold_feet(self) -> None:
        """Drop every step not yet landed: the robot stands on the last two landed steps."""
        self.timeline.replace_future(self.timeline.last_landed(self.tick), ())
        self.velocity_goal = None
        self.stopping = True

    def reinitialise(self, state, tick: int | None = None, feet=None) -> None:
        """
        Start again standing, with the feet under a measured CoM (restart, plant reset).

        :param state: (3, 2) measured CoM state (only the position is used for the feet).
        :param tick: Sample of the restart (default: the next sample).
        :param feet: Optional ((x, y, yaw) left, (x, y, yaw) right) measured soles; default
            both feet at ``gait.step_width`` / 2 beside the CoM, with the current heading.
        :raises StateError: If ``state`` or ``feet`` is malformed (nothing changed then).
        """
        state = check_state(state)
        k = self.tick if tick is None else int(tick)
        if k < self.tick:
            raise TickError(f'sample {k} is before the next sample {self.tick}')
        if feet is None:
            yaw = float(self.timeline.headings(max(self.tick - 1, 0), 1)[0])
            half = 0.5 * self.config.gait.step_width
            n = np.array([-np.sin(yaw), np.cos(yaw)])
            left = (*(state[0] + half * n), yaw)
            right = (*(state[0] - half * n), yaw)
        else:
            left, right = (tuple(float(v) for v in f) for f in feet)
            if not np.all(np.isfinite(left + right)) or len(left + right) != 6:
                raise StateError(f'feet {feet} must be two finite (x, y, yaw)')
        steps = [Footstep('right', *right), Footstep('left', *left)]
        plan = FootstepPlan(steps, k * self.T, self.config.gait.frame_id)
        self.timeline = Timeline.from_plan(plan, self.T, self.config.gait)
        self.tick = k
        self._plans.clear()
        self._bounded_active = None
        self.failures = 0
        self.fallen = False
        self._diverging_since = None
        self.velocity_goal = None
        self.stopping = False

    def _stop_walking(self) -> None:
        """
        Stop the walk within one step.

        A zero velocity goal keeps the swing target, adds one final step beside it at the
        nominal width and drops the rest of the plan (after K failures, a stop-within-N-steps
        plan). ``stopping`` stays set until a new plan or goal is given.
        """
        self.set_velocity_goal(0.0, 0.0, 0.0)
        self._planner.update(self.timeline, self.tick + 1, (0.0, 0.0, 0.0), self.N)
        self.stopping = True

    def _solve(self, win, state, g, velocity_ref, t_start) -> MpcResult:
        """Window -> formulation.build -> backend.solve -> formulation.decode."""
        form, fixed = self.formulation, self._fixed_feet
        sols, Z_fixed = [], None
        if form is fixed or form.exact_penalty:   # (16): itself, or the V-E bound's problem
            qp, sol = self._solve_fixed_feet(win, state, g)
            sols.append(sol)
            if sol.found and form is not fixed:
                Z_fixed = fixed.decode(qp, sol.x)[0]
        if form is not fixed:
            qp = form.build(win, state, g, velocity_ref)
            sol = self._backend.solve(qp, change=self._jerk_variable(self._backend, form, qp,
                                                                     state))
            sols.append(sol)
        solve_time = sols[0].solve_time if len(sols) == 1 else sols[0].solve_time + \
            sols[1].solve_time
        update_time = time.perf_counter() - t_start - solve_time
        if sol.found:
            Z, dF = form.decode(qp, sol.x)
            res = self._result(win, state, Z, self.objective.jerk(Z, state),
                               TickReport(True, sol.status, residual=sol.residual))
            res.plan.foot_displacement = dF
            if form.exact_penalty and Z_fixed is not None:     # NaN (not computed) otherwise
                res.report.set_xi_bounds(partial(exact_penalty_bounds, self.objective.Hh,
                                                 self._directions, win, Z_fixed, g))
        else:
            res = self._fallback(win, state, sol.status, f'solver {sol.status} (residual '
                                 f'{sol.residual:.2e})')
        rep = res.report
        rep.solve_time, rep.update_time = solve_time, update_time
        rep.iterations = sols[0].iterations if len(sols) == 1 else sols[0].iterations + \
            sols[1].iterations
        return res

    def _solve_fixed_feet(self, win, state, g):
        """Solve (16) warm from the shifted active set; keep its active set for the next tick."""
        fixed, backend = self._fixed_feet, self._bound_backend
        qp = fixed.build(win, state, g)
        sol = backend.solve(qp, warm=self._shifted_active_set(qp),
                            change=self._jerk_variable(backend, fixed, qp, state))
        # the bounds active at the optimum, also after F-F rows (their samples are free): the
        # first box QP after a double support then starts warm in DAQP's kept workspace
        ok = sol.found and sol.z_box is not None
        self._bounded_active = ActiveSet.from_multipliers(sol.z_box) if ok else None
        return qp, sol

    @staticmethod
    def _jerk_variable(backend, form, qp, state):
        """Offer the jerk as a better-conditioned variable to the backends that want it."""
        return form.jerk_variable(qp, state) if backend.wants_jerk_variable else None

    def _shifted_active_set(self, qp) -> ActiveSet | None:
        """
        Warm start of (16): the previous tick's active bounds shifted by the samples since.

        Sample j now is sample j + 1 of the previous window, the last sample repeats. Only for
        the pure box QP of unchanged size (F-F rows change the structure).
        """
        active = self._bounded_active
        last = self._plans.last
        if active is None or qp.has_rows or len(active.state) != qp.n or \
                not self.config.mpc.warm_start or last is None:
            return None
        gap = self.tick - last.tick
        index = _SHIFTS.get((self.N, gap))
        if index is None:
            N = self.N
            shift = np.minimum(np.arange(N) + gap, N - 1)
            index = _SHIFTS[self.N, gap] = np.concatenate([shift, N + shift])
        return ActiveSet(active.state[index])

    def _rollout(self, state, jerk) -> np.ndarray:
        """States c_k .. c_{k+N} (N + 1, 3, 2) from the preview matrices (5), (6)."""
        pv = self.objective.pv
        com = np.empty((self.N + 1, 3, 2))
        com[0] = state
        com[1:, 0] = pv.P_ps @ state + pv.P_pu @ jerk      # (5), both axes at once
        com[1:, 1] = pv.P_vs @ state + pv.P_vu @ jerk      # (6)
        com[1:, 2] = pv.P_as @ state + pv.P_au @ jerk
        return com

    def report_steps(self, first: int = 0, last: int | None = None,
                     variable=()) -> list:
        """Report the timeline steps first..last (default: all) as StepReport objects."""
        steps = self.timeline.steps
        return step_reports(steps, first, len(steps) - 1 if last is None else last, self.T,
                            variable)

    def _result(self, win, state, Z, jerk, report: TickReport) -> MpcResult:
        lp = self.config.lipm
        plan = Plan(self.tick, self.time, self.formulation.name, Z,
                    state[0] - lp.com_height / lp.gravity * state[2], jerk, win,
                    lambda: self._rollout(state, jerk))
        return MpcResult(plan, report)

    def _fallback(self, win, state, status: str, reason: str) -> MpcResult:
        """
        Shift the previous ZMP plan by one sample, kept inside this window's supports.

        Each shifted sample is clipped into its support rectangle (single support: the foot;
        double support: the rectangle (11) at the predefined theta with margin d_z^s, inside
        the hull), then the jerks follow from U = P_zu^-1 (Z - P_zs c_k). So the published
        ZMP never leaves the support it reports, whatever the state. Without a previous plan
        the reference ZMP is used.
        """
        self.failures += 1
        self.fallbacks += 1
        N = self.N
        if self._last is not None:        # sample k + 1 + j was sample j + gap of that plan
            gap = self.tick - self._last.tick
            Z = self._last.zmp[np.minimum(np.arange(N) + gap, N - 1)]
        else:
            Z = win.zmp_ref
        Z = clip_into_samples(Z, win, self.config)
        jerk = np.stack([self.objective.pv.jerk_from_zmp(Z[:, ax], state[:, ax])
                         for ax in range(2)], axis=1)
        return self._result(win, state, Z, jerk, TickReport(False, status, message=reason))

    def _finish(self, res: MpcResult, win: Window, state) -> None:
        """Adapt feet, report footsteps and divergence, remember the plan."""
        tl = self.timeline
        for st, dF in res.plan.foot_displacement.items():
            step = tl.steps[st]
            xy = step.ref[:2] + dF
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
        normals, offsets = self._support_hull(tl.version, steps, first, last)
        cp = state[0] + state[1] / self._omega          # capture point
        outside = max(0.0, float((normals @ cp - offsets).max()))
        rep = res.report
        rep.capture_point_error = outside
        rep.diverging = outside > self.config.mpc.divergence_margin
        if rep.found:
            self.failures = 0
        if rep.found or self._plans:
            self._plans.add(res.plan)

    def _support_hull(self, version: int, steps: tuple, first: int, last: int) -> tuple:
        """Facets of the hull of the feet first..last (cached per timeline version, or values)."""
        key = (version, first, last)
        facets = self._hulls.get(key)
        if facets is None:
            sel = steps[first:last + 1]
            if len(self._hulls) >= 64:
                self._hulls.clear()
            facets = self._hulls[key] = cached_hull_facets(
                np.array([s.actual for s in sel], dtype=float),
                np.array([s.ref[2] for s in sel], dtype=float), self._rectangle)
        return facets


def exact_penalty_bounds(Hh, directions: tuple, win: Window, Zfixed, g) -> tuple:
    """Section V-E bounds (l1, linf) on xi from the fixed-feet optimum (module docstring)."""
    if not win.variable:          # no variable foot: nothing can move, the bounds are 0
        return 0.0, 0.0
    grad = Hh @ Zfixed + g.reshape(2, -1).T                     # (H Z* + g)_j, (N, 2)
    T = t_matrix(win, win.variable)                             # (17)
    G = T[~win.ff].T @ grad[~win.ff]                            # per variable foot
    S1, Sinf = directions
    return float(max(0.0, np.max(-(G @ S1)))), float(np.sum(np.abs(G @ Sinf)))


def step_reports(steps: tuple, first: int, last: int, T: float, variable=()) -> list:
    """Build the StepReport objects of ``steps[first..last]`` (clipped to the steps)."""
    first = max(first, 0)
    last = min(last, len(steps) - 1)
    variable = set(variable)
    return [StepReport(i, s.side, s.ref.copy(), np.array([s.actual[0], s.actual[1], s.ref[2]]),
                       s.touchdown * T, s.ds_ticks * T, s.ss_ticks * T, s.landed,
                       i in variable, s.initial)
            for i, s in zip(range(first, last + 1), steps[first:last + 1])]


__all__ = ['WalkingMpc', 'MpcResult', 'Plan', 'TickReport', 'StepReport']
