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
import struct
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


_LENGTH = struct.Struct('<I').pack
_PADS = (b'', b'\0\0\0', b'\0\0', b'\0')      # to the next multiple of 4, by length % 4


def _cdr_string(text: str) -> bytes:
    """CDR string at a 4-aligned offset: uint32 length (with the NUL), bytes, NUL, padding."""
    data = text.encode()
    n = len(data) + 1
    return b''.join((_LENGTH(n), data, b'\0', _PADS[n % 4]))


class DiagnosticsBuffer:
    """
    A ``/diagnostics`` array of one named status, allocated once and filled per publication.

    :meth:`update` keeps the values; :attr:`msg` writes them into the message objects (the
    KeyValue objects are kept while the keys stay the same, in order) and :meth:`serialized`
    writes them straight to CDR (a DiagnosticArray has no fixed layout, but every string of it
    starts 4-aligned, so the keys are encoded once). Publishing the same object again is safe
    (rclpy serialises at publish()).

    :param name: Status name (``<node>: <part>``).
    :param keys: Keys in order, or None (taken from the first :meth:`update`).
    :param hardware_id: Status hardware id.
    """

    def __init__(self, name: str, keys: Sequence[str] | None = None,
                 hardware_id: str = 'walking_mpc'):
        self.status = DiagnosticStatus(name=name, hardware_id=hardware_id)
        self._msg = DiagnosticArray(status=[self.status])
        self._keys: tuple = ()
        self._key_chunks: list[bytes] = []
        self._name = _cdr_string(name)
        self._hardware = _cdr_string(hardware_id)
        self._stamp_ns = 0
        self._level = OK
        self._message = ''
        self._values: list[str] = []
        self._stale = False                 # the message objects lag behind the values
        if keys is not None:
            self._set_keys(tuple(keys))

    def _set_keys(self, keys: tuple) -> None:
        self._keys = tuple(check_key(k) for k in keys)
        self._key_chunks = [_cdr_string(k) for k in keys]
        self.status.values = [KeyValue(key=k) for k in keys]

    @property
    def keys(self) -> tuple:
        """The keys in order."""
        return self._keys

    def update(self, stamp_ns: int, level: int, message: str,
               values: Mapping[str, Any]) -> 'DiagnosticsBuffer':
        """
        Keep a status (written out by :attr:`msg` or :meth:`serialized`).

        :param stamp_ns: ``header.stamp`` [ns].
        :param level: OK, WARN or ERROR.
        :param message: One line.
        :param values: ``{key: value}`` (written with ``str``).
        :return: ``self``.
        """
        keys = tuple(values)
        if keys != self._keys:
            self._set_keys(keys)
        self._stamp_ns, self._level, self._message = int(stamp_ns), level, message
        self._values = [v if isinstance(v, str) else str(v) for v in values.values()]
        self._stale = True
        return self

    def fill(self, stamp_ns: int, level: int, message: str,
             values: Mapping[str, Any]) -> DiagnosticArray:
        """
        Write a status into the message (the arguments of :meth:`update`).

        :return: The array (the same object while the keys stay the same).
        """
        return self.update(stamp_ns, level, message, values).msg

    @property
    def msg(self) -> DiagnosticArray:
        """The array holding the last status."""
        if self._stale:
            status = self.status
            status.level, status.message = self._level, self._message
            for kv, v in zip(status.values, self._values):
                kv.value = v
            fill_stamp(self._msg.header.stamp, self._stamp_ns)
            self._stale = False
        return self._msg

    def serialized(self) -> bytes:
        """
        Return the CDR image of :attr:`msg` (``publish()`` without rclpy's conversion).

        :return: Little-endian CDR bytes that deserialize to :attr:`msg`.
        """
        sec, nanosec = divmod(self._stamp_ns, 1_000_000_000)
        parts = [b'\x00\x01\x00\x00', struct.pack('<iI', sec, nanosec),
                 _cdr_string(self._msg.header.frame_id), _LENGTH(1),
                 self._level + b'\0\0\0', self._name, _cdr_string(self._message),
                 self._hardware, _LENGTH(len(self._values))]
        for key, value in zip(self._key_chunks, self._values):
            parts.append(key)
            parts.append(_cdr_string(value))
        return b''.join(parts)
