"""A world or robot given in the mission's place (``waiterbt run --world``/``--robot``, a
sweep's ``--world``, ``run_mission(world=...)``) is the one the mission is checked and run
with: the mission's own file of that kind is not read, so a mission whose own world is broken
still runs in a world given for it, and its ``navigate`` places are checked against the world
it will run in, not against its own (docs/missions.md#files)."""

from __future__ import annotations

from pathlib import Path

import pytest

from waiterbt.api import run_mission
from waiterbt.cli import main
from waiterbt.core.errors import InvalidFile
from waiterbt.tools.sweep import plan_sweep

ROOT = Path(__file__).resolve().parent.parent.parent
COCKTAIL = (ROOT / "missions" / "cocktail.yaml").read_text(encoding="utf-8")
TABLES = ROOT / "missions" / "tables.yaml"


@pytest.fixture
def broken_world(tmp_path: Path) -> Path:
    """The cocktail mission naming a world file with a YAML syntax error."""
    (tmp_path / "broken.yaml").write_text("room: [1, 2\n", encoding="utf-8")
    text = COCKTAIL.replace("world: ballroom", "world: broken.yaml", 1)
    assert text != COCKTAIL
    path = tmp_path / "cocktail.yaml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture
def broken_robot(tmp_path: Path) -> Path:
    """The cocktail mission naming a robot file that is not there."""
    text = COCKTAIL.replace("world: ballroom", "world: ballroom\nrobot: gone.yaml", 1)
    path = tmp_path / "cocktail_robot.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_the_missions_own_broken_world_is_reported_when_no_world_is_given(broken_world, capsys):
    assert main(["run", str(broken_world), "--duration", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "broken.yaml:2:1: error: YAML syntax error" in err
    assert "Traceback" not in err


def test_a_given_world_runs_in_place_of_a_broken_own_one(broken_world, capsys, tmp_path):
    summary = tmp_path / "s.json"
    code = main(
        ["run", str(broken_world), "--world", "ballroom", "--duration", "2", "--quiet"]
        + ["--summary", str(summary)]
    )
    assert code == 0, capsys.readouterr().err
    assert summary.exists()


def test_a_given_robot_runs_in_place_of_a_missing_own_one(broken_robot, capsys):
    assert main(["run", str(broken_robot), "--duration", "1", "--quiet"]) == 2
    assert "gone.yaml" in capsys.readouterr().err
    code = main(["run", str(broken_robot), "--robot", "esther", "--duration", "1", "--quiet"])
    assert code == 0, capsys.readouterr().err


def test_navigate_places_are_checked_against_the_given_world(capsys):
    # tables.yaml navigates to the bar; the hallway has no bar. Checked against the mission's
    # own ballroom, this ran until navigate failed at run time
    code = main(["run", str(TABLES), "--world", "hallway", "--duration", "1", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert "tables.yaml:29:34: error: unknown place 'bar'" in err
    assert "hallway.yaml" in err


def test_a_sweep_checks_the_mission_in_each_world_given(broken_world):
    plan = plan_sweep(str(broken_world), [0, 1], ["ballroom"], duration_s=1.0)
    assert len(plan.jobs) == 2
    with pytest.raises(InvalidFile, match="unknown place 'bar'"):
        plan_sweep(str(TABLES), [0], ["ballroom", "hallway"], duration_s=1.0)


def test_the_api_takes_a_given_world_in_place_of_a_broken_own_one(broken_world):
    with pytest.raises(InvalidFile):
        run_mission(broken_world, duration=1.0)
    summary = run_mission(broken_world, world="ballroom", duration=1.0)
    assert summary.status == "completed"
