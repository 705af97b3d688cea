# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The walking timeline in MPC samples: typed phases, headings, landing and replanning.

Time is kept in integer samples of the MPC period T (durations are validated as multiples of
T with :func:`~walking_mpc.params.ticks_of`), so phases are exact and never depend on float
rounding. A timeline step's double support runs from its touch-down for ``ds_ticks``, then its
single support for ``ss_ticks``:

    touchdown_{i+1} = touchdown_i + ds_i + ss_i    (i >= 1).

The initial foot (step 0, ``initial``) was on the ground before the timeline began: it has no
touch-down time. Its ``touchdown`` is a placeholder, :data:`INITIAL_TOUCHDOWN_LEAD` sample
before the touch-down of step 1 (the start of the initial double support), that only keeps the
touch-downs increasing; reports give no touch-down time for it.

When the robot starts walking again from the open-ended standing double support (see
:meth:`Timeline.restart_double_support`), the last step's double support is extended to end
``initial ds`` after now and its sample counter j restarts at ``ds_start``, so the standing
double support becomes the initial double support; everyone reading ``touchdown`` and
``ds_ticks`` still finds its end (lift-off of the next swing) at touchdown + ds_ticks.

The timeline owns its invariants; every mutation goes through a method that checks them and
draws a new :attr:`Timeline.version`:

* sides alternate; landed steps form a prefix, and a landed step's pose never changes;
* touch-downs increase, each step i >= 2 touching down when the single support of step i-1
  ends; a restarted double support starts within its step's double support;
* only step 0 is ``initial``, its touch-down the placeholder above.

Replanning (:meth:`Timeline.apply_plan`) never changes landed steps nor steps locked by being
closer than ``lock_ticks`` to their touch-down; it validates the new timeline on a copy, so a
refused plan leaves the timeline unchanged.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace
from enum import IntEnum
from typing import NamedTuple, Sequence

import numpy as np

from ..exceptions import PlanError
from ..geometry import wrap_angle
from ..params import GaitParams, ticks_of
from .plan import (check_step_pair, Footstep, FootstepPlan, MAX_RELATIVE_YAW, SIDES,
                   validate_plan)

MATCH_TOLERANCE = 1e-3       # [m] a plan step matches a timeline step closer than this
YAW_TOLERANCE = 1e-2         # [rad] and with a yaw difference below this
INITIAL_TOUCHDOWN_LEAD = 1   # [samples] placeholder touch-down of step 0 before step 1's

_versions = itertools.count(1)   # one sequence for every timeline: a version names a content


class Support(IntEnum):
    """Kind of support of a sample: one foot, or both feet (double support)."""

    SINGLE = 0
    DOUBLE = 1


class Phase(NamedTuple):
    """
    Phase of a sample.

    ``support`` SINGLE on step a = b, or DOUBLE from step a to step b; ``j`` the index of the
    sample inside the double support and ``n`` its length (n = 0 for the open-ended standing
    double support; j = n = 0 in single support).
    """

    support: Support
    a: int
    b: int
    j: int
    n: int

    @property
    def standing(self) -> bool:
        """Tell whether the sample is in an open-ended (standing) double support."""
        return self.support == Support.DOUBLE and self.n == 0


_SINGLE, _DOUBLE = Support.SINGLE, Support.DOUBLE
_STANDING_ON_FEET = Phase(Support.DOUBLE, 0, 1, 0, 0)


def _frozen(values, shape: tuple, name: str) -> np.ndarray:
    a = np.array(values, dtype=float)
    if a.shape != shape or not all(map(math.isfinite, a)):
        raise PlanError(f'timeline step {name} must be {shape[0]} finite numbers, got {values!r}',
                        None, 'finite')
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class TimelineStep:
    """
    A step of the timeline: reference pose, actual (adapted) position and touch-down tick.

    Immutable (the arrays are read-only): a :class:`Timeline` changes a step by replacing it.
    """

    side: str
    ref: np.ndarray                 # (3,) x, y, yaw reference [m, m, rad]
    actual: np.ndarray              # (2,) adapted x, y [m]; equals ref until adapted
    touchdown: int                  # tick of touch-down (start of its double support)
    ds_ticks: int                   # double support length [samples]
    ss_ticks: int                   # single support length [samples]
    landed: bool = False
    ds_start: int | None = None     # tick j = 0 of a restarted double support; None = touchdown
    initial: bool = False           # on the ground before the timeline: no touch-down time

    def __post_init__(self):
        object.__setattr__(self, 'ref', _frozen(self.ref, (3,), 'ref'))
        object.__setattr__(self, 'actual', _frozen(self.actual, (2,), 'actual'))

    def _with(self, **changes) -> 'TimelineStep':
        """Return a copy with ``changes`` (values already checked: the timeline's fast path)."""
        new = object.__new__(TimelineStep)
        new.__dict__.update(self.__dict__)
        new.__dict__.update(changes)
        return new

    @classmethod
    def from_footstep(cls, step: Footstep, touchdown: int, T: float, landed: bool = False,
                      initial: bool = False) -> 'TimelineStep':
        """
        Build the timeline step of a footstep touching down at tick ``touchdown``.

        :param step: The footstep (its durations are multiples of T, see :func:`validate_plan`;
            a last step's single support, which is not validated, is rounded).
        :param touchdown: Touch-down tick.
        :param T: MPC period [s].
        :param landed: Whether it is on the ground already.
        :param initial: Whether it was on the ground before the timeline (step 0).
        :return: The step, ``actual`` at the reference position.
        """
        return cls(side=step.side, ref=(step.x, step.y, step.yaw), actual=(step.x, step.y),
                   touchdown=int(touchdown), ds_ticks=_ticks(step.ds_duration, T),
                   ss_ticks=_ticks(step.ss_duration, T), landed=landed, initial=initial)

    @property
    def yaw(self) -> float:
        """Sole yaw [rad]."""
        return float(self.ref[2])

    @property
    def ds_begin(self) -> int:
        """Tick of sample j = 0 of this step's double support (``ds_start`` or ``touchdown``)."""
        return self.touchdown if self.ds_start is None else self.ds_start

    @property
    def ds_end(self) -> int:
        """First tick after this step's double support: touchdown + ds_ticks."""
        return self.touchdown + self.ds_ticks

    @property
    def next_touchdown(self) -> int:
        """Touch-down tick of the step after this one: touchdown + ds_ticks + ss_ticks."""
        return self.touchdown + self.ds_ticks + self.ss_ticks

    def footstep(self, use_actual: bool = True) -> Footstep:
        """Return this step as a :class:`Footstep` (actual or reference position)."""
        p = self.actual if use_actual else self.ref[:2]
        return Footstep(self.side, float(p[0]), float(p[1]), self.yaw)


class Timeline:
    """
    The walking timeline in MPC samples: past, current and future steps.

    ``steps`` is a read-only sequence; the mutation methods (:meth:`land`,
    :meth:`set_adapted`, :meth:`replace_future`, :meth:`restart_double_support`,
    :meth:`apply_plan`) keep the invariants of the module docstring and draw a new
    ``version`` when they change a step (not when every value stays). Versions come from one
    process-wide sequence, so equal versions mean equal contents (a :meth:`copy` keeps its
    original's version until either changes). Ticks are integers k, time t = k * T.
    """

    def __init__(self, sampling_period: float, steps: Sequence[TimelineStep] = (),
                 gait: GaitParams | None = None):
        """
        Create a timeline of given steps.

        :param sampling_period: MPC period T [s].
        :param steps: The steps (checked against the invariants).
        :param gait: Gait parameters kept for replanning (default ``GaitParams()``).
        :raises PlanError: If the steps break an invariant (rule ``timeline``).
        """
        self.sampling_period = float(sampling_period)
        self.gait = gait if gait is not None else GaitParams()
        steps = tuple(steps)
        _check_steps(steps, 0)
        self._steps = steps
        self.version = next(_versions)

    @property
    def steps(self) -> tuple[TimelineStep, ...]:
        """The steps, in touch-down order (read-only: change them with the methods)."""
        return self._steps

    def _commit(self, steps: tuple, first: int) -> None:
        """Adopt ``steps``, changed from index ``first`` on, after checking the invariants."""
        _check_steps(steps, first)
        old = self._steps
        if len(steps) == len(old) and all(map(_same, steps[first:], old[first:])):
            return          # the same content: the version stays
        self._steps = steps
        self.version = next(_versions)

    @classmethod
    def from_plan(cls, plan: FootstepPlan, sampling_period: float,
                  gait: GaitParams | None = None) -> 'Timeline':
        """
        Timeline of a validated plan; steps 0 and 1 are landed at the plan start.

        :param plan: A plan that passed :func:`validate_plan`.
        :param sampling_period: MPC period T [s].
        :param gait: Gait parameters kept for replanning (default ``GaitParams()``).
        :return: The timeline; step 1 touches down at tick ``start_time / T``, step 0 (the
            ``initial`` foot) at the placeholder :data:`INITIAL_TOUCHDOWN_LEAD` before.
        """
        T = sampling_period
        td = plan.touchdown_times()
        start = _ticks(td[1], T)
        steps = [TimelineStep.from_footstep(plan.steps[0], start - INITIAL_TOUCHDOWN_LEAD, T,
                                            landed=True, initial=True)]
        for i, s in enumerate(plan.steps[1:], start=1):
            steps.append(TimelineStep.from_footstep(s, _ticks(td[i], T), T, landed=i == 1))
        return cls(T, steps, gait)

    def copy(self) -> 'Timeline':
        """Return an independent timeline of the same steps (and version)."""
        new = Timeline.__new__(Timeline)
        new.__dict__.update(self.__dict__)
        return new

    # ------------------------------------------------------------------ reading
    def phase_at(self, tick: int) -> Phase:
        """Return the :class:`Phase` of sample ``tick`` (``phases(tick, 1)[0]``)."""
        return self.phases(tick, 1)[0]

    def phases(self, tick0: int, n: int) -> list[Phase]:
        """
        Return the phases of samples tick0 .. tick0 + n - 1 (see :class:`Phase`).

        Before step 1's touch-down the robot stands on steps 0 and 1; after the last step's
        double support it stands between the last two steps (n = 0). One binary search, then
        the step index only moves forward (the window builder's hot path).
        """
        steps = self._steps
        last = len(steps) - 1
        i = self._last_touchdown(tick0)
        out = []
        new, single, double = tuple.__new__, _SINGLE, _DOUBLE    # Phase(...) without a frame
        for tick in range(tick0, tick0 + n):
            while i < last and steps[i + 1].touchdown <= tick:
                i += 1
            if i <= 0:
                out.append(_STANDING_ON_FEET)
                continue
            s = steps[i]
            begin = s.ds_begin
            end = s.touchdown + s.ds_ticks
            if tick < begin:
                out.append(new(Phase, (double, i - 1, i, 0, 0)))
            elif tick < end:
                out.append(new(Phase, (double, i - 1, i, tick - begin, end - begin)))
            elif i == last:
                out.append(new(Phase, (double, i - 1, i, 0, 0)))
            else:
                out.append(new(Phase, (single, i, i, 0, 0)))
        return out

    def _last_touchdown(self, tick: int) -> int:
        """Index of the last step with touchdown <= tick (0 if none after step 0)."""
        steps = self._steps
        lo, hi = 1, len(steps) - 1
        if hi < 1 or steps[1].touchdown > tick:
            return 0
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if steps[mid].touchdown <= tick:
                lo = mid
            else:
                hi = mid - 1
        return lo

    def standing(self, tick: int) -> bool:
        """Tell whether ``tick`` is in the open-ended double support after the last step."""
        return self.phase_at(tick).standing

    def end_tick(self) -> int:
        """Tick at which the last step's double support ends (walking is over)."""
        return self._steps[-1].ds_end

    def last_landed(self, tick: int) -> int:
        """Index of the last step on the ground at ``tick`` (landed flag or touchdown <= tick)."""
        steps = self._steps
        lo, hi = 1, len(steps) - 1          # landed steps form a prefix: binary search
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if steps[mid].landed:
                lo = mid
            else:
                hi = mid - 1
        return max(lo, self._last_touchdown(tick), 1)

    def swing_target(self, tick: int) -> int | None:
        """Index of the first step with touchdown > ``tick`` (the swing foot's goal), or None."""
        i = self.last_landed(tick) + 1
        return i if i < len(self._steps) else None

    def headings(self, tick0: int, n: int) -> np.ndarray:
        """
        Robot headings [rad] at ticks tick0 .. tick0 + n - 1: yaw of the mid-feet frame.

        The heading h_i = yaw_{i-1} + wrap(yaw_i - yaw_{i-1}) / 2 of the pair of step i is
        reached at the start of its double support and interpolated linearly to h_{i+1};
        constant before step 1 and after the last step. Not wrapped: it turns continuously.
        """
        steps = self._steps
        out = np.empty(n)
        if len(steps) < 2:
            out[:] = steps[0].yaw if steps else 0.0
            return out
        last = len(steps) - 1

        def h(i):
            return steps[i - 1].yaw + wrap_angle(steps[i].yaw - steps[i - 1].yaw) / 2.0

        i = self._last_touchdown(tick0)
        for j, tick in enumerate(range(tick0, tick0 + n)):
            while i < last and steps[i + 1].touchdown <= tick:
                i += 1
            if i <= 0:
                out[j] = h(1)
                continue
            if i == last:
                out[j] = h(i)
                continue
            begin, end = steps[i].ds_begin, steps[i + 1].touchdown
            if tick <= begin or end <= begin:
                out[j] = h(i)
            else:
                out[j] = h(i) + (tick - begin) / (end - begin) * wrap_angle(h(i + 1) - h(i))
        return out

    # ------------------------------------------------------------------ mutations
    def land(self, tick: int) -> list[int]:
        """
        Mark the steps with touchdown <= ``tick`` as landed (their position is then frozen).

        :return: Indices of the steps landed by this call.
        """
        steps = self._steps
        # landed steps form a prefix: land from the first step not landed to the last one
        # touched down (every step of the gap of skipped ticks)
        lo, hi = 0, len(steps)
        while lo < hi:
            mid = (lo + hi) // 2
            if steps[mid].landed:
                lo = mid + 1
            else:
                hi = mid
        newly = []
        for j in range(lo, len(steps)):
            if steps[j].touchdown > tick:
                break
            newly.append(j)
        if newly:
            new = list(steps)
            for j in newly:
                new[j] = steps[j]._with(landed=True)
            self._commit(tuple(new), newly[0])
        return newly

    def set_adapted(self, index: int, xy) -> None:
        """
        Move step ``index`` to its adapted position F_i = F_i^ref + S dV_i of (8).

        :param index: A step not landed yet.
        :param xy: (2,) adapted position [m].
        :raises PlanError: If the step has landed (rule ``landed``) or ``xy`` is not two
            finite numbers (rule ``finite``).
        """
        s = self._steps[index]
        if s.landed:
            raise PlanError(f'timeline step {index} has landed: its position is frozen',
                            index, 'landed')
        xy = _frozen(xy, (2,), 'actual')
        if xy[0] == s.actual[0] and xy[1] == s.actual[1]:
            return
        steps = self._steps
        self._steps = steps[:index] + (s._with(actual=xy),) + steps[index + 1:]
        self.version = next(_versions)

    def retime(self, index: int, ss_ticks: int) -> None:
        """
        Give step ``index`` a single support of ``ss_ticks``: every later touch-down shifts.

        Step timing adaptation (``mpc.step_timing``): shortening the single support of the
        stance step ``index`` makes the swing foot (step ``index + 1``) land sooner, and every
        later step with it (the invariant touchdown_{i+1} = touchdown_i + ds_i + ss_i holds).

        :param index: A step whose successor has not landed.
        :param ss_ticks: New single support length [samples], >= 0.
        :raises PlanError: If step ``index + 1`` has landed or does not exist, or ss_ticks < 0
            (rule ``timeline``); the timeline is then unchanged.
        """
        steps = self._steps
        if not 1 <= index < len(steps) - 1 or steps[index + 1].landed:
            raise PlanError(f'cannot retime step {index}: its successor has landed or does '
                            'not exist', index, 'timeline')
        if int(ss_ticks) < 0:
            raise PlanError(f'single support of {ss_ticks} samples', index, 'timeline')
        delta = int(ss_ticks) - steps[index].ss_ticks
        if delta == 0:
            return
        new = list(steps[:index]) + [steps[index]._with(ss_ticks=int(ss_ticks))]
        for s in steps[index + 1:]:
            new.append(s._with(touchdown=s.touchdown + delta,
                               ds_start=None if s.ds_start is None else s.ds_start + delta))
        self._commit(tuple(new), index)

    def replace_future(self, keep: int, footsteps: Sequence[Footstep]) -> int:
        """
        Keep steps 0 .. ``keep`` and put ``footsteps`` after them.

        Each new step touches down when the single support of the one before ends.

        :param keep: Index of the last kept step; every landed step must be kept.
        :param footsteps: The new steps (their durations, multiples of T, give the timing).
        :return: Index of the first new step (``keep + 1``).
        :raises PlanError: If a landed step would be dropped (rule ``landed``) or the new steps
            break an invariant (rule ``timeline``); the timeline is then unchanged.
        """
        steps = self._steps
        if not 0 <= keep < len(steps):
            raise PlanError(f'cannot keep steps up to {keep} of {len(steps)}', keep, 'timeline')
        if keep + 1 < len(steps) and steps[keep + 1].landed:
            raise PlanError(f'timeline step {keep + 1} has landed and cannot be replaced',
                            keep + 1, 'landed')
        T = self.sampling_period
        new = list(steps[:keep + 1])
        for f in footsteps:
            new.append(TimelineStep.from_footstep(f, new[-1].next_touchdown, T))
        self._commit(tuple(new), keep + 1)
        return keep + 1

    def restart_double_support(self, tick: int, ds_ticks: int, ss_ticks: int) -> None:
        """
        Turn the standing double support into an initial double support starting at ``tick``.

        The last step's double support is extended to end at tick + ``ds_ticks`` (its sample
        counter restarts at ``tick``: phase_at gives j = 0 .. ds_ticks - 1 of n = ds_ticks),
        followed by ``ss_ticks`` of single support; steps appended after it touch down at
        tick + ds_ticks + ss_ticks. Before ``tick`` the robot still stands (n = 0).

        :param tick: First tick of the initial double support (>= the last touch-down unless
            the plan has not started yet, then step 1's touch-down moves to ``tick``).
        :param ds_ticks: Initial double support length [samples].
        :param ss_ticks: Following single support length [samples].
        :raises PlanError: If ``tick`` is before the last touch-down of a walk that has
            started (rule ``time``).
        """
        steps = list(self._steps)
        last = steps[-1]
        first = len(steps) - 1
        if tick < last.touchdown:       # the plan had not started: start it now
            if len(steps) != 2:
                raise PlanError(f'cannot restart the double support at tick {tick}, before '
                                f'the touch-down {last.touchdown} of the last step', None,
                                'time')
            last = replace(last, touchdown=tick)
            steps[0] = replace(steps[0], touchdown=tick - INITIAL_TOUCHDOWN_LEAD)
            first = 0
        steps[-1] = replace(last, ds_start=None if tick == last.touchdown else tick,
                            ds_ticks=tick + ds_ticks - last.touchdown, ss_ticks=ss_ticks)
        self._commit(tuple(steps), first)

    def apply_plan(self, plan: FootstepPlan, tick: int, lock_ticks: int = 0,
                   gait: GaitParams | None = None,
                   max_relative_yaw: float = MAX_RELATIVE_YAW) -> None:
        """
        Replace the future of the timeline by a plan, or refuse it and change nothing.

        The plan's steps 0 and 1 name the feet it starts from and must match (same sides,
        positions within 1 mm, yaws within 0.01 rad) two successive timeline steps k-1, k that
        are on the ground or otherwise kept; its steps 2.. replace every timeline step after k.
        Landed steps and steps touching down at or before ``tick + lock_ticks`` are kept, so
        k must be at least the last kept step. The first new step must alternate with and lie
        in the safety zone of step k (its actual position).

        When standing (open-ended double support), k is the last step and the plan starts a
        fresh walk: the standing double support becomes the plan's initial double support
        (step 1's ``ds_duration``) from tick + start_time / T (start_time is an offset from now
        here), then the plan's steps follow. When walking, the kept steps keep their timing
        and the plan's durations apply from its step 2 on; ``start_time`` is ignored.

        :param plan: The new plan (validated here with :func:`validate_plan`).
        :param tick: Current tick.
        :param lock_ticks: Steps touching down within this many ticks are kept.
        :param gait: Gait parameters (default: the timeline's).
        :param max_relative_yaw: Largest yaw change between successive steps [rad].
        :raises PlanError: Naming the plan step and rule (``connect``, ``locked``, ``time``
            and the rules of :func:`validate_plan`); the timeline is then unchanged.
        """
        gait = gait if gait is not None else self.gait
        T = self.sampling_period
        validate_plan(plan, gait, T, max_relative_yaw)
        steps = self._steps
        if len(steps) < 2:
            raise PlanError('the timeline has no feet on the ground to connect to', None,
                            'connect')
        # no future touch-down: the robot is in its final double support (counted or open
        # ended); a plan then starts a fresh walk with a full initial double support, never a
        # single support one tick away (the CoM could not reach the foot in time)
        standing = self.swing_target(tick) is None
        landed = self.last_landed(tick)
        kept = max([landed] + [i for i, s in enumerate(steps) if s.touchdown <= tick + lock_ticks])
        candidates = [len(steps) - 1] if standing else range(1, len(steps))
        match = [k for k in candidates if _matches(steps[k - 1], plan.steps[0])
                 and _matches(steps[k], plan.steps[1])]
        if not match:
            feet = ', '.join(f'{s.side} ({s.actual[0]:.3f}, {s.actual[1]:.3f})'
                             for s in steps[landed - 1:landed + 1])
            raise PlanError('step 0: the plan does not connect to the current feet: its steps '
                            f'0 and 1 must match {feet} within 1 mm, in this order', 0,
                            'connect')
        k = match[-1]
        if k < kept:
            raise PlanError(f'step 2: the plan would replace timeline step {k + 1}, which is '
                            f'landed or locked (touches down within {lock_ticks} ticks)', 2,
                            'locked')
        if len(plan.steps) > 2:
            s = steps[k]
            check_step_pair(s.side, s.actual, s.yaw, plan.steps[2], 2, gait, max_relative_yaw,
                            prev_name=f'the current foot (timeline step {k})')
        start = _ticks(plan.start_time, T)
        if standing and start < 0:
            raise PlanError(f'plan start time {plan.start_time} is in the past (a fresh walk '
                            'starts at tick + start_time / T)', None, 'time')
        new = self.copy()
        if standing:            # k is the last step
            new.restart_double_support(tick + start, _ticks(plan.steps[1].ds_duration, T),
                                       _ticks(plan.steps[1].ss_duration, T))
        new.replace_future(k, plan.steps[2:])
        self._steps, self.version = new._steps, new.version


def _matches(ts: TimelineStep, fs: Footstep) -> bool:
    """Tell whether a plan step names a timeline step (side, position within 1 mm, yaw)."""
    return (ts.side == fs.side
            and float(np.hypot(*(ts.actual - fs.position))) <= MATCH_TOLERANCE
            and abs(wrap_angle(ts.yaw - fs.yaw)) <= YAW_TOLERANCE)


def _same(a: TimelineStep, b: TimelineStep) -> bool:
    """Tell whether two timeline steps hold the same values."""
    return (a.side == b.side and a.touchdown == b.touchdown and a.ds_ticks == b.ds_ticks
            and a.ss_ticks == b.ss_ticks and a.landed == b.landed and a.ds_start == b.ds_start
            and a.initial == b.initial and np.array_equal(a.ref, b.ref)
            and np.array_equal(a.actual, b.actual))


def _ticks(t: float, T: float) -> int:
    """Count the samples in a time [s] that :func:`validate_plan` checked (else round it)."""
    k = ticks_of(t, T)
    return k if k is not None else int(round(t / T))


def _check_steps(steps: tuple, first: int) -> None:
    """
    Check the invariants of the module docstring for steps ``first`` .. (against the one before).

    :raises PlanError: Rule ``timeline``, naming the first step that breaks one.
    """
    for i in range(first, len(steps)):
        s = steps[i]

        def broken(rule: str):
            return PlanError(f'timeline step {i}: {rule}', i, 'timeline')
        if not isinstance(s, TimelineStep):
            raise broken('not a TimelineStep')
        if s.side not in SIDES:
            raise broken(f'side {s.side!r} is not left or right')
        if s.ds_ticks < 0 or s.ss_ticks < 0:
            raise broken('negative support length')
        if s.ds_start is not None and not s.touchdown <= s.ds_start <= s.ds_end:
            raise broken('restarted double support outside the double support')
        if s.initial and i != 0:
            raise broken('only step 0 can be the initial foot')
        if i == 0:
            continue
        prev = steps[i - 1]
        if s.side == prev.side:
            raise broken('sides do not alternate')
        if s.landed and not prev.landed:
            raise broken('landed after a step that has not landed')
        if s.touchdown <= prev.touchdown:
            raise broken('touch-down not after the previous one')
        if i >= 2 and s.touchdown != prev.next_touchdown:
            raise broken(f'touch-down {s.touchdown} is not the end {prev.next_touchdown} of '
                         'the previous single support')
        if prev.initial and prev.touchdown != s.touchdown - INITIAL_TOUCHDOWN_LEAD:
            raise broken('the initial foot has not the placeholder touch-down')


__all__ = ['Support', 'Phase', 'TimelineStep', 'Timeline', 'MATCH_TOLERANCE', 'YAW_TOLERANCE',
           'INITIAL_TOUCHDOWN_LEAD']
