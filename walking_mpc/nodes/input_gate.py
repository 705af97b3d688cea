# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
The input gate of the nodes: header checks, drop counting and reasons, one throttled warning.

Every stamped input of a node passes :meth:`InputGate.accept` before it is parsed. A message
is dropped (counted in ``dropped[topic]``, its reason in ``reasons[topic]``, a warning
throttled to one per ``WARN_PERIOD``) when:

- its ``header.frame_id`` is not the gate's frame (when the gate has one);
- its stamp is not a normalised Time (sec >= 0, 0 <= nanosec < 1e9);
- it is stamped more than ``future_tolerance`` ahead of now (when set), so that one badly
  stamped message cannot block a topic;
- it is older than the last accepted stamp of its topic (when ``ordered``): out of order;
- it is older than ``timeout`` (when set and the topic is aged).

A stamp of zero can be read as "now" (``zero_is_now``). The node records the stamp of a
message it used with :meth:`InputGate.commit` (a message refused later, by its content, does
not move the topic's clock), reports its own refusals with :meth:`InputGate.drop`, and
forgets the stamps with :meth:`InputGate.reset` when time jumps back. :meth:`values` gives the
``dropped.<topic>`` and ``dropped.<topic>.reason`` diagnostics; ``on_drop(topic, reason)`` is
called for every drop (a node raises its ``/diagnostics`` above OK with it: no drop is silent).
"""
from __future__ import annotations

import time
from typing import Callable, Iterable

from walking_mpc.exceptions import StateError
from walking_mpc.nodes.msgs.time import checked_stamp_ns, seconds_to_ns

WARN_PERIOD = 1.0   # [s] throttle of the nodes' warnings (drops and the others)
_GATE_DEFAULT = object()   # accept(future_tolerance=...) not given: the gate's own bound


class InputGate:
    """
    Header checks and drop counters of a node's inputs.

    :param frame_id: Expected ``header.frame_id`` (None: not checked).
    :param timeout: Largest age [s] of an aged input (None: no age check).
    :param logger: The node's logger (``get_logger()``).
    :param topics: Topics counted from the start (others are added on first use).
    :param future_tolerance: Largest lead [s] of a stamp over now (None: no check).
    :param ordered: Refuse a stamp older than the topic's last committed one.
    :param timeout_name: Name of ``timeout`` in the drop reasons (the node's parameter).
    :param future_name: Name of ``future_tolerance`` in the drop reasons.
    :param on_drop: Called with ``(topic, reason)`` for every drop.
    """

    def __init__(self, frame_id: str | None, timeout: float | None, logger,
                 topics: Iterable[str] = (), future_tolerance: float | None = None,
                 ordered: bool = True, timeout_name: str = 'timeout',
                 future_name: str = 'tolerance',
                 on_drop: Callable[[str, str], None] | None = None):
        self.frame_id = frame_id
        self.timeout = timeout
        self.future_tolerance = future_tolerance
        self.ordered = ordered
        self.timeout_name, self.future_name = timeout_name, future_name
        self._logger = logger
        self._on_drop = on_drop
        self._warned: dict[str, float] = {}     # topic -> monotonic time of its last warning
        self.dropped: dict[str, int] = {}
        self.reasons: dict[str, str] = {}
        self.last_stamp: dict[str, int] = {}
        for topic in topics:
            self.dropped[topic] = 0
            self.reasons[topic] = ''

    def drop(self, topic: str, reason: str) -> None:
        """Count a dropped message of ``topic`` with its reason and warn (throttled)."""
        self.dropped[topic] = self.dropped.get(topic, 0) + 1
        self.reasons[topic] = reason
        # throttled here: rclpy's own throttle inspects the caller's frame on every call
        # (about 0.4 ms), which a flood of bad messages would pay per message
        now = time.monotonic()
        last = self._warned.get(topic)
        if last is None or now - last >= WARN_PERIOD:
            self._warned[topic] = now
            self._logger.warning(f'dropped {topic}: {reason}')
        if self._on_drop is not None:
            self._on_drop(topic, reason)

    def log(self, events) -> None:
        """
        Log a core's events (:class:`walking_mpc.verdicts.Event`) and count its drops.

        An event with a key is logged at most once per ``WARN_PERIOD`` (per key).
        """
        for event in events:
            if event.drop is not None:
                self.drop(event.drop, event.text)
                continue
            if event.key:
                now, last = time.monotonic(), self._warned.get('event.' + event.key)
                if last is not None and now - last < WARN_PERIOD:
                    continue
                self._warned['event.' + event.key] = now
            if event.level.name == 'ERROR':     # rclpy: one severity per call site
                self._logger.error(event.text)
            else:
                self._logger.warning(event.text)

    def accept(self, topic: str, header, now: int, zero_is_now: bool = False,
               aged: bool = True, future_tolerance: float | None | object = _GATE_DEFAULT,
               framed: bool = True) -> int | None:
        """
        Check a message header.

        :param topic: The input topic (counter key).
        :param header: ``std_msgs/Header``.
        :param now: Current ROS time [ns].
        :param zero_is_now: Read a zero stamp as ``now``.
        :param aged: Apply ``timeout`` to this message.
        :param future_tolerance: This topic's lead bound [s] (None: none; default: the gate's).
        :param framed: Check ``header.frame_id`` (False for messages without a frame).
        :return: The stamp [ns], or None (dropped, counted).
        """
        if framed and self.frame_id is not None and header.frame_id != self.frame_id:
            self.drop(topic, f'frame {header.frame_id!r} is not {self.frame_id!r}')
            return None
        try:
            stamp = checked_stamp_ns(header.stamp)
        except StateError as exc:
            self.drop(topic, str(exc))
            return None
        if stamp == 0 and zero_is_now:
            stamp = now
        tolerance = self.future_tolerance if future_tolerance is _GATE_DEFAULT else \
            future_tolerance
        if tolerance is not None and stamp - now > seconds_to_ns(tolerance):
            self.drop(topic, f'stamp {stamp * 1e-9:.3f} s is in the future (now '
                      f'{now * 1e-9:.3f} s, {self.future_name} {tolerance} s)')
            return None
        last = self.last_stamp.get(topic)
        if self.ordered and last is not None and stamp < last:
            self.drop(topic, f'stamp {stamp * 1e-9:.3f} s is older than the last accepted '
                      f'{last * 1e-9:.3f} s (out of order)')
            return None
        if aged and self.timeout is not None:
            age = (now - stamp) * 1e-9
            if age > self.timeout:
                self.drop(topic, f'stale: {age:.3f} s old > {self.timeout_name} '
                          f'{self.timeout} s')
                return None
        return stamp

    def commit(self, topic: str, stamp: int) -> None:
        """Record the stamp [ns] of a message used (the topic's clock for ``ordered``)."""
        self.last_stamp[topic] = stamp

    def reset(self) -> None:
        """Forget the last stamps (ROS time jumped back)."""
        self.last_stamp.clear()

    def values(self) -> dict[str, object]:
        """``{'dropped.<topic>': count, 'dropped.<topic>.reason': reason}`` in topic order."""
        out: dict[str, object] = {}
        for topic, count in self.dropped.items():
            out[f'dropped.{topic}'] = count
            out[f'dropped.{topic}.reason'] = self.reasons.get(topic, '')
        return out
