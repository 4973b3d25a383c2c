"""Every kind of waiterbt file, told apart by its top-level keys and checked as what it is.

- a **mission** has ``mission:`` (or ``tree:``);
- a **world** has ``world:`` or ``room:``/``objects:``/``guests:`` (``docs/worlds.md``);
- a **robot profile** has ``robot: NAME`` with ``radius:``/``ir:``/``wheels:`` ... (``robots/``);
- an **include-only library** holds only ``description:``, ``define:`` and ``include:``.

:func:`check_file` checks one file as its kind and returns every diagnostic, each at the
file it belongs to: a mission's check also checks the world it names (loaded with the
mission's seed, its start checked against the mission's robot), the robot profile and every
included file, so an error in the world is reported at the world file's own line.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from waiterbt.bt.registry import Registry
from waiterbt.core.errors import Diagnostic, Diagnostics, InvalidFile, UsageError
from waiterbt.core.yamlio import MarkedMap, load_text, read_text
from waiterbt.mission.library import LIBRARY_KEYS, Library
from waiterbt.mission.loader import Given, check_mission
from waiterbt.mission.model import Mission
from waiterbt.plugins import default_registry
from waiterbt.robot.profile import DEFAULT, RobotProfile, parse_robot
from waiterbt.world.model import World, check_start, parse_world
from waiterbt.world.orders import check_orders_fit
from waiterbt.world.randomise import sample_world

T = TypeVar("T")

KINDS = ("mission", "world", "robot", "library")
_WORLD_KEYS = {"world", "room", "objects", "guests", "goals"}
_ROBOT_KEYS = {"radius", "max_speed", "ir", "wheels", "glass", "sim"}

#: what to do with a file that is not a mission, for ``waiterbt run``
RUN_HINTS = {
    "world": "name it in a mission ('world: {path}') or give it with "
    "'waiterbt run MISSION --world {path}'",
    "robot": "name it in a mission ('robot: {path}') or give it with "
    "'waiterbt run MISSION --robot {path}'",
    "library": "include it in a mission ('include: {path}') and run that mission",
}


def kind_of(doc: Any) -> str | None:
    """The kind of a loaded document by its top-level keys, or None if it shows none."""
    if not isinstance(doc, dict):
        return None
    keys = {k for k in doc if isinstance(k, str)}
    if keys & {"mission", "tree"}:
        return "mission"
    if isinstance(doc.get("robot"), str) or (keys & _ROBOT_KEYS and not keys & _WORLD_KEYS):
        return "robot"
    if keys & _WORLD_KEYS:
        return "world"
    if keys & {"define", "include"}:  # no mission:, tree: -- definitions only
        return "library"
    return None


def peek_kind(path: str | Path) -> str | None:
    """The kind of the file at ``path``, or None if it cannot be read or shows none.

    The top-level keys are read off the text (a key at the start of a line) when they tell;
    only a file they leave in doubt is parsed.
    """
    text = read_text(path, Diagnostics())
    return None if text is None else kind_of_text(text, str(path))


def kind_of_text(text: str, name: str) -> str | None:
    """:func:`peek_kind` of a file's text already read (``name``: the file's)."""
    keys = {m.group(1): m.group(2) for m in _TOP_KEY.finditer(text)}
    if keys and not text.lstrip().startswith(("{", "[", "-")):
        if keys.keys() & {"mission", "tree"}:
            return "mission"
        robot = (keys.get("robot") or "").strip()  # "robot:" alone opens a block
        if robot and not robot.startswith(("{", "#")) and not keys.keys() & _WORLD_KEYS:
            return "robot"  # robot: NAME -- a world's robot: is a mapping
        if keys.keys() & _WORLD_KEYS:
            return "world"
    return kind_of(load_text(text, name, Diagnostics()))


#: a top-level key and the rest of its line
_TOP_KEY = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)[ \t]*:(?:[ \t]+(.*))?$", re.M)


def check_file(
    path: str | Path, registry: Registry | None = None
) -> tuple[str, Mission | None, list[Diagnostic]]:
    """Check ``path`` as the kind of file it is: (kind, the mission if it is a valid one,
    every diagnostic sorted by file, line and column). A file of no known kind is checked
    as a mission (whose errors say what a mission needs). The file is read once: its kind
    is told from the text its check then reads, and a mission's check reads each of the
    mission's files once (the world's check works on the world the mission loaded)."""
    diags = Diagnostics()
    text = read_text(path, diags)
    if text is None:
        return "mission", None, list(diags.items)
    kind = kind_of_text(text, str(path)) or "mission"
    mission: Mission | None = None
    if kind == "mission":
        mission, items = check_mission(path, registry, text=text)
        if mission is not None:
            items = items + check_mission_world(mission)
    elif kind == "world":
        items = _errors_of(lambda: check_world(_parsed(text, path, parse_world), DEFAULT, 0))
    elif kind == "robot":
        items = _errors_of(lambda: _parsed(text, path, parse_robot))
    else:
        items = check_library(path, registry or default_registry(), text)
    ordered = sorted(set(items), key=lambda d: (d.mark.file, d.mark.line, d.mark.col))
    if any(d.severity == "error" for d in ordered):
        mission = None
    return kind, mission, ordered


def check_world(world: World, robot: RobotProfile, seed: int) -> None:
    """Sample a loaded world with ``seed`` and check the robot's disc fits at its start and
    its orders on the tray; raise :class:`InvalidFile` with every problem."""
    world = sample_world(world, seed)
    diags = Diagnostics()
    check_start(world, robot.radius_m, diags)
    check_orders_fit(world.orders, robot.tray.glasses, diags)
    diags.raise_if_errors()


def check_mission_world(mission: Mission) -> list[Diagnostic]:
    """The problems of the world a (valid) mission names, at the world file's own places."""
    world = mission.world
    if world is None:
        return []
    return _errors_of(lambda: check_world(world, mission.robot, mission.seed))


def _parsed(text: str, path: str | Path, parse: Callable[[Any, str, Diagnostics], T | None]) -> T:
    """A world or robot file's text, read already, checked as its loader checks it."""
    read = Diagnostics()  # as waiterbt.core.yamlio.load_checked: the YAML's, then the check's
    doc = load_text(text, str(path), read)
    read.raise_if_errors()
    diags = Diagnostics()
    value = parse(doc, str(path), diags)
    diags.raise_if_errors()
    assert value is not None  # parse reports why it has nothing
    return value


def check_library(
    path: str | Path, registry: Registry, text: str | None = None
) -> list[Diagnostic]:
    """An include-only library: its keys, its definitions and the files it includes
    (``text``: the library's, if read already)."""
    diags = Diagnostics()
    if text is None:
        text = read_text(path, diags)
    doc = load_text(text, str(path), diags) if text is not None else None
    if isinstance(doc, MarkedMap):
        for key in doc:
            if key not in LIBRARY_KEYS:
                diags.error(
                    doc.key_mark(key),
                    f"'{key}' does not belong in an include-only library",
                    "a library holds only " + ", ".join(LIBRARY_KEYS),
                )
        library = Library(registry, diags)
        library.collect(doc, str(path))
        library.check_recursion()
    return list(diags.items)


def _errors_of(check: Callable[[], Any]) -> list[Diagnostic]:
    try:
        check()
    except InvalidFile as exc:
        return list(exc.diagnostics)
    return []


def not_a_mission(path: str | Path, kind: str) -> str:
    """The message for running a world, robot or library file as a mission."""
    hint = RUN_HINTS[kind].format(path=path)
    what = {"world": "a world file", "robot": "a robot profile", "library": "a library"}[kind]
    return f"{path} is {what}, not a mission; {hint}"


def load_runnable(
    path: str | Path, registry: Registry | None = None, given: Given | None = None
) -> Mission:
    """The mission ``waiterbt run`` (``plot``, ``tune``) is given, read once: a world,
    robot or library file is refused with what to do instead. ``given``: a world or robot
    (``--world``, ``--robot``) checked and run in place of the mission's own, whose file is
    then not read.

    Raises:
        UsageError: the file is a world, a robot profile or a library.
        InvalidFile: every problem of the mission and of its files, located.
    """
    diags = Diagnostics()
    text = read_text(path, diags)
    diags.raise_if_errors()
    assert text is not None
    kind = kind_of_text(text, str(path))
    if kind not in (None, "mission"):
        raise UsageError(not_a_mission(path, kind))
    mission, items = check_mission(path, registry, text=text, given=given)
    if mission is None:
        raise InvalidFile(items)
    return mission


__all__ = [
    "KINDS",
    "check_file",
    "kind_of",
    "kind_of_text",
    "load_runnable",
    "not_a_mission",
    "peek_kind",
]
