# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
QP solver backends behind one interface, one file each (qpsolvers' layout and signs).

``daqp`` (dual active set; a persistent workspace reused across ticks, warm active set),
``proxsuite`` (ProxQP dense on the jerk variable, duality-gap check and explicit tolerances,
see the README's Solvers section), ``quadprog`` (Goldfarb-Idnani, cold). Each backend imports
its package when created, so a missing optional solver only fails when it is selected.
"""
from __future__ import annotations

from ...exceptions import ConfigError
from .base import FINITE_INF, Backend, QpSolution, check_solution
from .daqp_ import DaqpBackend
from .proxsuite_ import ProxsuiteBackend
from .quadprog_ import QuadprogBackend

BACKENDS = {'daqp': DaqpBackend, 'proxsuite': ProxsuiteBackend, 'quadprog': QuadprogBackend}


def make_backend(name: str, tolerance: float = 1e-9, max_iterations: int = 1000) -> Backend:
    """
    Create a backend by name.

    :raises ConfigError: If the name is unknown or its package is not installed.
    """
    if name not in BACKENDS:
        raise ConfigError('mpc.solver', name, f'unknown backend, expected one of {list(BACKENDS)}')
    try:
        return BACKENDS[name](tolerance, max_iterations)
    except ImportError as exc:
        raise ConfigError('mpc.solver', name, f'backend not installed: {exc}') from None


__all__ = ['Backend', 'QpSolution', 'check_solution', 'make_backend', 'BACKENDS', 'FINITE_INF',
           'DaqpBackend', 'ProxsuiteBackend', 'QuadprogBackend']
