"""waiterbt tune: the search, writing the limits into a mission, and ``limits: {jerk: slosh}``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from waiterbt.core.errors import InvalidFile
from waiterbt.mission import load_mission
from waiterbt.motion.slosh import Glass, slosh_jerk
from waiterbt.robot.profile import DEFAULT
from waiterbt.tools.tune import grids, rebase_paths, trial, tune, write_limits

SHORT = """\
# a short route for the tests
mission: short
limits: {speed: 0.3, accel: 0.1, jerk: 0.1}  # gentle
tree:
  sequence:
    - move: {by: [0.4, 0.0]}
    - move: {by: [0.0, 0.3]}
"""


def write(tmp_path: Path, text: str, name: str = "short.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_search_keeps_the_slosh_under_the_margin_and_is_not_slower(tmp_path):
    mission = load_mission(write(tmp_path, SHORT))
    glass = Glass(radius_m=0.045)
    result = tune(mission, glass, margin=0.3, accels=[0.1, 0.4, 1.5], jerks=[0.3, 3.0, 30.0])
    assert result.best is not None and result.ends
    assert result.best.time_s <= result.start.time_s
    assert result.saved_s > 0  # the start is far from the fastest safe limits
    again = trial(mission, result.best.limits, glass, 60.0)
    assert again.status == "success"
    assert again.slosh_peak_ratio < 0.3
    assert again.time_s == result.best.time_s
    # something on the grid broke the margin, so the margin did constrain the search
    assert any(t.slosh_peak_ratio >= 0.3 for t in result.trials)


def test_no_candidate_under_an_impossible_margin(tmp_path):
    mission = load_mission(write(tmp_path, SHORT))
    result = tune(mission, margin=1e-4, accels=[0.5], jerks=[1.0])
    assert result.best is None


def test_write_changes_only_the_limits_values():
    out = write_limits(SHORT, 0.75, 2.5)
    assert out.replace("accel: 0.75, jerk: 2.5", "accel: 0.1, jerk: 0.1") == SHORT


def test_write_block_style_and_missing_keys():
    text = "mission: m\nlimits:\n  speed: 0.2   # top\n  jerk: slosh\ntree:\n  wait: {}\n"
    out = write_limits(text, 0.5, 1.25)
    assert out == "mission: m\nlimits:\n  accel: 0.5\n  speed: 0.2   # top\n  jerk: 1.25\n" + (
        "tree:\n  wait: {}\n"
    )
    flow = write_limits("mission: m\nlimits: {speed: 0.2}\ntree: x\n", 0.5, 1.0)
    assert flow == "mission: m\nlimits: {speed: 0.2, accel: 0.5, jerk: 1}\ntree: x\n"
    absent = write_limits("# c\nmission: m\ntree: x\n", 0.5, 1.0)
    assert absent == "# c\nmission: m\nlimits: {accel: 0.5, jerk: 1}\ntree: x\n"


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "waiterbt", "tune", *args], capture_output=True, text=True
    )


def test_cli_write_produces_a_valid_file_differing_only_in_limits(tmp_path):
    src = write(tmp_path, SHORT)
    done = run_cli(str(src), "--write", "--margin", "0.4")
    assert done.returncode == 0, done.stderr
    assert "saved" in done.stdout
    out = tmp_path / "short.tuned.yaml"
    tuned = load_mission(out)
    old, new = SHORT.splitlines(), out.read_text().splitlines()
    assert len(old) == len(new)
    assert [i for i, (a, b) in enumerate(zip(old, new)) if a != b] == [2]
    assert new[2].startswith("limits: {speed: 0.3, accel: ") and new[2].endswith("  # gentle")
    assert (tuned.limits.accel, tuned.limits.jerk) != (0.1, 0.1)
    assert src.read_text() == SHORT
    # the tuned file validates clean: no warning, the emergency stop no softer than the limits
    check = run_cli_validate(out)
    assert check.returncode == 0 and check.stderr == "", check.stderr
    em = tuned.emergency
    assert em.accel >= tuned.limits.accel and em.jerk >= tuned.limits.jerk


def run_cli_validate(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "waiterbt", "validate", str(path)], capture_output=True, text=True
    )


def test_write_raises_the_emergency_limits_in_every_style():
    flow = write_limits("mission: m\nlimits: {speed: 0.2}\ntree: x\n", 2.0, 9.0, (2.0, 9.0))
    assert flow == (
        "mission: m\nlimits: {speed: 0.2, accel: 2, jerk: 9, emergency: {accel: 2, jerk: 9}}\n"
        "tree: x\n"
    )
    nested = "mission: m\nlimits:\n  accel: 0.1\n  emergency: {accel: 1.0}\ntree: x\n"
    assert write_limits(nested, 2.0, 9.0, (2.0, 9.0)) == (
        "mission: m\nlimits:\n  jerk: 9\n  accel: 2\n  emergency: {accel: 2, jerk: 9}\ntree: x\n"
    )
    absent = write_limits("mission: m\ntree: x\n", 2.0, 9.0, (2.0, 9.0))
    assert (
        absent
        == "mission: m\nlimits: {accel: 2, jerk: 9, emergency: {accel: 2, jerk: 9}}\ntree: x\n"
    )


def test_rebase_paths_names_the_same_files_from_another_folder(tmp_path):
    src = tmp_path / "missions"
    (src / "worlds").mkdir(parents=True)
    (src / "worlds" / "hall.yaml").write_text("room: {width: 4, height: 3}\n")
    (src / "parts.yaml").write_text("define: {}\n")
    text = (
        "mission: m  # keep\nrobot: esther\nworld: worlds/hall.yaml\n"
        "include: [parts.yaml]\ntree: x\n"
    )
    out = rebase_paths(text, src, tmp_path / "tuned")
    assert out == (
        'mission: m  # keep\nrobot: esther\nworld: "../missions/worlds/hall.yaml"\n'
        'include: ["../missions/parts.yaml"]\ntree: x\n'
    )  # a shipped name (esther) is no file next to the mission: left alone
    assert rebase_paths(text, src, src) == text


def test_rebase_paths_leaves_a_shipped_name_alone_even_beside_a_file_of_that_name(tmp_path):
    # a name (world: ballroom) is the shipped world from anywhere, never the file 'ballroom'
    src = tmp_path / "missions"
    src.mkdir()
    (src / "ballroom").write_text("room: {width: 4, height: 3}\n")
    text = "mission: m\nworld: ballroom\nmap: ./ballroom\ntree: x\n"
    assert rebase_paths(text, src, tmp_path / "tuned") == (
        'mission: m\nworld: ballroom\nmap: "../missions/ballroom"\ntree: x\n'
    )


def test_cli_write_elsewhere_keeps_the_missions_files(tmp_path):
    # --write to another folder: the world the mission names relative to itself is named
    # relative to the new file, which validates and runs in the same world
    src = tmp_path / "missions"
    (src / "worlds").mkdir(parents=True)
    (src / "worlds" / "hall.yaml").write_text(
        "room: {width: 4, height: 3}\nrobot: {start: [1, 1]}\n"
    )
    mission = write(src, SHORT.replace("tree:", "world: worlds/hall.yaml\ntree:"))
    out = tmp_path / "elsewhere" / "tuned.yaml"
    out.parent.mkdir()
    done = run_cli(str(mission), "--write", str(out))
    assert done.returncode == 0, done.stderr
    assert 'world: "../missions/worlds/hall.yaml"' in out.read_text()
    assert load_mission(out).world_path.resolve() == (src / "worlds" / "hall.yaml").resolve()


def test_cli_refuses_to_overwrite(tmp_path):
    src = write(tmp_path, SHORT)
    existing = write(tmp_path, "keep me\n", "short.tuned.yaml")
    done = run_cli(str(src), "--write")
    assert done.returncode == 2
    assert "exists" in done.stderr and "Traceback" not in done.stderr
    assert existing.read_text() == "keep me\n"
    done = run_cli(str(src), "--glass", "radius=big")
    assert done.returncode == 2 and "radius" in done.stderr


# --- limits: {jerk: slosh} ---------------------------------------------------------------------


def test_slosh_jerk_is_one_slosh_period_of_jerk_phase():
    glass = Glass()  # R 3.5 cm, period 0.277 s (docs/motion.md#the-slosh-model)
    assert slosh_jerk(0.5, 0.4, glass) == pytest.approx(0.5 / glass.period_s)
    assert slosh_jerk(0.5, 0.4, glass) == pytest.approx(1.81, abs=0.01)
    # the speed change is too small to reach the acceleration: triangular phase of one period
    assert slosh_jerk(0.5, 0.1, glass) == pytest.approx(0.1 / glass.period_s**2)
    # under a jerk cap: the smallest whole number of periods that keeps under it
    assert slosh_jerk(0.5, 0.4, glass, max_jerk=1.0) == pytest.approx(0.5 / (2 * glass.period_s))


def test_jerk_slosh_resolves_from_the_robots_glass(tmp_path):
    path = write(tmp_path, SHORT.replace("jerk: 0.1}", "jerk: slosh}"))
    mission = load_mission(path)
    expected = slosh_jerk(0.1, 0.3, Glass.from_config(DEFAULT.glass))
    assert mission.limits.jerk == pytest.approx(expected)
    assert mission.limits.accel == 0.1


@pytest.mark.parametrize(
    ("text", "col", "message"),
    [
        (SHORT.replace("jerk: 0.1}", "jerk: slosch}"), 40, "or 'slosh'"),
        (SHORT.replace("jerk: 0.1}", "jerk: slosh}").replace("mission: short", "mission: s\n"
         "profile: seed"), 40, "optimal profile"),
    ],
)  # fmt: skip
def test_jerk_slosh_misuse_points_at_the_value(tmp_path, text, col, message):
    path = write(tmp_path, text)
    with pytest.raises(InvalidFile) as err:
        load_mission(path)
    (diag,) = err.value.diagnostics
    line = next(i for i, s in enumerate(text.splitlines(), 1) if s.startswith("limits:"))
    assert (diag.mark.line, diag.mark.col) == (line, col)
    assert message in str(diag)


def test_steps_sets_the_grid_and_the_default_is_the_documented_one():
    accels, jerks = grids()
    assert len(accels) == len(jerks) == 9
    assert (accels[0], accels[-1], jerks[0], jerks[-1]) == pytest.approx((0.05, 2.0, 0.05, 10.0))
    small = grids(2)
    assert small == ([pytest.approx(0.05), pytest.approx(2.0)], [0.05, pytest.approx(10.0)])


def test_cli_steps_runs_a_small_grid_and_checks_its_value(tmp_path):
    src = write(tmp_path, SHORT)
    done = run_cli(str(src), "--steps", "2")
    assert done.returncode == 0, done.stderr
    assert "tuned:" in done.stdout
    bad = run_cli(str(src), "--steps", "1")
    assert bad.returncode == 2
    assert bad.stderr.splitlines() == [
        "waiterbt tune: error: --steps must be a whole number from 2 to 50, not 1"
    ]


def run_on_a_terminal(*args: str) -> tuple[int, str, str]:
    """``waiterbt ARGS`` with stderr on a pseudo-terminal: (exit code, stdout, stderr)."""
    import os
    import pty
    import threading

    master, slave = pty.openpty()
    chunks: list[bytes] = []

    def drain() -> None:
        while True:
            try:
                data = os.read(master, 4096)
            except OSError:  # the other end closed
                return
            if not data:
                return
            chunks.append(data)

    reader = threading.Thread(target=drain)
    reader.start()
    try:
        done = subprocess.run(
            [sys.executable, "-m", "waiterbt", *args], stdout=subprocess.PIPE, stderr=slave
        )
    finally:
        os.close(slave)
        reader.join(timeout=10)
        os.close(master)
    return done.returncode, done.stdout.decode(), b"".join(chunks).decode()


def test_tune_shows_its_progress_on_a_terminal_and_nothing_off_one(tmp_path):
    src = write(tmp_path, SHORT)
    code, out, err = run_on_a_terminal("tune", str(src), "--margin", "0.4")
    assert code == 0 and "saved" in out
    # the last state of the line, then the line cleared before the result is printed
    assert "\r\x1b[Ktune: 91/91 runs, " in err and " within the margin, " in err
    assert err.endswith("\r\x1b[K")
    assert "tune:" not in out
    piped = run_cli(str(src), "--margin", "0.4")
    assert piped.returncode == 0 and piped.stderr == ""  # a log or a pipe gets the result only


SLOSH = """\
mission: shaped
tick_hz: 100
limits: {speed: 0.4879, accel: 0.3, jerk: 1.0, profile: slosh}
tree:
  sequence:
    - move: {by: [1.03, 1.03]}
"""


def test_tune_searches_the_slosh_profile_on_its_own_wider_grid(tmp_path):
    accels, jerks = grids(9, "slosh")
    assert max(accels) == pytest.approx(4.0) and max(jerks) == pytest.approx(1000.0)
    mission = load_mission(write(tmp_path, SLOSH))
    assert mission.profile == "slosh"
    result = tune(mission, margin=0.5, accels=[0.8, 1.52, 3.0], jerks=[64.0, 512.0])
    assert len(result.trials) == 6  # no slosh-tuned jerk: the shaper makes it moot
    assert result.best is not None
    # the shaped leg runs brisk: 1.52 m/s², 512 m/s³ is the fastest under half the freeboard
    assert (result.best.limits.accel, result.best.limits.jerk) == (1.52, 512.0)
    assert result.best.slosh_peak_ratio < 0.5
    assert result.best.time_s < result.start.time_s - 1.5  # measured 3.46 s against 5.07 s
