"""A path that starts inside the inflated obstacles leaves them without cutting a corner.

Generated restaurant 10 of the table service (``missions/tables.yaml``): the robot stood
0.37 m from a table's corner, inside the planner's 0.40 m inflation, with guests round it;
the nearest free point lay past the corner, and the straight leg there passed 0.23 m from
it -- under the robot's 0.25 m radius -- and the robot touched the table
(``docs/navigation.md``).
"""

from __future__ import annotations

import pytest
from shapely.geometry import LineString, Point, Polygon

from waiterbt.core.yamlio import load_checked
from waiterbt.nav.planner import PathPlanner
from waiterbt.world.model import parse_world

ROOM = """\
world: corner
room: {width: 6, height: 6}
robot: {start: [1, 1]}
objects:
  - polygon: {name: table, points: [[2, 2], [3, 2], [3, 3], [2, 3]]}
"""
TABLE = Polygon([(2, 2), (3, 2), (3, 3), (2, 3)])
RADIUS_M = 0.25
INFLATE_M = 0.40  # the robot's radius and the 0.15 m clearance
START = (3.30, 2.85)  # 0.30 m from the table's east face, near its north-east corner
#: guests east and south-east of the robot: the nearest free point is north, past the corner
GUESTS = [((3.7, 3.5), 0.25), ((3.6, 2.3), 0.25)]


@pytest.fixture
def world(tmp_path):
    path = tmp_path / "corner.yaml"
    path.write_text(ROOM)
    return load_checked(path, parse_world)


def test_the_leg_out_never_takes_the_robot_nearer_the_table_than_it_stands(world):
    planner = PathPlanner(world, INFLATE_M, GUESTS)
    assert not planner.is_free(START)
    out = planner.nearest_free(START)
    assert LineString([START, out]).distance(TABLE) < RADIUS_M  # the leg that cut the corner
    path = planner.plan(START, (1.0, 5.0))
    # b33afab: that leg, 0.213 m from the corner; now no path from here (navigate waits)
    assert path is None


def test_without_the_guests_the_leg_out_goes_straight_away(world):
    planner = PathPlanner(world, INFLATE_M)
    path = planner.plan(START, (5.0, 5.0))
    assert path is not None
    assert path[1] == pytest.approx((3.40, 2.85), abs=0.01)
    assert LineString(path).distance(TABLE) >= Point(START).distance(TABLE) - 1e-9
