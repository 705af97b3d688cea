# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""The pushes of the MuJoCo simulator node: forces on the torso over time (pure, no ROS)."""
from __future__ import annotations

import numpy as np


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
