"""The recorder's feed: the dynamics node's own messages handed to the recorder in a file.

Why. Over DDS every message costs its publisher ~25 us of CPU per remote reader and its
reader ~15 us (Fast DDS 2.14, this project's 2-core machine; a writer without a remote
reader pays ~3.4 us). The dynamics node publishes about 17 messages every air sample and
the recorder is the only reader of most of them, so in a lockstep graph that delivery
alone held the loop near 55x real time (bench/graph_floor.py). ``chute launch`` has the
dynamics append the messages of :data:`FEED_TOPICS` to this file as well, and the
recorder takes them from it instead of subscribing to them: the same bytes, in the order
the dynamics published them, none lost however late the recorder reads. The topics stay
on DDS for every other reader (the environment, the analysis, a live view, avionics).

Format: the line ``chute feed 1`` and then records of a topic index into
:data:`FEED_TOPICS` (uint8), the message's length (uint32, little endian) and its
serialized bytes. The dynamics writes each burst it publishes (the poses, the sensors'
messages, the outputs) with one ``write``, a few per air sample; a reader keeps a record
that is not whole yet for its next read, and counts one still torn at the end (a crash).
"""
from __future__ import annotations

import os
import struct

__all__ = ["FEED_TOPICS", "MAGIC", "FeedWriter", "FeedReader"]

MAGIC = b"chute feed 1\n"
FEED_TOPICS = (
    "/clock", "/chute/canopy/pose", "/chute/payload/pose", "/chute/canopy/odom",
    "/chute/payload/odom", "/chute/riser/force", "/chute/payload/imu", "/chute/payload/baro",
    "/chute/payload/temperature", "/chute/payload/gnss", "/chute/state", "/chute/markers")
"""The dynamics' topics the feed carries: every one the dynamics alone publishes at the
air-sample, output or sensor rates. ``/chute/scenario`` and ``/chute/events`` (transient
local, a few messages) and ``/diagnostics`` (every node's) stay on DDS for the recorder."""

_INDEX = {t: i for i, t in enumerate(FEED_TOPICS)}
_RECORD = struct.Struct("<BI")


class FeedWriter:
    """Appends messages to a new feed file at ``path``; :meth:`flush` writes them."""

    def __init__(self, path):
        self.path = str(path)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_APPEND, 0o644)
        self._buf = bytearray(MAGIC)
        self.flush()

    def add(self, topic: str, data: bytes) -> bool:
        """Queue ``data`` of ``topic``; False (nothing queued) if the feed does not carry it."""
        i = _INDEX.get(topic)
        if i is None:
            return False
        self._buf += _RECORD.pack(i, len(data))
        self._buf += data
        return True

    def flush(self) -> None:
        """Write what is queued (one ``write`` call)."""
        buf = self._buf
        if not buf:
            return
        done = os.write(self._fd, buf)
        while done < len(buf):              # a short write (a signal, a full pipe)
            with memoryview(buf) as view:
                done += os.write(self._fd, view[done:])
        self._buf = bytearray()

    def close(self) -> None:
        if self._fd is not None:
            self.flush()
            os.close(self._fd)
            self._fd = None


class FeedReader:
    """Reads the records a :class:`FeedWriter` appends to ``path``, as they come."""

    def __init__(self, path):
        self.path = str(path)
        self._fh = None
        self._rest = b""
        self._header = False
        self.records = 0                # whole records read
        self.problem = None             # why the file is not a feed (then nothing is read)

    def read(self) -> list:
        """[(topic, bytes)] of the whole records written since the last call (none while
        the file does not exist yet)."""
        if self.problem is not None:
            return []
        if self._fh is None:
            try:
                self._fh = open(self.path, "rb")
            except FileNotFoundError:
                return []
            except OSError as exc:          # a folder, no permission: named, never fatal
                self.problem = f"{self.path}: {exc.strerror}"
                return []
        data = self._rest + self._fh.read()
        at = 0
        if not self._header:
            if len(data) < len(MAGIC):
                self._rest = data
                return []
            if not data.startswith(MAGIC):
                self.problem = f"{self.path} does not start with {MAGIC!r}"
                return []
            self._header, at = True, len(MAGIC)
        out = []
        n = len(data)
        while at + _RECORD.size <= n:
            i, size = _RECORD.unpack_from(data, at)
            if i >= len(FEED_TOPICS):
                self.problem = f"record {self.records + len(out)} names topic index {i}"
                break
            end = at + _RECORD.size + size
            if end > n:
                break
            out.append((FEED_TOPICS[i], data[at + _RECORD.size:end]))
            at = end
        self._rest = data[at:]
        self.records += len(out)
        return out

    @property
    def torn_bytes(self) -> int:
        """Bytes of an incomplete last record (after the writer stopped mid-record)."""
        return len(self._rest)

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None
