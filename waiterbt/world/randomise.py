"""Draw the concrete world of a seed from a randomised one: every seed a different evening.

:func:`sample_world` first shifts every table and box that has a ``jitter`` (uniformly in a
disc of that radius), then places each ``crowd``'s guests one by one (uniformly in the
crowd's area). A candidate place is rejected, and drawn again, when it overlaps the room's
walls, the furniture or a guest already placed, or comes too close to the robot's start;
after :data:`ATTEMPTS` rejections in a row the world is refused with an
:class:`~waiterbt.core.errors.InvalidFile` at the crowd or the object. Rules:

- a jittered table or box stays inside the room, overlaps no wall, other object, fixed
  guest or goal, and keeps the robot's start at least ``min(its clearance before, 0.5 m)``
  clear;
- a crowd guest's disc, grown by the crowd's ``gap``, stays inside the room and off walls,
  objects and every guest placed before it, and its rim keeps ``keep_clear`` from the start;
  a walker's further waypoints only need to be free of walls and objects.

The draws come from their own stream, ``SeedSequence(seed, spawn_key=(WORLD_STREAM,))``,
apart from the simulator's streams of the same seed: the same file and seed give the same
world, bit for bit. The guests' ``thirst`` is drawn from a second stream
(``spawn_key=(WORLD_STREAM, THIRST_STREAM)``), so giving a crowd a thirst moves no one, and
their arrival and departure times from a third (``spawn_key=(WORLD_STREAM, ARRIVAL_STREAM)``:
each guest of each crowd in turn draws its arrival from ``arrive``, then its stay from
``stay``, when the crowd gives it), so scheduling a crowd's evening changes no place and no
thirst.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from waiterbt.core.errors import Diagnostic, InvalidFile
from waiterbt.world.crowd import CrowdSpec
from waiterbt.world.model import GuestSpec, World, load_world
from waiterbt.world.rooms import generated_world
from waiterbt.world.shapes import Shape, Vec, clearance, overlap

#: rejected draws in a row before a place is declared impossible
ATTEMPTS = 200
#: keeps the world's draws apart from the simulator's SeedSequence(seed).spawn(4) streams
WORLD_STREAM = 0x776F726C64
#: the guests' thirst has its own stream: adding it to a crowd changes no place
THIRST_STREAM = 1
#: ... and so do their arrival and departure times
ARRIVAL_STREAM = 2
#: a jittered object keeps the start this clear (or as clear as it was, if that is less)
START_CLEAR_M = 0.5


def world_of_seed(path: str | Path, seed: int) -> World:
    """The concrete world of ``seed`` of the world file ``path``: the one place a file's
    world is loaded and sampled in one go (``view`` calls it; a mission's world is loaded once
    and sampled per seed: ``Mission.world_for``).

    Raises:
        InvalidFile: the file's problems, located, or a crowd that cannot be placed.
    """
    return sample_world(load_world(path), seed)


def sample_world(world: World, seed: int) -> World:
    """The concrete world of ``seed``: objects jittered, crowds resolved into guests.

    Args:
        world: a world as loaded (:func:`~waiterbt.world.model.load_world`).
        seed: the run's seed; the same seed always gives the same world.

    Returns:
        The concrete world (``world`` itself when it is not randomised).

    Raises:
        InvalidFile: at the crowd or object when no free place is found in
            :data:`ATTEMPTS` draws in a row.
    """
    if not world.randomised:
        return world
    if world.generator is not None:
        kind, level = world.generator
        room = generated_world(kind, seed, level, accept=lambda w: crowd_problem(w, seed))
        world = replace(room, orders=world.orders)  # table service: the file's orders
    rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(WORLD_STREAM,)))
    thirst_key = (WORLD_STREAM, THIRST_STREAM)
    thirst_rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=thirst_key))
    times_key = (WORLD_STREAM, ARRIVAL_STREAM)
    times_rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=times_key))
    furnished = replace(world, objects=_jitter(world, rng, seed), crowds=())
    guests = list(world.guests)
    for crowd in world.crowds:
        people = _people(furnished, crowd, guests, rng, seed)
        lo, hi = crowd.thirst
        people = [
            replace(g, thirst=float(thirst_rng.uniform(lo, hi)) if hi > lo else lo) for g in people
        ]
        if crowd.arrive != (0.0, 0.0) or crowd.stay is not None:
            people = [_schedule(g, crowd, times_rng) for g in people]
        guests += people
    return replace(furnished, guests=tuple(guests))


def crowd_problem(world: World, seed: int) -> str | None:
    """Why the crowds of a generated room cannot be placed for ``seed`` (None: they can)."""
    try:
        sample_world(world, seed)
    except InvalidFile as error:
        return str(error).splitlines()[0]
    return None


def _schedule(guest: GuestSpec, crowd: CrowdSpec, rng: np.random.Generator) -> GuestSpec:
    """``guest`` with its arrival drawn from the crowd's ``arrive``, its departure ``stay``
    later (one draw each, in that order; a range of one value draws nothing)."""
    arrive = _uniform(rng, crowd.arrive)
    leave = math.inf if crowd.stay is None else arrive + _uniform(rng, crowd.stay)
    return replace(guest, arrive_s=arrive, leave_s=leave)


def _uniform(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    lo, hi = bounds
    return float(rng.uniform(lo, hi)) if hi > lo else lo


# --- furniture --------------------------------------------------------------------------------
def _jitter(world: World, rng: np.random.Generator, seed: int) -> tuple[Shape, ...]:
    placed = list(world.objects)
    for i, obj in enumerate(world.objects):
        if obj.jitter_m <= 0:
            continue
        others = placed[:i] + placed[i + 1 :]
        need = min(clearance(obj, world.start), START_CLEAR_M)
        for _ in range(ATTEMPTS):
            r, a = obj.jitter_m * math.sqrt(rng.random()), rng.uniform(0.0, 2 * math.pi)
            x, y = obj.center[0] + r * math.cos(a), obj.center[1] + r * math.sin(a)
            moved = obj.moved((x, y))
            if _furniture_fits(world, moved, others, need):
                placed[i] = moved
                break
        else:
            what = f"'{obj.name}'" if obj.name else f"at ({obj.center[0]:g}, {obj.center[1]:g})"
            message = (
                f"seed {seed}: found no place for {obj.kind} {what} within"
                f" its jitter of {obj.jitter_m:g} m in {ATTEMPTS} draws"
            )
            hint = "lower the jitter or give it more room"
            raise InvalidFile([Diagnostic(obj.mark, message, hint=hint)])
    return tuple(placed)


def _furniture_fits(world: World, obj: Shape, others: list[Shape], start_clear_m: float) -> bool:
    if not all(world.inside_room(p) for p in obj.outline()):
        return False
    if clearance(obj, world.start) < start_clear_m:
        return False
    if any(clearance(obj, g.start) < g.radius for g in world.guests):
        return False
    if any(clearance(obj, goal) <= 0 for goal in world.goals):
        return False
    if any(overlap(obj, w) for w in others if not w.solid):
        return False
    return not any(overlap(obj, o) for o in others if o.solid)


# --- guests -----------------------------------------------------------------------------------
def _people(
    world: World, crowd: CrowdSpec, others: list[GuestSpec], rng: np.random.Generator, seed: int
) -> list[GuestSpec]:
    count = int(rng.integers(crowd.count[0], crowd.count[1] + 1))
    kinds = [k for k, _ in crowd.kinds]
    weights = np.array([w for _, w in crowd.kinds], dtype=float)
    weights /= weights.sum()
    out: list[GuestSpec] = []
    for k in range(count):
        kind = kinds[int(rng.choice(len(kinds), p=weights))]
        radius = float(rng.uniform(*crowd.radius))
        start = _free_place(world, crowd, radius, others + out, rng, first=True)
        if start is None:
            message = (
                f"seed {seed}: placed {k} of the crowd's {count} guests, then found no free"
                f" place in {ATTEMPTS} draws"
            )
            hint = "lower 'count', 'radius' or 'gap', or widen 'area'"
            raise InvalidFile([Diagnostic(crowd.mark, message, hint=hint)])
        name = f"{crowd.name or 'crowd'} {k + 1}"
        speed = 0.0 if kind == "stand" else float(rng.uniform(*crowd.speed))
        if kind == "waypoints":
            n = int(rng.integers(crowd.points[0], crowd.points[1] + 1))
            path = [start]
            while len(path) < n:
                point = _free_place(world, crowd, radius, [], rng, first=False)
                path.append(point if point is not None else start)
            out.append(GuestSpec(kind, start, radius, speed, 0.0, tuple(path), name))
        else:
            pause = float(rng.uniform(*crowd.pause_s)) if kind == "wander" else 0.0
            out.append(GuestSpec(kind, start, radius, speed, pause, (), name))
    return out


def _free_place(
    world: World,
    crowd: CrowdSpec,
    radius: float,
    guests: list[GuestSpec],
    rng: np.random.Generator,
    first: bool,
) -> Vec | None:
    """A uniform place in the crowd's area where a guest of ``radius`` fits, or None."""
    if crowd.area is not None:
        (x0, y0), (x1, y1) = crowd.area
    else:
        assert world.room is not None  # a crowd without an area needs a room (parse_crowd)
        (x0, y0), (x1, y1) = (0.0, 0.0), world.room
    body = radius + crowd.gap_m
    walls = world.walls()
    for _ in range(ATTEMPTS):
        p = (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)))
        if not world.inside_room(p, body) or world.solid_at(p, body) is not None:
            continue
        if any(w.clearance(p) < body for w in walls):
            continue
        if first and math.dist(p, world.start) < radius + crowd.keep_clear_m:
            continue
        if any(math.dist(p, g.start) < body + g.radius for g in guests):
            continue
        return p
    return None
