"""The validated form of a mission: :class:`Mission` and its tree of :class:`NodeSpec`.

A :class:`Mission` is the *resolved* mission: loading it (``waiterbt/mission/loader.py``)
reads each of its files once -- the mission, every include, the robot profile, the world
and the map -- and keeps what they hold (the tree, ``robot``, ``world``, ``map``) with where
each was named (:meth:`Mission.parts`). Everything after the load -- the runner, the checks
of ``waiterbt validate``, ``sweep``, ``tune``, ``plot`` and ``waiterbt.api`` -- takes this
object and reads no file again (``docs/architecture.md#the-resolved-mission``).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from waiterbt.bt.registry import NodeType, Registry
from waiterbt.core.errors import Diagnostic, Mark
from waiterbt.core.params import ParamMarks
from waiterbt.motion.limits import Limits
from waiterbt.motion.seed import SeedProfile  # noqa: F401 - re-exported for missions
from waiterbt.robot.profile import DEFAULT, RobotProfile
from waiterbt.world.model import World
from waiterbt.world.places import static_map
from waiterbt.world.randomise import sample_world


@dataclass(frozen=True)
class Part:
    """One file a mission was resolved from: what it is (``mission``, ``include``, ``robot``,
    ``world``, ``map``), the file, and where the mission named it (its own start for the
    mission file itself)."""

    kind: str
    path: str
    named_at: Mark


@dataclass(frozen=True)
class NodeSpec:
    """One checked node of a mission tree, before any py_trees object exists.

    ``params`` are in SI units with defaults filled in; ``path`` is the node's position
    (``tree.0.1``: second child of the first child of the root); ``via`` names the defined
    subtrees this node was expanded from, outermost first.
    """

    node_type: NodeType
    name: str
    params: Mapping[str, Any]
    children: tuple[NodeSpec, ...]
    mark: Mark
    path: str
    marks: ParamMarks
    via: tuple[str, ...] = ()

    @property
    def type(self) -> str:
        return self.node_type.name

    def walk(self) -> Iterator[NodeSpec]:
        """This node and every node below it, depth first, in order."""
        stack = [self]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(node.children))

    def param_text(self, key: str) -> str:
        """Parameter ``key``'s value as a person reads it, with its unit when it is a number
        or numbers (``0.3 m``, ``[5.35, -0.55] m``, ``inf s``, ``true``): ``waiterbt show``'s
        drawings and ``waiterbt view``'s tooltips both print it."""
        value = self.params[key]
        unit = next((p.unit for p in self.node_type.params if p.name == key), None)
        return _text(value) + (f" {unit}" if unit and _numeric(value) else "")


@dataclass(frozen=True)
class Mission:
    """A mission file with every top-level field resolved and its tree checked."""

    name: str
    source: str  # the mission file, as given
    description: str
    tick_hz: float
    duration_s: float | None
    limits: Limits
    emergency: Limits  # speed = limits.speed; accel m/s², jerk m/s³ of the emergency stop
    profile: str  # "optimal" | "seed" | "slosh" (limits: {profile: slosh})
    planar: str  # "synchronized" | "manhattan"
    seed_profile: SeedProfile
    robot_path: Path | None  # resolved against the mission file's folder; None: built-in
    world_path: Path | None  # resolved likewise; None: empty, unbounded world
    seed: int
    tree: NodeSpec
    marks: Mapping[str, Mark] = field(default_factory=dict)  # top-level key -> value mark
    warnings: tuple[Diagnostic, ...] = ()
    #: the registry it was checked against when one was passed to the loader; None: the
    #: default one (built-ins and installed plug-ins). A sweep sends it to its workers.
    registry: Registry | None = field(default=None, compare=False, repr=False)
    map_path: Path | None = None  # the robot's map (docs/navigation.md); None: the world file
    #: the resolved parts, each read once by the loader: the robot profile (the built-in
    #: one without ``robot:``), the world as its file describes it (a randomised one is
    #: sampled per seed: :meth:`world_for`; None: empty, unbounded) and the ``map:``
    #: file's world (None: the run's world is the map)
    robot: RobotProfile = field(default=DEFAULT, compare=False, repr=False)
    world: World | None = field(default=None, compare=False, repr=False)
    map: World | None = field(default=None, compare=False, repr=False)
    #: the included files, in the order they were read (resolved paths as shown)
    includes: tuple[str, ...] = ()
    #: the mission file's text as it was read (``waiterbt tune --write`` edits it)
    text: str = field(default="", compare=False, repr=False)

    @property
    def tick_s(self) -> float:
        return 1.0 / self.tick_hz

    def mark(self, key: str) -> Mark:
        """Where top-level ``key`` was written (the file's start if it was not)."""
        return self.marks.get(key, Mark(self.source))

    def world_for(self, seed: int) -> World | None:
        """The concrete world of ``seed``: the loaded world, sampled if it is randomised (the
        same seed, the same evening); None for a mission without a world.

        Raises:
            InvalidFile: a crowd or object that cannot be placed, at its line in the file.
        """
        return sample_world(self.world, seed) if self.world is not None else None

    def map_of(self, world: World | None) -> World | None:
        """The robot's map on a run in ``world``: the ``map:`` file's static objects, else
        the run's world's (None without either)."""
        if self.map is not None:
            return static_map(self.map)
        return static_map(world) if world is not None else None

    def with_world(self, world: World, path: Path | None = None) -> Mission:
        """This mission in another world (``waiterbt run --world``, a sweep's ``--world``),
        loaded once by the caller; the ``map:`` file, if any, stays the map."""
        return replace(self, world=world, world_path=path)

    def with_robot(self, robot: RobotProfile, path: Path | None = None) -> Mission:
        """This mission on another robot (``waiterbt run --robot``), loaded by the caller."""
        return replace(self, robot=robot, robot_path=path)

    def parts(self) -> tuple[Part, ...]:
        """Every file the mission was resolved from, each once, with where it was named."""
        out = [Part("mission", self.source, Mark(self.source))]
        out += [Part("include", path, self.mark("include")) for path in self.includes]
        for kind, path in (
            ("robot", self.robot_path),
            ("world", self.world_path),
            ("map", self.map_path),
        ):
            if path is not None:
                out.append(Part(kind, str(path), self.mark(kind)))
        return tuple(out)


def _numeric(value: Any) -> bool:
    if isinstance(value, (list, tuple)):
        return bool(value) and all(_numeric(v) for v in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "inf" if math.isinf(value) else f"{value:g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k}: {_text(v)}" for k, v in value.items()) + "}"
    return str(value)
