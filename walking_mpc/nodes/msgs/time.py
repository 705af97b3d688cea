# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Time conventions of the messages: ``builtin_interfaces`` Time and Duration as integer ns.

Times are integer nanoseconds internally. A Time is normalised (sec >= 0,
0 <= nanosec < 1e9); a Duration may be negative and is normalised the same way
(sec < 0, 0 <= nanosec < 1e9 for a negative one, as in ``footsteps/actual``).
"""
from __future__ import annotations

from builtin_interfaces.msg import Duration, Time

from walking_mpc.exceptions import StateError

NS = 1_000_000_000


def stamp_to_ns(stamp: Time) -> int:
    """
    Convert a ``builtin_interfaces/Time`` to integer nanoseconds.

    :param stamp: The stamp.
    :return: sec * 1e9 + nanosec.
    """
    return int(stamp.sec) * NS + int(stamp.nanosec)


def checked_stamp_ns(stamp: Time) -> int:
    """
    Return the nanoseconds of a normalised ``builtin_interfaces/Time``.

    :param stamp: The stamp (sec >= 0, 0 <= nanosec < 1e9).
    :return: sec * 1e9 + nanosec.
    :raises StateError: If the stamp is not normalised.
    """
    if stamp.sec < 0 or not 0 <= stamp.nanosec < NS:
        raise StateError(f'stamp ({stamp.sec} s, {stamp.nanosec} ns) is not normalised '
                         '(0 <= nanosec < 1e9, sec >= 0)')
    return stamp_to_ns(stamp)


def ns_to_stamp(t_ns: int) -> Time:
    """
    Convert integer nanoseconds (>= 0) to a ``builtin_interfaces/Time``.

    :param t_ns: Time [ns].
    :return: The stamp.
    """
    sec, nanosec = divmod(int(t_ns), NS)
    return Time(sec=sec, nanosec=nanosec)


def duration_to_ns(duration: Duration) -> int:
    """
    Convert a ``builtin_interfaces/Duration`` (possibly negative) to nanoseconds.

    :param duration: The duration.
    :return: sec * 1e9 + nanosec.
    """
    return int(duration.sec) * NS + int(duration.nanosec)


def ns_to_duration(d_ns: int) -> Duration:
    """
    Convert nanoseconds (any sign) to a normalised ``builtin_interfaces/Duration``.

    :param d_ns: Duration [ns].
    :return: Duration with 0 <= nanosec < 1e9.
    """
    sec, nanosec = divmod(int(d_ns), NS)
    return Duration(sec=sec, nanosec=nanosec)


def fill_stamp(stamp, t_ns: int):
    """
    Set a ``builtin_interfaces/Time`` or ``Duration`` in place (normalised, 0 <= nanosec < 1e9).

    :param stamp: The Time or Duration to update.
    :param t_ns: Time [ns] (>= 0 for a Time, any sign for a Duration).
    :return: ``stamp``.
    """
    stamp.sec, stamp.nanosec = divmod(int(t_ns), NS)
    return stamp


def seconds_to_ns(t: float) -> int:
    """
    Round seconds to integer nanoseconds.

    :param t: Time [s].
    :return: Time [ns].
    """
    return int(round(t * NS))
