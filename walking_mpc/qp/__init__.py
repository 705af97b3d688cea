# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
