# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
``/diagnostics`` of every node: one DiagnosticArray with one status, filled in place.

One key style for all nodes: lowercase snake_case words, groups joined by ``.``
(``dropped.<topic>``, ``dropped.<topic>.reason``, ``estimate.verdict``,
``left_sole.position_error``); values in SI units (s, m, rad, m/s), never in the key. Values are
written with ``str()`` (floats formatted by the node where it matters).
"""
from __future__ import annotations

import re
from typing import Any, Mapping, Sequence

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from .time import fill_stamp

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR
KEY_STYLE = re.compile(r'[a-z][a-z0-9_]*(\.[a-z0-9_/]+)*')


def check_key(key: str) -> str:
    """
    Check a diagnostics key against the house style.

    :param key: The key.
    :return: ``key``.
    :raises ValueError: If it does not match ``KEY_STYLE`` (a programming error).
    """
    if not KEY_STYLE.fullmatch(key):
        raise ValueError(f'diagnostics key {key!r} breaks the key style {KEY_STYLE.pattern}')
    return key


class DiagnosticsBuffer:
    """
    A ``/diagnostics`` array of one named status, allocated once and filled per publication.

    The KeyValue objects are kept while the keys stay the same (in order); another key set
    rebuilds them. Publishing the same object again is safe (rclpy serialises at publish()).

    :param name: Status name (``<node>: <part>``).
    :param keys: Keys in order, or None (taken from the first :meth:`fill`).
    :param hardware_id: Status hardware id.
    """

    def __init__(self, name: str, keys: Sequence[str] | None = None,
                 hardware_id: str = 'walking_mpc'):
        self.status = DiagnosticStatus(name=name, hardware_id=hardware_id)
        self.msg = DiagnosticArray(status=[self.status])
        self._keys: tuple = ()
        if keys is not None:
            self._set_keys(tuple(keys))

    def _set_keys(self, keys: tuple) -> None:
        self._keys = tuple(check_key(k) for k in keys)
        self.status.values = [KeyValue(key=k) for k in keys]

    @property
    def keys(self) -> tuple:
        """The keys in order."""
        return self._keys

    def fill(self, stamp_ns: int, level: int, message: str,
             values: Mapping[str, Any]) -> DiagnosticArray:
        """
        Write a status.

        :param stamp_ns: ``header.stamp`` [ns].
        :param level: OK, WARN or ERROR.
        :param message: One line.
        :param values: ``{key: value}`` (written with ``str``).
        :return: The array (the same object while the keys stay the same).
        """
        keys = tuple(values)
        if keys != self._keys:
            self._set_keys(keys)
        status = self.status
        status.level, status.message = level, message
        for kv, v in zip(status.values, values.values()):
            kv.value = v if isinstance(v, str) else str(v)
        fill_stamp(self.msg.header.stamp, stamp_ns)
        return self.msg
