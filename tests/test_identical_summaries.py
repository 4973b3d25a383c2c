"""Every shipped mission's summary on seeds 0-9 (60 s of each) is the recorded one.

The refactors that must not change behaviour (the world layer, the simulation speed work)
are held to this, field for field; the full-length runs are ``bench/summaries.py --check``.
An intended change of behaviour re-records the file on purpose (``--write``) and says why.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

import waiterbt.kernel as kernel

ROOT = Path(__file__).resolve().parent.parent
RECORDED = ROOT / "tests" / "data" / "summaries_60s.json"


def _bench():
    spec = importlib.util.spec_from_file_location(
        "bench_summaries", ROOT / "bench" / "summaries.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


MISSIONS = sorted(p.name for p in (ROOT / "missions").glob("*.yaml"))


def test_the_recorded_file_has_every_shipped_mission_on_every_seed():
    bench = _bench()
    recorded = json.loads(RECORDED.read_text())
    assert [p.name for p in bench.missions()] == MISSIONS
    assert sorted(recorded) == sorted(
        f"missions/{name}:{seed}" for name in MISSIONS for seed in bench.SEEDS
    )


@pytest.fixture(params=["python", "numba"])
def path(request, monkeypatch):
    """The simulator's arithmetic on one path for the whole test: the NumPy/plain-float
    fallback (``python``) or the compiled kernel (``numba``, the ``fast`` extra, which the
    ``test`` extra installs), whichever ``WAITERBT_KERNEL`` says -- so the README's one test
    command holds both to the same recorded summaries (docs/benchmarks.md)."""
    if request.param == "numba":
        compiled = pytest.importorskip("waiterbt.kernel.compiled")
        monkeypatch.setattr(kernel, "KERNEL", compiled)
    else:
        monkeypatch.setattr(kernel, "KERNEL", None)
    monkeypatch.setattr(kernel, "NAME", request.param)
    monkeypatch.setattr(kernel, "pending", False)  # auto must not switch paths mid-run
    return request.param


@pytest.mark.parametrize("mission", MISSIONS)
def test_every_shipped_mission_summary_is_the_recorded_one(mission, path):
    """One mission's ten seeds (a test per mission and path, so that pytest-xdist's workers
    share them out), through bench/summaries.py's own ``summaries``."""
    assert path == kernel.NAME
    bench = _bench()
    bench.missions = lambda: [ROOT / "missions" / mission]
    recorded = {
        k: v
        for k, v in json.loads(RECORDED.read_text()).items()
        if k.startswith(f"missions/{mission}:")
    }
    fresh = bench.normalise(bench.summaries(60.0))
    assert len(fresh) == len(bench.SEEDS) == 10
    assert bench.differences(recorded, fresh) == []


def test_a_changed_field_is_named():
    bench = _bench()
    recorded = {"m.yaml:0": {"distance_m": 1.0, "status": "completed"}}
    fresh = {"m.yaml:0": {"distance_m": 1.5, "status": "completed"}, "m.yaml:1": {}}
    assert bench.differences(recorded, fresh) == [
        "m.yaml:0: distance_m: 1.0 -> 1.5",
        "m.yaml:1: only in the fresh run",
    ]
