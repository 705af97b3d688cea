# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Plan follower below the MPC: DCM stabilizer + anchored stance feet + whole-body IK.

What :func:`walking_mpc.physics.walk.run_physics` does between the MPC's plan and the servos,
for a plan that arrives from outside (the ``walking_pattern_generator`` node, through
``mujoco_simulator`` with ``controller: true``). :class:`PlanFollower` works on a
:class:`~walking_mpc.physics.runner.PlantRunner` (its estimator and filter): each control
period, :meth:`PlanFollower.command` samples the CoM plan at t, adds the stabilizer's CoM offset
and the servo-sag estimate, holds the feet in contact at their measured (anchored) poses,
moves the swing foot with the :class:`~walking_mpc.ik.swing.SoleScheduler` and solves the IK;
:meth:`PlanFollower.after_step` updates the sag estimate once the plant has moved. The same
classes and the same rules as ``run_physics``; no ROS here.

A CoM plan older than ``plan_timeout``, or run out (its executed part, ``plan_horizon``, ends
first by default: 0.3 s), is stale (the generator died or stalled): it is replaced by the safe
stop of :func:`walking_mpc.ik.stale_plan.stop_following`, as in the IK node: the stopping plan from
the stale plan's state at that time, the swing in progress ends on its target, no new step,
the CoM comes to rest over the feet (``stopping`` says why, ``safe_stops`` counts); a fresh
plan ends it. Without it the CoM target would stay at the plan's last knot while the feet
went on stepping.
"""
from __future__ import annotations


import numpy as np

from ..exceptions import ConfigError
from ..geometry import mean_angle, yaw_of
from ..ik.com_plan import CubicComPlan
from ..ik.swing import SoleScheduler
from ..params import GaitParams
from ..ik.stale_plan import stop_following
from ..safe_stop import SafeStopParams
from .stabilizer import DcmStabilizer, StabilizerParams


def anchored_soles(targets: dict, estimate, anchor: dict) -> dict:
    """
    Sole targets with the feet in contact held where the estimator anchored them.

    :param targets: ``SoleScheduler.sample`` output, side -> (pose, in support).
    :param estimate: The last :class:`~walking_mpc.physics.estimator.KinematicEstimate`.
    :param anchor: ``KinematicEstimator.anchor`` (side -> measured sole pose).
    :return: side -> pin.SE3.
    """
    soles = {s: targets[s][0] for s in ('left', 'right')}
    for side in ('left', 'right'):
        if targets[side][1] and (estimate.contacts[side] or side == estimate.stance):
            soles[side] = anchor[side]
    return soles


def mean_yaw(soles: dict) -> float:
    """Mean yaw [rad] of the two sole poses (the torso yaw the IK is given)."""
    return mean_angle(yaw_of(soles['left'].rotation), yaw_of(soles['right'].rotation))


class PlanFollower:
    """
    Stabilizer, anchored feet and IK on a :class:`PlantRunner` (see the module docstring).

    :param runner: The plant with its estimator and filter (its ``ik`` and ``soles``).
    :param gait: Gait (double support and step height of the swing trajectories).
    :param dt: Control period [s].
    :param stabilizer_params: :class:`StabilizerParams` (default: those of ``run_physics``).
    :param stabilizer: DCM stabilizer and servo-sag compensation on.
    :param anchor_stance: Feet in contact held at their measured poses.
    :param plan_timeout: [s] a CoM plan older than this (from its first knot), or past its last
        knot, is replaced by the safe stop; 0 = never.
    """

    def __init__(self, runner, gait: GaitParams | None = None, dt: float = 0.01,
                 stabilizer_params: StabilizerParams | None = None, stabilizer: bool = True,
                 anchor_stance: bool = True, plan_timeout: float = 0.0):
        gait = gait or GaitParams()
        if stabilizer_params is not None and stabilizer_params.cop_gain > 0.0:
            raise ConfigError('stabilizer.cop_gain', stabilizer_params.cop_gain,
                              'the foot damping runs in run_physics only (the plan follower '
                              'has no per-foot CoP); must be 0 here')
        self.plan_timeout = float(plan_timeout)
        self.double_support = gait.double_support_duration
        self.stopping = ''          # why the safe stop runs ('' = following the plan)
        self.safe_stops = 0
        self._plan_stamp: float | None = None
        self.runner = runner
        self.dt = dt
        self.ik = runner.ik
        self.scheduler = SoleScheduler(gait.double_support_duration, gait.step_height)
        self.stab = DcmStabilizer(stabilizer_params or StabilizerParams(),
                                  runner.lipm.com_height, runner.lipm.gravity)
        self.stabilizer = stabilizer
        self.anchor_stance = anchor_stance
        self.com_plan: CubicComPlan | None = None
        self._com_cmd = None
        self._com_error = None

    def set_plan(self, com_plan: CubicComPlan | None = None, steps: list | None = None) -> None:
        """Take a new CoM plan and/or footsteps (absolute times [s]); a plan ends a stop."""
        if com_plan is not None:
            self.com_plan = com_plan
            self._plan_stamp = float(com_plan.times[0])
            self.stopping = ''
        if steps is not None:
            self.scheduler.set_steps(steps)

    @property
    def ready(self) -> bool:
        """A CoM plan and footsteps have arrived."""
        return self.com_plan is not None and bool(self.scheduler.steps)

    def command(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """
        Joint targets (n,) [rad] for time t [s] and the plan's jerk (2,) over the period.

        :raises WalkingMpcError: If the IK refuses its input.
        """
        self._check_stale(t)
        plan, est, filt = self.com_plan, self.runner.last_estimate, self.runner.filter
        sample = plan.sample(t)
        j = int(np.clip(np.searchsorted(plan.times, t + 1e-9, side='right') - 1, 0,
                        max(len(plan.jerk) - 1, 0)))
        jerk = plan.jerk[j][:2] if len(plan.jerk) else np.zeros(2)
        targets = self.scheduler.sample(t, self.runner.soles)
        soles = anchored_soles(targets, est, self.runner.estimator.anchor) \
            if self.anchor_stance else {s: targets[s][0] for s in ('left', 'right')}
        com_cmd = sample.position.copy()
        if self.stabilizer:
            out = self.stab.update(self.dt, (sample.position, sample.velocity,
                                             sample.acceleration), filt.state,
                                   None if est.zmp is None else
                                   est.zmp - filt.force / filt.omega2, filt.force)
            com_cmd[:2] += out.offset + self.stab.sag
        res = self.ik.solve(com_cmd, soles['left'], soles['right'], mean_yaw(soles), self.dt)
        self._com_cmd, self._com_error = com_cmd, res.com_error
        return res.q[7:].copy(), np.asarray(jerk, dtype=float)

    def _check_stale(self, t: float) -> None:
        """Replace a plan older than ``plan_timeout`` by the safe stop (module docstring)."""
        if self.plan_timeout <= 0.0 or self.stopping or self._plan_stamp is None:
            return
        # stale at the timeout, or where the executed plan ends (its last knot's state)
        start = min(self._plan_stamp + self.plan_timeout, float(self.com_plan.times[-1]))
        if t <= start:
            return
        if t - start > self.dt:         # not called since: from now, not from the past
            start = t
        self.com_plan, keep = stop_following(self.com_plan, self.scheduler.steps, start,
                                             self.double_support, SafeStopParams.foot,
                                             self.runner.lipm.gravity)
        if keep is not None:        # no new step: the swing in progress ends on its target
            self.scheduler.set_steps(keep)
        self.safe_stops += 1
        self.stopping = (f'plan stale: {t - self._plan_stamp:.3f} s old (plan_timeout '
                         f'{self.plan_timeout} s, or its last knot passed): safe stop')

    def after_step(self) -> None:
        """Update the servo-sag estimate from the estimate after the plant step."""
        if self.stabilizer and self._com_cmd is not None:
            self.stab.update_sag(self.dt, self._com_cmd - self._com_error,
                                 self.runner.last_estimate.com)


__all__ = ['PlanFollower', 'anchored_soles', 'mean_yaw']
