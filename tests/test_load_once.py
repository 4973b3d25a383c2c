"""Load once (issue 22): loading a mission resolves it -- tree, includes, robot, world, map --
into one object, and a run, ``waiterbt validate``, a sweep, a tune, a plot and the API take
that object: each of the mission's files is read exactly once (docs/architecture.md).

Every open of a file goes through ``io.open`` (``builtins.open``, ``Path.open``,
``Path.read_text``/``read_bytes``): the spy counts the opens of the mission's own files.
"""

from __future__ import annotations

import builtins
import io
import os
import shutil
from collections import Counter
from pathlib import Path

import pytest

import waiterbt
from waiterbt.cli import main
from waiterbt.tools import sweep as sweep_tool
from waiterbt.tools.sweep import run_job

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "waiterbt" / "data"

# an evening (navigate to the bar: its map is checked at load) in a randomised room, with
# a robot profile and an include of its own; "mapped" also has a map file of its own
EVENING = (ROOT / "missions" / "evening.yaml").read_text(encoding="utf-8")


def _files(tmp_path: Path, mapped: bool) -> tuple[Path, list[Path]]:
    folder = tmp_path / ("mapped" if mapped else "plain")
    folder.mkdir()
    shutil.copy(ROOT / "missions" / "worlds" / "ballroom_random.yaml", folder / "room.yaml")
    shutil.copy(DATA / "robots" / "esther_tray.yaml", folder / "bot.yaml")
    shutil.copy(ROOT / "missions" / "lib" / "legs.yaml", folder / "legs.yaml")
    text = EVENING.replace("robot: esther_tray", "robot: bot.yaml")
    text = text.replace("world: ballroom", "world: room.yaml\ninclude: legs.yaml")
    files = [folder / n for n in ("m.yaml", "room.yaml", "bot.yaml", "legs.yaml")]
    if mapped:
        shutil.copy(DATA / "worlds" / "ballroom.yaml", folder / "map.yaml")
        text = text.replace("world: room.yaml", "world: room.yaml\nmap: map.yaml")
        files.append(folder / "map.yaml")
    # the include's subtree is used, so the mission needs all its parts
    text = text.replace("- tray_empty\n", "- tray_empty\n            - leg: {dx: 0, pause: 0}\n", 1)
    (folder / "m.yaml").write_text(text, encoding="utf-8")
    return folder / "m.yaml", files


class Reads:
    """Counts the opens of ``files`` for reading while installed."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch, files: list[Path]):
        self.files = {os.path.realpath(f): f.name for f in files}
        self.count: Counter[str] = Counter()
        real = io.open

        def spy(file, mode="r", *args, **kwargs):  # noqa: ANN001, ANN202 - io.open's
            if isinstance(file, str | os.PathLike) and not set(str(mode)) & set("wax+"):
                name = self.files.get(os.path.realpath(os.fspath(file)))
                if name is not None:
                    self.count[name] += 1
            return real(file, mode, *args, **kwargs)

        monkeypatch.setattr(io, "open", spy)
        monkeypatch.setattr(builtins, "open", spy)

    def take(self) -> dict[str, int]:
        """The counts so far (every file, read or not), and start again."""
        out = {name: self.count[name] for name in sorted(self.files.values())}
        self.count.clear()
        return out


def _once(files: list[Path]) -> dict[str, int]:
    return {name: 1 for name in sorted(f.name for f in files)}


@pytest.fixture(params=[False, True], ids=["world-is-map", "own-map"])
def mission(request, tmp_path):
    return _files(tmp_path, request.param)


def test_a_run_reads_each_file_once(mission, monkeypatch, capsys):
    path, files = mission
    reads = Reads(monkeypatch, files)
    assert main(["run", str(path), "--duration", "1", "--quiet"]) == 0
    assert reads.take() == _once(files)


def test_validate_reads_each_file_once(mission, monkeypatch, capsys):
    path, files = mission
    reads = Reads(monkeypatch, files)
    assert main(["validate", str(path)]) == 0
    assert reads.take() == _once(files)


def test_a_three_seed_sweep_reads_each_file_once(mission, monkeypatch, capsys, tmp_path):
    path, files = mission

    class InProcess:  # the local pool's place, its workers in this process (spied on)
        where = "in-process"

        def __init__(self, workers: int):
            pass

        def results(self, jobs):  # noqa: ANN001, ANN202
            for job in jobs:
                yield job, run_job(job)

        def close(self) -> None:
            pass

    monkeypatch.setattr(sweep_tool, "_LocalPool", InProcess)
    reads = Reads(monkeypatch, files)
    out = tmp_path / "runs.csv"
    code = main(["sweep", str(path), "--seeds", "3", "--duration", "1", "--out", str(out)])
    assert code in (0, 1)  # (a 1 s evening may not succeed; it ran)
    assert len(out.read_text().splitlines()) == 4
    assert reads.take() == _once(files)


def test_a_tune_reads_each_file_once(mission, monkeypatch, capsys):
    path, files = mission
    reads = Reads(monkeypatch, files)
    assert main(["tune", str(path), "--steps", "2", "--roam", "1"]) in (0, 1)
    assert reads.take() == _once(files)


def test_a_plot_reads_each_file_once(mission, monkeypatch, capsys, tmp_path):
    pytest.importorskip("matplotlib")
    path, files = mission
    trace = tmp_path / "t.csv"
    assert main(["run", str(path), "--duration", "1", "--quiet", "--trace", str(trace)]) == 0
    reads = Reads(monkeypatch, files)
    out = tmp_path / "p.png"
    assert main(["plot", str(trace), "--mission", str(path), "-o", str(out)]) == 0
    assert out.is_file()
    assert reads.take() == _once(files)


def test_the_api_reads_each_file_once(mission, monkeypatch):
    path, files = mission
    reads = Reads(monkeypatch, files)
    assert [d for d in waiterbt.validate(path) if d.severity == "error"] == []
    assert reads.take() == _once(files)
    summary = waiterbt.run_mission(path, duration=1)
    assert summary.sim_time_s > 0
    assert reads.take() == _once(files)
    loaded = waiterbt.load_mission(path)
    assert reads.take() == _once(files)
    waiterbt.run_mission(loaded, duration=1, seed=2)  # a loaded mission: nothing read again
    assert set(reads.take().values()) == {0}


def test_the_resolved_mission_keeps_where_each_part_was_named(tmp_path):
    path, files = _files(tmp_path, mapped=True)
    mission = waiterbt.load_mission(path)
    parts = {p.kind: p for p in mission.parts()}
    assert sorted(parts) == ["include", "map", "mission", "robot", "world"]
    assert Path(parts["world"].path).name == "room.yaml"
    assert str(parts["world"].named_at) == f"{path}:14:8"
    assert str(parts["map"].named_at) == f"{path}:15:6"
    assert str(parts["include"].named_at) == f"{path}:16:10"
    assert mission.world is not None and mission.world.randomised
    assert mission.map is not None and mission.map.name == "ballroom"
    assert mission.robot.name == "esther-tray"
