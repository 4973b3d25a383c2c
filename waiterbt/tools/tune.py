"""Tune a mission's acceleration and jerk for the glass it carries (``waiterbt tune``).

The search runs the mission itself in the simulator, with the robot profile's motor lag and
glass (or a glass given on the command line), and measures the peak slosh from the simulator's
truth. The speed is left as the mission sets it (it is capped by the robot already); the search
is over ``accel`` (m/s²) and ``jerk`` (m/s³) on geometric grids, plus the slosh-tuned jerk
(:func:`slosh_jerk`) for every acceleration of the grid. The best pair is the one with the
shortest route time (missions that end) or the longest distance covered in ``roam_s`` seconds
(open-ended missions, such as cocktail), among those whose peak slosh stays below ``margin``
times the freeboard and whose run does not fail, spill or collide; among equally fast ones
(route times come in whole ticks) the one with the lowest peak slosh. A mission with
``limits: {profile: slosh}`` is searched as it runs, shaped, on wider grids (:func:`grids`).

:func:`write_limits` puts the result into the mission file's text, editing only the ``accel``
and ``jerk`` values of its ``limits:`` (inserting them, or the ``limits:`` line, if absent), so
every other line and comment is kept.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import yaml

from waiterbt.core.shipped import FOLDERS, is_name
from waiterbt.drivers.sim import SimDriver
from waiterbt.mission import Mission
from waiterbt.motion.limits import Limits
from waiterbt.motion.slosh import Glass, slosh_jerk
from waiterbt.robot.profile import RobotProfile

#: simulated seconds a mission without an end (no duration or a roam) is run for when tuning
ROAM_S = 120.0
#: a mission that ends is given at most this many times its time at the current limits
ROUTE_SLACK = 4.0

__all__ = ["TuneResult", "Trial", "slosh_jerk", "trial", "tune", "write_limits"]


@dataclass(frozen=True)
class Trial:
    """One simulated run at ``limits``: what the search compares."""

    limits: Limits
    slosh_peak_ratio: float
    time_s: float  # simulated time to the tree's end (or the roam's length)
    distance_m: float  # true distance travelled
    status: str  # the runner's status: success, completed, failure, ...
    spilled: bool
    collisions: int
    slosh_tuned: bool = False

    @property
    def pace(self) -> float:
        """Distance per simulated second, m/s (the roam's figure of merit)."""
        return self.distance_m / self.time_s if self.time_s > 0 else 0.0


@dataclass(frozen=True)
class TuneResult:
    start: Trial  # the mission's own limits
    best: Trial | None  # None when no candidate kept the slosh under the margin
    trials: tuple[Trial, ...]
    ends: bool  # whether the mission's route ends (compare times) or roams (compare pace)
    margin: float
    glass: Glass

    @property
    def saved_s(self) -> float:
        """Route time saved against the starting limits (s; 0 for roams or no result)."""
        if self.best is None or not self.ends:
            return 0.0
        return self.start.time_s - self.best.time_s


def mission_glass(mission: Mission, **override: float) -> Glass:
    """The glass of the mission's robot, with fields overridden (``radius_m=0.045``...)."""
    glass = Glass.from_config(mission.robot.glass)
    return replace(glass, **override)


def trial(
    mission: Mission,
    limits: Limits,
    glass: Glass,
    duration_s: float | None,
    seed: int | None = None,
    slosh_tuned: bool = False,
) -> Trial:
    """Run ``mission`` at ``limits`` in the simulator with ``glass`` on the tray."""
    from waiterbt.runtime.runner import Run, RunOptions

    robot: RobotProfile = mission.robot  # resolved when the mission was loaded
    robot = replace(
        robot,
        glass=replace(
            robot.glass,
            radius_m=glass.radius_m,
            fill_m=glass.fill_m,
            freeboard_m=glass.freeboard_m,
            damping=glass.damping,
        ),
    )
    # the world as loaded, unsampled, as the search has always given the simulator
    world = mission.world
    seed = mission.seed if seed is None else seed
    run_mission = replace(mission, limits=limits)
    options = RunOptions(seed=seed, duration_s=duration_s)
    run = Run(run_mission, options, driver=SimDriver.open(robot, world, seed))
    result = run.execute()
    s = result.summary
    time_s = s["sim_time_s"]
    return Trial(
        limits=limits,
        slosh_peak_ratio=float(s["slosh_peak_ratio"] or 0.0),
        time_s=float(time_s),
        distance_m=float(s.get("true_distance_m") or 0.0),
        status=s["status"],
        spilled=bool(s["spilled"]),
        collisions=int(s["collisions"]),
        slosh_tuned=slosh_tuned,
    )


def geometric(lo: float, hi: float, n: int) -> list[float]:
    """``n`` values from ``lo`` to ``hi`` with a constant ratio (``n == 1``: ``hi``)."""
    if n <= 1:
        return [hi]
    r = (hi / lo) ** (1.0 / (n - 1))
    return [lo * r**i for i in range(n)]


def grids(steps: int = 9, profile: str = "optimal") -> tuple[list[float], list[float]]:
    """The accelerations (0.05-2 m/s²) and jerks (0.05-10 m/s³) tried, ``steps`` geometric
    values each (9 by default; ``waiterbt tune --steps``). The ``slosh`` profile (its shaper
    cancels the residual, so it goes much brisker: docs/motion.md#the-slosh-profile) tries
    0.2-4 m/s² and 2-1000 m/s³."""
    if profile == "slosh":
        return geometric(0.2, 4.0, steps), geometric(2.0, 1000.0, steps)
    return geometric(0.05, 2.0, steps), geometric(0.05, 10.0, steps)


def tune(
    mission: Mission,
    glass: Glass | None = None,
    margin: float = 0.5,
    accels: list[float] | None = None,
    jerks: list[float] | None = None,
    roam_s: float = ROAM_S,
    seed: int | None = None,
    progress: Callable[[int, int, int, float], None] | None = None,
) -> TuneResult:
    """Search the accel and jerk giving the fastest run with peak slosh < ``margin`` x freeboard.

    Default grids: accel 0.05-2 m/s² (9 values), jerk 0.05-10 m/s³ (9 values), each
    acceleration also with its slosh-tuned jerk: 90 runs (``limits: {profile: slosh}``: the
    wider grids of :func:`grids`, and no slosh-tuned jerk, which the shaper makes moot). A
    mission with a ``duration`` runs for ``min(duration, roam_s)`` and is compared by
    distance per second; one without runs to
    its end (at most :data:`ROUTE_SLACK` times its time at the starting limits, and 600 s).
    ``progress(done, planned, kept, elapsed_s)`` is called after each run (``kept``: the runs
    so far within the margin).
    """
    glass = glass or mission_glass(mission)
    shaped = mission.profile == "slosh"
    default_accels, default_jerks = grids(profile=mission.profile)
    accels = accels or default_accels
    jerks = jerks or default_jerks
    ends = mission.duration_s is None
    duration = None if mission.duration_s is None else min(mission.duration_s, roam_s)
    began = time.monotonic()
    planned = 1 + len(accels) * (len(jerks) + (0 if shaped else 1))
    kept = 0

    def done(t: Trial, n: int) -> None:
        nonlocal kept
        kept += _acceptable(t, margin, ends)
        if progress is not None:
            progress(n, planned, kept, time.monotonic() - began)

    if ends:
        start = trial(mission, mission.limits, glass, 600.0, seed)
        duration = min(600.0, max(ROUTE_SLACK * start.time_s, 10.0))
    else:
        start = trial(mission, mission.limits, glass, duration, seed)
    done(start, 1)
    speed = mission.limits.speed
    trials = []
    for a in accels:
        candidates = [(j, False) for j in jerks]
        if not shaped:
            candidates.append((slosh_jerk(a, speed, glass), True))
        for j, tuned in candidates:
            limits = Limits(speed, a, j)
            trials.append(trial(mission, limits, glass, duration, seed, tuned))
            done(trials[-1], 1 + len(trials))
    ok = [t for t in (start, *trials) if _acceptable(t, margin, ends)]
    if ends:
        # times come in whole ticks: among the fastest, the gentlest on the glass
        fastest = min((t.time_s for t in ok), default=None)
        tied = [t for t in ok if fastest is not None and t.time_s <= fastest + 1e-9]
        best = min(tied, key=lambda t: t.slosh_peak_ratio, default=None)
    else:
        best = max(ok, key=lambda t: (t.pace, -t.slosh_peak_ratio), default=None)
    return TuneResult(start, best, tuple(trials), ends, margin, glass)


def _acceptable(t: Trial, margin: float, ends: bool) -> bool:
    if t.slosh_peak_ratio >= margin or t.spilled or t.collisions:
        return False
    return t.status == "success" if ends else t.status in ("success", "completed")


# --- writing the limits into the mission file -----------------------------------------------


def write_limits(
    text: str, accel: float, jerk: float, emergency: tuple[float, float] | None = None
) -> str:
    """The mission text with ``limits.accel`` and ``limits.jerk`` set; nothing else changes.

    Values are replaced where they are written; missing keys are added to the ``limits:``
    mapping (flow or block style), and a missing ``limits:`` is added as a line before the
    first top-level key after ``mission:``. With ``emergency`` (accel, jerk), the
    ``limits.emergency`` values are set the same way -- so tuned limits never leave the
    emergency stop softer than a normal one (the loader warns about that). ``text`` must be
    a mission that parsed.
    """
    new = {"accel": _num(accel), "jerk": _num(jerk)}
    if emergency is not None:
        new["emergency"] = f"{{accel: {_num(emergency[0])}, jerk: {_num(emergency[1])}}}"
    root = yaml.compose(text, Loader=yaml.SafeLoader)
    if not isinstance(root, yaml.MappingNode):
        raise ValueError("a mission file is a mapping")
    limits = next((v for k, v in root.value if k.value == "limits"), None)
    edits: list[tuple[int, int, str]] = []  # (start, end, replacement), applied from the end
    flat = ", ".join(f"{k}: {v}" for k, v in new.items())
    if limits is None:
        keys = [k for k, _ in root.value]
        after = next((k for k in keys if k.value == "mission"), keys[0])
        nxt = keys[keys.index(after) + 1] if keys.index(after) + 1 < len(keys) else None
        at = _line_start(text, nxt.start_mark.index) if nxt else len(text)
        edits.append((at, at, f"limits: {{{flat}}}\n"))
    elif isinstance(limits, yaml.MappingNode):
        present = {k.value: v for k, v in limits.value}
        em = present.get("emergency")
        if emergency is not None and isinstance(em, yaml.MappingNode):
            del new["emergency"]  # edit the emergency mapping's own values instead
            em_new = {"accel": _num(emergency[0]), "jerk": _num(emergency[1])}
            _set_keys(text, em, em_new, edits)
        _set_keys(text, limits, new, edits)
    else:  # limits: with no mapping (null): write one in its place
        at, end = limits.start_mark.index, limits.end_mark.index
        edits.append((at, end, (" " if at == end else "") + f"{{{flat}}}"))
    for start, end, replacement in sorted(edits, reverse=True):
        text = text[:start] + replacement + text[end:]
    return text


#: the top-level mission keys that name a file, relative to the mission's own folder
FILE_KEYS = ("robot", "world", "map", "include")


def rebase_paths(text: str, source_dir: Path, target_dir: Path) -> str:
    """The mission text with every relative file it names (``robot``, ``world``, ``map``,
    each ``include``) rewritten relative to ``target_dir``, so that a copy written there
    names the same files. A shipped name (``robot: esther``, ``world: ballroom``, resolved
    the same from anywhere) is left as it is; nothing else changes."""
    root = yaml.compose(text, Loader=yaml.SafeLoader)
    if not isinstance(root, yaml.MappingNode):
        raise ValueError("a mission file is a mapping")
    edits: list[tuple[int, int, str]] = []

    def rebase(key: str, node: yaml.Node) -> None:
        if not isinstance(node, yaml.ScalarNode) or node.tag != "tag:yaml.org,2002:str":
            return
        value = str(node.value)
        if key in FOLDERS and is_name(value):
            return  # a shipped file, by name
        if not value.strip() or Path(value).is_absolute() or not (source_dir / value).is_file():
            return
        new = os.path.relpath((source_dir / value).resolve(), target_dir.resolve())
        if Path(new).as_posix() != Path(value).as_posix():
            edits.append((node.start_mark.index, node.end_mark.index, json.dumps(new)))

    for key, value in root.value:
        if key.value in FILE_KEYS:
            for node in value.value if isinstance(value, yaml.SequenceNode) else [value]:
                rebase(key.value, node)
    for start, end, replacement in sorted(edits, reverse=True):
        text = text[:start] + replacement + text[end:]
    return text


def _set_keys(
    text: str, mapping: yaml.MappingNode, new: dict[str, str], edits: list[tuple[int, int, str]]
) -> None:
    """Edits that set ``new`` keys of a YAML mapping: values replaced where written, missing
    keys added (before the closing brace of a flow mapping, as lines of a block one)."""
    present = {k.value: v for k, v in mapping.value}
    missing = [key for key in new if key not in present]
    for key, value_node in present.items():
        if key in new:
            edits.append((value_node.start_mark.index, value_node.end_mark.index, new[key]))
    if missing and mapping.flow_style:
        close = text.rindex("}", mapping.start_mark.index, mapping.end_mark.index)
        sep = ", " if mapping.value else ""
        edits.append((close, close, sep + ", ".join(f"{k}: {new[k]}" for k in missing)))
    elif missing:
        first = mapping.value[0][0].start_mark
        indent = " " * first.column
        body = "".join(f"{k}: {new[k]}\n{indent}" for k in missing)
        edits.append((first.index, first.index, body))


def _line_start(text: str, index: int) -> int:
    return text.rfind("\n", 0, index) + 1


def _num(value: float) -> str:
    """A short, exact-enough decimal for a limit (4 significant digits)."""
    return f"{float(f'{value:.4g}'):g}"
