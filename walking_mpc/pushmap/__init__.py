# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The push map: the largest survivable push over the phases of a gait cycle and 8 directions.

:mod:`walking_mpc.pushmap.grid` holds the cells, the walks (LIPM or MuJoCo), the bisection and
the capturability bounds; :mod:`walking_mpc.pushmap.report` the ``walking-mpc pushmap``
command (heat maps, markdown table, JSON).
"""
from .grid import (bisect, capture_bounds, cell_survives, DIRECTIONS, formulation_label,
                   phases_of, PushMap, run_pushmap)

__all__ = ['bisect', 'capture_bounds', 'cell_survives', 'DIRECTIONS', 'formulation_label',
           'phases_of', 'PushMap', 'run_pushmap']
