# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Multibody ZMP of a joint trajectory, its comparison with the LIPM ZMP, support polygons.

From q_k sampled at period dt, v and a are central finite differences on the configuration
manifold (pin.difference). The contact wrench (f, n) at the world origin that the ground must
apply is found either

- by RNEA of the floating base: the first six components of tau = RNEA(q, v, a) are the
  spatial force at the free-flyer joint (base frame), moved to the world frame; or
- from the centroidal dynamics: f = dh_lin - m g, n_G = dh_ang (rate of the centroidal
  momentum at the CoM G), n = n_G + c x f.

The ZMP on the ground plane z = h is the point p with zero horizontal moment:

    p_x = (h f_x - n_y) / f_z,   p_y = (n_x + h f_y) / f_z.

The LIPM ZMP of the same CoM motion is z = c_xy - c_z / g c''_xy, eq. (1). Their difference
is the effect of the vertical CoM motion and of the angular momentum that the LIPM neglects.

Support polygon: the convex hull (:func:`walking_mpc.geometry.convex_hull`) of the contact
rectangles of the soles in contact: :data:`NAO_SOLE` for the left sole (a
:class:`~walking_mpc.geometry.Rectangle` built from its front, back, outer and inner extents),
its mirror image for the right one (whose outer edge is -y in the sole frame).
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..exceptions import StateError
from ..geometry import convex_hull, Rectangle
from ..params import LipmParams
from .model import RobotModel

#: NAO's left sole contact rectangle (the URDF's foot box) around the sole frame [m]
NAO_SOLE = Rectangle.from_sole(front=0.100, back=0.050, outer=0.0517, inner=0.0388, side='left')


def finite_differences(robot: RobotModel, qs: np.ndarray, dt: float):
    """
    Velocities and accelerations of a sampled trajectory (central differences).

    :param qs: (K, nq) configurations at period ``dt`` [s], K >= 3.
    :return: (v, a), each (K - 2, nv), at samples 1 .. K - 2.
    """
    qs = np.asarray(qs, dtype=float)
    if qs.ndim != 2 or qs.shape[0] < 3 or qs.shape[1] != robot.model.nq:
        raise StateError(f'qs must have shape (K >= 3, {robot.model.nq})')
    if not np.all(np.isfinite(qs)) or not dt > 0.0:
        raise StateError('qs must be finite and dt > 0')
    model = robot.model
    d = np.array([pin.difference(model, qs[k], qs[k + 1]) for k in range(len(qs) - 1)])
    v = (d[:-1] + d[1:]) / (2.0 * dt)
    a = (d[1:] - d[:-1]) / (dt * dt)
    return v, a


def zmp_from_wrench(f: np.ndarray, n: np.ndarray, ground_height: float = 0.0) -> np.ndarray:
    """ZMP (2,) on z = h of a contact wrench (f, n) expressed at the world origin."""
    h = ground_height
    return np.array([(h * f[0] - n[1]) / f[2], (n[0] + h * f[1]) / f[2]])


def multibody_zmp(robot: RobotModel, qs: np.ndarray, dt: float,
                  gravity: float = LipmParams().gravity, method: str = 'rnea',
                  ground_height: float = 0.0):
    """
    Multibody ZMP along a joint trajectory.

    :param robot: The model (its gravity is set to ``gravity`` for the call, then restored).
    :param qs: (K, nq) configurations at the control period ``dt`` [s].
    :param dt: Sampling period [s].
    :param gravity: g [m/s^2] (default: the LIPM's ``lipm.gravity``, so both ZMPs agree).
    :param method: ``'rnea'`` (floating-base inverse dynamics) or ``'centroidal'``.
    :param ground_height: Height h of the ground plane [m].
    :return: (zmp (K - 2, 2), com (K - 2, 3), com acceleration (K - 2, 3)) at samples
        1 .. K - 2; the CoM acceleration is J_com a + dJ_com v from Pinocchio.
    """
    if method not in ('rnea', 'centroidal'):
        raise StateError(f'unknown ZMP method {method!r}')
    model, data = robot.model, robot.data
    v, a = finite_differences(robot, qs, dt)
    g_saved = pin.Motion(model.gravity)
    model.gravity = pin.Motion(np.array([0.0, 0.0, -gravity]), np.zeros(3))
    try:
        zmp = np.empty((len(v), 2))
        com = np.empty((len(v), 3))
        comdd = np.empty((len(v), 3))
        mass = robot.mass
        for k in range(len(v)):
            q = np.asarray(qs[k + 1], dtype=float)
            pin.centerOfMass(model, data, q, v[k], a[k])
            c = data.com[0].copy()
            com[k], comdd[k] = c, data.acom[0]
            if method == 'rnea':
                tau = pin.rnea(model, data, q, v[k], a[k])
                wrench = data.oMi[1].act(pin.Force(tau[:6]))
                f, n = wrench.linear, wrench.angular
            else:
                pin.computeCentroidalMomentumTimeVariation(model, data, q, v[k], a[k])
                f = data.dhg.linear - mass * model.gravity.linear
                n = data.dhg.angular + np.cross(c, f)
            zmp[k] = zmp_from_wrench(f, n, ground_height)
    finally:
        model.gravity = g_saved
    return zmp, com, comdd


def lipm_zmp(com: np.ndarray, com_acceleration: np.ndarray, com_height: float,
             gravity: float) -> np.ndarray:
    """LIPM ZMP z = c_xy - c_z / g c''_xy of (1) for (K, 2 or 3) arrays; returns (K, 2)."""
    c = np.asarray(com, dtype=float)
    acc = np.asarray(com_acceleration, dtype=float)
    return c[:, :2] - com_height / gravity * acc[:, :2]


def compare_zmp(zmp_a: np.ndarray, zmp_b: np.ndarray) -> dict[str, float]:
    """Max and RMS distance [m] between two (K, 2) ZMP trajectories."""
    d = np.linalg.norm(np.asarray(zmp_a) - np.asarray(zmp_b), axis=1)
    return {'max': float(np.max(d)), 'rms': float(np.sqrt(np.mean(d * d)))}


def foot_corners(pose, side: str, rectangle: Rectangle = NAO_SOLE) -> np.ndarray:
    """
    World x, y of the four corners of a sole's contact rectangle.

    :param pose: Sole pose (pin.SE3 or 4x4).
    :param side: ``'left'`` or ``'right'`` (the right sole uses the mirror image).
    :param rectangle: The left sole's contact rectangle in its sole frame [m].
    :return: (4, 2) counter-clockwise corners.
    """
    M = pose.homogeneous if isinstance(pose, pin.SE3) else np.asarray(pose, dtype=float)
    rect = rectangle if side == 'left' else rectangle.mirrored()
    local = np.hstack([rect.local_corners(), np.zeros((4, 1))])
    return (local @ M[:3, :3].T + M[:3, 3])[:, :2]


def support_polygon(contacts, rectangle: Rectangle = NAO_SOLE) -> np.ndarray:
    """
    Support polygon of the soles in contact.

    :param contacts: Iterable of (side, sole pose).
    :param rectangle: The left sole's contact rectangle (see :func:`foot_corners`).
    :return: (M, 2) counter-clockwise vertices.
    """
    corners = [foot_corners(pose, side, rectangle) for side, pose in contacts]
    if not corners:
        raise StateError('no sole in contact')
    return convex_hull(np.vstack(corners))
