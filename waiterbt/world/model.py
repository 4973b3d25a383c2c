"""World files: the room, its walls, boxes, tables and polygons, the guests, the robot's start
and goals.

A world is plain data (:class:`World`, frozen). :func:`load_world` reads one from YAML with
:func:`waiterbt.core.yamlio.load_checked` and checks it with
:class:`waiterbt.core.params.Reader`, so every
problem is reported as ``FILE:LINE:COL: error: WHAT``. The schema is documented in
``docs/worlds.md``. Coordinates are metres in the world frame (x right along the room's
width, y up along its height, origin at the room's lower-left corner); angles in degrees.

Objects and guests are lists of one-key mappings ``- kind: {params}``, like mission nodes.
The objects are shapes (:mod:`waiterbt.world.shapes`); a kind of object is its class there
and its parameters here (:data:`OBJECT_KINDS`, built by ``_object``).

A world may be *randomised*: ``crowd`` guests (a random number of random guests in an area) and
objects with a ``jitter``. This module is the model and its file format only: the
sampler that draws a concrete world from a seed is :func:`waiterbt.world.randomise.sample_world`,
which builds on these types (the model never imports it); the simulator only ever sees
concrete worlds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from waiterbt.core.errors import Diagnostics, Mark
from waiterbt.core.params import Param, Reader, did_you_mean
from waiterbt.core.yamlio import MarkedList, MarkedMap, load_checked
from waiterbt.world.crowd import CROWD, CrowdSpec, parse_crowd
from waiterbt.world.orders import OrderSource, parse_orders
from waiterbt.world.shapes import (
    Box,
    Polygon,
    Shape,
    Table,
    Vec,
    Wall,
    describe,
    is_convex,
    overlap,
    polygons_overlap,
    signed_area,
)


@dataclass(frozen=True)
class GuestSpec:
    """A guest: a disc that ``stand``s, ``wander``s (random walk) or walks ``waypoints``."""

    kind: str
    start: Vec
    radius: float = 0.25
    speed: float = 0.0  # m/s; for wanderers the mean of their speeds
    pause_s: float = 0.0  # wanderers rest this long on average between walks
    path: tuple[Vec, ...] = ()
    name: str = ""
    thirst: float = 1.0  # chance of taking a drink when offered one (docs/serving.md)
    arrive_s: float = 0.0  # when it comes in (0: there from the start)
    leave_s: float = math.inf  # when it goes (inf: stays to the end)

    @property
    def scheduled(self) -> bool:
        """True if the guest is not there for the whole run (it arrives late or leaves)."""
        return self.arrive_s > 0 or self.leave_s < math.inf


@dataclass(frozen=True)
class World:
    """Everything static in a simulated world, plus the guests' specifications.

    ``crowds`` and the objects' ``jitter_m`` describe a randomised world;
    :func:`~waiterbt.world.randomise.sample_world` resolves them into a concrete one.

    Args:
        name: the world's name.
        source: the file it was read from.
        room: (width, height) of the room, m, walled on four sides; None: unbounded.
        objects: walls, boxes, tables and polygons (:class:`~waiterbt.world.shapes.Shape`).
        guests: the guests' specifications (stand, wander, waypoints).
        start: the robot's start position, m, in the world frame.
        goals: goal points, m, in the world frame.
        start_mark: where the start was written (for messages).
        crowds: randomised groups of guests, resolved by sampling.
    """

    name: str = "empty"
    source: str = "<empty>"
    room: Vec | None = None  # (width, height) in metres; None: unbounded
    objects: tuple[Shape, ...] = ()
    guests: tuple[GuestSpec, ...] = ()
    start: Vec = (0.0, 0.0)
    goals: tuple[Vec, ...] = ()
    start_mark: Mark = Mark("<empty>")
    crowds: tuple[CrowdSpec, ...] = ()
    #: (kind, guests) of a generated room (``generate:``): each seed draws its own room
    generator: tuple[str, str] | None = None
    #: table service: fixed orders and random streams (``waiterbt/world/orders.py``)
    orders: tuple[OrderSource, ...] = ()

    @property
    def randomised(self) -> bool:
        """True if :func:`~waiterbt.world.randomise.sample_world` would draw anything."""
        jitter = any(o.jitter_m > 0 for o in self.objects)
        return bool(self.crowds) or jitter or self.generator is not None

    def walls(self) -> list[Shape]:
        """Every object that encloses no area: the room's four sides, then the ``wall``
        objects."""
        out = []
        if self.room is not None:
            w, h = self.room
            corners = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
            out += [Wall(corners[i], corners[(i + 1) % 4], name="room") for i in range(4)]
        return out + [o for o in self.objects if not o.solid]

    def solids(self) -> list[Shape]:
        """Every object that encloses an area (boxes, tables, polygons), in the file's order."""
        return [o for o in self.objects if o.solid]

    def solid_at(self, p: Vec, margin: float = 0.0) -> Shape | None:
        """The solid that ``p`` is inside (grown by ``margin``), or None."""
        for o in self.objects:
            if o.solid and o.contains(p, margin):
                return o
        return None

    def inside_room(self, p: Vec, margin: float = 0.0) -> bool:
        if self.room is None:
            return True
        return margin <= p[0] <= self.room[0] - margin and margin <= p[1] <= self.room[1] - margin


EMPTY = World()

_NAME = Param("name", "str", default="", doc="label in messages and plots")
_BLACK = Param("black", "bool", default=False, doc="invisible to the IR sensors")
_AT = Param("at", "vec2", "m", doc="centre [x, y]")
_JITTER = Param("jitter", "float", "m", 0.0, "random shift of the centre per seed", min=0, max=5)
OBJECT_KINDS: dict[str, list[Param]] = {
    "wall": [Param("from", "vec2", "m"), Param("to", "vec2", "m"), _BLACK, _NAME],
    "box": [
        _AT,
        Param("size", "vec2", "m", doc="[along x, along y]", min=0.0, exclusive_min=True),
        Param("angle", "float", "deg", 0.0, "rotation, counter-clockwise"),
        _BLACK,
        _NAME,
        _JITTER,
    ],
    "table": [
        _AT,
        Param("radius", "float", "m", min=0.0, exclusive_min=True),
        _BLACK,
        _NAME,
        _JITTER,
    ],
    "polygon": [
        Param("points", "list", "m", doc="[[x, y], ...]: the corners in order, at least 3"),
        _BLACK,
        _NAME,
        _JITTER,
    ],
}
_G_RADIUS = Param("radius", "float", "m", 0.25, "body radius", min=0.05, max=1.0)
_G_SPEED = Param("speed", "float", "m/s", 0.6, "walking speed", min=0.0, max=2.0)
_G_THIRST = Param(
    "thirst", "float", None, 1.0, "chance of taking a drink when offered", min=0.0, max=1.0
)
_G_ARRIVE = Param("arrive", "float", "s", 0.0, "when it comes in (0: from the start)", min=0.0)
_G_LEAVE = Param("leave", "float", "s", math.inf, "when it goes (after 'arrive')", min=0.0)
_G_TIMES = [_G_ARRIVE, _G_LEAVE]
GUEST_KINDS: dict[str, list[Param]] = {
    "stand": [_AT, _G_RADIUS, _NAME, _G_THIRST, *_G_TIMES],
    "wander": [
        _AT,
        _G_RADIUS,
        _G_SPEED,
        Param("pause", "float", "s", 3.0, "mean rest between walks", min=0.0),
        _NAME,
        _G_THIRST,
        *_G_TIMES,
    ],
    "waypoints": [
        Param("path", "list", "m", doc="[[x, y], ...], walked in a loop from the first"),
        _G_RADIUS,
        _G_SPEED,
        _NAME,
        _G_THIRST,
        *_G_TIMES,
    ],
}
#: the kinds of generated room (``generate: {kind: ...}``, waiterbt/world/rooms.py)
ROOM_KINDS = ("restaurant", "lounge", "two_rooms", "corridor")
#: how many guests a generated room has
GUEST_LEVELS = ("none", "some", "crowded")
_GENERATE = [
    Param("kind", "choice", doc="the kind of room", choices=ROOM_KINDS),
    Param("guests", "choice", default="crowded", doc="how many guests", choices=GUEST_LEVELS),
]
_TOP = [
    Param("world", "str", default="", doc="world name (default: the file name)"),
    Param("goals", "list", "m", (), "goal points [[x, y], ...]"),
    Param("objects", "list", None, ()),
    Param("guests", "list", None, ()),
    Param("orders", "list", None, (), "table service: orders and streams (docs/serving.md)"),
]
#: the largest room side and the farthest the start or an object may be from the origin (m):
#: the simulator rasterises the room on a 2 cm grid (world/geometry.py), 100 m is 200 MB
MAX_EXTENT_M = 100.0
_ROOM = [
    Param(
        "width", "float", "m", doc="extent along x", min=0.0, max=MAX_EXTENT_M, exclusive_min=True
    ),
    Param(
        "height", "float", "m", doc="extent along y", min=0.0, max=MAX_EXTENT_M, exclusive_min=True
    ),
]
_ROBOT = [Param("start", "vec2", "m", doc="start position [x, y] of the robot's centre")]
_POINT = Param("point", "vec2", "m")
#: crowd parameters that take one value or a range [low, high]; the default is the range
_GUEST_ENTRIES = {**GUEST_KINDS, "crowd": CROWD}  # for hints; crowds are read by parse_crowd


def load_world(path: str | Path) -> World:
    """Load and check a world file.

    A randomised world comes back with its ranges unresolved; draw the concrete world of a
    seed with :func:`waiterbt.world.randomise.sample_world`.

    Args:
        path: the world file (YAML, ``docs/worlds.md``).

    Returns:
        The world, as the file describes it.

    Raises:
        InvalidFile: every problem found, as ``FILE:LINE:COL: error: WHAT`` lines.
    """
    return load_checked(path, parse_world)


def parse_world(doc: Any, name: str, diags: Diagnostics) -> World | None:
    """Check a loaded world document; every problem goes to ``diags``."""
    reader = Reader(diags)
    top_mark = getattr(doc, "mark", Mark(name))
    top = reader.params(doc, _TOP, top_mark, "the world", extra_keys=("room", "robot", "generate"))
    if not isinstance(doc, MarkedMap) or top is None:
        return None
    if "generate" in doc:
        return _generated(reader, doc, top["world"] or Path(name).stem, name)
    room = None
    if "room" in doc:
        checked = reader.params(doc["room"], _ROOM, doc.value_mark("room"), "'room'")
        room = (checked["width"], checked["height"]) if checked else None
    robot = None
    if "robot" not in doc:
        reader.error(top_mark, "missing section 'robot'", "add 'robot: {start: [x, y]}'")
    else:
        robot = reader.params(doc["robot"], _ROBOT, doc.value_mark("robot"), "'robot'")
    objects = [_item(reader, raw, m, OBJECT_KINDS, "object") for raw, m in _items(doc, "objects")]
    guests, crowds = [], []
    for raw, m in _items(doc, "guests"):
        if isinstance(raw, MarkedMap) and list(raw) == ["crowd"]:
            mark = raw.value_mark("crowd")
            crowds.append(parse_crowd(reader, raw["crowd"], mark, room, GUEST_KINDS))
        else:
            guests.append(_item(reader, raw, m, _GUEST_ENTRIES, "guest"))
    goals = _points(reader, doc.get("goals"), doc.value_mark("goals"), "'goals'", 0)
    built_objects = [_object(reader, *o) for o in objects if o is not None]
    built_guests = [_guest(reader, *g) for g in guests if g is not None]
    places = [o.name for o in built_objects if o is not None and o.solid and o.name]
    orders = parse_orders(reader, doc.get("orders"), doc.value_mark("orders"), places)
    if reader.problems or robot is None or goals is None:
        return None
    # without a problem reported, every item parsed: none of these is None
    parsed_guests = [g for g in guests if g is not None]
    world = World(
        name=top["world"] or Path(name).stem,
        source=name,
        room=room,
        objects=tuple(o for o in built_objects if o is not None),
        guests=tuple(g for g in built_guests if g is not None),
        start=robot["start"],
        goals=tuple(goals),
        start_mark=doc["robot"].value_mark("start"),
        crowds=tuple(c for c in crowds if c is not None),
        orders=orders,
    )
    _check_places(reader, world, [g[2] for g in parsed_guests], doc.get("goals"))
    check_layout(reader, world, [o[2] for o in objects if o is not None])
    return None if reader.problems else world


def _generated(reader: Reader, doc: MarkedMap, world_name: str, name: str) -> World | None:
    """A world whose room is generated for each seed (docs/worlds.md#generated-rooms)."""
    spec = reader.params(doc["generate"], _GENERATE, doc.value_mark("generate"), "'generate'")
    for key in ("room", "robot", "goals", "objects", "guests"):
        if key in doc:
            reader.error(
                doc.key_mark(key),
                f"'{key}' cannot go with 'generate': the generated room has its own",
                "remove it, or write the room out with 'waiterbt world generate -o FILE'",
            )
    orders = parse_orders(reader, doc.get("orders"), doc.value_mark("orders"), None)
    if spec is None or reader.problems:
        return None
    generator = (spec["kind"], spec["guests"])
    return World(name=world_name, source=name, generator=generator, orders=orders)


def _items(doc: MarkedMap, key: str) -> list[tuple[Any, Mark]]:
    raw = doc.get(key)
    if not isinstance(raw, MarkedList):
        return []
    return list(zip(raw, raw.item_marks))


def _item(
    reader: Reader, raw: Any, mark: Mark, kinds: dict[str, list[Param]], what: str
) -> tuple[str, dict[str, Any], MarkedMap] | None:
    """``- kind: {params}`` -> (kind, checked params, the raw params), or None after an error."""
    if not isinstance(raw, MarkedMap) or len(raw) != 1:
        example = next(iter(kinds))
        reader.error(mark, f"each {what} must be a one-key mapping like '- {example}: {{...}}'")
        return None
    kind = next(iter(raw))
    if kind not in kinds:
        hint = did_you_mean(kind, kinds) or "known: " + ", ".join(kinds)
        reader.error(raw.key_mark(kind), f"unknown {what} kind '{kind}'", hint)
        return None
    values = reader.params(raw[kind], kinds[kind], raw.value_mark(kind), f"{what} '{kind}'")
    if values is None:
        return None
    return kind, values, raw[kind]


def _points(reader: Reader, raw: Any, mark: Mark, what: str, least: int) -> list[Vec] | None:
    """A list of at least ``least`` [x, y] points in metres."""
    if raw is None:
        return []
    if not isinstance(raw, list):
        reader.error(mark, f"{what} must be a list of [x, y] points")
        return None
    if len(raw) < least:
        reader.error(mark, f"{what} needs at least {least} points, got {len(raw)}")
        return None
    marks = raw.item_marks if isinstance(raw, MarkedList) else [mark] * len(raw)
    out = [reader.value(v, _POINT, m, f"{what}[{i}]") for i, (v, m) in enumerate(zip(raw, marks))]
    return None if None in out else out


def _object(reader: Reader, kind: str, v: dict[str, Any], raw: MarkedMap) -> Shape | None:
    """The shape of one ``- kind: {params}`` object (None after an error)."""
    if kind == "wall":
        return Wall(v["from"], v["to"], v["black"], v["name"])
    mark = raw.value_mark("jitter") if "jitter" in raw else raw.mark
    if kind == "box":
        return Box(v["at"], v["size"], v["angle"], v["black"], v["name"], v["jitter"], mark)
    if kind == "polygon":
        points = _polygon_points(reader, raw["points"], raw.value_mark("points"))
        if points is None:
            return None
        return Polygon(points, v["black"], v["name"], v["jitter"], mark)
    return Table(v["at"], v["radius"], v["black"], v["name"], v["jitter"], mark)


def _polygon_points(reader: Reader, raw: Any, mark: Mark) -> tuple[Vec, ...] | None:
    """A polygon's corners: at least 3, enclosing an area, no two edges crossing."""
    points = _points(reader, raw, mark, "'points'", 3)
    if points is None:
        return None
    if abs(signed_area(points)) < 1e-9:
        reader.error(mark, "the polygon's 'points' enclose no area")
        return None
    if not is_convex(points) and polygons_self_cross(points):
        reader.error(mark, "the polygon's edges cross each other", "list its corners in order")
        return None
    return tuple(points)


def polygons_self_cross(points: list[Vec]) -> bool:
    """True if two edges of the polygon through ``points`` cross (it is not simple)."""
    n = len(points)
    edges = [(points[i], points[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue  # neighbours through the last corner
            if polygons_overlap(edges[i], edges[j]) and not set(edges[i]) & set(edges[j]):
                return True
    return False


def _guest(reader: Reader, kind: str, v: dict[str, Any], raw: MarkedMap) -> GuestSpec | None:
    arrive, leave = v["arrive"], v["leave"]
    if leave <= arrive:
        mark = raw.value_mark("leave")
        reader.error(mark, f"'leave' ({leave:g} s) must be after 'arrive' ({arrive:g} s)")
        return None
    if kind == "waypoints":
        path = _points(reader, raw["path"], raw.value_mark("path"), "'path'", 2)
        if path is None:
            return None
        return GuestSpec(
            kind, path[0], v["radius"], v["speed"], 0.0, tuple(path), v["name"], v["thirst"],
            arrive, leave,
        )  # fmt: skip
    speed, pause = v.get("speed", 0.0), v.get("pause", 0.0)
    return GuestSpec(
        kind, v["at"], v["radius"], speed, pause, (), v["name"], v["thirst"], arrive, leave
    )


def _check_places(reader: Reader, world: World, guest_raws: list[MarkedMap], goals: Any) -> None:
    """The start, the guests and the goals must be in free space inside the room."""
    place_checks: list[tuple[Vec, Mark, str, float]] = [
        (world.start, world.start_mark, "the robot's start", 0.0)
    ]
    for guest, raw in zip(world.guests, guest_raws):
        key = "path" if guest.kind == "waypoints" else "at"
        label = f"guest '{guest.name}'" if guest.name else "a guest"
        place_checks.append((guest.start, raw.value_mark(key), label, guest.radius))
    goal_marks = goals.item_marks if isinstance(goals, MarkedList) else []
    for point, mark in zip(world.goals, goal_marks):
        place_checks.append((point, mark, "a goal", 0.0))
    for point, mark, label, radius in place_checks:
        where = f"({point[0]:g}, {point[1]:g})"
        if not world.inside_room(point, radius):
            reader.error(mark, f"{label} {where} is outside the room")
            continue
        solid = world.solid_at(point, radius)
        if solid is not None:
            reader.error(mark, f"{label} {where} is inside {describe(solid)}")


# --- semantic checks of the layout (kept apart from parsing and sampling) ----------------------
def check_layout(reader: Reader, world: World, raws: list[MarkedMap]) -> None:
    """Objects inside the room, tables that do not overlap each other or a box.

    ``raws`` are the objects' parameter mappings, in the order of ``world.objects``, for the
    marks of their ``at`` (or ``from``/``to``). A randomised object is checked where it is
    written (its jitter is the sampler's business).
    """
    far = _far_points(world, raws)
    for mark, what in far:
        reader.error(mark, f"{what} is farther than {MAX_EXTENT_M:g} m from the origin")
    if far:
        return
    for obj, raw in zip(world.objects, raws):
        for key, point in obj.anchors():
            if key == "at":  # the centre of a solid
                if not world.inside_room(point):
                    reader.error(
                        raw.value_mark(key),
                        f"{describe(obj)} is outside the room",
                        _room_hint(world),
                    )
            elif not world.inside_room(point, -1e-9):
                where = f"({point[0]:g}, {point[1]:g})"
                reader.error(
                    raw.value_mark(key),
                    f"{obj.kind} '{key}' {where} is outside the room",
                    _room_hint(world),
                )
    solids = [(o, r) for o, r in zip(world.objects, raws) if o.solid]
    for i, (a, raw_a) in enumerate(solids):
        for b, _ in solids[:i]:
            if (a.exclusive or b.exclusive) and overlap(a, b):
                reader.error(
                    raw_a.value_mark(a.anchors()[0][0]),
                    f"{describe(a)} overlaps {describe(b)}",
                    "move one of them, or make it smaller",
                )


def _far_points(world: World, raws: list[MarkedMap]) -> list[tuple[Mark, str]]:
    """The start and objects beyond :data:`MAX_EXTENT_M` (the simulator's clearance grid
    spans the objects: it would not fit in memory)."""
    out = []

    def far(*values: float) -> bool:
        return any(not abs(v) <= MAX_EXTENT_M for v in values)

    if far(*world.start):
        out.append((world.start_mark, "the robot's start"))
    for obj, raw in zip(world.objects, raws):
        if far(*obj.extent()):
            out.append((raw.mark, describe(obj) if obj.solid else f"a {obj.kind}"))
    return out


def _room_hint(world: World) -> str | None:
    if world.room is None:
        return None
    return f"the room spans x 0..{world.room[0]:g} m and y 0..{world.room[1]:g} m"


def check_start(world: World, radius_m: float, diags: Diagnostics) -> None:
    """The robot's disc (``radius_m``) at the start must not touch a wall, object or guest
    (a guest arriving later comes in only when the robot is out of its way)."""
    p = world.start
    where = f"the robot (radius {radius_m:g} m) at ({p[0]:g}, {p[1]:g})"
    solid = world.solid_at(p, radius_m)
    if solid is not None:
        diags.error(world.start_mark, f"{where} overlaps {describe(solid)}")
    for wall in world.walls():
        if wall.clearance(p) < radius_m:
            diags.error(world.start_mark, f"{where} overlaps a wall")
            break
    for guest in world.guests:
        if guest.arrive_s > 0:  # it comes in when the robot is out of its way
            continue
        if math.dist(p, guest.start) < radius_m + guest.radius:
            diags.error(world.start_mark, f"{where} overlaps a guest")
            break
