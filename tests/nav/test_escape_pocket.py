"""A step aside among people does not back the robot into the furniture's pocket.

Ballroom evening seed 198 (at-rest guard): in ``seek_guest`` near the bar, walkers passed on
the robot's south side and two guests stood east and west; the clearest way the IR showed was
north, towards the bar, and each step aside took it there, until it stood 0.2 m from the bar
between the two standing guests -- the only way out back between them, blocked in the IR --
and the run was ``held`` after 60 s (``docs/navigation.md#a-roam-never-hemmed-in``).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import shapely

from waiterbt.core.yamlio import load_checked
from waiterbt.nav.people import escape_path
from waiterbt.nav.planner import PathPlanner
from waiterbt.nodes.seek_guest import ESCAPE_ROOM_M
from waiterbt.robot.corridor import Corridor
from waiterbt.robot.profile import DEFAULT
from waiterbt.world.model import parse_world

ROOM = """\
world: bar
room: {width: 6, height: 6}
robot: {start: [3, 1]}
objects:
  - box: {name: bar, at: [3, 5.3], size: [4, 0.6]}
"""
INFLATE_M = DEFAULT.radius_m + 0.15  # seek_guest's roaming clearance
HERE = (3.0, 4.3)  # the rim 0.45 m from the bar's front (y = 5.0)
#: bearings 157.5, 112.5, ... -157.5 deg (robot frame = map frame here): people east, south
#: and west within 0.1-0.3 m, the bar seen north-north-west and north-north-east
PEOPLE = (0.30, 0.49, 0.49, 0.10, 0.19, 0.20, 0.19, 0.15)
MASK = (True, False, False, True, True, True, True, True)


def _planner(tmp_path, name: str, text: str) -> PathPlanner:
    """seek_guest's planner (its roaming clearance) of the room ``text``."""
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    return PathPlanner(load_checked(path, parse_world), INFLATE_M)


@pytest.fixture
def planner(tmp_path):
    return _planner(tmp_path, "bar", ROOM)


def test_without_the_keep_off_the_step_goes_towards_the_bar(planner):
    path = escape_path(Corridor(DEFAULT), planner, PEOPLE, HERE, MASK)
    assert path is not None
    (x0, y0), (x1, y1) = path
    assert y1 > y0 + 0.05 and abs(x1 - x0) < 0.05  # north, into the pocket


def test_seek_guests_step_aside_stays_out_of_the_pocket(planner):
    path = escape_path(Corridor(DEFAULT), planner, PEOPLE, HERE, MASK, ESCAPE_ROOM_M)
    assert path is None  # nothing else is clear: wait for the people to move


def test_a_step_past_the_bars_end_is_taken(planner):
    # ballroom evening seed 17: by the bar's west end with guests south and east, the way
    # out west-north-west passes the bar's corner; a rule that kept every step off the
    # furniture refused it, and the run was held. The way beyond the step is free: taken
    here = (1.06, 4.24)  # the rim 0.5 m below the bar's front, just inside its west end (x=1)
    ranges = (math.inf, 1.15, 0.55, 0.18, 0.48, math.inf, 0.07, math.inf)
    mask = (False, False, False, True, True, False, True, False)
    path = escape_path(Corridor(DEFAULT), planner, ranges, here, mask, ESCAPE_ROOM_M)
    assert path is not None
    (x0, y0), (x1, y1) = path
    assert x1 < x0 - 0.05  # west, past the bar's end
    assert planner.free.contains(shapely.Point(x1, y1))


def test_a_way_out_away_from_the_bar_is_still_taken(planner):
    # the walkers on the south side have gone: the way out is open, and taken
    ranges = (0.30, 0.49, 0.49, 0.10, 0.19, math.inf, math.inf, 0.15)
    mask = (True, False, False, True, True, False, False, True)
    path = escape_path(Corridor(DEFAULT), planner, ranges, HERE, mask, ESCAPE_ROOM_M)
    assert path is not None
    (x0, y0), (x1, y1) = path
    assert y1 < y0 - 0.05  # south, away from the bar


def _ballroom_evening(monkeypatch, constant: str, value: float, seed: int, duration: float):
    """The evening mission on ``ballroom_random.yaml`` with ``seek_guest``'s ``constant`` set
    to ``value``: its summary."""
    import waiterbt
    import waiterbt.nodes.seek_guest as seek_guest

    monkeypatch.setattr(seek_guest, constant, value)
    root = Path(__file__).resolve().parents[2]
    mission = waiterbt.load_mission(root / "missions" / "evening.yaml")
    world = root / "missions" / "worlds" / "ballroom_random.yaml"
    return waiterbt.run_mission(mission, seed=seed, world=world, duration=duration).as_dict()


def _held_without_and_completed_with(monkeypatch, constant: str, off: float, seed: int, t: float):
    import waiterbt.nodes.seek_guest as seek_guest

    value = getattr(seek_guest, constant)
    before = _ballroom_evening(monkeypatch, constant, off, seed, t)
    assert before["status"] == "held"
    summary = _ballroom_evening(monkeypatch, constant, value, seed, t)
    assert summary["status"] == "completed"
    assert summary["collisions"] == 0 and not summary["spilled"]


def test_hemmed_in_for_long_the_room_gives_way(monkeypatch):
    # ballroom evening seed 13 (the eleventh round's tree): two guests pressed against the
    # robot's south side, the room's wall 0.3 m to the north, one way clear in the IR
    # (west-south-west) that the escape room refuses: without the wait the robot stood 60 s
    # and the run was `held` at 400.9 s; with it, it steps that way after 10 s and goes on
    _held_without_and_completed_with(monkeypatch, "ESCAPE_ROOM_WAIT_S", math.inf, 13, 420)


TABLE_ROOM = """\
world: table
room: {width: 6, height: 6}
robot: {start: [1, 1]}
objects:
  - table: {name: t, at: [3, 3], radius: 0.6}
"""
#: ballroom evening seed 139 at 250 s: the robot's centre 0.408 m from a 0.6 m table's rim
#: (just outside the 0.40 m inflation), a guest pressed north-east (0.07 m) and one west
#: (0.38 m); the IR clear only west-south-west, where a 0.3 m step passes the table 0.365 m
#: off -- inside the inflation, 11.5 cm from the table by the map
BESIDE = (2.899, 4.003)
PRESSED = (0.38, math.inf, 0.07, 0.97, 1.18, 0.16, 0.23, math.inf)
PRESSED_MASK = (True, False, True, False, True, False, False, False)


@pytest.fixture
def by_table(tmp_path):
    return _planner(tmp_path, "table", TABLE_ROOM)


def test_pressed_beside_a_table_no_step_ends_in_the_inflation(by_table):
    corridor = Corridor(DEFAULT)
    for room in (ESCAPE_ROOM_M, 0.0):
        assert escape_path(corridor, by_table, PRESSED, BESIDE, PRESSED_MASK, room) is None


def test_hemmed_in_for_long_a_step_keeping_the_gap_is_taken(by_table):
    from waiterbt.nodes.seek_guest import ESCAPE_GAP_M

    floor = DEFAULT.radius_m + ESCAPE_GAP_M
    path = escape_path(Corridor(DEFAULT), by_table, PRESSED, BESIDE, PRESSED_MASK, 0.0, floor)
    assert path is not None
    (x0, y0), (x1, y1) = path
    assert x1 < x0 - 0.2 and y1 < y0  # west-south-west, past the table
    assert by_table.leg_clearance((x0, y0), (x1, y1)) >= floor
    assert not by_table.free.contains(shapely.Point(x1, y1))  # inside the inflation


def test_the_gap_is_kept_when_the_clear_way_grazes_the_table(by_table):
    # the same pressing guests, the robot 0.10 m further east: the 0.3 m step
    # west-south-west would pass the table 0.328 m off (a 7.8 cm gap); only the 0.1 m
    # shuffle that way keeps the 10 cm gap, and it is the step taken
    here = (3.0, 4.0)
    corridor = Corridor(DEFAULT)
    loose = escape_path(corridor, by_table, PRESSED, here, PRESSED_MASK, 0.0, 0.30)
    assert loose is not None and math.dist(*loose) == pytest.approx(0.3)
    floor = DEFAULT.radius_m + 0.1
    path = escape_path(corridor, by_table, PRESSED, here, PRESSED_MASK, 0.0, floor)
    assert path is not None
    assert math.dist(*path) <= 0.1 + 1e-9
    assert by_table.leg_clearance(*path) >= floor


def test_pressed_beside_a_table_for_long_the_robot_steps_out(monkeypatch):
    # ballroom evening seed 139 (the at-rest guard with the escape room's wait): pressed by
    # two guests beside table 2, the one clear way passing the table 11.5 cm off; without the
    # gap rule (ESCAPE_GAP_M = inf: no step may end in the inflation) the robot dithered
    # 60 s and the run was `held` at 304.1 s; with it, it steps out and goes on
    _held_without_and_completed_with(monkeypatch, "ESCAPE_GAP_M", math.inf, 139, 320)
