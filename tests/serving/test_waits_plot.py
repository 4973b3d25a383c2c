"""The waits to a first offer in words and in a picture: 'over N s' when the curve does not
get there, and ``waiterbt plot --waits A.json B.json`` (looked at in review; here: it draws
from two sweep summaries and reports bad input in one line, FILE:LINE:COL)."""

from __future__ import annotations

import json

import pytest

from waiterbt.cli import main
from waiterbt.commands.run import human_summary
from waiterbt.commands.sweep import first_offer_lines
from waiterbt.runtime.summary import interval_text, wait_text
from waiterbt.tools.stats import aggregate

PNG = b"\x89PNG\r\n\x1a\n"


def _run(waits, seen, t=600.95):
    return {
        "status": "completed", "sim_time_s": t, "estops": 0, "docks": 0, "collisions": 0,
        "spilled": False, "distance_m": 1.0, "slosh_peak_ratio": 0.1, "serves": 2,
        "offers": 1, "guests_offered": sum(seen), "drinks_served": 1, "wasted_docks": 1,
        "longest_wait_s": t, "first_offer_waits_s": waits, "first_offer_observed": seen,
    }  # fmt: skip


def _sweep(tmp_path, name, runs):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps({"mission_file": f"missions/{name}.yaml", **aggregate(runs)}))
    return str(path)


def test_a_quantile_the_curve_does_not_reach_reads_over_the_runs_length():
    assert wait_text(None, 600.95) == "over 600 s"  # rounded down: still true
    assert wait_text(245.9, 600.95) == "246 s"
    assert interval_text({"value": None, "ci95": [None, None]}, 600.0) == (
        "over 600 s (in every resample)"
    )
    assert interval_text({"value": 90.0, "ci95": [60.0, None]}, 600.0) == (
        "90 s (60 s to over 600 s)"
    )


def test_the_run_summary_says_over_n_s():
    s = {
        "mission": "m", "status": "completed", "sim_time_s": 600.95, "ticks": 1, "wall_time_s": 1,
        "driver": "sim", "seed": 0, "distance_m": 1.0, "peak_speed": 0.1, "peak_accel": 0.1,
        "peak_jerk": 0.1, "estops": 0, "docks": 0, "collisions": 0, "spilled": False,
        "final_pose": [0.0, 0.0], "guests": 3, "guests_offered": 1,
        "wait_first_offer_p50_s": None, "wait_first_offer_p90_s": None,
        "offered_within_5min": 1 / 3, "first_offer_waits_s": [12.0, 90.0, 600.95],
    }  # fmt: skip
    text = human_summary(s)
    assert (
        "waits to a first offer: median over 600 s, 90th percentile over 600 s,"
        " 33 % offered within 5 min (1 of 3 guests offered)"
    ) in text


def test_the_sweep_report_says_over_n_s():
    runs = [_run([10.0, 600.95, 600.95], [True, False, False]) for _ in range(4)]
    lines = first_offer_lines(aggregate(runs))
    assert lines[0].startswith("  waits to first offer   4 of 12 guests offered")
    assert "median               over 600 s (in every resample)" in lines[1]
    assert "offered within 5 min 33.3 %" in lines[3]


def test_plot_waits_draws_two_sweeps(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    a = _sweep(tmp_path, "cocktail", [_run([30.0, 600.95], [True, False])] * 5)
    b = _sweep(tmp_path, "evening", [_run([30.0, 100.0, 200.0], [True, True, False])] * 5)
    png = tmp_path / "waits.png"
    assert main(["plot", "--waits", a, b, "-o", str(png)]) == 0
    assert png.read_bytes()[:8] == PNG
    assert f"wrote {png}" in capsys.readouterr().out


def test_plot_waits_reports_bad_input_in_one_line(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    good = _sweep(tmp_path, "evening", [_run([30.0], [True])])
    broken = tmp_path / "broken.json"
    broken.write_text('{"runs": 3,\n  "first_offer_curve": [1, 2,]\n}\n')
    png = str(tmp_path / "w.png")
    assert main(["plot", "--waits", good, str(broken), "-o", png]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"waiterbt plot: error: {broken}:2:")
    assert "\n" not in err and "Traceback" not in err
    other = tmp_path / "other.json"
    other.write_text('{"runs": 3}\n')
    assert main(["plot", "--waits", good, str(other), "-o", png]) == 2
    assert f"{other}:1:1: error: not a sweep summary" in capsys.readouterr().err
    assert main(["plot", "--waits", good, "-o", png]) == 2
    assert "--waits takes 2 to 6" in capsys.readouterr().err
    assert main(["plot", "-o", png]) == 2
    assert "give a trace (TRACE.csv) or --waits" in capsys.readouterr().err
