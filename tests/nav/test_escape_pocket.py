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


@pytest.fixture
def planner(tmp_path):
    path = tmp_path / "bar.yaml"
    path.write_text(ROOM)
    return PathPlanner(load_checked(path, parse_world), INFLATE_M)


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


def test_hemmed_in_for_long_the_room_gives_way(monkeypatch):
    # ballroom evening seed 13 (the eleventh round's tree): two guests pressed against the
    # robot's south side, the room's wall 0.3 m to the north, one way clear in the IR
    # (west-south-west) that the escape room refuses: without the wait the robot stood 60 s
    # and the run was `held` at 400.9 s; with it, it steps that way after 10 s and goes on
    import waiterbt
    import waiterbt.nodes.seek_guest as seek_guest

    root = Path(__file__).resolve().parents[2]

    def evening(wait_s: float) -> dict:
        monkeypatch.setattr(seek_guest, "ESCAPE_ROOM_WAIT_S", wait_s)
        mission = waiterbt.load_mission(root / "missions" / "evening.yaml")
        world = root / "missions" / "worlds" / "ballroom_random.yaml"
        return waiterbt.run_mission(mission, seed=13, world=world, duration=420).as_dict()

    wait_s = seek_guest.ESCAPE_ROOM_WAIT_S
    before = evening(math.inf)
    assert before["status"] == "held"
    summary = evening(wait_s)
    assert summary["status"] == "completed"
    assert summary["collisions"] == 0 and not summary["spilled"]
