# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
CoM estimates paired in time and gated against the MPC's prediction (pure, no ROS).

A robot's estimator sends the CoM position and velocity (``com_state``) and the ZMP
(``zmp_measured``), each stamped, at its own rates; the generator needs the state
c_k = (c, c', c'') at the time t_k of the sample it solves. :class:`Estimator` keeps the
estimates of the last ``history`` seconds and applies these rules:

1. **Pairing.** A CoM estimate stamped s takes the ZMP of the same instant: a ZMP stamped
   within ``zmp_pair_tolerance`` of s, else the linear interpolation of the two ZMPs around s
   when they are at most ``zmp_max_gap`` apart; c'' = g / c_z (c - z) (1). Without such a
   ZMP the acceleration is the previous plan's at s. Never an older ZMP: it would make c''
   wrong by g / c_z = 37.7 m/s^2 per metre the ZMP moved since.
2. **Selection.** For sample k the newest CoM estimate stamped at or before t_k (plus
   ``future_tolerance``) that is newer than the last one used and at most ``state_timeout``
   old; if there is none, the oldest unused one after t_k. The caller advances it from s to
   t_k along the jerk it commanded (:meth:`walking_mpc.mpc.WalkingMpc.advance_state`).
3. **Innovation gate.** The paired estimate is compared with the previous plan's state at s
   (the prediction), r = max(|c - c_pred| / ``innovation_position``,
   |c' - c'_pred| / ``innovation_velocity``, |c'' - c''_pred| / ``innovation_acceleration``)
   (Euclidean norms; c'' comes from the ZMP, so a CoM position off by e moves it by
   g / c_z e). r <= 1: *accepted*. 1 < r <= ``innovation_reject_ratio``: *blended*, the state
   used is x_pred + (``innovation_blend`` / r) (x - x_pred) for the whole state
   x = (c, c', c'') (a saturated innovation: one wrong estimate moves the plan by at most
   ``innovation_blend`` times the gate, a real deviation is followed a gate step per tick).
   Measured on the LIPM loop: one tick with the CoM 9 mm off and its paired c'' makes the
   walk fall; the same error in c alone does not.
   r > ``innovation_reject_ratio``: *rejected* (the tick runs open loop on the prediction),
   counted. Estimates that keep disagreeing (blended or rejected) for ``innovation_timeout``
   seconds are believed: the robot really was pushed, or the plant was reset. A believed
   estimate more than ``reinit_distance`` off and at rest (|c'| < 0.05 m/s: a plant that
   was reset) gives *reinitialise* (the generator restarts standing there), otherwise it is
   *accepted*. Without a prediction (first estimate, after a restart) every estimate is
   accepted.
4. **Resynchronisation after a gap.** An estimate stamped more than ``resync_gap`` after the
   previous one chosen, that is beyond the gate (r > 1), is neither blended nor rejected:
   *suspect*, the generator publishes no plan for that tick. The prediction ran open loop
   through the gap, with nothing to correct it, and the plant may not have followed it: a plan
   consumer that stalled, or that got no plan for its ``plan_timeout``, brings the robot to a
   safe stop (:mod:`walking_mpc.safe_stop`) and refuses plans that do not start where it is,
   and a plan from the prediction would put the generator's CoM centimetres off the robot's.
   If the next estimate disagrees too: *resync*, the generator publishes no plan until an
   estimate at rest (|c'| < ``AT_REST``: the safe stop has ended) and re-initialises standing
   there; walking resumes from it. If it agrees, the first was an outlier and the walk goes
   on (one tick without a plan; the consumers follow the last one). An estimate after the gap
   that agrees with the prediction (the plant followed the plans, only the estimates were
   missing) is accepted as usual.

5. **Velocity consistency.** The velocity of a CoM estimate must agree with the CoM positions
   of the window before it: with the newest estimate at least ``consistency_window`` older
   (stamp s_0, position c_0; at most twice the window older), the constant-acceleration
   motion through the estimate, c - c' dt + c'' dt^2 / 2 (dt = s - s_0, c'' from rule 1),
   must end within ``consistency_tolerance`` of c_0, i.e. |c' - c'_pos| dt <= that with
   c'_pos = (c - c_0) / dt + c'' dt / 2 the velocity the positions imply. Otherwise the
   velocity is not the robot's (a faulty velocity estimate: 0.2-0.5 m/s off for two ticks
   lost 6 of 9 LIPM walks through the blend of rule 3) and c'_pos replaces it before the gate
   (``velocity_source`` 'positions', counted in ``inconsistent``). A push shows in the
   positions too: its velocity is followed, a window later at most. Both positions must be
   within ``innovation_position`` of the prediction at their stamps (a position outlier would
   otherwise make a good velocity look wrong: rule 3 judges such an estimate as it is);
   without a prediction or such an older estimate (start, after a gap) the check is skipped.

Times: the estimator counts seconds from its first stamp (:meth:`Estimator.time_of`, integer
ns in, float s out, so 1e-9 s resolution is kept whatever the ROS time). :class:`SampleClock`
maps ROS time to the MPC's samples: t_k = t_0 + k T, t_0 the *nominal* time of the first
timer call (a point of the timer's grid, :func:`grid_time`; never the call time with its
lateness, which would make every less late callback floor to k - 1); a callback at time t
solves k = floor((t - t_0) / T) or, more than ``lead_lateness`` T after t_k, sample k + 1 (the
robot has run most of sample k on the previous plan; the new plan is out before k + 1 starts,
and that sample's own tick solves it again with a newer estimate). Only those callbacks are
late (``Sample.lead``).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Callable, NamedTuple

import numpy as np

from .params import ParamGroup, param

ACCEPT, BLEND, REJECT, REINITIALISE = 'accepted', 'blended', 'rejected', 'reinitialise'
SUSPECT, RESYNC = 'suspect', 'resync'   # rule 4: after an estimate gap (no plan; stand)
AT_REST = 0.05          # [m/s] a believed jump this slow is a reset plant, not a pushed one
MAX_SAMPLES = 512       # per stream, whatever the rate (the history is also cut by time)


@dataclass(frozen=True)
class EstimateGateParams(ParamGroup):
    """Pairing, selection and gating of the CoM estimates (``estimator.*`` parameters)."""

    history: float = param(0.5, 'Estimates kept for pairing and late ticks', 's', 0.01, 10.0,
                           positive=True)
    zmp_pair_tolerance: float = param(0.002, 'A ZMP stamped this close to a CoM estimate is '
                                      'of the same instant', 's', 0.0, 0.1)
    zmp_max_gap: float = param(0.05, 'Largest gap between the two ZMPs interpolated at a CoM '
                               'stamp', 's', 0.0, 1.0)
    future_tolerance: float = param(0.02, 'Stamps later than now by more than this are refused',
                                    's', 0.0, 1.0)
    innovation_position: float = param(0.008, 'Largest CoM position innovation |c - c_pred| '
                                       'accepted from one estimate', 'm', 0.0, 10.0,
                                       positive=True)
    innovation_velocity: float = param(0.12, 'Largest CoM velocity innovation accepted from '
                                       'one estimate', 'm/s', 0.0, 100.0, positive=True)
    innovation_acceleration: float = param(0.3, 'Largest CoM acceleration innovation accepted '
                                           'from one estimate (g / c_z times 8 mm)', 'm/s^2',
                                           0.0, 1000.0, positive=True)
    innovation_blend: float = param(0.3, 'Blended estimate: x_pred + gain / r (x - x_pred), r the '
                                    'innovation in gates', '', 0.0, 1.0)
    innovation_reject_ratio: float = param(5.0, 'Innovations beyond this multiple of the gate '
                                           'are rejected (not blended)', '', 1.0, 1e6)
    innovation_timeout: float = param(0.3, 'Estimates disagreeing with the prediction this '
                                      'long are believed (push, plant reset)', 's', 0.0, 10.0)
    reinit_distance: float = param(0.05, 'A believed disagreement larger than this restarts '
                                   'the generator standing at the estimate', 'm', 0.0, 100.0,
                                   positive=True)
    consistency_window: float = param(0.1, 'Rule 5: a CoM velocity that the positions of this '
                                      'window before it contradict (by more than '
                                      'consistency_tolerance over the window) is replaced by '
                                      'the velocity they imply; 0 = no check', 's', 0.0, 1.0)
    consistency_tolerance: float = param(0.008, 'Rule 5: largest |c\' - c\'_pos| dt (the '
                                         'position the velocity misses over the window)', 'm',
                                         0.0, 10.0, positive=True)
    resync_gap: float = param(0.5, 'An estimate this long after the previous one that disagrees '
                              'with the open-loop prediction (beyond the gate) is taken as a '
                              'plant that did not follow the plans (a safe stop): no plan until '
                              'the robot is at rest, then re-initialise standing there', 's',
                              0.0, 3600.0, positive=True)


@dataclass
class Estimate:
    """The estimate chosen for a tick."""

    stamp: float            # [s] of the CoM estimate
    state: np.ndarray       # (3, 2) at ``stamp``
    verdict: str            # ACCEPT, BLEND, REJECT, REINITIALISE, SUSPECT or RESYNC
    innovation: tuple       # (|dc| [m], |dc'| [m/s]) against the prediction, or (nan, nan)
    zmp_source: str         # 'paired', 'interpolated' or 'predicted'
    gap: float = float('nan')   # [s] since the previous estimate chosen (nan: none before)
    velocity_source: str = 'estimate'   # 'positions': rule 5 replaced an inconsistent one
    velocity_reason: str = ''   # rule 5: the velocity replaced and why
    reason: str = ''        # SUSPECT, RESYNC: why (the gap and the disagreement)


class Estimator:
    """
    Recent CoM and ZMP estimates; the state for a sample, paired in time and gated.

    :param params: Rules of the module docstring.
    :param com_height: c_z [m].
    :param gravity: g [m/s^2].
    :param state_timeout: CoM estimates older than this [s] are not used.
    """

    def __init__(self, params: EstimateGateParams, com_height: float, gravity: float,
                 state_timeout: float = 0.3):
        self.params = params
        self.state_timeout = state_timeout
        self.omega2 = gravity / com_height
        self._com: deque = deque(maxlen=MAX_SAMPLES)     # (stamp, (2, 2)) increasing stamps
        self._zmp: deque = deque(maxlen=MAX_SAMPLES)     # (stamp, (2,))
        self._used = -np.inf                             # stamp of the last CoM used
        self._disagree_since: float | None = None
        self.rejected = 0
        self.blended = 0
        self.inconsistent = 0           # rule 5: velocities replaced by the positions'
        self.suspects = 0               # rule 4: estimates after a gap that disagreed
        self.resyncs = 0                # rule 4: ... and the next one too
        self._chosen: float | None = None  # stamp of the last estimate chosen (rule 4's gap)
        self._suspect: str = ''         # rule 4: why the last estimate was suspect
        self.stale = 0                  # unused CoM estimates that aged past state_timeout
        self.stale_age = 0.0            # [s] age of the last of them
        self.last: Estimate | None = None
        self.origin_ns: int | None = None   # ROS time [ns] of estimator time 0 (first stamp)

    def time_of(self, t_ns: int) -> float:
        """
        Estimator time [s] of a ROS time [ns]; the first call sets the origin.

        :param t_ns: ROS time [ns].
        :return: Seconds since the origin.
        """
        if self.origin_ns is None:
            self.origin_ns = int(t_ns)
        return (int(t_ns) - self.origin_ns) * 1e-9

    def reset(self) -> None:
        """Forget every estimate (time jumped back, generator re-initialised)."""
        self._com.clear()
        self._zmp.clear()
        self._used = -np.inf
        self._disagree_since = None
        self._chosen = None
        self._suspect = ''

    def discard_until(self, stamp: float) -> None:
        """Take the estimates stamped at or before ``stamp`` as seen (not stale, not used)."""
        self._used = max(self._used, float(stamp))

    def add_com(self, stamp: float, com: np.ndarray) -> None:
        """Keep a CoM estimate (2, 2): rows position, velocity; stamps must increase."""
        self._com.append((float(stamp), np.array(com, dtype=float)))
        self._trim(self._com, stamp)

    def add_zmp(self, stamp: float, zmp: np.ndarray) -> None:
        """Keep a ZMP estimate (2,); stamps must increase."""
        self._zmp.append((float(stamp), np.array(zmp, dtype=float)))
        self._trim(self._zmp, stamp)

    def _trim(self, buf: deque, now: float) -> None:
        while buf and buf[0][0] < now - self.params.history:
            buf.popleft()

    def zmp_at(self, stamp: float) -> tuple[np.ndarray, str] | None:
        """ZMP of the instant ``stamp`` (rule 1), or None."""
        p = self.params
        before = after = None
        for s, z in self._zmp:
            if abs(s - stamp) <= p.zmp_pair_tolerance:
                return z, 'paired'
            if s <= stamp:
                before = (s, z)
            elif after is None:
                after = (s, z)
        if before is not None and after is not None and after[0] - before[0] <= p.zmp_max_gap:
            r = (stamp - before[0]) / (after[0] - before[0])
            return before[1] + r * (after[1] - before[1]), 'interpolated'
        return None

    def _select(self, t: float, now: float) -> tuple[float, np.ndarray] | None:
        unused = [(s, c) for s, c in self._com if s > self._used]
        fresh = [(s, c) for s, c in unused if now - s <= self.state_timeout]
        if len(fresh) < len(unused):        # never used and now too old: counted once
            self.stale += 1
            self.stale_age = now - unused[0][0]
            self._used = max(s for s, _ in unused if now - s > self.state_timeout)
        if not fresh:
            return None
        before = [e for e in fresh if e[0] <= t + 1e-9]
        return before[-1] if before else fresh[0]

    def estimate(self, t: float, now: float,
                 predict: Callable[[float], np.ndarray | None]) -> Estimate | None:
        """
        Choose, pair and gate the estimate for the sample at time ``t`` (rules 1-3).

        :param t: Time of the sample [s].
        :param now: Current time [s] (ages are measured from it).
        :param predict: Previous plan's state at a time, or None without a plan.
        """
        chosen = self._select(t, now)
        if chosen is None:
            return None
        stamp, com = chosen
        self._used = stamp
        gap = float('nan') if self._chosen is None else stamp - self._chosen
        self._chosen = stamp
        predicted = predict(stamp)
        paired = self.zmp_at(stamp)
        if paired is not None:
            acc, source = self.omega2 * (com[0] - paired[0]), paired[1]
        else:
            acc = predicted[2] if predicted is not None else np.zeros(2)
            source = 'predicted'
        velocity_source, velocity_reason = 'estimate', ''
        implied = self._position_velocity(stamp, com, acc, predict, predicted)
        if implied is not None:
            velocity_source = 'positions'
            velocity_reason = (f'com_state velocity ({com[1, 0]:.3f}, {com[1, 1]:.3f}) m/s '
                               f'contradicts the positions of the last '
                               f'{self.params.consistency_window:g} s, replaced by theirs '
                               f'({implied[0]:.3f}, {implied[1]:.3f}) m/s')
            com = np.array([com[0], implied])
            self.inconsistent += 1
        state = np.vstack([com, acc[None, :]])
        verdict, innovation, reason = ACCEPT, (float('nan'), float('nan')), ''
        if predicted is not None:
            verdict, innovation = self._gate(stamp, state, predicted, gap)
            if verdict == SUSPECT:
                self._suspect = (f'no estimate for {gap:.3f} s (> estimator.resync_gap '
                                 f'{self.params.resync_gap} s), then {innovation[0]:.4f} m, '
                                 f'{innovation[1]:.3f} m/s off the open-loop prediction')
                reason = f'{self._suspect}: no plan until the next estimate'
            elif verdict == RESYNC:
                reason = (f'{self._suspect}, and the next estimate too ({innovation[0]:.4f} m, '
                          f'{innovation[1]:.3f} m/s): the plant did not follow the plans (a '
                          'safe stop)')
        if verdict != SUSPECT:
            self._suspect = ''
        self.last = Estimate(stamp, state, verdict, innovation, source, gap=gap, reason=reason,
                             velocity_source=velocity_source, velocity_reason=velocity_reason)
        return self.last

    def _position_velocity(self, stamp: float, com: np.ndarray, acc: np.ndarray,
                           predict, predicted) -> np.ndarray | None:
        """Rule 5: the velocity the window's positions imply if ``com``'s contradicts it."""
        window = self.params.consistency_window
        gate = self.params.innovation_position
        if window <= 0.0 or predicted is None or \
                float(np.hypot(*(com[0] - predicted[0]))) > gate:
            return None         # a position outside the gate: rule 3 judges the estimate
        old = None
        for s, c in self._com:
            if s > stamp - window + 1e-9:
                break
            old = (s, c)
        if old is None or stamp - old[0] > 2.0 * window:
            return None
        reference = predict(old[0])     # the older position must be the robot's: in the gate
        if reference is None or float(np.hypot(*(old[1][0] - reference[0]))) > gate:
            return None
        dt = stamp - old[0]
        implied = (com[0] - old[1][0]) / dt + 0.5 * dt * acc
        if float(np.hypot(*(com[1] - implied))) * dt <= self.params.consistency_tolerance:
            return None
        return implied

    def _gate(self, stamp: float, state: np.ndarray, predicted: np.ndarray,
              gap: float = float('nan')):
        p = self.params
        dp = float(np.hypot(*(state[0] - predicted[0])))
        dv = float(np.hypot(*(state[1] - predicted[1])))
        da = float(np.hypot(*(state[2] - predicted[2])))
        ratio = max(dp / p.innovation_position, dv / p.innovation_velocity,
                    da / p.innovation_acceleration)
        if ratio <= 1.0:
            self._disagree_since = None
            return ACCEPT, (dp, dv)
        if self._suspect:               # rule 4: the estimate after a suspect one
            self._disagree_since = None
            self.resyncs += 1
            return RESYNC, (dp, dv)
        if gap > p.resync_gap + 1e-9:   # rule 4 (nan: no previous estimate, never)
            self.suspects += 1
            return SUSPECT, (dp, dv)
        if self._disagree_since is None:
            self._disagree_since = stamp
        if stamp - self._disagree_since + 1e-9 < p.innovation_timeout:
            if ratio <= p.innovation_reject_ratio:
                self.blended += 1
                state[:] = predicted + p.innovation_blend / ratio * (state - predicted)
                return BLEND, (dp, dv)
            self.rejected += 1
            return REJECT, (dp, dv)
        self._disagree_since = None
        at_rest = float(np.hypot(*state[1])) < AT_REST
        return (REINITIALISE if dp > p.reinit_distance and at_rest else ACCEPT), (dp, dv)


def grid_time(now_ns: int, next_call_ns: int | None, period_ns: int) -> int:
    """
    Nominal time of a periodic timer's current call: the latest grid point at or before now.

    :param now_ns: Time of the callback [ns].
    :param next_call_ns: The timer's next nominal call time [ns] (the grid: next_call_ns +
        m T); None when unknown (a direct call): ``now_ns``.
    :param period_ns: T [ns].
    :return: The latest next_call_ns + m T (m integer) at or before ``now_ns`` (the call a late
        callback belongs to), or ``now_ns`` without a grid.
    """
    if next_call_ns is None or period_ns <= 0:
        return int(now_ns)
    ahead = int(next_call_ns) - int(now_ns)         # > 0 in a timer callback (already called)
    return int(next_call_ns) - -(-ahead // period_ns) * period_ns      # ceil(ahead / T) T


class Sample(NamedTuple):
    """The sample a tick callback solves (:meth:`SampleClock.schedule`)."""

    k: int              # sample index
    t_ns: int           # ROS time t_k [ns]
    replace: bool       # solve again a sample planned ahead by the previous callback
    lead: bool          # planned ahead (late callback): sample k is the next one
    solve: bool         # False: already solved by an earlier callback
    jumped: bool        # ROS time went back since the last callback (epoch moved)
    late_ns: int        # lateness of the callback after its own sample floor((t - t_0) / T)


class SampleClock:
    """
    ROS time to MPC samples: t_k = t_0 + k T, t_0 the first tick's nominal time (see the module).

    :param period: T [s].
    :param lead_lateness: Lateness [fraction of T] beyond which a callback plans k + 1.
    """

    def __init__(self, period: float, lead_lateness: float):
        self.period_ns = int(round(period * 1e9))
        self.lead_lateness = lead_lateness
        self.epoch_ns: int | None = None    # ROS time of sample 0 [ns]
        self._call_ns: int | None = None    # ROS time of the last callback [ns]
        self._led = False                   # the last solve planned ahead

    @property
    def started(self) -> bool:
        """Tell whether sample 0 has been fixed."""
        return self.epoch_ns is not None

    def start(self, now_ns: int, nominal_ns: int | None = None) -> None:
        """
        Fix sample 0 at the first tick's nominal time.

        :param now_ns: ROS time of the first callback [ns].
        :param nominal_ns: The timer's nominal time of that call (:func:`grid_time`); None:
            ``now_ns`` (a caller that runs its first tick on its own grid). A nominal time after
            ``now_ns`` or more than T before it is not the call's own: ``now_ns`` then.
        """
        ok = nominal_ns is not None and 0 <= now_ns - nominal_ns < self.period_ns
        self.epoch_ns = int(nominal_ns if ok else now_ns)

    def time_of(self, k: int) -> int:
        """ROS time t_k [ns] of sample k."""
        return self.epoch_ns + k * self.period_ns

    def core_time(self, t_ns: int) -> float:
        """Time [s] of the core's timeline (sample k at k T) for a ROS time [ns]."""
        return (int(t_ns) - self.epoch_ns) * 1e-9

    def schedule(self, now_ns: int, tick: int, tick_at: Callable[[float], int]) -> Sample:
        """
        Choose the sample of a callback at ``now_ns`` (after :meth:`start`).

        :param now_ns: ROS time of the callback [ns].
        :param tick: The core's next sample to solve (``WalkingMpc.tick``).
        :param tick_at: The core's sample at a core time (``WalkingMpc.tick_at``).
        :return: The sample; ``jumped`` when ROS time went back (the epoch is moved so that
            ``tick`` is now: a simulation or a bag restarted).
        """
        T_ns = self.period_ns
        jumped = self._call_ns is not None and now_ns < self._call_ns
        if jumped:
            self.epoch_ns = now_ns - tick * T_ns
        self._call_ns = now_ns
        k = tick_at(self.core_time(now_ns))
        late_ns = now_ns - self.time_of(k)
        lead = late_ns > self.lead_lateness * T_ns
        if lead:
            k += 1
        replace = self._led and k == tick - 1 and not lead
        solve = k >= tick or replace
        if solve:
            self._led = lead
        return Sample(k, self.time_of(k), replace, lead, solve, jumped, late_ns)
