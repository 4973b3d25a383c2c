"""The example plug-in (examples/waiterbt-beep), installed from outside the package, through
every command: run, validate, show, nodes, tune and a 4-seed sweep on local worker processes
and on a Dask cluster."""

from __future__ import annotations

import csv
import json
import re
import shutil
import subprocess
import sys

import pytest

import waiterbt
from tests.plugins.conftest import BEEP_MISSION, EXAMPLE, ROOT, pyproject_entry_points
from waiterbt.cli import main
from waiterbt.core.errors import InvalidFile
from waiterbt.runtime.trace import read_trace

SEEDS = [0, 1, 2, 3]


def _comparable(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k != "wall_time_s"}


def test_the_pyproject_declares_both_entry_points():
    assert pyproject_entry_points(EXAMPLE / "pyproject.toml") == {
        "waiterbt.nodes": {"beep": "waiterbt_beep:Beep"},
        "waiterbt.drivers": {"open_floor": "waiterbt_beep.driver:OpenFloor"},
    }


def test_without_the_plugin_beep_is_an_unknown_node_type():
    with pytest.raises(InvalidFile, match="beep"):
        waiterbt.load_mission(BEEP_MISSION)


def test_the_default_registry_has_beep_from_its_distribution(beep):
    t = waiterbt.default_registry().get("beep")
    assert t is not None and t.kind == "leaf"
    assert t.origin == "waiterbt-beep 0.1.0"
    assert [(p.name, p.unit) for p in t.params] == [("frequency", "Hz"), ("seconds", "s")]
    assert "open_floor" in waiterbt.driver_names()


def test_validate_show_and_nodes(beep, capsys):
    assert main(["validate", str(BEEP_MISSION)]) == 0
    assert capsys.readouterr().out == f"{BEEP_MISSION}: ok\n"
    assert main(["show", str(BEEP_MISSION)]) == 0
    shown = capsys.readouterr().out
    assert "--> Beep #1" in shown and "--> Beep #3" in shown
    assert main(["nodes"]) == 0
    text = capsys.readouterr().out
    section = text.split("Leaves from plug-in waiterbt-beep 0.1.0\n", 1)[1]
    assert section.startswith("  beep ")
    assert "      frequency  float [Hz] >= 20 <= 20000  " in section  # columns as wide as needed
    assert main(["nodes", "--format", "json"]) == 0
    by_name = {d["name"]: d for d in json.loads(capsys.readouterr().out)}
    assert by_name["beep"]["origin"] == "waiterbt-beep 0.1.0"
    assert by_name["wait"]["origin"] == "waiterbt"


def test_the_frequency_is_unit_checked(beep, tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("mission: bad\ntree:\n  beep: {frequency: 2 s}\n")
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"{bad}:3:21: error: 'frequency' is time (s) but must be frequency (Hz); "
        "accepted units of frequency: Hz, /min, /h\n"
    )


def test_run_on_the_simulator_beeps_and_stops_at_the_box(beep, tmp_path, capsys):
    trace, summary = tmp_path / "t.csv", tmp_path / "s.json"
    args = ["run", str(BEEP_MISSION), "--trace", str(trace), "--summary", str(summary)]
    assert main([*args, "--quiet"]) == 0
    s = json.loads(summary.read_text())
    assert (s["status"], s["driver"], s["estops"], s["collisions"]) == ("success", "sim", 1, 0)
    events = [e for e in read_trace(trace)["event"] if e]
    beeps = [e for e in events if e.startswith("beep")]
    assert beeps == ["beep 440 Hz", "beep 880 Hz", "beep 880 Hz"]


def test_a_plugin_driver_runs_and_is_reported_by_its_name(beep, tmp_path, capsys):
    summary = tmp_path / "s.json"
    args = ["run", str(BEEP_MISSION), "--driver", "open_floor", "--summary", str(summary)]
    assert main(args) == 0
    s = json.loads(summary.read_text())
    # nothing in sight on the open floor: the whole metre forward, back 30 cm, no e-stop
    assert (s["status"], s["driver"], s["estops"]) == ("success", "open_floor", 0)
    assert s["final_pose"] == [pytest.approx(0.7, abs=1e-6), 0.0]
    assert "driver open_floor" in capsys.readouterr().out


def test_tune_runs_the_plugin_node(beep, tmp_path, monkeypatch, capsys):
    import waiterbt.tools.tune as tune

    monkeypatch.setattr(tune, "geometric", lambda lo, hi, n: [0.1, 0.2])  # 2 x 3 candidates
    shutil.copytree(BEEP_MISSION.parent, tmp_path / "missions")  # --write: next to its world
    mission = tmp_path / "missions" / BEEP_MISSION.name
    out = mission.with_suffix(".tuned.yaml")
    assert main(["tune", str(mission), "--write"]) == 0
    text = capsys.readouterr().out
    assert "runs" in text and f"wrote {out}" in text
    assert "beep: {frequency: 440 Hz" in out.read_text()


@pytest.fixture
def one_by_one(beep):
    mission = waiterbt.load_mission(BEEP_MISSION)
    return {seed: _comparable(waiterbt.run_mission(mission, seed=seed).as_dict()) for seed in SEEDS}


def _rows(path) -> dict[int, dict]:
    return {int(r["seed"]): r for r in csv.DictReader(path.open())}


def test_a_4_seed_sweep_on_local_workers(beep, one_by_one, tmp_path, capsys):
    out = tmp_path / "runs.csv"
    args = ["sweep", str(BEEP_MISSION), "--seeds", "4", "--workers", "2", "--out", str(out)]
    assert main([*args, "--quiet"]) == 0
    rows = _rows(out)
    assert sorted(rows) == SEEDS
    for seed, row in rows.items():
        assert row["status"] == "success"
        assert float(row["distance_m"]) == one_by_one[seed]["distance_m"]
    # the box moves with the seed: the runs are not all the same
    assert len({row["distance_m"] for row in rows.values()}) > 1


def test_a_4_seed_sweep_on_a_dask_cluster(beep, one_by_one, tmp_path, capsys):
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    out = tmp_path / "runs.csv"
    try:
        args = ["sweep", str(BEEP_MISSION), "--seeds", "4", "--out", str(out), "--quiet"]
        assert main([*args, "--scheduler", cluster.scheduler_address]) == 0
    finally:
        cluster.close()
    rows = _rows(out)
    assert sorted(rows) == SEEDS
    for seed, row in rows.items():
        assert float(row["distance_m"]) == one_by_one[seed]["distance_m"]


def _python_blocks(doc) -> list[str]:
    return re.findall(r"```python\n(.*?)```", doc.read_text(), re.S)


def test_the_python_examples_of_docs_api_md_work(site):
    # the package importable but not installed: the docs' tests register Beep themselves
    shutil.copytree(EXAMPLE / "waiterbt_beep", site.path / "waiterbt_beep")
    site.modules.append("waiterbt_beep")
    from waiterbt_beep import Beep

    blocks = _python_blocks(ROOT / "docs" / "api.md")
    node = next(b for b in blocks if "class Beep(Leaf):" in b)
    namespace: dict = {}
    exec(node, namespace)  # the node as the docs write it keeps the leaf contract
    documented = waiterbt.Registry.of([]).with_leaves(namespace["Beep"]).get("beep")
    assert documented.params == Beep.PARAMS
    tests = next(b for b in blocks if "def test_" in b)
    namespace = {}
    exec(tests, namespace)
    ran = [name for name in namespace if name.startswith("test_")]
    for name in ran:
        namespace[name]()
    assert len(ran) == 2


def test_a_fresh_waiterbt_process_finds_the_plugin(beep):
    # PYTHONPATH, as a shell would set it: the installed plug-in is visible to a new process
    proc = subprocess.run(
        [sys.executable, "-m", "waiterbt", "nodes", "--format", "json"],
        capture_output=True, text=True, cwd=ROOT, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    by_name = {d["name"]: d for d in json.loads(proc.stdout)}
    assert by_name["beep"]["origin"] == "waiterbt-beep 0.1.0"
