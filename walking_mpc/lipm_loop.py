# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
What the ``lipm_simulator`` node decides, without ROS: :class:`LipmLoop` (pure, no rclpy).

The node (:mod:`walking_mpc.nodes.simulator`) converts messages and timers into calls of a
:class:`LipmLoop` and publishes what it returns; the loop holds the plant
(:class:`walking_mpc.lipm_plant.LipmPlant`) and the policy around it: when a plan or a push is
taken or refused (and why), the feet of the safe stop from the ``footsteps/actual`` history,
how a stall of this process or a jump of the clock is handled, when lockstep waits, when the
robot has fallen, and the /diagnostics status as a typed :class:`~walking_mpc.verdicts.Level`.
Wall time is an argument (the node passes ``time.monotonic()``), so a test drives it all with
numbers.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .exceptions import ConfigError
from .jerk_plan import JerkPlan, NS
from .lipm import zmp_from_state
from .lipm_plant import Disturbance, LipmPlant
from .lockstep import LockstepWait, plan_late
from .params import LipmParams, param, ParamGroup
from .safe_stop import stop_soles, support_polygon
from .verdicts import Level

HISTORY_DURATION = 1.0  # [s] past tick states kept to apply a plan stamped before the last tick
STALL_WAIT = 0.3        # [s] of wall time a stalled simulator waits for the plans sent meanwhile


def _ns(t: float) -> int:
    return int(round(t * NS))


@dataclass(frozen=True)
class SimulatorParams(ParamGroup):
    """Parameters of the LIPM simulator node itself (the plant uses the ``lipm`` group)."""

    period: float = param(0.1, 'Publication period of com_state (default: the MPC period T)',
                          's', 0.001, 10.0, read_only=True, positive=True)
    substeps: int = param(1, 'Ticks per period: integrate and publish every period / substeps',
                          '', 1, 1000, read_only=True)
    initial_com: tuple = param((0.0, 0.0), 'Initial CoM position (x, y), world frame; at rest',
                               'm', -1000.0, 1000.0, read_only=True)
    push_duration: float = param(0.1, 'Duration a push force acts on the CoM', 's', 0.0, 10.0,
                                 positive=True)
    push_max_force: float = param(
        100.0, 'Plausibility bound on the push force norm |F| (x, y, z); a stronger push is '
        'refused (100 N is 1.9 g on the 5.3 kg NAO)', 'N', 0.0, 1e6, positive=True)
    push_future_tolerance: float = param(
        2.0, 'A push stamped further ahead than this is refused (the generator plans 1.5 s)',
        's', 0.0, 60.0)
    push_max_pending: int = param(
        100, 'Most pushes kept at once (pending or acting); more are refused until some end',
        '', 1, 100000)
    frame_id: str = param('world', 'World frame of com_trajectory, push and the outputs',
                          read_only=True)
    replay_late_plans: bool = param(True, 'A plan that arrives after its stamp applies from its '
                                    'stamp (integration redone); false: from its arrival, as '
                                    'on a robot')
    fall_distance: float = param(0.15, 'Fall criterion: the capture point c + c\'/omega this far '
                                 'from the ZMP (normal walking: < 0.05 m)', 'm', 0.01, 10.0,
                                 positive=True)
    clock: bool = param(False, 'Be the time source: publish /clock (simulated time from '
                        'start_time, advanced by period / substeps per tick of a wall timer); '
                        'the other nodes run with use_sim_time', '', read_only=True)
    real_time_factor: float = param(1.0, 'clock: simulated seconds per wall second (at most)',
                                    '', 0.01, 100.0, read_only=True, positive=True)
    start_time: float = param(100.0, 'clock: simulated time of the first /clock', 's', 0.0, 1e6,
                              read_only=True)
    lockstep: bool = param(False, 'clock: advance from t only once a com_trajectory stamped '
                           'later than t - plan_period has arrived (free until the first plan)',
                           '', read_only=True)
    plan_period: float = param(0.1, 'lockstep: period of the com_trajectory '
                               '(mpc.sampling_period)', 's', 0.001, 10.0, read_only=True,
                               positive=True)
    lockstep_timeout: float = param(2.0, 'lockstep: wall time waited for a plan before '
                                    'advancing anyway', 's', 0.01, 1000.0, read_only=True,
                                    positive=True)
    plan_timeout: float = param(1.0, 'A com_trajectory older than this is out of date: safe stop '
                                '(the swing ends on its target, the ZMP holds the capture point '
                                'inside the feet of footsteps/actual, the robot stands) until a '
                                'fresh plan; 0 = never', 's', 0.0, 60.0, read_only=True)
    resume_tolerance: float = param(0.02, 'Safe stop: a plan ends it only if its capture point '
                                    'at the current time is this close to the plant\'s (a '
                                    'generator that has not seen the stop plans for another '
                                    'state)', 'm',
                                    0.001, 10.0, read_only=True, positive=True)
    stall_warning: float = param(0.25, 'A gap between two ticks longer than this is reported as '
                                 'a stall (WARN)', 's', 0.001, 60.0, positive=True)
    stop_zmp_bounds: tuple = param((0.04, 0.015, 0.02, 0.015), 'Safe stop: ZMP rectangle of a '
                                   'foot (front, left, back, right) around its sole point',
                                   'm', 0.0, 0.5)
    double_support_duration: float = param(0.2, 'Safe stop: double support after a touch-down '
                                           '(no swing to end before it is over)', 's', 0.0,
                                           10.0)

    def _validate_cross(self) -> None:
        if len(self.initial_com) != 2:
            raise ConfigError('initial_com', self.initial_com, 'needs exactly (x, y)')
        if not self.frame_id:
            raise ConfigError('frame_id', self.frame_id, 'must not be empty')
        if len(self.stop_zmp_bounds) != 4:
            raise ConfigError('stop_zmp_bounds', self.stop_zmp_bounds,
                              'needs (front, left, back, right)')
        if self.lockstep and not self.clock:
            raise ConfigError('lockstep', self.lockstep, 'needs clock: true (the simulator '
                              'must own the time to wait for the plans)')


class LipmLoop:
    """
    The LIPM plant in the loop and its policy; every time is an argument (no clock read).

    ``log(level, text, throttled)`` is told what to log (the node's logger); a WARN that
    /diagnostics must also say once is kept as :attr:`notice`.
    """

    def __init__(self, params: SimulatorParams, lipm: LipmParams,
                 log: Callable[[Level, str, bool], None] | None = None):
        """
        Build the plant standing at rest at ``params.initial_com``.

        :param params: The simulator's parameters.
        :param lipm: The LIPM parameters (height, gravity, mass).
        :param log: Told ``(level, text, throttled)`` of each event to log (default: nothing).
        """
        self.params, self.lipm = params, lipm
        self._log = log or (lambda level, text, throttled: None)
        self.plant = LipmPlant(params.initial_com, HISTORY_DURATION, params.plan_timeout,
                               lipm.com_height, lipm.gravity, params.resume_tolerance)
        self.plant.support = self.stop_support      # the feet at the stop's start
        self._steps_history: deque = deque(maxlen=50)   # (stamp [ns], steps), 5 s of them
        self.stalls = 0                 # gaps between ticks longer than stall_warning
        self.last_stall = 0.0           # [s] the longest gap of the last stall
        self.time_jumps = 0
        self.replayed_plans = 0     # plans that arrived after their stamp had been integrated
        self.ignored_while_fallen = 0   # plans and pushes received while fallen (not applied)
        self.pushes_applied = 0
        self.late_pushes = 0            # pushes that arrived after their stamp (start shifted)
        self.last_push_delay = 0.0      # [s] how much later than its stamp the last one began
        self.resets = 0
        self.lockstep = LockstepWait(params.lockstep_timeout)
        self.notice = ''                # a WARN to say once on /diagnostics
        self._last_tick_ns: int | None = None
        self._deferred: tuple | None = None    # (plant time [ns], wall time) of a stall
        self._plan_ns: int | None = None       # stamp of the newest plan
        self.t_ns = _ns(params.start_time)     # clock: the simulated time
        self._dt_ns = _ns(params.period / params.substeps)

    @property
    def fallen(self) -> bool:
        """Tell whether the robot is down (integration stopped until a reset)."""
        return self.plant.fallen

    # ------------------------------------------------------------------ inputs
    def on_plan(self, stamp_ns: int, plan: JerkPlan) -> None:
        """Take a plan stamped ``stamp_ns`` (ignored, and counted, while fallen)."""
        self._plan_ns = stamp_ns if self._plan_ns is None else max(self._plan_ns, stamp_ns)
        if self.plant.fallen:       # a fall stops the plant: nothing replays past it
            self.ignored_while_fallen += 1
            return
        if self.plant.set_plan(plan, self.params.replay_late_plans):
            self.replayed_plans += 1

    def on_footsteps(self, stamp_ns: int, steps: list) -> None:
        """Keep ``footsteps/actual``: ``[(touch-down [s], x, y, yaw)]``, finite, not empty."""
        self._steps_history.append((stamp_ns, steps))

    def stop_support(self, t_ns: int):
        """
        Support polygon of the safe stop at ``t_ns`` (None without footsteps).

        The feet are those of the newest ``footsteps/actual`` stamped at or before ``t_ns``:
        a newer one (sent while this simulator stalled) starts with the feet of a later time.
        None stamped before (time jumped back): the newest, its feet on the ground.
        """
        steps = next((st for stamp, st in reversed(self._steps_history) if stamp <= t_ns),
                     self._steps_history[-1][1] if self._steps_history else [])   # time back
        soles = stop_soles(steps, t_ns * 1e-9, self.params.double_support_duration)
        return None if soles is None else support_polygon(soles, self.params.stop_zmp_bounds)

    def on_push(self, start_ns: int, now_ns: int, acc: np.ndarray) -> str | None:
        """
        Schedule a push of acceleration ``acc`` [m/s^2] stamped ``start_ns`` (0: now).

        :return: Why it is refused (None: taken, or ignored while fallen and counted).
        """
        sim = self.params
        floor = self.plant.t_ns if self.plant.t_ns is not None else now_ns
        self.plant.expire_pushes(max(floor, now_ns))
        if len(self.plant.pushes) >= sim.push_max_pending:
            return (f'{len(self.plant.pushes)} pushes pending or acting already '
                    '(push_max_pending)')
        delay = max(floor - start_ns, 0) if start_ns > 0 else 0
        start = max(start_ns, floor)       # a zero or past stamp: from now
        if not self.plant.add_push(Disturbance(start, start + _ns(sim.push_duration), acc)):
            self.ignored_while_fallen += 1      # fallen: the plant takes no push
            return None
        self.pushes_applied += 1
        self.last_push_delay = delay * 1e-9
        if delay > 0:   # arrived after its stamp: acts from the last tick on, shifted
            self.late_pushes += 1
            self._log(Level.WARN, f'push stamped {start * 1e-9 - self.last_push_delay:.3f} s '
                      f'arrived {self.last_push_delay:.3f} s late: it acts from the last tick '
                      'on', True)
        return None

    def reset(self) -> None:
        """Restart standing at rest at ``initial_com``: no plan, no push, not fallen."""
        self.plant.reset(self.params.initial_com)
        self.resets += 1
        self._log(Level.OK, f'reset: standing at {list(self.params.initial_com)}', False)

    # ------------------------------------------------------------------ ticks
    @property
    def lockstep_timeouts(self) -> int:
        """Lockstep waits cut short by ``lockstep_timeout``."""
        return self.lockstep.timeouts

    def waiting(self) -> bool:
        """Lockstep: the plan for the current time has not arrived (free before the first)."""
        return plan_late(self._plan_ns, _ns(self.params.plan_period), self.t_ns)

    def clock_step(self, wall: float) -> bool:
        """
        ``clock``: advance the simulated time :attr:`t_ns` by one step and integrate to it.

        :param wall: Wall (monotonic) time [s]; lockstep waits ``lockstep_timeout`` of it.
        :return: Whether the time advanced (False: lockstep waits for the plan).
        """
        sim = self.params
        timeouts = self.lockstep.timeouts
        if self.lockstep.hold(sim.lockstep and self.waiting(), wall):
            return False
        if self.lockstep.timeouts > timeouts:
            self._log(Level.WARN, f'lockstep: no plan for {sim.lockstep_timeout} s of wall '
                      'time, advancing anyway', True)
        self.t_ns += self._dt_ns
        self.advance(self.t_ns)
        return True

    def tick(self, now_ns: int, wall: float, sim_time: bool) -> bool:
        """
        Handle a tick of the node's timer at ROS time ``now_ns``: integrate unless stalled.

        After a stall of this process (a gap between ticks above ``stall_warning`` of wall
        time) the plans sent meanwhile are taken first: the tick waits up to ``STALL_WAIT`` of
        wall time for one stamped after the stall. With simulated time such a gap is a jump of
        the clock: reported, then integrated.

        :param now_ns: ROS time [ns] of the tick.
        :param wall: Wall (monotonic) time [s].
        :param sim_time: Whether the node runs on ``use_sim_time``.
        :return: Whether it integrated (then publish).
        """
        gap = 0.0 if self._last_tick_ns is None else (now_ns - self._last_tick_ns) * 1e-9
        self._last_tick_ns = now_ns
        limit = self.params.stall_warning
        if self._deferred is not None:
            stall_ns, since = self._deferred
            if (self._plan_ns is None or self._plan_ns <= stall_ns) and (
                    wall - since < STALL_WAIT):
                return False
        elif gap > limit:
            self.stalls += 1
            self.last_stall = gap
            if sim_time:
                self.time_jumps += 1
                self._say(f'time jumped forward {gap:.3f} s (> stall_warning {limit} s)')
            else:
                self._deferred = (self.plant.t_ns or now_ns, wall)
                self._say(f'stalled {gap:.3f} s (time between two ticks > stall_warning '
                          f'{limit} s)')
                return False
        self._deferred = None
        self.advance(now_ns)
        return True

    def _say(self, notice: str) -> None:
        """Log a WARN and say it on the next /diagnostics."""
        self.notice = notice
        self._log(Level.WARN, notice, False)

    def advance(self, now_ns: int) -> None:
        """Integrate up to ``now_ns`` (nothing after a fall), then check for a fall."""
        if self.fallen:                 # stopped: only the time moves, the state stays
            self.plant.advance_to(now_ns)
            return
        stopping = self.plant.stopping
        if not self.plant.advance_to(now_ns):
            self.time_jumps += 1
            self._say('time jumped back: restarting the integration' + (
                ', safe stop at the current state' if self.plant.stopping else ''))
        elif self.plant.stopping and not stopping:
            self._say(self.plant.stop_reason)
        lp = self.lipm
        if self.plant.check_fall(self.params.fall_distance, lp.com_height, lp.gravity):
            self._log(Level.ERROR, self.plant.fall_reason, False)

    # ------------------------------------------------------------------ outputs
    def zmp(self) -> np.ndarray:
        """Return the ZMP z = c - c_z / g c'' of the current state (x, y) [m]."""
        return zmp_from_state(self.plant.state, self.lipm.com_height, self.lipm.gravity)

    def status(self) -> tuple[Level, str, dict[str, Any]]:
        """
        Return the /diagnostics status: level, message, values; say (and clear) the notice.

        ERROR while fallen; WARN with the notice, else WARN during a safe stop; else OK.
        """
        plant = self.plant
        if plant.fallen:
            level, message = Level.ERROR, plant.fall_reason
        elif self.notice:
            level, message = Level.WARN, self.notice
        elif plant.stopping:
            level, message = Level.WARN, 'plan stale: safe stop'
        else:
            level, message = Level.OK, 'standing or walking'
        self.notice = ''
        t = plant.t_ns
        plan_age = -1.0 if plant.plan_ns is None or t is None else (t - plant.plan_ns) * 1e-9
        return level, message, {
            'fallen': plant.fallen, 'resets': self.resets,
            'safe_stop': plant.stopping, 'safe_stops': plant.stops,
            'plan.age': f'{plan_age:.3f}', 'stale_plans': plant.stale_plans,
            'refused_plans': plant.refused_plans,
            'stalls': self.stalls, 'stall.last': f'{self.last_stall:.3f}',
            'time_jumps': self.time_jumps, 'lockstep_timeouts': self.lockstep_timeouts,
            'pushes': self.pushes_applied, 'late_pushes': self.late_pushes,
            'push.last_delay': f'{self.last_push_delay:.6f}',
            'replayed_plans': self.replayed_plans,
            'ignored_while_fallen': self.ignored_while_fallen}
