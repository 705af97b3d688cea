# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The last plans of a :class:`~walking_mpc.mpc.WalkingMpc`, and the states they command.

Ticks come from the caller's clock (issue 11), so the state at a past or future time is read
on the plan that was in force then: the newest kept plan that starts at or before that time.
Each plan commands a piecewise-constant jerk over its window, which the LIPM (2) integrates
exactly.
"""
from __future__ import annotations

from collections import deque
import math

import numpy as np

from .exceptions import TickError
from .lipm import integrate
from .result import Plan

PLANS_KEPT = 8      # plans kept for the state and the jerk in force at a past time

_ZERO_JERK = np.zeros(2)
_ZERO_JERK.flags.writeable = False


class PlanHistory:
    """
    The last ``PLANS_KEPT`` plans of one MPC (horizon N, period T), oldest first.

    :param N: Horizon (samples per plan).
    :param T: Sampling period [s].
    """

    def __init__(self, N: int, T: float, kept: int = PLANS_KEPT):
        self.N = N
        self.T = T
        self._plans: deque = deque(maxlen=kept)

    def __len__(self) -> int:
        return len(self._plans)

    def __bool__(self) -> bool:
        return bool(self._plans)

    def __iter__(self):
        return iter(self._plans)

    @property
    def last(self) -> Plan | None:
        """The last plan kept, None before the first good solve."""
        plans = self._plans
        return plans[-1] if plans else None

    def add(self, plan: Plan) -> None:
        """Keep ``plan``; a plan of the same (or an earlier) tick as the last one replaces it."""
        plans = self._plans
        if plans and plans[-1].tick >= plan.tick:     # solved again
            plans.pop()
        plans.append(plan)

    def clear(self) -> None:
        """Forget every plan (a restart)."""
        self._plans.clear()

    def predicted_state(self, tick: int) -> np.ndarray | None:
        """
        Return the state at sample ``tick`` predicted by the last plan (open loop).

        Beyond the last window the last planned state is integrated with zero jerk.

        :return: (3, 2) state, or None before the first solve.
        :raises TickError: If ``tick`` is before the last plan's sample.
        """
        last = self.last
        if last is None:
            return None
        i = int(tick) - last.tick
        if i < 0:
            raise TickError(f'sample {last.tick + i} is before the last solved sample '
                            f'{last.tick}')
        if i <= self.N:
            return last.com[i].copy()
        return integrate(last.com[self.N], _ZERO_JERK, (i - self.N) * self.T)

    def plan_at(self, t: float) -> Plan | None:
        """Return the plan in force at time ``t`` [s]: the newest one starting at or before t."""
        plans = self._plans
        if not plans:
            return None
        T = self.T
        for plan in reversed(plans):
            if plan.tick * T <= t + 1e-9:
                return plan
        return plans[0]

    def state_at(self, t: float) -> np.ndarray | None:
        """
        Return the state at time ``t`` [s] on the plan in force then (piecewise-constant jerk).

        Before the oldest plan's first sample its first jerk is used backwards; beyond a
        plan's window, zero jerk.

        :return: (3, 2) state, or None before the first solve.
        """
        last = self.plan_at(t)
        if last is None:
            return None
        u = t / self.T - last.tick          # position in that plan [samples]
        j = int(min(max(math.floor(u), 0), self.N))
        jerk = last.jerk[j] if j < self.N else _ZERO_JERK
        return integrate(last.com[j], jerk, (u - j) * self.T)

    def advance_state(self, state, t0: float, t1: float) -> np.ndarray:
        """
        Integrate a state from ``t0`` to ``t1`` [s] along the jerk commanded meanwhile.

        The interval is split at the samples (piecewise-constant jerk, exact for the LIPM);
        each piece takes the jerk of the plan in force then (:meth:`plan_at`); beyond a
        plan's window the jerk is its last sample's, zero without a plan. ``t1 < t0``
        integrates backwards.
        """
        state = np.asarray(state, dtype=float)
        if not self._plans or t1 == t0:
            return integrate(state, _ZERO_JERK, t1 - t0)
        T = self.T
        lo, hi = sorted((t0, t1))
        cuts = [lo] + [k * T for k in range(int(math.floor(lo / T)) + 1,
                                            int(math.ceil(hi / T)))] + [hi]
        if t1 < t0:
            cuts = cuts[::-1]
        for a, b in zip(cuts[:-1], cuts[1:]):
            mid = 0.5 * (a + b)
            plan = self.plan_at(mid)
            j = int(min(max(math.floor(mid / T) - plan.tick, 0), self.N - 1))
            state = integrate(state, plan.jerk[j], b - a)
        return state


__all__ = ['PlanHistory', 'PLANS_KEPT']
