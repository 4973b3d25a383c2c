"""A step aside from inside the planner's inflated obstacles never takes the robot nearer
the furniture than it stands.

Generated restaurant 4 of the evening (``missions/evening.yaml``, with the tenth round's cap
count): hemmed in beside a pillar, the robot stood 0.41 m from the pillar's south face --
just inside the planner's 0.40 m inflation (a buffered corner's polygon) -- and
``escape_path`` took the IR-clear step north-west. The pillar's corner lay in the 28 degree
gap between two cones, the step's end came 0.247 m from it by the map (under the robot's
0.25 m radius), and the robot touched the pillar (``docs/navigation.md``).
"""

from __future__ import annotations

import math

import pytest
from shapely.geometry import LineString, Point
from shapely.geometry import box as rectangle

from waiterbt.core.yamlio import load_checked
from waiterbt.nav.people import escape_path
from waiterbt.nav.planner import PathPlanner
from waiterbt.robot.corridor import Corridor
from waiterbt.robot.profile import DEFAULT
from waiterbt.world.model import parse_world

ROOM = """\
world: pillar
room: {width: 6, height: 6}
robot: {start: [3, 3]}
objects:
  - box: {name: pillar, at: [1.86, 1.43], size: [0.35, 0.35]}
"""
PILLAR = rectangle(1.685, 1.255, 2.035, 1.605)
INFLATE_M = 0.40  # the robot's radius and seek_guest's 0.15 m clearance
HERE = (1.747, 0.87)  # 0.385 m from the pillar's south face, west of its middle
#: the pillar's face ahead of sensor 2 (67.5 deg), guests close on every side but the
#: north-west, where sensors 0 (157.5 deg) and 1 (112.5 deg) see nothing
RANGES = [math.inf, math.inf, 0.12, 0.15, 0.15, 0.15, 0.15, 0.15]


@pytest.fixture
def planner(tmp_path):
    path = tmp_path / "pillar.yaml"
    path.write_text(ROOM)
    return PathPlanner(load_checked(path, parse_world), INFLATE_M)


def test_the_ir_clear_way_north_west_passes_the_pillars_corner(planner):
    # what the step on main did: the IR sees the way north-west clear ...
    corridor = Corridor(DEFAULT)
    assert corridor.clearance(RANGES, -1.0, 1.0) > 0.5
    assert not planner.is_free(HERE)
    # ... but a 0.3 m step that way ends under the robot's radius from the pillar's corner
    end = (HERE[0] - 0.3 / math.sqrt(2), HERE[1] + 0.3 / math.sqrt(2))
    assert Point(end).distance(PILLAR) < DEFAULT.radius_m
    assert not planner.leaves_safely(HERE, end)


def test_a_step_from_inside_the_inflation_keeps_as_far_from_the_pillar(planner):
    step = escape_path(Corridor(DEFAULT), planner, RANGES, HERE)
    if step is not None:  # none at all (wait and look again) is what main never gave
        assert LineString(step).distance(PILLAR) >= Point(HERE).distance(PILLAR) - 0.01
    # main (bce0157) stepped north-west, 0.247 m from the corner
    assert step is None or LineString(step).distance(PILLAR) > DEFAULT.radius_m + 0.1


def test_a_step_away_from_the_pillar_is_still_taken(planner):
    # the way south (away from the pillar) clear instead: the step goes there
    ranges = [0.15, 0.15, 0.12, 0.15, 0.15, math.inf, math.inf, 0.15]
    step = escape_path(Corridor(DEFAULT), planner, ranges, HERE)
    assert step is not None
    assert step[1][1] < HERE[1]  # south, away from the face
    assert LineString(step).distance(PILLAR) >= Point(HERE).distance(PILLAR) - 0.01
