"""Numeric extremes in every numeric parameter of every file kind, under a memory limit.

Each case is one numeric parameter -- of every node type in the registry, of the mission's
own sections, of every world object and guest kind, and of every robot profile section --
enumerated from the declarations, not listed by hand. Hypothesis puts an extreme into it
(huge, tiny, negative, zero, NaN, +-inf, a huge whole number, text YAML reads from
``5.0e7``) in an otherwise valid file. ``waiterbt validate`` must then either say ``ok``,
or exit 2 with one located ``FILE:LINE:COL: error:`` line per problem and nothing else; a
file that validates runs for one simulated second and must end with a status of
``docs/outcomes.md`` (not ``error``), without an exception.

The whole module runs with the address space limited to what the process had plus
:data:`BUDGET` (``RLIMIT_AS``), and every case under a wall-clock alarm: an allocation or a
loop that grows with the number (a keep-out box sampled every 2 cm along 5e7 m was 24 GB)
fails the test instead of the machine.
"""

from __future__ import annotations

import copy
import json
import math
import re
import resource
import signal
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.conftest import MISSIONS, ROOT
from tests.test_fuzz_files import ROAM, cli_main, sandbox  # noqa: F401 - the fixtures, shared
from waiterbt.core.params import Param
from waiterbt.mission import loader
from waiterbt.plugins import default_registry
from waiterbt.robot import profile
from waiterbt.runtime.outcome import EXIT_CODES
from waiterbt.world import crowd
from waiterbt.world import model as world

#: the address space a case may add to what the test process had (bytes)
BUDGET = 1536 * 2**20
#: the wall-clock time one case may take (s)
CASE_TIME_S = 30
EXTREMES = [1e300, -1e300, 5e7, 3e6, 1e-300, -1.0, 0, math.nan, math.inf, -math.inf, 10**40,
            "5.0e7"]  # fmt: skip
NUMERIC = ("float", "int", "count", "vec2", "place")
LOCATED = re.compile(r"^\S.*:\d+:\d+: (error|warning): \S")
#: every node type is tried as the whole tree of this mission (a small room, a tray, the
#: world as the map, so every leaf has what it needs)
HOME = {"mission": "extremes", "robot": "../robots/esther_tray.yaml", "world": "worlds/open.yaml"}
#: a world with one object and one guest of every kind, and a crowd
WORLD = """\
world: extremes
room: {width: 10, height: 8}
robot: {start: [1, 1]}
goals: [[9, 7]]
objects:
  - wall: {from: [0, 4], to: [3, 4]}
  - box: {at: [5, 5], size: [1, 0.5]}
  - table: {at: [8, 2], radius: 0.5}
  - polygon: {points: [[6, 0.5], [7, 0.5], [7, 1.5]]}
guests:
  - stand: {at: [3, 6]}
  - wander: {at: [6, 7]}
  - waypoints: {path: [[2, 2], [4, 2]]}
  - crowd: {count: 2, area: [[5, 1], [7, 3]]}
"""


def _numeric(params: Any) -> list[Param]:
    return [p for p in params if p.kind in NUMERIC]


def _valid(p: Param) -> Any:
    """A value ``p`` accepts, for a required parameter beside the one under test."""
    lo = p.min if p.min is not None else -1.0
    hi = p.max if p.max is not None else 10.0
    number = min(max(1.0, lo), hi)
    if p.kind in ("vec2", "place"):
        return [number, number]
    if p.kind in ("int", "count"):
        return int(math.ceil(number))
    return number


def _put(p: Param, value: Any) -> Any:
    """``value`` as ``p`` takes it (a vec2 gets it as its first component)."""
    return [value, 1.0] if p.kind in ("vec2", "place") else value


#: where a number goes in a node parameter that is a list (a new list parameter of a node
#: type must be added here: the enumeration fails on it)
NODE_LISTS: dict[str, Callable[[Any], Any]] = {"keep_out": lambda v: [[[1.0, 0.0], [v, 1.0]]]}
#: list parameters of robot profiles with numbers in them, and those without
ROBOT_NUMBER_LISTS = ("bearings", "angles", "ids", "signs", "cover")
ROBOT_TEXT_LISTS = ("range_topics",)


def _mission_case(node: str, p: Param, registry: Any) -> Callable[[Any], tuple[str, str]]:
    def make(value: Any) -> tuple[str, str]:
        node_type = registry.types[node]
        others = {q.name: _valid(q) for q in node_type.params if q.required}
        if node_type.kind == "decorator":
            others["child"] = {"wait": {"seconds": 0.1}}
        elif node_type.kind == "composite":
            others = {"children": [{"wait": {"seconds": 0.1}}]}
        given = NODE_LISTS[p.name](value) if p.kind == "list" else _put(p, value)
        doc = {**HOME, "tree": {node: {**others, p.name: given}}}
        return "missions", yaml.safe_dump(doc)

    return make


def _section_case(section: str | None, p: Param) -> Callable[[Any], tuple[str, str]]:
    def make(value: Any) -> tuple[str, str]:
        doc = yaml.safe_load((MISSIONS / "hallway.yaml").read_text())
        if section == "seed_profile":
            doc["profile"] = "seed"
        target = doc if section is None else doc.setdefault(section, {})
        if section == "limits.emergency":
            target = doc["limits"].setdefault("emergency", {})
        target[p.name] = _put(p, value)
        return "missions", yaml.safe_dump(doc)

    return make


def _world_case(path: tuple[Any, ...], p: Param) -> Callable[[Any], tuple[str, str]]:
    def make(value: Any) -> tuple[str, str]:
        doc = yaml.safe_load(WORLD)
        target = doc
        for step in path:
            target = target[step]
        if p.kind == "list":  # a list of points: the first coordinate of the first point
            target[p.name] = copy.deepcopy(target.get(p.name) or [[1.0, 1.0], [2.0, 1.0]])
            target[p.name][0][0] = value
        else:
            target[p.name] = _put(p, value)
        return "missions/worlds", yaml.safe_dump(doc)

    return make


def _robot_case(section: str | None, p: Param) -> Callable[[Any], tuple[str, str]]:
    def make(value: Any) -> tuple[str, str]:
        doc = yaml.safe_load((ROOT / "robots/esther.yaml").read_text())
        target = doc if section is None else doc.setdefault(section, {})
        if p.kind == "list":  # the first number of the list (or of its first list)
            items = copy.deepcopy(target.get(p.name) or list(p.default))
            inner = items[0] if isinstance(items[0], list) else items
            inner[0] = value
            target[p.name] = items
        else:
            target[p.name] = _put(p, value)
        return "robots", yaml.safe_dump(doc)

    return make


def _number_list(p: Param) -> bool:
    """A list parameter whose items are numbers (or lists of numbers)."""
    if p.kind == "list" and p.name not in ROBOT_NUMBER_LISTS + ROBOT_TEXT_LISTS:
        raise AssertionError(f"robot list parameter {p.name!r}: numbers or text?")
    return p.kind == "list" and p.name in ROBOT_NUMBER_LISTS


def _cases() -> dict[str, Callable[[Any], tuple[str, str]]]:
    registry = default_registry()
    cases: dict[str, Callable[[Any], tuple[str, str]]] = {}
    for name in registry.names():
        params = registry.types[name].params
        for p in [*_numeric(params), *[q for q in params if q.kind == "list"]]:
            cases[f"node {name}.{p.name}"] = _mission_case(name, p, registry)
    sections: dict[str | None, Any] = {
        None: loader.TOP,
        "limits": loader.LIMITS,
        "limits.emergency": loader.EMERGENCY,
        "seed_profile": loader.SEED_PROFILE,
    }
    for section, params in sections.items():
        for p in _numeric(params):
            cases[f"mission {section or 'top'}.{p.name}"] = _section_case(section, p)
    items = {"wall": 0, "box": 1, "table": 2, "polygon": 3, "stand": 0, "wander": 1, "waypoints": 2}
    for kind, params in world.OBJECT_KINDS.items():
        for p in [*_numeric(params), *[q for q in params if q.kind == "list" and q.unit]]:
            cases[f"world {kind}.{p.name}"] = _world_case(("objects", items[kind], kind), p)
    for kind, params in world.GUEST_KINDS.items():
        for p in [*_numeric(params), *[q for q in params if q.kind == "list" and q.unit]]:
            cases[f"world {kind}.{p.name}"] = _world_case(("guests", items[kind], kind), p)
    area = Param("area", "list", "m")  # read apart from the declared ones
    for p in [*_numeric([*crowd.CROWD, *crowd.CROWD_RANGES.values()]), area]:
        cases[f"world crowd.{p.name}"] = _world_case(("guests", 3, "crowd"), p)
    for p in _numeric(world._ROOM):
        cases[f"world room.{p.name}"] = _world_case(("room",), p)
    for p in _numeric(world._ROBOT):
        cases[f"world robot.{p.name}"] = _world_case(("robot",), p)
    for p in [q for q in world._TOP if q.kind == "list" and q.unit]:
        cases[f"world {p.name}"] = _world_case((), p)
    for section, params in {None: profile._TOP, **profile._SECTIONS}.items():
        for p in [q for q in params if q.kind in NUMERIC or _number_list(q)]:
            cases[f"robot {section or 'top'}.{p.name}"] = _robot_case(section, p)
    return cases


CASES = _cases()
#: the cases may run on different pytest-xdist workers (tests/conftest.py): the module
#: fixture only caps each worker's own address space
XDIST_SPREAD = True


@pytest.fixture(scope="module")
def memory_limit() -> Iterator[None]:
    """The address space capped at what the process has now plus :data:`BUDGET`."""
    pages = int(Path("/proc/self/statm").read_text().split()[0])
    now = pages * resource.getpagesize()
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = now + BUDGET
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def _too_slow(signum: int, frame: Any) -> None:
    raise TimeoutError(f"one case took more than {CASE_TIME_S} s")


def test_every_numeric_declaration_is_a_case():
    # the enumeration reaches every file kind and the parameters issue 26 named
    for case in ("node move.by", "node estop_guard.keep_out", "mission top.duration",
                 "world box.size", "world crowd.count", "robot ir.max_range",
                 "robot wheels.angles", "world waypoints.path"):  # fmt: skip
        assert case in CASES, case
    assert len(CASES) > 80


@pytest.mark.usefixtures("memory_limit")
def test_the_memory_limit_refuses_an_allocation_beyond_the_budget():
    # what the cases rely on: an allocation that grows with a number fails here, in this
    # process, instead of swapping the machine (and a MemoryError is no pass: it propagates
    # out of the CLI's main as any exception does). Twice the budget: what the process has
    # freed since the limit was set may be allocated again on top of the budget.
    with pytest.raises(MemoryError):
        bytearray(2 * BUDGET)


@pytest.mark.usefixtures("memory_limit")
@pytest.mark.parametrize("case", sorted(CASES))
@settings(
    max_examples=2 * len(EXTREMES),
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(value=st.sampled_from(EXTREMES))
def test_numeric_extremes(cli_main, capsys, sandbox, case, value):  # noqa: F811
    where, text = CASES[case](value)
    name = re.sub(r"\W+", "_", case)
    path = sandbox / where / f"extreme_{name}.yaml"
    path.write_text(text)
    previous = signal.signal(signal.SIGALRM, _too_slow)
    signal.alarm(CASE_TIME_S)
    try:
        _check(cli_main, capsys, sandbox, where, path)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def _check(main, capsys, root: Path, where: str, path: Path) -> None:
    code = main(["validate", str(path)])
    out, err = capsys.readouterr()
    if code != 0:
        assert code == 2, (code, err)
        lines = err.splitlines()
        assert lines and all(LOCATED.match(line) for line in lines), err
        assert any(": error: " in line for line in lines), err
        return
    assert out.startswith(f"{path}: ok"), out
    if where == "missions":
        mission = path
    else:
        mission = root / "missions" / f"roam_{path.name}"
        world_file = path if where == "missions/worlds" else root / "missions/worlds/hallway.yaml"
        robot = path if where == "robots" else root / "robots/esther.yaml"
        mission.write_text(ROAM.format(world=world_file, robot=robot))
    summary = path.with_suffix(".json")
    argv = ["run", str(mission), "--duration", "1", "--quiet", "--summary", str(summary)]
    code = main(argv)
    out, err = capsys.readouterr()
    assert "Traceback" not in err + out
    # a valid file may still be refused at the start (the robot's disc overlapping something
    # at its start, a crowd with no room): exit 2 with located lines
    if code == 2:
        assert err and all(LOCATED.match(line) for line in err.splitlines()), err
        return
    assert code in set(EXIT_CODES.values()), (code, err)
    status = json.loads(summary.read_text())["status"]
    assert status != "error", err
