# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Whole-body inverse kinematics as a small box-constrained QP (Newton step, else ProxSuite).

Per control tick the configuration q (nq,) is refined by Gauss-Newton steps. One step solves,
in the reduced tangent space u (nr,) of :class:`~walking_mpc.ik.model.RobotModel` (v = S u,
so the coupled NAO hip yaw-pitch is one DoF):

    min_u  sum_k w_k || J_k S u - e_k ||^2 + w_p || u_j - (q_nom - q)_j ||^2 + lambda ||u||^2
    s.t.   lo <= u <= hi                                                             (box)

with the tasks k (errors e_k in the world frame, Jacobians LOCAL_WORLD_ALIGNED):

- CoM: e = c* - c(q), J = J_com (3 x nv);
- left and right sole: e = (p* - p, R log3(R^T R*)), J = J_frame (6 x nv);
- torso orientation: e = R log3(R^T R*), R* = Rz(torso_yaw), J = angular rows of J_frame;
- posture (joints only): the regularisation towards the nominal walking posture q_nom, with
  the weight w_p = ``posture_weight`` on every joint plus ``upper_body_posture_weight`` on the
  arms and the head (``RobotModel.upper_body_joints``): the upper-body posture task, which
  keeps them near the nominal posture instead of swinging them at their velocity limits to
  shift the CoM (their share of it is small).

So H = 2 (sum_k w_k S^T J_k^T J_k S + W_p + lambda I) and
g = -2 (sum_k w_k S^T J_k^T e_k + W_p (q_nom - q)), W_p diagonal (w_p on each joint
coordinate, 0 on the free flyer). The bounds keep q + u inside the joint position limits and
the whole tick's motion inside the velocity limits: for a joint with tick start q0,

    lo = max(q_min - q, q0 - v_max dt - q),  hi = min(q_max - q, q0 + v_max dt - q);

the free-flyer coordinates are unbounded (+-1e3). Building the QP (:func:`build_ik_qp`, in
place in preallocated arrays) is separate from solving it (:meth:`WholeBodyIk.solve_qp`).
H is positive definite, so when the Newton step u = -H^-1 g (one Cholesky solve) lies in the
box it is the QP solution; only when a bound would be violated is ProxQP called (workspace
created once, then ``update``, cold start) and its point polished to the exact solution of its
active set (:func:`polish_box_qp`, which makes the result reproducible bit for bit), or else
checked against the box and the projected-gradient optimality condition. All tasks are
linearised in one kinematics pass (``computeJointJacobians``, frame placements,
``jacobianCenterOfMass`` from the same data).
A tick stops when g is below the QP tolerance (u = 0 is optimal), when the step is below
``step_tolerance`` or when it (or the next step, predicted from the contraction rate of the
last two) moves every task by less than ``task_step_tolerance``; a tick whose bounded steps
no longer contract stops too (the limits, not the iterations, hold the error).
Unreachable targets are never an error: the QP clamps them at the limits and the result
reports the remaining errors, the active limits and a status.

Layout: :mod:`.tasks` linearises the tasks (J, e), :mod:`.box_qp` builds the box QP and polishes
its solution, this module holds the parameters, the result and :class:`WholeBodyIk` (and
re-exports the names of the other two).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import proxsuite
from scipy.linalg.lapack import dposv

from ..exceptions import StateError
from ..lipm import MAX_POSITION
from ..params import ParamGroup, param
from .box_qp import build_ik_qp, FREE_FLYER_BOUND, IkQp, JointLimits, polish_box_qp
from .model import RobotModel
from .tasks import (as_se3, checked_pose, compute_task_errors, compute_task_jacobians,
                    IkTargets, IkWorkspace, linearize_tasks, LWA, N_TASK_ROWS, ROWS_COM,
                    ROWS_LEFT, ROWS_RIGHT, ROWS_TORSO, yaw_rotation)

OPTIMALITY_TOLERANCE = 1e-6   # projected-gradient residual accepted from ProxQP, relative to g

STATUS_CONVERGED = 'converged'
STATUS_LIMITED = 'limited'           # targets not reached, limits active (clamped)
STATUS_NOT_CONVERGED = 'not_converged'
STATUS_SOLVER_FAILED = 'solver_failed'


@dataclass(frozen=True)
class IkParams(ParamGroup):
    """Weights, iteration and solver settings of the whole-body IK."""

    com_weight: float = param(1.0, 'Weight of the CoM position task', '1/m^2', 0.0, 1e6)
    sole_position_weight: float = param(1.0, 'Weight of the sole position tasks', '1/m^2',
                                        0.0, 1e6)
    sole_orientation_weight: float = param(0.1, 'Weight of the sole orientation tasks',
                                           '1/rad^2', 0.0, 1e6)
    torso_weight: float = param(0.01, 'Weight of the torso orientation task', '1/rad^2',
                                0.0, 1e6)
    posture_weight: float = param(1e-6, 'Weight of the regularisation to the nominal posture',
                                  '1/rad^2', 0.0, 1e3)
    upper_body_posture_weight: float = param(
        0.0, 'Added to posture_weight on the arm and head joints (the upper-body posture task: '
        'held near the nominal posture instead of moving at their limits to shift the CoM)',
        '1/rad^2', 0.0, 1e3)
    damping: float = param(1e-9, 'Levenberg-Marquardt damping lambda on the step', '',
                           1e-14, 1.0, positive=True)
    max_iterations: int = param(8, 'Gauss-Newton iterations per control tick', '', 1, 1000)
    init_iterations: int = param(100, 'Gauss-Newton iterations of the first (unbounded '
                                 'velocity) solve', '', 1, 10000)
    step_tolerance: float = param(1e-9, 'Stop when the step norm falls below this', 'rad',
                                  0.0, 1.0)
    task_step_tolerance: float = param(1e-6, 'Stop a control tick when a step changes every '
                                       'task (CoM, soles, torso; linearised) by less than this',
                                       'm or rad', 0.0, 1.0)
    position_tolerance: float = param(1e-3, 'CoM/sole position error reported as reached',
                                      'm', 0.0, 1.0, positive=True)
    orientation_tolerance: float = param(1e-3, 'Sole orientation error reported as reached',
                                         'rad', 0.0, 1.0, positive=True)
    limit_margin: float = param(0.0, 'Margin kept from the joint position limits', 'rad',
                                0.0, 0.5)
    velocity_scale: float = param(1.0, 'Fraction of the URDF velocity limits allowed', '',
                                  0.0, 1.0, positive=True)
    qp_eps_abs: float = param(1e-9, 'ProxQP absolute tolerance', '', 1e-14, 1e-2,
                              positive=True)
    qp_eps_rel: float = param(0.0, 'ProxQP relative tolerance', '', 0.0, 1e-2)
    qp_max_iter: int = param(1000, 'ProxQP iteration cap', '', 1, 1000000)
    max_target_spread: float = param(
        10.0, 'Plausibility bound: the CoM and sole targets farther apart than this (soles in '
        'the torso frame farther from it) are refused', 'm', 0.01, 1e4)


@dataclass
class IkResult:
    """Result of one control tick of :meth:`WholeBodyIk.solve`."""

    q: np.ndarray                # (nq,) configuration, free flyer first
    dq: np.ndarray               # (nv,) tangent increment over the tick, pin.difference
    velocity: np.ndarray         # (nv,) dq / dt [rad/s, m/s]
    com_error: np.ndarray        # (3,) c* - c(q) [m]
    left_sole_error: np.ndarray  # (6,) position [m], orientation [rad], world axes
    right_sole_error: np.ndarray
    torso_error: np.ndarray      # (3,) [rad]
    limits_active: tuple         # joint names at a position or velocity bound
    status: str                  # converged | limited | not_converged | solver_failed
    iterations: int
    solve_time: float            # [s] wall time of the tick

    @property
    def sole_position_error(self) -> float:
        """Largest sole position error norm [m]."""
        return float(max(np.linalg.norm(self.left_sole_error[:3]),
                         np.linalg.norm(self.right_sole_error[:3])))

    @property
    def sole_orientation_error(self) -> float:
        """Largest sole orientation error norm [rad]."""
        return float(max(np.linalg.norm(self.left_sole_error[3:]),
                         np.linalg.norm(self.right_sole_error[3:])))


class WholeBodyIk:
    """
    Whole-body IK of a humanoid: CoM, both soles, torso yaw, nominal posture.

    The ProxQP workspace is created once (nr variables, box constraints); each tick starts from
    the previous configuration (the warm start of the IK), runs up to ``max_iterations``
    Gauss-Newton steps and returns an :class:`IkResult`.
    """

    def __init__(self, robot: RobotModel, params: IkParams | None = None):
        """
        Allocate the QP and the solver workspace.

        :param robot: The robot model.
        :param params: IK parameters (validated here); default :class:`IkParams`.
        """
        self.robot = robot
        self.params = params or IkParams()
        self.params.validate()
        self._fixed_base_params = self.params.replace(com_weight=0.0, torso_weight=0.0)
        self._base_pose = self._pinned_base_pose(robot)
        self._fixed_base = False        # mode of the configuration self.q
        model = robot.model
        nr = robot.nr
        self.nr = nr
        self.qp = IkQp(np.zeros((nr, nr)), np.zeros(nr), np.zeros(nr), np.zeros(nr))
        self._limits = JointLimits.of(robot)
        self._q_idx = self._limits.q_idx
        self._joint_names = [_joint_name_of_v(model, int(i)) for i in robot.reduced_v[6:]]
        self._solver = proxsuite.proxqp.dense.QP(nr, 0, 0, True)
        s = self._solver.settings
        s.eps_abs = self.params.qp_eps_abs
        s.eps_rel = self.params.qp_eps_rel
        s.max_iter = self.params.qp_max_iter
        s.check_duality_gap = True
        s.initial_guess = proxsuite.proxqp.InitialGuess.NO_INITIAL_GUESS
        s.verbose = False
        self._solver_ready = False
        self._work = IkWorkspace(robot)
        self._last_step_bounded = False     # the last solve_qp needed ProxQP (a bound binds)
        self.q = None
        self.consecutive_failures = 0
        self.poisoned_resets = 0        # configurations dropped as non-finite/implausible
        # How the QP steps were solved: the unconstrained Newton step (feasible, hence the
        # QP optimum), ProxQP (a bound active) then polished, or rejected.
        # ProxQP points are polished (polish_box_qp); 'unpolished' counts the ones accepted
        # without (the polishing did not converge but the point passed the optimality check).
        self.qp_counts = {'newton': 0, 'proxqp': 0, 'proxqp_cold': 0, 'unpolished': 0,
                          'rejected': 0}

    def set_params(self, params: IkParams) -> None:
        """Replace the weights/settings (validated); applied at the next tick."""
        params.validate()
        self.params = params
        self._fixed_base_params = params.replace(com_weight=0.0, torso_weight=0.0)
        s = self._solver.settings
        s.eps_abs, s.eps_rel, s.max_iter = params.qp_eps_abs, params.qp_eps_rel, \
            params.qp_max_iter

    def reset(self, q: np.ndarray | None = None) -> None:
        """Set the configuration the next tick starts from (default: the nominal posture)."""
        q = np.array(self.robot.q_nominal if q is None else q, dtype=float)
        if q.shape != (self.robot.model.nq,) or not np.all(np.isfinite(q)):
            raise StateError(f'q must be finite with shape ({self.robot.model.nq},)')
        self.q = self.robot.enforce_coupling(q)

    def build_qp(self, q: np.ndarray, q_start: np.ndarray, targets: IkTargets,
                 dt: float | None, box: tuple | None = None) -> IkQp:
        """
        Fill :attr:`qp` for one Gauss-Newton step at ``q`` (see the module docstring).

        :param q: Current iterate (nq,).
        :param q_start: Configuration at the start of the tick (velocity bounds).
        :param targets: Targets of the tick.
        :param dt: Tick duration [s]; ``None`` disables the velocity bounds.
        :param box: The tick's joint box ``JointLimits.box`` if already computed.
        :return: :attr:`qp`, updated in place.
        """
        return build_ik_qp(self.qp, self.robot, self.params, q, q_start, targets, dt,
                           self._limits, self._work, box)

    def _build_fixed_base_qp(self, q: np.ndarray, q_start: np.ndarray, targets: IkTargets,
                             dt: float | None, box: tuple | None = None) -> IkQp:
        """Build the QP of :meth:`build_qp` without CoM and torso tasks, base step decoupled."""
        qp = build_ik_qp(self.qp, self.robot, self._fixed_base_params, q, q_start, targets,
                         dt, self._limits, self._work, box)
        # H block-diagonal and g_base = 0: the base step is exactly 0 and the joint step is
        # the solution of the joint-only QP.
        qp.H[:6, 6:] = 0.0
        qp.H[6:, :6] = 0.0
        qp.g[:6] = 0.0
        return qp

    def solve_qp(self, qp: IkQp) -> np.ndarray | None:
        """
        Solve ``qp`` and verify the result.

        The QP is strictly convex (H >= 2 lambda I), so when the unconstrained minimiser
        u = -H^-1 g lies inside the box it is the QP solution: that Newton step is tried first.
        Otherwise the ProxQP workspace (created once, then ``update``) solves it cold (no
        warm start: see the module docstring). Every ProxQP point is checked against the box
        and the box-QP optimality condition u = clip(u - (H u + g), lo, hi) (projected
        gradient residual); a failed check re-initialises the workspace and solves once more.

        :return: The step u (nr,), clipped onto the box, or ``None`` if the solver failed or
            returned a non-finite, infeasible or non-optimal point.
        """
        _, u, info = dposv(qp.H, qp.g)          # Cholesky solve of H x = g (copies H, g)
        self._last_step_bounded = False
        if info == 0:
            np.negative(u, out=u)
            if math.isfinite(u.sum()) and (u >= qp.lo).all() and (u <= qp.hi).all():
                self.qp_counts['newton'] += 1
                return u
        self._last_step_bounded = True
        for cold in (False, True):
            if cold or not self._solver_ready:
                self._solver.init(qp.H, qp.g, None, None, None, None, None, qp.lo, qp.hi)
                self._solver_ready = True
            else:
                self._solver.update(H=qp.H, g=qp.g, l_box=qp.lo, u_box=qp.hi)
            self._solver.solve()
            res = self._solver.results
            if res.info.status != proxsuite.proxqp.PROXQP_SOLVED:
                continue
            x = np.array(res.x)
            if not np.all(np.isfinite(x)):
                continue
            u = polish_box_qp(qp.H, qp.g, qp.lo, qp.hi, x)
            if u is not None:
                self.qp_counts['proxqp_cold' if cold else 'proxqp'] += 1
                return u
            u = self._check_box_qp(qp, res)
            if u is not None:
                self.qp_counts['unpolished'] += 1
                return u
        self.qp_counts['rejected'] += 1
        return None

    def _check_box_qp(self, qp: IkQp, res) -> np.ndarray | None:
        if res.info.status != proxsuite.proxqp.PROXQP_SOLVED:
            return None
        u = np.array(res.x)
        if not np.all(np.isfinite(u)):
            return None
        tol = 1e-6
        if np.any(u < qp.lo - tol) or np.any(u > qp.hi + tol):
            return None
        u = np.clip(u, qp.lo, qp.hi)
        grad = self._work.grad
        np.matmul(qp.H, u, out=grad)
        grad += qp.g
        residual = np.max(np.abs(u - np.clip(u - grad, qp.lo, qp.hi)))
        if residual > OPTIMALITY_TOLERANCE * (1.0 + np.max(np.abs(qp.g))):
            return None
        return u

    def initialize(self, com, left_sole, right_sole, torso_yaw: float) -> IkResult:
        """
        First solve: nominal posture moved under the targets, then IK without velocity bounds.

        :return: The result; its ``q`` is where the next tick starts.
        """
        targets = self._targets(com, left_sole, right_sole, torso_yaw)
        q = np.array(self.robot.q_nominal, dtype=float)
        mid = 0.5 * (targets.left_sole.translation + targets.right_sole.translation)
        pin.framesForwardKinematics(self.robot.model, self.robot.data, q)
        d = self.robot.data
        mid0 = 0.5 * (d.oMf[self.robot.left_sole_id].translation
                      + d.oMf[self.robot.right_sole_id].translation)
        R = yaw_rotation(targets.torso_yaw)
        q[:3] = R @ (q[:3] - mid0) + mid
        q[3:7] = pin.Quaternion(R).coeffs()
        self.q = q
        self._fixed_base = False
        return self._run(targets, None, self.params.init_iterations)

    def solve(self, com, left_sole, right_sole, torso_yaw: float, dt: float) -> IkResult:
        """
        One control tick.

        :param com: CoM target (3,) [m], world frame (x, y from the plan, z = c_z).
        :param left_sole: Left sole target, 4x4 or ``pin.SE3``, world frame.
        :param right_sole: Right sole target.
        :param torso_yaw: Torso yaw target [rad] (roll = pitch = 0).
        :param dt: Tick duration [s] > 0, bounds the joint motion by the velocity limits.
        :return: :class:`IkResult`; a failed or unreachable solve is reported in ``status``.
        :raises StateError: If an input is malformed (shape, not finite, dt <= 0).
        """
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0.0):
            raise StateError(f'dt must be finite and > 0, got {dt!r}')
        targets = self._targets(com, left_sole, right_sole, torso_yaw)
        self._reset_if_poisoned()
        if self.q is None or self._fixed_base:
            return self.initialize(com, left_sole, right_sole, torso_yaw)
        return self._run(targets, float(dt), self.params.max_iterations)

    def solve_in_base(self, left_sole, right_sole, dt: float | None) -> IkResult:
        """
        Leg IK with the base pinned: sole targets relative to the torso frame.

        The free flyer is fixed so that the torso frame is the identity; the same QP as
        :meth:`solve` is solved without its CoM and torso tasks (their weights 0) and with the
        base step held at 0, so only the joints move (sole and posture tasks, joint position
        and velocity limits). ``com_error`` is reported as zero (no CoM task). The first call,
        or one after :meth:`solve`, starts from the nominal posture without velocity bounds
        (``init_iterations``).

        :param left_sole: Left sole target in the torso frame, 4x4 or ``pin.SE3``.
        :param right_sole: Right sole target in the torso frame.
        :param dt: Time since the previous target [s] > 0 (velocity bounds), or ``None``.
        :return: :class:`IkResult`; ``q[:7]`` is the pinned base.
        :raises StateError: If a pose is malformed or ``dt`` is not finite and > 0.
        """
        if dt is not None and not (isinstance(dt, (int, float)) and math.isfinite(dt)
                                   and dt > 0.0):
            raise StateError(f'dt must be finite and > 0 or None, got {dt!r}')
        targets = self._targets(np.zeros(3), left_sole, right_sole, 0.0, in_base=True)
        self._reset_if_poisoned()
        if self.q is None or not self._fixed_base:
            self.q = np.array(self.robot.q_nominal, dtype=float)
            self._fixed_base = True
            dt, iterations = None, self.params.init_iterations
        else:
            iterations = self.params.max_iterations
        self.q[:7] = self._base_pose
        return self._run(targets, None if dt is None else float(dt), iterations,
                         fixed_base=True)

    @staticmethod
    def _pinned_base_pose(robot: RobotModel) -> np.ndarray:
        """Free-flyer coordinates (7,) that put the torso frame at the identity."""
        q = np.array(robot.q_nominal, dtype=float)
        q[:7] = pin.SE3ToXYZQUAT(pin.SE3.Identity())
        pin.framesForwardKinematics(robot.model, robot.data, q)
        return pin.SE3ToXYZQUAT(robot.data.oMf[robot.torso_id].inverse())

    def _targets(self, com, left_sole, right_sole, torso_yaw,
                 in_base: bool = False) -> IkTargets:
        try:
            c = np.array(com, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise StateError('CoM target is not numeric') from None
        cl = c.tolist()
        if c.shape != (3,) or not all(map(math.isfinite, cl)):
            raise StateError('CoM target must be finite with shape (3,)')
        if max(map(abs, cl)) > MAX_POSITION:
            raise StateError(f'CoM target {cl} exceeds {MAX_POSITION:g} m: not a '
                             'plausible target')
        if not isinstance(torso_yaw, (int, float, np.floating)) or not math.isfinite(torso_yaw):
            raise StateError('torso yaw must be a finite number')
        targets = IkTargets.of_checked(c, checked_pose(left_sole, 'left sole'),
                                       checked_pose(right_sole, 'right sole'), float(torso_yaw))
        spread = self.params.max_target_spread
        left, right = targets.left_arrays[0].tolist(), targets.right_arrays[0].tolist()
        if in_base:         # soles in the torso frame: their distance from it
            pairs = (('left sole', (0.0, 0.0, 0.0), left), ('right sole', (0.0, 0.0, 0.0), right))
        else:
            pairs = (('CoM and left sole', cl, left), ('CoM and right sole', cl, right),
                     ('left and right soles', left, right))
        for name, a, b in pairs:
            d = math.dist(a, b)
            if d > spread:
                raise StateError(f'{name} targets {d:.6g} m apart exceed max_target_spread '
                                 f'{spread:g} m: not a plausible target')
        return targets

    def _reset_if_poisoned(self) -> None:
        """Forget a configuration that is not finite or not plausible (start again next)."""
        q = self.q
        if q is not None and not (np.isfinite(q).all()
                                  and max(map(abs, q[:3].tolist())) <= 2.0 * MAX_POSITION):
            self.q = None
            self.poisoned_resets += 1

    def _run(self, targets: IkTargets, dt: float | None, iterations: int,
             fixed_base: bool = False) -> IkResult:
        t_start = time.perf_counter()
        robot = self.robot
        q_start = self.q.copy()
        q = q_start.copy()
        status = STATUS_NOT_CONVERGED
        done = 0
        eps = self.params.qp_eps_abs
        tol_task = self.params.task_step_tolerance
        last_change = math.inf
        box = self._limits.box(self.params, q_start, dt)      # the same for every step
        for it in range(iterations):
            if fixed_base:
                qp = self._build_fixed_base_qp(q, q_start, targets, dt, box)
            else:
                qp = self.build_qp(q, q_start, targets, dt, box)
            if np.abs(qp.g).max() <= eps:
                break       # u = 0 is optimal to the QP tolerance (0 is inside the box)
            u = self.solve_qp(qp)
            done = it + 1
            if u is None:
                status = STATUS_SOLVER_FAILED
                break
            if fixed_base:
                u[:6] = 0.0
            q = robot.enforce_coupling(pin.integrate(robot.model, q, robot.S.dot(u)))
            if math.sqrt(u.dot(u)) < self.params.step_tolerance:      # the 2-norm
                break
            # The tasks moved by J S u to first order: when that change, or the next one
            # predicted from the contraction rate change / previous change, is below the
            # tolerance, they have converged (control ticks only: the first solve also
            # settles the posture, the warm start of the ticks).
            if dt is not None:
                change = float(np.abs(self._work.Jr.dot(u)).max())
                if change < tol_task or (change < last_change < math.inf
                                         and change * change < tol_task * last_change):
                    break
                if change >= last_change and self._last_step_bounded:
                    break       # a bound binds and the steps no longer contract
                last_change = change
        if status != STATUS_SOLVER_FAILED and not (
                np.isfinite(q).all() and np.abs(q[:3]).max() <= 2.0 * MAX_POSITION):
            status = STATUS_SOLVER_FAILED       # never keep a poisoned configuration
            done = max(done, 1)
        joint_box = (box[0], np.maximum(box[1], box[0]))     # _joint_box of the tick
        if status == STATUS_SOLVER_FAILED:
            self.consecutive_failures += 1
            q = q_start.copy()        # hold the last command
        else:
            self.consecutive_failures = 0
            q = self._clip_limits(q, q_start, dt, joint_box)
        e_com, e_l, e_r, e_t = compute_task_errors(robot, q, targets)
        if fixed_base:
            e_com[:] = 0.0                # no CoM task
        active = self._active_limits(q, q_start, dt, joint_box)
        if status != STATUS_SOLVER_FAILED:
            p = self.params
            reached = (_norm(e_com) <= p.position_tolerance
                       and max(_norm(e_l[:3]), _norm(e_r[:3])) <= p.position_tolerance
                       and max(_norm(e_l[3:]), _norm(e_r[3:])) <= p.orientation_tolerance)
            if reached:
                status = STATUS_CONVERGED
            elif active:
                status = STATUS_LIMITED
        dq = pin.difference(robot.model, q_start, q)
        self.q = q
        return IkResult(q.copy(), dq, dq / dt if dt else np.zeros_like(dq), e_com, e_l, e_r,
                        e_t, active, status, done, time.perf_counter() - t_start)

    def _clip_limits(self, q: np.ndarray, q_start: np.ndarray, dt: float | None,
                     joint_box: tuple | None = None) -> np.ndarray:
        lo, hi = self._joint_box(q_start, dt) if joint_box is None else joint_box
        q[self._q_idx] = np.minimum(np.maximum(q[self._q_idx], lo), hi)     # np.clip
        return self.robot.enforce_coupling(q)

    def _joint_box(self, q_start: np.ndarray, dt: float | None):
        lo, hi = self._limits.box(self.params, q_start, dt)
        return lo, np.maximum(hi, lo)

    def _active_limits(self, q: np.ndarray, q_start: np.ndarray, dt: float | None,
                       joint_box: tuple | None = None) -> tuple:
        lo, hi = self._joint_box(q_start, dt) if joint_box is None else joint_box
        qj = q[self._q_idx]
        tol = 1e-7
        hit = (qj <= lo + tol) | (qj >= hi - tol)
        names = self._joint_names
        return tuple(names[i] for i in np.flatnonzero(hit).tolist())

    def joint_positions(self, q: np.ndarray | None = None) -> dict[str, float]:
        """``{joint name: angle [rad]}`` of ``q`` (default: the last solution)."""
        return self.robot.joint_positions(self.q if q is None else q)


def _norm(x: np.ndarray) -> float:
    """2-norm of a vector, as np.linalg.norm computes it (sqrt(x.x)), without its overhead."""
    return math.sqrt(x.dot(x))


def _joint_name_of_v(model: pin.Model, v_index: int) -> str:
    for j in range(1, model.njoints):
        if model.joints[j].idx_v == v_index:
            return model.names[j]
    raise StateError(f'no joint at velocity index {v_index}')


__all__ = ['as_se3', 'build_ik_qp', 'compute_task_errors', 'compute_task_jacobians',
           'FREE_FLYER_BOUND', 'IkParams', 'IkQp', 'IkResult', 'IkTargets', 'IkWorkspace',
           'JointLimits', 'linearize_tasks', 'LWA', 'N_TASK_ROWS', 'polish_box_qp', 'ROWS_COM',
           'ROWS_LEFT', 'ROWS_RIGHT', 'ROWS_TORSO', 'STATUS_CONVERGED', 'STATUS_LIMITED',
           'STATUS_NOT_CONVERGED', 'STATUS_SOLVER_FAILED', 'WholeBodyIk', 'yaw_rotation']
