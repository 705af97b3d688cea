# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The pattern generator's policies around :class:`~walking_mpc.mpc.WalkingMpc` (pure, no ROS).

:class:`Generator` is what the ``walking_pattern_generator`` node drives
(:mod:`walking_mpc.nodes.pattern_generator`, whose docstring tells the behaviour on the
topics); a notebook or a test drives it the same way, with times in integer ns:

- ``add_com`` / ``add_zmp`` feed the estimates (already checked as messages),
  ``command_velocity`` a velocity goal, ``plan_refusal`` / ``set_plan`` a footstep plan;
- ``tick(now_ns, nominal_ns)`` solves the sample of that time and returns a :class:`Tick`;
- ``diagnosis(now_ns, tick)`` gives the /diagnostics level, message and values;
- ``take_events()`` hands over what to log (:class:`Event`) and the inputs to drop;
- ``restart(reason)`` asks for a re-initialisation: no plan until the next estimate at rest,
  then the generator restarts standing there (a time jump does this; so can a plant that
  reports a safe stop).

Policies (each returns typed values, :class:`Source`, :class:`Level`, never a parsed string):

1. **State, three levels.** The estimate of the sample (:class:`~walking_mpc.estimation.Estimator`,
   its verdict: accepted, blended, rejected, re-initialise), else open loop on the
   prediction (``step(None)``), else, when neither is plausible (state lost), the stand-still
   plan over the current supports (ERROR).
2. **Velocity goal timeout.** A goal older than ``cmd_vel_timeout`` becomes zero (finish the
   step, close the feet, stand; WARN with the reason). The live ``cmd_vel`` stream wins over a
   plan (:class:`~walking_mpc.commands.CommandArbiter`).
3. **Plausibility.** An implausible plan (:func:`~walking_mpc.plausibility.check_plan`) is
   replaced by the stand-still plan, held until a re-initialisation or a new plan (ERROR).
4. **Diagnostics level.** ERROR: implausible, state lost, fallen, solve failed; WARN:
   diverging, velocity goal timed out, re-initialised after a restart, estimate rejected or
   blended, any active notice (:class:`~walking_mpc.commands.Notices`), a safety parameter
   changed at runtime, a degraded mode the caller reports; else OK.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from .commands import check_velocity_command, CommandArbiter, describe_clamp, Notices
from .estimation import (AT_REST, Estimator, EstimateGateParams, REINITIALISE, RESYNC,
                         SampleClock)
from .exceptions import StateError
from .footsteps import FootstepPlan
from .generator_params import GeneratorParams, split_values
from .lipm import capture_point
from .mpc import MpcResult, WalkingMpc
from .params import WalkingConfig
from .plausibility import check_plan, PlanLimits
from .verdicts import (CommandStatus, Diagnosis, estimate_verdict, Event, Level, Source, Tick,
                       TickKind, Verdict)


class Generator:
    """
    The walking pattern generator with its state, command and plausibility policies.

    :param config: Configuration of the core.
    :param params: The generator's own parameters.
    :param gate: The estimate gate's parameters.
    :param limits: The plausibility limits of a published plan.
    :param plan: A footstep plan walked from start-up (None: stand).
    :param safety_values: Start-up values of :data:`SAFETY_PARAMETERS` (a change is a WARN).
    """

    def __init__(self, config: WalkingConfig, params: GeneratorParams | None = None,
                 gate: EstimateGateParams | None = None, limits: PlanLimits | None = None,
                 plan: FootstepPlan | None = None,
                 safety_values: dict[str, Any] | None = None):
        self.params = params = params or GeneratorParams()
        self.limits = limits or PlanLimits()
        gate = gate or EstimateGateParams()
        self.mpc = WalkingMpc(config, plan)
        self.estimator = Estimator(gate, config.lipm.com_height, config.lipm.gravity,
                                   params.state_timeout)
        self.clock = SampleClock(config.mpc.sampling_period, params.lead_lateness)
        self.commands = CommandArbiter(params.cmd_vel_timeout)
        self.notices = Notices(params.notice_hold)
        if plan is not None:
            self.commands.on_plan()
        self.launch_values = dict(safety_values or {})
        self.safety_values = dict(self.launch_values)   # the values in force
        self.safety_changed: dict[str, tuple] = {}      # name -> (start-up value, value)
        self.state = Verdict(Source.NONE, 'none')
        self.command = Verdict(CommandStatus.NONE, 'none')
        self.last_result: MpcResult | None = None
        self.tick_ns: int | None = None     # ROS time t_k of the last tick
        self.open_loop_ticks = 0
        self.skipped_ticks = 0      # neither the estimate nor the prediction was plausible
        self.skipped_samples = 0    # samples the clock passed without a tick
        self.late_ticks = 0         # callbacks later than lead_lateness T: planned ahead
        self.lateness_ns = 0        # of the last callback after its sample's nominal time
        self.max_lateness_ns = 0
        self.reinitialisations = 0
        self.time_jumps = 0
        self.implausible_plans = 0  # plans replaced by the stand-still plan
        self.implausible = ''       # why this tick's plan was replaced ('' if it was not)
        self.holding = ''           # since when and why the stand-still plan is held
        self._nothing_published = False     # the stand-still plan was implausible too
        self._replaced: MpcResult | None = None     # the plan replaced (its divergence)
        self._initialised = plan is not None    # feet from a plan: keep them
        self._restart = ''          # a restart waiting for its estimate (its reason)
        self._hold = ''             # why this tick publishes no plan (estimator rule 4)
        self._cmd_vel_ns: int | None = None
        self._last_tick_ns: int | None = None
        self._events: list[Event] = []

    @property
    def config(self) -> WalkingConfig:
        """The configuration in force."""
        return self.mpc.config

    # ------------------------------------------------------------------ events
    def take_events(self) -> list[Event]:
        """Hand over the events since the last call (to log, or inputs to drop)."""
        events, self._events = self._events, []
        return events

    def _log(self, level: Level, text: str, key: str = '') -> None:
        self._events.append(Event(level, text, key))

    def _drop(self, topic: str, reason: str) -> None:   # counted by the caller's input gate
        self._events.append(Event(Level.WARN, reason, drop=topic))

    def notice(self, key: str, reason: str, now: int) -> None:
        """Report an event on /diagnostics (WARN, ``notice_hold``); log it once per hold."""
        if self.notices.note(key, reason, now):
            self._log(Level.WARN, f'{key}: {reason}')

    # ------------------------------------------------------------------ parameters
    def check(self, own: dict, gate: dict, limits: dict) -> None:
        """
        Validate changes of the generator's parameters against those in force.

        :raises ConfigError: With the rule broken.
        """
        for cls, base, changes in ((GeneratorParams, self.params, own),
                                   (EstimateGateParams, self.estimator.params, gate),
                                   (PlanLimits, self.limits, limits)):
            if changes:
                cls.from_dict({**base.to_dict(), **changes})

    def update(self, changes: dict[str, Any], config: WalkingConfig | None = None) -> None:
        """
        Apply parameter changes (flat names, checked by :meth:`check`) and a new configuration.

        :raises ConfigError: If the core refuses ``config`` (nothing is changed then).
        """
        if config is not None:
            self.mpc.update_config(config)
        for name, value in changes.items():
            old = self.safety_values.get(name, value)
            if name not in self.launch_values or value == old:
                continue
            self.safety_values[name] = value
            launch = self.launch_values[name]
            self._log(Level.WARN, f'safety parameter {name} changed at runtime: {old} -> '
                      f'{value} (start-up value {launch})')
            if value == launch:
                self.safety_changed.pop(name, None)
            else:
                self.safety_changed[name] = (launch, value)
        own, gate, limits, _ = split_values(changes)
        if own:
            p = self.params = GeneratorParams.from_dict({**self.params.to_dict(), **own})
            self.estimator.state_timeout = p.state_timeout
            self.clock.lead_lateness = p.lead_lateness
            self.commands.timeout = p.cmd_vel_timeout
            self.notices.hold_ns = int(round(p.notice_hold * 1e9))
        if gate:
            self.estimator.params = EstimateGateParams.from_dict(
                {**self.estimator.params.to_dict(), **gate})
        if limits:
            self.limits = PlanLimits.from_dict({**self.limits.to_dict(), **limits})

    # ------------------------------------------------------------------ inputs
    def add_com(self, stamp_ns: int, com: np.ndarray) -> None:
        """Record a checked CoM estimate (2, 2) (position, velocity) stamped ``stamp_ns``."""
        self.estimator.add_com(self.estimator.time_of(stamp_ns), com)

    def add_zmp(self, stamp_ns: int, zmp: np.ndarray) -> None:
        """Record a checked measured ZMP stamped ``stamp_ns``."""
        self.estimator.add_zmp(self.estimator.time_of(stamp_ns), zmp)

    def command_velocity(self, twist, now: int) -> None:
        """
        Follow a velocity goal (v_x, v_y, w_z) taken at ``now``; notices for a clamp, an override.

        :raises StateError: If the goal is not finite or beyond the plausibility bounds
            (nothing changes).
        """
        p = self.params
        steps_left = self._plan_steps_left()
        goal = check_velocity_command(twist, p.cmd_vel_max_linear, p.cmd_vel_max_angular)
        self.mpc.set_velocity_goal(*goal)
        self._cmd_vel_ns = now
        self.command = Verdict(CommandStatus.FRESH, 'fresh')
        override = self.commands.on_cmd_vel(now, goal, steps_left)
        if override is not None:
            self.notice('override', override, now)
        clamp = describe_clamp(goal, self.mpc.achievable_goal(goal))
        if clamp is not None:
            self.notice('cmd_vel.clamped', clamp, now)

    def _plan_steps_left(self) -> int:
        """Count the steps of the plan in force that have not landed (0 in velocity mode)."""
        if self.mpc.velocity_goal is not None or self.last_result is None:
            return 0
        return sum(1 for s in self.last_result.plan.footsteps if not s.landed)

    def plan_refusal(self, now: int) -> str | None:
        """Give the reason to refuse a footstep plan arriving at ``now`` (None: accept it)."""
        return self.commands.plan_refusal(now)

    def set_plan(self, plan: FootstepPlan) -> None:
        """
        Walk a footstep plan (it releases a held stand-still plan).

        :raises PlanError: If the core refuses it (nothing changes).
        """
        self.mpc.set_plan(plan)
        self.holding = ''
        self.commands.on_plan()

    def next_sample_ns(self, now: int) -> int:
        """ROS time [ns] of the next sample to solve (``now`` before the first tick)."""
        return now if not self.clock.started else self.clock.time_of(self.mpc.tick)

    def restart(self, reason: str) -> None:
        """
        Re-initialise at the next estimate at rest; until then no plan (the consumers stop).

        :param reason: Why (on /diagnostics and in the log).
        """
        self._restart = reason

    # ------------------------------------------------------------------ the tick
    def tick(self, now: int, nominal_ns: int | None = None,
             followed: bool = True) -> Tick:
        """
        Solve the sample of ROS time ``now`` [ns].

        :param nominal_ns: The timer's nominal time of this call (the epoch is the first
            one's); None: ``now`` is on the grid.
        :param followed: Someone follows the plan (``wait_for_estimate`` waits for it).
        """
        jumps = self.time_jumps
        tick = self._tick(now, nominal_ns, followed)
        return dataclasses.replace(tick, time_jump=self.time_jumps > jumps)

    def _tick(self, now: int, nominal_ns: int | None, followed: bool) -> Tick:
        p = self.params
        if not self.clock.started:
            if p.wait_for_estimate and (self.estimator.origin_ns is None or not followed):
                return Tick(TickKind.WAITING)
            self.clock.start(now, nominal_ns)       # sample 0: the first tick, on its grid
            if self.estimator.origin_ns is not None:   # kept while waiting: not stale
                self.estimator.discard_until(self.estimator.time_of(now) - p.state_timeout)
        gap = None if self._last_tick_ns is None else (now - self._last_tick_ns) * 1e-9
        self._last_tick_ns = now
        sample = self.clock.schedule(now, self.mpc.tick, self.mpc.tick_at)
        if sample.jumped or (gap is not None and gap > p.time_jump):
            self._time_jump(now, f'ROS time jumped back {-gap:.3f} s' if sample.jumped else
                            f'ROS time jumped forward {gap:.3f} s (> time_jump '
                            f'{p.time_jump} s)')
        self.lateness_ns = max(0, sample.late_ns)
        self.max_lateness_ns = max(self.max_lateness_ns, self.lateness_ns)
        if sample.lead:
            self.late_ticks += 1
            self.notice('stall', f'tick {sample.late_ns * 1e-6:.1f} ms late (> lead_lateness '
                        f'{p.lead_lateness} T): planned the next sample', now)
        if not sample.solve:
            return Tick(TickKind.SOLVED_EARLIER)
        k, t_k, replace = sample.k, sample.t_ns, sample.replace
        self._check_cmd_vel(now)
        state = self._state_for(k, t_k, now)
        if self._restart or self._hold:     # no plan from this prediction: plants stop safely
            return Tick(TickKind.RESTARTING)
        if state is None:
            self.open_loop_ticks += 1
            if self.last_result is not None or p.wait_for_estimate:
                self.notice('open_loop', self.state.reason, now)
        result = self._solve(state, k, replace)
        self.skipped_samples += result.report.skipped
        if result.report.skipped:
            self.notice('stall', f'{result.report.skipped} samples skipped (no tick ran for '
                        'them)', now)
        self._log_result(result)
        result = self._plausible(result, k)
        self.last_result = result
        self.tick_ns = t_k
        return Tick(TickKind.PLAN, result, t_k, not self._nothing_published)

    def _time_jump(self, now: int, why: str) -> None:
        self.time_jumps += 1
        self._log(Level.WARN, f'{why}: input stamps and estimates reset, no plan until the '
                  'next estimate re-initialises')
        self.estimator.reset()
        self.notices.reset()
        self.notice('time_jump', f'{why}: input stamps and estimates reset', now)
        self.restart(why)

    def _solve(self, state: np.ndarray | None, k: int, replace: bool) -> MpcResult:
        """Solve in three levels: the state given, else open loop, else the stand-still plan."""
        try:
            return self.mpc.step(state, tick=k, replace=replace)
        except StateError as exc:
            if state is not None:
                self._drop('com_state', str(exc))
        try:
            return self.mpc.step(None, tick=k, replace=replace)
        except StateError as exc_open_loop:   # the prediction left the range as well
            self.skipped_ticks += 1
            self.state = Verdict(Source.LOST, f'lost: no plausible state ({exc_open_loop})')
            self._log(Level.ERROR, f'state lost, publishing the stand-still plan: '
                      f'{exc_open_loop}', 'state_lost')
            return self.mpc.step(self.mpc.rest_state(), tick=k, replace=replace)

    def _log_result(self, result: MpcResult) -> None:
        plan, report = result.plan, result.report
        if report.fallback:
            self._log(Level.WARN, f'tick {plan.tick}: solve failed, publishing the fallback '
                      f'plan ({report.status})', 'fallback')
        if report.fallen:
            self._log(Level.ERROR, f'tick {plan.tick}: {report.message or "fallen"}', 'fallen')
        elif report.diverging:
            self._log(Level.WARN, f'tick {plan.tick}: diverging, capture point '
                      f'{report.capture_point_error:.3f} m outside the supports', 'diverging')

    def _check_cmd_vel(self, now: int) -> None:
        """Stop walking when the velocity goal is older than cmd_vel_timeout."""
        timeout = self.params.cmd_vel_timeout
        goal = self.mpc.velocity_goal
        if timeout <= 0.0 or self._cmd_vel_ns is None or goal is None:
            return
        age = (now - self._cmd_vel_ns) * 1e-9
        if age > timeout and np.any(goal != 0.0):
            self.mpc.set_velocity_goal(0.0, 0.0, 0.0)
            self.command = Verdict(CommandStatus.TIMEOUT, f'timeout: last cmd_vel {age:.2f} s '
                                   f'ago > cmd_vel_timeout {timeout} s, stopping')
            self.notice('cmd_vel', self.command.reason, now)

    def _state_for(self, k: int, t_k: int, now: int) -> np.ndarray | None:
        """(3, 2) state at sample k from the estimates, or None (open loop)."""
        mpc, estimator = self.mpc, self.estimator
        stale = estimator.stale
        self._hold = ''     # why this tick publishes no plan (the estimator's rule 4)
        if estimator.origin_ns is None:
            self.state = Verdict(Source.NO_ESTIMATE, 'open loop: no estimate yet')
            return None
        off = self.clock.core_time(estimator.origin_ns)     # estimator time -> core time
        predict = ((lambda s: None) if self._restart else    # restarting: no prediction
                   (lambda s: mpc.state_at(s + off)))
        est = estimator.estimate(estimator.time_of(t_k), estimator.time_of(now), predict)
        if estimator.stale > stale:
            self._drop('com_state', f'stale: {estimator.stale_age:.3f} s old > '
                       f'state_timeout {self.params.state_timeout} s')
        if est is None:
            self.state = Verdict(Source.NO_NEW_ESTIMATE, 'open loop: no new estimate')
            return None
        if est.velocity_reason:         # the estimator's rule 5: never silent
            self.notice('estimate.velocity', est.velocity_reason, now)
        if self._restart and np.hypot(*est.state[1]) > AT_REST:
            # the consumers stop safely meanwhile: re-initialise once the robot is at rest
            # (from a moving estimate the plan and the stopping plant drift apart)
            self.state = Verdict(Source.WAITING_AT_REST,
                                 f'{self._restart}: waiting for the robot at rest')
            return None
        why, source = None, Source.REINITIALISED
        if self._restart:               # the first estimate at rest after a restart
            why, source, self._restart = self._restart, Source.RESTARTED, ''
            self._initialised = True
        elif not self._initialised:     # the first estimate: the feet go under the robot
            self._initialised = True
            rest = mpc.rest_state()
            if np.hypot(*(est.state[0] - rest[0])) > estimator.params.reinit_distance:
                why = 'first estimate far from the feet'
        if why is None and est.verdict == REINITIALISE:
            why = 'the estimate jumped and stayed there'
        if why is not None:
            return self._reinitialise(k, t_k, est, off, why, source)
        self.state = estimate_verdict(est)      # verdicts.py: its source and reason
        if self.state.kind is not Source.ESTIMATE:
            self._log(Level.WARN, self.state.reason, self.state.kind.value)
        if self.state.kind is Source.RESYNC:    # rule 4: no plan; RESYNC: stand, re-initialise
            self._hold = est.reason
            self.notice('resync', est.reason, now)
            self._restart = est.reason if est.verdict == RESYNC else ''
        if self.state.kind in (Source.REJECTED, Source.RESYNC):
            return None
        return mpc.advance_state(est.state, est.stamp + off, self.clock.core_time(t_k))

    def _reinitialise(self, k: int, t_k: int, est, off: float, why: str,
                      source: Source) -> np.ndarray | None:
        """Restart standing with the feet under the capture point of the estimate."""
        try:    # the feet under the capture point: a moving CoM comes to rest over them
            lp, mpc = self.config.lipm, self.mpc
            xi = capture_point(est.state, lp.com_height, lp.gravity)
            yaw = float(mpc.timeline.headings(max(mpc.tick - 1, 0), 1)[0])
            half = 0.5 * self.config.gait.step_width
            n = np.array([-np.sin(yaw), np.cos(yaw)])
            feet = ((*(xi + half * n), yaw), (*(xi - half * n), yaw))
            mpc.reinitialise(est.state, tick=k, feet=feet)
        except StateError as exc:
            self.state = Verdict(Source.REINIT_REFUSED,
                                 f'open loop: re-initialisation refused: {exc}')
            return None
        self.reinitialisations += 1
        self.holding = ''           # restarted standing: plans are plausible again
        self.state = Verdict(source, f're-initialised: {why}')
        self._log(Level.WARN, f'{why}: re-initialised standing at ({est.state[0, 0]:.3f}, '
                  f'{est.state[0, 1]:.3f}) m')
        # no plan after the restart: zero jerk from the stamp to the sample
        return self.mpc.advance_state(est.state, est.stamp + off, self.clock.core_time(t_k))

    def _plausible(self, result: MpcResult, k: int) -> MpcResult:
        """
        Replace an implausible plan by the stand-still plan (:mod:`walking_mpc.plausibility`).

        Once a plan was implausible the generator holds the stand-still plan, every tick,
        until it is re-initialised or given a new footstep plan; a ``cmd_vel`` does not
        release it.

        :return: ``result`` if plausible and not holding, else the core's stand-still plan of
            sample k (itself checked: if the feet are implausible too, nothing but
            /diagnostics is published, ``Tick.publish_plan``).
        """
        period = self.config.mpc.sampling_period
        tick = result.plan.tick
        reason = check_plan(result.plan, self.limits, period)
        self._replaced = result if reason or self.holding else None
        self._nothing_published = False
        if reason:
            self.implausible_plans += 1
            self._log(Level.ERROR, f'tick {tick}: implausible plan ({reason}): holding the '
                      'stand-still plan', 'implausible')
            if not self.holding:
                self.holding = f'since tick {tick}: {reason}'
        if not self.holding:
            self.implausible = ''
            return result
        self.implausible = reason or f'holding the stand-still plan {self.holding}'
        standing = self.mpc.stand_still(k)
        again = check_plan(standing.plan, self.limits, period)
        if again:
            self._nothing_published = True
            self.implausible = f'{reason}; the stand-still plan too ({again}): no plan published'
        return standing

    # ------------------------------------------------------------------ diagnostics
    def diagnosis(self, now: int, tick: Tick, degraded: str = '') -> Diagnosis:
        """
        Give the /diagnostics level, message and values of a tick (module docstring, policy 4).

        :param degraded: A degraded mode of the caller (appended, WARN), '' when none.
        """
        if tick.kind is TickKind.WAITING:
            return Diagnosis(Level.WARN, 'waiting for the first com_state and a com_trajectory '
                             'subscriber: the walk starts from the robot\'s state, with a plant '
                             'that follows it', {'state': 'waiting for the first estimate'})
        if tick.kind is TickKind.RESTARTING:
            message = self._hold or f'{self._restart}: waiting for an estimate to re-initialise'
            return Diagnosis(Level.WARN, message, {'state': self.state.reason,
                                                   'time_jumps': self.time_jumps})
        plan, rep = self.last_result.plan, self.last_result.report
        level, message = self._level(plan.formulation, rep)
        notices = self.notices.summary(now)
        if notices:
            level = max(level, Level.WARN)
            message += f'; {notices}'
        if self.safety_changed:
            level = max(level, Level.WARN)
            message += '; safety parameters changed at runtime: ' + ', '.join(
                f'{k} {a} -> {b}' for k, (a, b) in self.safety_changed.items())
        if degraded:
            level = max(level, Level.WARN)
            message += f'; {degraded}'
        return Diagnosis(level, message, self._values(plan, rep, notices))

    def _level(self, formulation: str, rep) -> tuple[Level, str]:
        """Give the level and message of the tick's own decisions (highest first)."""
        source = self.state.kind
        if self.implausible:
            tail = '' if self._nothing_published else '; stand-still plan published'
            return Level.ERROR, f'{formulation}: implausible plan ({self.implausible}){tail}'
        if source is Source.LOST:
            return Level.ERROR, f'state {self.state.reason}; stand-still plan published'
        if rep.fallen:
            return Level.ERROR, f'{formulation}: {rep.message or "fallen"}'
        if rep.fallback:
            return Level.ERROR, f'{formulation}: solve failed, fallback published ({rep.message})'
        message = f'{formulation}: {rep.status}'
        if rep.diverging:
            return Level.WARN, message + '; diverging'
        if self.command.kind is CommandStatus.TIMEOUT:
            return Level.WARN, message + f'; cmd_vel {self.command.reason}'
        if source in (Source.RESTARTED, Source.REJECTED, Source.BLENDED):
            return Level.WARN, message + f'; {self.state.reason}'
        return Level.OK, message

    def _values(self, plan, rep, notices: str) -> dict[str, Any]:
        pen, mpc, est = self.config.penalty, self.mpc, self.estimator.last
        replaced = (self._replaced or self.last_result).report
        values = {
            'tick': plan.tick, 'time': f'{plan.time:.3f}', 'formulation': plan.formulation,
            'qp_status': rep.status, 'ok': rep.found, 'fallback': rep.fallback,
            'solve_time': f'{rep.solve_time:.6f}', 'update_time': f'{rep.update_time:.6f}',
            'iterations': rep.iterations, 'residual': f'{rep.residual:.3e}',
            'xi_bound_l1': f'{rep.xi_bound_l1:.6g}', 'l1_xi': pen.l1_xi,
            'l1_exact': (bool(rep.xi_bound_l1 <= pen.l1_xi) if math.isfinite(rep.xi_bound_l1)
                         else 'not computed'),
            'xi_bound_linf': f'{rep.xi_bound_linf:.6g}', 'linf_xi': pen.linf_xi,
            'linf_exact': (bool(rep.xi_bound_linf <= pen.linf_xi)
                           if math.isfinite(rep.xi_bound_linf) else 'not computed'),
            'fallbacks': mpc.fallbacks, 'consecutive_failures': mpc.failures,
            'diverging': replaced.diverging,
            'capture_point_error': f'{replaced.capture_point_error:.6f}',
            'open_loop_ticks': self.open_loop_ticks,
            'mode': 'velocity' if mpc.velocity_goal is not None else 'footsteps',
            'fallen': rep.fallen,
            'state': self.state.reason,
            'estimate.verdict': est.verdict if est is not None else 'none',
            'estimate.innovation_position': f'{est.innovation[0]:.6f}' if est else 'nan',
            'estimate.innovation_velocity': f'{est.innovation[1]:.6f}' if est else 'nan',
            'estimate.rejected': self.estimator.rejected,
            'estimate.blended': self.estimator.blended,
            'reinitialisations': self.reinitialisations,
            'time_jumps': self.time_jumps,
            'cmd_vel': self.command.reason,
            'skipped_samples': self.skipped_samples,
            'late_ticks': self.late_ticks,
            'lateness': f'{self.lateness_ns * 1e-9:.6f}',
            'max_lateness': f'{self.max_lateness_ns * 1e-9:.6f}',
            'state_lost_ticks': self.skipped_ticks,
            'implausible_plans': self.implausible_plans,
            'implausible.reason': self.implausible,
            'implausible.holding': self.holding,
            'command_source': self.commands.source,
            'notices': notices or 'none',
        }
        values.update({f'notices.{k}': n for k, n in self.notices.counts.items()})
        values.update({f'safety.{k}': v for k, v in self.safety_values.items()})
        return values
