"""Shipped worlds and robot profiles are named by name from anywhere; a path is only a path.

A mission copied to a folder without ``worlds/`` used to run the shipped ballroom in silence
when it said ``world: worlds/ballroom.yaml``; now that is an error at the value, whose hint
names the shipped file (``world: ballroom``), and a shipped file is asked for by its name.
"""

import subprocess
import sys
from pathlib import Path

import pytest

import waiterbt
from waiterbt.core.errors import InvalidFile, UsageError
from waiterbt.core.shipped import DATA, is_name, locate, resolve_option, shipped_name

ROOT = Path(__file__).resolve().parents[2]
WAIT = "tree:\n  wait: {seconds: 1}\n"
ONE_LINER = (
    "import waiterbt; s = waiterbt.run_mission(waiterbt.load_mission("
    "open({path!r}).read()), duration=20); print(s.status)"
)


def _cli(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "waiterbt", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_the_repository_links_are_the_packaged_files():
    assert (ROOT / "missions" / "worlds").resolve() == DATA / "worlds"
    assert (ROOT / "robots").resolve() == DATA / "robots"
    assert {p.name for p in (DATA / "worlds").glob("*.yaml")} >= {"ballroom.yaml", "open.yaml"}


@pytest.mark.parametrize("cwd", ["repo", "elsewhere"])
def test_the_rhombus_one_liner_runs_from_the_root_and_from_anywhere(cwd, tmp_path):
    where = ROOT if cwd == "repo" else tmp_path
    path = "missions/rhombus.yaml" if cwd == "repo" else str(ROOT / "missions" / "rhombus.yaml")
    out = subprocess.run(
        [sys.executable, "-c", ONE_LINER.format(path=path)],
        cwd=where,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "completed"


@pytest.mark.parametrize(
    ("key", "name", "folder"),
    [("world", "open", "worlds"), ("map", "ballroom", "worlds"), ("robot", "esther", "robots")],
)
def test_a_mission_text_anywhere_names_a_shipped_file_by_its_name(key, name, folder, tmp_path):
    mission = waiterbt.load_mission(f"mission: m\n{key}: {name}\n{WAIT}", base=tmp_path)
    assert getattr(mission, f"{key}_path") == DATA / folder / f"{name}.yaml"


def test_a_mission_naming_a_shipped_world_runs_in_it(tmp_path):
    mission = waiterbt.load_mission(
        "mission: m\nworld: open\ntree:\n  move: {by: [0.1, 0]}\n", base=tmp_path
    )
    assert waiterbt.run_mission(mission).status == "success"


@pytest.mark.parametrize(
    ("key", "value", "hint"),
    [
        ("world", "worlds/ballroom.yaml", "the shipped ballroom is 'world: ballroom'"),
        ("map", "worlds/open.yaml", "the shipped open is 'map: open'"),
        ("robot", "robots/esther.yaml", "the shipped esther is 'robot: esther'"),
        ("robot", "../robots/esther_tray.yaml", "the shipped esther_tray is 'robot: esther_tray'"),
    ],
)
def test_a_path_that_is_not_there_is_an_error_not_the_shipped_file(key, value, hint, tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(f"mission: m\n{key}: {value}\n{WAIT}")
    with pytest.raises(InvalidFile) as err:
        waiterbt.load_mission(path)
    (diag,) = err.value.diagnostics
    where = tmp_path.as_posix() + "/"
    assert str(diag) == (
        f"{path}:2:{len(key) + 3}: error: {key} file '{value}' not found (relative to {where}); "
        + hint
    )


def test_a_path_the_system_refuses_is_a_located_error_not_a_traceback(tmp_path):
    # found by the fuzz: a world value of 300 characters (a comment glued to it, no space
    # before the '#') made stat() raise "File name too long" out of validate
    long = "x" * 300 + "# a world"
    for value, message in (
        (long, f"no shipped world named '{long[:57]}...'"),
        (f"./{long}", f"world file './{long[:55]}...' cannot be opened: File name too long"),
    ):
        (tmp_path / "m.yaml").write_text(f"mission: m\nworld: {value}\n{WAIT}")
        done = _cli("validate", "m.yaml", cwd=tmp_path)
        assert done.returncode == 2, done.stderr
        (line,) = done.stderr.splitlines()
        assert line.startswith(f"m.yaml:2:8: error: {message}")


def test_the_issue_a_copied_mission_without_its_worlds_folder_does_not_validate(tmp_path):
    # the cocktail mission as it was written before names, alone in a folder
    text = (ROOT / "missions" / "cocktail.yaml").read_text()
    text = text.replace("\nworld: ballroom ", "\nworld: worlds/ballroom.yaml ")
    assert "world: worlds/ballroom.yaml" in text
    (tmp_path / "cocktail.yaml").write_text(text)
    line = text.splitlines().index(next(s for s in text.splitlines() if s.startswith("world:")))
    done = _cli("validate", "cocktail.yaml", cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.splitlines() == [
        f"cocktail.yaml:{line + 1}:8: error: world file 'worlds/ballroom.yaml' not found "
        "(relative to ./); the shipped ballroom is 'world: ballroom'"
    ]
    assert "Traceback" not in done.stderr


def test_a_file_beside_the_mission_is_named_by_its_path(tmp_path):
    (tmp_path / "worlds").mkdir()
    mine = tmp_path / "worlds" / "open.yaml"
    mine.write_text((DATA / "worlds" / "open.yaml").read_text())
    (tmp_path / "m.yaml").write_text(f"mission: m\nworld: worlds/open.yaml\n{WAIT}")
    assert waiterbt.load_mission(tmp_path / "m.yaml").world_path == mine


def test_a_name_is_never_a_file_beside_the_mission(tmp_path):
    (tmp_path / "hall").write_text((DATA / "worlds" / "open.yaml").read_text())
    (tmp_path / "m.yaml").write_text(f"mission: m\nworld: hall\n{WAIT}")
    with pytest.raises(InvalidFile) as err:
        waiterbt.load_mission(tmp_path / "m.yaml")
    assert str(err.value.diagnostics[0]).endswith(
        "error: no shipped world named 'hall'; a name means a shipped world; "
        f"for the file in {tmp_path.as_posix()}/ write 'world: ./hall'"
    )


@pytest.mark.parametrize(
    ("key", "value", "hint"),
    [
        ("world", "balroom", "did you mean 'ballroom'?"),
        ("robot", "ester", "did you mean 'esther'?"),
        ("world", "kitchen", "the shipped worlds are ballroom, ballroom_empty,"),
    ],
)
def test_an_unknown_name_says_which_names_there_are(key, value, hint, tmp_path):
    with pytest.raises(InvalidFile) as err:
        waiterbt.load_mission(f"mission: m\n{key}: {value}\n{WAIT}", base=tmp_path)
    text = str(err.value.diagnostics[0])
    assert text.startswith(f"<string>:2:{len(key) + 3}: error: no shipped {key} named '{value}'; ")
    assert hint in text


@pytest.mark.parametrize(
    ("value", "name"),
    [
        ("ballroom", True),
        ("hallway_1.8", True),
        ("esther_tray", True),
        ("worlds/ballroom.yaml", False),
        ("ballroom.yaml", False),
        ("./ballroom", False),
        ("..", False),
        ("", False),
        ("C:\\worlds\\x", False),
    ],
)
def test_a_name_has_no_slash_and_no_yaml_ending(value, name):
    assert is_name(value) is name


def test_a_shipped_file_is_known_by_its_name_through_the_repository_links():
    assert shipped_name("world", ROOT / "missions" / "worlds" / "ballroom.yaml") == "ballroom"
    assert shipped_name("robot", ROOT / "robots" / "esther_tray.yaml") == "esther_tray"
    assert shipped_name("world", ROOT / "robots" / "esther.yaml") is None
    assert shipped_name("world", ROOT / "missions" / "cocktail.yaml") is None


def test_locate_resolves_a_path_against_the_folder_it_is_given(tmp_path):
    (tmp_path / "w.yaml").write_text("room: {width: 2, height: 2}\n")
    assert locate("world", "w.yaml", tmp_path).path == tmp_path / "w.yaml"
    assert locate("world", "w.yaml", tmp_path / "sub").path is None


def test_options_take_names_and_paths_from_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert resolve_option("world", "hallway_1.8", "--world") == DATA / "worlds/hallway_1.8.yaml"
    with pytest.raises(UsageError) as err:
        resolve_option("world", "worlds/hallway_1.8.yaml", "--world")
    assert str(err.value) == (
        "--world: world file 'worlds/hallway_1.8.yaml' not found (relative to the working "
        "directory); the shipped hallway_1.8 is 'world: hallway_1.8'"
    )


def test_run_takes_a_shipped_world_and_robot_by_name(tmp_path):
    mission = ROOT / "missions" / "rhombus.yaml"
    done = _cli(
        "run", str(mission), "--world", "open", "--robot", "esther", "--duration", "2",
        "--quiet", cwd=tmp_path,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    missing = _cli("run", str(mission), "--world", "worlds/open.yaml", "--quiet", cwd=tmp_path)
    assert missing.returncode == 2
    assert missing.stderr.splitlines() == [
        "waiterbt run: error: --world: world file 'worlds/open.yaml' not found (relative to the "
        "working directory); the shipped open is 'world: open'"
    ]


def test_load_world_takes_a_shipped_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert waiterbt.load_world("open").source == str(DATA / "worlds" / "open.yaml")
    with pytest.raises(UsageError, match="no shipped world named 'opn'; did you mean 'open'"):
        waiterbt.load_world("opn")
