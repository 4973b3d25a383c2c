"""The public API in ``waiterbt``: loading from files and text, validating, running with
objects instead of paths, the typed summary, and a registry that reaches sweep workers."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

import waiterbt
from waiterbt import testing
from waiterbt.cli import main

ROOT = Path(__file__).resolve().parent.parent.parent
MISSIONS = ROOT / "missions"
RHOMBUS = MISSIONS / "rhombus.yaml"


def test_every_name_in_all_resolves_and_import_waiterbt_loads_nothing_else():
    for name in waiterbt.__all__:
        assert getattr(waiterbt, name) is not None
    code = (
        "import sys, waiterbt; "
        "print(sorted(m for m in sys.modules if m.startswith(('waiterbt', 'py_trees', 'numpy'))))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True
    ).stdout
    assert out.strip() == "['waiterbt', 'waiterbt.core', 'waiterbt.core.version']"


def test_the_guard_protocol_is_public_and_all_is_written_once():
    from waiterbt import api
    from waiterbt.bt import hold

    assert waiterbt.HoldState is hold.HoldState and waiterbt.MotionGrant is hold.MotionGrant
    assert {"HoldState", "MotionGrant"} <= set(waiterbt.__all__)
    # waiterbt.__all__ is derived from waiterbt.api.__all__, the one list
    assert waiterbt.__all__ == [*api.__all__, "__version__"]
    assert sorted(api.__all__) == api.__all__ and len(set(api.__all__)) == len(api.__all__)
    init = (ROOT / "waiterbt" / "__init__.py").read_text()
    assert '"HoldState"' not in init and '"run_mission"' not in init
    # each public name is documented in docs/api.md
    doc = (ROOT / "docs" / "api.md").read_text()
    assert [n for n in api.__all__ if not re.search(rf"\b{n}\b", doc)] == []
    with pytest.raises(AttributeError):
        waiterbt.no_such_name  # noqa: B018


def test_a_mission_loads_from_text_like_from_its_file():
    text = RHOMBUS.read_text()
    from_text = waiterbt.load_mission(text, base=MISSIONS)
    from_file = waiterbt.load_mission(RHOMBUS)
    assert from_text.source == "<string>"
    assert from_text.world_path == from_file.world_path

    def shape(mission):
        return [(n.type, dict(n.params), n.path) for n in mission.tree.walk()]

    assert shape(from_text) == shape(from_file)
    a = waiterbt.run_mission(from_text, duration=5).as_dict()
    b = waiterbt.run_mission(from_file, duration=5).as_dict()
    assert {k: v for k, v in a.items() if k != "wall_time_s"} == {
        k: v for k, v in b.items() if k != "wall_time_s"
    }


def test_text_paths_resolve_against_the_working_directory(tmp_path, monkeypatch):
    # the rhombus names its world by name; a path to it is relative to the working directory
    text = re.sub(r"(?m)^world: .*$", "world: worlds/open.yaml", RHOMBUS.read_text())
    monkeypatch.chdir(MISSIONS)
    assert waiterbt.load_mission(text).world_path == Path.cwd() / "worlds" / "open.yaml"
    monkeypatch.chdir(tmp_path)
    text = text.replace("world: worlds/open.yaml", "world: my_worlds/open.yaml")
    with pytest.raises(waiterbt.InvalidFile) as error:
        waiterbt.load_mission(text)
    line = text.splitlines().index("world: my_worlds/open.yaml") + 1
    message = str(error.value)
    assert message.startswith(f"<string>:{line}:8: error: world file 'my_worlds/open.yaml' not")
    assert message.endswith(f"a mission text's paths resolve against {tmp_path} (give base=)")


def test_text_or_path():
    assert waiterbt.is_mission_text("mission: m\ntree: wait\n")
    assert waiterbt.is_mission_text("mission: m")
    assert waiterbt.is_mission_text("  {mission: m, tree: {wait: {seconds: 1}}}")
    assert not waiterbt.is_mission_text("missions/rhombus.yaml")
    assert not waiterbt.is_mission_text(Path("mission:\nx"))
    mission = waiterbt.load_mission("{mission: m, tree: {wait: {seconds: 1}}}")
    assert mission.name == "m"


def test_errors_in_text_name_string():
    with pytest.raises(waiterbt.InvalidFile) as error:
        waiterbt.load_mission("mission: m\ntree:\n  wiat: {seconds: 1}\n")
    (diag,) = error.value.diagnostics
    assert (diag.mark.file, diag.mark.line, diag.mark.col) == ("<string>", 3, 3)
    assert "did you mean 'wait'?" in str(diag)


def test_base_is_for_text_only():
    with pytest.raises(waiterbt.UsageError, match="base= applies to mission text"):
        waiterbt.load_mission(RHOMBUS, base=MISSIONS)


def test_validate_returns_every_diagnostic():
    assert waiterbt.validate(RHOMBUS) == []
    diags = waiterbt.validate("mission: m\ntree:\n  sequence: [wait, {move: {by: 3}}]\n")
    assert [(d.mark.line, d.severity) for d in diags] == [(3, "error"), (3, "error")]
    assert all(d.mark.file == "<string>" for d in diags)


def test_run_mission_takes_objects_and_reports_a_typed_summary(tmp_path):
    mission = waiterbt.load_mission(RHOMBUS)
    world = waiterbt.load_world(MISSIONS / "worlds" / "open.yaml")
    robot = waiterbt.load_robot(None)
    summary_file = tmp_path / "s.json"
    s = waiterbt.run_mission(
        mission, world=world, robot=robot, seed=4, duration=10, summary=summary_file
    )
    assert isinstance(s, waiterbt.Summary)
    assert (s.status, s.exit_code, s.ok, s.seed, s.driver) == ("completed", 0, True, 4, "sim")
    assert s.as_dict() == json.loads(summary_file.read_text())
    assert s.sim_time_s == s.as_dict()["sim_time_s"] == s.ticks / 20  # tree ticks, then the stop
    assert s.ticks >= 200
    assert s.final_pose == tuple(s.as_dict()["final_pose"])
    # the first transition is the root starting; statuses use BT.CPP's names
    first = s.transitions[0]
    assert (first.t, first.uid, first.previous, first.status) == (0.0, 1, "IDLE", "RUNNING")
    by_path = waiterbt.run_mission(
        RHOMBUS, world=MISSIONS / "worlds" / "open.yaml", seed=4, duration=10
    )
    same = {k: v for k, v in s.as_dict().items() if k != "wall_time_s"}
    assert same == {k: v for k, v in by_path.as_dict().items() if k != "wall_time_s"}


def test_an_open_driver_is_reported_by_its_name_and_closed():
    driver = testing.ScriptedDriver()
    s = waiterbt.run_mission(RHOMBUS, driver=driver, duration=2)
    assert s.driver == "scripted"
    assert driver.closed and driver.commands[-1] == (0.0, 0.0)
    assert s.true_final_pose is None  # no ground truth without a simulator

    class Unnamed(testing.FixedDriver):
        name = waiterbt.Driver.name

    assert waiterbt.run_mission(RHOMBUS, driver=Unnamed(), duration=1).driver == "Unnamed"


def test_an_unknown_driver_name_is_a_usage_error():
    with pytest.raises(waiterbt.UsageError, match="unknown driver 'nope'"):
        waiterbt.run_mission(RHOMBUS, driver="nope", duration=1)


def test_a_failing_tree_has_exit_code_1():
    registry = waiterbt.default_registry().with_leaves(testing.Fail)
    mission = waiterbt.load_mission("mission: f\ntree: fail\n", registry=registry)
    s = waiterbt.run_mission(mission)
    assert (s.status, s.exit_code, s.ok) == ("failure", 1, False)


def test_a_registry_passed_to_load_mission_reaches_the_sweep_workers(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(
        "mission: m\ntree:\n  sequence: [{succeed: {running: 7}}, wait: {seconds: 1}]\n"
    )
    with pytest.raises(waiterbt.InvalidFile, match="unknown node type 'succeed'"):
        waiterbt.load_mission(path)
    registry = waiterbt.default_registry().with_leaves(testing.Succeed)
    mission = waiterbt.load_mission(path, registry=registry)
    assert mission.registry is registry
    result = waiterbt.sweep(mission, 2, workers=2)
    assert sorted(r.seed for r in result.records) == [0, 1]
    # 7 RUNNING ticks, SUCCESS on the 8th (t = 0.35 s), where the wait starts; it ends 1 s
    # (20 ticks) later, on the 28th tick; the robot never moved, so no stop ticks follow
    assert [r.summary["status"] for r in result.records] == ["success", "success"]
    assert {r.summary["ticks"] for r in result.records} == {28}


def test_a_sweep_needs_a_file():
    with pytest.raises(waiterbt.UsageError, match="needs a mission file"):
        waiterbt.sweep(waiterbt.load_mission(RHOMBUS.read_text(), base=MISSIONS), 2)


def test_cli_and_api_summaries_agree(tmp_path, capsys):
    out = tmp_path / "s.json"
    assert main(["run", str(RHOMBUS), "--duration", "5", "--summary", str(out), "--quiet"]) == 0
    api = waiterbt.run_mission(RHOMBUS, duration=5).as_dict()
    cli = json.loads(out.read_text())
    assert {k: v for k, v in api.items() if k != "wall_time_s"} == {
        k: v for k, v in cli.items() if k != "wall_time_s"
    }


def test_a_driver_of_something_real_always_ticks_on_the_wall_clock():
    s = waiterbt.run_mission(
        "mission: r\ntree: {wait: {seconds: 10}}\n", driver=testing.StillRobot(), duration=0.2
    )
    assert s.tick_jitter_s is not None and s.ticks == 4  # realtime runs measure lateness
    fast = waiterbt.run_mission("mission: r\ntree: {wait: {seconds: 10}}\n", duration=0.2)
    assert fast.tick_jitter_s is None


def test_run_mission_takes_recorders():
    log = testing.TickLog()
    s = waiterbt.run_mission(RHOMBUS, duration=2, recorders=[log])
    assert (log.opened, log.status) == ("rhombus", s.status)
    assert len(log.ticks) == s.ticks and log.ticks[0].t == 0.0
    assert log.ticks[-1].node == "stop"  # the closing stop's ticks are recorded too
    assert log.transitions == list(s.transitions) != []


def test_run_mission_takes_a_hold_limit():
    # the fixed driver never moves: a move makes no progress, held after the hold limit
    moving = "mission: m\ntree: {move: {to: [1.0, 0.0]}}\n"
    s = waiterbt.run_mission(moving, driver=testing.FixedDriver(), hold_limit=2.0)
    assert s.status == "held" and s.data["end"]["t_s"] == pytest.approx(2.0, abs=0.06)
    assert "no progress for 2 s" in s.data["end"]["reason"]


def test_run_mission_takes_a_speed():
    s = waiterbt.run_mission(RHOMBUS, duration=1, speed=10.0)
    assert s.tick_jitter_s is not None  # paced on the wall clock ...
    assert s.wall_time_s >= 0.1  # ... ten times as fast as life
    assert s.wall_time_s < s.sim_time_s / 2  # not as slow as life (speed 1: about sim_time_s)
    with pytest.raises(waiterbt.UsageError, match="speed"):
        waiterbt.run_mission(RHOMBUS, duration=1, speed=0.0)
