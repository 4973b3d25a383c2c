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


# --- the waits to a first offer, pooled over runs (docs/serving.md#waits-that-do-not-saturate)
def _waits_run(waits, seen, t=600.0):
    return {**_summary(0, 0, t=t), "first_offer_waits_s": waits, "first_offer_observed": seen}


def test_every_guest_of_every_run_is_pooled_into_one_curve():
    from waiterbt.core.survival import kaplan_meier
    from waiterbt.tools.stats import first_offer_waits

    runs = [
        _waits_run([10.0, 15.0, 600.0], [True, False, False]),  # one left, one never offered
        _waits_run([20.0, 20.0, 40.0], [True, False, True]),
    ]
    a = first_offer_waits(runs)
    # the same six guests as tests/core/test_survival.py: S = 5/6, 5/8, 5/16 at 10, 20, 40 s
    assert a["first_offer_curve"]["t_s"] == [10.0, 20.0, 40.0]
    assert a["first_offer_curve"]["survival"] == pytest.approx([5 / 6, 5 / 8, 5 / 16], abs=1e-6)
    assert (a["first_offer_curve"]["guests"], a["first_offer_curve"]["offered"]) == (6, 3)
    assert a["wait_first_offer_p50_s"]["value"] == 40.0
    # not reached by the pooled curve; a resample of the second run twice ends at 40 s
    assert a["wait_first_offer_p90_s"] == {"value": None, "ci95": [40.0, None], "over_s": 600.0}
    assert a["offered_within_5min"]["value"] == pytest.approx(11 / 16, abs=1e-6)
    km = kaplan_meier(
        [10.0, 15.0, 600.0, 20.0, 20.0, 40.0], [True, False, False, True, False, True]
    )
    assert a["offered_within_5min"]["value"] == pytest.approx(km.share_by(300.0), abs=1e-6)


def test_the_bootstrap_resamples_whole_runs_against_a_brute_force_loop():
    from waiterbt.core.survival import kaplan_meier
    from waiterbt.tools import stats

    rng = np.random.default_rng(3)
    runs = []
    for _ in range(7):
        k = int(rng.integers(1, 6))
        runs.append((rng.integers(0, 40, k).astype(float) * 10.0, rng.random(k) < 0.6))
    d = np.concatenate([w for w, _ in runs])
    o = np.concatenate([s for _, s in runs])
    run_of = np.repeat(np.arange(len(runs)), [len(w) for w, _ in runs])
    grid = np.arange(0.0, 405.0, 5.0)
    boot = stats._bootstrap_km(d, o, run_of, len(runs), grid)
    idx = np.random.default_rng(stats.BOOTSTRAP_SEED).integers(
        0, len(runs), size=(stats.BOOTSTRAP_RESAMPLES, len(runs))
    )
    for b in (0, 1, 17, 2999):  # a few resamples, each by hand: concatenate the drawn runs
        drawn = [runs[i] for i in idx[b]]
        km = kaplan_meier(
            np.concatenate([w for w, _ in drawn]), np.concatenate([s for _, s in drawn])
        )
        for q in (0.5, 0.9):
            want = km.quantile(q)
            assert boot[q][b] == (np.inf if want is None else want)
        assert boot["within"][b] == pytest.approx(km.share_by(300.0), abs=1e-12)
        assert boot["band"][b] == pytest.approx([km.at(t) for t in grid], abs=1e-12)


def test_guests_of_one_evening_are_not_independent_the_interval_says_so():
    # half the evenings offer every guest at 10 s, half offer nobody: 20 guests each. A curve
    # that took the 400 guests as independent would give 0.45-0.55 for the share within
    # 5 minutes; resampling whole evenings gives about 0.3-0.7.
    runs = [_waits_run([10.0] * 20, [True] * 20) for _ in range(10)]
    runs += [_waits_run([600.0] * 20, [False] * 20) for _ in range(10)]
    from waiterbt.tools.stats import first_offer_waits

    share = first_offer_waits(runs)["offered_within_5min"]
    assert share["value"] == pytest.approx(0.5)
    lo, hi = share["ci95"]
    assert lo < 0.35 and hi > 0.65
    # Greenwood's interval, which takes the 400 guests as independent, is far narrower
    from waiterbt.core.survival import greenwood_interval

    s_lo, s_hi = greenwood_interval([10.0] * 200 + [600.0] * 200, [True] * 200 + [False] * 200, 300)
    assert (1 - s_hi, 1 - s_lo) == pytest.approx((0.452, 0.550), abs=1e-3)
    # the median: reached at 10 s in some resamples, never in others: the upper bound is over
    p50 = first_offer_waits(runs)["wait_first_offer_p50_s"]
    assert p50["value"] == 10.0 and p50["ci95"] == [10.0, None]


def test_aggregate_reports_the_waits_only_when_every_run_has_them():
    base = {"serves": 2, "offers": 1, "guests_offered": 1, "drinks_served": 1}
    base |= {"wasted_docks": 1, "longest_wait_s": 600.0}
    with_waits = [{**_waits_run([10.0], [True]), **base} for _ in range(3)]
    assert aggregate(with_waits)["wait_first_offer_p50_s"]["value"] == 10.0
    without = [{**_summary(0, 0), **base} for _ in range(3)]
    assert "wait_first_offer_p50_s" not in aggregate(without)


def test_runs_in_which_nobody_is_offered_a_drink_have_no_quantile():
    from waiterbt.tools.stats import first_offer_waits

    a = first_offer_waits([_waits_run([5.0, 5.0], [False, False]) for _ in range(3)])
    assert a["wait_first_offer_p50_s"] == {"value": None, "ci95": [None, None], "over_s": 5.0}
    assert a["offered_within_5min"] == {"value": 0.0, "ci95": [0.0, 0.0]}
    assert a["first_offer_curve"]["t_s"] == [] and a["first_offer_curve"]["offered"] == 0
