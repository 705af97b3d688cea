# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Lockstep's wait for the input of the current time, bounded in wall time (pure, no ROS).

One rule for both simulators (:mod:`walking_mpc.lipm_loop`, the MuJoCo node): a step of
simulated time waits while its input has not arrived, at most ``timeout`` seconds of wall time
(then it advances anyway, counted in :attr:`LockstepWait.timeouts`). Wall time is an argument.
"""
from __future__ import annotations


class LockstepWait:
    """The wall-time bound on a lockstep wait; :attr:`timeouts` counts the waits cut short."""

    def __init__(self, timeout: float):
        """
        Start with no wait in progress.

        :param timeout: Wall time [s] a step waits before advancing anyway.
        """
        self.timeout = timeout
        self.timeouts = 0
        self._since: float | None = None    # wall time the current wait began

    def hold(self, waiting: bool, wall: float) -> bool:
        """
        Tell whether the step must wait now.

        :param waiting: The input for the current time has not arrived.
        :param wall: Wall (monotonic) time [s].
        :return: True: wait (do not advance); False: advance (a timeout counted if it was cut).
        """
        if waiting:
            if self._since is None:
                self._since = wall
            if wall - self._since < self.timeout:
                return True
            self.timeouts += 1
        self._since = None
        return False


def plan_late(plan_ns: int | None, plan_period_ns: int, t_ns: int) -> bool:
    """
    Tell whether the plan for ``t_ns`` is missing: the newest is a period old or older.

    Before the first plan nothing is late (the generator waits for an estimate first).
    """
    return plan_ns is not None and plan_ns + plan_period_ns <= t_ns
