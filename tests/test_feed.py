"""The recorder's feed file (chute_sim.feed): what the dynamics appends, the recorder reads
back whole, however the writes and reads interleave."""
from __future__ import annotations

import random

import pytest

from chute_sim.feed import FEED_TOPICS, MAGIC, FeedReader, FeedWriter


def _messages(rng, n):
    return [(rng.choice(FEED_TOPICS), rng.randbytes(rng.randrange(0, 900))) for _ in range(n)]


def test_records_come_back_in_order_whatever_the_reads_catch(tmp_path):
    """Messages written in bursts (one write per burst, as the dynamics does each air
    sample) and read while they are being written: the same topics and bytes in the same
    order, none twice. The reader is handed the file in arbitrary slices (a read may end
    inside a record's header or payload)."""
    rng = random.Random(7)
    msgs = _messages(rng, 600)
    path = tmp_path / "dynamics.feed"
    w = FeedWriter(path)
    assert not w.add("/chute/scenario", b"x") and not w.add("/diagnostics", b"x")
    for i, (topic, data) in enumerate(msgs):
        assert w.add(topic, data)
        if i % 17 == 16:
            w.flush()
    w.close()
    whole = path.read_bytes()
    assert whole.startswith(MAGIC)
    # replay the file into a second path in random slices, reading after each one
    mirror = tmp_path / "mirror.feed"
    mirror.write_bytes(b"")
    r = FeedReader(mirror)
    got, at = [], 0
    with open(mirror, "ab") as out:
        while at < len(whole):
            k = rng.randrange(1, 700)
            out.write(whole[at:at + k])
            out.flush()
            at += k
            got += r.read()
    assert got == msgs and r.records == len(msgs) and r.torn_bytes == 0 and r.problem is None


def test_a_torn_last_record_is_held_back_and_counted(tmp_path):
    """A dynamics killed in the middle of a write leaves part of a record: the reader
    returns the whole ones and counts the rest as torn."""
    path = tmp_path / "dynamics.feed"
    w = FeedWriter(path)
    w.add("/clock", b"\x00\x01\x00\x00" + bytes(8))
    w.add("/chute/state", bytes(100))
    w.close()
    data = path.read_bytes()
    path.write_bytes(data[:-30])
    r = FeedReader(path)
    assert r.read() == [("/clock", b"\x00\x01\x00\x00" + bytes(8))]
    assert r.torn_bytes == 5 + 100 - 30 and r.problem is None


@pytest.mark.parametrize("content, problem", [
    (b"not a feed at all\n", "does not start with"),
    (MAGIC + bytes([len(FEED_TOPICS)]) + (3).to_bytes(4, "little") + b"abc", "topic index"),
])
def test_a_file_that_is_not_a_feed_is_named_not_read(tmp_path, content, problem):
    path = tmp_path / "dynamics.feed"
    path.write_bytes(content)
    r = FeedReader(path)
    assert r.read() == [] and problem in r.problem


def test_the_writer_refuses_an_existing_file(tmp_path):
    """A feed is a new file: a leftover from another run is never appended to."""
    path = tmp_path / "dynamics.feed"
    path.write_bytes(b"old")
    with pytest.raises(FileExistsError):
        FeedWriter(path)


def test_a_reader_waits_for_the_file_to_appear(tmp_path):
    r = FeedReader(tmp_path / "later.feed")
    assert r.read() == []
    w = FeedWriter(tmp_path / "later.feed")
    w.add("/chute/payload/imu", b"abc")
    w.flush()
    assert r.read() == [("/chute/payload/imu", b"abc")]


def test_a_feed_path_that_cannot_be_read_is_named_not_fatal(tmp_path):
    """A folder where the feed should be: the recorder names it and reads nothing."""
    (tmp_path / "dynamics.feed").mkdir()
    r = FeedReader(tmp_path / "dynamics.feed")
    assert r.read() == [] and "dynamics.feed" in r.problem and r.read() == []
