# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""Generated footstep plans (straight or turning walks)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..geometry import rotation
from ..params import GaitParams
from .plan import Footstep, FootstepPlan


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


__all__ = ['straight_plan']
