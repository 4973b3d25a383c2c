"""``waiterbt run --record``: a 600 s cocktail run read back with the independent ``mcap`` and
``mcap_ros2`` readers and compared with the CSV trace of the same run."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import pytest

mcap_reader = pytest.importorskip("mcap.reader")
mcap_records = pytest.importorskip("mcap.records")
mcap_ros2_decoder = pytest.importorskip("mcap_ros2.decoder")
defused = pytest.importorskip("defusedxml.ElementTree")

from waiterbt.cli import main  # noqa: E402
from waiterbt.robot.profile import DEFAULT  # noqa: E402
from waiterbt.runtime.trace import fmt, read_trace  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
COCKTAIL = ROOT / "missions" / "cocktail.yaml"
ORIGIN = (6.0, 0.7)  # the ballroom's start: map -> odom at the start

TOPICS = {
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/odom": "nav_msgs/msg/Odometry",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    **{f"/ir/range_{i}": "sensor_msgs/msg/Range" for i in range(8)},
    "/behavior_tree_log": "nav2_msgs/msg/BehaviorTreeLog",
    "/behavior_tree": "std_msgs/msg/String",
    "/waiterbt/events": "std_msgs/msg/String",
    "/ground_truth/odom": "nav_msgs/msg/Odometry",
    "/glass/slosh": "std_msgs/msg/Float64",
    "/world": "visualization_msgs/msg/MarkerArray",
}


class Recording:
    """An MCAP file read by the mcap reader; each topic's messages decoded by mcap_ros2 when
    first asked for (``rec.messages[topic]``: (log time, decoded message) pairs)."""

    def __init__(self, path: Path):
        factory = mcap_ros2_decoder.DecoderFactory()
        self.raw: dict[str, list] = defaultdict(list)
        self.decoders: dict[str, Any] = {}
        with path.open("rb") as f:
            reader = mcap_reader.make_reader(f)
            self.header = reader.get_header()
            summary = reader.get_summary()
            assert summary is not None
            self.types = {
                c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()
            }
            self.schemas = {s.name: s for s in summary.schemas.values()}
            self.encodings = {c.message_encoding for c in summary.channels.values()}
            self.metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                self.raw[channel.topic].append((message.log_time, message.data))
                if channel.topic not in self.decoders:
                    self.decoders[channel.topic] = factory.decoder_for("cdr", schema)
        self.epoch = int(self.metadata["waiterbt"]["epoch_ns"])
        self._decoded: dict[str, list] = {}
        self.messages = _Decoded(self)

    def decode(self, topic: str, t_ns: int, data: bytes):
        return self.decoders[topic](data)

    def times(self, topic: str) -> list[int]:
        return [t - self.epoch for t, _ in self.raw[topic]]


class _Decoded:
    def __init__(self, rec: Recording):
        self.rec = rec
        self.cache: dict[str, list] = {}

    def __getitem__(self, topic: str) -> list:
        if topic not in self.cache:
            decode = self.rec.decoders[topic]
            self.cache[topic] = [(t, decode(data)) for t, data in self.rec.raw[topic]]
        return self.cache[topic]


@pytest.fixture(scope="module")
def cocktail(tmp_path_factory):
    """The 600 s cocktail run, recorded with --record and --trace and a summary."""
    out = tmp_path_factory.mktemp("cocktail")
    code = main(
        [
            "run",
            str(COCKTAIL),
            "--quiet",
            "--record",
            str(out / "run.mcap"),
            "--trace",
            str(out / "run.csv"),
            "--summary",
            str(out / "run.json"),
        ]
    )
    assert code == 0
    summary = json.loads((out / "run.json").read_text())
    return Recording(out / "run.mcap"), read_trace(out / "run.csv"), summary


def test_a_rosbag2_file_with_every_topic_and_full_schemas(cocktail):
    rec, _trace, _summary = cocktail
    assert rec.header.profile == "ros2"
    assert rec.types == TOPICS
    assert rec.encodings == {"cdr"}
    odom = rec.schemas["nav_msgs/msg/Odometry"]
    assert odom.encoding == "ros2msg"
    text = odom.data.decode()
    # the full definition: the type's fields, then each type it uses after a separator
    assert text.startswith("std_msgs/Header header\nstring child_frame_id\n")
    sections = text.split("=" * 80 + "\n")
    names = [s.splitlines()[0] for s in sections[1:]]
    assert sorted(names) == sorted(
        f"MSG: {t}"
        for t in (
            "std_msgs/Header",
            "builtin_interfaces/Time",
            "geometry_msgs/PoseWithCovariance",
            "geometry_msgs/Pose",
            "geometry_msgs/Point",
            "geometry_msgs/Quaternion",
            "geometry_msgs/TwistWithCovariance",
            "geometry_msgs/Twist",
            "geometry_msgs/Vector3",
        )
    )
    log = rec.schemas["nav2_msgs/msg/BehaviorTreeLog"].data.decode()
    assert "MSG: nav2_msgs/BehaviorTreeStatusChange\n" in log
    assert "uint16 uid\n" in log


def test_one_cmd_vel_per_tick_equal_to_the_trace_and_zero_at_the_end(cocktail):
    rec, trace, summary = cocktail
    cmds = rec.messages["/cmd_vel"]
    # 600 s of mission at 20 Hz, then the ticks that bring the robot to rest (node "stop")
    assert len(cmds) == summary["ticks"] == len(trace)
    assert sum(node != "stop" for node in trace["node"]) == 12000
    # the log times are the ticks' mission times (to the nanosecond)
    assert rec.times("/cmd_vel") == [round(t * 1e9) for t in trace["t"]]
    for (_t, twist), vx, vy in zip(cmds, trace["cmd_vx"], trace["cmd_vy"]):
        assert (fmt(twist.linear.x), fmt(twist.linear.y)) == (fmt(vx), fmt(vy))
        assert twist.linear.z == twist.angular.z == 0.0
    last = cmds[-1][1].linear
    assert (last.x, last.y) == (0.0, 0.0)
    assert any(abs(twist.linear.x) > 0.05 for _t, twist in cmds)  # the robot did move


def test_odometry_tf_and_ground_truth_equal_the_trace(cocktail):
    rec, trace, _summary = cocktail
    n = len(trace)
    assert len(rec.raw["/odom"]) == len(rec.raw["/tf"]) == len(rec.raw["/ground_truth/odom"]) == n
    assert rec.times("/odom") == rec.times("/tf") == rec.times("/ground_truth/odom")
    # every odometry message; the transforms and the ground truth of every third tick (the
    # pure-Python decoding of 36 000 messages would take most of the test's time)
    odoms = rec.messages["/odom"]
    every = sorted(set(range(0, n, 3)) | {n - 1})
    for i in range(n):
        odom = odoms[i][1]
        p = odom.pose.pose.position
        assert (fmt(p.x), fmt(p.y)) == (fmt(trace["x"][i]), fmt(trace["y"][i]))
    for i in every:
        t_ns, odom = odoms[i]
        tf = rec.decode("/tf", *rec.raw["/tf"][i])
        truth = rec.decode("/ground_truth/odom", *rec.raw["/ground_truth/odom"][i])
        stamp = odom.header.stamp
        assert stamp.sec * 10**9 + stamp.nanosec == t_ns
        assert (odom.header.frame_id, odom.child_frame_id) == ("odom", "base_link")
        p = odom.pose.pose.position
        assert (fmt(p.x), fmt(p.y)) == (fmt(trace["x"][i]), fmt(trace["y"][i]))
        odom_tf, map_tf = tf.transforms
        assert (odom_tf.header.frame_id, odom_tf.child_frame_id) == ("odom", "base_link")
        assert (odom_tf.transform.translation.x, odom_tf.transform.translation.y) == (p.x, p.y)
        assert (map_tf.header.frame_id, map_tf.child_frame_id) == ("map", "odom")
        g = truth.pose.pose.position
        assert truth.header.frame_id == "map"
        # ground truth is in the map (world) frame: the trace's true pose plus the start
        assert abs(g.x - ORIGIN[0] - trace["true_x"][i]) <= 5e-7 + 1e-9
        assert abs(g.y - ORIGIN[1] - trace["true_y"][i]) <= 5e-7 + 1e-9
        # map -> odom -> base_link is the true pose
        assert abs(map_tf.transform.translation.x + p.x - g.x) < 1e-9
        assert abs(map_tf.transform.translation.y + p.y - g.y) < 1e-9
    slosh = [m.data for _t, m in rec.messages["/glass/slosh"]]
    assert [fmt(s) for s in slosh] == [fmt(s) for s in trace["slosh_ratio"]]
    assert max(slosh) > 0.1


def test_ranges_per_ir_frame_equal_the_trace_with_rep117_infinities(cocktail):
    rec, trace, _summary = cocktail
    row_at = {round(t * 1e9): i for i, t in enumerate(trace["t"])}
    frames = rec.messages["/ir/range_0"]
    ticks = len(trace["t"])
    assert ticks / 3.2 - 2 <= len(frames) <= ticks / 3.2 + 2  # a frame each 0.16 s
    seen_inf = seen_neg = False
    for s in range(8):
        msgs = rec.messages[f"/ir/range_{s}"]
        assert len(msgs) == len(frames)
        current = None
        published = {t - rec.epoch: m for t, m in msgs}
        for i, t in enumerate(trace["t"]):
            current = published.get(round(t * 1e9), current)
            assert current is not None
            expected = trace[f"range_{s}"][i]
            got = current.range
            if math.isnan(expected):
                assert math.isnan(got)
            elif math.isinf(expected):
                assert got == expected
                seen_inf |= expected > 0
                seen_neg |= expected < 0
            else:
                # float32 in the message, 6 decimals in the trace
                assert abs(got - expected) <= 5e-7 + 1e-7 * abs(expected)
        m = msgs[0][1]
        assert m.header.frame_id == f"ir_{s}"
        assert m.radiation_type == 1  # INFRARED
        assert m.field_of_view == pytest.approx(math.radians(DEFAULT.ir.fov_deg), rel=1e-6)
        assert m.min_range == pytest.approx(DEFAULT.ir.min_range_m, rel=1e-6)
        assert m.max_range == pytest.approx(DEFAULT.ir.max_range_m, rel=1e-6)
        assert all(t in row_at for t in (t - rec.epoch for t, _m in msgs))
    assert seen_inf  # nothing in range happens in a ballroom


def test_static_transforms_place_each_sensor_at_its_bearing(cocktail):
    rec, _trace, _summary = cocktail
    [(t0, static)] = rec.messages["/tf_static"]
    assert t0 == rec.epoch
    assert [tf.child_frame_id for tf in static.transforms] == [f"ir_{i}" for i in range(8)]
    for tf, bearing in zip(static.transforms, DEFAULT.ir.bearings_deg):
        assert tf.header.frame_id == "base_link"
        tr, q = tf.transform.translation, tf.transform.rotation
        assert math.degrees(math.atan2(tr.y, tr.x)) == pytest.approx(bearing, abs=1e-9)
        assert math.hypot(tr.x, tr.y) == pytest.approx(DEFAULT.radius_m)
        yaw = math.degrees(2 * math.atan2(q.z, q.w))
        assert (yaw - bearing + 180) % 360 - 180 == pytest.approx(0, abs=1e-9)


def test_tree_and_its_status_changes(cocktail):
    rec, trace, _summary = cocktail
    [(_t, tree)] = rec.messages["/behavior_tree"]
    root = defused.fromstring(tree.data)
    assert root.get("BTCPP_format") == "4"
    nodes = {int(e.get("_uid")): (e.tag, e.get("name")) for e in root.iter() if e.get("_uid")}
    assert nodes[1] == ("Repeat", "Repeat")
    assert nodes[2][0] == "ReactiveFallback"
    assert ("EstopGuard", "Estop Guard") in nodes.values()
    assert ("Serve", "Serve") in nodes.values()
    logs = rec.messages["/behavior_tree_log"]
    assert len(logs) > 20
    statuses = {"IDLE", "RUNNING", "SUCCESS", "FAILURE"}
    last: dict[int, str] = {}
    for t_ns, log in logs:
        assert log.timestamp.sec * 10**9 + log.timestamp.nanosec == t_ns
        for change in log.event_log:
            assert nodes[change.uid][1] == change.node_name
            assert {change.previous_status, change.current_status} <= statuses
            assert change.previous_status != change.current_status
            # each change starts from the node's status after its last change
            assert last.get(change.uid, "IDLE") == change.previous_status
            last[change.uid] = change.current_status
    # the tree's running leaf of each trace row is RUNNING in the log at that time
    serve_uid = next(u for u, (tag, _n) in nodes.items() if tag == "Serve")
    runs = [
        t
        for t, log in logs
        for c in log.event_log
        if c.uid == serve_uid and c.current_status == "RUNNING"
    ]
    serving_rows = [
        round(t * 1e9)
        for t, n, p in zip(trace["t"], trace["node"], [""] + trace["node"][:-1])
        if n == "Serve" and p != "Serve"
    ]
    assert [t - rec.epoch for t in runs] == serving_rows


def test_events_and_the_world(cocktail):
    rec, trace, summary = cocktail
    events = [(t - rec.epoch, m.data) for t, m in rec.messages["/waiterbt/events"]]
    kinds = Counter(text.split()[0] for _t, text in events)
    assert kinds["estop"] == summary["estops"] > 0
    assert kinds["dock"] == summary["docks"] > 0
    assert kinds["serve"] > 0 and kinds["serve"] - kinds["served"] in (0, 1)
    assert events[-1][1] == "outcome completed"
    traced = [
        (round(t * 1e9), e) for t, es in zip(trace["t"], trace["event"]) for e in es.split(";") if e
    ]
    assert [e for e in events if e[1].split()[0] not in ("served", "outcome")] == traced
    # the room once a second, the guests at 10 Hz: decode the first 2 s and the last one
    raw = rec.raw["/world"]
    seconds = round(summary["ticks"] * 0.05)  # the 600 s and the stop after them
    assert seconds >= 600 and len(raw) == seconds + 10 * seconds
    early = [(t - rec.epoch, rec.decode("/world", t, d)) for t, d in raw if t - rec.epoch < 2e9]
    room = [(t, m) for t, m in early if any(k.ns == "tables" for k in m.markers)]
    guests = [(t, m) for t, m in early if all(k.ns == "guests" for k in m.markers)]
    assert [t for t, _m in room] == [0, 10**9]
    assert [t for t, _m in guests] == [k * 10**8 for k in range(20)]
    guests.append((raw[-1][0], rec.decode("/world", *raw[-1])))
    first = room[0][1].markers
    assert Counter(k.ns for k in first) == {
        "walls": 4,
        "boxes": 2,
        "tables": 8,
        "goals": 5,
        "keep_out": 1,
        "robot": 1,
    }
    keep_out = next(k for k in first if k.ns == "keep_out")
    # the speaker's keep-out box, odom [5.35, -0.55]-[5.85, -0.05], in the map frame
    assert keep_out.pose.position.x == pytest.approx(5.6 + ORIGIN[0])
    assert keep_out.pose.position.y == pytest.approx(-0.3 + ORIGIN[1])
    assert keep_out.scale.x == pytest.approx(0.5)

    def in_map(marker_array):  # points are relative to the marker's pose
        return [
            (m.pose.position.x + p.x, m.pose.position.y + p.y)
            for m in marker_array.markers
            for p in m.points
        ]

    points = in_map(guests[0][1])
    assert len(points) == 24
    assert all(0 < x < 12 and 0 < y < 10 for x, y in points)
    # the guests from the world file where they start: the ballroom's first stands at the bar
    assert min(math.dist(p, (4.5, 8.95)) for p in points) < 1e-9
    later = in_map(guests[-1][1])
    assert sum(math.dist(a, b) > 0.5 for a, b in zip(points, later)) >= 5


def test_a_run_interrupted_by_sigint_leaves_a_readable_recording(tmp_path):
    mcap = tmp_path / "cut.mcap"
    summary = tmp_path / "cut.json"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "waiterbt", "run", str(COCKTAIL), "--speed", "5", "--quiet"]
        + ["--record", str(mcap), "--summary", str(summary)],
        env=env,
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 60
        # wait until the first chunk is on disk (a chunk holds about 2 s of a run)
        while not (mcap.exists() and mcap.stat().st_size > 3 * 64 * 1024):
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.1)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 130
    finally:
        if proc.poll() is None:
            proc.kill()
    rec = Recording(mcap)
    ticks = json.loads(summary.read_text())["ticks"]
    assert ticks > 60
    assert len(rec.messages["/cmd_vel"]) == len(rec.messages["/odom"]) == ticks
    assert rec.messages["/waiterbt/events"][-1][1].data == "outcome interrupted"
    last = rec.messages["/cmd_vel"][-1][1].linear
    assert (last.x, last.y) == (0.0, 0.0)  # stopped before the file was closed


def test_a_ctrl_c_landing_while_a_chunk_is_written_leaves_a_whole_recording(tmp_path, monkeypatch):
    """Ctrl-C is taken between two ticks: one landing after a chunk's head is on disk and
    before its records (the moment a default handler would cut the chunk in two, and the
    summary then points into it) ends the run ``interrupted`` with every tick's messages
    readable, none twice."""
    from waiterbt.mission import load_mission
    from waiterbt.record.mcap_file import McapStream
    from waiterbt.record.mcap_recorder import McapRecorder
    from waiterbt.runtime.runner import RunOptions, run_mission

    raw, finish = McapStream._raw, McapStream._finish_chunk
    state = {"in_chunk": 0, "chunks": 0, "sent": False}

    def finish_chunk(self: McapStream) -> None:
        state["in_chunk"], state["chunks"] = 1, state["chunks"] + 1
        try:
            finish(self)
        finally:
            state["in_chunk"] = 0

    def write(self: McapStream, data: bytes | bytearray) -> None:
        if state["in_chunk"]:
            state["in_chunk"] += 1
            # the third chunk, between its head (1st write) and its records (2nd)
            if state["in_chunk"] == 3 and state["chunks"] == 3 and not state["sent"]:
                state["sent"] = True
                os.kill(os.getpid(), signal.SIGINT)
        raw(self, data)

    monkeypatch.setattr(McapStream, "_finish_chunk", finish_chunk)
    monkeypatch.setattr(McapStream, "_raw", write)
    path = tmp_path / "cut.mcap"
    result = run_mission(
        load_mission(COCKTAIL), RunOptions(duration_s=60, recorders=[McapRecorder(path)])
    )
    assert state["sent"]
    assert result.exit_code == 130 and result.summary["status"] == "interrupted"
    ticks = result.summary["ticks"]
    assert 0 < ticks < 1200  # ended by the Ctrl-C, not at the duration (1200 ticks)
    rec = Recording(path)
    stamps = [t for t, _ in rec.raw["/cmd_vel"]]
    assert len(stamps) == len(set(stamps)) == len(rec.raw["/odom"]) == ticks
    assert rec.messages["/waiterbt/events"][-1][1].data == "outcome interrupted"


def test_a_hard_killed_run_keeps_every_chunk_written_before_the_kill(tmp_path):
    """SIGKILL: no summary, but every chunk flushed so far (a chunk at least each wall
    second) is readable by a streaming reader, the ticks in it without a gap."""
    stream_reader = pytest.importorskip("mcap.stream_reader")
    mcap_exceptions = pytest.importorskip("mcap.exceptions")
    mcap = tmp_path / "killed.mcap"
    proc = subprocess.Popen(
        [sys.executable, "-m", "waiterbt", "run", str(COCKTAIL), "--speed", "5", "--quiet"]
        + ["--record", str(mcap)],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        cwd=tmp_path,
    )
    try:
        deadline = time.monotonic() + 60
        while not (mcap.exists() and mcap.stat().st_size > 150 * 1024):
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.1)
        proc.kill()
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    channels: dict[int, str] = {}
    cmd_times: list[int] = []
    with mcap.open("rb") as f:
        records = stream_reader.StreamReader(f, emit_chunks=False).records
        with pytest.raises(mcap_exceptions.EndOfFile):  # no footer: the file was cut
            for record in records:
                if isinstance(record, mcap_records.Channel):
                    channels[record.id] = record.topic
                elif (
                    isinstance(record, mcap_records.Message)
                    and channels[record.channel_id] == "/cmd_vel"
                ):
                    cmd_times.append(record.log_time)
    assert len(cmd_times) >= 40
    steps = {b - a for a, b in zip(cmd_times, cmd_times[1:])}
    assert steps == {50_000_000}  # every tick, 0.05 s apart, none missing


def test_a_real_robot_recording_has_no_simulation_topics(tmp_path):
    """On a driver without ground truth (a real robot): the same file minus the truth, the
    slosh and the room; ranges each tick the driver returns a new frame."""
    from waiterbt.drivers.base import Driver
    from waiterbt.mission import load_mission
    from waiterbt.record.mcap_recorder import McapRecorder
    from waiterbt.robot.perception import Observation
    from waiterbt.runtime.runner import RunOptions, run_mission

    class Robot(Driver):
        name = "scripted"

        def __init__(self) -> None:
            self.t, self.pose, self.v = 0.0, (0.0, 0.0), (0.0, 0.0)

        @classmethod
        def open(cls, robot, world, seed):  # noqa: ANN001, ANN206 - the Driver signature
            return cls()

        def read(self) -> Observation:
            return Observation(self.t, (math.inf,) * 8, self.pose, self.v)

        def command(self, vx: float, vy: float) -> None:
            self.v = (vx, vy)

        def advance(self, dt_s: float) -> None:
            self.pose = (self.pose[0] + self.v[0] * dt_s, self.pose[1] + self.v[1] * dt_s)
            self.t += dt_s

        def close(self) -> None:
            pass

    path = tmp_path / "robot.mcap"
    result = run_mission(
        load_mission(COCKTAIL),
        RunOptions(duration_s=5, recorders=[McapRecorder(path, epoch_ns=10**18)]),
        driver=Robot(),
    )
    rec = Recording(path)
    sim_only = {"/ground_truth/odom", "/glass/slosh", "/world"}
    assert rec.types == {k: v for k, v in TOPICS.items() if k not in sim_only}
    ticks = result.summary["ticks"]
    assert len(rec.raw["/cmd_vel"]) == len(rec.raw["/ir/range_3"]) == ticks
    assert rec.epoch == 10**18 and rec.raw["/cmd_vel"][0][0] == 10**18
    [tf] = rec.messages["/tf"][-1][1].transforms  # odom -> base_link only
    odom = rec.messages["/odom"][-1][1].pose.pose.position
    assert (tf.transform.translation.x, tf.transform.translation.y) == (odom.x, odom.y)
    assert abs(odom.x) + abs(odom.y) > 0.1  # it moved
    assert all(math.isinf(m.range) and m.range > 0 for _t, m in rec.messages["/ir/range_0"])


def test_guests_who_come_and_go_are_drawn_only_while_in_the_room(tmp_path):
    # reception.yaml: guests arrive over the evening; the guests' markers hold only those in
    # the room at that time, never the absent ones (parked far away, NaN in guests())
    from waiterbt.mission import load_mission
    from waiterbt.record.mcap_recorder import McapRecorder
    from waiterbt.runtime.runner import Run, RunOptions
    from waiterbt.world.model import load_world
    from waiterbt.world.randomise import sample_world

    out = tmp_path / "reception.mcap"
    world = ROOT / "missions" / "worlds" / "reception.yaml"
    options = RunOptions(duration_s=120, seed=1, world=str(world), recorders=[McapRecorder(out)])
    Run(load_mission(COCKTAIL), options).execute()
    sampled = sample_world(load_world(world), 1)
    arrive = [g.arrive_s for g in sampled.guests]
    leave = [g.leave_s for g in sampled.guests]
    rec = Recording(out)
    counts = []
    for t_ns, msg in rec.messages["/world"]:
        guests = [m for m in msg.markers if m.ns == "guests"]
        if not guests:
            continue
        pts = [p for m in guests for p in m.points]
        assert all(math.isfinite(p.x) and math.isfinite(p.y) for p in pts)
        t = t_ns / 1e9
        # never more than are due (an arrival is put off while someone stands on its place)
        assert len(pts) <= sum(1 for a, b in zip(arrive, leave) if a <= t < b)
        counts.append(len(pts))
    assert counts[0] < counts[-1] < len(arrive)  # the room fills up, not all are there yet
