# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
rosbag2 recorder and reader without the rosbag2 C++ stack.

The recorder node subscribes with ``raw=True``, so each callback receives the serialized CDR
bytes exactly as published, and appends them unchanged through a rosbags ``Writer``
(:class:`~walking_mpc.tools.bagfile.DurableWriter`) to a standard rosbag2 bag: MCAP storage,
metadata version 9 and, per connection, the message definition and RIHS01 type hash of the
ROS 2 Jazzy typestore. Such a bag opens in ``ros2 bag info``/``play``, Foxglove and
PlotJuggler. Timestamps are the node's ROS time at reception [ns] (simulated time with
``use_sim_time``).

Every ``flush_period`` (parameter, default 1 s), and whenever more than
:data:`MAX_PENDING_BYTES` are waiting, the bag is checkpointed: complete on disk (chunk,
summary, footer, ``metadata.yaml``), so a SIGKILL loses at most the last period. A write error
(disk full, file too large) leaves the bag of the last checkpoint, is logged once and stops
the recording; the CLI then exits with status 1. ``bag_recorder --reindex BAG`` rebuilds a bag
whose last checkpoint was torn (see :mod:`walking_mpc.tools.bagfile`).

:func:`read_bag` reads any bag back with :class:`rosbags.highlevel.AnyReader` and deserializes
it, for plots and tests.

CLI::

    bag_recorder -o OUTDIR TOPIC[:TYPE] ...   # TYPE like geometry_msgs/msg/PointStamped
    bag_recorder -o OUTDIR --all              # every topic of walking_mpc.tools.topics
    bag_recorder --reindex BAG                # rebuild a bag left by a crash
"""
from __future__ import annotations

import argparse
import importlib
from pathlib import Path
import sys
from typing import Any, Callable, Mapping

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_typestore, Stores

from walking_mpc.nodes import ros_params, spin_node, startup_error
from walking_mpc.tools.bagfile import BagWriteError, DurableWriter, reindex_bag
from walking_mpc.tools.topics import WALKING_MPC_TOPICS  # noqa: F401 (the table, re-exported)

NODE_NAME = 'bag_recorder'

#: Bytes waiting in memory that trigger a checkpoint before the period ends.
MAX_PENDING_BYTES = 16 * 2 ** 20

#: The recorder's parameters: (name, default, metadata) as in :mod:`walking_mpc.params`.
RECORDER_SPECS: list[ros_params.Spec] = [
    ('flush_period', 1.0, {
        'unit': 's', 'low': 0.01, 'high': 3600.0, 'positive': True, 'read_only': True,
        'description': 'Period of the checkpoints that make the bag complete on disk (a crash '
                       'loses at most this much)'}),
]


def message_class(msgtype: str):
    """
    Import the rclpy message class of a type name.

    :param msgtype: ``pkg/msg/Name``.
    :return: The generated Python class.
    :raises ValueError: If the name is malformed or the package is not installed.
    """
    parts = msgtype.split('/')
    if len(parts) != 3 or parts[1] != 'msg':
        raise ValueError(f'message type {msgtype!r} is not of the form pkg/msg/Name')
    try:
        return getattr(importlib.import_module(f'{parts[0]}.msg'), parts[2])
    except (ImportError, AttributeError):
        raise ValueError(f'message type {msgtype!r} is not installed') from None


class BagRecorder(Node):
    """Record serialized messages of the given topics into an MCAP rosbag2 bag."""

    def __init__(self, output: str | Path, topics: Mapping[str, str],
                 depth: int = 100, on_failure: Callable[[str], None] | None = None,
                 **kwargs: Any):
        """
        Open the bag, checkpoint it (empty) and subscribe to every topic with ``raw=True``.

        :param output: Bag directory to create (must not exist).
        :param topics: ``{topic: 'pkg/msg/Name'}``; relative names resolve in the namespace.
        :param depth: History depth of the reliable subscriptions.
        :param on_failure: Called with the reason once a write error stopped the recording.
        :param kwargs: Forwarded to ``rclpy.node.Node``.
        :raises ValueError: For an unknown message type.
        :raises rosbags.rosbag2.WriterError: If the bag directory exists.
        :raises OSError: If the bag cannot be created.
        """
        super().__init__(NODE_NAME, **kwargs)
        ros_params.declare_specs(self, RECORDER_SPECS)
        self.flush_period = float(self.get_parameter('flush_period').value)
        self._typestore = get_typestore(Stores.ROS2_JAZZY)
        self.counts: dict[str, int] = {}
        self.failure = ''               # the write error that stopped the recording
        self._on_failure = on_failure
        classes = {topic: message_class(msgtype) for topic, msgtype in topics.items()}
        self._writer = DurableWriter(Path(output))
        self._writer.open()
        self._closed = False
        qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
        connections = {}
        for topic, msgtype in topics.items():
            name = self.resolve_topic_name(topic)
            connections[topic] = (name, self._writer.add_connection(
                name, msgtype, typestore=self._typestore))
            self.counts[name] = 0
        self._unflushed = False
        self.checkpoint()
        for topic, (name, connection) in connections.items():
            self.create_subscription(classes[topic], topic, self._make_callback(name, connection),
                                     qos, raw=True)
        self.flush_timer = self.create_timer(self.flush_period, self._on_flush)

    @property
    def checkpoints(self) -> int:
        """Checkpoints written so far (the bag is complete on disk after each)."""
        return self._writer.checkpoints

    @property
    def writer(self) -> DurableWriter:
        """Return the bag writer; its ``file.pwrite`` is the seam for write-error tests."""
        return self._writer

    def _make_callback(self, name: str, connection):
        def on_message(data: bytes) -> None:
            if self._closed:
                return
            self._writer.write(connection, self.get_clock().now().nanoseconds, data)
            self.counts[name] += 1
            self._unflushed = True
            if self._writer.pending_bytes > MAX_PENDING_BYTES:
                self.checkpoint()
        return on_message

    def _on_flush(self) -> None:
        if self._unflushed:
            self.checkpoint()

    def checkpoint(self) -> bool:
        """
        Make the bag complete on disk now; on a write error stop recording and report.

        :return: Whether the bag is recording still.
        """
        if self._closed:
            return False
        try:
            self._writer.checkpoint()
        except BagWriteError as exc:
            self._fail(exc)
            return False
        self._unflushed = False
        return True

    def _fail(self, exc: OSError) -> None:
        self._closed = True
        self._writer.abort()
        total = sum(self.counts.values())
        self.failure = (f'writing {self._writer.path} failed ({exc.strerror or exc}): '
                        f'recording stopped; the bag holds what was received up to the last '
                        f'flush ({total} messages received in all)')
        self.get_logger().error(self.failure)
        if self._on_failure is not None:
            self._on_failure(self.failure)

    def close(self) -> None:
        """Finish the bag (a last checkpoint, ``metadata.yaml``); idempotent."""
        if not self._closed:
            self._closed = True
            try:
                self._writer.close()
            except BagWriteError as exc:
                self._closed = False
                self._fail(exc)

    def destroy_node(self) -> None:
        """Close the bag, then destroy the node."""
        self.close()
        super().destroy_node()


def read_bag(path: str | Path) -> dict[str, list[tuple[float, Any]]]:
    """
    Read and deserialize every message of a rosbag2 bag.

    :param path: Bag directory.
    :return: ``{topic: [(t [s], message)]}`` in log-time order; messages are rosbags
        dataclasses with the ROS field names.
    """
    out: dict[str, list[tuple[float, Any]]] = {}
    with AnyReader([Path(path)], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for connection in reader.connections:
            out.setdefault(connection.topic, [])
        for connection, timestamp, rawdata in reader.messages():
            msg = reader.deserialize(rawdata, connection.msgtype)
            out[connection.topic].append((timestamp * 1e-9, msg))
    return out


def parse_topics(specs: list[str], record_all: bool) -> dict[str, str]:
    """
    Turn CLI topic arguments into ``{topic: type}``.

    :param specs: ``TOPIC`` (a walking_mpc topic) or ``TOPIC:pkg/msg/Name``.
    :param record_all: Add every topic of :data:`WALKING_MPC_TOPICS`.
    :return: The topics to record.
    :raises ValueError: For a topic without a known type.
    """
    topics = dict(WALKING_MPC_TOPICS) if record_all else {}
    for spec in specs:
        topic, _, msgtype = spec.partition(':')
        if not msgtype:
            msgtype = WALKING_MPC_TOPICS.get(topic) or WALKING_MPC_TOPICS.get(topic.lstrip('/'))
            if msgtype is None:
                raise ValueError(f'no type known for {topic!r}: write {topic}:pkg/msg/Name')
        topics[topic] = msgtype
    return topics


def main(args: list[str] | None = None) -> int:
    """
    Record topics until Ctrl-C.

    :param args: Command line (default ``sys.argv``), ROS arguments allowed after --ros-args.
    :return: Exit status.
    """
    argv = sys.argv if args is None else args
    parser = argparse.ArgumentParser(prog='bag_recorder', description=__doc__.split('\n\n')[0])
    parser.add_argument('-o', '--output', help='bag directory to create')
    parser.add_argument('--all', action='store_true', help='record every walking_mpc topic')
    parser.add_argument('--reindex', metavar='BAG',
                        help='rebuild a bag left incomplete by a crash, then exit')
    parser.add_argument('topics', nargs='*', help='TOPIC or TOPIC:pkg/msg/Name')
    options = parser.parse_args(remove_ros_args(argv)[1:])
    if options.reindex:
        try:
            count, damaged = reindex_bag(options.reindex)
        except (OSError, ValueError) as exc:
            print(startup_error(exc, 'bag_recorder'), file=sys.stderr)
            return 1
        print(f'{options.reindex}: complete, {count} messages'
              + (f'; the damaged original is {damaged}' if damaged else ' (it was already)'))
        return 0
    if not options.output:
        parser.error('give -o/--output (or --reindex BAG)')
    try:
        topics = parse_topics(options.topics, options.all)
    except ValueError as exc:
        parser.error(str(exc))
    if not topics:
        parser.error('give topics or --all')

    made = []

    def stop(reason: str) -> None:
        made[0].context.try_shutdown()

    def make_recorder() -> BagRecorder:
        node = BagRecorder(options.output, topics, on_failure=stop)
        made.append(node)
        node.get_logger().info(f'recording {sorted(node.counts)} to {options.output}, '
                               f'complete on disk every {node.flush_period} s')
        return node

    spin_node(make_recorder, argv)
    if made and made[0].failure:
        print(f'bag_recorder: error: {made[0].failure}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
