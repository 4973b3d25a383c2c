import numpy as np
import pytest

from waiterbt.tools.stats import aggregate, bootstrap_ratio, livelock, wilson


@pytest.mark.parametrize(
    ("k", "n", "lo", "hi"),
    [
        (0, 10, 0.0, 0.277533),  # textbook values of the Wilson score interval
        (5, 10, 0.236593, 0.763407),
        (1, 200, 0.000883, 0.027774),  # worked by hand
        (200, 200, 0.981155, 1.0),
    ],
)
def test_wilson_interval_matches_known_values(k, n, lo, hi):
    got = wilson(k, n)
    assert got == pytest.approx((lo, hi), abs=2e-6)


def test_bootstrap_interval_holds_the_estimate_and_is_reproducible():
    rng = np.random.default_rng(1)
    x = rng.normal(10.0, 2.0, size=200)
    ones = np.ones_like(x)
    lo, hi = bootstrap_ratio(x, ones)
    assert lo < x.mean() < hi
    # about mean -+ 1.96 standard errors for a normal sample
    se = x.std(ddof=1) / np.sqrt(len(x))
    assert hi - lo == pytest.approx(2 * 1.96 * se, rel=0.15)
    assert bootstrap_ratio(x, ones) == (lo, hi)


def _summary(estops, docks, collisions=0, spilled=False, slosh=0.2, t=600.0, d=30.0):
    return {
        "status": "completed",
        "sim_time_s": t,
        "estops": estops,
        "docks": docks,
        "collisions": collisions,
        "spilled": spilled,
        "slosh_peak_ratio": slosh,
        "distance_m": d,
    }


def test_aggregate_pools_rates_per_hour_and_counts_incident_runs():
    runs = [
        _summary(2, 10, slosh=0.1),
        _summary(4, 20, collisions=3, slosh=0.5),
        _summary(0, 12, spilled=True, slosh=1.2, t=300.0, d=15.0),
        _summary(1, 8, collisions=1, spilled=True, slosh=0.3),
    ]
    a = aggregate(runs)
    hours = (3 * 600 + 300) / 3600
    assert a["runs"] == 4
    assert a["estops_per_hour"]["value"] == pytest.approx(7 / hours, abs=1e-6)
    assert a["docks_per_hour"]["value"] == pytest.approx(50 / hours, abs=1e-6)
    assert a["collided_runs"]["count"] == 2
    assert a["spilled_runs"]["count"] == 2
    assert a["incident_runs"]["count"] == 3
    assert a["incident_runs"]["ci95"] == pytest.approx(list(wilson(3, 4)), abs=1e-6)
    assert a["collisions_total"] == 4
    assert a["distance_m"]["mean"] == pytest.approx(26.25)
    assert a["distance_m"]["total"] == pytest.approx(105.0)
    assert a["slosh_peak_ratio"]["max"] == pytest.approx(1.2)
    assert a["slosh_peak_ratio"]["p95"] == pytest.approx(np.percentile([0.1, 0.5, 1.2, 0.3], 95))
    lo, hi = a["estops_per_hour"]["ci95"]
    assert lo <= a["estops_per_hour"]["value"] <= hi


def test_aggregate_of_no_runs_has_no_figures():
    a = aggregate([])
    assert a["runs"] == 0
    assert a["collided_runs"]["rate"] is None
    assert a["distance_m"]["mean"] is None
    assert a["slosh_peak_ratio"]["max"] is None


def test_a_run_held_at_the_hold_limit_counts_as_stuck():
    # the runner ends a run held after exactly 60 s without progress: that run is stuck,
    # one that stalled 59.9 s is not
    runs = [{"longest_stall_s": 60.0, "estops_in_place": 3}, {"longest_stall_s": 59.9}]
    out = livelock(runs)
    assert out == {"estops_in_place_total": 3, "longest_stall_s": 60.0, "runs_stuck_over_60_s": 1}
