"""
walking_mpc: walking pattern generation by linear MPC with online foot repositioning.

The core (this package without ``nodes`` and ``tools``) is plain NumPy/SciPy/QP-solver code
with no ROS import; the ROS 2 nodes in ``walking_mpc.nodes`` convert messages to its calls.
"""
from .exceptions import (ConfigError, FrameNotFound, InfeasibleError, PlanError, StateError,
                         WalkingMpcError)
from .footsteps import Footstep, FootstepPlan, Timeline, load_plan, straight_plan, validate_plan
from .lipm import build_preview, capture_point, integrate, omega, zmp_from_state
from .params import (GaitParams, LipmParams, MpcParams, PenaltyParams, WalkingConfig,
                     load_config)

__all__ = [
    'ConfigError', 'FrameNotFound', 'InfeasibleError', 'PlanError', 'StateError',
    'WalkingMpcError', 'Footstep', 'FootstepPlan', 'Timeline', 'load_plan', 'straight_plan',
    'validate_plan', 'build_preview', 'capture_point', 'integrate', 'omega', 'zmp_from_state',
    'GaitParams', 'LipmParams', 'MpcParams', 'PenaltyParams', 'WalkingConfig', 'load_config',
]
