# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
One physics episode of a campaign, and the specs of a campaign.

An episode is a closed-loop walk of NAO in MuJoCo (:func:`~walking_mpc.physics.walk.run_physics`)
on a straight plan with a turn (default 20 steps of 0.04 m, 0.1 rad per step), with an optional
push on the torso. Its spec (:func:`campaign_specs`) is a plain dict that holds everything the
walk depends on: the whole walking configuration (``config``, flat), the plan, the servo gain,
the push (drawn when the specs are made) and the episode's ``seed``. :func:`episode` is a pure
function of it, so a campaign gives the same results whatever the number of workers.

Seeds: the episode seed is drawn from (campaign seed, episode index) by
``numpy.random.SeedSequence``; three independent streams are spawned from it (:func:`streams`):
0 draws the push, 1 the model error, 2 seeds the sensor noise.

Push (``push_max_impulse`` > 0): impulse J uniform in [0, J_max] [N s] applied as a constant
force J / d over ``push_duration`` d (0.1 s) from a start uniform over one gait cycle (two
steps) after the touch-down of the second step (shorter if the walk ends before), rounded to
the control period; direction uniform in the plane (``any``) or +-90 deg (``lateral``) from
the robot's heading (the plan's yaw at the start of the push). ``phase`` is the start within
that window, in [0, 1).

Sensors and model error (``sensors``, ``noise_scale``, ``model_error`` of the spec): NAO's sensor
noise and delays (:class:`~walking_mpc.physics.sensors.SensorParams`, every sigma times
``noise_scale``) or ideal sensors; one model error of the MuJoCo model per episode
(:class:`~walking_mpc.physics.model_error.ModelError`) or the nominal model.

Outcome (:func:`classify`, ``PhysicsLog.outcome``, the first failure decides): ``walked``;
``fell`` (physical fall: MuJoCo's torso tilt or height); ``controller_loss`` (the controller
declared the robot lost first: the MPC refused its state, a ``StateError``). The engine adds
``timeout`` (wall-time limit or dead worker).
"""
from __future__ import annotations

import math

import numpy as np

from ..footsteps import straight_plan, validate_plan
from ..geometry import mean_angle, wrap_angle
from ..params import WalkingConfig
from ..physics.walk import PhysicsParams
from ..simulation import Push

#: version of the episode definition, in every spec: a results file of another version is
#: refused on resume instead of mixing two definitions
VERSION = 2
SENSORS = ('nao', 'ideal')
PUSH_DIRECTIONS = ('any', 'lateral')
OUTCOMES = ('walked', 'fell', 'controller_loss')
CONTROL_PERIOD = PhysicsParams().control_period    # [s] push starts are rounded to it


def episode_seed(campaign_seed: int, index: int) -> int:
    """Seed of episode ``index`` (63 bits), from the campaign seed and the index only."""
    ss = np.random.SeedSequence(int(campaign_seed), spawn_key=(int(index),))
    return int(ss.generate_state(1, np.uint64)[0] >> np.uint64(1))


def streams(seed: int) -> list:
    """Return the episode's independent seed sequences: push, model error, sensor noise."""
    return np.random.SeedSequence(int(seed)).spawn(3)


def push_window(plan, gait, duration: float = 0.0) -> tuple[float, float]:
    """
    Return (start, length) [s] of the window where pushes start.

    A gait cycle (two steps) from the touch-down of the second step, shortened so that a push
    of ``duration`` ends before the walk does (``PhysicsParams.settle_after`` after the last
    double support).
    """
    t = plan.touchdown_times()
    t0 = float(t[min(3, len(t) - 1)])
    end = float(t[-1]) + gait.double_support_duration + PhysicsParams().settle_after
    cycle = 2.0 * (gait.single_support_duration + gait.double_support_duration)
    return t0, max(0.0, min(cycle, end - duration - t0))


def heading_at(plan, t: float) -> float:
    """Return the plan's heading at time t: mean yaw of the two feet last landed [rad]."""
    times = plan.touchdown_times()
    i = max(1, int(np.searchsorted(times, t, side='right')) - 1)
    return float(mean_angle(plan.steps[i].yaw, plan.steps[i - 1].yaw))


def draw_push(rng: np.random.Generator, plan, gait, max_impulse: float, duration: float,
              direction: str) -> dict | None:
    """Draw one push (see the module docstring); None if ``max_impulse`` is 0."""
    if max_impulse <= 0.0:
        return None
    if direction not in PUSH_DIRECTIONS:
        raise ValueError(f'push direction {direction!r} not in {PUSH_DIRECTIONS}')
    impulse = float(rng.uniform(0.0, max_impulse))
    t0, length = push_window(plan, gait, duration)
    start = round((t0 + float(rng.uniform(0.0, 1.0)) * length) / CONTROL_PERIOD) \
        * CONTROL_PERIOD
    if direction == 'any':
        angle = float(rng.uniform(-math.pi, math.pi))
    else:
        angle = math.pi / 2 if rng.integers(2) else -math.pi / 2
    heading = heading_at(plan, start)
    world = wrap_angle(heading + angle)
    force = impulse / duration
    return {'impulse': impulse, 'force': force, 'duration': duration,
            'start': round(start, 6), 'phase': (start - t0) / length if length else 0.0,
            'direction': angle,
            'heading': heading, 'fx': force * math.cos(world), 'fy': force * math.sin(world)}


def campaign_specs(episodes: int, seed: int = 0, config: WalkingConfig | None = None,
                   steps: int = 20, step_length: float = 0.04, yaw_rate: float = 0.1,
                   push_max_impulse: float = 0.0, push_duration: float = 0.1,
                   push_direction: str = 'any', leg_kp: float = 200.0,
                   sensors: str = 'nao', noise_scale: float = 1.0,
                   model_error: bool = True, delays: tuple | None = None) -> list:
    """
    Make the specs of a campaign of ``episodes`` walks (see the module docstring).

    :param config: Walking configuration (default: the installed ``walking_mpc.yaml``).
    :param push_max_impulse: Largest push impulse [N s]; 0: no pushes.
    :param sensors: ``nao`` (noise and delays of ``SensorParams``, sigmas times
        ``noise_scale``) or ``ideal``.
    :param model_error: Draw a model error of the MuJoCo model per episode.
    :param delays: (sensing, actuation) delays [s] instead of ``SensorParams``' (nao only).
    :return: Specs ``{'id': '00007', 'index': 7, 'seed': ..., ...}``, JSON-serialisable.
    :raises PlanError: If the plan breaks a rule (step length, yaw rate).
    """
    from ..params import load_config
    config = config or load_config()
    if episodes < 0:
        raise ValueError(f'episodes must be >= 0, got {episodes}')
    if sensors not in SENSORS:
        raise ValueError(f'sensors {sensors!r} not in {SENSORS}')
    if push_duration <= 0.0:
        raise ValueError(f'push duration must be positive, got {push_duration}')
    plan = straight_plan(steps, step_length, config.gait, yaw_rate)
    validate_plan(plan, config.gait, config.mpc.sampling_period)   # refused here, not per worker
    flat = {k: list(v) if isinstance(v, tuple) else v for k, v in config.flat().items()}
    specs = []
    for i in range(episodes):
        s = episode_seed(seed, i)
        rng = np.random.default_rng(streams(s)[0])
        specs.append({'id': f'{i:05d}', 'index': i, 'seed': s, 'version': VERSION,
                      'config': flat, 'steps': steps, 'step_length': step_length,
                      'yaw_rate': yaw_rate, 'leg_kp': leg_kp, 'sensors': sensors,
                      'noise_scale': noise_scale, 'model_error': model_error,
                      **({} if delays is None else {'delays': [float(d) for d in delays]}),
                      'push': draw_push(rng, plan, config.gait, push_max_impulse,
                                        push_duration, push_direction)})
    return specs


def _physics_kwargs(spec: dict) -> dict:
    """
    Return the sensor and model-error arguments of ``run_physics`` for this episode.

    The one place where the episode's sensors and model error are wired: the model error is
    drawn from stream 1 of :func:`streams`, the sensor noise seeded from stream 2.
    """
    from ..physics.model_error import ModelError
    from ..physics.sensors import SensorParams
    _, error_stream, sensor_stream = streams(spec['seed'])
    sensors = SensorParams.ideal() if spec['sensors'] == 'ideal' else \
        SensorParams().scaled(spec['noise_scale'])
    if spec.get('delays') is not None and spec['sensors'] != 'ideal':
        sensing, actuation = spec['delays']
        sensors = sensors.replace(sensing_delay=sensing, actuation_delay=actuation)
    error = ModelError.draw(np.random.default_rng(error_stream)) if spec['model_error'] \
        else None
    return {'sensors': sensors, 'model_error': error,
            'seed': int(sensor_stream.generate_state(1, np.uint64)[0] >> np.uint64(1))}


def classify(log) -> str:
    """Outcome of a walk: ``walked``, ``fell`` (physical) or ``controller_loss``."""
    return log.outcome          # physics.walk.outcome_of: the first failure decides


def _finite(x):
    x = float(x)
    return x if math.isfinite(x) else None


def metrics(log) -> dict:
    """Return the per-episode metrics of a walk (MuJoCo's ground truth), JSON-friendly."""
    from ..physics.report import summary
    s = summary(log)
    torque = np.asarray(log.torque_ratio, dtype=float)
    return {'outcome': classify(log), 'steps_taken': int(s['steps_taken']),
            'fall_time': None if s['fall_time'] is None else float(s['fall_time']),
            'cop_zmp_rms_m': _finite(s['cop_zmp_rms_m']), 'max_slip_m': _finite(s['max_slip_m']),
            'torque_median': _finite(np.median(torque)) if torque.size else None,
            'torque_max': _finite(np.max(torque)) if torque.size else None,
            'torque_saturated_fraction': _finite(s['torque_saturated_fraction']),
            'max_tilt_deg': _finite(s['max_tilt_deg']), 'distance': _finite(s['distance']),
            'planned_distance': _finite(s['planned_distance']),
            'max_foot_displacement_m': _finite(s['max_foot_displacement_m']),
            'mpc_fallbacks': int(s['mpc_fallbacks']), 'sim_time': _finite(s['sim_time']),
            'loss_time': s['loss_time'], 'plant_fall_time': s['plant_fall_time'],
            'model_error': s['model_error']}


def episode(spec: dict) -> dict:
    """
    Run one episode: a pure function of the spec (see the module docstring).

    :return: :func:`metrics` of the walk with the spec's push.
    """
    from ..physics.model import PlantParams
    from ..physics.walk import run_physics
    if spec.get('version') != VERSION:
        raise ValueError(f'episode spec version {spec.get("version")} != {VERSION}')
    config = WalkingConfig.from_flat(spec['config'])
    plan = straight_plan(spec['steps'], spec['step_length'], config.gait, spec['yaw_rate'])
    p = spec.get('push')
    push = None if p is None else Push(p['fx'], p['fy'], p['start'], p['duration'])
    log = run_physics(config, plan, push=push, plant_params=PlantParams(leg_kp=spec['leg_kp']),
                      **_physics_kwargs(spec))
    return {**metrics(log), 'push': p}


__all__ = ['campaign_specs', 'classify', 'draw_push', 'episode', 'episode_seed', 'heading_at',
           'metrics', 'OUTCOMES', 'PUSH_DIRECTIONS', 'push_window', 'streams', 'VERSION']
