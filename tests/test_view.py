"""The live view (chute_analysis/app/view.py): a Foxglove WebSocket client connects,
subscribes, and decodes the transforms and the scene; the port is released after.

The client (tests/foxglove_client.py) is written here from the protocol's spec: its own
WebSocket framing and a protobuf decoder driven by the schema the server advertises, so
what it decodes is what the Foxglove app would. The transforms are checked against the
model's own geometry (the frames of the bag's states), the scene against the scenario's.
"""
from __future__ import annotations

import json
import math
import re
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("foxglove")

from chute_common import messages as M  # noqa: E402
from chute_common.errors import EXIT_FAILED  # noqa: E402
from chute_analysis.app.view import LiveView, SceneBuilder, Geometry, play_bag  # noqa: E402
from chute_sim.transforms import frames_of  # noqa: E402

from foxglove_client import Client, decode, descriptor_messages  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def port_is_free(port: int) -> bool:
    with socket.socket() as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


@pytest.fixture(scope="module")
def short_bag(tmp_path_factory):
    """A batch run of the elastic pendulum case, 4 s of it, with its bag."""
    d = tmp_path_factory.mktemp("view")
    case = d / "case.yaml"
    case.write_text(f"base: {ROOT / 'config/cases/main_pendulum_elastic.yaml'}\n"
                    "integration: {t_max_s: 4.0}\n"
                    "environment: {wind: {model: constant, velocity_enu_mps: [6.0, 2.0, 0.0]}}\n")
    subprocess.run([sys.executable, "-m", "chute_analysis.app.cli", "simulate", str(case),
                    "--out", str(d / "run"), "--quiet"], check=True, cwd=ROOT)
    return d / "run"


def test_client_decodes_transforms_and_scene_of_a_played_bag(short_bag):
    from chute_analysis.app.play import load_bag
    _, msgs = load_bag(short_bag)
    states = {t: M.deserialize(d, "sensor_msgs/msg/JointState") for t, n, d in msgs
              if n == "/chute/state"}
    doc = json.loads(M.deserialize(next(d for _, n, d in msgs if n == "/chute/scenario"),
                                   "std_msgs/msg/String").data)
    view = LiveView(port=0)
    port = view.port
    client = Client("127.0.0.1", port)
    wall = []

    def play():
        t0 = time.monotonic()
        play_bag(view, short_bag, 4.0)
        wall.append(time.monotonic() - t0)
    player = threading.Thread(target=play)
    try:
        # /tf is advertised from the start; the scene once the scenario has arrived
        chans = client.wait_for_topics(["/tf"])
        client.subscribe([chans["/tf"]])
        player.start()
        chans = client.wait_for_topics(["/chute/scene"])
        client.subscribe([chans["/chute/scene"]])
        got = {"/tf": [], "/chute/scene": []}
        for ch, t_ns, payload in client.messages(timeout=60):
            got[ch["topic"]].append((t_ns, payload))
    finally:
        client.close()
        player.join()
        view.close()
    # every state's transforms arrived (the bag has 65: 4 s at 16 Hz and the last)
    assert len(got["/tf"]) == len(states) == 65
    # the scene at most 30 times a wall second, at a /tf: the bag plays 4 s in ~1 s, a
    # /tf every 15.6 ms, a scene every third (~21; 15 seen with the machine busy, when
    # the client subscribed late), and still coming in the last second of the flight
    scenes = got["/chute/scene"]
    assert 5 <= len(scenes) <= 30 * wall[0] + 1, (len(scenes), wall)
    assert scenes[-1][0] >= 3_000_000_000
    # transforms: map -> canopy, payload, confluence at each state's stamp, the model's
    l1 = doc["derived"]["canopy_cp_from_confluence_m"]
    t_ns, data = got["/tf"][-1]
    tf = M.deserialize(data, chans["/tf"]["schemaName"])
    assert [x.child_frame_id for x in tf.transforms] == ["canopy", "payload", "confluence"]
    assert all(x.header.frame_id == "map" for x in tf.transforms)
    x = np.asarray(states[t_ns].position)[:26]
    expected = frames_of(x[None, :], l1)
    for tr in tf.transforms[:2]:
        p, q = expected[tr.child_frame_id]
        v = tr.transform
        assert [v.translation.x, v.translation.y, v.translation.z] == pytest.approx(p[0], abs=1e-9)
        assert [v.rotation.x, v.rotation.y, v.rotation.z, v.rotation.w] == pytest.approx(q[0], abs=1e-12)
    # the elastic lines stretch: the confluence point sits delta below the unstretched one
    # on the canopy axis, where the riser spring carries the tension: its length is
    # L_R0 + T / K_R, K_R = 15 M3 g / L_R0 (program MAIN; the dashpot's share, 0.73 N s/m
    # times the chain's rate, is a few N of 600 kN: micrometres)
    conf = np.array([getattr(tf.transforms[2].transform.translation, k) for k in "xyz"])
    o0, cp = expected["confluence"][0][0], expected["canopy"][0][0]
    axis = (cp - o0) / np.linalg.norm(cp - o0)
    delta = float(np.dot(o0 - conf, axis))
    assert delta > 0.0 and np.linalg.norm(o0 - delta * axis - conf) < 1e-6
    forces = {t: M.deserialize(d, "geometry_msgs/msg/WrenchStamped") for t, n, d in msgs
              if n == "/chute/riser/force"}
    f = forces[t_ns].wrench.force
    tension = math.sqrt(f.x ** 2 + f.y ** 2 + f.z ** 2)
    sc = doc["scenario"]
    l_r0, m3 = sc["riser"]["length_m"], sc["payload"]["mass_kg"]
    qx, qy, qz, qw = expected["payload"][1][0]
    z_axis = np.array([2 * (qx * qz + qw * qy), 2 * (qy * qz - qw * qx), 1 - 2 * (qx * qx + qy * qy)])
    attach = expected["payload"][0][0] + sc["payload"]["attach_to_cm_m"] * z_axis
    k_r = 15.0 * m3 * sc["constants"]["gravity_mps2"] / l_r0
    assert np.linalg.norm(conf - attach) == pytest.approx(l_r0 + tension / k_r, abs=1e-5)
    # the scene, decoded with the advertised schema
    scene = chans["/chute/scene"]
    assert (scene["schemaName"], scene["encoding"]) == ("foxglove.SceneUpdate", "protobuf")
    types = descriptor_messages(scene["schema"])
    scene_ns, scene_data = got["/chute/scene"][-1]
    update = decode(types, ".foxglove.SceneUpdate", scene_data)
    ents = {e["id"]: e for e in update["entities"]}
    assert set(ents) == {"canopy", "payload", "rigging", "trail", "wind"}
    assert ents["canopy"]["frame_id"] == "canopy" and ents["canopy"].get("frame_locked")
    assert ents["payload"]["frame_id"] == "payload"
    cyl = ents["payload"]["cylinders"][0]["size"]
    p = doc["scenario"]["payload"]
    assert (cyl["x"], cyl["z"]) == pytest.approx((p["diameter_m"], p["length_m"]))
    riser = ents["rigging"]["lines"][1]["points"]
    # from the confluence point of the transforms at the scene's own time (the scene is
    # rate-limited: the last one need not be at the last state)
    tf_at = {t: M.deserialize(d, chans["/tf"]["schemaName"]) for t, d in got["/tf"]}
    conf_then = tf_at[scene_ns].transforms[2].transform.translation
    assert [riser[0][k] for k in "xyz"] == pytest.approx(
        [conf_then.x, conf_then.y, conf_then.z], abs=1e-6)
    wind = ents["wind"]["arrows"][0]
    assert wind["shaft_length"] + wind["head_length"] == pytest.approx(2.0 * math.hypot(6, 2))
    assert port_is_free(port)


def test_wind_arrow_points_along_the_wind():
    g = Geometry(10.0, 9.0, 4.0, 1.8, 45.0, -10.0, 20.0)
    sb = SceneBuilder(g)
    sb.wind = np.array([3.0, -4.0, 1.0])
    sb.set_frames(0.0, {"canopy": ((0, 0, 100), (0, 0, 0, 1)), "payload": ((0, 0, 0), (0, 0, 0, 1)),
                        "confluence": ((0, 0, 60), (0, 0, 0, 1))})
    pytest.importorskip("foxglove")
    from chute_analysis.app.view import _rotate
    # the arrow's x axis rotated by its quaternion is the wind's direction
    update = sb.update(0.0)
    assert update is not None
    # rebuild the same quaternion the builder uses and check it
    d = sb.wind / np.linalg.norm(sb.wind)
    axis = np.cross((1.0, 0.0, 0.0), d)
    s = np.linalg.norm(axis)
    half = 0.5 * math.atan2(s, d[0])
    q = (*(axis / s * math.sin(half)), math.cos(half))
    assert _rotate(q, (1.0, 0.0, 0.0)) == pytest.approx(d)


def test_a_malformed_message_does_not_stop_the_view():
    view = LiveView(port=0)
    try:
        view.feed("/chute/riser/force", "geometry_msgs/msg/WrenchStamped", 1, b"\x00\x01")
        view.feed("/chute/env/wind", "geometry_msgs/msg/TwistWithCovarianceStamped", 2,
                  M.twist_with_covariance_stamped_bytes(0.0, "map", (1, 2, 3), (0, 0, 0),
                                                        (0.0,) * 36))
        assert view.fed == 2 and view._wind.tolist() == [1.0, 2.0, 3.0]
    finally:
        view.close()


def test_a_burst_of_messages_keeps_the_client_connected():
    """A lockstep run feeds the view ~1,400 messages in 0.15 s, a bag at --rate 0 faster
    still. The server's time goes through the SDK's control queue, 1,024 deep, whose
    overflow disconnects the client (1,500 broadcasts in a loop did): it is sent at most
    every TIME_PERIOD_S, and the client stays connected to the burst's last message."""
    from chute_analysis.app.view import TIME_PERIOD_S
    force = "/chute/riser/force"
    view = LiveView(port=0, topics=[(force, "geometry_msgs/msg/WrenchStamped")])
    client = Client("127.0.0.1", view.port, timeout=2.0)
    try:
        chans = client.wait_for_topics([force])
        client.subscribe([chans[force]])
        time.sleep(0.3)                    # the subscription reaches the server
        n = 3000
        t0 = time.monotonic()
        for i in range(n):
            view.feed(force, "geometry_msgs/msg/WrenchStamped", i * 1_000_000,
                      M.wrench_stamped_bytes(i * 1e-3, "payload", (0.0, 0.0, 1.0 + i),
                                             (0.0, 0.0, 0.0)))
        elapsed = time.monotonic() - t0
        data, times = [], 0
        try:
            while True:
                kind, frame = client.receive()
                if kind == "binary" and frame[0] == 0x01:
                    data.append(int.from_bytes(frame[5:13], "little"))
                elif kind == "binary" and frame[0] == 0x02:
                    times += 1
        except TimeoutError:               # 2 s of silence: the burst has all come
            pass
    finally:
        client.close()
        view.close()
    assert data and data[-1] == (n - 1) * 1_000_000     # connected to the end
    assert 1 <= times <= elapsed / TIME_PERIOD_S + 2, (times, elapsed)


def test_a_busy_port_is_one_line_and_exit_2():
    from chute_common.errors import UserError
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        with pytest.raises(UserError, match=r"cannot serve on 127.0.0.1:\d+"):
            LiveView(port=s.getsockname()[1])


@pytest.mark.slow
@pytest.mark.ros
def test_client_follows_a_lockstep_launch_and_the_port_is_released(tmp_path):
    """chute launch --view-wait: the run starts once a client has subscribed, and the
    client decodes transforms and scenes of the lockstep run from its first step on (best
    effort: not every one); the run ends cleanly (exit 0, the view's too) and the port is free again.

    Guards what a 6-s run over in ~0.15 s of wall time exposed in the view: it subscribed
    to each topic only as discovery named it (over 0.5 s), took one message per pass of
    its loop, and made its channels after its server was up (a client that connected in
    between was refused its /tf subscription, "Unknown channel ID")."""
    from chute_analysis.app.play import load_bag
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    case = tmp_path / "case.yaml"
    case.write_text(f"base: {ROOT / 'config/cases/main_pendulum.yaml'}\n"
                    "integration: {t_max_s: 6.0}\n")
    proc = subprocess.Popen([sys.executable, "-m", "chute_analysis.app.cli", "launch", str(case),
                             "--out", str(tmp_path / "run"), "--quiet", "--no-analysis",
                             "--view-wait", "120", "--view-port", str(port)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    client, deadline = None, time.monotonic() + 120.0
    while client is None and time.monotonic() < deadline and proc.poll() is None:
        try:
            client = Client("127.0.0.1", port)
        except OSError:
            time.sleep(0.02)
    assert client is not None, proc.communicate()
    chans = client.wait_for_topics(["/tf", "/chute/scene"])
    client.subscribe([chans["/tf"], chans["/chute/scene"]])
    got = {"/tf": [], "/chute/scene": []}
    try:
        for ch, t_ns, payload in client.messages(timeout=120):
            got[ch["topic"]].append((t_ns, payload))
    except ConnectionError:          # the view closes when the run ends
        pass
    finally:
        client.close()
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert "waiting up to 120 s for a Foxglove client on ws://127.0.0.1:" in err
    assert got["/tf"] and got["/chute/scene"]
    # the bag's /tf is the recorder's, one per /chute/state (97 at 62.5 ms); the view
    # builds its own the same way from the states it gets best effort. Measured with two
    # busy loops on the 2 cores: 80-97 of them, from the first or second state; with
    # three: 71-97 from the first, the transport dropping runs of states, the tail too
    # (the last seen at 4.4 and 5.3 s in 2 launches of 12; at 4.9 s once in CI; a drain
    # that waited for the run's last state did not bring them back). Before the mends:
    # none (the refused subscription) or one (a view that subscribed late, or that took
    # a message per pass)
    topics, msgs = load_bag(tmp_path / "run")
    bag_tf = [t for t, name, _ in msgs if name == "/tf"]
    seen = [t for t, _ in got["/tf"]]
    assert seen[0] <= 1e9, (seen[:1], bag_tf[:1])
    assert len(seen) >= 0.25 * len(bag_tf), (len(seen), len(bag_tf))
    tf = M.deserialize(got["/tf"][-1][1], "tf2_msgs/msg/TFMessage")
    assert [x.child_frame_id for x in tf.transforms] == ["canopy", "payload", "confluence"]
    # the payload frame's height is the run's altitude at that stamp: between the start
    # (1,828.8 m, 6,000 ft, main_pendulum) and 6 s of ~27 m/s descent below it
    z = tf.transforms[1].transform.translation.z
    assert 1828.8 - 6 * 30.0 < z <= 1828.8 + 1e-6
    update = decode(descriptor_messages(chans["/chute/scene"]["schema"]), ".foxglove.SceneUpdate",
                    got["/chute/scene"][-1][1])
    assert {"canopy", "payload", "rigging"} <= {e["id"] for e in update["entities"]}
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"] == "complete" and summary["node_exit_codes"]["view"] == 0
    assert summary["launch"]["view_port"] == port and summary["launch"]["view_wait_s"] == 120
    timing = summary["launch_timing_s"]
    assert timing["view_ready"] <= timing["view_client"] <= timing["run_started"]
    assert port_is_free(port)


@pytest.mark.slow
@pytest.mark.ros
def test_a_launch_no_client_joins_fails_naming_the_wait(tmp_path):
    """--view-wait with no client: the launch fails after the wait (exit 3, status
    failed, the message names the URL and the option), no node has run, the bag exists."""
    case = tmp_path / "case.yaml"
    case.write_text(f"base: {ROOT / 'config/cases/main_pendulum.yaml'}\n"
                    "integration: {t_max_s: 2.0}\n")
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "chute_analysis.app.cli", "launch", str(case),
                           "--out", str(tmp_path / "run"), "--quiet", "--no-analysis",
                           "--view-wait", "1.5", "--view-port", "0"],
                          cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert proc.returncode == EXIT_FAILED, proc.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"] == "failed"
    assert re.search(r"no Foxglove client subscribed to the view on ws://127\.0\.0\.1:\d+ "
                     r"within 1\.5 s \(--view-wait\)", summary["message"]), summary["message"]
    timing = summary["launch_timing_s"]
    assert "run_started" not in timing and "dynamics" not in summary["node_exit_codes"]
    assert (tmp_path / "run" / "bag" / "metadata.yaml").exists()     # the recorder's, empty
    assert time.monotonic() - t0 >= 1.5
