"""seek_guest finds the guest and not the furniture; tray_empty and restock at the bar."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

ROBOT = Path(__file__).resolve().parents[2] / "robots" / "esther_tray.yaml"

ROOM = """\
room: {{width: 6, height: 6}}
robot: {{start: [1, 1]}}
objects:
  - table: {{name: table, at: [3, 4.5], radius: 0.5}}
  - box: {{name: bar, at: [5.5, 1], size: [0.6, 1.5]}}
guests:
{guests}
"""
MISSION = """\
mission: t
duration: {duration}
limits: {{speed: 0.3, accel: 0.3, jerk: 0.5}}
robot: {robot}
world: room.yaml
tree:
{tree}
"""


def write(tmp_path: Path, tree: str, guests: str, duration: float = 120) -> str:
    (tmp_path / "room.yaml").write_text(ROOM.format(guests=guests))
    path = tmp_path / "m.yaml"
    path.write_text(MISSION.format(duration=duration, robot=ROBOT, tree=tree))
    return str(path)


def test_seek_guest_heads_for_the_guest_not_the_table(run, tmp_path):
    tree = "  sequence: [seek_guest: {dock_range: 0.8}, dock, serve: {seconds: 1}]"
    ran = run(write(tmp_path, tree, "  - stand: {at: [4.5, 3.2]}"), seed=2)
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0
    assert (s["offers"], s["wasted_docks"], s["guests_offered"]) == (1, 0, 1)
    assert any("guest found" in e for e in ran.trace["event"])


def test_no_guest_means_seek_guest_never_docks_at_the_furniture(run, tmp_path):
    tree = "  sequence: [seek_guest: {dock_range: 0.8}, dock, serve: {seconds: 1}]"
    ran = run(write(tmp_path, tree, "  []", duration=90), seed=2)
    s = ran.summary
    assert s["status"] == "completed" and s["serves"] == 0 and s["collisions"] == 0
    assert s["distance_m"] > 5.0  # it roamed the room all the while


def test_restock_fills_the_tray_at_the_bar_only(run, tmp_path):
    # a thirsty guest next to the start empties one place; tray_empty is still FAILURE
    serve = "[serve: {seconds: 1}, invert: {child: tray_empty}"
    far = write(tmp_path, f"  sequence: {serve}, restock: {{seconds_per_glass: 2 s}}]", "  []")
    ran = run(far)
    assert ran.summary["status"] == "success"  # a full tray needs no restock
    assert ran.summary["tray_glasses"] == 6 and ran.summary["restocks"] == 0
    guest = "  - stand: {at: [1, 2.1]}"
    at_bar = write(
        tmp_path,
        "  sequence: [move: {by: [0, 0.01]}, serve: {seconds: 1},"
        " navigate: {to: bar}, restock: {seconds_per_glass: 2 s}]",
        guest,
    )
    ran = run(at_bar)
    s = ran.summary
    assert s["drinks_served"] == 1 and s["status"] == "success"
    assert s["restocks"] == 1 and s["tray_glasses"] == 6
    away = write(
        tmp_path,
        "  sequence: [move: {by: [0, 0.01]}, serve: {seconds: 1},"
        " restock: {seconds_per_glass: 2 s}]",
        guest,
    )
    ran = run(away)
    assert ran.summary["status"] == "failure" and ran.summary["tray_glasses"] == 5
    assert any("restock refused: not at the bar" in e for e in ran.trace["event"])


def test_guest_ahead_sees_a_guest_in_front_of_the_way_the_robot_came(run, tmp_path):
    # a guest 0.6 m from the robot (rim to rim) at a bearing of 67.5 degrees, where sensor 2
    # looks: in front after a step north (22.5 degrees off the way the robot came), not after
    # a step east (67.5 degrees off); the simulator's judge agrees both times
    guest = "  - stand: {at: [1.421, 2.016]}"
    north = "  sequence: [move: {by: [0, 0.05]}, guest_ahead, serve: {seconds: 1}]"
    ran = run(write(tmp_path, north, guest))
    s = ran.summary
    assert s["status"] == "success" and (s["offers"], s["wasted_docks"]) == (1, 0)
    east = "  sequence: [move: {by: [0.05, 0]}, guest_ahead, serve: {seconds: 1}]"
    ran = run(write(tmp_path, east, guest))
    assert ran.summary["status"] == "failure" and ran.summary["serves"] == 0
    assert ran.summary["end"]["node"] == "Guest Ahead"
    # ... where a serve anyway would have been a wasted dock
    anyway = "  sequence: [move: {by: [0.05, 0]}, serve: {seconds: 1}]"
    ran = run(write(tmp_path, anyway, guest))
    assert (ran.summary["offers"], ran.summary["wasted_docks"]) == (0, 1)


def test_guest_ahead_does_not_take_the_furniture_for_a_guest(run, tmp_path):
    # the table is 0.55 m north of the robot after the step (rim to rim), nobody is there
    tree = "  sequence: [move: {to: [2, 2.7]}, move: {by: [0, 0.05]}, guest_ahead]"
    ran = run(write(tmp_path, tree, "  []"))
    s = ran.summary
    assert s["status"] == "failure" and s["collisions"] == 0
    assert ran.summary["end"]["node"] == "Guest Ahead"


def one_offer_in_front(ran) -> list[str]:
    """Assert the run succeeded with one offer, no wasted dock and no collision; its events."""
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0
    assert (s["offers"], s["wasted_docks"]) == (1, 0)
    return [e for e in ran.trace["event"] if e]


def test_seek_guest_steps_back_from_a_guest_too_near_and_finds_them_again(run, tmp_path):
    # a guest 0.2 m east of the start (rim to rim): seek_guest steps back west, away from them,
    # roams and finds them again from where a dock can reach them. (Until the landing of
    # waiterbt/nav/follow.py, this run's roam also came at the guest along a sensor's axis and
    # the serve was an offer in front; it now meets them 16 degrees off the axis of the sensor
    # that sees them, the dock along that axis loses them from its cone, and guest_ahead fails:
    # the dock's aim, not the step back -- docs/navigation.md#finding-guests)
    tree = "  sequence: [seek_guest: {dock_range: 0.8}, dock]"
    ran = run(write(tmp_path, tree, "  - stand: {at: [1.7, 1], radius: 0.25}"))
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0
    events = [e for e in ran.trace["event"] if e]
    assert any("step back" in e for e in events)
    assert any("guest found" in e for e in events)
    first = next(i for i, e in enumerate(ran.trace["event"]) if "step back" in e)
    assert min(ran.trace["x"][first:]) < -0.05  # it did go west first


def test_seek_guest_covers_the_whole_room_when_nobody_is_there(run, tmp_path):
    # no guest: the roam visits the room cell by cell -- every part of the 6 x 6 m room is
    # within the IR's reach at some time in 150 s
    ran = run(write(tmp_path, "  seek_guest: {dock_range: 0.8}", "  []", duration=150), seed=1)
    x = [1 + v for v in ran.trace["true_x"]]
    y = [1 + v for v in ran.trace["true_y"]]
    reach = 0.25 + 1.2
    cells = [(i + 0.5, j + 0.5) for i in range(6) for j in range(6)]
    seen = {c for c in cells for px, py in zip(x[::10], y[::10]) if math.dist(c, (px, py)) <= reach}
    # the cells not seen can only be inside (or hidden by) the table and the bar
    unseen = set(cells) - seen
    assert all(math.dist(c, (3, 4.5)) < 1.2 or c[0] > 4.9 for c in unseen), unseen
    assert len(seen) >= 30


def test_map_nodes_without_a_map_are_errors_at_the_node(tmp_path):
    from waiterbt.core.errors import InvalidFile
    from waiterbt.mission import load_mission

    path = tmp_path / "nomap.yaml"
    path.write_text(
        "mission: t\nlimits: {speed: 0.3, accel: 0.3, jerk: 0.5}\ntree:\n"
        "  sequence: [seek_guest, dock, guest_ahead]\n"
    )
    with pytest.raises(InvalidFile) as info:
        load_mission(path)
    lines = str(info.value).splitlines()
    assert any(line.startswith(f"{path}:4:14: error: 'Seek Guest' needs a map") for line in lines)
    assert any(line.startswith(f"{path}:4:32: error: 'Guest Ahead' needs a map") for line in lines)


def test_seek_guest_goes_back_for_a_guest_it_saw_on_the_way(run, tmp_path):
    # two guests in sight of the start (3, 1), east-north-east and west-north-west: seek_guest
    # serves the nearer, then heads straight for the other, whom it saw at the start and
    # remembers though the IR no longer reaches them from where it served -- rather than
    # roaming the room until it comes across them (19 s later, without the memory)
    tree = (
        "  repeat:\n    count: 2\n    child:\n"
        "      sequence: [seek_guest: {dock_range: 0.8}, dock, serve: {seconds: 1}]"
    )
    guests = "  - stand: {at: [4.29, 1.54]}\n  - stand: {at: [1.61, 1.57]}"
    path = write(tmp_path, tree, guests, duration=60)
    room = tmp_path / "room.yaml"
    room.write_text(room.read_text().replace("start: [1, 1]", "start: [3, 1]"))
    ran = run(path, seed=2)
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0
    assert (s["offers"], s["guests_offered"], s["wasted_docks"]) == (2, 2, 0)
    t, events = ran.trace["t"], ran.trace["event"]
    serves = [t[i] for i, e in enumerate(events) if "serve" in e.split(";")]
    assert serves[1] - serves[0] < 10.0, serves


def test_a_guest_already_in_front_is_served_from_where_the_robot_stands(run, tmp_path):
    # the robot stops 0.28 m short of a guest ahead (east, rim to rim): too near to come in
    # towards, but in front of the way it came -- seek_guest serves from there, no step back
    tree = (
        "  sequence: [move: {by: [0.5, 0]}, seek_guest: {dock_range: 0.8}, dock, guest_ahead,"
        " serve: {seconds: 1}]"
    )
    ran = run(write(tmp_path, tree, "  - stand: {at: [2.25, 1.2], radius: 0.25}"))
    events = one_offer_in_front(ran)
    assert any("guest found in front" in e for e in events)
    assert not any("step back" in e for e in events)
