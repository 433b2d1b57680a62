"""The recorder's feed files (chute_common.feed): what the dynamics or the environment
appends, the recorder reads back whole, however the writes and reads interleave, and a
writer that replaces a killed one goes on in the feed's next part."""
from __future__ import annotations

import random

import pytest

from chute_common.feed import (DYNAMICS_TOPICS, ENVIRONMENT_TOPICS, FEED_TOPICS, MAGIC,
                               FeedReader, FeedWriter)


def _messages(rng, n):
    return [(rng.choice(FEED_TOPICS), rng.randbytes(rng.randrange(0, 900))) for _ in range(n)]


@pytest.mark.parametrize("keep", [None, ("/chute/state",), ("/chute/payload/imu", "/clock")])
def test_records_come_back_in_order_whatever_the_reads_catch(tmp_path, keep):
    """Messages written in bursts (one write per burst, as the dynamics does each air
    sample) and read while they are being written: the same topics and bytes in the same
    order, none twice. The reader is handed the file in arbitrary slices (a read may end
    inside a record's header or payload). A reader of some topics (``keep``: the analysis
    takes /chute/state) gets those records alone, and counts every record."""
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
    r = FeedReader(mirror, keep)
    got, at = [], 0
    with open(mirror, "ab") as out:
        while at < len(whole):
            k = rng.randrange(1, 700)
            out.write(whole[at:at + k])
            out.flush()
            at += k
            got += r.read()
    wanted = [m for m in msgs if keep is None or m[0] in keep]
    assert keep is None or 0 < len(wanted) < len(msgs) / 4
    assert got == wanted and r.records == len(msgs) and r.torn_bytes == 0 and r.problem is None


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


def test_the_topic_table_keeps_the_dynamics_indices_of_feed_1():
    """A record names its topic by index: the environment's topics were appended after the
    dynamics' twelve, whose indices are those of the first version of the format."""
    assert DYNAMICS_TOPICS == (
        "/clock", "/chute/canopy/pose", "/chute/payload/pose", "/chute/canopy/odom",
        "/chute/payload/odom", "/chute/riser/force", "/chute/payload/imu",
        "/chute/payload/baro", "/chute/payload/temperature", "/chute/payload/gnss",
        "/chute/state", "/chute/markers")
    assert FEED_TOPICS == DYNAMICS_TOPICS + ENVIRONMENT_TOPICS
    assert set(ENVIRONMENT_TOPICS) == {"/chute/env/wind", "/chute/env/wind/canopy",
                                       "/chute/env/gust", "/chute/env/atmosphere"}


def test_a_writer_replacing_a_killed_one_goes_on_in_the_next_part(tmp_path):
    """An environment killed mid-write and restarted with the run's parameters: the new
    writer takes environment.feed.1 (then .2), the reader gives every whole record of the
    first part, drops and counts its torn tail, and goes on in the next parts, in order."""
    rng = random.Random(9)
    path = tmp_path / "environment.feed"
    first = _messages(rng, 40)
    w = FeedWriter(path, next_part=True)
    assert w.path == str(path) and w.part == 0
    for topic, data in first:
        w.add(topic, data)
    w.flush()
    with open(path, "ab") as f:                       # killed inside its next record
        f.write(bytes([1]) + (50).to_bytes(4, "little") + bytes(20))
    r = FeedReader(path)
    assert r.read() == first and r.torn_bytes == 25
    with pytest.raises(FileExistsError):
        FeedWriter(path)                              # only a replacement goes on
    second, third = _messages(rng, 30), _messages(rng, 5)
    w2 = FeedWriter(path, next_part=True)
    assert w2.path == f"{path}.1" and w2.part == 1
    for topic, data in second:
        w2.add(topic, data)
    w2.flush()
    got = r.read()
    w3 = FeedWriter(path, next_part=True)
    assert w3.path == f"{path}.2"
    for topic, data in third:
        w3.add(topic, data)
    w3.close()
    got += r.read()
    assert got == second + third
    assert r.records == len(first) + len(second) + len(third)
    assert r.torn_bytes == 25 and r.problem is None
    assert r.parts == [str(path), f"{path}.1", f"{path}.2"]


def test_the_recorder_takes_a_fed_topic_over_dds_only_for_another_named_node():
    """A fed topic is subscribed over DDS too only for another node's publisher. rmw names
    an endpoint's node _NODE_NAME_UNKNOWN_ until the node's name arrives; taking the feed
    node's own publisher for another's had the recorder receive every pose and IMU sample
    twice in about one launch in three (loop 1.4 against 1.0 s)."""
    from chute_common.ros import UNKNOWN_NODE
    from chute_sim.recorder import UNNAMED_GRACE_S, another_publisher
    own = "chute_dynamics"
    assert not another_publisher([own], own, 0.0)
    assert not another_publisher([], own, 0.0)
    assert another_publisher([own, "chute_attacker"], own, 0.0)
    # not named yet: the feed node's, until it has stayed unnamed for the grace
    assert not another_publisher([UNKNOWN_NODE], own, 0.0)
    assert not another_publisher([own, UNKNOWN_NODE], own, 0.9 * UNNAMED_GRACE_S)
    assert another_publisher([UNKNOWN_NODE], own, UNNAMED_GRACE_S)
