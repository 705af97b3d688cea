# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
What the MuJoCo simulator node decides, without ROS: its pushes and its plant status.

:class:`PushSchedule`: forces on the torso over time; :func:`plant_status`: the /diagnostics
level and message as a typed :class:`~walking_mpc.verdicts.Level`.
"""
from __future__ import annotations

import numpy as np

from ..verdicts import Level


class PushSchedule:
    """
    Forces F (3,) [N] acting over [start, end) [ns]; a push never starts before now.

    :attr:`pushes` holds ``(start_ns, end_ns, force)``; ended ones are dropped by
    :meth:`expire`.
    """

    def __init__(self):
        """Start with no push."""
        self.pushes: list[tuple[int, int, np.ndarray]] = []

    def add(self, stamp_ns: int, now_ns: int, duration: float, force) -> None:
        """Schedule ``force`` from ``max(stamp_ns, now_ns)`` for ``duration`` [s]."""
        start = max(stamp_ns, now_ns)
        self.pushes.append((start, start + int(round(duration * 1e9)),
                            np.asarray(force, dtype=float)))

    def force(self, t_ns: float) -> np.ndarray:
        """Return the sum of the forces acting at ``t_ns`` (zero without one)."""
        return sum((f for s, e, f in self.pushes if s <= t_ns < e), np.zeros(3))

    def expire(self, t_ns: int) -> None:
        """Forget the pushes that ended at or before ``t_ns``."""
        self.pushes = [p for p in self.pushes if p[1] > t_ns]

    def clear(self) -> None:
        """Forget every push (a fall stops the plant)."""
        self.pushes = []


def plant_status(fall_time: float | None, stopping: bool) -> tuple[Level, str]:
    """
    Level and message of the plant: ERROR once fallen, WARN during a safe stop, else OK.

    :param fall_time: Time [s] of the fall since the walk's start, None while standing.
    :param stopping: The plan follower runs the safe stop of a stale plan.
    """
    if fall_time is not None:
        return Level.ERROR, f'fallen at t = {fall_time:.3f} s'
    if stopping:
        return Level.WARN, 'plan stale: safe stop'
    return Level.OK, 'standing'
