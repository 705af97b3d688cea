# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Drift of the walking odometry over a long MuJoCo walk (issue 24 item 6), no ROS.

What ``mujoco_simulator`` (``controller: true``) runs, in simulated time: the core MPC in
velocity mode makes a plan every 0.1 s for :class:`walking_mpc.physics.controller.PlanFollower`
(stabilizer, anchored feet, IK) on :class:`walking_mpc.physics.runner.PlantRunner` every 10 ms.
After each plant step the estimator's configuration (:attr:`PlantRunner.last_estimate`, the
:class:`~walking_mpc.physics.state_estimator.StateEstimator` that ``nao_estimator`` runs) is
fed to :class:`walking_mpc.odometry.FootprintOdometry` as ``nao_estimator`` feeds it; the
reference is MuJoCo's torso projected on the ground (:func:`walking_mpc.odometry.footprint` of
the plant's configuration). The sensors are exact (the plant's, as ``PlantRunner`` reads them):
the drift is that of the kinematic odometry itself (foot slip, servo compliance, the anchored
stance foot), not of sensor noise.

Run: ``python -m walking_mpc.tools.odometry_drift --distance 10 --speed 0.1``.
"""
from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from walking_mpc.mpc import WalkingMpc
from walking_mpc.odometry import footprint, FootprintOdometry
from walking_mpc.params import WalkingConfig
from walking_mpc.physics.controller import PlanFollower
from walking_mpc.physics.runner import PlantRunner
from walking_mpc.physics.walk import _com_plan, _steps_of

DT = 0.01       # [s] control period


def odometry_drift(distance: float = 10.0, speed: float = 0.1, turn: float = 0.0,
                   max_time: float | None = None, every: float = 1.0) -> dict:
    """
    Walk until MuJoCo's torso is ``distance`` [m] from its start; the odometry's error then.

    :param speed: Forward velocity goal [m/s].
    :param turn: Yaw rate goal [rad/s].
    :param max_time: Simulated time limit [s] (default: twice distance / speed).
    :param every: Period [s] of the recorded error series.
    :return: ``{'distance' (the path of the torso's footprint, its sway included),
        'displacement' (start to end, the walk's length), 'time', 'fallen', 'error_xy',
        'error_yaw', 'error_per_m',
        'series': [(t, path, error_xy, error_yaw)], 'wall_time'}``.
    """
    wall0 = time.perf_counter()
    cfg = WalkingConfig()
    T, c_z = cfg.mpc.sampling_period, cfg.lipm.com_height
    mpc = WalkingMpc(cfg)
    mpc.set_velocity_goal(speed, 0.0, turn)
    runner = PlantRunner(cfg.lipm, cfg.gait, settle_duration=0.3)
    follower = PlanFollower(runner, cfg.gait, dt=DT)
    odometry = FootprintOdometry()
    ratio = int(round(T / DT))
    max_time = max_time or 2.0 * distance / speed
    # both frames start where the robot stands: the odometry's origin is the estimator's world
    # origin, MuJoCo's is the plant's; compare displacements from the start
    start_truth = footprint(runner.plant.configuration())
    start_odom, _ = odometry.update(runner.last_estimate.q, 0)
    path, last, series, fallen = 0.0, start_truth[:2].copy(), [], False
    err_xy = err_yaw = 0.0
    d_true = np.zeros(3)
    k = 0
    while np.hypot(*d_true[:2]) < distance and k * DT < max_time:
        t = k * DT
        if k % ratio == 0:
            res = mpc.step(runner.filter.state)
            follower.set_plan(_com_plan(res, t, T, c_z, 0.3), _steps_of(res))
        targets, jerk = follower.command(t)
        out = runner.advance(DT, targets, jerk)
        follower.after_step()
        k += 1
        pose, _ = odometry.update(runner.last_estimate.q, int(round(k * DT * 1e9)))
        truth = footprint(runner.plant.configuration())
        path += float(np.hypot(*(truth[:2] - last)))
        last = truth[:2].copy()
        d_odom = _relative(start_odom, pose)
        d_true = _relative(start_truth, truth)
        err_xy = float(np.hypot(*(d_odom[:2] - d_true[:2])))
        err_yaw = float(math.remainder(d_odom[2] - d_true[2], math.tau))
        if k % int(round(every / DT)) == 0:
            series.append((round(k * DT, 3), path, err_xy, err_yaw))
        if out.fallen:
            fallen = True
            break
    return {'distance': path, 'displacement': float(np.hypot(*d_true[:2])), 'time': k * DT,
            'fallen': fallen, 'error_xy': err_xy,
            'error_yaw': err_yaw, 'error_per_m': err_xy / path if path > 0 else float('nan'),
            'speed': speed, 'turn': turn, 'series': series,
            'wall_time': time.perf_counter() - wall0}


def _relative(origin: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """(x, y, yaw) of ``pose`` in the frame of ``origin`` (both (x, y, yaw) in one frame)."""
    c, s = math.cos(origin[2]), math.sin(origin[2])
    dx, dy = pose[0] - origin[0], pose[1] - origin[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy,
                     math.remainder(pose[2] - origin[2], math.tau)])


def main(argv: list[str] | None = None) -> int:
    """Print the drift of one walk as JSON."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--distance', type=float, default=10.0, help='[m] from the start (MuJoCo)')
    p.add_argument('--speed', type=float, default=0.1, help='forward goal [m/s]')
    p.add_argument('--turn', type=float, default=0.0, help='yaw rate goal [rad/s]')
    args = p.parse_args(argv)
    r = odometry_drift(args.distance, args.speed, args.turn)
    print(json.dumps(r, indent=1))
    return 1 if r['fallen'] else 0


if __name__ == '__main__':
    raise SystemExit(main())
