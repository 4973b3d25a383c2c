"""The public Python API: load, validate and run missions; the types a plug-in builds on.

Everything here is re-exported by the package itself (``import waiterbt``; ``waiterbt.__all__``
lists it) and documented in ``docs/api.md``::

    import waiterbt

    mission = waiterbt.load_mission("missions/cocktail.yaml")
    summary = waiterbt.run_mission(mission, seed=3, duration=60)
    print(summary.status, summary.distance_m, summary.as_dict())

A mission loads from a file or from text. A ``str`` is taken as mission *text* when it holds
a line break or starts with ``mission:`` or ``{`` (a file name never does); anything else,
and every :class:`~pathlib.Path`, is a file name. Diagnostics of a text name ``<string>``,
and its relative ``robot:``, ``world:`` and ``include:`` paths resolve against ``base=`` --
the working directory unless given (a file's resolve against the file's folder, as always).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from waiterbt.bt.hold import HoldState, MotionGrant
from waiterbt.bt.registry import LeafContractError, NodeType, Registry
from waiterbt.core.errors import Diagnostic, DriverError, InvalidFile, UsageError, WaiterbtError
from waiterbt.core.params import Param
from waiterbt.core.shipped import is_name, resolve_option
from waiterbt.drivers.base import Driver
from waiterbt.drivers.simulated import (
    Guests,
    Measured,
    SimulatedDriver,
    SimulatedTime,
    Truth,
)
from waiterbt.mission import Mission, build_tree, check_mission, check_mission_text
from waiterbt.mission import load_mission as _load_file
from waiterbt.mission import load_mission_text as _load_text
from waiterbt.mission.loader import Given
from waiterbt.mission.resolve import robot_option, world_option
from waiterbt.nodes.base import Leaf, MotionLeaf
from waiterbt.nodes.run_context import MissionContext
from waiterbt.plugins import PluginError, default_registry, driver_names
from waiterbt.robot.perception import Observation
from waiterbt.robot.profile import RobotProfile, load_robot
from waiterbt.runtime.records import Recorder, TickRecord
from waiterbt.runtime.runner import RunOptions, RunResult
from waiterbt.runtime.runner import run_mission as _run
from waiterbt.runtime.summary import attribute_keys
from waiterbt.runtime.transitions import Transition
from waiterbt.world.events import Collision, Restock, Serve, Spill
from waiterbt.world.model import World
from waiterbt.world.model import load_world as _load_world_model
from waiterbt.world.randomise import sample_world

#: the public API, written only here: ``waiterbt.__all__`` is this list and ``__version__``
__all__ = [
    "Collision",
    "Diagnostic",
    "Driver",
    "DriverError",
    "Guests",
    "HoldState",
    "InvalidFile",
    "Leaf",
    "LeafContractError",
    "Measured",
    "Mission",
    "MissionContext",
    "MotionGrant",
    "MotionLeaf",
    "NodeType",
    "Observation",
    "Param",
    "PluginError",
    "Recorder",
    "Registry",
    "Restock",
    "RobotProfile",
    "Serve",
    "SimulatedDriver",
    "SimulatedTime",
    "Spill",
    "Summary",
    "TickRecord",
    "Transition",
    "Truth",
    "UsageError",
    "WaiterbtError",
    "World",
    "default_registry",
    "driver_names",
    "is_mission_text",
    "load_mission",
    "load_robot",
    "load_world",
    "run_mission",
    "sweep",
    "validate",
]

MissionSource = str | Path


def is_mission_text(source: MissionSource) -> bool:
    """Whether :func:`load_mission` takes ``source`` as mission text rather than a file name.

    Args:
        source: what was passed.

    Returns:
        True for a ``str`` holding a line break, or starting (after blanks) with ``mission:``
        or ``{``; False for anything else and for every :class:`~pathlib.Path`.
    """
    if not isinstance(source, str):
        return False
    return "\n" in source or source.lstrip().startswith(("mission:", "{"))


def load_mission(
    source: MissionSource,
    *,
    registry: Registry | None = None,
    base: str | Path | None = None,
) -> Mission:
    """Load and check a mission from a file or from text.

    Args:
        source: a mission file name, or the text of a mission (see :func:`is_mission_text`).
        registry: the node types the mission may use (default: :func:`default_registry`,
            the built-ins and every installed plug-in). The mission keeps it, so
            :func:`sweep` sends it to its workers.
        base: for mission text, the folder its relative paths resolve against (default: the
            working directory).

    Returns:
        The checked mission; its ``warnings`` hold any warnings.

    Raises:
        InvalidFile: the mission has errors (each a :class:`Diagnostic` with file, line and
            column; ``<string>`` for a text).
        UsageError: ``base`` was given with a file name.
        PluginError: an installed plug-in is broken (with the default registry).
    """
    if is_mission_text(source):
        return _load_text(str(source), registry, base)
    if base is not None:
        raise UsageError("base= applies to mission text; a file's paths resolve against its folder")
    return _load_file(source, registry)


def validate(
    source: MissionSource,
    *,
    registry: Registry | None = None,
    base: str | Path | None = None,
) -> list[Diagnostic]:
    """Check a mission and report every problem, as ``waiterbt validate`` does.

    Args:
        source: a mission file name or mission text (as for :func:`load_mission`).
        registry: the node types it may use (default: :func:`default_registry`).
        base: for mission text, the folder its relative paths resolve against.

    Returns:
        Every error and warning, sorted by place; the mission is valid when none has
        ``severity == "error"`` (an empty list: nothing to say).

    Raises:
        UsageError: ``base`` was given with a file name.
        PluginError: an installed plug-in is broken (with the default registry).
    """
    if is_mission_text(source):
        mission, diagnostics = check_mission_text(str(source), registry, base)
    elif base is not None:
        raise UsageError("base= applies to mission text; a file's paths resolve against its folder")
    else:
        mission, diagnostics = check_mission(source, registry)
    if mission is not None:
        build_tree(mission)  # every node's factory accepts its checked parameters
    return list(diagnostics)


@dataclass(frozen=True)
class Summary:
    """What a run did: the fields of ``waiterbt run --summary`` (``docs/outcomes.md``), typed.

    ``status`` is ``success`` or ``failure`` (the tree's result), ``completed`` (the
    duration ran out), ``interrupted`` (Ctrl-C), ``fault`` or ``error``; ``exit_code`` is
    the one ``waiterbt run`` would exit with. ``true_*`` fields are the simulator's ground
    truth (None on hardware); ``extra`` holds the fields a driver adds (``Truth.metrics``).
    ``transitions`` are every node status change of the run, in order.
    """

    mission: str
    driver: str
    seed: int
    status: str
    exit_code: int
    sim_time_s: float
    wall_time_s: float
    ticks: int
    distance_m: float | None
    peak_speed: float | None
    peak_accel: float | None
    peak_jerk: float | None
    estops: int
    docks: int
    collisions: int
    spilled: bool
    slosh_peak_ratio: float | None
    final_pose: tuple[float | None, float | None]
    true_distance_m: float | None = None
    true_final_pose: tuple[float | None, float | None] | None = None
    tick_jitter_s: Mapping[str, float] | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)
    transitions: tuple[Transition, ...] = field(default=(), repr=False)
    data: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    #: the summary keys that are attributes of their own (the rest go to ``extra``), from
    #: the one list of the summary's fields (:data:`waiterbt.runtime.summary.FIELDS`)
    KEYS = attribute_keys()

    @classmethod
    def from_result(cls, result: RunResult) -> Summary:
        """The summary of a finished run (:class:`~waiterbt.runtime.runner.RunResult`)."""
        s = result.summary
        # the attributes of their own, a list (a pose) as a tuple
        own: dict[str, Any] = {k: s.get(k) for k in cls.KEYS}
        own = {k: tuple(v) if isinstance(v, list) else v for k, v in own.items()}
        return cls(
            **own,
            exit_code=result.exit_code,
            extra={k: v for k, v in s.items() if k not in cls.KEYS},
            transitions=tuple(result.transitions),
            data=dict(s),
        )

    @property
    def ok(self) -> bool:
        """True when the run exited 0 (the tree succeeded or the duration ran out)."""
        return self.exit_code == 0

    def as_dict(self) -> dict[str, Any]:
        """The summary as ``waiterbt run --summary`` writes it (JSON-ready)."""
        return dict(self.data)


def _path_or(value: Any, kind: type) -> Any:
    """A loaded object as is; a path as a ``str``; None as None; a TypeError otherwise."""
    if value is None or isinstance(value, kind):
        return value
    if isinstance(value, str | Path):
        return str(value)
    raise TypeError(f"expected a path or a {kind.__name__}, not {type(value).__name__}")


def run_mission(
    mission: Mission | MissionSource,
    *,
    driver: str | Driver | None = None,
    world: str | Path | World | None = None,
    robot: str | Path | RobotProfile | None = None,
    seed: int | None = None,
    duration: float | None = None,
    trace: str | Path | None = None,
    summary: str | Path | None = None,
    realtime: bool = False,
    recorders: Sequence[Recorder] = (),
    hold_limit: float | None = None,
    speed: float | None = None,
) -> Summary:
    """Run a mission to its end, as ``waiterbt run`` does, and return what happened.

    Args:
        mission: a loaded :class:`Mission`, or a file name or text for :func:`load_mission`.
        driver: a driver name (``"sim"``, the default, ``"hardware"`` or a plug-in's; see
            :func:`driver_names`) or an open :class:`Driver` (the run closes it).
        world: a world file or a :class:`World` (default: the mission's ``world:``).
        robot: a robot profile file or a :class:`RobotProfile` (default: the mission's).
        seed: the random seed (default: the mission's ``seed:``).
        duration: stop after this many mission seconds (default: the mission's).
        trace: write one CSV row per tick to this file.
        summary: write the summary as JSON to this file (kept current during the run).
        realtime: tick on the wall clock; always on for a driver whose time is not
            simulated (not a :class:`SimulatedTime`: the hardware, or a plug-in driving
            something real).
        recorders: objects of the :class:`~waiterbt.runtime.records.Recorder` protocol
            (``open(run)``, ``tick(run, record)``, ``close(run)``), each opened once the
            driver is open, told of every tick and closed however the run ends
            (``docs/recording.md``); the built-ins are in :mod:`waiterbt.record`.
        hold_limit: end the run ``held`` after this many mission seconds without progress
            while a motion node runs (default 60 s; ``math.inf``: never).
        speed: on simulated time, tick on the wall clock this many times as fast as life
            (as ``waiterbt run --speed``); ignored for a driver of something real.

    Returns:
        The run's :class:`Summary`, with every node status transition.

    Raises:
        InvalidFile: the mission, world or robot file has errors.
        UsageError: an unknown driver name, a non-positive duration or speed.
        DriverError: the driver failed (the robot was commanded to zero first).
        PluginError: a plug-in the run needs is broken.
    """
    # a world or robot given as a file: read once, here, in the mission's place (a World
    # object is taken as the run's concrete world, a RobotProfile as its robot)
    _path_or(world, World)  # a TypeError for anything but a path or the object
    _path_or(robot, RobotProfile)
    given_world = world if isinstance(world, World) else None
    given_robot = robot if isinstance(robot, RobotProfile) else None
    files = Given(
        world=world_option(world, "world") if isinstance(world, str | Path) else None,
        world_path=Path(world) if isinstance(world, str | Path) else None,
        robot=robot_option(robot, "robot") if isinstance(robot, str | Path) else None,
        robot_path=Path(robot) if isinstance(robot, str | Path) else None,
    )
    if not isinstance(mission, Mission) and not is_mission_text(mission):
        # every file of it read once, here; a given file in place of its own, unread
        mission = _load_file(mission, given=files)
    else:
        if not isinstance(mission, Mission):
            mission = load_mission(mission)
        if files.world is not None:
            mission = mission.with_world(files.world, files.world_path)
        if files.robot is not None:
            mission = mission.with_robot(files.robot, files.robot_path)
    name = "sim"
    opened: Driver | None = None
    if isinstance(driver, Driver):
        opened = driver
    elif driver is not None:
        name = driver
    # as `waiterbt run`: a speed paces a simulation (the runner ticks a driver of something
    # real on the wall clock, as fast as life, whatever it is asked)
    options = RunOptions(
        seed=seed,
        duration_s=duration,
        world=given_world,
        driver=name,
        robot=given_robot,
        realtime=realtime or speed is not None,
        trace=None if trace is None else str(trace),
        summary=None if summary is None else str(summary),
        recorders=list(recorders),
        keep_transitions=True,
        speed=1.0 if speed is None else speed,
        hold_limit_s=hold_limit,
    )
    return Summary.from_result(_run(mission, options, opened))


def sweep(
    mission: Mission | str | Path,
    seeds: int | Sequence[int],
    *,
    worlds: Sequence[str | Path] = (),
    duration: float | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    out: str | Path | None = None,
) -> Any:
    """Run a mission file over many seeds (and worlds) in parallel, as ``waiterbt sweep``.

    Args:
        mission: a mission file name (loaded once, here), or a :class:`Mission` loaded from a
            file: the resolved mission -- with its registry, if one was passed to
            :func:`load_mission` -- goes to every worker, which reads no file.
        seeds: N for seeds 0..N-1, or the seeds themselves.
        worlds: world files; every seed runs in each (default: the mission's world).
        duration: stop each run after this many mission seconds.
        workers: local worker processes (default: one per core).
        scheduler: a Dask scheduler address (``tcp://host:8786``) instead of local workers.
        out: write one CSV row per finished run to this file.

    Returns:
        A :class:`waiterbt.tools.sweep.SweepResult`: ``records`` (one summary dict per run),
        ``summary()`` (the aggregates) and ``exit_code`` (1 if any run was not a success:
        it collided, spilled, was held, failed ...; 130 interrupted; else 0).

    Raises:
        InvalidFile: a mission, world or robot file has errors (checked before any run).
        UsageError: a mission given as text (the replay commands name a file), no seed, bad
            options.
    """
    from waiterbt.tools.sweep import plan_sweep, run_sweep

    # loaded once, here (a Mission is resolved already); the workers read no file
    if isinstance(mission, Mission):
        if mission.source == "<string>" or not Path(mission.source).is_file():
            raise UsageError("a sweep needs a mission file (its replay commands name it)")
        loaded = mission
    elif is_mission_text(mission):
        raise UsageError("a sweep needs a mission file (its replay commands name it)")
    else:
        loaded = load_mission(mission)
    chosen = list(range(seeds)) if isinstance(seeds, int) else list(seeds)
    plan = plan_sweep(loaded, chosen, [str(w) for w in worlds], duration)
    return run_sweep(plan, workers, scheduler, None if out is None else str(out))


def load_world(path: str | Path, seed: int | None = None) -> World:
    """A world file as an object, sampled for ``seed`` if it is randomised.

    Args:
        path: the world file (``docs/worlds.md``), or a shipped world's name (``"ballroom"``;
            ``docs/worlds.md#names-and-paths``).
        seed: the evening to sample a randomised world for; None keeps the world as written
            (a run samples it with its own seed).

    Returns:
        The world.

    Raises:
        InvalidFile: every problem of the file, located.
        UsageError: a name that no shipped world has.
    """
    if isinstance(path, str) and is_name(path):
        path = resolve_option("world", path, "load_world")
    world = _load_world_model(path)
    return world if seed is None else sample_world(world, seed)
