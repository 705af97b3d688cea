"""
A 10-step walk with a lateral push through the whole-body IK, and its figures.

The CoM plan is an independent, simple source (not the MPC): a ZMP preview solved once by
least squares over the whole walk with the LIPM preview matrices of :mod:`walking_mpc.lipm`,

    min_U || P_zs x_0 + P_zu U - Z_ref ||^2 + r || U ||^2   (per axis),

with Z_ref the footstep centres in single support and a linear blend in double support. At
``push_time`` the CoM velocity jumps by ``push_velocity`` (an impulse), the landing of the
swinging foot moves by ``landing_shift`` (what the MPC's foot adaptation does online), and
the CoM plan is solved again from the pushed state. The swing re-plans mid-air.

The joint trajectory then gives the multibody ZMP (RNEA), compared with the LIPM ZMP of the CoM
plan and checked against the support polygon of the NAO foot rectangle.

Run ``python3 -m walking_mpc.ik.demo`` to print the figures.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np

from ..exceptions import StateError
from ..footsteps import straight_plan
from ..lipm import build_preview, integrate
from ..params import GaitParams
from .model import load_robot
from .solver import IkParams, WholeBodyIk
from .swing import SoleScheduler, StepTarget, xyzyaw_to_pose
from .zmp import (compare_zmp, lipm_zmp, multibody_zmp, NAO_FOOT_RECTANGLE, polygon_margin,
                  support_polygon)


@dataclass
class WalkLog:
    """Everything logged at the control rate during :func:`run_walk`."""

    dt: float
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


def run_walk(n_steps: int = 10, step_length: float = 0.04, dt: float = 0.01,
             push_time: float | None = 3.55, push_velocity=(0.0, 0.08),
             landing_shift=(0.01, 0.015), robot_name: str = 'nao',
             ik_params: IkParams | None = None, settle: float = 1.0) -> WalkLog:
    """
    Walk ``n_steps`` steps through the IK at the control period ``dt``.

    :return: The log (configurations, targets, contacts, IK results).
    """
    gait = GaitParams()
    com_height, gravity = 0.26, 9.81
    plan = straight_plan(n_steps, step_length, gait)
    steps = list(plan.steps)
    times = plan.touchdown_times()
    ds = gait.double_support_duration
    T = 0.02                                       # CoM plan sampling [s]
    t_end = times[-1] + ds + settle
    robot = load_robot(robot_name)
    ik = WholeBodyIk(robot, ik_params)
    sched = SoleScheduler(ds, gait.step_height)
    poses = [xyzyaw_to_pose(np.array([s.x, s.y, 0.0, s.yaw])) for s in steps]
    td = times.copy()
    td[0] = times[1] - 1.0        # step 0 is down before the start

    def schedule():
        sched.set_steps([StepTarget(st.side, poses[i], td[i], st.ds_duration)
                         for i, st in enumerate(steps)])

    schedule()

    state = np.zeros((3, 2))
    state[0] = 0.5 * (np.array([steps[0].x, steps[0].y]) + np.array([steps[1].x, steps[1].y]))

    def replan(t0, x0):
        ts = t0 + T * np.arange(1, int(round((t_end - t0) / T)) + 1)
        return plan_com(x0, zmp_reference(steps, times, ts, ds), T, com_height, gravity)

    jerks = replan(0.0, state)
    plan_t0 = 0.0
    log = WalkLog(dt)
    initial = {'left': poses[0] if steps[0].side == 'left' else poses[1],
               'right': poses[1] if steps[0].side == 'left' else poses[0]}
    pushed = push_time is None
    n = int(round(t_end / dt))
    for k in range(n + 1):
        t = k * dt
        if not pushed and t >= push_time - 1e-9:
            pushed = True
            state[1] += np.asarray(push_velocity, dtype=float)
            i_swing = int(np.searchsorted(times, t, side='right'))
            if i_swing < len(steps) - 1:
                s = steps[i_swing]
                steps[i_swing] = type(s)(s.side, s.x + landing_shift[0], s.y + landing_shift[1],
                                         s.yaw, s.ds_duration, s.ss_duration)
                poses[i_swing] = xyzyaw_to_pose(np.array([steps[i_swing].x, steps[i_swing].y,
                                                          0.0, s.yaw]))
                schedule()
            jerks = replan(t, state)
            plan_t0 = t
            log.push_index = k
        targets = sched.sample(t, initial)
        com = np.array([state[0, 0], state[0, 1], com_height])
        left, right = targets['left'][0], targets['right'][0]
        yaw = 0.5 * (np.arctan2(left.rotation[1, 0], left.rotation[0, 0])
                     + np.arctan2(right.rotation[1, 0], right.rotation[0, 0]))
        res = ik.solve(com, left, right, yaw, dt)
        log.t.append(t)
        log.q.append(res.q)
        log.com_target.append(com)
        log.com_acc.append(np.array([state[2, 0], state[2, 1], 0.0]))
        log.contacts.append([(side, pose) for side, (pose, c) in targets.items() if c])
        log.results.append(res)
        log.sole_targets.append((left, right))
        j = int((t - plan_t0 + 1e-9) // T)
        jerk = jerks[min(j, len(jerks) - 1)]
        state = integrate(state, jerk, dt)
    log.replans = sched.replans
    return log


def run_mpc_walk(n_steps: int = 10, step_length: float = 0.04, dt: float = 0.01,
                 formulation: str = 'l1', push_time: float | None = 3.5,
                 push_acceleration=(0.0, 1.0), push_duration: float = 0.1,
                 settle: float = 1.0) -> WalkLog:
    """
    Walk with :class:`walking_mpc.mpc.WalkingMpc` in the loop on a LIPM plant, through the IK.

    Every MPC period T the MPC solves from the plant state; its first jerk drives the plant
    (integrated exactly at the control period ``dt``), its adapted footsteps feed the sole
    scheduler. The push is an external acceleration F / m on the plant for ``push_duration``
    (not a ground force: those samples are left out of the multibody ZMP comparison).

    :return: The log.
    """
    from ..mpc import WalkingMpc
    from ..params import WalkingConfig

    cfg = WalkingConfig().replace(mpc={'formulation': formulation})
    plan = straight_plan(n_steps, step_length, cfg.gait)
    mpc = WalkingMpc(cfg, plan)
    T = cfg.mpc.sampling_period
    ratio = int(round(T / dt))
    com_height = cfg.lipm.com_height
    robot = load_robot('nao')
    ik = WholeBodyIk(robot)
    sched = SoleScheduler(cfg.gait.double_support_duration, cfg.gait.step_height)
    state = None
    jerk = np.zeros(2)
    log = WalkLog(dt)
    t_end = plan.touchdown_times()[-1] + cfg.gait.double_support_duration + settle
    push = np.asarray(push_acceleration, dtype=float)
    initial = None
    for k in range(int(round(t_end / dt)) + 1):
        t = k * dt
        if k % ratio == 0:
            try:
                res = mpc.step(state, tick=k // ratio)
            except StateError as exc:      # the plant left the plausible range: it fell
                log.fallen, log.fall_time, log.fall_reason = True, t, str(exc)
                break
            if res.fallen:
                log.fallen, log.fall_time, log.fall_reason = True, t, res.message
                break
            if state is None:
                state = res.com[0].copy()
            jerk = res.jerk[0]
            steps = [StepTarget(f.side, xyzyaw_to_pose(np.array([f.actual[0], f.actual[1],
                                                                 0.0, f.actual[2]])),
                                f.touchdown_time, f.ds_duration) for f in res.footsteps]
            sched.set_steps(steps)
            if initial is None:
                initial = {st.side: st.pose for st in steps[1::-1]}
        targets = sched.sample(t, initial)
        com = np.array([state[0, 0], state[0, 1], com_height])
        left, right = targets['left'][0], targets['right'][0]
        out = ik.solve(com, left, right, _mean_yaw(left, right), dt)
        pushing = push_time is not None and push_time <= t + 1e-9 < push_time + push_duration
        if pushing:
            log.push_samples.append(k)
        log.t.append(t)
        log.q.append(out.q)
        log.com_target.append(com)
        log.com_acc.append(np.array([state[2, 0], state[2, 1], 0.0]))
        log.contacts.append([(side, pose) for side, (pose, c) in targets.items() if c])
        log.results.append(out)
        log.sole_targets.append((left, right))
        state = integrate(state, jerk, dt, push if pushing else None)
    log.replans = sched.replans
    log.mpc_fallbacks = mpc.fallbacks
    return log


def _mean_yaw(left, right) -> float:
    a = np.arctan2(left.rotation[1, 0], left.rotation[0, 0])
    b = np.arctan2(right.rotation[1, 0], right.rotation[0, 0])
    return float(np.arctan2(np.sin(a) + np.sin(b), np.cos(a) + np.cos(b)))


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
    zmp_mb, _, _ = multibody_zmp(robot, qs, log.dt, gravity=9.81)
    com = np.array(log.com_target)[1:-1]
    acc = np.array(log.com_acc)[1:-1]
    zmp_lp = lipm_zmp(com, acc, 0.26, 9.81)
    # zmp_mb[k] is sample k + 1; the impulse makes the finite-difference acceleration at the
    # push (and the sample before) a Dirac: those two samples are reported apart.
    keep = np.ones(len(zmp_mb), dtype=bool)
    if log.push_index >= 0:
        keep[max(log.push_index - 2, 0):log.push_index] = False
    for k in log.push_samples:          # a push force is not a ground reaction
        keep[max(k - 2, 0):min(k + 1, len(keep))] = False
    cmp_all = compare_zmp(zmp_mb[keep], zmp_lp[keep])
    margins = np.array([polygon_margin(z, support_polygon(c, NAO_FOOT_RECTANGLE))
                        for z, c in zip(zmp_mb, log.contacts[1:-1])])
    lipm_margins = np.array([polygon_margin(z, support_polygon(c, NAO_FOOT_RECTANGLE))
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
