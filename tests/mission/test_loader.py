from pathlib import Path

import pytest

from waiterbt.core.errors import InvalidFile
from waiterbt.mission import load_mission
from waiterbt.motion.limits import Limits

GOOD = Path(__file__).resolve().parent.parent / "missions" / "good"


def write(tmp_path, text, name="m.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_defaults_of_every_top_level_field(tmp_path):
    m = load_mission(write(tmp_path, "mission: bare\ntree: dock\n"))
    assert m.name == "bare" and m.description == ""
    assert m.tick_hz == 20.0 and m.tick_s == pytest.approx(0.05)
    assert m.duration_s is None
    assert m.limits == Limits(0.1, 0.1, 0.1)
    assert m.emergency == Limits(0.1, 1.0, 5.0)
    assert (m.profile, m.planar, m.seed) == ("optimal", "synchronized", 0)
    assert (m.seed_profile.step, m.seed_profile.accel_period_s) == (0.001, 0.05)
    assert m.seed_profile.decel_period_s == 0.5
    assert m.robot_path is None and m.world_path is None
    assert m.tree.type == "dock" and m.tree.name == "Dock" and m.tree.path == "tree"
    assert m.warnings == ()


def test_units_convert_to_si(tmp_path):
    m = load_mission(
        write(
            tmp_path,
            "mission: units\nduration: 2 min\nlimits: {speed: 20 cm/s, accel: 0.5, jerk: 2}\n"
            "tree:\n  sequence:\n    - cruise: {dock_range: 90 cm, speed: 15 cm/s}\n"
            "    - move: {by: [50 cm, -1]}\n",
        )
    )
    assert m.duration_s == 120.0
    assert m.limits.speed == pytest.approx(0.2)
    cruise, move = m.tree.children
    assert cruise.params["dock_range"] == pytest.approx(0.9)
    assert cruise.params["speed"] == pytest.approx(0.15)
    assert cruise.params["dock_radius"] == 0.2  # default
    assert move.params["by"] == pytest.approx((0.5, -1.0))
    assert move.params["to"] is None


def test_robot_and_world_paths_are_relative_to_the_mission(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "r.yaml").write_text("robot: tiny\nmax_speed: 0.05\n")
    (tmp_path / "w.yaml").write_text("robot: {start: [1, 1]}\n")  # read with the mission
    m = load_mission(
        write(tmp_path, "mission: paths\nrobot: robots/r.yaml\nworld: w.yaml\ntree: dock\n")
    )
    assert m.robot_path == tmp_path / "robots" / "r.yaml"
    assert m.world_path == tmp_path / "w.yaml"
    # the profile's max speed (0.05 m/s) is below the mission's 0.1 m/s
    assert [w.message for w in m.warnings] == [
        "limits.speed 0.1 m/s is above the robot's max speed 0.05 m/s (tiny)"
    ]


def test_robot_profile_errors_are_reported_in_the_profile(tmp_path):
    (tmp_path / "r.yaml").write_text("robot: tiny\nmax_speed: -1\n")
    with pytest.raises(InvalidFile) as err:
        load_mission(write(tmp_path, "mission: paths\nrobot: r.yaml\ntree: dock\n"))
    assert [str(d.mark) for d in err.value.diagnostics] == [f"{tmp_path / 'r.yaml'}:2:12"]


def test_marks_of_top_level_values(tmp_path):
    m = load_mission(write(tmp_path, "mission: marks\nseed: 3\ntree: dock\n"))
    assert (m.mark("seed").line, m.mark("seed").col) == (2, 7)
    assert m.tree.mark.line == 3


def test_subtree_parameters_substitute_with_units(tmp_path):
    m = load_mission(GOOD / "rhombus.yaml")
    legs = m.tree.children
    assert [leg.name for leg in legs][:2] == ["leg 1.03, 1.03", "leg 1.03, -1.03"]
    assert legs[2].children[0].params["by"] == pytest.approx((-1.03, -1.03))  # "-103 cm"
    assert legs[3].children[1].params["seconds"] == 0.0
    assert legs[0].children[1].via == ("leg", "settle")
    assert legs[0].children[1].name == "Settle #1"


def test_null_default_leaves_the_targets_default():
    m = load_mission(GOOD / "every_construct.yaml")
    first, second = m.tree.children[0], m.tree.children[1]
    accelerate = [n for n in first.walk() if n.type == "accelerate"][0]
    assert accelerate.params["speed"] == pytest.approx(0.15)
    assert second.name == "Slow patrol"
    accelerate = [n for n in second.walk() if n.type == "accelerate"][0]
    assert accelerate.params["speed"] is None


def test_unused_local_subtree_is_a_warning(tmp_path):
    text = "mission: spare\ndefine:\n  spare: {tree: dock}\ntree: serve\n"
    m = load_mission(write(tmp_path, text))
    assert [(w.mark.line, w.message) for w in m.warnings] == [
        (3, "subtree 'spare' is defined but never used")
    ]


def test_default_names_are_numbered_only_when_repeated(tmp_path):
    m = load_mission(write(tmp_path, "mission: n\ntree: {sequence: [dock, serve, dock]}\n"))
    assert [c.name for c in m.tree.children] == ["Dock #1", "Serve", "Dock #2"]
    assert [c.path for c in m.tree.children] == ["tree.0", "tree.1", "tree.2"]
