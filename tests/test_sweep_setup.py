"""A sweep's worker loads no file (the client resolves the mission once and each job carries
it), and a run does no full garbage collection before its loop (issue 27: per-run set-up of
200-evening sweeps; issue 22: load once)."""

from __future__ import annotations

import gc
from pathlib import Path

import waiterbt.mission
from waiterbt.mission import load_mission
from waiterbt.runtime.runner import RunOptions, run_mission
from waiterbt.tools import sweep
from waiterbt.tools.sweep import plan_sweep, run_job

ROOT = Path(__file__).parent.parent
COCKTAIL = ROOT / "missions" / "cocktail.yaml"
RANDOM = ROOT / "missions" / "worlds" / "ballroom_random.yaml"


def _counting_loads(monkeypatch) -> list[str]:
    calls: list[str] = []
    real = waiterbt.mission.load_mission

    def counting(path, registry=None, **given):
        calls.append(str(path))
        return real(path, registry, **given)

    monkeypatch.setattr(waiterbt.mission, "load_mission", counting)
    return calls


def test_a_worker_loads_nothing_and_each_seed_runs_as_waiterbt_run(monkeypatch):
    calls = _counting_loads(monkeypatch)
    plan = plan_sweep(str(COCKTAIL), [3, 4], [str(RANDOM)], duration_s=2.0)
    assert calls == [str(COCKTAIL)]  # the client loads it, once
    calls.clear()
    got = [run_job(job)["summary"] for job in plan.jobs]
    assert calls == []  # the jobs carry the resolved mission
    assert plan.jobs[0].mission is plan.jobs[1].mission  # pickled once for the world
    mission = load_mission(COCKTAIL)
    for job, summary in zip(plan.jobs, got, strict=True):
        options = RunOptions(seed=job.seed, duration_s=2.0, world=str(RANDOM))
        expect = run_mission(mission, options).summary
        summary.pop("wall_time_s")
        expect.pop("wall_time_s")
        assert summary == expect


def test_a_worker_unpickles_a_world_s_mission_once(monkeypatch):
    import pickle

    plan = plan_sweep(str(COCKTAIL), [0, 1, 2], duration_s=0.1)
    loads: list[int] = []
    real = pickle.loads

    def counting(data, *args, **kwargs):
        loads.append(len(data))
        return real(data, *args, **kwargs)

    monkeypatch.setattr(pickle, "loads", counting)
    monkeypatch.setattr(sweep, "_UNPACKED", {}, raising=False)
    assert all("summary" in run_job(job) for job in plan.jobs)
    assert loads == [len(plan.jobs[0].mission)]  # once for the three seeds


def test_the_loop_does_no_full_collection(monkeypatch):
    generations: list[int] = []
    real = gc.collect

    def collect(generation: int = 2) -> int:
        generations.append(generation)
        return real(generation)

    monkeypatch.setattr(gc, "collect", collect)
    run_mission(load_mission(COCKTAIL), RunOptions(duration_s=0.5))
    assert generations and max(generations) < 2
