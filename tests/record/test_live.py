"""``--live``: a WebSocket client subscribes to the Foxglove server of a running simulation,
receives the advertised channels and decodes messages of /cmd_vel and /behavior_tree_log."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.record.live_helpers import live_run, receive

pytest.importorskip("websockets.sync.client")
pytest.importorskip("foxglove")
mcap_records = pytest.importorskip("mcap.records")
mcap_ros2_decoder = pytest.importorskip("mcap_ros2.decoder")

ROOT = Path(__file__).resolve().parents[2]
WANTED = ("/cmd_vel", "/behavior_tree_log")


def _decode(channel: dict, data: bytes):
    schema = mcap_records.Schema(
        id=1, name=channel["schemaName"], encoding=channel["schemaEncoding"],
        data=channel["schema"].encode(),
    )  # fmt: skip
    return mcap_ros2_decoder.DecoderFactory().decoder_for(channel["encoding"], schema)(data)


def test_a_client_subscribes_and_decodes_cmd_vel_and_the_tree_log(tmp_path):
    with live_run("--summary", str(tmp_path / "s.json")) as url:
        topics, got = receive(url, WANTED, _decode)
    assert {"/cmd_vel", "/odom", "/tf", "/tf_static", "/ir/range_0", "/behavior_tree_log",
            "/behavior_tree", "/glass/slosh", "/world"} <= set(topics)  # fmt: skip
    assert topics["/cmd_vel"]["schemaName"] == "geometry_msgs/msg/Twist"
    assert topics["/cmd_vel"]["encoding"] == "cdr"
    assert topics["/behavior_tree_log"]["schemaName"] == "nav2_msgs/msg/BehaviorTreeLog"
    twist = got["/cmd_vel"][0]
    assert abs(twist.linear.x) <= 0.1 and abs(twist.linear.y) <= 0.1 and twist.angular.z == 0
    changes = [c for log in got["/behavior_tree_log"] for c in log.event_log]
    assert changes
    assert all(c.current_status in ("IDLE", "RUNNING", "SUCCESS", "FAILURE") for c in changes)
    assert all(1 <= c.uid <= 9 for c in changes)


@pytest.mark.parametrize(
    ("option", "message"),
    [
        (["--speed", "0"], "--speed must be a positive factor"),
        (["--speed", "nan"], "--speed must be a positive factor"),
        (["--live", "70000"], "--live: 70000 is not a port number"),
    ],
)
def test_bad_pacing_or_port_is_one_line_and_exit_2(option, message, capsys):
    from waiterbt.cli import main

    code = main(["run", str(ROOT / "missions" / "cocktail.yaml"), "--quiet", *option])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err == f"waiterbt run: error: {message}"
