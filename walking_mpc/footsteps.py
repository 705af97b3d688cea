"""
Footsteps, footstep plans and the walking timeline.

A footstep is the pose (x, y, yaw) of a sole frame in the world frame; its origin is the
"point of interest" of the ZMP constraints (the ankle projection, Section VI), its yaw gives the
rotation R_i of (7). Steps alternate sides. Step 0 and step 1 are the feet on the ground when a
plan starts (both fixed). Step i >= 1 touches down at ``touchdown`` (start of the double support
from step i-1 to step i, of ``ds_duration``), then is the single support for ``ss_duration``
while the other foot swings to step i+1. After the last step lands the robot stands in double
support between the last two steps, ZMP reference at their midpoint.

Time is kept in integer samples of the MPC period T (durations are validated as multiples of
T), so phases are exact and never depend on float rounding.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace

import numpy as np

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


def validate_plan(plan: FootstepPlan, gait: GaitParams, sampling_period: float,
                  max_relative_yaw: float = math.radians(30.0)) -> None:
    """
    Check every rule of a footstep plan.

    Rules: at least two steps; finite numbers; known sides that alternate; durations >= 0,
    multiples of T, a positive step duration; each step inside the safety zone (13) of its
    predecessor; relative yaw between successive steps at most ``max_relative_yaw`` (the
    theta_max = 0.85 heuristic of Section III-B.1 holds up to 30 deg); the plan's frame equals
    ``gait.frame_id``.

    :raises PlanError: Naming the first step and rule broken.
    """
    steps = plan.steps
    if plan.frame_id != gait.frame_id:
        raise PlanError(f'plan frame {plan.frame_id!r} is not the world frame '
                        f'{gait.frame_id!r}', None, 'frame')
    if not math.isfinite(plan.start_time):
        raise PlanError(f'plan start time {plan.start_time} is not finite', None, 'finite')
    if len(steps) < 2:
        raise PlanError(f'a plan needs at least the two feet on the ground, got {len(steps)} '
                        'step(s)', None, 'length')
    T = sampling_period
    for i, s in enumerate(steps):
        if not isinstance(s, Footstep):
            raise PlanError(f'step {i} is not a Footstep', i, 'type')
        values = (s.x, s.y, s.yaw, s.ds_duration, s.ss_duration)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
            raise PlanError(f'step {i}: non-finite number in {values}', i, 'finite')
        if s.side not in SIDES:
            raise PlanError(f'step {i}: side {s.side!r} is not left or right', i, 'side')
        if i > 0 and s.side == steps[i - 1].side:
            raise PlanError(f'step {i}: side {s.side} repeats the side of step {i - 1} '
                            '(sides must alternate)', i, 'alternate')
        if i >= 1 and i < len(steps) - 1:
            for name in ('ds_duration', 'ss_duration'):
                v = getattr(s, name)
                if v < 0:
                    raise PlanError(f'step {i}: {name} = {v} is negative (times must '
                                    'increase)', i, 'time')
                if abs(v / T - round(v / T)) > 1e-6:
                    raise PlanError(f'step {i}: {name} = {v} is not a multiple of the '
                                    f'sampling period {T}', i, 'time')
            if s.ds_duration + s.ss_duration < T - 1e-9:
                raise PlanError(f'step {i}: zero step duration (times must increase)', i,
                                'time')
        if i > 0:
            prev = steps[i - 1]
            rel = rotation(prev.yaw).T @ (s.position - prev.position)
            lo, hi = safety_zone_box(gait, prev.side)
            if np.any(rel < lo - 1e-9) or np.any(rel > hi + 1e-9):
                raise PlanError(f'step {i}: relative position ({rel[0]:.3f}, {rel[1]:.3f}) m '
                                f'is outside the safety zone of step {i - 1} (x in '
                                f'[{lo[0]:.3f}, {hi[0]:.3f}], y in [{lo[1]:.3f}, {hi[1]:.3f}])',
                                i, 'reach')
            dyaw = abs(wrap_angle(s.yaw - prev.yaw))
            if dyaw > max_relative_yaw + 1e-9:
                raise PlanError(f'step {i}: yaw change {math.degrees(dyaw):.1f} deg from step '
                                f'{i - 1} exceeds {math.degrees(max_relative_yaw):.0f} deg', i,
                                'yaw')


def plan_from_dict(data: dict, gait: GaitParams) -> FootstepPlan:
    """
    Build a plan from ``{'start_time': s, 'frame_id': f, 'steps': [{side, x, y, yaw, ds, ss}]}``.

    Missing durations take the gait defaults. Not validated here: see :func:`validate_plan`.

    :raises PlanError: If the structure is malformed.
    """
    if not isinstance(data, dict) or not isinstance(data.get('steps'), list):
        raise PlanError("a plan is a mapping with a list 'steps'", None, 'structure')
    steps = []
    for i, d in enumerate(data['steps']):
        if not isinstance(d, dict):
            raise PlanError(f'step {i} is not a mapping', i, 'structure')
        try:
            steps.append(Footstep(
                side=str(d['side']), x=float(d['x']), y=float(d['y']),
                yaw=float(d.get('yaw', 0.0)),
                ds_duration=float(d.get('ds_duration', gait.double_support_duration)),
                ss_duration=float(d.get('ss_duration', gait.single_support_duration))))
        except (KeyError, TypeError, ValueError) as exc:
            raise PlanError(f'step {i}: {exc!r} (needs side, x, y; optional yaw, '
                            'ds_duration, ss_duration)', i, 'structure') from None
    try:
        start = float(data.get('start_time', gait.initial_double_support_duration * 0.0))
    except (TypeError, ValueError):
        raise PlanError('start_time is not a number', None, 'structure') from None
    return FootstepPlan(tuple(steps), start, str(data.get('frame_id', gait.frame_id)))


def load_plan(path: str, gait: GaitParams) -> FootstepPlan:
    """Read a plan from a YAML or JSON file (same structure as :func:`plan_from_dict`)."""
    with open(path, encoding='utf-8') as fh:
        text = fh.read()
    if path.endswith('.json'):
        data = json.loads(text)
    else:
        import yaml
        data = yaml.safe_load(text)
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

    @property
    def yaw(self) -> float:
        """Sole yaw [rad]."""
        return float(self.ref[2])


@dataclass
class Timeline:
    """
    The walking timeline in MPC samples: past, current and future steps.

    ``steps[i].touchdown`` are increasing ticks; the robot stands in double support between the
    last two steps once the last has landed. Ticks are integers k, time t = k * T.
    """

    sampling_period: float
    steps: list = field(default_factory=list)

    @classmethod
    def from_plan(cls, plan: FootstepPlan, sampling_period: float) -> 'Timeline':
        """Timeline of a validated plan; steps 0 and 1 are landed at the plan start."""
        T = sampling_period
        td = plan.touchdown_times()
        tl = cls(T)
        for i, s in enumerate(plan.steps):
            tick = _to_tick(td[i], T) if i > 0 else _to_tick(td[1], T) - 1
            tl.steps.append(TimelineStep(
                side=s.side, ref=np.array([s.x, s.y, s.yaw], dtype=float),
                actual=np.array([s.x, s.y], dtype=float), touchdown=tick,
                ds_ticks=int(round(s.ds_duration / T)), ss_ticks=int(round(s.ss_duration / T)),
                landed=i <= 1))
        return tl

    def copy(self) -> 'Timeline':
        """Deep copy (arrays copied), used to keep the previous state on refusal."""
        return Timeline(self.sampling_period, [
            replace(s, ref=s.ref.copy(), actual=s.actual.copy()) for s in self.steps])

    def phase_at(self, tick: int) -> tuple[str, int, int, int, int]:
        """
        Phase of sample ``tick``.

        :return: (kind, a, b, j, n): kind 'single' (support a = b) or 'double' (from step a to
            step b), j the index of the sample inside the double support and n its length
            (n = 0 for the open-ended standing double support).
        """
        steps = self.steps
        i = self._last_touchdown(tick)
        if i <= 0:
            return 'double', 0, 1, 0, 0
        s = steps[i]
        if tick < s.touchdown + s.ds_ticks:
            return 'double', i - 1, i, tick - s.touchdown, s.ds_ticks
        if i == len(steps) - 1:
            return 'double', i - 1, i, 0, 0
        return 'single', i, i, 0, 0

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
        """True when ``tick`` is in the open-ended double support after the last step."""
        kind, a, b, j, n = self.phase_at(tick)
        return kind == 'double' and n == 0

    def land_steps(self, tick: int) -> list[int]:
        """Mark steps with touchdown <= tick as landed (their actual position is frozen)."""
        newly = []
        for i, s in enumerate(self.steps):
            if not s.landed and s.touchdown <= tick:
                s.landed = True
                newly.append(i)
        return newly

    def end_tick(self) -> int:
        """Tick at which the last step's double support ends (walking is over)."""
        s = self.steps[-1]
        return s.touchdown + s.ds_ticks


def _to_tick(t: float, T: float) -> int:
    return int(round(t / T))
