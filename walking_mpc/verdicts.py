# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
What :class:`walking_mpc.generator.Generator` decides, as typed values (pure, no ROS).

A tick returns a :class:`Tick`; the state it used is a :class:`Verdict` of a :class:`Source`,
the velocity goal's one of a :class:`CommandStatus`; /diagnostics gets a :class:`Diagnosis`
(a :class:`Level`); what to log or drop is an :class:`Event`. Nobody parses their text.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import enum
from typing import Any

from .estimation import BLEND, REJECT, RESYNC, SUSPECT
from .result import MpcResult


class Level(enum.IntEnum):
    """Diagnostics level (the values of diagnostic_msgs/DiagnosticStatus)."""

    OK = 0
    WARN = 1
    ERROR = 2


class Source(enum.Enum):
    """Where the state of a tick came from (:attr:`Generator.state`)."""

    NONE = 'none'                       # before the first tick
    NO_ESTIMATE = 'no estimate yet'     # open loop
    NO_NEW_ESTIMATE = 'no new estimate'     # open loop
    ESTIMATE = 'estimate'               # accepted
    BLENDED = 'blended'                 # estimate blended with the prediction (WARN)
    REJECTED = 'rejected'               # open loop (WARN)
    RESYNC = 'resync'                   # after an estimate gap the plant did not follow: no plan
    WAITING_AT_REST = 'waiting at rest'     # a restart waits for an estimate at rest
    REINITIALISED = 're-initialised'    # from the first estimate or a believed jump
    RESTARTED = 'restarted'             # re-initialised after a restart (WARN, once)
    REINIT_REFUSED = 'refused'          # re-initialisation refused: open loop
    LOST = 'lost'                       # neither estimate nor prediction: stand-still (ERROR)


def estimate_verdict(est) -> Verdict:
    """
    Return the state source of a gated estimate and its reason (the estimator's verdicts).

    :param est: A :class:`walking_mpc.estimation.Estimate` (not re-initialising).
    :return: REJECTED (open loop), BLENDED, RESYNC (rule 4: no plan; ``est.reason``) or
        ESTIMATE.
    """
    dp, dv = est.innovation
    if est.verdict == REJECT:
        return Verdict(Source.REJECTED, f'open loop: estimate rejected (innovation {dp:.4f} m, '
                       f'{dv:.3f} m/s)')
    if est.verdict == BLEND:
        return Verdict(Source.BLENDED, f'estimate blended with the prediction (innovation '
                       f'{dp:.4f} m, {dv:.3f} m/s beyond the gate)')
    if est.verdict in (SUSPECT, RESYNC):
        return Verdict(Source.RESYNC, est.reason)
    return Verdict(Source.ESTIMATE, f'estimate ({est.zmp_source} acceleration)')


class CommandStatus(enum.Enum):
    """The velocity goal's state (:attr:`Generator.command`)."""

    NONE = 'none'
    FRESH = 'fresh'
    TIMEOUT = 'timeout'                 # older than cmd_vel_timeout: stopping (WARN)


@dataclass(frozen=True)
class Verdict:
    """A typed decision with its human reason (the text on /diagnostics)."""

    kind: enum.Enum
    reason: str

    def __str__(self) -> str:
        return self.reason


@dataclass(frozen=True)
class Event:
    """Something to log or an input to drop (:meth:`Generator.take_events`)."""

    level: Level
    text: str
    key: str = ''               # kind of event: logged once per warning period ('' always)
    drop: str | None = None     # the input topic whose message this drops (counted there)


class TickKind(enum.Enum):
    """What a tick produced (:class:`Tick`)."""

    WAITING = 'waiting'         # no estimate or no follower yet: /diagnostics only (WARN)
    SOLVED_EARLIER = 'solved earlier'   # this sample was solved by an earlier callback
    RESTARTING = 'restarting'   # a restart waits for an estimate: /diagnostics only (WARN)
    PLAN = 'plan'               # a plan to publish (``publish_plan``)


@dataclass(frozen=True)
class Tick:
    """The outcome of :meth:`Generator.tick`."""

    kind: TickKind
    result: MpcResult | None = None
    t_ns: int | None = None         # ROS time t_k of the sample
    publish_plan: bool = False      # False for a PLAN: the stand-still plan is implausible too
    time_jump: bool = False         # ROS time jumped: the caller forgets its input stamps


@dataclass
class Diagnosis:
    """The /diagnostics status of a tick."""

    level: Level
    message: str
    values: dict[str, Any] = field(default_factory=dict)
