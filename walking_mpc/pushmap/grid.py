# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The push map's cells, walks, bisection and capturability bounds.

A *cell* is (formulation, phase, direction): a push of force F along the direction for
``duration`` seconds, starting at the phase's time t0 of one gait cycle of a 10-step straight
walk (0.04 m steps; the cycle runs from the touch-down of step 4 to that of step 6, two
steps, 1.2 s at the default gait). Its value is the largest F the walk survives, found by
:func:`bisect` between 0 (the unpushed walk, which walks) and ``high``. A walk *survives*
when it runs to its end (the plan's last touch-down plus 1.5 s on the LIPM, plus
``settle_after`` in MuJoCo) without a fall: on the LIPM the MPC's fall detection
(``mpc.fall_timeout`` of divergence), in MuJoCo the outcome ``walked`` (no plant fall nor
controller loss, :func:`walking_mpc.physics.walk.outcome_of`).

Every walk is one spec of :meth:`walking_mpc.campaign.engine.Engine.map` (a pure function of
its spec, so the map does not depend on the number of workers); a bisection round maps the
walks of every cell still open at once.

Formulations: ``bounded``, ``l1``, ``linf`` (the paper's, fixed timing) and ``l1+timing``
(l1 with ``mpc.step_timing`` on).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..capturability import capture_bound
from ..footsteps import straight_plan
from ..footsteps.timeline import Timeline
from ..params import WalkingConfig
from ..simulation import plant_step, Push, SETTLE_DURATION, simulate
from ..step_timing import candidates

#: (angle [deg] from +x, name): 8 directions, 45 deg apart
DIRECTIONS = ((0, 'forward'), (45, 'forward-left'), (90, 'left'), (135, 'back-left'),
              (180, 'back'), (225, 'back-right'), (270, 'right'), (315, 'forward-right'))
FORMULATIONS = ('bounded', 'l1', 'linf', 'l1+timing')
PLANTS = ('lipm', 'mujoco')
CYCLE_STEP = 4           # the gait cycle starts at the touch-down of this step
WALK_STEPS = 10
STEP_LENGTH = 0.04       # [m]


def formulation_label(name: str) -> tuple[str, bool]:
    """(formulation, step timing on) of a push-map formulation name (``l1+timing``)."""
    base, _, extra = name.partition('+')
    if extra not in ('', 'timing') or base not in ('bounded', 'jerk', 'l2', 'l1', 'linf'):
        raise ValueError(f'unknown push-map formulation {name!r}')
    return base, extra == 'timing'


def direction_vector(angle: float) -> tuple[float, float]:
    """Return the unit vector of ``angle`` [deg] (rounded to 1e-12: 90 deg is exactly (0, 1))."""
    a = math.radians(angle)
    return (round(math.cos(a), 12) + 0.0, round(math.sin(a), 12) + 0.0)


def walk_plan(config: WalkingConfig):
    """Return the push map's walk: 10 straight steps of 0.04 m."""
    return straight_plan(WALK_STEPS, STEP_LENGTH, config.gait)


def phases_of(config: WalkingConfig, n_phases: int) -> list[float]:
    """Return the push start times [s]: ``n_phases`` evenly over the gait cycle."""
    if n_phases < 1:
        raise ValueError(f'n_phases must be >= 1, got {n_phases}')
    tl = Timeline.from_plan(walk_plan(config), config.mpc.sampling_period, config.gait)
    T = config.mpc.sampling_period
    start = tl.steps[CYCLE_STEP].touchdown * T
    cycle = (tl.steps[CYCLE_STEP + 2].touchdown - tl.steps[CYCLE_STEP].touchdown) * T
    return [round(start + i * cycle / n_phases, 9) for i in range(n_phases)]


def cell_survives(spec: dict) -> dict:
    """
    One pushed walk of a spec (module-level and pure: the Engine's function).

    Spec keys: ``plant`` (lipm | mujoco), ``formulation`` (a push-map name), ``t0``,
    ``direction`` (2,), ``force`` [N], ``duration`` [s]; MuJoCo: ``sensors`` (nao | ideal),
    ``seed``.
    :return: {'survived': bool, 'max_foot_displacement': m, 'retimed': ticks retimed}.
    """
    form, timing = formulation_label(spec['formulation'])
    config = WalkingConfig().replace(mpc={'formulation': form, 'step_timing': timing})
    plan = walk_plan(config)
    F = float(spec['force'])
    push = Push(F * spec['direction'][0], F * spec['direction'][1], float(spec['t0']),
                float(spec['duration'])) if F > 0 else None
    if spec['plant'] == 'lipm':
        T = config.mpc.sampling_period
        tl = Timeline.from_plan(plan, T, config.gait)
        duration = tl.end_tick() * T + SETTLE_DURATION
        log = simulate(config, plan, duration=duration, push=push)
        s = log.summary()
        survived = log.fall_time is None and len(log.samples) == int(round(duration / T))
        retimed = sum(1 for t in log.ticks if t.get('step_timing'))
        return {'survived': bool(survived), 'max_foot_displacement': s['max_foot_displacement'],
                'retimed': retimed}
    if spec['plant'] != 'mujoco':
        raise ValueError(f'unknown plant {spec["plant"]!r}')
    from ..physics.report import summary
    from ..physics.sensors import SensorParams
    from ..physics.walk import run_physics
    sensors = SensorParams() if spec.get('sensors', 'nao') == 'nao' else SensorParams.ideal()
    log = run_physics(config, plan, push=push, sensors=sensors, seed=int(spec.get('seed', 0)))
    s = summary(log)
    return {'survived': log.outcome == 'walked', 'outcome': log.outcome,
            'max_foot_displacement': s['max_foot_displacement_m'], 'retimed': None}


def bisect(evaluate, cells: list, high: float, steps: int) -> dict:
    """
    Largest survivable force of every cell by bisection on [0, high], all cells per round.

    Round 0 tries ``high`` (a cell surviving it is censored: its value is ``high``); each of
    the ``steps`` rounds then halves [lo, hi] (lo survived, hi failed) at the middle.
    Assumes survival is monotone in the force (a larger push is not easier).

    :param evaluate: ``[(cell, force)] -> [bool]`` (survived), one call per round.
    :param cells: Hashable cell keys.
    :return: cell -> {'survived': lo, 'failed': hi (None if censored), 'censored': bool}.
    """
    if not high > 0 or steps < 0:
        raise ValueError('high must be > 0 and steps >= 0')
    state = {c: [0.0, float(high)] for c in cells}
    censored = set()
    batch = [(c, float(high)) for c in cells]
    for (c, F), ok in zip(batch, evaluate(batch)):
        if ok:
            state[c] = [F, F]
            censored.add(c)
    for _ in range(steps):
        batch = [(c, 0.5 * (lo + hi)) for c, (lo, hi) in state.items() if c not in censored]
        if not batch:
            break
        for (c, F), ok in zip(batch, evaluate(batch)):
            state[c][0 if ok else 1] = F
    return {c: {'survived': lo, 'failed': None if c in censored else hi,
                'censored': c in censored} for c, (lo, hi) in state.items()}


def unpushed_states(config: WalkingConfig, phases) -> list:
    """(2, 2) CoM position and velocity of the unpushed LIPM walk (bounded) at each phase."""
    cfg = config.replace(mpc={'formulation': 'bounded', 'step_timing': False})
    plan = walk_plan(cfg)
    log = simulate(cfg, plan)
    T = cfg.mpc.sampling_period
    out = []
    for t0 in phases:
        k = int(math.floor(t0 / T + 1e-9))
        s = log.samples[k]
        state = np.array([s['com'], s['com_vel'], s['com_acc']])
        dt = t0 - k * T
        if dt > 1e-12:
            state = plant_step(state, np.array(s['jerk']), k * T, dt, None, cfg.lipm.mass)
        out.append(state[:2])
    return out


def reaction_time(t0: float, T: float) -> float:
    """Return the first sample after a push start t0 [s]: when a sampled controller sees it."""
    return (math.floor(t0 / T + 1e-9) + 1) * T


def capture_bounds(config: WalkingConfig, phases, directions, duration: float,
                   timing: bool = False, steps_ahead: int = 3,
                   sampled: bool = False) -> np.ndarray:
    """
    Compute the LIPM capturability bound [N over ``duration``] of every (phase, direction).

    :func:`walking_mpc.capturability.capture_bound` from the unpushed walk's state; with
    ``timing`` the largest bound over the step-timing candidates of the swing (the nominal
    timing included); ``sampled``: the bound of a controller that reacts at the first sample
    after the push starts (:func:`reaction_time`; the candidates are those of that sample).
    """
    T = config.mpc.sampling_period
    states = unpushed_states(config, phases)
    t1s = [reaction_time(t0, T) for t0 in phases]
    states1 = unpushed_states(config, t1s) if sampled else [None] * len(phases)
    plan = walk_plan(config)
    substeps = _substeps(phases, duration, T)
    out = np.zeros((len(phases), len(directions)))
    for i, (t0, st) in enumerate(zip(phases, states)):
        base = Timeline.from_plan(plan, T, config.gait)
        tick = int(math.floor((t1s[i] if sampled else t0) / T + 1e-9))
        base.land(tick)
        timelines = [base]
        if timing:
            s, cands = candidates(base, tick, T, config.mpc.min_swing_duration)
            for ss in cands:
                tl = base.copy()
                tl.retime(s, ss)
                timelines.append(tl)
        reaction = (t1s[i], states1[i]) if sampled else None
        for j, angle in enumerate(directions):
            d = direction_vector(angle)
            out[i, j] = max(capture_bound(tl, config, t0, st, d, duration, steps_ahead,
                                          substeps, reaction) for tl in timelines) / duration
    return out


def _substeps(phases, duration: float, T: float) -> int:
    """Return the coarsest n (>= 4) such that T / n holds every phase and the duration."""
    for n in range(1, 21):
        dt = T / n
        if all(abs(t / dt - round(t / dt)) < 1e-6 for t in list(phases) + [duration]):
            return max(n, 4)
    raise ValueError('phases and duration need a common grid T / n, n <= 20')


@dataclass
class PushMap:
    """The push map: largest survived force per formulation, phase and direction."""

    plant: str
    formulations: tuple
    phases: list                 # push start times [s]
    directions: tuple            # angles [deg]
    duration: float              # [s]
    high: float                  # [N] largest force tried
    steps: int                   # bisection rounds
    survived: dict               # formulation -> (P, D) largest force survived [N]
    failed: dict                 # formulation -> (P, D) smallest force failed [N] (nan: none)
    bound: np.ndarray            # (P, D) capturability bound, fixed timing [N]
    bound_timing: np.ndarray     # (P, D) with the step-timing candidates [N]
    sensors: str = 'ideal'
    # the sampled bounds (the controller reacts at the first sample after the push starts)
    bound_sampled: np.ndarray | None = None           # (P, D) fixed timing [N]
    bound_timing_sampled: np.ndarray | None = None    # (P, D) step timing [N]
    meta: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        """JSON-serialisable content (forces in N over ``duration``; impulse = F duration)."""
        return {'plant': self.plant, 'formulations': list(self.formulations),
                'phases': list(self.phases), 'directions': list(self.directions),
                'direction_names': [dict(DIRECTIONS).get(a, str(a)) for a in self.directions],
                'duration': self.duration, 'high': self.high, 'bisection_steps': self.steps,
                'sensors': self.sensors,
                'survived': {f: v.tolist() for f, v in self.survived.items()},
                'failed': {f: np.where(np.isnan(v), None, v).tolist()
                           for f, v in self.failed.items()},
                'capture_bound': self.bound.tolist(),
                'capture_bound_timing': self.bound_timing.tolist(),
                'capture_bound_sampled': _list(self.bound_sampled),
                'capture_bound_timing_sampled': _list(self.bound_timing_sampled),
                'meta': self.meta}


def _list(a):
    return None if a is None else a.tolist()


def run_pushmap(engine, plant: str = 'lipm', formulations=FORMULATIONS, n_phases: int = 16,
                directions=tuple(a for a, _ in DIRECTIONS), duration: float = 0.1,
                high: float = 40.0, steps: int = 8, sensors: str = 'nao', seed: int = 0,
                path: str | None = None, progress: bool = False) -> PushMap:
    """
    Bisect every cell on ``engine`` (an :class:`~walking_mpc.campaign.engine.Engine`).

    :param path: Results file of the engine (JSON lines: resumable), None: memory.
    """
    if plant not in PLANTS:
        raise ValueError(f'plant must be one of {PLANTS}')
    for f in formulations:
        formulation_label(f)
    config = WalkingConfig()
    phases = phases_of(config, n_phases)
    cells = [(f, i, j) for f in formulations for i in range(len(phases))
             for j in range(len(directions))]

    def evaluate(batch):
        specs = []
        for (f, i, j), F in batch:
            spec = {'id': f'{plant}|{f}|p{i:02d}|d{int(directions[j]):03d}|F{F:.6f}',
                    'plant': plant, 'formulation': f, 't0': phases[i],
                    'direction': list(direction_vector(directions[j])), 'force': F,
                    'duration': duration}
            if plant == 'mujoco':
                spec.update(sensors=sensors, seed=seed)
            specs.append(spec)
        records = engine.map(cell_survives, specs, path=path, progress=progress,
                             label='walks')
        records = {r['id']: r for r in records}
        out = []
        for spec in specs:
            rec = records[spec['id']]
            if rec['status'] != 'done':
                raise RuntimeError(f'push map walk {spec["id"]} {rec["status"]}: '
                                   f'{rec.get("error")}')
            out.append(bool(rec['result']['survived']))
        return out

    res = bisect(evaluate, cells, high, steps)
    P, D = len(phases), len(directions)
    survived = {f: np.zeros((P, D)) for f in formulations}
    failed = {f: np.full((P, D), np.nan) for f in formulations}
    for (f, i, j), r in res.items():
        survived[f][i, j] = r['survived']
        failed[f][i, j] = np.nan if r['failed'] is None else r['failed']
    bound = capture_bounds(config, phases, directions, duration)
    bound_t = capture_bounds(config, phases, directions, duration, timing=True)
    bound_s = capture_bounds(config, phases, directions, duration, sampled=True)
    bound_ts = capture_bounds(config, phases, directions, duration, timing=True, sampled=True)
    return PushMap(plant, tuple(formulations), phases, tuple(directions), duration, high, steps,
                   survived, failed, bound, bound_t, sensors if plant == 'mujoco' else 'none',
                   bound_sampled=bound_s, bound_timing_sampled=bound_ts)


__all__ = ['DIRECTIONS', 'FORMULATIONS', 'PLANTS', 'PushMap', 'bisect', 'capture_bounds',
           'cell_survives', 'direction_vector', 'formulation_label', 'phases_of', 'reaction_time',
           'run_pushmap', 'unpushed_states', 'walk_plan']
