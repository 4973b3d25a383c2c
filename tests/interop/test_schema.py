"""``waiterbt schema``: JSON Schemas (draft 7) that accept good files and reject bad ones."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest
import yaml
from py_trees.common import Status

from waiterbt.cli import main
from waiterbt.core.params import Param
from waiterbt.interop.schema import quantity_pattern, schema
from waiterbt.nodes.base import Leaf
from waiterbt.plugins import builtin_registry, default_registry

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((ROOT / "missions").glob("*.yaml"))
GOOD = sorted((ROOT / "tests/missions/good").glob("*.yaml"))
WARN = sorted((ROOT / "tests/missions/warn").glob("*.yaml"))
#: malformed missions whose fault a schema can express: unknown node or parameter or key,
#: wrong type or shape, a missing required key, a value out of a declared range
SCHEMA_FAULTS = [
    "bad_choice", "bad_name", "child_list", "composite_child_key", "composite_no_children",
    "decorator_two_children", "define_builtin_name", "direction_nine", "empty", "ill_typed",
    "jerk_zero", "leaf_with_list", "list_for_mapping", "missing_mission_name",
    "missing_param", "missing_tree", "negative_speed", "not_a_mapping", "repeat_zero",
    "retry_no_count", "subtree_needs_tree", "tick_rate", "timestamp", "two_keys_node",
    "unknown_param", "unknown_top_key", "unknown_type", "unknown_unit", "wrong_dimension",
]  # fmt: skip


def _validator(kind: str = "mission", registry=None) -> jsonschema.Draft7Validator:
    s = schema(kind, registry or default_registry())
    jsonschema.Draft7Validator.check_schema(s)
    return jsonschema.Draft7Validator(s)


def _load(path: Path):
    return yaml.safe_load(path.read_text(encoding="utf-8"))


@pytest.mark.parametrize("kind", ["mission", "world", "robot"])
def test_the_checked_in_schema_is_the_generated_one(kind):
    shipped = json.loads((ROOT / "docs/schema" / f"{kind}.schema.json").read_text())
    assert shipped == schema(kind, builtin_registry()), (
        f"regenerate: waiterbt schema --kind {kind} > docs/schema/{kind}.schema.json"
    )


def test_every_shipped_and_good_mission_validates():
    validator = _validator()
    for path in [*SHIPPED, *GOOD, *WARN]:
        errors = [e.message for e in validator.iter_errors(_load(path))]
        assert errors == [], path.name


def test_shipped_missions_name_the_checked_in_schema():
    for path in SHIPPED:
        first = path.read_text().splitlines()[0]
        assert first == "# yaml-language-server: $schema=../docs/schema/mission.schema.json"
        assert (path.parent / "../docs/schema/mission.schema.json").is_file()


@pytest.mark.parametrize("name", SCHEMA_FAULTS)
def test_malformed_missions_fail_the_schema(name):
    assert len(SCHEMA_FAULTS) >= 20
    doc = _load(ROOT / "tests/missions/bad" / f"{name}.yaml")
    assert list(_validator().iter_errors(doc)), f"{name} passed the schema"


def test_a_good_mission_with_one_fault_fails_exactly_there():
    validator = _validator()
    doc = _load(ROOT / "missions/cocktail.yaml")
    assert validator.is_valid(doc)
    sequence = doc["tree"]["repeat"]["child"]["selector"][1]["sequence"]
    for fault in (
        {"serve": {"seconds": "10 m"}},  # wrong dimension
        {"serve": {"secs": 10}},  # unknown parameter
        {"estop_guard": {"mode": "pause"}},  # not one of the choices
        {"wait": None},  # missing a required parameter
        {"cruse": None},  # unknown node type
    ):
        sequence.append(fault)
        assert not validator.is_valid(doc), fault
        sequence.pop()
    assert validator.is_valid(doc)


def test_units_are_a_pattern_of_the_parameters_dimension():
    import re

    length = re.compile(quantity_pattern("m"))
    for text in ("30 cm", "0.3", "0.3 m", "300mm", "1e-1 m"):
        assert length.match(text), text
    for text in ("3 s", "30 furlongs", "m", "thirty cm", "inf"):
        assert not length.match(text), text
    assert re.match(quantity_pattern("m", infinite=True), "inf")
    node = schema("mission", default_registry())["definitions"]["strict.estop_guard"]
    rng = node["anyOf"][1]["properties"]["range"]
    assert rng["default"] == 0.3
    # the upper bound is the one every length gets (waiterbt/core/params.py)
    assert rng["anyOf"][0] == {"type": "number", "exclusiveMinimum": 0.0, "maximum": 1000.0}
    assert "trigger when the range ahead is below this" in rng["description"]
    mode = node["anyOf"][1]["properties"]["mode"]
    assert mode["enum"] == ["restart", "resume", "abort"]


class Beep(Leaf):
    """Beep for a while (a plug-in leaf of the test)."""

    TYPE = "beep"
    PARAMS = (Param("pitch", "float", "Hz", 440.0, "tone", min=20.0),)

    def __init__(self, name: str, pitch: float = 440.0):
        super().__init__(name)

    def update(self) -> Status:
        return Status.SUCCESS


def test_plugin_nodes_appear_in_the_schema():
    registry = default_registry().with_leaves(Beep, origin="waiterbt-beep 0.1")
    validator = _validator(registry=registry)
    doc = {"mission": "m", "tree": {"sequence": ["beep", {"beep": {"pitch": "1 kHz"}}]}}
    assert not validator.is_valid(doc)  # not a unit waiterbt knows
    doc["tree"]["sequence"][1]["beep"]["pitch"] = "880 Hz"
    assert validator.is_valid(doc)
    doc["tree"]["sequence"][1]["beep"]["pitch"] = 880
    assert validator.is_valid(doc)
    doc["tree"]["sequence"][1]["beep"]["pitch"] = 10  # below the minimum
    assert not validator.is_valid(doc)
    assert not _validator().is_valid({"mission": "m", "tree": "beep"})


@pytest.mark.parametrize(
    ("kind", "paths"),
    [
        ("world", sorted((ROOT / "missions/worlds").glob("*.yaml"))),
        ("robot", sorted((ROOT / "robots").glob("*.yaml"))),
    ],
)
def test_world_and_robot_schemas_accept_the_shipped_files(kind, paths):
    validator = _validator(kind)
    assert paths
    for path in paths:
        assert [e.message for e in validator.iter_errors(_load(path))] == [], path.name


def test_world_and_robot_schemas_reject_unknown_keys_and_bad_values():
    world = _load(ROOT / "missions/worlds/ballroom.yaml")
    world["objects"].append({"sofa": {"at": [1, 1]}})
    assert not _validator("world").is_valid(world)
    robot = _load(ROOT / "robots/esther.yaml")
    robot["glass"]["fill"] = "8 s"
    assert not _validator("robot").is_valid(robot)


def test_schema_command_prints_the_mission_schema(capsys):
    assert main(["schema"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["$schema"] == "http://json-schema.org/draft-07/schema#"
    assert set(printed["properties"]) >= {"mission", "tree", "define", "include", "limits"}
    assert main(["schema", "--kind", "robot"]) == 0
    assert json.loads(capsys.readouterr().out)["title"] == "waiterbt robot profile"


LIBRARIES = sorted((ROOT / "missions/lib").glob("*.yaml")) + sorted(
    (ROOT / "tests/missions/good/lib").glob("*.yaml")
)


@pytest.mark.parametrize("path", [*SHIPPED, *LIBRARIES], ids=lambda p: p.name)
def test_every_shipped_mission_and_library_file_passes_the_committed_schema(path):
    committed = json.loads((ROOT / "docs/schema/mission.schema.json").read_text())
    assert LIBRARIES and main(["validate", str(path)]) == 0  # what validate accepts ...
    validator = jsonschema.Draft7Validator(committed)
    assert [e.message for e in validator.iter_errors(_load(path))] == []  # ... the schema too


def test_a_library_holds_definitions_only():
    validator = _validator()
    library = _load(ROOT / "missions/lib/legs.yaml")
    assert validator.is_valid(library)
    for extra in ({"tree": {"wait": {"seconds": 1}}}, {"limits": {"speed": 0.1}}):
        assert not validator.is_valid({**library, **extra}), extra
    assert not validator.is_valid({"description": "no definitions"})
    assert validator.is_valid({"include": "other.yaml"})


def _world_with_guest(**guest):
    world = _load(ROOT / "missions/worlds/ballroom.yaml")
    world["guests"] = [{"stand": {"at": [4.5, 8.95], **guest}}]
    return world


def test_inf_is_a_valid_quantity_only_where_the_parameter_declares_it():
    # as the loader: a guest's 'leave' may be inf (it stays), its 'arrive' may not
    world = _validator("world")
    assert world.is_valid(_world_with_guest(leave="inf"))
    assert world.is_valid(_world_with_guest(arrive="2 s", leave="inf"))
    assert not world.is_valid(_world_with_guest(arrive="inf"))
    # a finite-only node parameter: the range of an estop_guard
    mission = _validator()
    doc = {"mission": "m", "tree": {"estop_guard": {"range": "inf"}}}
    assert not mission.is_valid(doc)
    doc["tree"]["estop_guard"]["range"] = "30 cm"
    assert mission.is_valid(doc)
    # and the same for every float parameter of every node type, world object and profile
    import waiterbt.robot.profile as robot
    import waiterbt.world.model as model
    from waiterbt.interop.schema import value_schema

    params = [p for t in default_registry() for p in t.params]
    params += [p for ps in model.OBJECT_KINDS.values() for p in ps]
    params += [p for ps in model.GUEST_KINDS.values() for p in ps]
    params += [p for ps in robot._SECTIONS.values() for p in ps]
    floats = [p for p in params if p.kind == "float"]
    assert any(p.infinite for p in floats) and len(floats) > 50
    for p in floats:
        accepts = jsonschema.Draft7Validator(value_schema(p)).is_valid("inf")
        assert accepts == p.infinite, p.name


@pytest.mark.parametrize(
    "word", ["inf", ".inf", ".Inf", ".INF", "+.inf", "Inf", "INF", "infinity", "Infinity", "'.Inf'"]
)
def test_the_schema_takes_every_infinity_the_loader_takes(tmp_path, word):
    """YAML 1.1's infinity (``.inf``, ``.Inf``, ``.INF``: a float to a YAML reader) and the
    words the loader reads in any case (``inf``, ``infinity``, ``.inf`` as text), where
    the parameter may be infinite (a guest's ``leave``); nowhere else (its ``arrive``)."""
    from waiterbt.core.errors import InvalidFile
    from waiterbt.world.model import load_world

    validator = _validator("world")
    for key, loads in (("leave", True), ("arrive", False)):
        world = _world_with_guest(**{key: "__X__"})
        path = tmp_path / "w.yaml"
        path.write_text(yaml.safe_dump(world).replace("__X__", word))
        try:
            load_world(path)
            loaded = True
        except InvalidFile:
            loaded = False
        assert loaded is loads, (key, word)
        assert validator.is_valid(yaml.safe_load(path.read_text())) is loads, (key, word)
