"""Load a mission file: top-level fields, robot and world files, definitions, tree, checks.

:func:`check_mission` reports every problem (errors and warnings) without raising;
:func:`load_mission` raises :class:`~waiterbt.core.errors.InvalidFile` if any is an error.
:func:`check_mission_text` and :func:`load_mission_text` do the same for a mission given as
text: its diagnostics name ``<string>`` and its relative paths (``robot:``, ``world:``,
``include:``) resolve against ``base`` -- the working directory unless given.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from waiterbt.bt.registry import Registry
from waiterbt.core.errors import Diagnostic, Diagnostics, InvalidFile, Mark
from waiterbt.core.params import Param, did_you_mean
from waiterbt.core.shipped import is_name, locate
from waiterbt.core.yamlio import MarkedMap, load_text, marked_map, read_text
from waiterbt.mission.checks import check_navigation, check_tree
from waiterbt.mission.library import Library
from waiterbt.mission.model import Mission, SeedProfile
from waiterbt.mission.syntax import MissionReader, describe, references
from waiterbt.mission.tree import TreeParser
from waiterbt.motion.limits import Limits
from waiterbt.motion.slosh import Glass, slosh_jerk
from waiterbt.plugins import default_registry
from waiterbt.robot.profile import RobotProfile, load_robot
from waiterbt.world.model import World, load_world
from waiterbt.world.places import static_map

_POSITIVE: dict[str, Any] = {"min": 0.0, "exclusive_min": True}

TOP = (
    Param("mission", "str", doc="the mission's name"),
    Param("description", "str", default="", doc="what the mission does"),
    Param("tick_hz", "float", "Hz", 20.0, "control ticks per second", max=1000.0, **_POSITIVE),
    Param("duration", "float", "s", None, "stop the run after this mission time", **_POSITIVE),
    Param(
        "profile",
        "choice",
        default="optimal",
        choices=("optimal", "seed"),
        doc="time-optimal S-curve, or the report's incremental one",
    ),
    Param(
        "planar",
        "choice",
        default="synchronized",
        choices=("synchronized", "manhattan"),
        doc="both axes on one profile, or one axis per step (the report)",
    ),
    Param(
        "robot",
        "str",
        default=None,
        doc="robot profile: a shipped name (esther) or a path relative to this file"
        " (default: built-in)",
    ),
    Param(
        "world",
        "str",
        default=None,
        doc="world: a shipped name (ballroom) or a path relative to this file"
        " (default: empty, unbounded)",
    ),
    Param(
        "map",
        "str",
        default=None,
        doc="the robot's map, a world: a shipped name or a path (default: the world)",
    ),
    Param("seed", "int", default=0, min=0, doc="random seed"),
)
SECTIONS = ("limits", "seed_profile", "define", "include", "tree")
LIMITS = (
    Param("speed", "float", "m/s", 0.1, "top speed of every motion", **_POSITIVE),
    Param("accel", "float", "m/s^2", 0.1, "top acceleration", **_POSITIVE),
    Param("jerk", "float", "m/s^3", 0.1, "top jerk", **_POSITIVE),
    Param(
        "profile",
        "choice",
        default="s-curve",
        choices=("s-curve", "slosh"),
        doc="the S-curve at these limits, or shaped for the robot's glass (docs/motion.md)",
    ),
)
EMERGENCY = (
    Param("accel", "float", "m/s^2", 1.0, "emergency-stop acceleration", **_POSITIVE),
    Param("jerk", "float", "m/s^3", 5.0, "emergency-stop jerk", **_POSITIVE),
)
SEED_PROFILE = (
    Param("step", "float", "m/s", 0.001, "velocity increment change per update", **_POSITIVE),
    Param("accel_period", "float", "s", 0.05, "update period while accelerating", **_POSITIVE),
    Param("decel_period", "float", "s", 0.5, "update period while decelerating", **_POSITIVE),
)


#: the file name diagnostics give a mission loaded from text
TEXT_NAME = "<string>"


@dataclass(frozen=True)
class Given:
    """A world or robot the command line or the API gives in place of the mission's own
    (``--world``, ``--robot``), read once by the caller (``waiterbt/mission/resolve.py``).

    The mission is checked against it -- its ``navigate`` places against the given world,
    its limits against the given robot -- and its own file of that kind is not read: a
    mission whose own world is broken or missing still runs in a world given for it.
    """

    world: World | None = None
    world_path: Path | None = None
    robot: RobotProfile | None = None
    robot_path: Path | None = None


def load_mission(
    path: str | Path, registry: Registry | None = None, *, given: Given | None = None
) -> Mission:
    """Load and check the mission at ``path``.

    Args:
        path: the mission file (YAML, docs/missions.md).
        registry: the node types the mission may use; None: the built-in ones and installed
            plug-ins (:func:`~waiterbt.plugins.default_registry`).
        given: a world or robot checked and run in place of the mission's own (whose file
            is then not read).

    Returns:
        The mission, with its warnings in ``mission.warnings``.

    Raises:
        InvalidFile: every error found, as ``FILE:LINE:COL: error: WHAT`` lines.
    """
    mission, diagnostics = check_mission(path, registry, given=given)
    if mission is None:
        raise InvalidFile(diagnostics)
    return mission


def load_mission_text(
    text: str,
    registry: Registry | None = None,
    base: str | Path | None = None,
    name: str = TEXT_NAME,
) -> Mission:
    """Load and check a mission given as text; raise :class:`InvalidFile` on any error.

    Args:
        text: the mission, as a mission file would hold it.
        registry: the node types it may use (default: built-ins and installed plug-ins).
        base: the folder its relative ``robot:``, ``world:`` and ``include:`` paths resolve
            against (default: the working directory).
        name: the file name diagnostics show.

    Returns:
        The checked mission (its ``source`` is ``name``).

    Raises:
        InvalidFile: the mission has an error.
    """
    mission, diagnostics = check_mission_text(text, registry, base, name)
    if mission is None:
        raise InvalidFile(diagnostics)
    return mission


def check_mission(
    path: str | Path,
    registry: Registry | None = None,
    *,
    text: str | None = None,
    given: Given | None = None,
) -> tuple[Mission | None, list[Diagnostic]]:
    """Check the mission at ``path`` without raising on its errors.

    Args:
        path: the mission file.
        registry: the node types the mission may use; None: the default registry.
        text: the file's text when the caller has read it already (so it is read once);
            None: read it.
        given: a world or robot to check and run it with in place of its own.

    Returns:
        The mission (None if it has errors) and every diagnostic, sorted by place, without
        duplicates.
    """
    return _check(_Loader(str(path), registry, Diagnostics(), read=text, given=given))


def check_mission_text(
    text: str,
    registry: Registry | None = None,
    base: str | Path | None = None,
    name: str = TEXT_NAME,
) -> tuple[Mission | None, list[Diagnostic]]:
    """:func:`check_mission` for a mission given as text (see :func:`load_mission_text`)."""
    folder = Path(base) if base is not None else Path.cwd()
    loader = _Loader(name, registry, Diagnostics(), text, folder)
    return _check(loader)


def _check(loader: _Loader) -> tuple[Mission | None, list[Diagnostic]]:
    diags = loader.diags
    mission = loader.load()
    ordered = sorted(
        _one_per_place(diags.items), key=lambda d: (d.mark.file, d.mark.line, d.mark.col)
    )
    if any(d.severity == "error" for d in ordered):
        return None, ordered
    assert mission is not None
    return replace(mission, warnings=tuple(ordered)), ordered


def _one_per_place(items: list[Diagnostic]) -> list[Diagnostic]:
    """The first error at each place (later ones there are its consequences), every warning."""
    seen: set[Mark] = set()
    out: dict[tuple[str, str, str], Diagnostic] = {}
    for d in items:
        if d.severity == "error":
            if d.mark in seen:
                continue
            seen.add(d.mark)
        out.setdefault((str(d.mark), d.severity, d.message), d)
    return list(out.values())


class _Loader:
    def __init__(
        self,
        file: str,
        registry: Registry | None,
        diags: Diagnostics,
        text: str | None = None,
        folder: Path | None = None,
        read: str | None = None,
        given: Given | None = None,
    ):
        self.given_files = given if given is not None else Given()
        self.file = file  # the name diagnostics show
        self.given = registry  # kept on the mission (None: the default one)
        self.registry = registry if registry is not None else default_registry()
        self.diags = diags
        self.reader = MissionReader(diags)
        self.marks: dict[str, Mark] = {}
        self.text = text  # mission text; None: the file's (``read``, or read here)
        self.read = read
        # relative paths resolve against the file's folder, or the text's base
        self.folder = folder if folder is not None else Path(file).parent

    def load(self) -> Mission | None:
        text = self.text if self.text is not None else self.read
        if text is None:
            text = read_text(self.file, self.diags)
        if text is None:
            return None
        before = len(self.diags.errors)
        doc = load_text(text, self.file, self.diags)
        if doc is None or len(self.diags.errors) > before:
            return None  # values behind a YAML-level error are missing: checking them misleads
        if not isinstance(doc, MarkedMap):
            self.diags.error(
                getattr(doc, "mark", Mark(self.file)),
                f"a mission file is a mapping (mission:, tree:, ...), not {describe(doc)}",
            )
            return None
        start = Mark(self.file)
        self.slosh_profile = False
        self.marks = {k: doc.value_mark(k) for k in doc if isinstance(k, str)}
        top = self.reader.params(doc, TOP, start, "the mission", SECTIONS)
        seed = self.reader.params(
            doc.get("seed_profile"), SEED_PROFILE, self._mark("seed_profile"), "'seed_profile'"
        )
        if top and "seed_profile" in doc and top["profile"] != "seed":
            self.diags.warning(
                doc.key_mark("seed_profile"), "'seed_profile' has no effect without profile: seed"
            )
        given = self.given_files
        # a world or robot given in the mission's place: its own file is neither read nor
        # required (``waiterbt run --world``)
        robot: RobotProfile | None
        world: World | None
        if given.robot is not None:
            robot_path, robot = given.robot_path, given.robot
        else:
            robot_path = self._file(doc, "robot")
            robot = self._robot(robot_path)
        map_path = self._file(doc, "map")
        # each file once: the world, and the map unless it is the world's own file
        if given.world is not None:
            world_path, world = given.world_path, given.world
        else:
            world_path = self._file(doc, "world")
            world = self._world(world_path)
        same = map_path is not None and world_path is not None and _same(map_path, world_path)
        map_world = world if same else self._world(map_path)
        limits, emergency = self._limits(doc, robot, top)
        library = Library(self.registry, self.diags)
        # a text's includes resolve against its base folder, as if it were a file there
        library.collect(doc, str(self.folder / self.file) if self.text is not None else self.file)
        library.check_recursion()
        if "tree" not in doc:
            self.diags.error(start, "missing 'tree:' (the behaviour tree to run)")
            return None
        parser = TreeParser(library, self.diags)
        tree = parser.parse(doc["tree"], doc.value_mark("tree"))
        used = _used(library, doc["tree"], doc.value_mark("tree"))
        for name, define in library.defines.items():
            if define.mark.file == self.file and name not in used:
                self.diags.warning(define.mark, f"subtree '{name}' is defined but never used")
        if tree is None or top is None or limits is None or emergency is None or seed is None:
            return None
        check_tree(tree, limits, emergency, robot, self.marks, self.diags)
        unreadable = (
            ("world" in doc or "map" in doc)
            and map_path is None
            and world_path is None
            and given.world is None
        )
        if robot is not None and not unreadable:  # a bad file is reported already
            nav = map_world if map_path is not None else world
            # a generated room's places are drawn for each seed: checked where it is made
            generated = nav is not None and nav.generator is not None
            nav_world = static_map(nav) if nav is not None and not generated else None
            check_navigation(tree, map_path or world_path, nav_world, robot, self.diags)
        if robot is None or (world_path is not None and world is None):
            return None  # reported where the file was loaded
        if map_path is not None and map_world is None:
            return None
        return Mission(
            name=top["mission"],
            source=self.file,
            description=top["description"],
            tick_hz=top["tick_hz"],
            duration_s=top["duration"],
            limits=limits,
            emergency=emergency,
            profile="slosh" if self.slosh_profile else top["profile"],
            planar=top["planar"],
            seed_profile=SeedProfile(seed["step"], seed["accel_period"], seed["decel_period"]),
            robot_path=robot_path,
            world_path=world_path,
            seed=top["seed"],
            tree=tree,
            marks=dict(self.marks),
            registry=self.given,
            map_path=map_path,
            robot=robot,
            world=world,
            map=map_world if map_path is not None else None,
            includes=tuple(library.files),
            text=text,
        )

    def _mark(self, key: str) -> Mark:
        return self.marks.get(key, Mark(self.file))

    def _limits(
        self, doc: MarkedMap, robot: RobotProfile | None, top: dict | None
    ) -> tuple[Limits | None, Limits | None]:
        raw = doc.get("limits")
        mark = self._mark("limits")
        slosh = self._slosh_jerk(raw, top)
        checked = raw
        if slosh is not None:  # checked without the jerk; resolved from the glass below
            assert isinstance(raw, MarkedMap)  # _slosh_jerk says None for anything else
            checked = marked_map(raw.mark, {k: v for k, v in raw.items() if k != "jerk"})
            checked.key_marks, checked.value_marks = raw.key_marks, raw.value_marks
        values = self.reader.params(checked, LIMITS, mark, "'limits'", ("emergency",))
        em_raw = raw.get("emergency") if isinstance(raw, dict) else None
        em_mark = raw.value_mark("emergency") if isinstance(raw, MarkedMap) else mark
        em = self.reader.params(em_raw, EMERGENCY, em_mark, "'limits.emergency'")
        self.marks["limits.speed"] = raw.value_mark("speed") if isinstance(raw, MarkedMap) else mark
        self.marks["limits.emergency"] = em_mark
        if values is None or em is None or slosh is False:
            return None, None
        if values["profile"] == "slosh":
            if top is not None and top["profile"] != "optimal":
                self.diags.error(
                    raw.value_mark("profile") if isinstance(raw, MarkedMap) else mark,
                    "'profile: slosh' shapes the optimal profile's S-curve",
                    "use profile: optimal (the default) with it",
                )
                return None, None
            self.slosh_profile = True
        if slosh:
            if robot is None:
                return None, None
            glass = Glass.from_config(robot.glass)
            values["jerk"] = slosh_jerk(values["accel"], values["speed"], glass)
        limits = Limits(values["speed"], values["accel"], values["jerk"])
        return limits, Limits(limits.speed, em["accel"], em["jerk"])

    def _slosh_jerk(self, raw: Any, top: dict | None) -> bool | None:
        """``limits: {jerk: slosh}``: True (resolve it), False (misused: reported), None (a
        number, or anything the schema reports itself)."""
        if not isinstance(raw, MarkedMap) or not isinstance(raw.get("jerk"), str):
            return None
        word, at = raw["jerk"], raw.value_mark("jerk")
        if word != "slosh":
            hint = did_you_mean(word, ("slosh",))
            if hint is None:
                return None  # a quantity such as "2 m/s^3", or the schema's error
            self.diags.error(
                at, f"'jerk' must be a number (in m/s^3) or 'slosh', not '{word}'", hint
            )
            return False
        if top is not None and top["profile"] != "optimal":
            self.diags.error(
                at,
                "'jerk: slosh' tunes the optimal profile's jerk phase",
                "use profile: optimal, or give the jerk as a number",
            )
            return False
        return True

    def _file(self, doc: MarkedMap, key: str) -> Path | None:
        """The file a ``robot:``/``world:``/``map:`` value names: a shipped name, or a path
        relative to the mission's folder (``waiterbt/core/shipped.py``); never a shipped
        file standing in for a path that is not there."""
        value = doc.get(key)
        if not isinstance(value, str):
            return None  # absent, or already reported as ill-typed
        found = locate(key, value, self.folder)
        if found.path is None:
            hints = [found.hint] if found.hint else []
            if self.text is not None and not is_name(value) and not Path(value).is_absolute():
                hints.append(f"a mission text's paths resolve against {self.folder} (give base=)")
            self.diags.error(doc.value_mark(key), found.message, "; ".join(hints) or None)
        return found.path

    def _world(self, path: Path | None) -> World | None:
        if path is None:
            return None
        try:
            return load_world(path)
        except InvalidFile as exc:
            self.diags.items.extend(exc.diagnostics)
            return None

    def _robot(self, path: Path | None) -> RobotProfile | None:
        try:
            return load_robot(path)
        except InvalidFile as exc:
            self.diags.items.extend(exc.diagnostics)
            return None


def _same(a: Path, b: Path) -> bool:
    try:
        return a.samefile(b)
    except OSError:
        return a == b


def _used(library: Library, tree: Any, mark: Mark) -> set[str]:
    """Names of the subtrees the tree uses, directly or through other subtrees."""
    names = set(library.defines)
    todo = [n for n, _ in references(tree, mark, library.registry, names)]
    used: set[str] = set()
    while todo:
        name = todo.pop()
        if name in used:
            continue
        used.add(name)
        d = library.defines[name]
        todo.extend(n for n, _ in references(d.body, d.body_mark, library.registry, names))
    return used
