# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The safe stop: what a plan consumer does when the plans go stale (pure, no ROS).

A consumer of ``com_trajectory`` (the LIPM plant replay of ``lipm_simulator``, the IK's plan
follower) keeps applying the last plan while it is fresh. Once it is older than the
consumer's ``plan_timeout`` (the generator died, stalled or its time jumped), the rest of the
preview is not to be trusted (its tail diverges, and it ends after N T), and the consumer
switches to a stopping plan made here from its own current state:

* the swing ends on its current target: the support of the stop is the stance foot and the
  swing foot's target (the feet closed on the last planned step, the two sole points);
* the ZMP z is driven to the capture point xi = c + c' / omega projected onto the support,
  z' = -k (z - proj(xi)) (``zmp_gain`` k > omega); with z = c - c'' / omega^2 on the LIPM
  this is the jerk c''' = omega^2 (c' + k (z - proj(xi))), integrated exactly per ``step``;
* with xi inside the support the pair (xi, z) has the eigenvalues 0 and omega - k < 0: z
  converges to xi, xi stops moving, and the CoM comes to rest on it (c' = omega (xi - c)).

The support is the convex hull of the feet's ZMP rectangles (``foot`` = d_z, front, left,
back, right around the sole point, rotated by the yaw): :func:`support_polygon`. Without any
foot the target is the capture point itself (held where it is). A capture point already
outside the support cannot be held by any ZMP in it (the LIPM falls without another step):
the ZMP is then held on the support's edge nearest to it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import convex_hull
from .lipm import capture_point, integrate, omega, zmp_from_state
from .jerk_plan import JerkPlan, NS


@dataclass(frozen=True)
class SafeStopParams:
    """Tuning of the stopping plan (every consumer uses these defaults)."""

    zmp_gain: float = 20.0      # [1/s] k of z' = -k (z - proj(xi)); > omega (6.1 for NAO)
    duration: float = 2.0       # [s] length of one stopping plan (renewed when it runs out)
    step: float = 0.01          # [s] piece of constant jerk
    foot: tuple = (0.04, 0.015, 0.02, 0.015)  # [m] ZMP rectangle d_z (front, left, back, right)


def support_polygon(soles, foot=SafeStopParams.foot) -> np.ndarray:
    """
    Convex hull (k, 2) of the ZMP rectangles ``foot`` of the soles ``(x, y, yaw)``.

    :param soles: (n, 3) sole poses, n >= 1.
    :param foot: (front, left, back, right) [m] in the foot frame.
    :return: ccw vertices.
    """
    front, left, back, right = foot
    corners = np.array([(front, left), (-back, left), (-back, -right), (front, -right)])
    pts = []
    for x, y, yaw in np.asarray(soles, dtype=float).reshape(-1, 3):
        c, s = np.cos(yaw), np.sin(yaw)
        pts.append(corners @ np.array([[c, s], [-s, c]]) + (x, y))
    return convex_hull(np.concatenate(pts))


def project_to_hull(point, vertices) -> np.ndarray:
    """
    Nearest point of the convex hull of ``vertices`` (k, 2) to ``point``.

    :param point: (2,) point.
    :param vertices: (k, 2) points, k >= 1 (one point, a segment, a polygon).
    :return: (2,) the point itself if inside, else the nearest point of the boundary.
    """
    p = np.asarray(point, dtype=float)
    hull = convex_hull(np.asarray(vertices, dtype=float).reshape(-1, 2))
    if len(hull) == 1:
        return hull[0].copy()
    if len(hull) >= 3:
        edge = np.roll(hull, -1, axis=0) - hull
        cross = edge[:, 0] * (p[1] - hull[:, 1]) - edge[:, 1] * (p[0] - hull[:, 0])
        if np.all(cross >= 0.0):
            return p.copy()
    best, best_d = None, np.inf
    n = len(hull)
    for i in range(n if n >= 3 else 1):
        a, b = hull[i], hull[(i + 1) % n]
        ab = b - a
        s = float(np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-300), 0.0, 1.0))
        q = a + s * ab
        d = float(np.hypot(*(p - q)))
        if d < best_d:
            best, best_d = q, d
    return best


def stop_plan(state: np.ndarray, t_ns: int, com_height: float, gravity: float,
              support=None, params: SafeStopParams = SafeStopParams()) -> JerkPlan:
    """
    Make the stopping plan from ``state`` at ``t_ns`` (module docstring).

    :param state: (3, 2) CoM state (position, velocity, acceleration) at ``t_ns``.
    :param t_ns: Start [ns]; the plan's stamp.
    :param com_height: c_z [m].
    :param gravity: g [m/s^2].
    :param support: (k, 2) vertices of the support polygon (:func:`support_polygon` of the
        stance foot and the swing target), or None (hold the capture point where it is).
    :param params: Gains and lengths.
    :return: A :class:`walking_mpc.lipm_plant.JerkPlan` of ``duration / step`` pieces.
    """
    w = omega(com_height, gravity)
    k = params.zmp_gain
    n = max(int(round(params.duration / params.step)), 1)
    dt_ns = int(round(params.step * NS))
    x = np.array(state, dtype=float).reshape(3, 2)
    pts = None if support is None or len(support) == 0 else np.asarray(support, float)
    jerks = np.empty((n, 2))
    for i in range(n):
        xi = capture_point(x, com_height, gravity)
        z = zmp_from_state(x, com_height, gravity)
        target = xi if pts is None else project_to_hull(xi, pts)
        jerks[i] = w * w * (x[1] + k * (z - target))
        x = integrate(x, jerks[i], dt_ns * 1e-9)
    times = int(t_ns) + dt_ns * np.arange(n + 1, dtype=np.int64)
    return JerkPlan(times, jerks, int(t_ns))


def stop_soles(steps, t: float, double_support: float = 0.2) -> np.ndarray | None:
    """
    Soles the robot stops on at time ``t``: the feet on the ground, the swing ended on target.

    :param steps: ``[(touch-down time [s], x, y, yaw)]`` in order (a ``footsteps/actual``
        message: steps 0 and 1 on the ground), or empty.
    :param t: Time [s] of the stop.
    :param double_support: [s] after a touch-down both feet stay on the ground this long;
        the swing of the next step begins then.
    :return: (2, 3): in a single support the stance foot and the swing foot's target; in a
        double support the two feet on the ground; the last two steps when all have landed;
        None without steps.
    """
    if not steps:
        return None
    pts = np.array([s[1:4] for s in steps], dtype=float)
    if len(pts) == 1:
        return pts
    nxt = next((i for i, s in enumerate(steps) if s[0] > t and i >= 2), None)
    if nxt is None:
        return pts[-2:]
    if t < steps[nxt - 1][0] + double_support:     # double support: no swing yet
        nxt -= 1
    nxt = max(nxt, 1)
    return pts[nxt - 1:nxt + 1]


def plan_knots(plan: JerkPlan, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """
    States of a jerk plan at its knots, from ``state`` at its first knot.

    :param plan: The plan (e.g. :func:`stop_plan`).
    :param state: (3, 2) state at ``plan.times_ns[0]``.
    :return: knot times [s] (K,), states (K, 3, 2) (position, velocity, acceleration).
    """
    x = np.array(state, dtype=float).reshape(3, 2)
    out = [x]
    for j, (a, b) in enumerate(zip(plan.times_ns[:-1], plan.times_ns[1:])):
        x = integrate(x, plan.jerks[j], (int(b) - int(a)) * 1e-9)
        out.append(x)
    return plan.times_ns * 1e-9, np.array(out)
