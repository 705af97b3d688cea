# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The IK tasks linearised at q: CoM, both soles, torso yaw (errors e and Jacobians J).

Errors are in the world frame and Jacobians LOCAL_WORLD_ALIGNED; the tasks are stacked in the
18 rows :data:`ROWS_COM` (3), :data:`ROWS_LEFT` (6), :data:`ROWS_RIGHT` (6) and
:data:`ROWS_TORSO` (3, angular only). See :mod:`walking_mpc.ik.solver` for the QP they feed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..exceptions import StateError
from ..lipm import MAX_POSITION
from .model import RobotModel

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass
class IkTargets:
    """Targets of one tick, world frame: CoM (3,) [m], sole poses, torso yaw [rad]."""

    com: np.ndarray
    left_sole: pin.SE3
    right_sole: pin.SE3
    torso_yaw: float
    # Cached once per tick for the Gauss-Newton steps: (position (3,), rotation (3, 3)).
    left_arrays: tuple = field(init=False, repr=False, compare=False)
    right_arrays: tuple = field(init=False, repr=False, compare=False)
    torso_rotation: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        """Cache the target arrays (pin.SE3 accessors copy on every access)."""
        self.left_arrays = (self.left_sole.translation, self.left_sole.rotation)
        self.right_arrays = (self.right_sole.translation, self.right_sole.rotation)
        self.torso_rotation = yaw_rotation(self.torso_yaw)

    @classmethod
    def of_checked(cls, com: np.ndarray, left: tuple, right: tuple,
                   torso_yaw: float) -> 'IkTargets':
        """
        Targets from :func:`checked_pose` outputs, their arrays kept instead of copied again.

        :param left: (pin.SE3, position (3,), rotation (3, 3)) of the left sole.
        :param right: The same for the right sole.
        """
        self = cls.__new__(cls)
        self.com, self.left_sole, self.right_sole, self.torso_yaw = (com, left[0], right[0],
                                                                     torso_yaw)
        self.left_arrays, self.right_arrays = left[1:], right[1:]
        self.torso_rotation = yaw_rotation(torso_yaw)
        return self


def as_se3(pose, name: str = 'pose') -> pin.SE3:
    """
    Convert a 4x4 homogeneous matrix or ``pin.SE3`` into ``pin.SE3``.

    :raises StateError: If it is not a finite rigid transform.
    """
    return checked_pose(pose, name)[0]


def checked_pose(pose, name: str = 'pose') -> tuple[pin.SE3, np.ndarray, np.ndarray]:
    """
    :func:`as_se3` that also returns the checked arrays: (``pin.SE3``, position, rotation).

    The arrays are the pose's own copies, independent of the returned ``pin.SE3``.

    :raises StateError: If it is not a finite rigid transform.
    """
    if isinstance(pose, pin.SE3):
        R, p = pose.rotation, pose.translation      # copies
    else:
        try:
            M = np.asarray(pose, dtype=float)
        except (TypeError, ValueError):
            raise StateError(f'{name} is not numeric') from None
        if M.shape != (4, 4):
            raise StateError(f'{name} must be a finite 4x4 transform')
        R, p = M[:3, :3].copy(), M[:3, 3].copy()
    # Checked on Python floats (nine entries: cheaper than NumPy's per-call overhead). A sum of
    # finite entries is finite unless it overflows (no rigid transform does).
    r, t = R.ravel().tolist(), p.tolist()
    if not (math.isfinite(sum(r)) and math.isfinite(sum(t))):
        raise StateError(f'{name} must be a finite 4x4 transform')
    if max(abs(t[0]), abs(t[1]), abs(t[2])) > MAX_POSITION:
        raise StateError(f'{name} position {t} exceeds {MAX_POSITION:g} m: not a '
                         'plausible target')
    if not _is_rotation(r):
        raise StateError(f'{name} rotation is not orthonormal')
    return pin.SE3(R, p), p, R


def _is_rotation(r: list, tol: float = 1e-6) -> bool:
    """Tell whether the row-major 3x3 ``r`` has |R^T R - I| <= tol entrywise and det > 0."""
    a, b, c, d, e, f, g, h, i = r
    if max(abs(a * a + d * d + g * g - 1.0), abs(b * b + e * e + h * h - 1.0),
           abs(c * c + f * f + i * i - 1.0), abs(a * b + d * e + g * h),
           abs(a * c + d * f + g * i), abs(b * c + e * f + h * i)) > tol:
        return False
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g) > 0.0


def yaw_rotation(yaw: float) -> np.ndarray:
    """(3, 3) rotation about z by ``yaw`` [rad]."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def compute_task_errors(robot: RobotModel, q: np.ndarray, targets: IkTargets):
    """
    Task errors at ``q`` (forward kinematics done here).

    :return: (com (3,), left sole (6,), right sole (6,), torso (3,)), world axes.
    """
    model, data = robot.model, robot.data
    com = pin.centerOfMass(model, data, q, False)     # forward kinematics of the joints
    pin.updateFramePlacements(model, data)
    e_com = targets.com - com
    e_l, e_r = np.empty(6), np.empty(6)
    _fill_pose_error(e_l, data.oMf[robot.left_sole_id], *targets.left_arrays)
    _fill_pose_error(e_r, data.oMf[robot.right_sole_id], *targets.right_arrays)
    return (e_com, e_l, e_r,
            _rotation_error(data.oMf[robot.torso_id].rotation, targets.torso_rotation))


def _fill_pose_error(e: np.ndarray, oMf: pin.SE3, p_target: np.ndarray,
                     R_target: np.ndarray) -> None:
    """Fill the pose error e (6,) = (p* - p, R log3(R^T R*)) in place."""
    np.subtract(p_target, oMf.translation, out=e[:3])
    R = oMf.rotation
    e[3:] = R.dot(pin.log3(R.T.dot(R_target)))


def _rotation_error(R: np.ndarray, R_target: np.ndarray) -> np.ndarray:
    return R.dot(pin.log3(R.T.dot(R_target)))


def compute_task_jacobians(robot: RobotModel, q: np.ndarray) -> dict[str, np.ndarray]:
    """
    Task Jacobians at ``q`` in the reduced coordinates u (v = S u).

    :return: ``{'com': (3, nr), 'left_sole': (6, nr), 'right_sole': (6, nr),
        'torso': (3, nr)}``; sole and torso rows are (linear, angular) in world axes, the
        derivative of (position, orientation) under q <- integrate(q, S u).
    """
    work = IkWorkspace(robot)
    targets = IkTargets(np.zeros(3), pin.SE3.Identity(), pin.SE3.Identity(), 0.0)
    linearize_tasks(robot, q, targets, work.J, work.e)
    Jr = work.J @ robot.S
    return {'com': Jr[ROWS_COM], 'left_sole': Jr[ROWS_LEFT], 'right_sole': Jr[ROWS_RIGHT],
            'torso': Jr[ROWS_TORSO]}


# Rows of the stacked task vector: CoM (3), left sole (6), right sole (6), torso angular (3).
ROWS_COM, ROWS_LEFT, ROWS_RIGHT, ROWS_TORSO = (slice(0, 3), slice(3, 9), slice(9, 15),
                                               slice(15, 18))
N_TASK_ROWS = 18


class IkWorkspace:
    """
    Preallocated arrays of one Gauss-Newton step (no allocation of these per tick).

    ``J`` (18, nv) stacked task Jacobians (rows :data:`ROWS_COM` ... :data:`ROWS_TORSO`),
    ``e`` (18,) stacked errors, ``w`` (18,) row weights, ``Jr`` = J S and ``WJ`` = 2 diag(w) Jr
    (18, nr).
    """

    def __init__(self, robot: RobotModel):
        """Allocate for ``robot`` (nv, nr)."""
        nv, nr = robot.model.nv, robot.nr
        self.J = np.zeros((N_TASK_ROWS, nv))
        self.e = np.zeros(N_TASK_ROWS)
        self.w = np.zeros(N_TASK_ROWS)
        self.Jr = np.zeros((N_TASK_ROWS, nr))
        self.WJ = np.zeros((N_TASK_ROWS, nr))
        self.grad = np.zeros(nr)
        self._w_params = None           # the IkParams whose weights are in w
        self._upper_body = np.asarray(robot.upper_body_joints, dtype=float)   # (nr - 6,) 0/1
        self._posture2_joints = np.zeros(nr - 6)    # 2 w_p per joint coordinate
        self._w_column = self.w[:, None]

    def row_weights(self, params) -> np.ndarray:
        """
        Return the row weights w as a column (18, 1) for ``params`` (``w`` rewritten on a change).

        CoM rows ``com_weight``, sole rows (position, orientation) ``sole_position_weight``
        and ``sole_orientation_weight``, torso rows ``torso_weight``.
        """
        if params is not self._w_params:
            w = self.w
            w[ROWS_COM] = params.com_weight
            for rows in (ROWS_LEFT, ROWS_RIGHT):        # (position, orientation) of each sole
                w[rows][:3] = params.sole_position_weight
                w[rows][3:] = params.sole_orientation_weight
            w[ROWS_TORSO] = params.torso_weight
            nr = self.Jr.shape[1]
            # per joint: posture_weight, plus upper_body_posture_weight on the arms and head
            wp = params.posture_weight + params.upper_body_posture_weight * self._upper_body
            # The QP's factor 2 folded into its terms (scaling by 2 is exact in floating
            # point, so 2 (x + y) = 2 x + 2 y bit for bit): 2 w, 2 w_p on the joint diagonal,
            # 2 lambda on the whole diagonal.
            self._w2_column = 2.0 * self._w_column
            self._posture2_joints = 2.0 * wp
            self._posture2 = np.diag(np.r_[np.zeros(6), self._posture2_joints]) \
                if np.any(wp > 0.0) else None
            self._damping2 = np.diag(np.full(nr, 2.0 * params.damping))
            self._w_params = params
        return self._w_column

    def doubled_terms(self, params) -> tuple:
        """
        Return the doubled weights: 2 w, 2 W_p, 2 lambda I and the joints' 2 w_p.

        As (2 w column (18, 1), 2 W_p (nr, nr) or None if W_p = 0, 2 lambda I (nr, nr), 2 w_p
        per joint coordinate (nr - 6,)).

        Kept per ``params`` (see :meth:`row_weights`).
        """
        self.row_weights(params)
        return self._w2_column, self._posture2, self._damping2, self._posture2_joints


def linearize_tasks(robot: RobotModel, q: np.ndarray, targets: IkTargets, J: np.ndarray,
                    e: np.ndarray) -> None:
    """
    Stacked task Jacobians J (18, nv) and errors e (18,) at ``q``, filled in place.

    One kinematics pass: ``computeJointJacobians`` (forward kinematics and joint Jacobians),
    ``updateFramePlacements``, then ``jacobianCenterOfMass`` from that data (it also sets
    ``data.com[0]``). Jacobians are LOCAL_WORLD_ALIGNED; errors as in
    :func:`compute_task_errors`.
    """
    model, data = robot.model, robot.data
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    J[ROWS_COM] = pin.jacobianCenterOfMass(model, data, False)
    J[ROWS_LEFT] = pin.getFrameJacobian(model, data, robot.left_sole_id, LWA)
    J[ROWS_RIGHT] = pin.getFrameJacobian(model, data, robot.right_sole_id, LWA)
    J[ROWS_TORSO] = pin.getFrameJacobian(model, data, robot.torso_id, LWA)[3:]
    np.subtract(targets.com, data.com[0], out=e[ROWS_COM])
    _fill_pose_error(e[ROWS_LEFT], data.oMf[robot.left_sole_id], *targets.left_arrays)
    _fill_pose_error(e[ROWS_RIGHT], data.oMf[robot.right_sole_id], *targets.right_arrays)
    e[ROWS_TORSO] = _rotation_error(data.oMf[robot.torso_id].rotation, targets.torso_rotation)
