# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
A 10-step walk with a lateral push through the whole-body IK, and its figures.

The CoM plan is an independent, simple source (not the MPC): a ZMP preview solved once by
least squares over the whole walk with the LIPM preview matrices of :mod:`walking_mpc.lipm`,

    min_U || P_zs x_0 + P_zu U - Z_ref ||^2 + r || U ||^2   (per axis),

with Z_ref the footstep centres in single support and a linear blend in double support, at the
configuration's period T, c_z and g (the same LIPM as the MPC's). At
``push_time`` the CoM velocity jumps by ``push_velocity`` (an impulse), the landing of the
swinging foot moves by ``landing_shift`` (what the MPC's foot adaptation does online), and
the CoM plan is solved again from the pushed state. The swing re-plans mid-air.

The joint trajectory then gives the multibody ZMP (RNEA), compared with the LIPM ZMP of the CoM
plan and checked against the support polygon of the NAO foot rectangle.

Both walks share one loop (:func:`_walk`) over a CoM source: the least-squares plan above
(:func:`run_walk`) or the MPC on a LIPM plant (:func:`run_mpc_walk`). Run
``python3 -m walking_mpc.tools.ik_demo`` to print the figures.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np

from walking_mpc.exceptions import StateError
from walking_mpc.footsteps import straight_plan
from walking_mpc.geometry import mean_angle, signed_distance, yaw_of
from walking_mpc.lipm import build_preview, integrate
from walking_mpc.params import LipmParams, WalkingConfig
from walking_mpc.ik.model import load_robot
from walking_mpc.ik.solver import IkParams, WholeBodyIk
from walking_mpc.ik.swing import SoleScheduler, StepTarget, xyzyaw_to_pose
from walking_mpc.ik.zmp import compare_zmp, lipm_zmp, multibody_zmp, support_polygon


@dataclass
class WalkLog:
    """Everything logged at the control rate during :func:`run_walk`."""

    dt: float
    com_height: float = LipmParams().com_height   # [m] c_z of the CoM plan
    gravity: float = LipmParams().gravity         # [m/s^2] g of the CoM plan
    t: list = field(default_factory=list)
    q: list = field(default_factory=list)
    com_target: list = field(default_factory=list)
    com_acc: list = field(default_factory=list)
    contacts: list = field(default_factory=list)     # [(side, pose)] per sample
    results: list = field(default_factory=list)
    sole_targets: list = field(default_factory=list)   # (left, right) SE3
    replans: int = 0
    push_index: int = -1       # sample of the push (velocity impulse), -1 without
    push_samples: list = field(default_factory=list)   # samples with a push force acting
    mpc_fallbacks: int = 0
    fallen: bool = False        # the MPC took the robot as fallen (or the state ran away)
    fall_time: float | None = None   # [s] when
    fall_reason: str = ''


def zmp_reference(steps, times: np.ndarray, t_samples: np.ndarray, ds: float) -> np.ndarray:
    """
    Piecewise ZMP reference (K, 2) at ``t_samples`` for steps with touch-down ``times``.

    Before step 1 lands and in each double support the reference moves linearly from the
    previous support to the new one; after the last step it is the midpoint of the last two.
    """
    pos = np.array([[s.x, s.y] for s in steps])
    out = np.empty((len(t_samples), 2))
    mid_end = 0.5 * (pos[-1] + pos[-2])
    for k, t in enumerate(t_samples):
        i = int(np.searchsorted(times, t, side='right')) - 1
        if i < 1:
            out[k] = 0.5 * (pos[0] + pos[1])
            continue
        prev = 0.5 * (pos[0] + pos[1]) if i == 1 else pos[i - 1]
        target = pos[i] if i < len(pos) - 1 else mid_end
        d = ds if i > 1 else steps[1].ds_duration
        s = min(max((t - times[i]) / d, 0.0), 1.0) if d > 0 else 1.0
        out[k] = (1 - s) * prev + s * target
    return out


def plan_com(x0: np.ndarray, zref: np.ndarray, T: float, com_height: float,
             gravity: float, regularization: float = 1e-8) -> np.ndarray:
    """
    Least-squares jerks (N, 2) that track ``zref`` (N, 2) from the state ``x0`` (3, 2).

    :return: Jerk of each sample of period ``T``.
    """
    N = len(zref)
    pv = build_preview(T, N, com_height, gravity)
    A = pv.P_zu.T @ pv.P_zu + regularization * np.eye(N)
    rhs = pv.P_zu.T @ (zref - pv.P_zs @ x0)
    return np.linalg.solve(A, rhs)


class _PlannedCom:
    """
    CoM source of :func:`run_walk`: the least-squares plan, re-solved after the push.

    The push is an impulse on the CoM velocity at ``push_time``; the landing of the swinging
    foot then moves by ``landing_shift`` and the CoM plan is solved again from that state.
    """

    def __init__(self, config: WalkingConfig, n_steps: int, step_length: float,
                 push_time: float | None, push_velocity, landing_shift, settle: float,
                 plan_period: float, sched: SoleScheduler):
        gait, lp = config.gait, config.lipm
        self.com_height, self.gravity, self.T = lp.com_height, lp.gravity, plan_period
        plan = straight_plan(n_steps, step_length, gait)
        self.steps = list(plan.steps)
        self.times = plan.touchdown_times()
        self.ds = gait.double_support_duration
        self.t_end = self.times[-1] + self.ds + settle
        self.sched = sched
        steps = self.steps
        self.poses = [xyzyaw_to_pose(np.array([s.x, s.y, 0.0, s.yaw])) for s in steps]
        self.td = self.times.copy()
        self.td[0] = self.times[1] - 1.0        # step 0 is down before the start
        self._schedule()
        self.state = np.zeros((3, 2))
        self.state[0] = 0.5 * (np.array([steps[0].x, steps[0].y])
                               + np.array([steps[1].x, steps[1].y]))
        self.jerks = self._replan(0.0)
        self.plan_t0 = 0.0
        self.initial = {'left': self.poses[0] if steps[0].side == 'left' else self.poses[1],
                        'right': self.poses[1] if steps[0].side == 'left' else self.poses[0]}
        self.push_time, self.push_velocity = push_time, push_velocity
        self.landing_shift = landing_shift
        self.pushed = push_time is None

    def _schedule(self) -> None:
        self.sched.set_steps([StepTarget(st.side, self.poses[i], self.td[i], st.ds_duration)
                              for i, st in enumerate(self.steps)])

    def _replan(self, t0: float) -> np.ndarray:
        ts = t0 + self.T * np.arange(1, int(round((self.t_end - t0) / self.T)) + 1)
        return plan_com(self.state, zmp_reference(self.steps, self.times, ts, self.ds), self.T,
                        self.com_height, self.gravity)

    def begin(self, k: int, t: float, log: WalkLog) -> bool:
        """Apply the push when its time comes (shift the landing, re-plan); always go on."""
        if not self.pushed and t >= self.push_time - 1e-9:
            self.pushed = True
            self.state[1] += np.asarray(self.push_velocity, dtype=float)
            i_swing = int(np.searchsorted(self.times, t, side='right'))
            if i_swing < len(self.steps) - 1:
                s = self.steps[i_swing]
                dx, dy = self.landing_shift
                self.steps[i_swing] = type(s)(s.side, s.x + dx, s.y + dy, s.yaw, s.ds_duration,
                                              s.ss_duration)
                self.poses[i_swing] = xyzyaw_to_pose(np.array([s.x + dx, s.y + dy, 0.0,
                                                               s.yaw]))
                self._schedule()
            self.jerks = self._replan(t)
            self.plan_t0 = t
            log.push_index = k
        return True

    def end(self, k: int, t: float, dt: float, log: WalkLog) -> None:
        """Integrate the planned jerk over the control period."""
        j = int((t - self.plan_t0 + 1e-9) // self.T)
        self.state = integrate(self.state, self.jerks[min(j, len(self.jerks) - 1)], dt)


class _MpcCom:
    """
    CoM source of :func:`run_mpc_walk`: the MPC every T on a LIPM plant, pushed by F / m.

    Its first jerk drives the plant (integrated exactly at the control period), its adapted
    footsteps feed the sole scheduler.
    """

    def __init__(self, config: WalkingConfig, n_steps: int, step_length: float,
                 push_time: float | None, push_acceleration, push_duration: float,
                 settle: float, dt: float, sched: SoleScheduler):
        from walking_mpc.mpc import WalkingMpc
        plan = straight_plan(n_steps, step_length, config.gait)
        self.mpc = WalkingMpc(config, plan)
        self.ratio = int(round(config.mpc.sampling_period / dt))
        self.t_end = plan.touchdown_times()[-1] + config.gait.double_support_duration + settle
        self.sched = sched
        self.state, self.initial, self.jerk = None, None, np.zeros(2)
        self.push_time, self.push_duration = push_time, push_duration
        self.push = np.asarray(push_acceleration, dtype=float)

    def begin(self, k: int, t: float, log: WalkLog) -> bool:
        """Solve the MPC at its ticks; False when the robot fell (the walk ends)."""
        if k % self.ratio:
            return True
        try:
            res = self.mpc.step(self.state, tick=k // self.ratio)
        except StateError as exc:      # the plant left the plausible range: it fell
            log.fallen, log.fall_time, log.fall_reason = True, t, str(exc)
            return False
        if res.report.fallen:
            log.fallen, log.fall_time, log.fall_reason = True, t, res.report.message
            return False
        if self.state is None:
            self.state = res.plan.com[0].copy()
        self.jerk = res.plan.jerk[0]
        steps = [StepTarget(f.side, xyzyaw_to_pose(np.array([f.actual[0], f.actual[1], 0.0,
                                                             f.actual[2]])),
                            f.touchdown_time, f.ds_duration) for f in res.plan.footsteps]
        self.sched.set_steps(steps)
        if self.initial is None:
            self.initial = {st.side: st.pose for st in steps[1::-1]}
        return True

    def end(self, k: int, t: float, dt: float, log: WalkLog) -> None:
        """Integrate the MPC's jerk, with the push acceleration while it acts."""
        pushing = self.push_time is not None and \
            self.push_time <= t + 1e-9 < self.push_time + self.push_duration
        if pushing:
            log.push_samples.append(k)
        self.state = integrate(self.state, self.jerk, dt, self.push if pushing else None)


def _walk(source, ik: WholeBodyIk, dt: float, log: WalkLog) -> WalkLog:
    """
    Track the CoM of ``source`` and its sole schedule through the IK at the control period.

    Each sample: ``source.begin`` (False ends the walk), the sole targets, the IK with the
    mean sole yaw as the torso yaw, the log, then ``source.end`` advances the CoM state.
    """
    for k in range(int(round(source.t_end / dt)) + 1):
        t = k * dt
        if not source.begin(k, t, log):
            break
        targets = source.sched.sample(t, source.initial)
        state = source.state
        com = np.array([state[0, 0], state[0, 1], log.com_height])
        left, right = targets['left'][0], targets['right'][0]
        res = ik.solve(com, left, right, _mean_yaw(left, right), dt)
        log.t.append(t)
        log.q.append(res.q)
        log.com_target.append(com)
        log.com_acc.append(np.array([state[2, 0], state[2, 1], 0.0]))
        log.contacts.append([(side, pose) for side, (pose, c) in targets.items() if c])
        log.results.append(res)
        log.sole_targets.append((left, right))
        source.end(k, t, dt, log)
    log.replans = source.sched.replans
    return log


def run_walk(n_steps: int = 10, step_length: float = 0.04, dt: float = 0.01,
             push_time: float | None = 3.55, push_velocity=(0.0, 0.08),
             landing_shift=(0.01, 0.015), robot_name: str = 'nao',
             ik_params: IkParams | None = None, settle: float = 1.0,
             config: WalkingConfig | None = None,
             plan_period: float | None = None) -> WalkLog:
    """
    Walk ``n_steps`` steps through the IK at the control period ``dt``.

    :param config: Gait, LIPM (c_z, g) and T of the walk (default: the defaults).
    :param plan_period: Sampling period of the least-squares CoM plan [s] (default: T).
    :return: The log (configurations, targets, contacts, IK results).
    """
    cfg = config or WalkingConfig()
    sched = SoleScheduler(cfg.gait.double_support_duration, cfg.gait.step_height)
    source = _PlannedCom(cfg, n_steps, step_length, push_time, push_velocity, landing_shift,
                         settle, plan_period or cfg.mpc.sampling_period, sched)
    ik = WholeBodyIk(load_robot(robot_name), ik_params)
    return _walk(source, ik, dt, WalkLog(dt, cfg.lipm.com_height, cfg.lipm.gravity))


def run_mpc_walk(n_steps: int = 10, step_length: float = 0.04, dt: float = 0.01,
                 formulation: str = 'l1', push_time: float | None = 3.5,
                 push_acceleration=(0.0, 1.0), push_duration: float = 0.1,
                 settle: float = 1.0, config: WalkingConfig | None = None) -> WalkLog:
    """
    Walk with :class:`walking_mpc.mpc.WalkingMpc` in the loop on a LIPM plant, through the IK.

    Every MPC period T the MPC solves from the plant state; its first jerk drives the plant
    (integrated exactly at the control period ``dt``), its adapted footsteps feed the sole
    scheduler. The push is an external acceleration F / m on the plant for ``push_duration``
    (not a ground force: those samples are left out of the multibody ZMP comparison).

    :param config: Configuration (default: the defaults), with ``formulation`` set.
    :return: The log.
    """
    cfg = (config or WalkingConfig()).replace(mpc={'formulation': formulation})
    sched = SoleScheduler(cfg.gait.double_support_duration, cfg.gait.step_height)
    source = _MpcCom(cfg, n_steps, step_length, push_time, push_acceleration, push_duration,
                     settle, dt, sched)
    log = _walk(source, WholeBodyIk(load_robot('nao')), dt,
                WalkLog(dt, cfg.lipm.com_height, cfg.lipm.gravity))
    log.mpc_fallbacks = source.mpc.fallbacks
    return log


def _mean_yaw(left, right) -> float:
    return mean_angle(yaw_of(left.rotation), yaw_of(right.rotation))


def walk_figures(log: WalkLog, robot_name: str = 'nao') -> dict:
    """
    Compute the figures of a walk: tracking errors, limits, timing, ZMP comparison and margins.

    :return: A dict of floats/ints (see the keys).
    """
    robot = load_robot(robot_name)
    res = log.results[1:]          # the first tick is the unbounded initialisation
    com_err = max(np.linalg.norm(r.com_error) for r in res)
    pos_err = max(r.sole_position_error for r in res)
    ori_err = max(r.sole_orientation_error for r in res)
    qs = np.array(log.q)
    model = robot.model
    lo = np.array(model.lowerPositionLimit)[7:]
    hi = np.array(model.upperPositionLimit)[7:]
    vmax = np.array(model.velocityLimit)[6:]
    pos_violation = float(max(np.max(lo - qs[:, 7:]), np.max(qs[:, 7:] - hi)))
    steps = np.abs(np.diff(qs[:, 7:], axis=0))
    vel_ratio = float(np.max(steps / (vmax * log.dt)))
    zmp_mb, _, _ = multibody_zmp(robot, qs, log.dt, gravity=log.gravity)
    com = np.array(log.com_target)[1:-1]
    acc = np.array(log.com_acc)[1:-1]
    zmp_lp = lipm_zmp(com, acc, log.com_height, log.gravity)
    # zmp_mb[k] is sample k + 1; the impulse makes the finite-difference acceleration at the
    # push (and the sample before) a Dirac: those two samples are reported apart.
    keep = np.ones(len(zmp_mb), dtype=bool)
    if log.push_index >= 0:
        keep[max(log.push_index - 2, 0):log.push_index] = False
    for k in log.push_samples:          # a push force is not a ground reaction
        keep[max(k - 2, 0):min(k + 1, len(keep))] = False
    cmp_all = compare_zmp(zmp_mb[keep], zmp_lp[keep])
    margins = np.array([signed_distance(z, support_polygon(c))
                        for z, c in zip(zmp_mb, log.contacts[1:-1])])
    lipm_margins = np.array([signed_distance(z, support_polygon(c))
                             for z, c in zip(zmp_lp, log.contacts[1:-1])])
    times = np.array([r.solve_time for r in res])
    return {
        'ticks': len(res),
        'com_error_max': float(com_err),
        'sole_position_error_max': float(pos_err),
        'sole_orientation_error_max': float(ori_err),
        'joint_limit_violation_max': pos_violation,
        'velocity_limit_ratio_max': vel_ratio,
        'ik_tick_time_median': float(np.median(times)),
        'ik_tick_time_p95': float(np.percentile(times, 95)),
        'ik_iterations_median': float(np.median([r.iterations for r in res])),
        'statuses': sorted({r.status for r in res}),
        'zmp_multibody_vs_lipm_max': cmp_all['max'],
        'zmp_multibody_vs_lipm_rms': cmp_all['rms'],
        'zmp_support_margin_min': float(np.min(margins[keep])),
        'lipm_zmp_support_margin_min': float(np.min(lipm_margins)),
        'zmp_samples_excluded_at_push': int(np.sum(~keep)),
        'swing_replans': log.replans,
    }


def main(argv=None) -> int:
    """
    Run the walk and print its figures.

    ``--no-push`` walks without the push; ``--mpc`` drives the walk with the MPC (l1 foot
    adaptation) on a LIPM plant instead of the least-squares CoM plan.
    """
    argv = sys.argv[1:] if argv is None else argv
    if '--mpc' in argv:
        log = run_mpc_walk(push_time=None if '--no-push' in argv else 3.5)
        print(f'mpc_fallbacks: {log.mpc_fallbacks}')
    else:
        log = run_walk(push_time=None if '--no-push' in argv else 3.55)
    for key, value in walk_figures(log).items():
        print(f'{key}: {value}')
    return 0


if __name__ == '__main__':
    sys.exit(main())


__all__ = ['run_walk', 'run_mpc_walk', 'walk_figures', 'plan_com', 'zmp_reference', 'WalkLog']
