# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The QP handed from a formulation to a backend, and the small values that travel with it.

Every formulation is written as

    minimize 1/2 x^T P x + q^T x   s.t.  lb <= x <= ub,   lo <= A x <= hi

with ``INF`` (``np.inf``) for "no bound"; each backend maps it to its own finite infinity.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np

INF = np.inf          # "no bound", the one value used by the formulations

_versions = itertools.count(1)


def new_version() -> int:
    """Return a number never returned before: the identity of a Hessian's content."""
    return next(_versions)


@dataclass
class Qp:
    """One QP instance (see the module docstring); ``A``, ``lo``, ``hi`` are None without rows."""

    P: np.ndarray
    q: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    A: np.ndarray | None = None
    lo: np.ndarray | None = None
    hi: np.ndarray | None = None
    # the same number iff P is the same matrix (a persistent backend then skips re-factoring);
    # -1: unknown, always handed over
    P_version: int = -1
    scale: bool = True        # let the backend Jacobi-scale it ((16) is solved unscaled)
    data: Any = None          # what the formulation needs to decode x (its own type)
    A_version: int = -1       # as P_version, for A (the rows of (16) kept through an F-F DS)

    @property
    def n(self) -> int:
        """Number of variables."""
        return len(self.q)

    @property
    def has_rows(self) -> bool:
        """Tell whether there are general rows."""
        return self.A is not None and self.A.shape[0] > 0


@dataclass
class Affine:
    """The affine change of variable x = M x' + m (e.g. the jerk as variable, (4))."""

    M: np.ndarray
    m: np.ndarray


@dataclass
class ActiveSet:
    """Active bounds of a QP, for a warm start: ``state`` (n,) int8, -1 lower, +1 upper, 0 free."""

    state: np.ndarray

    @property
    def lower(self) -> np.ndarray:
        """Bool (n,): the lower bound is active."""
        return self.state < 0

    @property
    def upper(self) -> np.ndarray:
        """Bool (n,): the upper bound is active."""
        return self.state > 0

    @classmethod
    def from_multipliers(cls, z_box: np.ndarray) -> 'ActiveSet':
        """Active set of bound multipliers in qpsolvers' signs (z_box < 0: lower bound)."""
        return cls(np.sign(z_box).astype(np.int8))

    def take(self, index: np.ndarray) -> 'ActiveSet':
        """Active set of the variables ``index`` (a shift in time, a reordering)."""
        return ActiveSet(self.state[index])


__all__ = ['Qp', 'Affine', 'ActiveSet', 'INF', 'new_version']
