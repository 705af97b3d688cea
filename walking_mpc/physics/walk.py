# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The whole stack in physics: MPC + whole-body IK + stabilizer + estimator + MuJoCo, closed loop.

Clocks: the MPC ticks every T (0.1 s, one ``WalkingMpc.step(state)`` per tick), the IK, the
stabilizer and the estimator every control period dt (0.01 s), MuJoCo every
``PlantParams.timestep`` (servo targets ramped linearly over dt). Each MPC tick:

1. the state c_k given to the MPC is, with ``feedback='estimate'``, its own prediction
   c_pred (the previous plan at t_k) corrected towards the filter's estimate c_est,

       c_k = c_pred + lambda (c_est - c_pred),   lambda = ``state_gain`` (default 0.3),

   a per-tick observer gain: a persistent deviation enters the plan with a time constant of
   about T / lambda (0.3 s), a transient one that the stiff servos undo by themselves is
   mostly ignored (lambda = 1: the estimate itself). ``'open_loop'`` gives the MPC its
   prediction, ``'raw'`` the kinematic CoM with c'' from the FSR ZMP, c'' = g / c_z (c - p),
   and c' by finite differences (the naive loop);
2. the MPC's CoM trajectory becomes a :class:`~walking_mpc.ik.com_plan.CubicComPlan`, its
   footsteps (adapted by l1/l-inf) feed the :class:`~walking_mpc.ik.swing.SoleScheduler`.

Each control period: the plan sample and the estimate give the stabilizer's CoM offset; the
IK gets the CoM target c_p + dc + b_hat at c_z, the swing foot from the scheduler and the
stance foot at the estimator's anchor (the measured stance foot; with ``cop_gain`` > 0 the
single-support foot's target rolled and pitched by the stabilizer's foot damping,
:class:`~walking_mpc.physics.stabilizer.FootDamping`), and its joint angles become the servo
targets; after the plant step the sensors update the estimator and the filter
(predicted with the plan's jerk). Nothing of the controller reads MuJoCo's ground truth; the
log keeps the ground truth for the evaluation (:mod:`walking_mpc.physics.report`).
"""
from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..exceptions import StateError
from ..footsteps import FootstepPlan
from ..ik.com_plan import ComSample, CubicComPlan
from ..ik.model import load_robot
from ..ik.solver import WholeBodyIk
from ..ik.swing import SoleScheduler, StepTarget, xyzyaw_to_pose
from ..mpc import WalkingMpc
from ..params import ParamGroup, param, WalkingConfig
from ..simulation import Push
from .controller import anchored_soles, mean_yaw
from .estimator import AttitudeFilter, EstimatorParams, in_air, KinematicEstimator, \
    LipmFilter
from .model import PlantParams
from .model_error import ModelError
from .plant import MujocoPlant
from .sensors import DelayLine, SensorModel, SensorParams
from .stabilizer import DcmStabilizer, FootDamping, rotate_sole, StabilizerParams

FEEDBACKS = ('estimate', 'open_loop', 'raw')
OUTCOMES = ('walked', 'fell', 'controller_loss')


@dataclass(frozen=True)
class PhysicsParams(ParamGroup):
    """Closed-loop settings of :func:`run_physics`."""

    control_period: float = param(0.01, 'Period of the IK, stabilizer and estimator', 's',
                                  0.001, 0.1, positive=True)
    settle_duration: float = param(0.3, 'Standing time in physics before the MPC starts', 's',
                                   0.0, 10.0)
    calibration_duration: float = param(0.5, 'With an attitude filter: standing time after '
                                        'the settling over which the gyro bias and the '
                                        'initial tilt are averaged', 's', 0.01, 10.0)
    feedback: str = param('estimate', 'State given to the MPC each tick', '',
                          choices=FEEDBACKS)
    stabilizer: bool = param(True, 'DCM stabilizer and servo-sag compensation on', '')
    anchor_stance: bool = param(True, 'Feet in contact held at their measured (anchored) '
                                'poses', '')
    settle_after: float = param(1.0, 'Simulated time after the last touch-down', 's',
                                0.0, 10.0)
    state_gain: float = param(0.3, 'feedback = estimate: the MPC starts from c_pred + '
                              'lambda (c_est - c_pred), c_pred its own prediction (1: the '
                              'estimate itself)', '', 0.0, 1.0)
    state_gain_delay: float = param(0.02, 'Loop delay (sensing + actuation) up to which '
                                    'state_gain holds; under a longer delay D the gain is '
                                    'state_gain * this / D (0: never scaled)', 's', 0.0, 1.0)
    force_to_mpc: bool = param(False, 'Give the MPC c\'\' + d, the acceleration a LIPM would '
                               'have under the estimated external force d', '')
    plan_horizon: float = param(0.3, 'CoM plan kept, checked and executed up to this time '
                                'after each MPC tick (the preview\'s tail may diverge in walks '
                                'that recover)', 's', 0.1, 10.0, positive=True)
    floor_from_stance: bool = param(True, 'Swings lift off from their anchored pose and land '
                                    'at the estimated floor height under the stance foot (its '
                                    'anchor\'s z), the CoM height target above the support\'s '
                                    'height (not z = 0)', '')
    support_height_time_constant: float = param(0.2, 'floor_from_stance: low-pass time '
                                                'constant of the support height the CoM '
                                                'height target follows', 's', 0.0, 10.0)
    early_contact_hold: bool = param(True, 'A swing foot that touches the floor in the '
                                     'second half of its swing stops where it touched (held '
                                     'at its anchor)', '')
    late_contact_speed: float = param(0.1, 'A foot that the plan has landed but that has no '
                                      'contact yet keeps descending at this speed (0: stays at '
                                      'its target); once it has touched it is held at its '
                                      'anchor until it swings again', 'm/s', 0.0, 1.0)
    late_contact_depth: float = param(0.015, 'Largest descent below the landing target of a '
                                      'late foot', 'm', 0.0, 0.1)
    fsr_tare_time_constant: float = param(0.0, 'FSR tare (KinematicEstimator.tare) in the '
                                          'second quarter of each swing, time constant (0: '
                                          'off; on, it lost walks in the campaign)', 's', 0.0,
                                          10.0)
    blend_duration: float = param(0.0, 'The CoM target moves from the previous plan to the '
                                  'new one over this time after each MPC tick (smoothstep); '
                                  '0 switches at once', 's', 0.0, 1.0)


@dataclass
class PhysicsLog:
    """Per control period: time, ground truth and controller signals (lists of arrays)."""

    config: WalkingConfig
    params: PhysicsParams
    plant_params: PlantParams
    push: Push | None = None
    t: list = field(default_factory=list)
    com_true: list = field(default_factory=list)
    com_est: list = field(default_factory=list)
    com_plan: list = field(default_factory=list)
    zmp_plan: list = field(default_factory=list)
    cop_true: list = field(default_factory=list)       # (2,) or None
    zmp_est: list = field(default_factory=list)
    tilt: list = field(default_factory=list)
    torque_ratio: list = field(default_factory=list)
    soles_true: list = field(default_factory=list)     # {side: (pos (3,), in contact)}
    offset: list = field(default_factory=list)
    support_height: list = field(default_factory=list)  # [m] the CoM height target's base
    frames: list = field(default_factory=list)          # qpos snapshots for the GIF
    results: list = field(default_factory=list)         # MpcResult per tick
    footsteps: list = field(default_factory=list)       # StepReport of every step, at the end
    plant: MujocoPlant | None = None                    # the plant at the end (rendering)
    sensors: SensorParams | None = None
    model_error: ModelError | None = None
    seed: int = 0
    fallen: bool = False                # the plant fell or the controller lost the walk
    fall_time: float | None = None      # [s] of the first of the two
    outcome: str = 'walked'             # one of OUTCOMES (the first failure decides)
    plant_fall_time: float | None = None   # [s] the plant fell (tilt / height), or None
    loss_time: float | None = None      # [s] the MPC refused its state (StateError), or None
    loss_reason: str = ''               # the StateError's message
    wall_time: float = 0.0
    sim_time: float = 0.0


def _steps_of(res) -> list:
    """Return the MPC's footsteps as sole-scheduler steps (built afresh each tick: 6 us each)."""
    return [StepTarget(f.side, xyzyaw_to_pose(np.array([f.actual[0], f.actual[1], 0.0,
                                                        f.actual[2]])),
                       f.touchdown_time, f.ds_duration)
            for f in res.plan.footsteps]


def _com_plan(res, t0: float, T: float, c_z: float, horizon: float) -> CubicComPlan:
    com = res.plan.com
    n = com.shape[0]
    times = t0 + T * np.arange(n)
    knots = np.zeros((3, n, 3))         # position (z = c_z), velocity, acceleration
    knots[:, :, :2] = com.transpose(1, 0, 2)
    knots[0, :, 2] = c_z
    return CubicComPlan(times, knots[0], knots[1], knots[2], horizon)


def _blend(old: CubicComPlan | None, new: CubicComPlan, t: float, t_tick: float,
           duration: float) -> ComSample:
    """
    Blend the CoM targets: c = (1 - s) c_old + s c_new, s = 3 u^2 - 2 u^3, u = (t - t0) / d.

    Derivatives include s' and s'' (the blend is C1 in position at both ends).
    """
    b = new.sample(t)
    if old is None or duration <= 0.0 or t - t_tick >= duration:
        return b
    a = old.sample(t)
    u = (t - t_tick) / duration
    s, ds, dds = 3 * u ** 2 - 2 * u ** 3, (6 * u - 6 * u ** 2) / duration, \
        (6 - 12 * u) / duration ** 2
    d = b.position - a.position
    dv = b.velocity - a.velocity
    return ComSample(a.position + s * d, a.velocity + s * dv + ds * d,
                     a.acceleration + s * (b.acceleration - a.acceleration) + 2 * ds * dv
                     + dds * d, False)


def run_physics(config: WalkingConfig, plan: FootstepPlan | None = None,
                velocity_goal: tuple | None = None, duration: float | None = None,
                push: Push | None = None, params: PhysicsParams | None = None,
                plant_params: PlantParams | None = None,
                estimator_params: EstimatorParams | None = None,
                stabilizer_params: StabilizerParams | None = None,
                record_frames: int = 0, sensors: SensorParams | None = None, seed: int = 0,
                model_error: ModelError | None = None) -> PhysicsLog:
    """
    Walk in MuJoCo, closed loop (see the module docstring).

    :param config: Walking configuration (formulation, gains, gait).
    :param plan: Footstep plan (footstep mode); or ``velocity_goal`` (vx, vy, wz).
    :param duration: Simulated time after the settling [s]; default: until ``settle_after``
        past the last touch-down of the plan (velocity mode: 10 s).
    :param push: Force on the torso (the MPC is not told).
    :param record_frames: Keep a qpos snapshot every this many control periods (0: none).
    :param sensors: :class:`SensorParams` (noise, delays); default NAO's (``SensorParams()``);
        ``SensorParams.ideal()`` gives exact sensors without delay.
    :param seed: Seed of every random draw of the episode (``np.random.default_rng(seed)``);
        the same seed gives the same walk.
    :param model_error: Model error of the MuJoCo model (the controller keeps the nominal
        one); default none.
    :return: :class:`PhysicsLog`.
    """
    wall0 = time.perf_counter()
    params = params or PhysicsParams()
    plant_params = plant_params or PlantParams()
    sensor_params = SensorParams() if sensors is None else sensors
    est_params = estimator_params or EstimatorParams.from_sensors(
        sensor_params, contact_force=plant_params.contact_force)
    stab_params = stabilizer_params or StabilizerParams.from_sensors(sensor_params)
    for p in (params, plant_params, est_params, stab_params):
        p.validate()
    c_z, g = config.lipm.com_height, config.lipm.gravity
    T, dt = config.mpc.sampling_period, params.control_period
    ratio = int(round(T / dt))
    robot = load_robot('nao')
    ik = WholeBodyIk(robot)
    mpc = WalkingMpc(config, plan)
    if velocity_goal is not None:
        mpc.set_velocity_goal(*velocity_goal)
    if duration is None:
        duration = 10.0 if plan is None else \
            plan.touchdown_times()[-1] + config.gait.double_support_duration + \
            params.settle_after
    sched = SoleScheduler(config.gait.double_support_duration, config.gait.step_height)
    st = mpc.timeline.steps
    initial = {s.side: xyzyaw_to_pose(np.array([s.actual[0], s.actual[1], 0.0, s.yaw]))
               for s in st[:2]}
    com0 = np.array([*(0.5 * (st[0].actual + st[1].actual)), c_z])
    yaw0 = 0.5 * (st[0].yaw + st[1].yaw)
    q0 = ik.initialize(com0, initial['left'], initial['right'], yaw0).q
    sensor_params.validate()
    sensor_model = SensorModel(sensor_params, np.random.default_rng(seed),
                               len(robot.joint_names))
    plant = MujocoPlant(robot.joint_names, plant_params, model_error)
    plant.reset(q0)
    attitude = None if est_params.attitude == 'board' else AttitudeFilter(est_params, g)
    if params.settle_duration > 0.0:            # stand still, servos holding q0
        plant.step(params.settle_duration)
    if attitude is not None:                    # ... and then calibrate the gyro, at rest
        calm = []
        for _ in range(max(1, int(round(params.calibration_duration / dt)))):
            plant.step(dt)
            calm.append(sensor_model.measure(plant.sensors()))
        attitude.calibrate(np.array([m.gyro for m in calm]),
                           np.array([m.accelerometer for m in calm]), calm[-1].imu_quat)
    t_offset = plant.time
    estimator = KinematicEstimator(robot, est_params, initial, st[1].side)
    filt = LipmFilter(dt, c_z, g, est_params)
    sample = sensor_model.measure(plant.sensors())
    delays = DelayLine(sensor_params, dt, plant_params.timestep, q0[7:], sample)
    first = estimator.update(sample, None if attitude is None else attitude.quaternion)
    state = np.zeros((3, 2))
    state[0] = first.com[:2]
    filt.reset(state)
    log = PhysicsLog(config, params, plant_params, push, sensors=sensor_params,
                     model_error=model_error or ModelError.none(), seed=seed)
    com_plan, prev_plan, t_tick, jerk = None, None, 0.0, np.zeros(2)
    raw_prev = first.com[:2].copy()
    estimate = first
    n = int(round(duration / dt))
    runaway_at = None           # the plan left the plausible range: the robot is down
    # delay compensation: the estimate describes the robot `lag` periods after the plan
    # samples it executes (sensing + actuation delay): compare it with those
    lag = int(round((sensor_params.sensing_delay + sensor_params.actuation_delay) / dt)) \
        if est_params.delay_compensation else 0
    executed = deque(maxlen=lag + 1)        # (plan sample, jerk, IK CoM) per period
    state_gain = scheduled_state_gain(params, sensor_params)
    stab = DcmStabilizer(stab_params, c_z, g)
    damping = FootDamping(stab_params) if stab_params.cop_gain > 0.0 else None
    tilts = None
    terrain = TerrainAdapter(params)
    for k in range(n):
        t = k * dt
        if k % ratio == 0:
            try:
                if params.feedback == 'estimate':
                    state = filt.state
                    if params.force_to_mpc:
                        state[2] += filt.force
                    pred = mpc.predicted_state()
                    if pred is not None and state_gain < 1.0:
                        ref = pred
                        if lag and len(executed) > 1:   # the plan as executed now
                            old = executed[-lag] if len(executed) >= lag else executed[0]
                            ref = np.array([old[0].position[:2], old[0].velocity[:2],
                                            old[0].acceleration[:2]])
                        state = pred + state_gain * (state - ref)
                    res = mpc.step(state)
                elif params.feedback == 'raw':
                    raw = np.zeros((3, 2))
                    raw[0] = estimate.com[:2]
                    raw[1] = (estimate.com[:2] - raw_prev) / dt
                    if estimate.zmp is not None:
                        raw[2] = g / c_z * (estimate.com[:2] - estimate.zmp)
                    res = mpc.step(raw if k > 0 else filt.state)
                else:
                    res = mpc.step(None if k > 0 else filt.state)
                log.results.append(res)
                prev_plan, com_plan = com_plan, _com_plan(res, t, T, c_z,
                                                          params.plan_horizon)
                t_tick = t
                sched.set_steps(_steps_of(res))
            except StateError as exc:   # the MPC or its CoM plan ran away: the robot is
                if runaway_at is None:      # going down; the physics goes on with the last plan
                    runaway_at = t
                    log.loss_reason = str(exc)
        sample = _blend(prev_plan, com_plan, t, t_tick, params.blend_duration)
        j = min(int((t - com_plan.times[0]) / T + 1e-9), len(com_plan.jerk) - 1)
        jerk = com_plan.jerk[j][:2]
        if params.floor_from_stance:
            sched.floor_height = float(estimator.anchor[estimate.stance].translation[2])
            sched.start = estimator.anchor
        targets = sched.sample(t, initial)
        soles = anchored_soles(targets, estimate, estimator.anchor) if params.anchor_stance \
            else {s: targets[s][0] for s in ('left', 'right')}
        if params.anchor_stance:
            terrain.adapt(t, dt, soles, targets, sched, estimate, estimator.anchor)
        com_cmd = sample.position.copy()
        if params.floor_from_stance:
            com_cmd[2] += terrain.support_height(dt, estimate, estimator.anchor)
        log.support_height.append(terrain.height or 0.0)
        executed.append([sample, jerk, None])
        ref = executed[0][0]                    # the plan the estimate is to be compared with
        out = None
        if params.stabilizer:
            out = stab.update(dt, (ref.position, ref.velocity, ref.acceleration),
                              filt.state, None if estimate.zmp is None else
                              estimate.zmp - filt.force / filt.omega2, filt.force)
            com_cmd[:2] += out.offset + stab.sag
        if damping is not None and tilts is not None:
            for side in ('left', 'right'):
                if targets[side][1] and estimate.loaded[side]:
                    soles[side] = rotate_sole(soles[side], *tilts[side])
        ik_res = ik.solve(com_cmd, soles['left'], soles['right'], mean_yaw(soles), dt)
        executed[-1][2] = com_cmd - ik_res.com_error
        force = np.zeros(3)
        if push is not None and push.start <= t + 1e-9 < push.start + push.duration:
            force[:2] = (push.fx, push.fy)
        plant.set_push(force)
        measured = delays.advance(plant, ik_res.q[7:], sensor_model.measure)
        raw_prev = estimate.com[:2].copy()
        for side in ('left', 'right') if params.fsr_tare_time_constant > 0.0 else ():
            if measured.cells is not None and in_air(sched.swings.get(side), t, targets[side]):
                estimator.tare(dt, side, measured.cells[side], params.fsr_tare_time_constant)
        estimate = estimator.update(measured, _attitude_of(
            attitude, dt, measured, executed[0][0].acceleration[:2]))
        filt.predict(executed[0][1])
        filt.correct(estimate.com, estimate.zmp)
        if damping is not None:
            tilts = damping.update(dt, None if out is None else out.zmp_desired,
                                   estimate.soles, {s: estimate.feet[s].cop for s in
                                                    ('left', 'right')}, estimate.loaded)
        if params.stabilizer:
            stab.update_sag(dt, executed[0][2], estimate.com)
        _log(log, plant, t + dt, filt.x, com_plan.sample(t + dt), c_z, g, out)
        if record_frames and k % record_frames == 0:
            log.frames.append(plant.data.qpos.copy())
        if plant.fallen:
            break
    log.footsteps = mpc.report_steps()
    log.fallen = plant.fallen or runaway_at is not None
    log.fall_time = runaway_at if plant.fall_time is None else plant.fall_time - t_offset
    log.plant_fall_time = None if plant.fall_time is None else plant.fall_time - t_offset
    log.loss_time = runaway_at
    log.outcome = outcome_of(log.plant_fall_time, runaway_at)
    log.sim_time = plant.time - t_offset
    log.wall_time = time.perf_counter() - wall0
    log.plant = plant
    return log


class TerrainAdapter:
    """
    Feet and CoM height on an uneven floor (``PhysicsParams.early_contact_hold``, ...).

    Per foot: ``touched`` (the foot has been in contact since its last swing started) and
    ``depth``, how far a late foot has descended below its landing target. Each period,
    :meth:`adapt` edits the sole targets of :func:`anchored_soles`:

    - a swinging foot in contact in the second half of its swing is held at its anchor (the
      estimator anchored it when the contact rose): it stops where it touched;
    - a foot the plan has landed (in support) that has touched is held at its anchor, with
      or without contact; one that has not touched yet descends at ``late_contact_speed``, at
      most ``late_contact_depth`` below its target.

    :meth:`support_height` is the height of the support the CoM height target rides on: the
    mean anchor z of the feet in contact (the stance foot's without contact), low-passed.
    """

    def __init__(self, params: PhysicsParams):
        self.params = params
        self.touched = {'left': True, 'right': True}
        self.depth = {'left': 0.0, 'right': 0.0}
        self.height = None

    def adapt(self, t: float, dt: float, soles: dict, targets: dict, sched: SoleScheduler,
              estimate, anchor: dict) -> None:
        """Edit ``soles`` (side -> pin.SE3) in place (see the class docstring)."""
        p = self.params
        for side in ('left', 'right'):
            contact = estimate.loaded[side]
            if not targets[side][1]:                    # swinging
                swing = sched.swings.get(side)
                self.depth[side] = 0.0
                late = swing is not None and t > 0.5 * (swing.t0 + swing.t1)
                self.touched[side] = bool(p.early_contact_hold and late and
                                          (contact or self.touched[side]))
                if self.touched[side]:
                    soles[side] = anchor[side]
                continue
            if contact or side == estimate.stance:
                self.touched[side] = True
            if self.touched[side]:
                soles[side] = anchor[side]
            elif p.late_contact_speed > 0.0:
                self.depth[side] = min(self.depth[side] + p.late_contact_speed * dt,
                                       p.late_contact_depth)
                pose = pin.SE3(soles[side])
                pose.translation[2] -= self.depth[side]
                soles[side] = pose

    def support_height(self, dt: float, estimate, anchor: dict) -> float:
        """Return the low-passed support height [m] (see the class docstring)."""
        feet = [s for s in ('left', 'right') if estimate.contacts[s]] or [estimate.stance]
        heights = [float(anchor[s].translation[2]) for s in feet]
        z = sum(heights) / len(heights)     # np.mean of one or two: the same sum and division
        tau = self.params.support_height_time_constant
        if self.height is None or tau <= 0.0:
            self.height = z
        else:
            self.height += min(dt / tau, 1.0) * (z - self.height)
        return self.height


def scheduled_state_gain(params: PhysicsParams, sensors: SensorParams) -> float:
    """
    Return the MPC's state gain lambda under the loop delay D = sensing + actuation delay.

    lambda = ``state_gain`` while D <= ``state_gain_delay``, ``state_gain`` *
    ``state_gain_delay`` / D beyond (``state_gain_delay`` 0: never scaled). The correction
    at each tick is built from an estimate D old; with lambda = 0.3 the 20 + 20 ms campaign
    lost 39 of 40 walks, with 0.2 15 and with 0.1 17 (docs/physics.md, "Delay").
    """
    delay, d0 = sensors.sensing_delay + sensors.actuation_delay, params.state_gain_delay
    return params.state_gain * (d0 / delay if 0.0 < d0 < delay else 1.0)


def _attitude_of(attitude: AttitudeFilter | None, dt: float, measured, acceleration):
    """Return the estimator's attitude source: None (the board's), or R_kin -> the filter."""
    if attitude is None:
        return None
    return lambda R_kin: attitude.update(dt, measured.gyro, measured.accelerometer,
                                         acceleration, R_kin)


def outcome_of(plant_fall_time: float | None, loss_time: float | None) -> str:
    """
    Which of :data:`OUTCOMES`: the first failure decides.

    ``'fell'``: the plant fell (tilt or height) before the controller gave up or without it;
    ``'controller_loss'``: the MPC refused its state as implausible (``StateError``, a plan
    running away) first, whether the plant fell afterwards or not; ``'walked'``: neither.
    """
    if loss_time is not None and (plant_fall_time is None or loss_time <= plant_fall_time):
        return 'controller_loss'
    return 'walked' if plant_fall_time is None else 'fell'


def _log(log: PhysicsLog, plant: MujocoPlant, t: float, x: np.ndarray, sample, c_z: float,
         g: float, out) -> None:
    log.t.append(t)
    log.com_true.append(plant.com())
    log.com_est.append(x[0].copy())
    log.com_plan.append(sample.position[:2].copy())
    log.zmp_plan.append(sample.position[:2] - c_z / g * sample.acceleration[:2])
    log.cop_true.append(plant.cop())
    log.tilt.append(plant.tilt())
    log.torque_ratio.append(plant.torque_ratio())
    soles = {}
    for side in ('left', 'right'):
        _, f = plant.contact_points(side)
        soles[side] = (plant.sole_position(side),
                       bool(len(f)) and float(f[:, 2].sum()) > plant.params.contact_force)
    log.soles_true.append(soles)
    log.offset.append(np.zeros(2) if out is None else out.offset)


__all__ = ['PhysicsParams', 'PhysicsLog', 'run_physics', 'FEEDBACKS', 'OUTCOMES',
           'outcome_of', 'scheduled_state_gain', 'TerrainAdapter']
