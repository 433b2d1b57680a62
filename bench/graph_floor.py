"""The lockstep graph's floor: its messages with none of its computation.

    python bench/graph_floor.py [--repeats 3] [--steps 1175]

Four processes play the graph of ``chute launch main_pendulum`` with raw messages of the
sizes and rates of that run's bag (below): a "dynamics" publishes each air sample's two
poses, its other messages at their rates, and waits for the "environment"'s two wind
answers, which answers each pose pair with its four messages; a "recorder" takes
everything it subscribes to in bursts (every 20 ms, as chute_sim.recorder does) and an
"analysis" takes /chute/state. Nothing is computed, so the loop's real-time factor is
the most the DDS delivery (Fast DDS 2.14 through rclpy, the nodes' QoS: reliable,
keep-all) allows on this machine, whatever the physics costs.

Three layouts:

* ``dds``: the recorder subscribes to every topic (the graph before the recorder's feed);
* ``feed``: the dynamics appends its own high-rate messages to a feed file
  (chute_common.feed.FeedWriter) and the recorder reads them from it (FeedReader) instead
  of subscribing; they are still published on DDS;
* ``feeds``: the environment's answers through a feed of their own too (``chute launch``
  since the environment's feed): the recorder takes nothing high-rate over DDS.

Prints the median real-time factor (74 s of simulated time at 16 air samples a second),
and each process's CPU per air sample.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

AIR_SAMPLE_S = 0.0625
# topic, bytes, messages per air sample: main_pendulum's bag (chute launch, 73.3 s,
# 1175 air samples; sensors at 100, 25, 5 Hz; markers at 2 Hz)
DYNAMICS = [("/clock", 12, 1.0), ("/chute/canopy/pose", 76, 1.0),
            ("/chute/payload/pose", 76, 1.0), ("/chute/canopy/odom", 716, 1.0),
            ("/chute/payload/odom", 716, 1.0), ("/chute/riser/force", 76, 1.0),
            ("/chute/payload/imu", 316, 6.24), ("/chute/payload/baro", 44, 1.56),
            ("/chute/payload/temperature", 44, 1.56), ("/chute/payload/gnss", 128, 0.312),
            ("/chute/state", 668, 1.0), ("/chute/markers", 5880, 0.125)]
ENVIRONMENT = [("/chute/env/wind/canopy", 356), ("/chute/env/wind", 356),
               ("/chute/env/gust", 44), ("/chute/env/atmosphere", 108)]
WAITED = ("/chute/env/wind/canopy", "/chute/env/wind")


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _node(role: str, steps: int, layout: str, feed: str) -> None:
    import rclpy
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    from chute_common.ros import Waiter, drain
    from chute_common.feed import FeedReader, FeedWriter
    rclpy.init()
    node = rclpy.create_node(f"floor_{role}")
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     history=HistoryPolicy.KEEP_ALL)

    def payload(n):
        return b"\x00\x01\x00\x00" + bytes(n - 4)

    def sub(topic, cb):
        return (node.create_subscription(String, topic, lambda m: None, qos, raw=True), cb)
    if role == "dynamics":
        pubs = {t: node.create_publisher(String, t, qos) for t, _, _ in DYNAMICS}
        data = {t: payload(n) for t, n, _ in DYNAMICS}
        got = [0]
        subs = [sub(t, lambda m: got.__setitem__(0, got[0] + 1)) for t in WAITED]
        waiter = Waiter(node, [s for s, _ in subs])
        writer = FeedWriter(feed) if layout != "dds" else None
        needed = {"/chute/canopy/pose": 1, "/chute/payload/pose": 1, "/chute/state": 1}
        if layout == "dds":             # the recorder too: /chute/state has two readers
            needed = {t: 2 if t == "/chute/state" else 1 for t in pubs}
        while (any(pubs[t].get_subscription_count() < k for t, k in needed.items())
               or any(s.get_publisher_count() == 0 for s, _ in subs)):
            rclpy.spin_once(node, timeout_sec=0.01)
        time.sleep(1.0)                     # every match settled
        due = {t: 0.0 for t, _, _ in DYNAMICS}
        c0, w0 = _cpu(), time.monotonic()
        for k in range(steps):
            for topic, _, rate in DYNAMICS:
                due[topic] += rate
                while due[topic] >= 1.0 - 1e-9:
                    pubs[topic].publish(data[topic])
                    if writer is not None:
                        writer.add(topic, data[topic])
                    due[topic] -= 1.0
            if writer is not None:
                writer.flush()
            deadline = time.monotonic() + 10.0
            while got[0] < 2 * (k + 1):
                if not drain(subs):
                    if time.monotonic() > deadline:
                        sys.exit(f"no answer to air sample {k} within 10 s")
                    waiter.wait(0.05)
        wall, cpu = time.monotonic() - w0, _cpu() - c0
        if writer is not None:
            writer.close()
        print(f"dynamics {wall:.6f} {cpu / steps * 1e3:.4f}", flush=True)
        time.sleep(1.5)                     # the others drain and report
        return
    if role == "environment":
        pubs = {t: node.create_publisher(String, t, qos) for t, _ in ENVIRONMENT}
        data = {t: payload(n) for t, n in ENVIRONMENT}
        env_writer = FeedWriter(_env_feed(feed)) if layout == "feeds" else None

        def answer(topics):
            if env_writer is not None:          # the feed first, as chute_env.node does
                for t, _ in topics:
                    env_writer.add(t, data[t])
                env_writer.flush()
            for t, _ in topics:
                pubs[t].publish(data[t])
        subs = [sub("/chute/canopy/pose", lambda m: answer(ENVIRONMENT[:1])),
                sub("/chute/payload/pose", lambda m: answer(ENVIRONMENT[1:]))]
        pause, readers = 0.0, []
    else:
        readers = []
        if role == "recorder":
            names = [t for t, _ in ENVIRONMENT] if layout != "feeds" else []
            if layout == "dds":
                names += [t for t, _, _ in DYNAMICS]
            readers = [FeedReader(f) for f in {"dds": [], "feed": [feed],
                                               "feeds": [feed, _env_feed(feed)]}[layout]]
        else:
            names = ["/chute/state"]
        subs = [sub(t, lambda m: None) for t in names]
        pause = 0.02
    waiter = Waiter(node, [s for s, _ in subs]) if subs else None
    c0 = start = None
    last = born = time.monotonic()
    while True:
        if start is None and time.monotonic() - born > 120.0:
            sys.exit(f"{role}: no message within 120 s")
        if waiter is not None:
            waiter.wait(0.05)
        else:                               # nothing on DDS: the feeds only
            time.sleep(0.05)
        n = drain(subs) + sum(len(r.read()) for r in readers)
        if n:
            if start is None:
                start, c0 = time.monotonic(), _cpu()
            last = time.monotonic()
        elif start is not None and time.monotonic() - last > 1.0:
            break
        if pause:
            time.sleep(pause)
    print(f"{role} 0 {(_cpu() - c0) / steps * 1e3:.4f}", flush=True)


def _env_feed(feed: str) -> str:
    """The environment's feed beside the dynamics' one."""
    return str(Path(feed).with_name("environment.feed"))


def run_once(steps: int, layout: str) -> dict:
    """{role: (loop wall s or 0, CPU ms per air sample)} of one floor graph."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               ROS_DOMAIN_ID=str(180 + os.getpid() % 50))
    with tempfile.TemporaryDirectory(prefix="chute-floor-") as tmp:
        feed = str(Path(tmp) / "dynamics.feed")
        args = [str(steps), layout, feed]
        others = [subprocess.Popen([sys.executable, __file__, "--role", r, *args],
                                   stdout=subprocess.PIPE, text=True, env=env)
                  for r in ("recorder", "analysis", "environment")]
        time.sleep(1.0)
        dyn = subprocess.run([sys.executable, __file__, "--role", "dynamics", *args],
                             capture_output=True, text=True, env=env, timeout=600)
        out = {}
        for line in [dyn.stdout] + [p.communicate(timeout=60)[0] for p in others]:
            role, wall, cpu = line.split()
            out[role] = (float(wall), float(cpu))
    return out


def main(argv=None) -> int:
    if argv is None and len(sys.argv) > 1 and sys.argv[1] == "--role":
        _node(sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5])
        return 0
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--steps", type=int, default=1175, help="air samples (1175: 73.4 s)")
    a = ap.parse_args(argv)
    for layout in ("dds", "feed", "feeds"):
        runs = [run_once(a.steps, layout) for _ in range(a.repeats)]
        rtf = [a.steps * AIR_SAMPLE_S / r["dynamics"][0] for r in runs]
        cpu = {role: statistics.median(r[role][1] for r in runs) for role in runs[0]}
        print(f"{layout:5s} loop {statistics.median(rtf):6.1f}x real time "
              f"(runs {', '.join(f'{x:.1f}' for x in rtf)}); CPU per air sample, ms: "
              + ", ".join(f"{k} {v:.3f}" for k, v in cpu.items()), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
