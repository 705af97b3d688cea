# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""Constants of the tests read from the core's defaults, never re-declared."""
from walking_mpc.params import LipmParams

LIPM = LipmParams()
G = LIPM.gravity           # [m/s^2]
C_Z = LIPM.com_height      # [m]
MASS = LIPM.mass           # [kg]
