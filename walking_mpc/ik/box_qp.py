# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The box QP of one Gauss-Newton step of the IK: its data, its bounds, its exact polishing.

min 1/2 u^T H u + g^T u  s.t.  lo <= u <= hi, in the reduced tangent space u (nr,); H, g and
the bounds are written in :mod:`walking_mpc.ik.solver`'s docstring.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.linalg.lapack import dposv

from .model import RobotModel
from .tasks import IkTargets, IkWorkspace, linearize_tasks

FREE_FLYER_BOUND = 1e3   # [m or rad] per Gauss-Newton step: no bound in practice


@dataclass
class IkQp:
    """The QP of one Gauss-Newton step: min 1/2 u^T H u + g^T u, lo <= u <= hi (nr,)."""

    H: np.ndarray
    g: np.ndarray
    lo: np.ndarray
    hi: np.ndarray


def polish_box_qp(H: np.ndarray, g: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                  u0: np.ndarray, max_iterations: int = 20) -> np.ndarray | None:
    """
    Exact solution of a strictly convex box QP from a nearby point (primal active set).

    min 1/2 u^T H u + g^T u s.t. lo <= u <= hi. The active set is guessed from ``u0`` (a
    coordinate within 1e-7 of a bound, the gradient H u0 + g pushing outwards, sits on it);
    then, repeatedly, the free coordinates solve H_FF u_F = -(g_F + H_FA u_A) (Cholesky), a
    free coordinate outside the box joins the active set at its bound and an active one whose
    multiplier has the wrong sign is released, until the KKT conditions hold.

    The result is a function of (H, g, lo, hi) and the final active set only, not of the
    last bits of ``u0``: ProxQP's points differ in their last bits from process to process
    (its vectorised kernels depend on the memory alignment of its workspace, i.e. on the heap
    layout, which even ``PYTHONHASHSEED`` changes), the polished point does not.

    :param H: (n, n) symmetric positive definite.
    :param g: (n,) linear term.
    :param lo: (n,) lower bounds, ``lo <= hi``.
    :param hi: (n,) upper bounds.
    :param u0: (n,) approximate solution (e.g. ProxQP's).
    :param max_iterations: Active-set changes allowed.
    :return: The solution (n,), or ``None`` if the active set did not settle or a reduced
        Hessian was not positive definite.
    """
    u = np.clip(u0, lo, hi)
    grad = H @ u + g
    scale = 1.0 + float(np.max(np.abs(g)))
    near = 1e-7 * (1.0 + np.abs(lo) + np.abs(hi))
    at_lo = (u - lo <= near) & (grad > 0.0)
    at_hi = (hi - u <= near) & (grad < 0.0) & ~at_lo
    dual_tol = 1e-10 * scale
    for _ in range(max_iterations + 1):
        free = ~(at_lo | at_hi)
        u = np.where(at_lo, lo, hi)
        u[free] = 0.0
        if free.any():
            Hff = H[np.ix_(free, free)]
            rhs = g[free] + H[np.ix_(free, ~free)] @ u[~free]
            _, x, info = dposv(Hff, rhs)
            if info != 0 or not np.all(np.isfinite(x)):
                return None
            u[free] = -x
        out_lo = free & (u < lo)
        out_hi = free & (u > hi)
        if out_lo.any() or out_hi.any():
            at_lo |= out_lo
            at_hi |= out_hi
            continue
        grad = H @ u + g
        wrong_lo = at_lo & (grad < -dual_tol)
        wrong_hi = at_hi & (grad > dual_tol)
        if not (wrong_lo.any() or wrong_hi.any()):
            return u
        at_lo &= ~wrong_lo
        at_hi &= ~wrong_hi
    return None


class JointLimits(NamedTuple):
    """The joint coordinates of the reduced model and their position and velocity limits."""

    q_idx: np.ndarray      # (nj,) indices in q of the reduced joints (1-DoF each)
    q_min: np.ndarray      # (nj,) [rad] lower position limits
    q_max: np.ndarray      # (nj,) [rad] upper position limits
    v_max: np.ndarray      # (nj,) [rad/s] velocity limits

    @classmethod
    def of(cls, robot: RobotModel) -> 'JointLimits':
        """Read the limits of the reduced joints from the model."""
        model = robot.model
        v_idx = robot.reduced_v[6:]
        q_idx = v_idx + 1                   # 1-DoF joints after the 7-coordinate free flyer
        return cls(q_idx, np.array(model.lowerPositionLimit)[q_idx],
                   np.array(model.upperPositionLimit)[q_idx],
                   np.array(model.velocityLimit)[v_idx])

    def box(self, params, q_start: np.ndarray, dt: float | None):
        """
        Compute the joint box of a tick (written once for the QP bounds and the clamp).

        The position limits less ``limit_margin``, intersected with ``velocity_scale`` v_max
        dt around ``q_start`` (unless ``dt`` is None).

        :param params: The :class:`~walking_mpc.ik.solver.IkParams` (``limit_margin``,
            ``velocity_scale``).
        :return: (lo, hi), each (nj,) [rad]; hi < lo where ``q_start`` is beyond a limit by
            more than a step (callers decide: clamp, or keep the step at 0).
        """
        m = params.limit_margin
        lo, hi = self.q_min + m, self.q_max - m
        if dt is not None:
            step = self.v_max * params.velocity_scale * dt
            qs = q_start[self.q_idx]
            lo = np.maximum(lo, qs - step)
            hi = np.minimum(hi, qs + step)
        return lo, hi


def build_ik_qp(qp: IkQp, robot: RobotModel, params, q: np.ndarray,
                q_start: np.ndarray, targets: IkTargets, dt: float | None,
                limits: JointLimits, work: IkWorkspace | None = None,
                box: tuple | None = None) -> IkQp:
    """
    Fill ``qp`` (in place) with the Gauss-Newton QP at ``q``; see the module docstring.

    With the stacked tasks (J, e, row weights w) of :func:`linearize_tasks`,
    H = 2 ((J S)^T diag(w) (J S) + W_p + lambda I) and g = -2 ((J S)^T diag(w) e + W_p dq),
    W_p the diagonal posture weights (``posture_weight``, plus ``upper_body_posture_weight`` on
    the arm and head joints; 0 on the free flyer) and dq = q_nom - q on the joints.

    :param params: The :class:`~walking_mpc.ik.solver.IkParams` (weights, damping, limits);
        not imported here, which would close an import cycle with the solver.
    :param work: Preallocated arrays (default: allocated here).
    :param box: ``limits.box(params, q_start, dt)`` if already computed (it is the same for
        every step of a tick).
    :return: ``qp``.
    """
    if work is None:
        work = IkWorkspace(robot)
    linearize_tasks(robot, q, targets, work.J, work.e)
    # The factor 2 of H and g is in the weights (exact: see IkWorkspace.row_weights), so
    # H = J^T (2 W) J + 2 w_p P + 2 lambda I is 2 (J^T W J + w_p P + lambda I) bit for bit.
    w2, posture2, damping2, posture2_joints = work.doubled_terms(params)
    Jr, WJ, H, g = work.Jr, work.WJ, qp.H, qp.g
    np.dot(work.J, robot.S, out=Jr)
    np.multiply(w2, Jr, out=WJ)
    np.dot(Jr.T, WJ, out=H)
    np.dot(work.e, WJ, out=g)
    np.negative(g, out=g)
    # Posture regularisation on the joint coordinates (reduced index 6: ...).
    qj = q[limits.q_idx]
    if posture2 is not None:
        H += posture2
        g[6:] -= posture2_joints * (robot.q_nominal[limits.q_idx] - qj)
    H += damping2
    # Bounds: position limits and the tick's velocity limits.
    lo_q, hi_q = limits.box(params, q_start, dt) if box is None else box
    qp.lo[:6] = -FREE_FLYER_BOUND
    qp.hi[:6] = FREE_FLYER_BOUND
    np.minimum(lo_q - qj, 0.0, out=qp.lo[6:])
    np.maximum(hi_q - qj, 0.0, out=qp.hi[6:])
    return qp
