# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Exception hierarchy of walking_mpc.

Every error the core raises derives from :class:`WalkingMpcError`, so a control loop can catch
that one type, report it and keep running; anything else is a bug and propagates. A failed QP
solve is not an exception: ``WalkingMpc.step`` returns a fallback plan and says why.
"""


class WalkingMpcError(Exception):
    """Base class of every error raised on purpose by walking_mpc."""


class ConfigError(WalkingMpcError, ValueError):
    """A parameter value breaks a rule (range, type, cross-field consistency)."""

    def __init__(self, name: str, value, rule: str):
        self.name = name
        self.value = value
        self.rule = rule
        super().__init__(f'parameter {name!r} = {value!r} refused: {rule}')


class StateError(WalkingMpcError, ValueError):
    """A state or input is malformed: wrong shape, not finite, wrong frame, stale."""


class PlanError(WalkingMpcError, ValueError):
    """A footstep plan breaks a validation rule; the message names the step and the rule."""

    def __init__(self, message: str, step: int | None = None, rule: str = ''):
        self.step = step
        self.rule = rule
        super().__init__(message)


class FrameNotFound(WalkingMpcError, KeyError):
    """A frame name does not exist in the robot model."""


class TickError(WalkingMpcError, ValueError):
    """A tick index the timeline cannot take (already solved: time runs forward only)."""
