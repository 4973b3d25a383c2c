"""seek_guest's roam plans round the people the IR sees (docs/navigation.md#finding-guests)."""

from __future__ import annotations

import math

import pytest

import waiterbt
from waiterbt.drivers.base import Observation
from waiterbt.motion.limits import Limits
from waiterbt.nodes.seek_guest import SeekGuest
from waiterbt.testing import mission_context
from waiterbt.world.places import NavMap

shapely = pytest.importorskip("shapely")

ROOM = "room: {width: 6, height: 4}\nrobot: {start: [1, 2]}\n"


def _to_segment(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    n2 = dx * dx + dy * dy
    t = 0.0 if n2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / n2))
    return math.dist(p, (a[0] + t * dx, a[1] + t * dy))


def test_a_roaming_path_keeps_off_a_guest_beside_its_way(tmp_path):
    # the restaurant evenings' roam e-stops (3206066): a guest already served stands beside
    # the way to the next cell; the cones put them on the path only inside the guard's range
    # (seed 0 at 175 s: nothing on the path, then 0.38 m, an e-stop at 0.24 m). Sensor 3
    # (22.5 degrees) sees someone 0.6 m off: their echo is 0.33 m beside the straight way east
    (tmp_path / "room.yaml").write_text(ROOM)
    world = waiterbt.load_world(str(tmp_path / "room.yaml"))
    ranges = (math.inf, math.inf, math.inf, 0.6, math.inf, math.inf, math.inf, math.inf)
    run = mission_context(Observation(0.0, ranges), Limits(0.3, 0.3, 0.5))
    run.nav_map = NavMap(world)
    node = SeekGuest("seek", 0.8, 0.3, 0.5, 600.0, 0.15, 0.5)
    node.setup(context=run)
    assert node._ready()
    node.sightings = [[4.5, 2.0, 0.0]]  # a guest remembered 3.5 m east: the roam goes there
    path = node._roam_path()
    assert path is not None and math.dist(path[-1], (4.5, 2.0)) < 0.5
    b = math.radians(run.robot.ir.bearings_deg[3])
    reach = run.robot.radius_m + 0.6
    echo = (1.0 + reach * math.cos(b), 2.0 + reach * math.sin(b))
    off = min(_to_segment(echo, a, c) for a, c in zip(path, path[1:]))
    # round the person's 0.3 m disc and the clearance: before, straight past at 0.33 m
    assert off >= 0.6
    run.clear_blackboard()
