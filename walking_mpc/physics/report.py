# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Figures of a physics walk (ground truth) and the ``walking-mpc physics`` command.

Summary keys (all from MuJoCo's ground truth, never from the controller's estimate):

- ``outcome``: ``walked``, ``fell`` (the plant fell: torso tilt or height) or
  ``controller_loss`` (the MPC refused its state as implausible first, ``StateError``);
  ``fallen`` (either), ``fall_time`` [s after the start of the walk], ``plant_fall_time``,
  ``loss_time``;
- ``sensors`` (``ideal`` or ``nao``), ``noise_scale``, the delays, ``seed``, ``model_error``
  (its scalar part, or None);
- ``steps_taken``: footsteps after the two initial feet that the MPC saw land before any fall;
- ``distance``: displacement of the midpoint of the two soles, start to end [m];
  ``planned_distance``: the same for the MPC's footsteps (as adapted), from the initial feet
  to the last two steps the MPC saw land [m];
- ``max_tilt_deg``: largest torso tilt from the vertical;
- ``max_slip_m``: largest horizontal displacement of a foot while in contact, from where it
  touched down;
- ``cop_zmp_rms_m``: RMS of the contact CoP minus the plan's ZMP (while a foot is in contact);
- ``max_torque_ratio``: largest |tau*| / effort of the servo demand before the clamp, and
  ``torque_saturated_fraction``: the share of control periods with a servo at its clamp;
  ``max_applied_torque_ratio``: the largest |tau| / effort MuJoCo applied (the clamp);
- ``max_foot_displacement_m``: largest |F_i - F_i^ref| of the MPC's footsteps (l1 / l-inf);
- ``wall_time``, ``sim_time`` and ``real_time_factor`` (simulated / wall).
"""
from __future__ import annotations

import json
import math
import os
import sys

import numpy as np

from ..exceptions import WalkingMpcError
from ..simulation import landed_before_fall, Push
from ..walk_options import add_walk_arguments, walk_from_args
from .model import PlantParams
from .model_error import ModelError
from .sensors import SensorParams
from .walk import FEEDBACKS, PhysicsLog, PhysicsParams, run_physics


def slip(log: PhysicsLog) -> float:
    """Largest horizontal foot displacement while in contact since touch-down [m]."""
    worst = 0.0
    for side in ('left', 'right'):
        start = None
        for soles in log.soles_true:
            pos, contact = soles[side]
            if not contact:
                start = None
                continue
            if start is None:
                start = pos[:2].copy()
            worst = max(worst, float(np.hypot(*(pos[:2] - start))))
    return worst


def summary(log: PhysicsLog) -> dict:
    """Summarise a walk (see the module docstring)."""
    steps = log.footsteps
    landed = sum(landed_before_fall(f.index, f.landed, f.touchdown_time, log.fall_time)
                 for f in steps)
    first, last = log.soles_true[0], log.soles_true[-1]
    mid0 = 0.5 * (first['left'][0][:2] + first['right'][0][:2])
    mid1 = 0.5 * (last['left'][0][:2] + last['right'][0][:2])
    down = [f for f in steps if f.landed] or steps[:2]
    plan0 = 0.5 * (steps[0].actual[:2] + steps[1].actual[:2])
    plan1 = 0.5 * (down[-1].actual[:2] + down[-2].actual[:2])
    err = [np.sum((c - z) ** 2) for c, z in zip(log.cop_true, log.zmp_plan) if c is not None]
    disp = [float(np.hypot(*(f.actual[:2] - f.ref[:2]))) for f in steps]
    torque = np.array(log.torque_ratio)
    return {
        'formulation': log.config.mpc.formulation,
        'feedback': log.params.feedback,
        'stabilizer': log.params.stabilizer,
        'leg_kp': log.plant_params.leg_kp,
        'push': None if log.push is None else log.push.__dict__,
        'outcome': log.outcome,
        'fallen': bool(log.fallen),
        'fall_time': log.fall_time,
        'plant_fall_time': log.plant_fall_time,
        'loss_time': log.loss_time,
        'sensors': 'ideal' if log.sensors is None or log.sensors.is_ideal else 'nao',
        'noise_scale': None if log.sensors is None else log.sensors.noise_scale,
        'sensing_delay': None if log.sensors is None else log.sensors.sensing_delay,
        'actuation_delay': None if log.sensors is None else log.sensors.actuation_delay,
        'seed': log.seed,
        'model_error': None if log.model_error is None or log.model_error.is_none
        else log.model_error.summary(),
        'steps_taken': landed,
        'distance': float(np.hypot(*(mid1 - mid0))),
        'planned_distance': float(np.hypot(*(plan1 - plan0))),
        'max_tilt_deg': float(np.degrees(max(log.tilt))),
        'max_slip_m': slip(log),
        'cop_zmp_rms_m': float(math.sqrt(np.mean(err))) if err else float('nan'),
        'max_torque_ratio': float(np.max(torque)),
        'torque_saturated_fraction': float(np.mean(torque > 1.0)),
        'max_applied_torque_ratio': float(log.plant.max_applied_ratio),
        'max_foot_displacement_m': max(disp, default=0.0),
        'mpc_fallbacks': sum(1 for r in log.results if r.report.fallback),
        'sim_time': log.sim_time,
        'wall_time': log.wall_time,
        'real_time_factor': log.sim_time / log.wall_time if log.wall_time > 0 else 0.0,
    }


def to_json(log: PhysicsLog) -> dict:
    """Summary, parameters and the per-period series (ground truth and plan)."""
    def arr(values):
        return [None if v is None else np.asarray(v).tolist() for v in values]
    return {'summary': summary(log), 'params': log.params.to_dict(),
            'plant': log.plant_params.to_dict(),
            'series': {'t': log.t, 'com_true': arr(log.com_true), 'com_est': arr(log.com_est),
                       'com_plan': arr(log.com_plan), 'zmp_plan': arr(log.zmp_plan),
                       'cop_true': arr(log.cop_true), 'tilt': log.tilt,
                       'torque_ratio': log.torque_ratio, 'com_offset': arr(log.offset)},
            'footsteps': [{'index': f.index, 'side': f.side, 'ref': f.ref.tolist(),
                           'actual': f.actual.tolist(), 'landed': f.landed}
                          for f in log.footsteps]}


def save_plot(log: PhysicsLog, path: str) -> None:
    """Top view (feet, CoM, CoP) and x/y against time (plan ZMP, CoP, CoM true/estimated)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon
    from ..ik.zmp import foot_corners
    from ..ik.swing import xyzyaw_to_pose
    t = np.array(log.t)
    com = np.array(log.com_true)[:, :2]
    est = np.array(log.com_est)
    zmp = np.array(log.zmp_plan)
    cop = np.array([np.full(2, np.nan) if c is None else c for c in log.cop_true])
    fig, axes = plt.subplots(3, 1, figsize=(9, 10))
    ax = axes[0]
    for f in log.footsteps:
        for pose, colour in ((f.ref, 'k'), (f.actual, 'r')):
            corners = foot_corners(xyzyaw_to_pose(np.array([pose[0], pose[1], 0.0, pose[2]])),
                                   f.side)
            ax.add_patch(Polygon(corners[:, :2], fill=False, ec=colour, lw=0.8))
    ax.plot(cop[:, 0], cop[:, 1], '.', ms=1.5, c='tab:orange', label='contact CoP')
    ax.plot(zmp[:, 0], zmp[:, 1], c='tab:blue', lw=0.8, label='plan ZMP')
    ax.plot(com[:, 0], com[:, 1], c='k', lw=1.2, label='CoM (MuJoCo)')
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    s = summary(log)
    ax.set_title(f'{s["formulation"]}, feedback {s["feedback"]}: '
                 + (f'fell at {s["fall_time"]:.2f} s' if s['fallen'] else 'walked')
                 + f', CoP - ZMP {1000 * s["cop_zmp_rms_m"]:.1f} mm RMS')
    ax.legend(fontsize=7, loc='upper left')
    for i, axis in enumerate('xy'):
        ax = axes[1 + i]
        ax.plot(t, zmp[:, i], c='tab:blue', lw=0.8, label='plan ZMP')
        ax.plot(t, cop[:, i], c='tab:orange', lw=0.6, label='contact CoP')
        ax.plot(t, com[:, i], c='k', lw=1.2, label='CoM (MuJoCo)')
        ax.plot(t, est[:, i], 'g--', lw=0.8, label='CoM (estimate)')
        if log.push is not None:
            ax.axvspan(log.push.start, log.push.start + log.push.duration, color='r',
                       alpha=0.15, label='push')
        ax.set_ylabel(f'{axis} [m]')
        ax.legend(fontsize=7, loc='upper left')
    axes[2].set_xlabel('t [s]')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def save_gif(log: PhysicsLog, path: str, fps: int = 20) -> None:
    """
    Render the recorded frames headless (``MUJOCO_GL=egl``) into an animated GIF.

    :raises RuntimeError: If offscreen rendering is unavailable (the message says why).
    """
    os.environ.setdefault('MUJOCO_GL', 'egl')
    import mujoco
    from PIL import Image
    plant = log.plant
    try:
        renderer = mujoco.Renderer(plant.model, 240, 320)
    except Exception as exc:   # noqa: B902 - any GL failure means no rendering here
        raise RuntimeError(f'offscreen rendering unavailable (MUJOCO_GL='
                           f'{os.environ.get("MUJOCO_GL")}): {exc}') from None
    camera = mujoco.MjvCamera()
    camera.distance, camera.elevation, camera.azimuth = 1.2, -15.0, 120.0
    images = []
    data = mujoco.MjData(plant.model)
    for qpos in log.frames:
        data.qpos[:] = qpos
        mujoco.mj_forward(plant.model, data)
        camera.lookat[:] = (qpos[0], qpos[1], 0.2)
        renderer.update_scene(data, camera)
        images.append(Image.fromarray(renderer.render()))
    renderer.close()
    if not images:
        raise RuntimeError('no frames recorded')
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps),
                   loop=0)


# ---------------------------------------------------------------------- CLI
def add_arguments(p) -> None:
    """Arguments of ``walking-mpc physics``."""
    add_walk_arguments(p)
    p.add_argument('--duration', type=float, help='[s] simulated time (default: the plan)')
    p.add_argument('--push', nargs=4, type=float, metavar=('FX', 'FY', 'T0', 'DURATION'),
                   help='force [N] on the torso from T0 for DURATION [s]')
    p.add_argument('--kp', type=float, default=PlantParams().leg_kp,
                   help='leg servo gain [N m/rad] (kv = kv_ratio kp, model.PlantParams)')
    p.add_argument('--feedback', choices=FEEDBACKS, default='estimate',
                   help='state given to the MPC: estimate (default), open_loop, raw')
    p.add_argument('--no-stabilizer', action='store_true', help='DCM stabilizer off')
    p.add_argument('--sensors', choices=('nao', 'ideal'), default='nao',
                   help='nao (default): NAO encoders, IMU, four FSR cells per foot, 10 ms '
                   'sensing + 10 ms actuation delay (physics.sensors.SensorParams); ideal: '
                   'exact sensors, no delay')
    p.add_argument('--seed', type=int, default=0, help='seed of the noise and model error')
    p.add_argument('--noise-scale', type=float, default=1.0,
                   help='factor on every sensor noise sigma (nao)')
    p.add_argument('--sensing-delay', type=float, help='[s] (nao; default 0.01)')
    p.add_argument('--actuation-delay', type=float, help='[s] (nao; default 0.01)')
    p.add_argument('--model-error', action='store_true',
                   help='draw a model error of the MuJoCo model from the seed '
                   '(physics.model_error.ModelErrorParams)')
    p.add_argument('--json', help='write the summary and series as JSON')
    p.add_argument('--plot', help='write a figure (PNG)')
    p.add_argument('--gif', help='write an animated GIF (headless, MUJOCO_GL=egl)')


def sensors_from_args(args) -> tuple[SensorParams, ModelError | None]:
    """Return the sensor parameters and the model error (drawn from the seed) of the options."""
    if args.sensors == 'ideal':
        sensors = SensorParams.ideal()
    else:
        changes = {'noise_scale': args.noise_scale}
        if args.sensing_delay is not None:
            changes['sensing_delay'] = args.sensing_delay
        if args.actuation_delay is not None:
            changes['actuation_delay'] = args.actuation_delay
        sensors = SensorParams().replace(**changes)
    error = None
    if args.model_error:        # its own stream: the sensors keep theirs (seed)
        error = ModelError.draw(np.random.default_rng([args.seed, 1]))
    return sensors, error


def run(args) -> int:
    """Run ``walking-mpc physics``: print the summary; 0, or 1 on a configuration error."""
    try:
        config, plan, goal = walk_from_args(args)
        push = Push(*args.push) if args.push else None
        params = PhysicsParams(feedback=args.feedback, stabilizer=not args.no_stabilizer)
        sensors, error = sensors_from_args(args)
        log = run_physics(config, plan, goal, args.duration, push, params,
                          PlantParams(leg_kp=args.kp), record_frames=5 if args.gif else 0,
                          sensors=sensors, seed=args.seed, model_error=error)
    except WalkingMpcError as exc:
        print(f'walking-mpc physics: {exc}', file=sys.stderr)
        return 1
    s = summary(log)
    for key, value in s.items():
        print(f'{key}: {value}')
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as fh:
            json.dump(to_json(log), fh, indent=1)
        print(f'wrote {args.json}')
    if args.plot:
        save_plot(log, args.plot)
        print(f'wrote {args.plot}')
    if args.gif:
        try:
            save_gif(log, args.gif)
            print(f'wrote {args.gif}')
        except RuntimeError as exc:
            print(f'walking-mpc physics: no GIF: {exc}', file=sys.stderr)
            return 3
    return 0
