# Copyright 2026 walking_mpc developers
# SPDX-License-Identifier: BSD-3-Clause
"""
rosbag2 MCAP bags that survive a crash: checkpoints, a full disk, and a reindex for the rest.

:class:`rosbags.rosbag2.Writer` keeps a bag's index, summary, footer and ``metadata.yaml`` for
``close()``: a recorder killed with SIGKILL leaves an MCAP file without its end (or an empty
one, as Python buffers the chunks) and no metadata, which neither rosbags nor the mcap reader
open. :class:`DurableWriter` makes the bag complete on disk at every :meth:`checkpoint`:

* every chunk carries the CRC32 of its records (rosbags writes 0), so a torn chunk is detected;
* the MCAP file is written through :class:`DurableFile`, which holds everything written since
  the last checkpoint in memory and puts it on disk only at a checkpoint, with ``os.pwrite``
  at known offsets, then ``ftruncate`` and ``fsync``;
* a checkpoint closes the pending chunk and appends the summary section and the footer exactly
  as ``close()`` would (``Writer.close`` is run against the storage with the file kept open),
  then writes ``metadata.yaml`` (atomically, by rosbags); the next checkpoint writes its chunks
  over the previous summary, from the end of the data section;
* if writing fails (``ENOSPC``, ``EFBIG``, ``EIO``), the file is cut back to the end of the
  previous data section and the previous summary and footer are written again (cutting frees
  at least as much as they need), so the bag on disk stays the one of the last checkpoint and
  its ``metadata.yaml`` still matches; the error is raised as :class:`BagWriteError`.

So a SIGKILL or a full disk loses at most what arrived since the last checkpoint, and the bag
opens in rosbags and in the mcap reader as it is. Only a crash during the few milliseconds of a
checkpoint's own writes can leave a torn tail: :func:`reindex_bag` (``bag_recorder --reindex
BAG``) then rebuilds a complete bag from every complete record of the file (and it recovers a
bag of any rosbags writer killed before its ``close()``).

The seam for tests: :attr:`DurableFile.pwrite` (default ``os.pwrite``) writes the bytes; a
test replaces it on an instance to inject ``OSError(ENOSPC)``. This relies on the attributes
``bio``, ``chunk`` and ``close_chunk`` of rosbags' MCAP storage writer (rosbags 0.10-0.11,
checked at :meth:`DurableWriter.open`).
"""
from __future__ import annotations

import errno
import os
from pathlib import Path
import struct
from typing import Any
import zlib

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores

MCAP_MAGIC = b'\x89MCAP0\r\n'
OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 0x02, 0x03, 0x04, 0x05, 0x06


class BagWriteError(OSError):
    """Writing the bag failed (disk full, file too large, I/O error); the last checkpoint holds."""


class DurableFile:
    """
    The MCAP file of a :class:`DurableWriter`: buffered in memory, put on disk at commits.

    It offers the ``write``/``tell``/``flush``/``close`` that rosbags' MCAP storage uses.
    ``position`` is where the data section ends on disk (the summary of the last checkpoint
    follows it); ``tail`` holds that summary and footer, to be written again after a failure.
    """

    #: ``os.pwrite``-like callable ``(fd, data, offset) -> int``; the seam for fault injection.
    pwrite = staticmethod(os.pwrite)

    def __init__(self, fd: int, position: int):
        """
        Take over an open file descriptor.

        :param fd: Descriptor of the MCAP file, opened for writing.
        :param position: Offset of its end (everything before is on disk).
        """
        self.fd = fd
        self.position = position
        self.tail = b''
        self.pending = bytearray()
        self.keep_open = True
        self.data_end: int | None = None
        self.closed = False

    def write(self, data) -> int:
        """Append ``data`` to what the next commit writes; return its length."""
        self.pending += data
        return len(data)

    def tell(self) -> int:
        """Offset of the next byte written."""
        return self.position + len(self.pending)

    def flush(self) -> None:
        """Do nothing: data goes to disk at a commit."""

    def _write_at(self, data: bytes, offset: int) -> None:
        done = 0
        while done < len(data):
            n = self.pwrite(self.fd, data[done:] if done else data, offset + done)
            if n <= 0:
                raise OSError(errno.EIO, 'short write')
            done += n

    def commit(self, data_end: int) -> None:
        """
        Write everything pending at ``position``, cut the file there, fsync.

        :param data_end: Offset where the data section ends in what is written (the summary
            after it becomes the new :attr:`tail`, overwritten by the next commit).
        :raises BagWriteError: If writing failed; the file then holds the previous commit.
        """
        try:
            self._write_at(bytes(self.pending), self.position)
            os.ftruncate(self.fd, self.position + len(self.pending))
            os.fsync(self.fd)
        except OSError as exc:
            self._restore()
            self.pending.clear()
            raise BagWriteError(exc.errno, exc.strerror or str(exc)) from exc
        cut = data_end - self.position
        self.tail = bytes(self.pending[cut:])
        self.position = data_end
        self.pending.clear()

    def _restore(self) -> None:
        try:
            os.ftruncate(self.fd, self.position)
            self._write_at(self.tail, self.position)
            os.ftruncate(self.fd, self.position + len(self.tail))
            os.fsync(self.fd)
        except OSError:
            pass            # nothing better to do: reindex_bag recovers the complete chunks

    def close(self) -> None:
        """
        Commit; rosbags' storage calls this after writing the footer.

        The data section ends at :attr:`data_end` if a checkpoint set it (what follows is the
        summary), else at the end. The descriptor stays open when :attr:`keep_open` is set.
        """
        data_end = self.tell() if self.data_end is None else self.data_end
        self.data_end = None
        self.commit(data_end)
        if not self.keep_open:
            self.abort()

    def abort(self) -> None:
        """Close the descriptor without writing anything more."""
        if not self.closed:
            self.closed = True
            os.close(self.fd)


class DurableWriter(Writer):
    """A rosbags MCAP ``Writer`` whose bag is complete on disk after every checkpoint."""

    def __init__(self, path: str | Path, version: int = 9):
        """
        Prepare a bag (MCAP storage).

        :param path: Bag directory to create (must not exist).
        :param version: rosbag2 metadata version.
        """
        super().__init__(Path(path), version=version, storage_plugin=StoragePlugin.MCAP)
        self.file: DurableFile | None = None
        self.checkpoints = 0

    def open(self) -> None:
        """Create the bag; the MCAP file is then written through :class:`DurableFile`."""
        super().open()
        if not all(hasattr(self.storage, a) for a in ('bio', 'chunk', 'close_chunk')):
            self.abort()
            raise RuntimeError('this rosbags version\'s MCAP writer has no bio/chunk/'
                               'close_chunk: DurableWriter needs rosbags 0.10-0.11')
        buffered = self.storage.bio
        buffered.flush()
        position = buffered.tell()
        fd = os.dup(buffered.fileno())
        buffered.close()
        self.file = DurableFile(fd, position)
        self.storage.bio = self.file
        self.storage.close_chunk = self._close_chunk_with_crc

    def _close_chunk_with_crc(self) -> None:
        """Close the chunk as rosbags does, then set its CRC32 (rosbags writes 0)."""
        storage, file = self.storage, self.file
        records = storage.chunk.bio.getvalue()
        at = file.tell() - file.position + 33      # op 1, length 8, times 16, size 8: crc
        type(storage).close_chunk(storage)
        file.pending[at:at + 4] = struct.pack('<I', zlib.crc32(records))

    @property
    def pending_bytes(self) -> int:
        """Bytes received since the last checkpoint (in memory)."""
        return len(self.file.pending) + self.storage.chunk.bio.tell()

    def checkpoint(self) -> None:
        """
        Make the bag complete on disk: chunk, summary, footer, then ``metadata.yaml``.

        :raises BagWriteError: If the disk refused the data (the previous checkpoint holds).
        """
        storage = self.storage
        if storage.chunk.bio.tell():
            storage.close_chunk()
        self.file.keep_open = True
        self.file.data_end = self.file.tell()
        try:
            # Writer.close: summary and footer, storage.close -> DurableFile.close -> commit,
            # then metadata.yaml; it drops self.storage, which is put back
            Writer.close(self)
        except BagWriteError:
            raise
        except OSError as exc:      # metadata.yaml (the MCAP file itself is complete)
            raise BagWriteError(exc.errno, exc.strerror or str(exc)) from exc
        finally:
            self.file.data_end = None
            self.storage = storage
        self.checkpoints += 1

    def close(self) -> None:
        """Write a last checkpoint and close the file; idempotent."""
        if self.file is None or self.file.closed:
            return
        try:
            self.checkpoint()
        finally:
            self.file.abort()

    def abort(self) -> None:
        """Stop writing; the bag stays as of the last checkpoint."""
        if self.file is not None:
            self.file.abort()
        self.storage = None


def _read_records(data: bytes | memoryview, start: int, end: int):
    """Yield (opcode, record bytes) of the complete records in data[start:end]."""
    pos = start
    while pos + 9 <= end:
        op = data[pos]
        (length,) = struct.unpack_from('<Q', data, pos + 1)
        if pos + 9 + length > end:
            return
        yield op, data[pos + 9:pos + 9 + length]
        pos += 9 + length


def _string(rec, pos: int) -> tuple[str, int]:
    (n,) = struct.unpack_from('<I', rec, pos)
    return bytes(rec[pos + 4:pos + 4 + n]).decode(), pos + 4 + n


def scan_mcap(path: str | Path, with_footer: bool = False) -> tuple:
    """
    Read every complete record of an MCAP file, whatever its end looks like.

    The scan stops at the footer or at the first record that is cut or malformed.

    :param path: The ``.mcap`` file.
    :param with_footer: Also return whether the records run without a gap up to a footer
        followed by the end magic.
    :return: (schemas ``{id: (name, encoding, data)}``, channels ``{id: (topic, schema id,
        encoding)}``, messages ``[(channel id, log time [ns], bytes)]`` in file order[,
        complete]).
    :raises ValueError: If the file does not start with the MCAP magic.
    """
    data = memoryview(Path(path).read_bytes())
    if bytes(data[:8]) != MCAP_MAGIC:
        raise ValueError(f'{path}: not an MCAP file')
    schemas: dict[int, tuple[str, str, str]] = {}
    channels: dict[int, tuple[str, int, str]] = {}
    messages: list[tuple[int, int, bytes]] = []

    state = {'footer': False}

    def schema_or_channel(op: int, rec) -> None:
        if op == OP_SCHEMA:
            (sid,) = struct.unpack_from('<H', rec, 0)
            name, p = _string(rec, 2)
            encoding, p = _string(rec, p)
            (n,) = struct.unpack_from('<I', rec, p)
            schemas[sid] = (name, encoding, bytes(rec[p + 4:p + 4 + n]).decode())
        else:
            cid, sid = struct.unpack_from('<HH', rec, 0)
            topic, p = _string(rec, 4)
            encoding, p = _string(rec, p)
            channels[cid] = (topic, sid, encoding)

    def chunk(rec) -> bool:
        """Take a chunk's records if the chunk is intact (rosbags writes no CRC)."""
        start, end, size, crc = struct.unpack_from('<QQQI', rec, 0)
        compression, p = _string(rec, 28)
        (n,) = struct.unpack_from('<Q', rec, p)
        body = rec[p + 8:p + 8 + n]
        if compression or n != size or len(body) != n or p + 8 + n != len(rec):
            return False    # the recorder never compresses; a size mismatch is a torn chunk
        if crc and zlib.crc32(body) != crc:
            return False    # torn inside (DurableWriter writes the CRC; plain rosbags 0)
        inner, used = [], 0
        for op, sub in _read_records(body, 0, n):
            used += 9 + len(sub)
            if op not in (OP_SCHEMA, OP_CHANNEL, OP_MESSAGE):
                return False
            inner.append((op, sub))
        if used != n:
            return False
        found = []
        for op, sub in inner:
            if op == OP_MESSAGE:
                cid, _, log_time = struct.unpack_from('<HIQ', sub, 0)
                if cid not in channels or not start <= log_time <= end:
                    return False
                found.append((cid, log_time, bytes(sub[22:])))
            else:
                schema_or_channel(op, sub)
        messages.extend(found)
        return True

    def visit() -> None:
        for op, rec in _read_records(data, 8, len(data)):
            if op == OP_FOOTER:
                state['footer'] = True
                return
            if op in (OP_SCHEMA, OP_CHANNEL):
                schema_or_channel(op, rec)
            elif op == OP_MESSAGE:
                cid, _, log_time = struct.unpack_from('<HIQ', rec, 0)
                if cid not in channels:
                    return
                messages.append((cid, log_time, bytes(rec[22:])))
            elif op == OP_CHUNK and not chunk(rec):
                return
            elif op > 0x10 or op == 0x00:
                return      # not an MCAP opcode: the file is damaged from here

    try:
        visit()
    except (struct.error, UnicodeDecodeError, ValueError):
        pass                # a malformed record: keep what came before it
    if with_footer:
        complete = state['footer'] and bytes(data[-8:]) == MCAP_MAGIC
        return schemas, channels, messages, complete
    return schemas, channels, messages


def reindex_bag(path: str | Path) -> tuple[int, Path | None]:
    """
    Rebuild a complete bag from whatever complete records its MCAP file holds.

    The original directory is renamed ``<bag>.damaged`` and a new bag is written at ``path``
    with the same topics, types, definitions and messages (log times kept) and a fresh
    ``metadata.yaml``. A bag that opens already is left alone.

    :param path: Bag directory (holding one ``.mcap`` file).
    :return: (number of messages in the rebuilt bag, the damaged original's new path or
        ``None`` if the bag was complete).
    :raises ValueError: If the directory holds no MCAP file or it is not MCAP.
    """
    path = Path(path)
    files = sorted(path.glob('*.mcap'))
    if len(files) != 1:
        raise ValueError(f'{path}: expected one .mcap file, found {len(files)}')
    if bag_is_readable(path):
        return _count_messages(path), None
    schemas, channels, messages = scan_mcap(files[0])
    damaged = path.with_name(path.name + '.damaged')
    if damaged.exists():
        raise ValueError(f'{damaged} exists already: move it away first')
    path.rename(damaged)
    typestore = get_typestore(Stores.ROS2_JAZZY)
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    connections = {}
    try:
        for cid, (topic, sid, encoding) in sorted(channels.items()):
            name, _, definition = schemas.get(sid, ('', '', ''))
            kwargs: dict[str, Any] = {'serialization_format': encoding or 'cdr'}
            try:
                kwargs['msgdef'], _ = typestore.generate_msgdef(name, ros_version=2)
                kwargs['rihs01'] = typestore.hash_rihs01(name)
            except Exception:       # noqa: B902 -- a type the typestore lacks: keep its text
                kwargs['msgdef'], kwargs['rihs01'] = definition, 'RIHS01_' + '0' * 64
            connections[cid] = writer.add_connection(topic, name, **kwargs)
        count = 0
        for cid, stamp, raw in messages:
            if cid in connections:
                writer.write(connections[cid], stamp, raw)
                count += 1
    finally:
        writer.close()
    return count, damaged


def _count_messages(path: Path) -> int:
    from rosbags.highlevel import AnyReader
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        return reader.message_count


def bag_is_readable(path: str | Path) -> bool:
    """
    Whether the bag is complete: rosbags opens it and its records agree with its summary.

    A torn checkpoint can leave the previous summary and footer intact behind a damaged data
    section, which rosbags (reading the summary) opens: the raw scan of the records must find
    the same number of messages and the footer.
    """
    path = Path(path)
    try:
        count = _count_messages(path)
        (mcap,) = path.glob('*.mcap')
        _, _, messages, complete = scan_mcap(mcap, with_footer=True)
    except Exception:       # noqa: B902 -- any reader error means "not readable"
        return False
    return complete and count == len(messages)
