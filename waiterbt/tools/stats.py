"""Safety figures of many runs: rates with Wilson intervals, means with bootstrap intervals.

:func:`aggregate` turns a list of run summaries (docs/architecture.md#summary-and-trace) into
the figures ``waiterbt sweep`` reports. Intervals are 95 %:

- a share of runs (runs that collided, spilled, either) -- the Wilson score interval, which
  stays inside [0, 1] and is honest at 0 of n;
- a mean over runs (distance per run) or a pooled rate (e-stops and docks per hour of
  simulated time: the total count over the total hours) -- the percentile bootstrap over
  runs, :data:`BOOTSTRAP_RESAMPLES` resamples from a fixed generator, so the same runs always
  give the same interval;
- the waits to a first offer (``docs/serving.md#waits-that-do-not-saturate``): every guest
  of every run pooled into one Kaplan–Meier curve, its median, 90th percentile and share
  offered within 5 minutes, with percentile-bootstrap intervals that resample whole runs
  (a cluster bootstrap: the guests of one evening share one robot and are not independent,
  so Greenwood's formula, which assumes they are, would give intervals too narrow).
"""

from __future__ import annotations

import math
from collections import Counter
from typing import Any

import numpy as np

from waiterbt.core.survival import kaplan_meier

#: the standard normal quantile of 97.5 %: two-sided 95 % intervals
Z95 = 1.959963984540054
BOOTSTRAP_RESAMPLES = 4000
BOOTSTRAP_SEED = 0
INTERVALS = (
    "95 %: Wilson score interval for shares of runs; percentile bootstrap over runs "
    f"({BOOTSTRAP_RESAMPLES} resamples, generator seed {BOOTSTRAP_SEED}) for means, "
    "per-hour rates and the pooled Kaplan-Meier waits to a first offer (whole runs resampled)"
)
#: the share of guests offered a drink within this long of their arrival (s)
WITHIN_S = 300.0
#: the waits' quantiles reported: (key, q)
WAIT_QUANTILES = (("wait_first_offer_p50_s", 0.5), ("wait_first_offer_p90_s", 0.9))
#: the pooled curve's pointwise band is given every this many seconds (s)
CURVE_STEP_S = 5.0
# 1 - S(t) is a product of floats: the same allowance as waiterbt.core.survival
_EPS = 1e-12


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a proportion ``k`` of ``n``."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (max(0.0, centre - half), min(1.0, centre + half))


def bootstrap_ratio(num: np.ndarray, den: np.ndarray) -> tuple[float, float]:
    """95 % percentile bootstrap interval of ``sum(num) / sum(den)``, resampling runs.

    With ``den`` all ones this is the interval of the mean of ``num``.
    """
    n = len(num)
    if n == 0:
        return (math.nan, math.nan)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    idx = rng.integers(0, n, size=(BOOTSTRAP_RESAMPLES, n))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = num[idx].sum(axis=1) / den[idx].sum(axis=1)
    lo, hi = np.nanpercentile(ratios, [2.5, 97.5])
    return (float(lo), float(hi))


def aggregate(summaries: list[dict[str, Any]]) -> dict[str, Any]:
    """The sweep's figures from the runs' summaries (any order)."""
    n = len(summaries)
    collided = [s for s in summaries if s["collisions"] > 0]
    spilled = [s for s in summaries if s["spilled"]]
    either = [s for s in summaries if s["collisions"] > 0 or s["spilled"]]
    hours = np.array([s["sim_time_s"] / 3600.0 for s in summaries], dtype=float)
    ones = np.ones(n)
    out: dict[str, Any] = {
        "runs": n,
        "status": dict(sorted(Counter(s["status"] for s in summaries).items())),
        "sim_time_h": _r(hours.sum()),
        "collided_runs": _share(len(collided), n),
        "spilled_runs": _share(len(spilled), n),
        "incident_runs": _share(len(either), n),
        "collisions_total": sum(s["collisions"] for s in summaries),
        "outcomes": outcome_counts(summaries),
        "held_runs": _share(sum(s["status"] == "held" for s in summaries), n),
        "livelock": livelock(summaries),
    }
    for key, field in (("estops_per_hour", "estops"), ("docks_per_hour", "docks")):
        counts = np.array([s[field] for s in summaries], dtype=float)
        value = counts.sum() / hours.sum() if n and hours.sum() > 0 else math.nan
        out[key] = {"value": _r(value), "ci95": _pair(bootstrap_ratio(counts, hours))}
    distance = np.array([s["distance_m"] or 0.0 for s in summaries], dtype=float)
    out["distance_m"] = {
        "mean": _r(distance.mean()) if n else None,
        "ci95": _pair(bootstrap_ratio(distance, ones)),
        "total": _r(distance.sum()),
    }
    slosh = np.array(
        [s["slosh_peak_ratio"] for s in summaries if s.get("slosh_peak_ratio") is not None]
    )
    out["slosh_peak_ratio"] = {
        "max": _r(slosh.max()) if len(slosh) else None,
        "p95": _r(np.percentile(slosh, 95)) if len(slosh) else None,
    }
    if n and all("offers" in s for s in summaries):
        out.update(serving(summaries, hours))
    if n and all("orders" in s for s in summaries):
        out["table_service"] = table_service(summaries, hours)
    out["intervals"] = INTERVALS
    return out


#: the statuses that are not a success (docs/outcomes.md), in the order the report lists them
NOT_SUCCESS = ("failure", "collided", "spilled", "held", "fault", "interrupted", "error")
#: a run whose robot stalled this long or longer (s, mission time: the runner's hold limit,
#: after which it ends the run ``held``) counts as stuck
STUCK_S = 60.0


def outcome_counts(summaries: list[dict[str, Any]]) -> dict[str, int]:
    """How many runs ended with each status that is not a success (every kind, even 0)."""
    counts = Counter(s["status"] for s in summaries)
    return {status: counts.get(status, 0) for status in NOT_SUCCESS}


def livelock(summaries: list[dict[str, Any]]) -> dict[str, Any]:
    """E-stops without progress and stalls: the figures that show a roam stuck in place."""
    stalls = [float(s.get("longest_stall_s") or 0.0) for s in summaries]
    return {
        "estops_in_place_total": sum(int(s.get("estops_in_place") or 0) for s in summaries),
        "longest_stall_s": _r(max(stalls)) if stalls else None,
        "runs_stuck_over_60_s": sum(x >= STUCK_S - 1e-9 for x in stalls),
    }


#: serving figures pooled per hour of simulated time (``docs/serving.md``)
SERVING_RATES = (
    ("offers_per_hour", "offers"),
    ("guests_offered_per_hour", "guests_offered"),
    ("drinks_per_hour", "drinks_served"),
    ("wasted_docks_per_hour", "wasted_docks"),
)


def serving(summaries: list[dict[str, Any]], hours: np.ndarray) -> dict[str, Any]:
    """The serving figures of runs whose summaries carry them (the simulator's): pooled
    rates per hour and the mean longest wait, each with its bootstrap interval, and the
    share of serves that were wasted docks."""
    out: dict[str, Any] = {}
    total_h = hours.sum()
    for key, field in SERVING_RATES:
        counts = np.array([s[field] for s in summaries], dtype=float)
        value = counts.sum() / total_h if total_h > 0 else math.nan
        out[key] = {"value": _r(value), "ci95": _pair(bootstrap_ratio(counts, hours))}
    wait = np.array([s["longest_wait_s"] for s in summaries], dtype=float)
    out["longest_wait_s"] = {
        "mean": _r(wait.mean()),
        "ci95": _pair(bootstrap_ratio(wait, np.ones(len(wait)))),
        "max": _r(wait.max()),
    }
    if all("first_offer_waits_s" in s for s in summaries):
        out.update(first_offer_waits(summaries))
    wasted = sum(int(s["wasted_docks"]) for s in summaries)
    serves = sum(int(s["serves"]) for s in summaries)
    out["wasted_dock_share"] = _share(wasted, serves)
    return out


def first_offer_waits(summaries: list[dict[str, Any]]) -> dict[str, Any]:
    """The waits to a first offer of every guest of every run, pooled into one curve.

    Point estimates are the pooled Kaplan–Meier curve's; each interval is the percentile
    bootstrap over runs (:data:`BOOTSTRAP_RESAMPLES` resamples of whole runs with their
    guests, the generator :func:`bootstrap_ratio` uses). A quantile the curve never reaches
    is None, and so is a bound of its interval that more than 2.5 % of the resamples do not
    reach: both read "over ``over_s`` s", the longest any guest was followed.
    """
    waits = [np.asarray(s["first_offer_waits_s"], dtype=float) for s in summaries]
    seen = [np.asarray(s["first_offer_observed"], dtype=bool) for s in summaries]
    d = np.concatenate(waits) if waits else np.zeros(0)
    o = np.concatenate(seen) if seen else np.zeros(0, dtype=bool)
    run_of = np.repeat(np.arange(len(summaries)), [len(w) for w in waits])
    km = kaplan_meier(d.tolist(), o.tolist())
    horizon = float(d.max()) if len(d) else 0.0
    grid = np.arange(0.0, horizon + CURVE_STEP_S, CURVE_STEP_S)
    boot = _bootstrap_km(d, o, run_of, len(summaries), grid)
    out: dict[str, Any] = {}
    for key, q in WAIT_QUANTILES:
        value = km.quantile(q)
        out[key] = {
            "value": None if value is None else _r(value),
            "ci95": [_finite(x) for x in _percentiles(boot[q])],
            "over_s": _r(horizon),
        }
    share = km.share_by(WITHIN_S) if km.n else math.nan
    out["offered_within_5min"] = {
        "value": _r(share),
        "ci95": _pair(_percentiles(boot["within"])),
    }
    lo, hi = _percentiles(boot["band"])
    out["first_offer_curve"] = {
        "guests": km.n,
        "offered": km.events,
        "t_s": [_r(t) for t in km.times],
        "survival": [_r(x) for x in km.survival],
        "grid_s": [_r(t) for t in grid],
        "survival_ci95": [[_r(a), _r(b)] for a, b in zip(lo, hi, strict=True)],
    }
    return out


def _bootstrap_km(
    d: np.ndarray, o: np.ndarray, run_of: np.ndarray, runs: int, grid: np.ndarray
) -> dict[Any, np.ndarray]:
    """Kaplan–Meier curves of resampled runs, all at once, as weighted curves.

    A resample of runs is a weight per run (how many times it was drawn), so each guest's
    weight is its run's; the curve of a resample has its steps at (a subset of) the pooled
    data's event times. Returns, per resample, each quantile of :data:`WAIT_QUANTILES`
    (inf: not reached), ``1 - S(WITHIN_S)`` and S on ``grid`` (rows: resamples).
    """
    out: dict[Any, np.ndarray] = {}
    if runs == 0 or len(d) == 0:
        nan = np.full((1, max(len(grid), 1)), math.nan)
        return {
            **{q: np.full(1, math.inf) for _, q in WAIT_QUANTILES},
            "within": nan[:, 0],
            "band": nan,
        }
    order = np.lexsort((~o, d))  # by time, events before censorings at a tie
    d, o, run_of = d[order], o[order], run_of[order]
    times = np.unique(d[o])
    first = np.searchsorted(d, times, side="left")
    last = np.searchsorted(d, times, side="right")
    at_within = int(np.searchsorted(times, WITHIN_S, side="right"))
    at_grid = np.searchsorted(times, grid, side="right")
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    idx = rng.integers(0, runs, size=(BOOTSTRAP_RESAMPLES, runs))
    parts: dict[Any, list[np.ndarray]] = {q: [] for _, q in WAIT_QUANTILES}
    parts["within"], parts["band"] = [], []
    for chunk in np.array_split(idx, max(1, BOOTSTRAP_RESAMPLES // 250)):
        counts = np.stack([np.bincount(row, minlength=runs) for row in chunk]).astype(float)
        w = counts[:, run_of]  # (resamples, guests), in time order
        zero = np.zeros((len(w), 1))
        cw = np.concatenate([zero, np.cumsum(w, axis=1)], axis=1)
        ce = np.concatenate([zero, np.cumsum(w * o, axis=1)], axis=1)
        at_risk = cw[:, -1:] - cw[:, first]
        ended = ce[:, last] - ce[:, first]
        with np.errstate(divide="ignore", invalid="ignore"):
            factor = np.where(at_risk > 0, 1.0 - ended / at_risk, 1.0)
        surv = np.cumprod(factor, axis=1)
        padded = np.concatenate([np.ones((len(w), 1)), surv], axis=1)  # S before the first
        for _, q in WAIT_QUANTILES:
            reached = (1.0 - surv) >= q - _EPS
            if not len(times):  # nobody was ever offered a drink: no quantile is reached
                parts[q].append(np.full(len(w), math.inf))
                continue
            hit = reached.any(axis=1)
            parts[q].append(np.where(hit, times[np.argmax(reached, axis=1)], math.inf))
        parts["within"].append(1.0 - padded[:, at_within])
        parts["band"].append(padded[:, at_grid])
    for key, chunks in parts.items():
        out[key] = np.concatenate(chunks)
    return out


def _percentiles(values: np.ndarray) -> tuple[Any, Any]:
    """The 2.5 % and 97.5 % points of the resamples (columns: each separately).

    The inverted empirical distribution (no interpolation), so a resample that never reaches
    a quantile (inf) gives an upper bound of inf rather than a mix of numbers and inf.
    """
    ordered = np.sort(values, axis=0)
    n = len(ordered)
    lo = ordered[max(0, math.ceil(0.025 * n) - 1)]
    hi = ordered[max(0, math.ceil(0.975 * n) - 1)]
    return lo, hi


def _finite(value: float) -> float | None:
    return None if math.isinf(value) or math.isnan(value) else _r(value)


def _share(k: int, n: int) -> dict[str, Any]:
    return {"count": k, "rate": _r(k / n) if n else None, "ci95": _pair(wilson(k, n))}


def _pair(pair: tuple[float, float]) -> list[float | None]:
    return [_r(pair[0]), _r(pair[1])]


def _r(value: float) -> float | None:
    value = float(value)
    return None if math.isnan(value) or math.isinf(value) else round(value, 6)


# --- table service (docs/serving.md#table-service) ----------------------------------------------
TABLE_FIELDS = (
    "orders",
    "orders_delivered",
    "drinks_delivered",
    "orders_due",
    "orders_due_delivered",
    "order_to_table_p50_s",
    "order_to_table_p95_s",
    "orders_per_hour",
    "delivered_glass_slosh_max",
    "delivered_glasses_in_margin",
)
#: resamples of the bootstrap of the pooled order-to-table quantiles (a Kaplan-Meier curve
#: each: fewer than the other intervals' 4000, same generator seed)
ORDER_RESAMPLES = 1000


def _order_times(summary: dict[str, Any]) -> tuple[list[float], list[bool]]:
    """One run's orders as (order-to-table time, delivered): an order not delivered is
    censored at the run's end."""
    end = float(summary["sim_time_s"])
    times, seen = [], []
    for at, _table, _drinks, handed in summary.get("order_log") or []:
        times.append((handed if handed is not None else end) - at)
        seen.append(handed is not None)
    return times, seen


def _quantiles(times: list[float], seen: list[bool]) -> tuple[float, float]:
    """p50 and p95 of the Kaplan-Meier curve (inf: the curve never gets there)."""
    curve = kaplan_meier(times, seen)
    out = []
    for q in (0.5, 0.95):
        value = curve.quantile(q)
        out.append(math.inf if value is None else value)
    return out[0], out[1]


def table_service(summaries: list[dict[str, Any]], hours: np.ndarray) -> dict[str, Any]:
    """The table-service figures of runs in a world with orders: the orders delivered per
    hour (pooled, bootstrap), the shares delivered -- of all orders and of those due (placed
    at least 120 s before the run's end) -- with Wilson intervals over orders, the pooled
    Kaplan-Meier p50 and p95 of the order-to-table time (undelivered orders censored at
    their run's end; None: "over the longest time seen") with a bootstrap over runs, and the
    delivered glasses' slosh peaks."""
    total_h = hours.sum()
    out: dict[str, Any] = {}
    for key, field in (
        ("orders_per_hour", "orders_delivered"),
        ("drinks_per_hour", "drinks_delivered"),
    ):
        counts = np.array([s[field] for s in summaries], dtype=float)
        value = counts.sum() / total_h if total_h > 0 else math.nan
        out[key] = {"value": _r(value), "ci95": _pair(bootstrap_ratio(counts, hours))}
    placed = sum(int(s["orders"]) for s in summaries)
    out["orders"] = placed
    out["orders_delivered"] = _share(sum(int(s["orders_delivered"]) for s in summaries), placed)
    due = sum(int(s["orders_due"]) for s in summaries)
    out["orders_due_delivered"] = _share(
        sum(int(s["orders_due_delivered"]) for s in summaries), due
    )
    per_run = [_order_times(s) for s in summaries]
    times = [t for ts, _ in per_run for t in ts]
    seen = [o for _, os in per_run for o in os]
    p50, p95 = _quantiles(times, seen) if times else (math.inf, math.inf)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    draws = []
    for idx in rng.integers(0, len(per_run), size=(ORDER_RESAMPLES, len(per_run))):
        ts = [t for i in idx for t in per_run[i][0]]
        os_ = [o for i in idx for o in per_run[i][1]]
        draws.append(_quantiles(ts, os_) if ts else (math.inf, math.inf))
    arr = np.array(draws, dtype=float)
    for name, value, col in (("order_to_table_p50_s", p50, 0), ("order_to_table_p95_s", p95, 1)):
        # no interpolation: a resample whose curve never gets there is inf, kept as it is
        lo = np.percentile(arr[:, col], 2.5, method="lower")
        hi = np.percentile(arr[:, col], 97.5, method="higher")
        out[name] = {"value": _r(value), "ci95": [_r(lo), _r(hi)]}
    peaks = [s["delivered_glass_slosh_max"] for s in summaries if s["delivered_glass_slosh_max"]]
    out["delivered_glass_slosh_max"] = _r(max(peaks)) if peaks else None
    out["runs_every_glass_in_margin"] = _share(
        sum(bool(s["delivered_glasses_in_margin"]) for s in summaries), len(summaries)
    )
    return out
