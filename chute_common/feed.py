"""The recorder's feeds: the dynamics' and the environment's messages handed to the
recorder in a file each.

Why. Over DDS every message costs its publisher ~25 us of CPU per remote reader and its
reader ~15 us (Fast DDS 2.14, this project's 2-core machine; a writer without a remote
reader pays ~3.4 us). The dynamics node publishes about 17 messages every air sample and
the recorder is the only reader of most of them, so in a lockstep graph that delivery
alone held the loop near 55x real time (bench/graph_floor.py). ``chute launch`` has the
dynamics append the messages of :data:`DYNAMICS_TOPICS` to a file as well, and the
environment its four answers of every air sample (:data:`ENVIRONMENT_TOPICS`) to another,
and the recorder takes them from those files instead of subscribing to them: the same
bytes, in the order each node published them, none lost however late the recorder reads.
The topics stay on DDS for every other reader (the dynamics' air, the environment's
poses, the analysis, a live view, avionics).

Format: the line ``chute feed 1`` and then records of a topic index into
:data:`FEED_TOPICS` (uint8), the message's length (uint32, little endian) and its
serialized bytes. A node writes each burst it publishes (the dynamics' poses, sensors'
messages, outputs; the environment's answers) with one ``write``, a few per air sample
(:class:`FeedWriter` takes any topic of :data:`FEED_TOPICS`); a reader keeps a record
that is not whole yet for its next read, and counts one still torn at the end (a crash).
A writer that replaces a killed one (an environment restarted beside a run) goes on in
the feed's next part, ``path.1``, ``path.2``, ..., which the reader reads after it.
"""
from __future__ import annotations

import os
import struct

from chute_common.errors import ConfigError

__all__ = ["DYNAMICS_TOPICS", "ENVIRONMENT_TOPICS", "FEED_TOPICS", "MAGIC", "FeedWriter",
           "FeedReader", "part_path", "writer_for", "reader_for"]

MAGIC = b"chute feed 1\n"
DYNAMICS_TOPICS = (
    "/clock", "/chute/canopy/pose", "/chute/payload/pose", "/chute/canopy/odom",
    "/chute/payload/odom", "/chute/riser/force", "/chute/payload/imu", "/chute/payload/baro",
    "/chute/payload/temperature", "/chute/payload/gnss", "/chute/state", "/chute/markers")
"""The dynamics' topics a feed carries: every one the dynamics alone publishes at the
air-sample, output or sensor rates. ``/chute/scenario`` and ``/chute/events`` (transient
local, a few messages) and ``/diagnostics`` (every node's) stay on DDS for the recorder."""
ENVIRONMENT_TOPICS = ("/chute/env/wind", "/chute/env/wind/canopy", "/chute/env/gust",
                      "/chute/env/atmosphere")
"""The environment node's answers a feed carries (its own feed file), one of each per
air sample; its ``/diagnostics`` stay on DDS."""
FEED_TOPICS = DYNAMICS_TOPICS + ENVIRONMENT_TOPICS
"""Every topic a feed can carry; a record's topic index is its place here."""

_INDEX = {t: i for i, t in enumerate(FEED_TOPICS)}
_RECORD = struct.Struct("<BI")


def part_path(path, part: int) -> str:
    """The file of a feed's part: ``path`` itself, then ``path.1``, ``path.2``, ..."""
    return str(path) if part == 0 else f"{path}.{part}"


class FeedWriter:
    """Appends messages to a new feed file at ``path``; :meth:`flush` writes them.

    With ``next_part`` a feed that exists already (its writer was killed and this one
    replaces it: an environment restarted beside a run) is continued in the first free
    part, ``path.1``, ``path.2``, ..., which a :class:`FeedReader` of ``path`` reads after
    it; otherwise an existing file is an error (FileExistsError)."""

    def __init__(self, path, next_part: bool = False):
        flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_APPEND
        part = 0
        while True:
            self.path = part_path(path, part)
            try:
                self._fd = os.open(self.path, flags, 0o644)
                break
            except FileExistsError:
                if not next_part:
                    raise
                part += 1
        self.part = part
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
    """Reads the records a :class:`FeedWriter` appends to ``path``, as they come, and then
    those of its next parts (``path.1``, ...: a writer that replaced a killed one). A part
    is done once the next one exists; a record still torn there is dropped and counted."""

    def __init__(self, path, topics=None):
        self.path = str(path)
        # the indices of the topics returned (None: all); the others are skipped unread
        # (the analysis takes 1 record in 17 of the dynamics' feed)
        self._keep = None if topics is None else frozenset(FEED_TOPICS.index(t) for t in topics)
        self.part = 0                   # the part being read
        self._fh = None
        self._rest = b""
        self._header = False
        self.records = 0                # whole records read
        self.dropped_bytes = 0          # torn last records of the parts before this one
        self.problem = None             # why the file is not a feed (then nothing is read)

    def read(self) -> list:
        """[(topic, bytes)] of the whole records written since the last call (none while
        the file does not exist yet), of the reader's ``topics`` if it was given some."""
        out = self._read_part()
        # a next part: this one's writer is gone; read what it left, then go on there
        while self.problem is None and os.path.exists(part_path(self.path, self.part + 1)):
            out += self._read_part()
            self.dropped_bytes += len(self._rest)
            self.close()
            self.part += 1
            self._rest, self._header = b"", False
            out += self._read_part()
        return out

    def _read_part(self) -> list:
        if self.problem is not None:
            return []
        if self._fh is None:
            name = part_path(self.path, self.part)
            try:
                self._fh = open(name, "rb")
            except FileNotFoundError:
                return []
            except OSError as exc:          # a folder, no permission: named, never fatal
                self.problem = f"{name}: {exc.strerror}"
                return []
        data = self._rest + self._fh.read()
        at = 0
        if not self._header:
            if len(data) < len(MAGIC):
                self._rest = data
                return []
            if not data.startswith(MAGIC):
                self.problem = (f"{part_path(self.path, self.part)} does not start with "
                                f"{MAGIC!r}")
                return []
            self._header, at = True, len(MAGIC)
        out = []
        n = len(data)
        keep = self._keep
        whole = 0
        while at + _RECORD.size <= n:
            i, size = _RECORD.unpack_from(data, at)
            if i >= len(FEED_TOPICS):
                self.problem = f"record {self.records + whole} names topic index {i}"
                break
            end = at + _RECORD.size + size
            if end > n:
                break
            if keep is None or i in keep:
                out.append((FEED_TOPICS[i], data[at + _RECORD.size:end]))
            whole += 1
            at = end
        self._rest = data[at:]
        self.records += whole
        return out

    @property
    def torn_bytes(self) -> int:
        """Bytes of incomplete records: the last one (its writer stopped mid-record) and
        those dropped at the end of earlier parts."""
        return self.dropped_bytes + len(self._rest)

    @property
    def parts(self) -> list:
        """The files read so far."""
        return [part_path(self.path, k) for k in range(self.part + 1)]

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def writer_for(source: str, key: str, path: str, next_part: bool = False) -> FeedWriter | None:
    """The :class:`FeedWriter` a node's parameter ``key`` = ``path`` asks for (None for
    ``""``); a path it cannot create is a ConfigError naming ``source`` and ``key``."""
    if not path:
        return None
    try:
        return FeedWriter(path, next_part=next_part)
    except OSError as exc:
        raise ConfigError(source, key, path,
                          f"a new file in an existing folder: {exc.strerror}") from None


def reader_for(source: str, key: str, path: str, topics=None) -> FeedReader | None:
    """The :class:`FeedReader` of a node's parameter ``key`` = ``path`` (None for ``""``),
    of ``topics`` only if given; a path in a folder that does not exist is a ConfigError
    naming ``source`` and ``key`` (the file itself may appear later)."""
    if not path:
        return None
    if not os.path.isdir(os.path.dirname(os.path.abspath(path))):
        raise ConfigError(source, key, path, "a file in an existing folder")
    return FeedReader(path, topics)
