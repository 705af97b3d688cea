# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The parameters of :class:`walking_mpc.generator.Generator` (pure, no ROS).

Its own (:class:`GeneratorParams`), the estimate gate's (``estimator.*``,
:class:`~walking_mpc.estimation.EstimateGateParams`) and the plausibility limits
(``plausibility.*``, :class:`~walking_mpc.plausibility.PlanLimits`), as flat ``name: value``
parameters next to the ``group.field`` ones of :class:`~walking_mpc.params.WalkingConfig`.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from .estimation import EstimateGateParams
from .params import ParamGroup, param
from .plausibility import PlanLimits


@dataclass(frozen=True)
class GeneratorParams(ParamGroup):
    """Parameters of the pattern generator around the core (the core uses WalkingConfig)."""

    state_timeout: float = param(0.3, 'A com_state or zmp_measured older than this is dropped',
                                 's', 0.001, 60.0, positive=True)
    plan_file: str = param('', 'Footstep plan (YAML/JSON) walked from start-up; a relative path '
                           'is looked up in the config directory; empty = stand',
                           read_only=True)
    cmd_vel_timeout: float = param(0.5, 'A velocity goal older than this stops the walk (finish '
                                   'the step, close the feet, stand); 0 = never', 's', 0.0,
                                   3600.0)
    wait_for_estimate: bool = param(True, 'Start ticking (and walking) once a com_state has '
                                    'arrived and com_trajectory has a subscriber; before, only '
                                    '/diagnostics (WARN); false: open loop from start-up')
    autostart: bool = param(True, 'Configure and activate the managed (lifecycle) node at '
                            'start-up; false: wait for the configure and activate transitions',
                            read_only=True)
    lead_lateness: float = param(0.5, 'A tick later than this fraction of T after its sample '
                                 'plans for the next sample (published before that sample '
                                 'starts); 1 = never', '', 0.0, 1.0)
    max_plan_steps: int = param(500, 'Footstep plans with more steps (points or joint_names), or '
                                'more than 1 KiB per step serialized, are refused before they '
                                'are deserialised', '', 2, 100000)
    input_depth: int = param(50, 'com_state and zmp_measured kept between two ticks (keep-last '
                             'QoS depth; inputs are taken at the tick, at most this many per '
                             'topic, whatever their rate)', '', 1, 1000, read_only=True)
    cmd_vel_max_linear: float = param(1.0, 'Plausibility bound on |(linear.x, linear.y)| of a '
                                      'cmd_vel: a larger one is refused (the step limits clamp '
                                      'what is below, reported)', 'm/s', 0.01, 100.0)
    cmd_vel_max_angular: float = param(3.0, 'Plausibility bound on |angular.z| of a cmd_vel: a '
                                       'larger one is refused', 'rad/s', 0.01, 100.0)
    notice_hold: float = param(2.0, 'An event (drop, open-loop tick, stall, time jump, clamp, '
                               'override) keeps /diagnostics at WARN with its reason this long',
                               's', 0.1, 60.0)
    time_jump: float = param(1.0, 'ROS time moving on by more than this between two ticks '
                             '(a stall, a /clock jump), or back, is a time jump: no plan until '
                             'the next estimate, which re-initialises the generator standing '
                             'there (WARN)', 's', 0.01, 3600.0, positive=True)


ESTIMATOR_PREFIX = 'estimator.'
PLAUSIBILITY_PREFIX = 'plausibility.'
#: Parameters that make the robot safe; a change at runtime is logged (WARN) and keeps
#: /diagnostics at WARN while they differ from their start-up values.
SAFETY_PARAMETERS = ('state_timeout', 'cmd_vel_timeout', 'cmd_vel_max_linear',
                     'cmd_vel_max_angular', 'max_plan_steps', 'estimator.future_tolerance',
                     'estimator.innovation_position', 'estimator.innovation_velocity',
                     'estimator.innovation_acceleration', 'estimator.innovation_blend',
                     'estimator.innovation_reject_ratio', 'estimator.innovation_timeout',
                     'estimator.reinit_distance', 'estimator.resync_gap',
                     'estimator.consistency_window', 'estimator.consistency_tolerance',
                     'mpc.fall_timeout', 'mpc.stop_after_failures', 'mpc.divergence_margin')
_GROUPS = ((GeneratorParams, ''), (EstimateGateParams, ESTIMATOR_PREFIX),
           (PlanLimits, PLAUSIBILITY_PREFIX))


def settings_specs() -> list[tuple[str, Any, dict]]:
    """``[(name, default, metadata)]``: own, ``estimator.*`` and ``plausibility.*`` fields."""
    return [(prefix + f.name, getattr(group(), f.name), dict(f.metadata))
            for group, prefix in _GROUPS for f in dataclasses.fields(group)]


def split_values(values: dict[str, Any]) -> tuple[dict, dict, dict, dict]:
    """
    Split flat parameter values by owner.

    :return: ``(generator, estimator, plausibility, config)``: the first three keyed by field
        name (prefix removed), the last flat ``group.field`` for ``WalkingConfig.from_flat``.
    """
    parts: tuple[dict, dict, dict, dict] = ({}, {}, {}, {})
    names = [(prefix, {f.name for f in dataclasses.fields(g)}) for g, prefix in _GROUPS]
    for key, value in values.items():
        for i, (prefix, fields) in enumerate(names):
            if key.startswith(prefix) and key[len(prefix):] in fields:
                parts[i][key[len(prefix):]] = value
                break
        else:
            parts[3][key] = value
    return parts
