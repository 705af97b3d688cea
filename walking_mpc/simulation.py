# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Closed-loop simulation on the LIPM, without ROS.

The plant integrates the first jerk of each MPC
solution exactly over T; an optional external force F on the CoM, unknown to the MPC, adds
F / m to the CoM velocity and position only (so the plant's ZMP stays C_z of its state, eq.
(3)). This is the paper's Section VI experiment: ``walking-mpc simulate`` (its options live in
:mod:`walking_mpc.cli`, its figures in :mod:`walking_mpc.tools.figures`); this module holds
the loop and the JSON log only.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .exceptions import StateError
from .footsteps import FootstepPlan, straight_plan
from .lipm import zmp_from_state
from .mpc import WalkingMpc
from .params import WalkingConfig
from .lipm_plant import advance, Disturbance, JerkPlan


INITIAL_FEET = 2      # timeline steps 0 and 1: the stance feet at the start, down before t = 0
SETTLE_DURATION = 1.5     # [s] simulated after the plan's last step (footstep mode)
VELOCITY_DURATION = 10.0  # [s] simulated in velocity mode without a duration


def landed_before_fall(index: int, landed: bool, touchdown_time: float | None,
                       fall_time: float | None) -> bool:
    """
    Tell whether a step counts as taken: after the initial feet, landed, before any fall.

    :param index: Timeline index of the step.
    :param touchdown_time: Its touch-down [s] (None for the initial feet).
    :param fall_time: When the robot was taken as fallen [s], or None: a step touching down
        at or after it is not taken.
    """
    if index < INITIAL_FEET or not landed or touchdown_time is None:
        return False
    return fall_time is None or touchdown_time < fall_time - 1e-9


@dataclass(frozen=True)
class Push:
    """A constant force [N] on the CoM from ``start`` for ``duration`` [s]."""

    fx: float
    fy: float
    start: float
    duration: float

    def disturbance(self, mass: float) -> Disturbance:
        """Convert to the plant's push: F / m [m/s^2] over [start, start + duration)."""
        start_ns = int(round(self.start * 1e9))
        return Disturbance(start_ns, start_ns + int(round(self.duration * 1e9)),
                           np.array([self.fx, self.fy]) / mass)


@dataclass
class SimulationLog:
    """Everything a simulation produced (the JSON file's content)."""

    config: WalkingConfig
    formulation: str
    samples: list = field(default_factory=list)
    ticks: list = field(default_factory=list)
    footsteps: list = field(default_factory=list)
    push: Push | None = None
    results: list = field(default_factory=list)   # MpcResult per tick (not serialised)
    fall_time: float | None = None                # [s] when the robot was taken as fallen
    fall_reason: str = ''

    def summary(self) -> dict:
        """Summarise: steps taken, foot displacement, divergence and solve-time figures."""
        disp = [float(np.hypot(*(np.array(f['actual'][:2]) - f['ref'][:2])))
                for f in self.footsteps]
        solve = np.array([t['solve_time'] for t in self.ticks]) * 1e3
        tick_ms = np.array([t['tick_time'] for t in self.ticks]) * 1e3
        # the feet are back on the references from the first step after which every step
        # lands exactly on its reference (|dF| < 1e-6 m), given that an earlier one moved;
        # steps count only when they touched down before the fall
        back = None
        moved = [f['index'] for f, dd in zip(self.footsteps, disp) if dd > 1e-6]
        if moved and moved[-1] + 1 < len(self.footsteps):
            nxt = self.footsteps[moved[-1] + 1]
            if landed_before_fall(nxt['index'], nxt['landed'], nxt['touchdown_time'],
                                  self.fall_time):
                back = nxt['touchdown_time']
        xi1 = [t['xi_bound_l1'] for t in self.ticks if t['xi_bound_l1'] is not None]
        xinf = [t['xi_bound_linf'] for t in self.ticks if t['xi_bound_linf'] is not None]
        diverged = [t['tick'] for t in self.ticks if t['diverging']]
        landed = sum(landed_before_fall(f['index'], f['landed'], f['touchdown_time'],
                                        self.fall_time) for f in self.footsteps)
        return {
            'formulation': self.formulation,
            'fallen': self.fall_time is not None,
            'fall_time': self.fall_time,
            'fall_reason': self.fall_reason,
            'steps_taken': landed,
            'max_foot_displacement': max(disp) if disp else 0.0,
            'feet_back_on_reference_at': back,
            'diverged': bool(diverged),
            'first_divergence_at': None if not diverged else diverged[0] *
            self.config.mpc.sampling_period,
            'fallbacks': sum(1 for t in self.ticks if t['fallback']),
            # mpc.step_timing: ticks that landed the swing sooner
            'retimed_ticks': sum(1 for t in self.ticks if t.get('step_timing')),
            'solve_ms_median': float(np.median(solve)) if len(solve) else 0.0,
            'solve_ms_max': float(np.max(solve)) if len(solve) else 0.0,
            'tick_ms_median': float(np.median(tick_ms)) if len(tick_ms) else 0.0,
            # None: not computed (the bounds exist for l1 and linf only)
            'max_xi_bound_l1': max(xi1, default=None),
            'max_xi_bound_linf': max(xinf, default=None),
            'median_xi_bound_l1': float(np.median(xi1)) if xi1 else None,
            'median_xi_bound_linf': float(np.median(xinf)) if xinf else None,
        }

    def to_json(self) -> dict:
        """Return the documented JSON structure (see README)."""
        params = self.config.flat()
        params = {k: (list(v) if isinstance(v, tuple) else v) for k, v in params.items()}
        params['mpc.zmp_bounds_convention'] = (
            'd_z = (front, left, back, right) [m] from the sole point (ankle projection) in '
            'the foot frame: -back <= q_x <= front, -right <= q_y <= left (paper Fig. 1, '
            'D_z = [[-1, 0], [0, -1], [1, 0], [0, 1]])')
        return {'params': params, 'formulation': self.formulation,
                'push': None if self.push is None else self.push.__dict__,
                'samples': self.samples, 'footsteps': self.footsteps, 'ticks': self.ticks,
                'summary': self.summary()}


def plant_step(state: np.ndarray, jerk: np.ndarray, t0: float, T: float, push: Push | None,
               mass: float) -> np.ndarray:
    """Integrate the plant over [t0, t0 + T] with one jerk and the push (:func:`plant.advance`)."""
    t0_ns = int(round(t0 * 1e9))
    t1_ns = t0_ns + int(round(T * 1e9))
    plan = JerkPlan(np.array([t0_ns, t1_ns], dtype=np.int64), np.asarray(jerk, dtype=float)[None])
    pushes = () if push is None else (push.disturbance(mass),)
    return advance(state, t0_ns, t1_ns, plan, pushes)


def simulate(config: WalkingConfig, plan: FootstepPlan | None = None,
             velocity_goal: tuple | None = None, duration: float | None = None,
             push: Push | None = None, initial_state: np.ndarray | None = None,
             velocity_schedule: list | None = None) -> SimulationLog:
    """
    Run the closed loop.

    :param config: configuration (its ``mpc.formulation`` is used).
    :param plan: footstep plan (footstep mode); default 10 steps of 4 cm forward.
    :param velocity_goal: (vx, vy, wz) for velocity mode instead of a plan.
    :param duration: simulated time [s]; default until the plan's walk ends + 1.5 s
        (``SETTLE_DURATION``), 10 s in velocity mode (``VELOCITY_DURATION``).
    :param push: optional external force.
    :param velocity_schedule: optional [(t, (vx, vy, wz))] goal changes in velocity mode.
    :return: the log.
    """
    T = config.mpc.sampling_period
    if plan is None and velocity_goal is None:
        plan = straight_plan(10, 0.04, config.gait)
    mpc = WalkingMpc(config, plan)
    if velocity_goal is not None:
        mpc.set_velocity_goal(*velocity_goal)
    if duration is None:
        duration = mpc.timeline.end_tick() * T + SETTLE_DURATION if velocity_goal is None \
            else VELOCITY_DURATION
    n_ticks = int(round(duration / T))
    state = np.zeros((3, 2))
    st = mpc.timeline.steps
    state[0] = 0.5 * (st[0].actual + st[1].actual)
    if initial_state is not None:
        state = np.array(initial_state, dtype=float)
    log = SimulationLog(config, config.mpc.formulation, push=push)
    lp = config.lipm
    schedule = sorted(velocity_schedule or [], key=lambda e: e[0])
    for k in range(n_ticks):
        t = k * T
        while schedule and schedule[0][0] <= t + 1e-9:
            mpc.set_velocity_goal(*schedule.pop(0)[1])
        t0 = time.perf_counter()
        try:
            res = mpc.step(state, tick=k)
        except StateError as exc:   # the plant left the plausible range: it has fallen
            if log.ticks:
                log.ticks[-1]['diverging'] = True
            log.fall_time, log.fall_reason = t, str(exc)
            break
        tick_time = time.perf_counter() - t0
        support, a, b, _, _ = mpc.timeline.phase_at(k)
        zmp = zmp_from_state(state, lp.com_height, lp.gravity)
        log.samples.append({
            't': t, 'com': state[0].tolist(), 'com_vel': state[1].tolist(),
            'com_acc': state[2].tolist(), 'zmp': zmp.tolist(), 'jerk': res.plan.jerk[0].tolist(),
            'phase': support.name.lower(), 'support': sorted({int(a), int(b)})})
        rep = res.report
        log.ticks.append({
            'tick': k, 't': t, 'status': rep.status, 'ok': rep.found, 'fallback': rep.fallback,
            'iterations': rep.iterations, 'solve_time': rep.solve_time,
            'update_time': rep.update_time, 'tick_time': tick_time,
            'diverging': rep.diverging, 'capture_point_error': rep.capture_point_error,
            'step_timing': None if rep.step_timing is None else list(rep.step_timing),
            'capture_steps': rep.capture_steps,
            'xi_bound_l1': _finite(rep.xi_bound_l1), 'xi_bound_linf': _finite(rep.xi_bound_linf),
            'foot_displacement': {str(s): v.tolist()
                                  for s, v in res.plan.foot_displacement.items()}})
        log.results.append(res)
        if res.report.fallen:          # the MPC stopped the steps: the walk is over
            log.fall_time, log.fall_reason = t, res.report.message
            break
        state = plant_step(state, res.plan.jerk[0], t, T, push, lp.mass)
        if not np.all(np.isfinite(state)) or np.max(np.abs(state)) > 1e3:
            break
    contacts: dict[int, list[int]] = {}
    for s in log.samples:
        k = int(round(s['t'] / T))
        for i in s['support']:
            contacts.setdefault(i, []).append(k)
    for rep in mpc.report_steps():
        ks = contacts.get(rep.index, [])
        log.footsteps.append({
            'index': rep.index, 'side': rep.side, 'ref': rep.ref.tolist(),
            'actual': rep.actual.tolist(), 'landed': rep.landed,
            # the initial feet were down before the start: no touch-down time (null); step 1's
            # is the start of the initial double support
            'touchdown_time': (None if rep.initial or not math.isfinite(rep.touchdown_time)
                               else rep.touchdown_time),
            'first_contact_sample': ks[0] if ks else None,
            'last_contact_sample': ks[-1] if ks else None})
    return log


def _finite(v: float):
    return float(v) if math.isfinite(v) else None
