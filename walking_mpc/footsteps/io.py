# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""Footstep plan files: YAML or JSON mappings to :class:`~walking_mpc.footsteps.FootstepPlan`."""
from __future__ import annotations

import json

import yaml

from ..exceptions import PlanError
from ..params import GaitParams
from .plan import Footstep, FootstepPlan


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


__all__ = ['plan_from_dict', 'load_plan']
