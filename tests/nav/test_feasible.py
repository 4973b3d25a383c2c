"""The ground-truth feasibility check (waiterbt/nav/feasible.py): which places of a route no
navigation can reach while the standing guests stand
(docs/navigation.md#rooms-that-cannot-be-done)."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import pytest

from waiterbt.nav.feasible import CLEARANCE_M, free_space, standing_guests, unreachable
from waiterbt.world.model import load_world

ROOT = Path(__file__).resolve().parents[2]
RADIUS = 0.25


def world(tmp_path: Path, text: str):
    path = tmp_path / "w.yaml"
    path.write_text(text)
    return load_world(path)


CORRIDOR = "room: {width: 8, height: 1.2}\nrobot: {start: [1, 0.6]}\n"
BAR = "objects:\n  - box: {at: [7.6, 0.6], size: [0.4, 1.0], name: bar}\n"


def test_a_guest_standing_across_a_corridor_closes_what_lies_beyond(tmp_path):
    w = world(tmp_path, CORRIDOR + BAR + "guests:\n  - stand: {at: [4, 0.6], radius: 0.25}\n")
    assert unreachable(w, ["bar", (6.0, 0.6)], RADIUS) == ["bar", (6.0, 0.6)]
    # what lies on the robot's side is open
    assert unreachable(w, [(3.0, 0.6)], RADIUS) == []


@pytest.mark.parametrize(
    "guest",
    [
        "wander: {at: [4, 0.6], radius: 0.25, speed: 0.5}",  # moves: open later
        "stand: {at: [4, 0.6], radius: 0.25, leave: 30 s}",  # not there the whole run
        "stand: {at: [4, 0.6], radius: 0.25, arrive: 30 s}",
    ],
)
def test_only_guests_who_stand_there_the_whole_run_close_a_way(tmp_path, guest):
    w = world(tmp_path, CORRIDOR + BAR + f"guests:\n  - {guest}\n")
    assert standing_guests(w) == []
    assert unreachable(w, ["bar"], RADIUS) == []


@pytest.mark.parametrize(("gap", "closed"), [(0.61, False), (0.59, True)])
def test_a_gap_beside_a_guest_is_open_when_it_takes_the_disc_and_twice_the_clearance(
    tmp_path, gap, closed
):
    # a guest by the wall of a 1.2 m corridor leaves ``gap`` between their rim and the other
    # wall; the robot's disc (0.5 m) passes with CLEARANCE_M (0.05 m) each side: 0.6 m
    assert CLEARANCE_M == 0.05
    r = 0.25
    y = 1.2 - gap - r  # the guest's centre
    w = world(tmp_path, CORRIDOR + BAR + f"guests:\n  - stand: {{at: [4, {y:.4f}], radius: {r}}}\n")
    assert (unreachable(w, ["bar"], RADIUS) == ["bar"]) is closed


def test_a_place_is_reached_at_any_free_spot_of_its_ring(tmp_path):
    # a table in the open with guests standing on three sides of it: the fourth is free
    text = (
        "room: {width: 6, height: 6}\nrobot: {start: [1, 1]}\n"
        "objects:\n  - table: {at: [3, 3], radius: 0.4, name: t1}\n"
        "guests:\n"
        "  - stand: {at: [3, 4.1], radius: 0.25}\n"
        "  - stand: {at: [1.9, 3], radius: 0.25}\n"
        "  - stand: {at: [4.1, 3], radius: 0.25}\n"
    )
    assert unreachable(world(tmp_path, text), ["t1"], RADIUS) == []
    # ... and guests standing all round it, shoulder to shoulder, close it
    ring = "".join(
        f"  - stand: {{at: [{3 + 1.0 * c:.3f}, {3 + 1.0 * s:.3f}], radius: 0.25}}\n"
        for c, s in [(1, 0), (0.7071, 0.7071), (0, 1), (-0.7071, 0.7071), (-1, 0),
                     (-0.7071, -0.7071), (0, -1), (0.7071, -0.7071)]
    )  # fmt: skip
    closed = world(tmp_path, text.split("guests:")[0] + "guests:\n" + ring)
    assert unreachable(closed, ["t1"], RADIUS) == ["t1"]


def test_the_free_space_keeps_the_disc_off_the_walls_objects_and_standing_guests(tmp_path):
    w = world(tmp_path, CORRIDOR + BAR + "guests:\n  - stand: {at: [4, 0.3], radius: 0.2}\n")
    free = free_space(w, RADIUS, CLEARANCE_M)
    from shapely.geometry import Point

    assert free.covers(Point(1, 0.6))
    assert not free.covers(Point(1, 0.29))  # 0.29 m from the wall: under 0.25 + 0.05
    assert not free.covers(Point(4, 0.79))  # 0.49 m from the guest's centre: under 0.5
    assert free.covers(Point(4, 0.85))  # 0.55 m from them, 0.35 m from the top wall
    assert not free.covers(Point(7.2, 0.6))  # against the bar


def test_a_point_goal_in_a_solid_or_a_route_from_a_closed_start_counts_as_unreachable(tmp_path):
    w = world(tmp_path, CORRIDOR + BAR)
    assert unreachable(w, [(7.6, 0.6)], RADIUS) == [(7.6, 0.6)]
    assert unreachable(w, ["bar"], RADIUS, start=(7.6, 0.6)) == ["bar"]
    with pytest.raises(KeyError):
        unreachable(w, ["tabel"], RADIUS)


def test_the_bench_reports_the_generated_rooms_closed_by_their_standing_guests():
    # bench/navigate_rooms.py's crowded corridor 27: a standing guest in the 1.1 m aisle
    # closes the way to the bar for the whole run (found by the earlier rounds' replays, at
    # the failing tick, on the simulator's positions); its restaurant 0 is open
    sys.path.insert(0, str(ROOT / "bench"))
    import navigate_rooms

    import waiterbt

    with tempfile.TemporaryDirectory() as tmp:
        for seed, want in ((27, ["bar"]), (0, [])):
            text, _, places = navigate_rooms.route(seed, "crowded", Path(tmp))
            mission = waiterbt.load_mission(text)
            assert navigate_rooms.closed_places(mission, seed, places) == want
