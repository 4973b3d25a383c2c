"""Every file kind validates (missions, worlds, robots, libraries), a mission's world is checked
at its own path, and no input -- a file or an option -- gives a traceback."""

from __future__ import annotations

import pytest

from tests.conftest import MISSIONS, ROOT
from waiterbt.cli import main

WORLDS = sorted((MISSIONS / "worlds").glob("*.yaml"))
ROBOTS = sorted((ROOT / "robots").glob("*.yaml"))


@pytest.mark.parametrize("path", WORLDS + ROBOTS, ids=lambda p: p.name)
def test_every_shipped_world_and_robot_validates_ok(path, capsys):
    assert main(["validate", str(path)]) == 0
    out, err = capsys.readouterr()
    kind = "robot" if path.parent.name == "robots" else "world"
    assert out == f"{path}: ok ({kind})\n" and err == ""


def test_a_world_with_a_block_robot_section_validates_as_a_world(tmp_path, capsys):
    path = tmp_path / "w.yaml"
    path.write_text("room: {width: 4, height: 4}\nrobot:\n  start: [1, 1]\n")
    assert main(["validate", str(path)]) == 0
    assert capsys.readouterr().out == f"{path}: ok (world)\n"


def test_an_include_only_library_validates_as_a_library(capsys):
    path = MISSIONS / "lib" / "legs.yaml"
    assert main(["validate", str(path)]) == 0
    assert capsys.readouterr().out == f"{path}: ok (library)\n"


def test_a_library_with_a_mission_key_is_not_a_library(tmp_path, capsys):
    path = tmp_path / "lib.yaml"
    path.write_text("define:\n  x: {tree: dock}\nlimits: {speed: 0.1}\n")
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:3:1: error: 'limits' does not belong in an include-only library" in err


OUTSIDE = """\
world: small
room: {width: 6.0, height: 5.0}
robot: {start: [1.0, 2.5]}
objects:
  - table: {name: far, at: [9, 2.5], radius: 0.5}
  - table: {name: a, at: [3, 2.5], radius: 0.5}
  - table: {name: b, at: [3.6, 2.5], radius: 0.5}
"""


def test_world_layout_errors_are_located(tmp_path, capsys):
    world = tmp_path / "world.yaml"
    world.write_text(OUTSIDE)
    assert main(["validate", str(world)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [
        f"{world}:5:28: error: table 'far' is outside the room; "
        "the room spans x 0..6 m and y 0..5 m",
        f"{world}:7:26: error: table 'b' overlaps table 'a'; move one of them, or make it smaller",
    ]


def test_a_mission_naming_a_broken_world_fails_at_the_world_files_line(tmp_path, capsys):
    world = tmp_path / "world.yaml"
    world.write_text(OUTSIDE)
    mission = tmp_path / "mission.yaml"
    mission.write_text("mission: m\nworld: world.yaml\ntree: dock\n")
    assert main(["validate", str(mission)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert f"{world}:5:28: error: table 'far' is outside the room" in err
    # and the run refuses it the same way, before any tick
    assert main(["run", str(mission), "--quiet"]) == 2
    assert f"{world}:5:28: error:" in capsys.readouterr().err


def test_a_start_inside_furniture_and_a_start_too_close_for_the_robot(tmp_path, capsys):
    inside = tmp_path / "inside.yaml"
    inside.write_text(
        "world: w\nroom: {width: 6, height: 5}\nrobot: {start: [3, 2.5]}\n"
        "objects:\n  - table: {at: [3.1, 2.5], radius: 0.5}\n"
    )
    close = tmp_path / "close.yaml"
    close.write_text(
        "world: w\nroom: {width: 6, height: 5}\nrobot: {start: [3, 2.5]}\n"
        "objects:\n  - table: {at: [3.6, 2.5], radius: 0.5}\n"
    )
    assert main(["validate", str(inside), str(close)]) == 2
    err = capsys.readouterr().err
    assert f"{inside}:3:16: error: the robot's start (3, 2.5) is inside a table at (3.1" in err
    assert f"{close}:3:16: error: the robot (radius 0.25 m) at (3, 2.5) overlaps" in err


@pytest.mark.parametrize(
    ("path", "what"),
    [
        (MISSIONS / "worlds" / "ballroom.yaml", "is a world file, not a mission"),
        (ROOT / "robots" / "esther.yaml", "is a robot profile, not a mission"),
        (MISSIONS / "lib" / "legs.yaml", "is a library, not a mission"),
    ],
    ids=["world", "robot", "library"],
)
def test_running_a_file_that_is_not_a_mission_says_what_it_is(path, what, capsys):
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith(f"waiterbt run: error: {path} {what}; ")


@pytest.mark.parametrize(
    ("text", "where", "fragment"),
    [
        ("mission: x\x00\ntree: dock\n", "1:11", "character U+0000 (a NUL byte) is not allowed"),
        ("mission: x\ntree: dock\x07\n", "2:11", "U+0007 (a control character)"),
        ("mission: x\u202e\ntree: dock\n", "1:11", "U+202E (a bidirectional text control)"),
        ("mission: x\ntree:\n\tdock: {}\n", "3:1", "; indent with spaces, not tabs"),
        (
            "mission: x\ntree:\n  estop_guard: {range: 10 km/h}\n",
            "3:24",
            "unknown unit 'km/h'; accepted units of length: m, cm, mm",
        ),
    ],
    ids=["nul", "bell", "bidi", "tab", "unit"],
)
def test_bad_characters_and_units_are_located_errors(tmp_path, capsys, text, where, fragment):
    path = tmp_path / "m.yaml"
    path.write_text(text, encoding="utf-8")
    for command in (["validate", str(path)], ["run", str(path), "--quiet"]):
        assert main(command) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"{path}:{where}: error: ") and fragment in err, err
        assert "Traceback" not in err


def test_an_empty_wheels_section_keeps_the_defaults(tmp_path, capsys):
    robot = tmp_path / "robot.yaml"
    robot.write_text("robot: r\nwheels:\nir:\n")
    assert main(["validate", str(robot)]) == 0
    assert capsys.readouterr().out == f"{robot}: ok (robot)\n"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "M", "--seed", "-1"], "argument --seed: a seed must be from 0 to 2^64 - 1"),
        (["run", "M", "--seed", "x"], "argument --seed: a seed must be a whole number"),
        (["run", "M", "--duration", "5 parsecs"], "unknown unit 'parsecs'; accepted units of"),
        (["run", "M", "--duration", "-3"], "argument --duration: a time must be > 0 s"),
        (["run", "M", "--hold-limit", "3 m"], "a time is length (m) but must be time (s)"),
        (["sweep", "M", "--seeds", "3", "--workers", "0"], "--workers: must be at least 1"),
        (["sweep", "M", "--seeds", "3", "--duration", "nan"], "--duration: a time must be"),
        (["tune", "M", "--margin", "7"], "--margin: a fraction must be <= 1"),
        (["tune", "M", "--seed", "1e3"], "--seed: a seed must be a whole number"),
        (["probe", "ir", "--baud", "-9600"], "--baud: must be at least 1"),
        (["--log-level", "loud", "nodes"], "argument --log-level: invalid choice"),
    ],
)
def test_bad_option_values_are_one_usage_line(argv, message, capsys):
    argv = [str(MISSIONS / "hallway.yaml") if a == "M" else a for a in argv]
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_duration_takes_the_quantities_the_yaml_does(tmp_path):
    summary = tmp_path / "s.json"
    code = main(["run", str(MISSIONS / "hallway.yaml"), "--duration", "0.05 min", "--quiet",
                 "--summary", str(summary)])  # fmt: skip
    import json

    s = json.loads(summary.read_text())
    assert code == 0 and s["status"] == "completed" and s["ticks"] == 60


def test_log_level_shows_the_waiterbt_logger_on_stderr(capsys):
    import logging

    assert main(["--log-level", "info", "nodes"]) == 0
    logging.getLogger("waiterbt").info("a message for the test")
    err = capsys.readouterr().err
    assert "waiterbt: INFO: a message for the test" in err
    assert main(["--log-level", "error", "nodes"]) == 0
    logging.getLogger("waiterbt").warning("hidden")
    assert "hidden" not in capsys.readouterr().err


def test_a_mission_reports_errors_of_its_include_and_robot_at_their_own_paths(tmp_path, capsys):
    (tmp_path / "lib.yaml").write_text("define:\n  leg:\n    params: {dx: {unit: parsec}}\n"
                                       "    tree: {move: {by: [$dx, 0]}}\n")  # fmt: skip
    (tmp_path / "robot.yaml").write_text("robot: r\nradius: 3 s\n")
    mission = tmp_path / "m.yaml"
    mission.write_text("mission: m\nrobot: robot.yaml\ninclude: lib.yaml\ntree: dock\n")
    assert main(["validate", str(mission)]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'lib.yaml'}:3:25: error: " in err
    assert f"{tmp_path / 'robot.yaml'}:2:9: error: 'radius' is time (s)" in err
