# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
Bags survive crashes (issue 12, item 6): SIGKILL, a full disk, a torn checkpoint.

Each bag is opened with two independent readers, rosbags (``read_bag``) and the ``mcap``
package's reader, and must hold an exact prefix of what was sent: nothing invented, nothing
reordered, and everything up to the last checkpoint.

* a recorder subprocess killed with SIGKILL after its checkpoint covered the first messages;
* a write error injected through the documented seam (``DurableFile.pwrite``) in the middle of
  a checkpoint, as a full disk does it (part written, then ``ENOSPC``);
* a recorder subprocess under ``RLIMIT_FSIZE``: the kernel refuses the write (``EFBIG``), the
  recorder reports it in one line and exits 1;
* files cut at every offset of a checkpoint's writes (a crash during the checkpoint) are
  rebuilt by ``bag_recorder --reindex``.
"""
import errno
import os
from pathlib import Path
import shutil
import signal
import subprocess

from mcap.reader import make_reader
import pytest

from helpers.process import bag_count as metadata_count, start_module, stop_process
from helpers.ros import spin_until

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


def mcap_messages(bag: Path) -> list:
    """(topic, log time, raw bytes) of every message, read by the mcap package."""
    (path,) = bag.glob('*.mcap')
    with path.open('rb') as fh:
        return [(channel.topic, message.log_time, message.data)
                for _, channel, message in make_reader(fh).iter_messages()]


def bag_x(bag: Path, topic: str = '/zmp') -> list:
    from walking_mpc.tools.recorder import read_bag
    return [m.point.x for _, m in read_bag(bag).get(topic, [])]


def start_recorder(domain_id: int, bag: Path, *args: str, preexec_fn=None) -> subprocess.Popen:
    return start_module('tools.recorder', domain_id, '-o', str(bag), *args, preexec_fn=preexec_fn)


def point(x: float):
    from geometry_msgs.msg import PointStamped
    msg = PointStamped()
    msg.header.frame_id = 'world'
    msg.point.x = x
    return msg


@pytest.mark.ros
def test_sigkill_leaves_a_bag_both_readers_open(ros_context, executor, domain_id, tmp_path):
    from geometry_msgs.msg import PointStamped
    from rclpy.node import Node

    bag = tmp_path / 'bag'
    proc = start_recorder(domain_id, bag, 'zmp', '--ros-args', '-p', 'flush_period:=0.2')
    talker = Node('kill_talker', context=ros_context)
    pub = talker.create_publisher(PointStamped, 'zmp', 100)
    executor.add_node(talker)
    try:
        assert spin_until(executor, lambda: pub.get_subscription_count() > 0
                          or proc.poll() is not None, 60.0)
        assert proc.poll() is None, proc.stdout.read()
        for k in range(20):
            pub.publish(point(float(k)))
        # wait until a checkpoint holds all 20 (its metadata.yaml says so), then 5 more, kill
        assert spin_until(executor, lambda: metadata_count(bag) == 20, 60.0)
        for k in range(20, 25):
            pub.publish(point(float(k)))
        spin_until(executor, lambda: False, 0.05)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        stop_process(proc)
        executor.remove_node(talker)
        talker.destroy_node()
    assert proc.returncode == -signal.SIGKILL
    xs = bag_x(bag)                                  # rosbags: metadata + complete summary
    assert 20 <= len(xs) <= 25
    assert xs == [float(k) for k in range(len(xs))]
    assert metadata_count(bag) == len(xs)
    raw = mcap_messages(bag)                         # the mcap package, independently
    assert [t for t, _, _ in raw] == ['/zmp'] * len(xs)
    assert [t for _, t, _ in raw] == sorted(t for _, t, _ in raw)


@pytest.mark.ros
def test_write_error_mid_checkpoint_keeps_the_last_checkpoint_and_stops(ros_context, executor,
                                                                        tmp_path):
    from geometry_msgs.msg import PointStamped
    from rclpy.node import Node

    from walking_mpc.tools.recorder import BagRecorder

    bag = tmp_path / 'bag'
    failures = []
    recorder = BagRecorder(bag, {'zmp': 'geometry_msgs/msg/PointStamped'},
                           on_failure=failures.append, context=ros_context,
                           parameter_overrides=[])
    talker = Node('full_talker', context=ros_context)
    pub = talker.create_publisher(PointStamped, 'zmp', 100)
    executor.add_node(recorder)
    executor.add_node(talker)
    try:
        recorder.destroy_timer(recorder.flush_timer)   # checkpoints only when called here
        assert spin_until(executor, lambda: pub.get_subscription_count() > 0, 10.0)
        for k in range(10):
            pub.publish(point(float(k)))
        assert spin_until(executor, lambda: recorder.counts['/zmp'] == 10, 10.0)
        assert recorder.checkpoint()
        size = (bag / 'bag.mcap').stat().st_size
        file = recorder.writer.file
        capacity = size + 100                       # the disk holds 100 more bytes
        refused = []

        def disk_full(fd, data, offset):            # what fits is written, then ENOSPC
            room = capacity - offset
            if room <= 0:
                refused.append(offset)
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            return os.pwrite(fd, bytes(data[:room]), offset)

        file.pwrite = disk_full
        for k in range(10, 20):
            pub.publish(point(float(k)))
        assert spin_until(executor, lambda: recorder.counts['/zmp'] == 20, 10.0)
        assert not recorder.checkpoint()
        assert refused == [capacity]                # after writing 100 bytes of the chunk
        for k in range(20, 25):                     # ignored once stopped
            pub.publish(point(float(k)))
        spin_until(executor, lambda: False, 0.2)
        assert recorder.counts['/zmp'] == 20
        assert not recorder.checkpoint()
    finally:
        recorder.destroy_node()                     # must not raise nor write again
        talker.destroy_node()
    assert len(failures) == 1 and 'No space left on device' in failures[0]
    assert recorder.failure == failures[0]
    assert (bag / 'bag.mcap').stat().st_size == size     # restored to the last checkpoint
    assert bag_x(bag) == [float(k) for k in range(10)]
    assert metadata_count(bag) == 10
    assert len(mcap_messages(bag)) == 10


@pytest.mark.ros
def test_file_size_limit_is_reported_in_one_line_and_the_bag_opens(ros_context, executor,
                                                                   domain_id, tmp_path):
    import resource

    from nav_msgs.msg import Path as PathMsg
    from geometry_msgs.msg import PoseStamped
    from rclpy.node import Node

    from walking_mpc.tools.recorder import read_bag

    limit = 96 * 1024

    def limit_file_size():                       # in the child: EFBIG beyond 96 KiB
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)

    bag = tmp_path / 'bag'
    proc = start_recorder(domain_id, bag, 'zmp_preview', '--ros-args', '-p',
                          'flush_period:=0.05', preexec_fn=limit_file_size)
    talker = Node('limit_talker', context=ros_context)
    pub = talker.create_publisher(PathMsg, 'zmp_preview', 100)
    executor.add_node(talker)
    sent = 0
    try:
        assert spin_until(executor, lambda: pub.get_subscription_count() > 0
                          or proc.poll() is not None, 60.0)
        assert proc.poll() is None, proc.stdout.read()
        while proc.poll() is None and sent < 200:     # about 6.4 kB each: EFBIG after ~15
            msg = PathMsg()
            msg.header.frame_id = 'world'
            msg.poses = [PoseStamped() for _ in range(100)]
            msg.poses[0].pose.position.x = float(sent)
            pub.publish(msg)
            sent += 1
            spin_until(executor, lambda: proc.poll() is not None, 0.05)
        proc.wait(timeout=30)
    finally:
        stop_process(proc)
        executor.remove_node(talker)
        talker.destroy_node()
    output = proc.stdout.read()
    assert proc.returncode == 1, output
    assert 'Traceback' not in output, output
    errors = [line for line in output.splitlines() if line.startswith('bag_recorder: error:')]
    assert len(errors) == 1 and 'File too large' in errors[0], output
    assert (bag / 'bag.mcap').stat().st_size <= limit
    xs = [m.poses[0].pose.position.x for _, m in read_bag(bag)['/zmp_preview']]
    assert 0 < len(xs) < sent
    assert xs == [float(k) for k in range(len(xs))]
    assert len(mcap_messages(bag)) == len(xs) == metadata_count(bag)


def _checkpointed_bag(path: Path):
    """A bag with 3 checkpoints of 5 messages; the file after checkpoints 2 and 3."""
    from rosbags.typesys import get_typestore, Stores

    from walking_mpc.tools.bagfile import DurableWriter

    store = get_typestore(Stores.ROS2_JAZZY)
    cls = store.types['geometry_msgs/msg/PointStamped']
    header = store.types['std_msgs/msg/Header']
    stamp = store.types['builtin_interfaces/msg/Time']
    xyz = store.types['geometry_msgs/msg/Point']
    writer = DurableWriter(path)
    writer.open()
    connection = writer.add_connection('/zmp', 'geometry_msgs/msg/PointStamped', typestore=store)
    snapshots, data_ends = [], []
    for k in range(15):
        msg = cls(header(stamp(k, 0), 'world'), xyz(float(k), 0.0, 0.0))
        writer.write(connection, 1000 + k, store.serialize_cdr(msg, cls.__msgtype__))
        if k % 5 == 4:
            writer.checkpoint()
            snapshots.append((path / f'{path.name}.mcap').read_bytes())
            data_ends.append(writer.file.position)
    writer.close()
    return snapshots, data_ends


def test_reindex_rebuilds_a_bag_torn_during_a_checkpoint(tmp_path):
    from walking_mpc.tools.bagfile import bag_is_readable, reindex_bag
    from walking_mpc.tools.recorder import main

    (tmp_path / 'src').mkdir()
    snapshots, data_ends = _checkpointed_bag(tmp_path / 'src' / 'bag')
    before, after = snapshots[1], snapshots[2]      # 10 and 15 messages
    start = data_ends[1]                            # checkpoint 3 writes from here
    assert after[:start] == before[:start]
    cuts = sorted(set(range(start, len(after), max(1, (len(after) - start) // 40)))
                  | {start + 1, len(after) - 1})
    for cut in cuts:
        torn = after[:cut] + before[cut:]           # the new bytes stopped at `cut`
        bag = tmp_path / f'bag{cut}'
        shutil.copytree(tmp_path / 'src' / 'bag', bag)
        (bag / 'bag.mcap').unlink()
        (bag / f'{bag.name}.mcap').write_bytes(torn)
        meta = (bag / 'metadata.yaml').read_text().replace('bag.mcap', f'{bag.name}.mcap')
        (bag / 'metadata.yaml').write_text(meta)
        assert not bag_is_readable(bag), cut
        if cut == cuts[0]:
            assert main(['bag_recorder', '--reindex', str(bag)]) == 0
        else:
            reindex_bag(bag)
        xs = bag_x(bag)
        assert xs[:10] == [float(k) for k in range(10)], cut
        assert xs == [float(k) for k in range(len(xs))] and len(xs) in (10, 15), cut
        assert len(mcap_messages(bag)) == len(xs) == metadata_count(bag)
        assert (tmp_path / f'bag{cut}.damaged').is_dir()
    # a complete bag is left alone
    assert reindex_bag(tmp_path / 'src' / 'bag') == (15, None)


def test_reindex_of_something_else_is_one_clear_line(tmp_path, capsys):
    from walking_mpc.tools.recorder import main

    bag = tmp_path / 'bag'
    bag.mkdir()
    (bag / 'bag.mcap').write_bytes(b'')             # what the old recorder left after SIGKILL
    assert main(['bag_recorder', '--reindex', str(bag)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith('bag_recorder: error: ValueError:'), err
