"""``--watch``: which files are watched, how a change is checked, and the command's errors."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from tests.view.conftest import ROOT
from waiterbt.mission import load_mission
from waiterbt.view.watch import Watcher, check, mission_files


def test_the_files_of_a_mission_include_its_includes_world_and_robot(tmp_path):
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "a.yaml").write_text("include: b.yaml\ndefine:\n  pause: {tree: {wait: {seconds: 1}}}\n")
    (lib / "b.yaml").write_text("define:\n  rest: {tree: {wait: {seconds: 2}}}\n")
    world = ROOT / "missions" / "worlds" / "room.yaml"
    mission = tmp_path / "m.yaml"
    mission.write_text(
        f"mission: m\nworld: {world}\ninclude: lib/a.yaml\ntree:\n  sequence: [pause, rest]\n"
    )
    files = mission_files(load_mission(mission))
    assert files[:3] == [mission.resolve(), (lib / "a.yaml").resolve(), (lib / "b.yaml").resolve()]
    assert world.resolve() in files


def test_check_gives_located_errors_or_the_mission(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text("mission: m\ntree:\n  sequence:\n    - wait: {seconds: 1}\n    - dokc\n")
    mission, problems = check(path)
    assert mission is None
    assert problems == [f"{path}:5:7: error: unknown node type 'dokc'; did you mean 'dock'?"]
    path.write_text("mission: m\ntree:\n  sequence:\n    - wait: {seconds: 1}\n    - dock\n")
    mission, problems = check(path)
    assert problems == [] and mission is not None and mission.name == "m"


def test_a_broken_world_is_a_problem_of_the_world_file(tmp_path):
    world = tmp_path / "w.yaml"
    world.write_text("world: w\nroom: {width: -3, height: 4}\n")
    path = tmp_path / "m.yaml"
    path.write_text(f"mission: m\nworld: {world}\ntree:\n  wait: {{seconds: 1}}\n")
    mission, problems = check(path)
    assert mission is None and problems and all(p.startswith(f"{world}:") for p in problems)


def test_the_watcher_sees_a_save_and_a_replace(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text("one\n")
    seen: list[int] = []
    w = Watcher(lambda: [path], lambda: seen.append(1))
    assert not w.poll()
    path.write_text("two two\n")
    assert w.poll() and seen == [1]
    assert not w.poll()
    tmp = tmp_path / "m.yaml.tmp"  # as editors save: a new file renamed over the old
    tmp.write_text("three three three\n")
    os.replace(tmp, path)
    assert w.poll() and seen == [1, 1]
    path.unlink()
    assert w.poll()


def _view(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "waiterbt", "view", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def test_a_bad_mission_is_one_located_line_and_exit_2(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text("mission: m\ntree:\n  dokc\n")
    r = _view(str(path), "--port", "0")
    assert r.returncode == 2
    assert r.stderr == f"{path}:3:3: error: unknown node type 'dokc'; did you mean 'dock'?\n"


def test_bad_options_are_one_line_and_exit_2():
    for args, words in (
        (["--port", "70000"], "70000 is not a port number"),
        (["--speed", "0"], "--speed must be a positive factor"),
        (["--speed", "nan"], "--speed must be a positive factor"),
        # as 'waiterbt run' takes it, before anything is served
        (["--world", "nosuch"], "--world: no shipped world named 'nosuch'"),
    ):
        r = _view("missions/cocktail.yaml", *args)
        assert r.returncode == 2, args
        lines = r.stderr.splitlines()
        assert len(lines) == 1 and words in lines[0] and "Traceback" not in r.stderr


def test_a_run_to_its_end_with_exit_when_done():
    start = time.monotonic()
    r = _view("missions/cocktail.yaml", "--port", "0", "--speed", "50", "--duration", "10",
              "--exit-when-done")  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert r.stderr.startswith("view: http://127.0.0.1:")
    assert time.monotonic() - start < 30


class _Args:
    def __init__(self, mission: Path, driver: str):
        self.mission, self.driver = str(mission), driver
        self.world = self.robot = self.seed = None
        self.watch = False


def _viewer(tmp_path: Path, driver: str):
    """A one-node mission, and the view of it (not running) on ``driver``, with its hub."""
    from waiterbt.commands.view import _Viewer
    from waiterbt.view.hub import Hub

    path = tmp_path / "m.yaml"
    path.write_text("mission: m\ntree:\n  wait: {seconds: 1}\n")
    hub = Hub()
    return path, hub, _Viewer(_Args(path, driver), hub, load_mission(path))


def test_on_a_real_robot_a_valid_change_is_checked_but_not_run(tmp_path):
    path, hub, viewer = _viewer(tmp_path, "hardware")
    path.write_text("mission: m\ntree:\n  dokc\n")
    viewer.on_change()
    assert hub.problems == [f"{path}:3:3: error: unknown node type 'dokc'; did you mean 'dock'?"]
    path.write_text("mission: m\ntree:\n  wait: {seconds: 2}\n")
    viewer.on_change()
    assert viewer._next is None  # nothing to run next
    assert len(hub.problems) == 1 and "valid but not applied on a real robot" in hub.problems[0]


def test_in_simulation_a_valid_change_is_run_next_with_its_simulator(tmp_path):
    path, hub, viewer = _viewer(tmp_path, "sim")
    path.write_text("mission: m\ntree:\n  sequence: [wait: {seconds: 2}, dock]\n")
    viewer.on_change()
    assert hub.problems == []
    mission, driver = viewer._next
    assert [n.type for n in mission.tree.walk()] == ["sequence", "wait", "dock"]
    assert driver.name == "sim"
    viewer.stop_watching()
    assert viewer._next is None


def test_a_shipped_world_and_robot_by_name_are_watched_and_rerun_as_files(tmp_path):
    from waiterbt.cli import build_parser
    from waiterbt.commands.run import resolve_files
    from waiterbt.commands.view import _Viewer
    from waiterbt.core.shipped import DATA
    from waiterbt.view.hub import Hub

    path = tmp_path / "m.yaml"
    path.write_text("mission: m\ntree:\n  wait: {seconds: 1}\n")
    args = build_parser().parse_args(["view", str(path), "--world", "open", "--robot", "esther"])
    resolve_files(args)  # as 'waiterbt view' does before it runs
    assert (args.world, args.robot) == (
        str(DATA / "worlds" / "open.yaml"),
        str(DATA / "robots" / "esther.yaml"),
    )
    hub = Hub()
    viewer = _Viewer(args, hub, load_mission(path))
    assert DATA / "worlds" / "open.yaml" in mission_files(viewer.mission, (args.world,))
    path.write_text("mission: m\ntree:\n  wait: {seconds: 2}\n")
    viewer.on_change()
    assert hub.problems == []  # was 'open:1:1: error: no such file'
    assert viewer._next is not None
    viewer.stop_watching()
