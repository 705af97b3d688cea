"""
Footsteps, footstep plans and the walking timeline.

A footstep is the pose (x, y, yaw) of a sole frame in the world frame; its origin is the
"point of interest" of the ZMP constraints (the ankle projection, Section VI), its yaw gives the
rotation R_i of (7). Steps alternate sides. Step 0 and step 1 are the feet on the ground when a
plan starts (both fixed). Step i >= 1 touches down at ``touchdown`` (start of the double support
from step i-1 to step i, of ``ds_duration``), then is the single support for ``ss_duration``
while the other foot swings to step i+1. After the last step lands the robot stands in double
support between the last two steps, ZMP reference at their midpoint.

Safety zone (13): step i+1 must satisfy lo <= R_i^T (F_{i+1} - F_i) <= hi, the box d_f around
the nominal offset O_L = (offset_x, +-step_width) in the frame of step i (see
:func:`safety_zone_box`).

Time is kept in integer samples of the MPC period T (durations are validated as multiples of
T), so phases are exact and never depend on float rounding. A timeline step's double support
runs from its touch-down for ``ds_ticks``, then its single support for ``ss_ticks``:

    touchdown_{i+1} = touchdown_i + ds_i + ss_i.

When the robot starts walking again from the open-ended standing double support (see
:meth:`Timeline.restart_double_support`), the last step's double support is extended to end
``initial ds`` after now and its sample counter j restarts at ``ds_start``, so the standing
double support becomes the initial double support; everyone reading ``touchdown`` and
``ds_ticks`` still finds its end (lift-off of the next swing) at touchdown + ds_ticks.

Replanning (:meth:`Timeline.apply_plan`) never changes landed steps nor steps locked by being
closer than ``lock_ticks`` to their touch-down; it validates the new timeline on a copy, so a
refused plan leaves the timeline unchanged.
"""
from __future__ import annotations

import json
import math
import numbers
from dataclasses import dataclass, field, replace

import numpy as np
import yaml

from .exceptions import PlanError
from .params import GaitParams

SIDES = ('left', 'right')


@dataclass(frozen=True)
class Footstep:
    """One footstep: side, sole pose in the world frame and timing."""

    side: str                 # 'left' | 'right'
    x: float                  # [m] sole origin (ankle projection), world frame
    y: float                  # [m]
    yaw: float = 0.0          # [rad] sole orientation about z
    ds_duration: float = 0.2  # [s] double support that starts when this step touches down
    ss_duration: float = 0.4  # [s] single support on this step after its double support

    @property
    def position(self) -> np.ndarray:
        """(2,) sole position [m]."""
        return np.array([self.x, self.y])

    def rotation(self) -> np.ndarray:
        """(2, 2) rotation R_i of the sole frame, eq. (7)."""
        return rotation(self.yaw)


def rotation(yaw: float) -> np.ndarray:
    """(2, 2) planar rotation matrix of angle ``yaw`` [rad]."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def wrap_angle(a: float) -> float:
    """Wrap an angle to [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


@dataclass(frozen=True)
class FootstepPlan:
    """
    A validated footstep sequence.

    ``steps[0]`` and ``steps[1]`` are the feet on the ground at ``start_time``, when the double
    support towards ``steps[1]`` begins (the double support of ``steps[1]``).
    """

    steps: tuple
    start_time: float = 0.0   # [s] touch-down time of steps[1]
    frame_id: str = 'world'

    def touchdown_times(self) -> np.ndarray:
        """(len(steps),) touch-down time [s] of each step; step 0 is -inf (already down)."""
        t = np.empty(len(self.steps))
        t[0] = -np.inf
        t[1] = self.start_time
        for i in range(2, len(self.steps)):
            prev = self.steps[i - 1]
            t[i] = t[i - 1] + prev.ds_duration + prev.ss_duration
        return t


def safety_zone_box(gait: GaitParams, side_prev: str) -> tuple[np.ndarray, np.ndarray]:
    """
    Box lo <= R_i^T (F_{i+1} - F_i) <= hi of the safety zone (13) for the step after ``side_prev``.

    D_f is the box [[-1, 0], [0, -1], [1, 0], [0, 1]] around O_L; O_L = (offset_x, -width) after
    a left foot and (offset_x, +width) after a right foot (mirrored); d_f = (front, outer, back,
    inner), "outer" pointing away from the previous foot.

    :return: lo (2,), hi (2,) in the frame of the previous foot [m].
    """
    front, outer, back, inner = gait.safety_zone
    sign = -1.0 if side_prev == 'left' else 1.0
    o = np.array([gait.safety_offset_x, sign * gait.step_width])
    if sign < 0:   # next foot is to the right (-y): outer is more negative y
        lo = o + np.array([-back, -outer])
        hi = o + np.array([front, inner])
    else:
        lo = o + np.array([-back, -inner])
        hi = o + np.array([front, outer])
    return lo, hi


MATCH_TOLERANCE = 1e-3   # [m] a plan step matches a timeline step closer than this
YAW_TOLERANCE = 1e-2     # [rad] and with a yaw difference below this


def _is_number(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)


def _is_multiple(v: float, T: float) -> bool:
    return abs(v / T - round(v / T)) <= 1e-6


def check_step_pair(prev_side: str, prev_position: np.ndarray, prev_yaw: float, step: Footstep,
                    index: int, gait: GaitParams,
                    max_relative_yaw: float = math.radians(30.0), prev_name: str = '') -> None:
    """
    Check that ``step`` may follow a foot: it alternates, is reachable (13), and turns little.

    :param prev_side: Side of the previous foot.
    :param prev_position: (2,) previous foot position, world frame [m].
    :param prev_yaw: Previous foot yaw [rad].
    :param step: The next step.
    :param index: Index reported in the error.
    :param gait: Gait parameters (safety zone).
    :param max_relative_yaw: Largest yaw change [rad].
    :param prev_name: How the previous foot is named in messages (default ``step index-1``).
    :raises PlanError: Rules ``alternate``, ``reach`` or ``yaw``.
    """
    prev = prev_name or f'step {index - 1}'
    if step.side == prev_side:
        raise PlanError(f'step {index}: side {step.side} repeats the side of {prev} '
                        '(sides must alternate)', index, 'alternate')
    rel = rotation(prev_yaw).T @ (step.position - np.asarray(prev_position, dtype=float))
    lo, hi = safety_zone_box(gait, prev_side)
    if np.any(rel < lo - 1e-9) or np.any(rel > hi + 1e-9):
        raise PlanError(f'step {index}: relative position ({rel[0]:.3f}, {rel[1]:.3f}) m is '
                        f'outside the safety zone of {prev} (x in [{lo[0]:.3f}, {hi[0]:.3f}], '
                        f'y in [{lo[1]:.3f}, {hi[1]:.3f}])', index, 'reach')
    dyaw = abs(wrap_angle(step.yaw - prev_yaw))
    if dyaw > max_relative_yaw + 1e-9:
        raise PlanError(f'step {index}: yaw change {math.degrees(dyaw):.1f} deg from {prev} '
                        f'exceeds {math.degrees(max_relative_yaw):.0f} deg', index, 'yaw')


def validate_plan(plan: FootstepPlan, gait: GaitParams, sampling_period: float,
                  max_relative_yaw: float = math.radians(30.0)) -> None:
    """
    Check every rule of a footstep plan.

    Rules (the ``rule`` attribute of the error): ``frame`` the plan's frame equals
    ``gait.frame_id``; ``length`` at least two steps; ``type`` steps are Footsteps; ``finite``
    finite numbers; ``side`` known sides; ``alternate`` sides alternate; ``time`` start time
    and durations are >= 0 multiples of T and every step but the last lasts at least T (the
    touch-down times increase; the last step's double support counts, its single support does
    not); ``reach`` each step inside the safety zone (13) of its predecessor; ``yaw`` relative
    yaw between successive steps at most ``max_relative_yaw`` (the theta_max = 0.85 heuristic of
    Section III-B.1 holds up to 30 deg).

    :param plan: The plan.
    :param gait: Gait parameters (safety zone, frame).
    :param sampling_period: MPC period T [s].
    :param max_relative_yaw: Largest yaw change between successive steps [rad].
    :raises PlanError: Naming the first step (``step``, None for the whole plan) and rule broken.
    """
    if not isinstance(plan, FootstepPlan) or not isinstance(plan.steps, (tuple, list)):
        raise PlanError('a plan is a FootstepPlan with a sequence of steps', None,
                        'structure')
    steps = plan.steps
    T = sampling_period
    if plan.frame_id != gait.frame_id:
        raise PlanError(f'plan frame {plan.frame_id!r} is not the world frame '
                        f'{gait.frame_id!r}', None, 'frame')
    if not _is_number(plan.start_time):
        raise PlanError(f'plan start time {plan.start_time} is not finite', None, 'finite')
    if plan.start_time < 0:
        raise PlanError(f'plan start time {plan.start_time} is negative (it counts from now)',
                        None, 'time')
    if not _is_multiple(plan.start_time, T):
        raise PlanError(f'plan start time {plan.start_time} is not a multiple of the sampling '
                        f'period {T}', None, 'time')
    if len(steps) < 2:
        raise PlanError(f'a plan needs at least the two feet on the ground, got {len(steps)} '
                        'step(s)', None, 'length')
    for i, s in enumerate(steps):
        if not isinstance(s, Footstep):
            raise PlanError(f'step {i} is not a Footstep', i, 'type')
        values = (s.x, s.y, s.yaw, s.ds_duration, s.ss_duration)
        if not all(_is_number(v) for v in values):
            raise PlanError(f'step {i}: non-finite number in {values}', i, 'finite')
        if s.side not in SIDES:
            raise PlanError(f'step {i}: side {s.side!r} is not left or right', i, 'side')
        if i >= 1:
            names = ('ds_duration', 'ss_duration') if i < len(steps) - 1 else ('ds_duration',)
            for name in names:
                v = getattr(s, name)
                if v < 0:
                    raise PlanError(f'step {i}: {name} = {v} is negative (times must '
                                    'increase)', i, 'time')
                if not _is_multiple(v, T):
                    raise PlanError(f'step {i}: {name} = {v} is not a multiple of the '
                                    f'sampling period {T}', i, 'time')
            if i < len(steps) - 1 and s.ds_duration + s.ss_duration < T - 1e-9:
                raise PlanError(f'step {i}: zero step duration, step {i + 1} would touch down '
                                'at the same time (times must increase)', i, 'time')
        if i > 0:
            prev = steps[i - 1]
            check_step_pair(prev.side, prev.position, prev.yaw, s, i, gait, max_relative_yaw)


def plan_from_dict(data: dict, gait: GaitParams) -> FootstepPlan:
    """
    Build a plan from ``{'start_time': s, 'frame_id': f, 'steps': [{side, x, y, yaw, ...}]}``.

    Missing durations take the gait defaults (``ds_duration`` of step 1, the double support
    before the first step, defaults to ``initial_double_support_duration``). Not validated
    here: see :func:`validate_plan`.

    :param data: The mapping (as read from YAML or JSON).
    :param gait: Gait parameters giving the defaults.
    :return: The (unvalidated) plan.
    :raises PlanError: If the structure is malformed (rule ``structure``).
    """
    if not isinstance(data, dict) or not isinstance(data.get('steps'), list):
        raise PlanError("a plan is a mapping with a list 'steps'", None, 'structure')
    steps = []
    for i, d in enumerate(data['steps']):
        if not isinstance(d, dict):
            raise PlanError(f'step {i} is not a mapping', i, 'structure')
        ds_default = (gait.initial_double_support_duration if i == 1
                      else gait.double_support_duration)
        try:
            steps.append(Footstep(
                side=str(d['side']), x=float(d['x']), y=float(d['y']),
                yaw=float(d.get('yaw', 0.0)),
                ds_duration=float(d.get('ds_duration', ds_default)),
                ss_duration=float(d.get('ss_duration', gait.single_support_duration))))
        except (KeyError, TypeError, ValueError) as exc:
            raise PlanError(f'step {i}: {exc!r} (needs side, x, y; optional yaw, '
                            'ds_duration, ss_duration)', i, 'structure') from None
    try:
        start = float(data.get('start_time', 0.0))
    except (TypeError, ValueError):
        raise PlanError('start_time is not a number', None, 'structure') from None
    return FootstepPlan(tuple(steps), start, str(data.get('frame_id', gait.frame_id)))


def load_plan(path: str, gait: GaitParams) -> FootstepPlan:
    """
    Read a plan from a YAML (``.yaml``/``.yml``) or JSON (``.json``) file.

    :param path: File path; same structure as :func:`plan_from_dict`.
    :param gait: Gait parameters giving the defaults.
    :return: The (unvalidated) plan.
    :raises PlanError: If the file cannot be parsed or is malformed (rule ``structure``).
    """
    with open(path, encoding='utf-8') as fh:
        text = fh.read()
    try:
        data = json.loads(text) if path.endswith('.json') else yaml.safe_load(text)
    except (ValueError, yaml.YAMLError) as exc:
        raise PlanError(f'cannot parse plan file {path}: {exc}', None, 'structure') from None
    return plan_from_dict(data, gait)


def straight_plan(n_steps: int, step_length: float, gait: GaitParams, yaw_rate: float = 0.0,
                  first_side: str = 'left', start_time: float = 0.0, x0: float = 0.0,
                  y0: float = 0.0, yaw0: float = 0.0) -> FootstepPlan:
    """
    Build a plan of ``n_steps`` steps after the two initial feet.

    Successive footsteps advance by ``step_length`` [m] along the heading, which turns by
    ``yaw_rate`` [rad/step]; the last step brings the feet side by side.

    With ``step_length = 0`` it walks in place. The first swinging foot is the one on
    ``first_side``, so the first single support is on the other foot.

    :return: The (unvalidated) plan.
    """
    w = gait.step_width / 2.0
    other = 'right' if first_side == 'left' else 'left'
    steps = []
    yaw = yaw0
    centre = np.array([x0, y0])

    def place(side, c, a):
        off = rotation(a) @ np.array([0.0, w if side == 'left' else -w])
        p = c + off
        return Footstep(side, float(p[0]), float(p[1]), float(a),
                        gait.double_support_duration, gait.single_support_duration)

    steps.append(place(first_side, centre, yaw))
    s1 = place(other, centre, yaw)
    steps.append(replace(s1, ds_duration=gait.initial_double_support_duration))
    side = first_side
    for i in range(n_steps):
        last = i == n_steps - 1 and n_steps > 1
        if not last:
            yaw = yaw + yaw_rate
            centre = centre + rotation(yaw) @ np.array([step_length, 0.0])
        steps.append(place(side, centre, yaw))
        side = 'right' if side == 'left' else 'left'
    return FootstepPlan(tuple(steps), start_time, gait.frame_id)


@dataclass
class TimelineStep:
    """A step of the timeline: reference pose, actual (adapted) position and touch-down tick."""

    side: str
    ref: np.ndarray                 # (3,) x, y, yaw reference [m, m, rad]
    actual: np.ndarray              # (2,) adapted x, y [m]; equals ref until adapted
    touchdown: int                  # tick of touch-down (start of its double support)
    ds_ticks: int                   # double support length [samples]
    ss_ticks: int                   # single support length [samples]
    landed: bool = False
    first_contact: int | None = None    # first sample in contact (for reports)
    last_contact: int | None = None     # last sample in contact
    ds_start: int | None = None     # tick j = 0 of a restarted double support; None = touchdown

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


@dataclass
class Timeline:
    """
    The walking timeline in MPC samples: past, current and future steps.

    ``steps[i].touchdown`` are increasing ticks; the robot stands in double support between the
    last two steps once the last has landed. Ticks are integers k, time t = k * T.
    """

    sampling_period: float
    steps: list = field(default_factory=list)
    gait: GaitParams = field(default_factory=GaitParams)

    @classmethod
    def from_plan(cls, plan: FootstepPlan, sampling_period: float,
                  gait: GaitParams | None = None) -> 'Timeline':
        """
        Timeline of a validated plan; steps 0 and 1 are landed at the plan start.

        :param plan: A plan that passed :func:`validate_plan`.
        :param sampling_period: MPC period T [s].
        :param gait: Gait parameters kept for replanning (default ``GaitParams()``).
        :return: The timeline; step 1 touches down at tick ``start_time / T``.
        """
        T = sampling_period
        td = plan.touchdown_times()
        tl = cls(T, [], gait if gait is not None else GaitParams())
        for i, s in enumerate(plan.steps):
            tick = _to_tick(td[i], T) if i > 0 else _to_tick(td[1], T) - 1
            tl.steps.append(_timeline_step(s, tick, T, landed=i <= 1))
        return tl

    def copy(self) -> 'Timeline':
        """Duplicate the timeline deeply (arrays too) to keep the previous state on refusal."""
        return Timeline(self.sampling_period, [
            replace(s, ref=s.ref.copy(), actual=s.actual.copy()) for s in self.steps], self.gait)

    def phase_at(self, tick: int) -> tuple[str, int, int, int, int]:
        """
        Phase of sample ``tick``.

        :param tick: Sample index k (time k T).
        :return: (kind, a, b, j, n): kind 'single' (support a = b) or 'double' (from step a to
            step b), j the index of the sample inside the double support and n its length
            (n = 0 for the open-ended standing double support).
        """
        steps = self.steps
        i = self._last_touchdown(tick)
        if i <= 0:
            return 'double', 0, 1, 0, 0
        s = steps[i]
        begin = s.ds_begin
        if tick < begin:
            return 'double', i - 1, i, 0, 0
        if tick < s.ds_end:
            return 'double', i - 1, i, tick - begin, s.ds_end - begin
        if i == len(steps) - 1:
            return 'double', i - 1, i, 0, 0
        return 'single', i, i, 0, 0

    def phases(self, tick0: int, n: int) -> list:
        """
        ``[phase_at(t) for t in range(tick0, tick0 + n)]`` in one forward pass.

        Same semantics as :meth:`phase_at`; one binary search, then the step index only moves
        forward (the window builder's hot path).
        """
        steps = self.steps
        last = len(steps) - 1
        i = self._last_touchdown(tick0)
        out = []
        for tick in range(tick0, tick0 + n):
            while i < last and steps[i + 1].touchdown <= tick:
                i += 1
            if i <= 0:
                out.append(('double', 0, 1, 0, 0))
                continue
            s = steps[i]
            begin = s.ds_begin
            if tick < begin:
                out.append(('double', i - 1, i, 0, 0))
            elif tick < s.ds_end:
                out.append(('double', i - 1, i, tick - begin, s.ds_end - begin))
            elif i == last:
                out.append(('double', i - 1, i, 0, 0))
            else:
                out.append(('single', i, i, 0, 0))
        return out

    def _last_touchdown(self, tick: int) -> int:
        """Index of the last step with touchdown <= tick (0 if none after step 0)."""
        lo, hi = 1, len(self.steps) - 1
        if hi < 1 or self.steps[1].touchdown > tick:
            return 0
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if self.steps[mid].touchdown <= tick:
                lo = mid
            else:
                hi = mid - 1
        return lo

    def standing(self, tick: int) -> bool:
        """Tell whether ``tick`` is in the open-ended double support after the last step."""
        kind, a, b, j, n = self.phase_at(tick)
        return kind == 'double' and n == 0

    def land_steps(self, tick: int) -> list[int]:
        """Mark steps with touchdown <= tick as landed (their actual position is frozen)."""
        newly = []
        steps = self.steps
        i = self.last_landed(tick) if len(steps) > 1 else 0
        # landed steps form a prefix; only the few after the last landed one can change
        for j in range(max(0, i - 1), len(steps)):
            s = steps[j]
            if s.touchdown > tick:
                break
            if not s.landed:
                s.landed = True
                newly.append(j)
        return newly

    def end_tick(self) -> int:
        """Tick at which the last step's double support ends (walking is over)."""
        s = self.steps[-1]
        return s.ds_end

    def last_landed(self, tick: int) -> int:
        """Index of the last step on the ground at ``tick`` (landed flag or touchdown <= tick)."""
        steps = self.steps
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
        return i if i < len(self.steps) else None

    def heading(self, tick: int) -> float:
        """
        Robot heading [rad] at ``tick``: yaw of the midpoint frame between the feet.

        The heading h_i = mean(yaw_{i-1}, yaw_i) of the pair of step i is reached at the start
        of its double support and interpolated linearly to h_{i+1}; constant before step 1 and
        after the last step.
        """
        steps = self.steps
        if len(steps) < 2:
            return steps[0].yaw if steps else 0.0

        def h(i):
            return steps[i - 1].yaw + wrap_angle(steps[i].yaw - steps[i - 1].yaw) / 2.0

        i = self._last_touchdown(tick)
        if i <= 0:
            return h(1)
        if i == len(steps) - 1:
            return h(i)
        begin, end = steps[i].ds_begin, steps[i + 1].touchdown
        if tick <= begin or end <= begin:
            return h(i)
        r = (tick - begin) / (end - begin)
        return h(i) + r * wrap_angle(h(i + 1) - h(i))

    def headings(self, tick0: int, n: int) -> np.ndarray:
        """``[heading(t) for t in range(tick0, tick0 + n)]`` in one forward pass."""
        steps = self.steps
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

    def restart_double_support(self, tick: int, ds_ticks: int, ss_ticks: int) -> None:
        """
        Turn the standing double support into an initial double support starting at ``tick``.

        The last step's double support is extended to end at tick + ``ds_ticks`` (its sample
        counter restarts at ``tick``: phase_at gives j = 0 .. ds_ticks - 1 of n = ds_ticks),
        followed by ``ss_ticks`` of single support; steps appended after it touch down at
        tick + ds_ticks + ss_ticks. Before ``tick`` the robot still stands (n = 0).

        :param tick: First tick of the initial double support (>= the last touch-down unless
            the plan has not started yet, then the feet's touch-downs move to ``tick``).
        :param ds_ticks: Initial double support length [samples].
        :param ss_ticks: Following single support length [samples].
        """
        last = self.steps[-1]
        if tick < last.touchdown:       # the plan had not started: start it now
            last.touchdown = tick
            for i in range(len(self.steps) - 1):
                self.steps[i].touchdown = min(self.steps[i].touchdown, tick - 1)
        last.ds_start = None if tick == last.touchdown else tick
        last.ds_ticks = tick + ds_ticks - last.touchdown
        last.ss_ticks = ss_ticks

    def apply_plan(self, plan: FootstepPlan, tick: int, lock_ticks: int = 0,
                   gait: GaitParams | None = None,
                   max_relative_yaw: float = math.radians(30.0)) -> None:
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
        new = self.copy()
        steps = new.steps
        if len(steps) < 2:
            raise PlanError('the timeline has no feet on the ground to connect to', None,
                            'connect')
        # no future touch-down: the robot is in its final double support (counted or open
        # ended); a plan then starts a fresh walk with a full initial double support, never a
        # single support one tick away (the CoM could not reach the foot in time)
        standing = new.swing_target(tick) is None
        landed = new.last_landed(tick)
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
        start = _to_tick(plan.start_time, T)
        if standing and start < 0:
            raise PlanError(f'plan start time {plan.start_time} is in the past (a fresh walk '
                            'starts at tick + start_time / T)', None, 'time')
        del steps[k + 1:]
        if standing:
            new.restart_double_support(tick + start, _to_tick(plan.steps[1].ds_duration, T),
                                       _to_tick(plan.steps[1].ss_duration, T))
        for s in plan.steps[2:]:
            steps.append(_timeline_step(s, steps[-1].next_touchdown, T, landed=False))
        self.steps = steps


def _matches(ts: TimelineStep, fs: Footstep) -> bool:
    """Tell whether a plan step names a timeline step (side, position within 1 mm, yaw)."""
    return (ts.side == fs.side
            and float(np.hypot(*(ts.actual - fs.position))) <= MATCH_TOLERANCE
            and abs(wrap_angle(ts.yaw - fs.yaw)) <= YAW_TOLERANCE)


def _timeline_step(s: Footstep, tick: int, T: float, landed: bool) -> TimelineStep:
    """Timeline step of a footstep touching down at ``tick``."""
    return TimelineStep(
        side=s.side, ref=np.array([s.x, s.y, s.yaw], dtype=float),
        actual=np.array([s.x, s.y], dtype=float), touchdown=tick,
        ds_ticks=_to_tick(s.ds_duration, T), ss_ticks=_to_tick(s.ss_duration, T),
        landed=landed)


def _to_tick(t: float, T: float) -> int:
    return int(round(t / T))
