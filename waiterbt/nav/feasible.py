"""Can a route be driven at all while the standing guests stand? A check on the ground truth.

A guest of kind ``stand`` that is there the whole run (no ``arrive`` or ``leave``) never
moves (``waiterbt/sim/guests.py``): where one stands in a 1.1 m aisle or a doorway, no
navigation gets past for the whole run. This check says which places of a route cannot be
reached from the robot's start for that reason, from the concrete world alone (the room, its
objects and its guests as :func:`~waiterbt.world.randomise.sample_world` draws them) --
independently of the planner ``navigate`` uses and of what the robot senses
(``docs/navigation.md#rooms-that-cannot-be-done``).

The free space for the robot's centre is the room shrunk by ``radius + clearance`` less
every object and every standing guest grown by the same (true discs, fine polygons: a way
that is open by a millimetre counts as open). A named place can be reached when its ring
(the robot's rim ``gap`` from the outline, where ``navigate`` ends) meets the part of that
free space the start lies in; a point, when it lies in that part. Walkers and wanderers are
left out: they move, and a way they close now is open later.
"""

from __future__ import annotations

from collections.abc import Sequence

import shapely
from shapely.geometry import Point, box
from shapely.ops import unary_union

from waiterbt.nav.planner import core_geometry
from waiterbt.world.model import World
from waiterbt.world.shapes import Vec

#: segments per quarter circle of the grown discs (0.3 mm off a true disc of 0.5 m)
QUAD_SEGS = 32
#: the default clearance (m) kept off everything: the estop guard's default corridor
#: ``margin`` -- a way that passes a guest nearer than that is one the mission's own guard
#: stops the robot on (it judges the disc grown by its margin along the path)
CLEARANCE_M = 0.05


def standing_guests(world: World) -> list[tuple[Vec, float]]:
    """The guests that stand in one place the whole run: (centre, radius) each."""
    return [(g.start, g.radius) for g in world.guests if g.kind == "stand" and not g.scheduled]


def free_space(world: World, radius_m: float, clearance_m: float) -> shapely.Geometry:
    """Where the robot's centre may be with its disc ``clearance_m`` off the walls, the
    objects and the standing guests."""
    grow = radius_m + clearance_m
    cut = [core_geometry(o).buffer(o.rounding_m + grow, QUAD_SEGS) for o in world.objects]
    cut += [Point(c).buffer(r + grow, QUAD_SEGS) for c, r in standing_guests(world)]
    if world.room is None:
        raise ValueError("the feasibility check needs a walled room")
    w, h = world.room
    area = box(grow, grow, w - grow, h - grow)
    return area.difference(unary_union(cut)) if cut else area


def unreachable(
    world: World,
    goals: Sequence[str | Vec],
    radius_m: float,
    gap_m: float = 0.45,
    clearance_m: float = CLEARANCE_M,
    start: Vec | None = None,
) -> list[str | Vec]:
    """The goals of a route (place names or map points) that cannot be reached from
    ``start`` (default: the world's robot start) while the standing guests stand: empty when
    the whole route can be driven. A route that starts where the robot cannot stand counts
    every goal as unreachable."""
    here = world.start if start is None else start
    free = free_space(world, radius_m, clearance_m)
    parts = getattr(free, "geoms", [free])
    mine = [p for p in parts if p.buffer(1e-9).covers(Point(here))]
    if not mine:
        return list(goals)
    part = mine[0]
    solids = {o.name: o for o in world.solids() if o.name}
    out: list[str | Vec] = []
    for goal in goals:
        if isinstance(goal, str):
            obj = solids.get(goal)
            if obj is None:
                raise KeyError(f"no place {goal!r} in the world")
            ring = core_geometry(obj).buffer(obj.rounding_m + radius_m + gap_m, QUAD_SEGS)
            ok = ring.exterior.intersects(part)
        else:
            ok = part.buffer(1e-9).covers(Point(goal))
        if not ok:
            out.append(goal)
    return out
