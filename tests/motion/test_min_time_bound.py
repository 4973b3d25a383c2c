"""bench/min_time_bound.py: one LP for both bounds, and the 20 Hz slosh profile against the
bound of the plant sampled at 20 Hz (docs/motion.md#the-minimum-time-bound)."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pytest

pytest.importorskip("scipy")

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location(
        "min_time_bound", ROOT / "bench" / "min_time_bound.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_both_bounds_solve_the_one_lp_and_20_hz_is_within_2_percent_of_its_own(monkeypatch):
    bench = _bench()
    calls = []
    lp = bench.rest_to_rest_lp

    def counted(*args, **kw):
        calls.append(args[6])  # the check points of each interval
        return lp(*args, **kw)

    monkeypatch.setattr(bench, "rest_to_rest_lp", counted)
    glass = bench.Glass()
    cap = bench.wheel_cap(bench.RHOMBUS[0])
    leg = math.hypot(*bench.RHOMBUS[0])
    rise = 0.5 * glass.freeboard_m
    assert bench.feasible(3.5, leg, cap, rise, glass, 100) is not None
    steps = bench.grid_bound(leg, 0.05, cap, rise, glass)
    assert steps == 69  # the plant sampled at 20 Hz: 13.80 s for the rhombus
    assert (0.0, 0.5, 1.0) in calls and (0.0, 0.25, 0.5, 0.75, 1.0) in calls
    engine = bench.MotionEngine(bench.Limits(cap, 1.32, 1000.0), profile="slosh", glass=glass)
    t, ratio, _ = bench.drive(bench.RHOMBUS, engine, glass)
    assert ratio < 0.5
    assert t <= 1.02 * 4 * steps * 0.05  # measured 14.00 s: 1.0145 x 13.80 s
