"""rosbag2 bags (ROS 2 Jazzy, metadata version 9) written and read without ROS installed.

The batch simulator and the live recorder node both write through :class:`BagWriter`,
so their bags hold the same topics, QoS metadata and CDR bytes (built by
:mod:`chute_common.messages`). Message log times are simulation time in ns.

Durability of ``write``: once it returns, the message has been handed to the operating
system, so it survives the writing process being killed (SIGKILL), as far as the storage
allows:

- ``sqlite3``: every write is committed (WAL journal, ``synchronous=NORMAL``, the
  rosbag2 "resilient" preset). Nothing written is lost to a killed process; a power cut
  may lose the last commits but leaves the database consistent. On close the database is
  turned back into a single self-contained ``.db3`` file (``journal_mode=DELETE``).
- ``mcap``: rosbags keeps messages in an in-memory chunk and writes the chunk when it
  passes 1 MiB (fixed in rosbags 0.11, no option). :class:`BagWriter` also writes the
  chunk once its oldest message is :data:`MCAP_FLUSH_PERIOD_S` old (wall clock, checked
  at each write) and on :meth:`BagWriter.flush`. A SIGKILL therefore loses the messages of
  the pending chunk (at most ~1 MiB or ~1 s), and leaves a file without its summary and no
  ``metadata.yaml``; ``chute bag-repair`` (:mod:`chute_analysis.app.bagrepair`) rewrites what was
  written into a complete bag.

A bag left by a SIGKILL has no ``metadata.yaml`` (it is written on close) whatever the
storage.

Metadata as Jazzy's ``ros2 bag record`` writes it: ``ros_distro: jazzy``, and for each
topic the QoS its publishers offer as the ROS graph reports them (one profile per
publisher; history ``unknown`` and depth 0, which discovery does not carry).
"""
from __future__ import annotations

import re
import shutil
import sqlite3
import struct
import time
from collections import Counter
from numbers import Integral
from pathlib import Path
from typing import Any, Iterator

import rosbags.rosbag2.writer
import yaml
from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                QosReliability, QosTime)
from rosbags.rosbag2 import Reader, StoragePlugin, Writer

from chute_common.messages import definition, deserialize

__all__ = ["BagWriter", "BagReader", "read_messages", "topics", "find_bag",
           "QOS_PRESETS", "MCAP_FLUSH_PERIOD_S", "ROS_DISTRO", "publisher_qos"]

ROS_DISTRO = "jazzy"
"""The ``ros_distro`` a bag's metadata names (rosbags writes its own name there)."""

MCAP_FLUSH_PERIOD_S = 1.0
"""Longest time (s, wall clock) a written message waits in rosbags' in-memory MCAP chunk."""

_STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}
# An MCAP Message record's opcode, length and fields before the data (channel id,
# sequence, log time, publish time), as rosbags' McapWriter.write lays them out.
_MCAP_MESSAGE = struct.Struct("<BQHIQQ")

# What rmw_fastrtps reports (and ``ros2 bag record`` stores) for an unset deadline,
# lifespan and liveliness lease: RMW_DURATION_INFINITE.
_INFINITE = QosTime(sec=9223372036, nsec=854775807)

QOS_PRESETS = {
    "reliable": (QosReliability.RELIABLE, QosDurability.VOLATILE),
    "transient_local": (QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL),
    "best_effort": (QosReliability.BEST_EFFORT, QosDurability.VOLATILE),
}
"""Offered QoS a topic is recorded with: name -> (reliability, durability)."""

# Files a rosbag2 folder may hold; ``overwrite=True`` deletes nothing else.
_BAG_FILE_SUFFIXES = (".mcap", ".db3", ".db3-wal", ".db3-shm", ".db3-journal")


class _LibyamlSafeDumper:
    """What rosbags' writer needs of ``ruamel.yaml.YAML(typ='safe')``, emitted by PyYAML's
    libyaml-based ``CSafeDumper`` (keys sorted, block style: the same text).

    rosbags dumps each topic's offered QoS and the bag's metadata through ruamel.yaml's
    pure-Python emitter, about 5 ms a dump here: 0.1 s of a 21-topic bag's start and as
    much at its close, more than writing a 74-s run's 30,000 messages.
    """

    def __init__(self, typ: str = "safe", **_):
        self.default_flow_style = False

    def dump(self, data, stream) -> None:
        yaml.dump(data, stream, Dumper=yaml.CSafeDumper,
                  default_flow_style=self.default_flow_style, sort_keys=True)


if getattr(yaml, "CSafeDumper", None) is not None:     # PyYAML built with libyaml
    rosbags.rosbag2.writer.YAML = _LibyamlSafeDumper


def _offered_qos(qos: str, depth: int | None) -> Qos:
    reliability, durability = QOS_PRESETS[qos]
    history = QosHistory.UNKNOWN if depth is None else QosHistory.KEEP_LAST
    return Qos(history=history, depth=0 if depth is None else depth, reliability=reliability,
               durability=durability, deadline=_INFINITE, lifespan=_INFINITE,
               liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=_INFINITE,
               avoid_ros_namespace_conventions=False)


def publisher_qos(qos: str) -> Qos:
    """The QoS the ROS graph reports for a publisher offering preset ``qos`` (what
    Jazzy's recorder stores): history unknown, depth 0, the preset's reliability and
    durability, infinite deadline, lifespan and lease, automatic liveliness."""
    return _offered_qos(qos, None)


def _remove_bag_folder(path: Path) -> None:
    if not path.is_dir():
        raise FileExistsError(f"{path}: exists and is not a bag folder; not replacing it")
    for entry in path.iterdir():
        if not (entry.is_file() and (entry.name == "metadata.yaml"
                                     or entry.name.endswith(_BAG_FILE_SUFFIXES))):
            raise FileExistsError(f"{path}: holds {entry.name!r}, which is not part of a bag; "
                                  "not replacing it")
    shutil.rmtree(path)


class BagWriter:
    """A new rosbag2 bag (version 9) at folder ``path``, storage 'mcap' or 'sqlite3'.

    Use as a context manager or call :meth:`close`. Leaving the ``with`` block through an
    exception still closes the bag normally, so a failed run keeps every message written
    before the failure. An existing ``path`` is an error unless ``overwrite`` is true, and
    even then only a folder holding nothing but bag files is deleted. Not thread-safe: use
    it from one thread (e.g. rclpy's single-threaded executor).
    """

    def __init__(self, path: str | Path, storage: str = "mcap", overwrite: bool = False):
        self.path = Path(path)
        if storage not in _STORAGES:
            raise ValueError(f"{self.path}: storage = {storage!r} "
                             f"(must be one of {', '.join(_STORAGES)})")
        self.storage = storage
        if self.path.exists() or self.path.is_symlink():
            if not overwrite:
                raise FileExistsError(f"{self.path}: bag folder exists already "
                                      "(pass overwrite=True to replace it)")
            _remove_bag_folder(self.path)
        self._writer = Writer(self.path, version=9, storage_plugin=_STORAGES[storage])
        self._writer.open()
        self._connections: dict[str, Any] = {}
        self._chunk_since: float | None = None   # wall time (s), oldest message in chunk
        if storage == "sqlite3":
            db = self._writer.storage.conn
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=NORMAL")

    def __enter__(self) -> "BagWriter":
        return self

    def __exit__(self, *exc_info) -> bool:
        self.close()
        return False

    def add_topic(self, name: str, msgtype: str, qos: str = "reliable",
                  depth: int | None = None, offered: list | None = None) -> None:
        """Register topic ``name`` of ``msgtype`` (e.g. 'std_msgs/msg/String').

        ``qos`` is the profile the publisher offers, stored as rosbag2 Jazzy stores it, so
        ``ros2 bag play`` offers the same: 'reliable', 'transient_local' (reliable and
        latched for late joiners) or 'best_effort'. Without ``depth`` it is stored as
        Jazzy's recorder sees a publisher (:func:`publisher_qos`); with ``depth`` as a
        keep-last history of that many messages. ``offered`` (a list of
        :class:`rosbags.interfaces.Qos`, one per publisher, as read from the graph)
        replaces both.
        """
        if not isinstance(name, str) or not name.startswith("/"):
            raise ValueError(f"{self.path}: topic name = {name!r} (must be absolute, '/...')")
        if name in self._connections:
            raise ValueError(f"{self.path}: topic {name} added twice")
        try:
            msgdef, rihs01 = definition(msgtype)
        except KeyError:
            raise ValueError(f"{self.path}: {name} msgtype = {msgtype!r} (must be a ROS 2 "
                             "Jazzy message type such as 'std_msgs/msg/String')") from None
        if qos not in QOS_PRESETS:
            raise ValueError(f"{self.path}: {name} qos = {qos!r} "
                             f"(must be one of {', '.join(QOS_PRESETS)})")
        if depth is not None and (not isinstance(depth, Integral) or depth < 1):
            raise ValueError(f"{self.path}: {name} depth = {depth!r} (must be an int >= 1)")
        profiles = list(offered) if offered else [
            _offered_qos(qos, None if depth is None else int(depth))]
        self._connections[name] = self._writer.add_connection(
            name, msgtype, msgdef=msgdef, rihs01=rihs01, offered_qos_profiles=profiles)
        if self.storage == "sqlite3":
            self._writer.storage.conn.commit()

    def write(self, topic: str, t_ns: int, data: bytes | memoryview) -> None:
        """Append CDR ``data`` on ``topic`` with log time ``t_ns`` (simulation time, ns)."""
        connection = self._connections.get(topic)
        if connection is None:
            raise KeyError(f"{self.path}: topic {topic!r} was not added "
                           f"(added: {', '.join(self._connections) or 'none'})")
        if isinstance(t_ns, bool) or not isinstance(t_ns, Integral) or t_ns < 0:
            raise ValueError(f"{self.path}: {topic} t_ns = {t_ns!r} (must be an int >= 0, ns)")
        if not isinstance(data, (bytes, memoryview)):
            raise TypeError(f"{self.path}: {topic} data is {type(data).__name__} "
                            "(must be CDR bytes, see chute_common.messages.serialize)")
        self._writer.write(connection, int(t_ns), data)
        if self.storage == "sqlite3":
            self._writer.storage.conn.commit()
            return
        mcap = self._writer.storage
        if mcap.chunk.bio.tell() == 0:              # rosbags wrote the chunk (> 1 MiB)
            mcap.bio.flush()
            self._chunk_since = None
        elif self._chunk_since is None:             # first message of a new chunk
            self._chunk_since = time.monotonic()
        elif time.monotonic() - self._chunk_since >= MCAP_FLUSH_PERIOD_S:
            self.flush()

    def write_many(self, items) -> None:
        """:meth:`write` of every (topic, t_ns, data) of ``items``, in order, at a fraction
        of the cost: the same checks, then the records appended to the open MCAP chunk as
        rosbags' own writer appends them (the same bytes, the chunk closed past 1 MiB as
        there), or one sqlite3 transaction."""
        ids = {name: c.id for name, c in self._connections.items()}
        checked = []
        for topic, t_ns, data in items:
            cid = ids.get(topic)
            if cid is None:
                raise KeyError(f"{self.path}: topic {topic!r} was not added "
                               f"(added: {', '.join(ids) or 'none'})")
            if type(t_ns) is not int and (isinstance(t_ns, bool)
                                          or not isinstance(t_ns, Integral)):
                raise ValueError(f"{self.path}: {topic} t_ns = {t_ns!r} (must be an int >= 0, "
                                 "ns)")
            if t_ns < 0:
                raise ValueError(f"{self.path}: {topic} t_ns = {t_ns!r} (must be an int >= 0, "
                                 "ns)")
            if type(data) is not bytes and not isinstance(data, (bytes, memoryview)):
                raise TypeError(f"{self.path}: {topic} data is {type(data).__name__} "
                                "(must be CDR bytes, see chute_common.messages.serialize)")
            checked.append((cid, int(t_ns), data))
        if not checked:
            return
        writer = self._writer
        if writer.storage is None:
            raise ValueError(f"{self.path}: bag is closed")
        times = [t for _, t, _ in checked]
        lo, hi = min(times), max(times)
        counts = Counter(cid for cid, _, _ in checked)
        for cid, n in counts.items():
            writer.counts[cid] += n
        writer.min_timestamp = min(lo, writer.min_timestamp)
        writer.max_timestamp = max(hi, writer.max_timestamp)
        if self.storage == "sqlite3":
            writer.storage.cursor.executemany(
                "INSERT INTO messages (topic_id, timestamp, data) VALUES(?, ?, ?)", checked)
            writer.storage.conn.commit()
            return
        mcap = writer.storage
        for cid, n in counts.items():
            mcap.channel_stats[cid] += n
        pack = _MCAP_MESSAGE.pack
        chunk = mcap.chunk
        pos = chunk.bio.tell()
        parts = []
        for cid, t_ns, data in checked:
            chunk.msgs[cid].append((t_ns, pos))
            parts.append(pack(0x05, 22 + len(data), cid, 0, t_ns, t_ns))
            parts.append(data)
            pos += 31 + len(data)
            if t_ns < chunk.message_start_time:
                chunk.message_start_time = t_ns
            if t_ns > chunk.message_end_time:
                chunk.message_end_time = t_ns
            if pos > 2**20:                         # where rosbags closes a chunk
                chunk.bio.write(b"".join(parts))
                parts = []
                mcap.close_chunk()
                mcap.bio.flush()
                self._chunk_since = None
                chunk = mcap.chunk
                pos = 0
        chunk.bio.write(b"".join(parts))
        mcap.message_start_time = min(lo, mcap.message_start_time)
        mcap.message_end_time = max(hi, mcap.message_end_time)
        if mcap.chunk.bio.tell() == 0:
            self._chunk_since = None
        elif self._chunk_since is None:
            self._chunk_since = time.monotonic()
        elif time.monotonic() - self._chunk_since >= MCAP_FLUSH_PERIOD_S:
            self.flush()

    def flush(self) -> None:
        """Hand every message written so far to the operating system (see module notes).

        ``write`` already does this for sqlite3, and for MCAP once a chunk is 1 MiB or
        :data:`MCAP_FLUSH_PERIOD_S` old; a live recorder calls it from a timer so that a
        message on a quiet topic is not held back until the next write.
        """
        if self._writer.storage is None:
            raise ValueError(f"{self.path}: bag is closed")
        if self.storage == "sqlite3":
            self._writer.storage.conn.commit()
            return
        mcap = self._writer.storage
        if mcap.chunk.msgs:
            mcap.close_chunk()
        mcap.bio.flush()
        self._chunk_since = None

    def has_topic(self, name: str) -> bool:
        """Has topic ``name`` been added?"""
        return name in self._connections

    def close(self) -> None:
        """Write the bag's index and ``metadata.yaml``; further calls do nothing."""
        storage = self._writer.storage
        if storage is None:
            return
        # rosbags names itself as the distribution; the bag is Jazzy's format
        if self.storage == "sqlite3":
            storage.conn.execute("UPDATE schema SET ros_distro = ?", (ROS_DISTRO,))
        close_storage = storage.close
        storage.close = lambda version, metadata: close_storage(version, _distro(metadata))
        try:
            self._writer.close()
        except BaseException:
            self._writer.abort()
            raise
        meta = self.path / "metadata.yaml"
        meta.write_text(_distro(meta.read_text(encoding="utf-8")), encoding="utf-8")
        if self.storage == "sqlite3":
            db = sqlite3.connect(self.path / f"{self.path.name}.db3")
            try:
                db.execute("PRAGMA journal_mode=DELETE")
            finally:
                db.close()


def _distro(metadata: str) -> str:
    """Bag metadata text with ``ros_distro: jazzy`` for rosbags' own name."""
    return re.sub(r"^(\s*)ros_distro: rosbags$", rf"\1ros_distro: {ROS_DISTRO}", metadata,
                  flags=re.M)


def find_bag(path: str | Path) -> Path:
    """The bag folder at ``path``: ``path`` itself or, for a run folder, ``path/bag``."""
    path = Path(path)
    for folder in (path, path / "bag"):
        if (folder / "metadata.yaml").is_file():
            return folder
    raise FileNotFoundError(f"{path}: no rosbag2 bag here (no metadata.yaml in it or in "
                            f"{path / 'bag'})")


class BagReader:
    """An existing bag (mcap or sqlite3) at ``path``, or in ``path/bag`` for a run folder.

    Messages are deserialised with the Jazzy type store of :mod:`chute_common.messages`.
    """

    def __init__(self, path: str | Path):
        self.path = find_bag(path)
        self._reader = Reader(self.path)
        self._reader.open()

    def __enter__(self) -> "BagReader":
        return self

    def __exit__(self, *exc_info) -> bool:
        self.close()
        return False

    def close(self) -> None:
        """Close the storage file."""
        self._reader.close()

    def topics(self) -> dict[str, tuple[str, int]]:
        """``{topic: (msgtype, message count)}`` of every topic in the bag."""
        out: dict[str, tuple[str, int]] = {}
        for conn in self._reader.connections:
            _, count = out.get(conn.topic, (conn.msgtype, 0))
            out[conn.topic] = (conn.msgtype, count + conn.msgcount)
        return out

    def messages(self, topics: list[str] | None = None) -> Iterator[tuple[str, int, str, Any]]:
        """``(topic, t_ns, msgtype, msg)`` in log-time order (ties in write order).

        ``topics`` limits the topics read; naming a topic the bag lacks is an error.
        """
        connections = self._reader.connections
        if topics is not None:
            present = {c.topic for c in connections}
            missing = [t for t in topics if t not in present]
            if missing:
                raise KeyError(f"{self.path}: no topic {', '.join(missing)} in the bag "
                               f"(has: {', '.join(sorted(present))})")
            connections = [c for c in connections if c.topic in topics]
            if not connections:
                return
        for conn, t_ns, data in self._reader.messages(connections=connections):
            yield conn.topic, t_ns, conn.msgtype, deserialize(data, conn.msgtype)


def read_messages(path: str | Path,
                  topics: list[str] | None = None) -> Iterator[tuple[str, int, str, Any]]:
    """``(topic, t_ns, msgtype, msg)`` of the bag at ``path``; see :meth:`BagReader.messages`."""
    with BagReader(path) as reader:
        yield from reader.messages(topics)


def topics(path: str | Path) -> dict[str, tuple[str, int]]:
    """``{topic: (msgtype, message count)}`` of the bag at ``path``."""
    with BagReader(path) as reader:
        return reader.topics()
