import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from waiterbt.core.errors import InvalidFile, UsageError
from waiterbt.mission import load_mission
from waiterbt.runtime.outcome import EXIT_CODES
from waiterbt.runtime.runner import RunOptions, run_mission
from waiterbt.tools.sweep import (
    CSV_FIELDS,
    RunJob,
    RunRecord,
    SweepPlan,
    SweepResult,
    parse_seeds,
    plan_sweep,
    run_job,
    run_sweep,
)

ROOT = Path(__file__).parent.parent
COCKTAIL = ROOT / "missions" / "cocktail.yaml"
RANDOM = ROOT / "missions" / "worlds" / "ballroom_random.yaml"
BALLROOM = ROOT / "missions" / "worlds" / "ballroom.yaml"
UNSAFE = ROOT / "tests" / "sweep" / "unsafe.yaml"
DURATION_S = 30.0
SEEDS = list(range(20))
#: every summary field is compared except the wall-clock time, which naturally differs
NOT_COMPARED = {"wall_time_s"}


def _env():
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def _cli(*args, **kw):
    cmd = [sys.executable, "-m", "waiterbt", *map(str, args)]
    return subprocess.run(cmd, capture_output=True, text=True, env=_env(), cwd=ROOT, **kw)


def _comparable(summary):
    return {k: v for k, v in summary.items() if k not in NOT_COMPARED}


@pytest.fixture(scope="module")
def one_by_one():
    """The 20 runs done one by one, as `waiterbt run --seed S --world W --duration D` does."""
    mission = load_mission(COCKTAIL)
    out = {}
    for seed in SEEDS:
        options = RunOptions(seed=seed, duration_s=DURATION_S, world=str(RANDOM))
        out[seed] = _comparable(run_mission(mission, options).summary)
    return out


@pytest.fixture(scope="module")
def plan():
    return plan_sweep(str(COCKTAIL), SEEDS, [str(RANDOM)], DURATION_S)


def test_local_sweep_gives_exactly_the_one_by_one_summaries(plan, one_by_one, tmp_path):
    out = tmp_path / "results.csv"
    result = run_sweep(plan, workers=2, out=str(out))
    assert not result.interrupted
    assert result.where == "2 local workers"
    # every evening ran its 30 s out: a success, so the sweep is one
    assert {r.summary["status"] for r in result.records} == {"completed"}
    assert result.exit_code == 0 and result.not_successes == []
    got = {r.seed: _comparable(r.summary) for r in result.records}
    assert got == one_by_one
    assert len({json.dumps(s, sort_keys=True) for s in got.values()}) == len(SEEDS)
    rows = list(csv.DictReader(out.open()))
    assert [tuple(rows[0])] == [CSV_FIELDS]
    assert sorted(int(r["seed"]) for r in rows) == SEEDS
    for row in rows:
        s = one_by_one[int(row["seed"])]
        assert row["world"] == str(RANDOM)
        assert int(row["collisions"]) == s["collisions"]
        assert float(row["distance_m"]) == s["distance_m"]
        assert [float(row["true_x"]), float(row["true_y"])] == s["true_final_pose"]
        # the guests present, so the share offered is guests_offered / guests; no guest comes
        # late or leaves in ballroom_random, so the summary has no guests_total: blank
        assert int(row["guests"]) == s["guests"] > 0
        assert int(row["guests_offered"]) == s["guests_offered"]
        assert "guests_total" not in s and row["guests_total"] == ""


def test_dask_cluster_sweep_gives_the_same_results(plan, one_by_one):
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    try:
        result = run_sweep(plan, scheduler=cluster.scheduler_address)
    finally:
        cluster.close()
    assert result.where == cluster.scheduler_address
    assert {r.seed: _comparable(r.summary) for r in result.records} == one_by_one


def test_an_unsafe_mission_fails_the_gate_and_names_seeds_that_replay(tmp_path):
    out = tmp_path / "unsafe.csv"
    proc = _cli("sweep", UNSAFE, "--seeds", "20", "--workers", "2", "--out", out, "--quiet")
    assert proc.returncode == 1, proc.stderr
    rows = {int(r["seed"]): r for r in csv.DictReader(out.open())}
    bad = {s for s, r in rows.items() if int(r["collisions"]) > 0 or r["spilled"] == "true"}
    assert 0 < len(bad) < len(rows)  # some evenings go wrong, not all
    named = {int(line.split()[2].rstrip(":")) for line in proc.stdout.splitlines()}
    assert named == bad
    collided = min(s for s, r in rows.items() if int(r["collisions"]) > 0)
    line = next(x for x in proc.stdout.splitlines() if x.startswith(f"incident: seed {collided}:"))
    assert line.endswith(f"replay: waiterbt run {UNSAFE} --seed {collided}")
    summary = tmp_path / "replay.json"
    replay = _cli("run", UNSAFE, "--seed", collided, "--summary", summary, "--quiet")
    # a collision ends the run at once, status collided, exit 4 (docs/outcomes.md)
    assert replay.returncode == 4, replay.stderr
    replayed = json.loads(summary.read_text())
    assert replayed["status"] == "collided" == rows[collided]["status"]
    assert replayed["collisions"] == 1 == int(rows[collided]["collisions"])
    assert "unsafe: collided after " in replay.stderr and " in '" in replay.stderr


HELD = f"""\
mission: held route
world: {BALLROOM}
tree:
  selector:
    - estop_guard: {{range: 0.3, mode: resume}}
    - sequence:
        - move: {{to: [0, 1.4]}}
"""


def test_a_sweep_whose_runs_are_held_is_no_success_and_names_them(tmp_path):
    # the route of tests/test_outcomes.py: the guard holds the robot short of a target 6 cm
    # from a guest, and after 60 s without progress the run ends held -- no collision, no
    # spill, yet not a success, so the gate fails and each run is named with its replay
    mission = tmp_path / "held.yaml"
    mission.write_text(HELD)
    summary = tmp_path / "sweep.json"
    args = ["--workers", "2", "--summary", summary, "--quiet"]
    proc = _cli("sweep", mission, "--seeds", "2", *args)
    assert proc.returncode == 1, proc.stderr
    assert proc.stdout.splitlines() == [
        f"not a success: seed {seed}: held; replay: waiterbt run {mission} --seed {seed}"
        for seed in (0, 1)
    ]
    s = json.loads(summary.read_text())
    assert s["status"] == {"held": 2} and s["outcomes"]["held"] == 2
    assert s["incidents"] == []
    assert s["not_a_success"] == [
        {
            "seed": seed,
            "world": None,
            "status": "held",
            "replay": f"waiterbt run {mission} --seed {seed}",
        }
        for seed in (0, 1)
    ]
    replay = _cli("run", mission, "--seed", 1, "--quiet")
    assert replay.returncode == EXIT_CODES["held"] == 6, replay.stderr
    # the progress line counts them as they finish, as the exit code does
    shown = _cli("sweep", mission, "--seeds", "1", "--workers", "1")
    assert shown.returncode == 1
    assert shown.stderr.splitlines()[-1].startswith("sweep: 1/1 runs, 1 not a success,")


def _result(*statuses: str, interrupted: bool = False) -> SweepResult:
    plan = SweepPlan("m.yaml", "m", list(range(len(statuses))), [None], None, [])
    records = [
        RunRecord(
            seed,
            None,
            {
                "status": status,
                "collisions": int(status == "collided"),
                "spilled": status == "spilled",
            },
        )
        for seed, status in enumerate(statuses)
    ]
    return SweepResult(plan, records, interrupted)


@pytest.mark.parametrize("status", [*sorted(set(EXIT_CODES) - {"success", "completed"}), "new"])
def test_one_run_that_is_not_a_success_fails_the_sweep(status):
    # every status but the two `waiterbt run` exits 0 with (docs/outcomes.md), and one this
    # sweep does not know of, fails the sweep; Ctrl-C still wins
    assert _result("success", "completed").exit_code == 0
    result = _result("completed", status, "success")
    assert result.exit_code == 1
    assert [(r.seed, r.summary["status"]) for r in result.not_successes] == [(1, status)]
    assert _result("completed", status, interrupted=True).exit_code == 130


def test_a_sweep_stopped_part_way_keeps_the_finished_rows(plan, one_by_one, tmp_path):
    out = tmp_path / "part.csv"
    finished = []

    def stop(record):
        finished.append(record.seed)
        return len(finished) == 5

    result = run_sweep(plan, workers=2, out=str(out), stop=stop)
    assert result.interrupted and result.exit_code == 130
    rows = list(csv.DictReader(out.open()))
    assert [int(r["seed"]) for r in rows] == finished == [r.seed for r in result.records]
    for record in result.records:
        assert _comparable(record.summary) == one_by_one[record.seed]
    summary = result.summary()
    assert (summary["planned"], summary["runs"], summary["interrupted"]) == (20, 5, True)


def test_ctrl_c_leaves_a_valid_csv_and_says_how_far_it_got(tmp_path):
    out = tmp_path / "results.csv"
    cmd = [sys.executable, "-m", "waiterbt", "sweep", str(COCKTAIL), "--seeds", "300"]
    cmd += ["--duration", "30", "--world", str(RANDOM), "--workers", "1", "--out", str(out)]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(), cwd=ROOT
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and (
        not out.exists() or len(out.read_text().splitlines()) < 4
    ):
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    rows = list(csv.DictReader(out.open()))
    assert 3 <= len(rows) < 300
    assert f"interrupted after {len(rows)} of 300 runs; results in {out}" in stderr
    assert all(r["status"] == "completed" and float(r["sim_time_s"]) >= 30 for r in rows)
    assert f"{len(rows)} of 300 runs" in stdout


def test_the_csv_has_the_guests_present_and_every_guest_of_the_world(tmp_path):
    # one guest there from the start, one coming in after the 5 s run: guests 1 of 2
    (tmp_path / "w.yaml").write_text(
        "room: {width: 6, height: 5}\nrobot: {start: [1, 1]}\nguests:\n"
        "  - stand: {at: [3, 3]}\n  - stand: {at: [5, 4], arrive: 1 min}\n"
    )
    mission = tmp_path / "m.yaml"
    mission.write_text(
        "mission: late guest\nworld: w.yaml\nduration: 5\ntree: {wait: {seconds: 10}}\n"
    )
    out = tmp_path / "results.csv"
    result = run_sweep(plan_sweep(str(mission), [0]), workers=1, out=str(out))
    assert result.exit_code == 0
    s = run_mission(load_mission(mission), RunOptions(seed=0)).summary
    assert (s["status"], s["guests"], s["guests_total"]) == ("completed", 1, 2)
    [row] = csv.DictReader(out.open())
    assert (int(row["guests"]), int(row["guests_total"])) == (1, 2)
    # the guest there was never offered a drink: its wait is censored, no quantile is reached
    assert (row["wait_first_offer_p50_s"], row["wait_first_offer_p90_s"]) == ("", "")
    assert float(row["offered_within_5min"]) == 0.0
    waits = result.summary()
    assert waits["wait_first_offer_p50_s"]["value"] is None
    assert waits["first_offer_curve"]["guests"] == 1


def test_bad_usage_and_bad_files_exit_2_before_any_run(tmp_path):
    out = tmp_path / "never.csv"
    proc = _cli("sweep", COCKTAIL, "--seeds", "ten", "--out", out)
    assert proc.returncode == 2
    assert "--seeds must be N or A..B" in proc.stderr
    bad = ROOT / "tests" / "world" / "bad_worlds" / "crowd_reversed_range.yaml"
    proc = _cli("sweep", COCKTAIL, "--seeds", "3", "--world", bad, "--out", out)
    assert proc.returncode == 2
    assert proc.stderr.startswith(f"{bad}:4:30: error: 'speed' range")
    crowded = ROOT / "tests" / "world" / "random_worlds" / "too_crowded.yaml"
    proc = _cli("sweep", COCKTAIL, "--seeds", "3", "--world", crowded, "--out", out)
    assert proc.returncode == 2
    assert proc.stderr.startswith(f"{crowded}:5:12: error: seed 0: placed")
    assert not out.exists()
    assert "Traceback" not in proc.stderr


def test_every_seed_of_a_randomised_world_is_checked_before_the_sweep():
    crowded = ROOT / "tests" / "world" / "random_worlds" / "too_crowded.yaml"
    with pytest.raises(InvalidFile):
        plan_sweep(str(COCKTAIL), [0], [str(crowded)])


@pytest.mark.parametrize(("text", "seeds"), [("3", [0, 1, 2]), ("5..7", [5, 6, 7]), ("4..4", [4])])
def test_seed_ranges(text, seeds):
    assert parse_seeds(text) == seeds


@pytest.mark.parametrize("text", ["0", "-3", "7..5", "a..b", "1..", ""])
def test_bad_seed_ranges(text):
    with pytest.raises(UsageError):
        parse_seeds(text)


def test_a_worker_needs_no_file_the_job_carries_the_resolved_mission(tmp_path):
    # the client loads the mission and its world once; a worker that sees neither file
    # runs the job as `waiterbt run` would have (it reads nothing)
    world = tmp_path / "w.yaml"
    world.write_text(RANDOM.read_text())
    mission = tmp_path / "m.yaml"
    mission.write_text(COCKTAIL.read_text().replace("world: ballroom", f"world: {world}"))
    expect = run_mission(load_mission(mission), RunOptions(seed=3, duration_s=1.0)).summary
    job = plan_sweep(str(mission), [3], duration_s=1.0).jobs[0]
    mission.unlink()
    world.unlink()
    outcome = run_job(job)
    assert _comparable(outcome["summary"]) == _comparable(expect)


def test_a_mission_a_worker_cannot_unpack_is_a_clear_error(plan):
    # a node type of a plug-in installed on the client only: its module is not there
    broken = RunJob(0, b"cwaiterbt_plugin_not_here\nNode\n.", 1.0)
    outcome = run_job(broken)
    assert "cannot unpack the mission" in outcome["error"]
    assert outcome["exit_code"] == 2


def test_scheduler_without_dask_is_a_clear_usage_error(plan, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(UsageError, match="pip install 'waiterbt\\[cluster\\]'"):
        run_sweep(plan, scheduler="tcp://127.0.0.1:8786")
