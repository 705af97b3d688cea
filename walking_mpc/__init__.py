# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
walking_mpc: walking pattern generation by linear MPC with online foot repositioning.

The core (this package without ``nodes`` and ``tools``) is plain NumPy/SciPy/QP-solver code
with no ROS import; the ROS 2 nodes in ``walking_mpc.nodes`` convert messages to its calls.
From a notebook::

    from walking_mpc import WalkingMpc, WalkingConfig, straight_plan
    mpc = WalkingMpc(WalkingConfig(), straight_plan(10, 0.04, WalkingConfig().gait))
    res = mpc.step()            # res.plan (zmp, jerk, com, footsteps), res.report (found, ...)
"""
from .exceptions import (ConfigError, FrameNotFound, PlanError, StateError, TickError,
                         WalkingMpcError)
from .footsteps import Footstep, FootstepPlan, Timeline, load_plan, straight_plan, validate_plan
from .lipm import build_preview, capture_point, integrate, omega, zmp_from_state
from .mpc import WalkingMpc
from .params import (GaitParams, LipmParams, MpcParams, PenaltyParams, WalkingConfig,
                     load_config)
from .result import MpcResult, Plan, StepReport, TickReport
from .supports import support_polygons


def __getattr__(name):
    """Import ``simulate`` on first use (the simulation module is the heaviest import)."""
    if name == 'simulate':
        from .simulation import simulate
        return simulate
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')


__all__ = [
    'ConfigError', 'FrameNotFound', 'PlanError', 'StateError', 'TickError', 'WalkingMpcError',
    'Footstep', 'FootstepPlan', 'Timeline', 'load_plan', 'straight_plan', 'validate_plan',
    'build_preview', 'capture_point', 'integrate', 'omega', 'zmp_from_state',
    'GaitParams', 'LipmParams', 'MpcParams', 'PenaltyParams', 'WalkingConfig', 'load_config',
    'WalkingMpc', 'MpcResult', 'Plan', 'TickReport', 'StepReport', 'support_polygons',
    'simulate',
]
