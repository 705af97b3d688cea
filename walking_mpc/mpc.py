# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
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
``formulation.decode`` (:mod:`walking_mpc.qp.formulations`, :mod:`walking_mpc.qp.solvers`;
the solve and finish of a tick are in :mod:`walking_mpc.tick`, the kept plans and the states
they command in :mod:`walking_mpc.history`); the result is a
:class:`~walking_mpc.result.Plan` and a :class:`~walking_mpc.result.TickReport`.

Exact penalty (Section V-E): with the fixed-feet optimum Z*, the gradient of the optimal
value with respect to the centre of sample j's rectangle is (H Z* + g)_j (envelope theorem).
Through T of (17) this gives the gradient G_i with respect to each variable foot; (20) keeps
the feet fixed iff xi >= max_(i, s) -(S^T G_i)_s and (21) iff xi >= sum |S^T G| (the dual
norms of l1 and l-inf). Both bounds are reported each tick.
"""
from __future__ import annotations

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
from .qp.rows import RowCache
from .qp.solvers import make_backend
from .result import MpcResult, Plan, StepReport, TickReport, step_reports
from .tick import TickSolver
from .supports import SupportCache
from .velocity import VelocityPlanner, reference_velocity
from . import step_timing
from .window import WindowBuilder


class WalkingMpc:
    """
    Walking pattern generator: window -> formulation -> backend -> plan, once per tick.

    :param config: validated configuration.
    :param plan: footstep plan (footstep mode); without plan and goal the robot stands on feet
        placed symmetrically about the origin.
    :param backend_factory: ``factory(name, tolerance, max_iterations) -> Backend`` (default
        :func:`walking_mpc.qp.solvers.make_backend`), the seam to inject a solver.
    :param caching: False builds every window, row, polygon, hull and Hessian from scratch
        each tick (the cache-free build that test_caches.py compares the cached one with; the
        solver workspaces and warm starts stay).
    """

    def __init__(self, config: WalkingConfig | None = None, plan: FootstepPlan | None = None,
                 backend_factory=make_backend, caching: bool = True):
        self.caching = caching
        self.config = config or WalkingConfig()
        self.config.validate()
        self.T = self.config.mpc.sampling_period
        self.N = self.config.mpc.horizon_steps
        self.objective = LmpcObjective.from_config(self.config)
        self._backend_factory = backend_factory
        self._plans = PlanHistory(self.N, self.T, PLANS_KEPT)     # the last plans, by tick
        self._backends = self._make_backends()
        self._make_formulations()
        self.tick = 0               # the next sample to solve
        self.fallen = False
        self._diverging_since: int | None = None
        self.velocity_goal: np.ndarray | None = None
        self._planner = None
        self.failures = 0
        self.fallbacks = 0
        self.stopping = False
        A, B, _, _, _ = state_matrices(self.T, self.config.lipm.com_height,
                                       self.config.lipm.gravity)
        self._A, self._B = A, B
        self._omega = omega(self.config.lipm.com_height, self.config.lipm.gravity)
        if plan is None:
            plan = straight_plan(0, 0.0, self.config.gait, start_time=0.0)
            plan = FootstepPlan(plan.steps[:2], 0.0, plan.frame_id)
        self.set_plan(plan, restart=True)

    def _make_formulations(self) -> None:
        """Create the window builder, the formulation, the fixed-feet (16) and the tick solver."""
        self._supports = SupportCache(self.caching)       # F-F polygons, support hulls
        rows = RowCache(self._supports, self.caching)     # rows repeated tick after tick
        self.formulation = make_formulation(self.config.mpc.formulation, self.objective,
                                            self.config, rows)
        self._windows = WindowBuilder(self.N, self.config.mpc, self.caching)
        fixed_feet = self.formulation if isinstance(self.formulation, Bounded) else \
            Bounded(self.objective, self.config, rows)
        self._make_solver(fixed_feet)

    def _make_backends(self) -> tuple:
        """One backend per QP kept warm: (the formulation's, the fixed-feet (16)'s)."""
        m = self.config.mpc
        return tuple(self._backend_factory(m.solver, m.solver_tolerance, m.max_iterations)
                     for _ in range(2))

    def _make_solver(self, fixed_feet: Bounded | None = None) -> None:
        """(Re)build the tick solver on the formulations and backends, keeping its warm start."""
        old = getattr(self, '_solver', None)
        self._solver = TickSolver(self.config, self.objective, self.formulation,
                                  fixed_feet if fixed_feet is not None else old.fixed_feet,
                                  *self._backends, self._supports, self._plans)
        if old is not None:
            self._solver.bounded_active = old.bounded_active

    def use_backends(self, backend, bound_backend=None) -> None:
        """
        Solve with these backends from the next tick (the seam to inject or fail a solver).

        :param backend: The formulation's backend; ``bound_backend`` the fixed-feet (16)'s
            (default: ``backend``).
        """
        self._backends = (backend, backend if bound_backend is None else bound_backend)
        self._make_solver()

    @property
    def fixed_feet(self) -> Bounded:
        """The fixed-feet (16): the formulation itself (``bounded``) or that of Section V-E."""
        return self._solver.fixed_feet

    @property
    def backends(self) -> tuple:
        """(The formulation's backend, the fixed-feet (16)'s) in use."""
        return self._backends

    def restore(self, timeline: Timeline, tick: int, cold: bool = False) -> None:
        """
        Continue from a recorded timeline at sample ``tick`` (a replay, a benchmark instance).

        The timeline is copied. The plans kept stay, so a replay in walking order warm-starts
        as the live loop does; ``cold`` replaces the backends by fresh ones (a cold start).
        """
        self.timeline = timeline.copy()
        self.tick = int(tick)
        if cold:
            self.use_backends(*self._make_backends())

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

    def achievable_goal(self, goal) -> tuple:
        """Clamp a velocity goal (v_x, v_y, w_z) to what the step limits let the steps follow."""
        if self._planner is None:
            return tuple(goal)
        return self._planner.achievable_goal(goal)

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
        solver_new = (m.solver, m.solver_tolerance, m.max_iterations)
        if solver_new != (o.solver, o.solver_tolerance, o.max_iterations):
            self._backends = self._make_backends()
        if config != old:
            self._make_formulations()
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
        solver = self._solver
        try:
            result = solver.solve(k, win, state, g, velocity_ref, t_start)
        except WalkingMpcError as exc:
            result = solver.fallback(k, win, state, 'error', f'{type(exc).__name__}: {exc}')
        if cfg.mpc.step_timing and result.report.found and not self.fallen:
            result, win = self._adapt_timing(k, state, velocity_ref, t_start, result, win)
        result.report.skipped = skipped
        if result.report.found:
            self.failures = 0
        else:
            self.failures += 1
            self.fallbacks += 1
        solver.finish(result, win, state, self.timeline)
        if not result.report.found and self.failures >= cfg.mpc.stop_after_failures and \
                not self.stopping:
            self._stop_walking()
            result.report.message += (f'; {self.failures} consecutive failures: stopping '
                                      '(one final step beside the stance foot)')
        self._check_fall(result, state)
        self.tick += 1
        return result

    def _terminal_error(self, result: MpcResult, win, timeline: Timeline) -> float:
        """:func:`step_timing.terminal_capture_error` of a plan: its window's feet and the next."""
        steps = timeline.steps
        first, last = int(win.step_a[0]), min(int(win.step_b[-1]) + 1, len(steps) - 1)
        dF = result.plan.foot_displacement
        pos = np.array([win.nominal[i] + dF[i] if i in dF else
                        (win.nominal[i] if i in win.nominal else steps[i].actual)
                        for i in range(first, last + 1)], dtype=float)
        yaws = np.array([steps[i].ref[2] for i in range(first, last + 1)], dtype=float)
        return step_timing.terminal_capture_error(result.plan.com, pos, yaws,
                                                  self.config.mpc.zmp_rectangle,
                                                  self._supports, self._omega)

    def _adapt_timing(self, k: int, state, velocity_ref, t_start, result: MpcResult, win):
        """
        Step timing adaptation (``mpc.step_timing``, rule of :mod:`walking_mpc.step_timing`).

        :return: (result, window) of the timing kept; the timeline is retimed if it changed.
        """
        margin = self.config.mpc.timing_margin
        placed = self._capture_steps(k, state)
        if placed is not None:       # the same QP on the placed steps (their F_hat, Z^ref)
            win = self._windows.build(self.timeline, k, adapt_feet=self.formulation.adapts_feet)
            g = self.objective.gradient(state, win.zmp_ref, velocity_ref)
            try:
                r = self._solver.solve(k, win, state, g, velocity_ref, t_start)
            except WalkingMpcError as exc:
                r = self._solver.fallback(k, win, state, 'error', f'{type(exc).__name__}: {exc}')
            result = r
            if placed.ss is not None:
                result.report.step_timing = (placed.stance + 1, placed.nominal_ss * self.T,
                                             placed.ss * self.T)
            result.report.capture_steps = placed.report()
            result.report.message = placed.message(self.T)
            if not r.report.found:
                return result, win
        err = self._terminal_error(result, win, self.timeline)
        if err <= margin:
            return result, win
        s, cands = step_timing.candidates(self.timeline, k, self.T,
                                          self.config.mpc.min_swing_duration)
        best = None
        for ss in cands:
            tl = self.timeline.copy()
            tl.retime(s, ss)
            w2 = self._windows.build(tl, k, adapt_feet=self.formulation.adapts_feet)
            g2 = self.objective.gradient(state, w2.zmp_ref, velocity_ref)
            try:
                r2 = self._solver.solve(k, w2, state, g2, velocity_ref, t_start)
            except WalkingMpcError:
                continue
            if not r2.report.found:
                continue
            e2 = self._terminal_error(r2, w2, tl)
            if best is None or e2 < best[0]:
                best = (e2, ss, tl, r2, w2)
            if e2 <= margin:
                break
        if best is None or best[0] >= err:
            return result, win
        e2, ss, tl, r2, w2 = best
        nominal = self.timeline.steps[s].ss_ticks
        self.timeline = tl
        r2.report.step_timing = (s + 1, nominal * self.T, ss * self.T)
        r2.report.message = (f'step timing: step {s + 1} lands {(nominal - ss) * self.T:.2f} s '
                             f'sooner (single support {ss * self.T:.2f} s instead of '
                             f'{nominal * self.T:.2f} s; terminal capture point {1000 * err:.0f}'
                             f' -> {1000 * e2:.0f} mm outside the feet)')
        return r2, w2

    def _capture_steps(self, k: int, state):
        """
        Place the next steps and the swing timing by the LP when sample k sees a push.

        :return: The :func:`step_timing.capture_steps` placement kept (the timeline is then
            retimed and its next steps adapted), or None (no push, or nothing to place).
        """
        eps = self.config.mpc.capture_innovation
        pred = self.predicted_state(k) if eps > 0 else None
        if pred is None:
            return None
        w = self._omega
        dxi = (state[0] + state[1] / w) - (pred[0] + pred[1] / w)
        if not float(np.hypot(*dxi)) > eps:
            return None
        placed = step_timing.capture_steps(self.timeline, self.config, k, state, dxi)
        if placed is not None:
            self.timeline = placed.timeline
        return placed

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

    def stand_still(self, tick: int) -> MpcResult:
        """
        Replace the plan of sample ``tick`` (just solved) by the stand-still plan.

        What the generator publishes instead of an implausible plan
        (:func:`walking_mpc.plausibility.check_plan`): no more steps (the feet not yet landed
        are dropped, the velocity goal too, as after a fall) and sample ``tick`` solved again
        from rest above the two feet on the ground; the plan history keeps this plan, so the
        predictions follow what was published. A new plan or velocity goal walks again.

        :param tick: The sample solved by the last :meth:`step`.
        :return: The stand-still MpcResult of that sample.
        :raises TickError: If ``tick`` is not the sample solved last.
        """
        self._hold_feet()
        return self.step(self.rest_state(), tick=tick, replace=True)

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
        self._solver.bounded_active = None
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

    def report_steps(self, first: int = 0, last: int | None = None,
                     variable=()) -> list:
        """Report the timeline steps first..last (default: all) as StepReport objects."""
        steps = self.timeline.steps
        return step_reports(steps, first, len(steps) - 1 if last is None else last, self.T,
                            variable)


__all__ = ['WalkingMpc', 'MpcResult', 'Plan', 'TickReport', 'StepReport']
