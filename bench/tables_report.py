"""The table-service figures of runs kept as summary files (``waiterbt run --summary``, one
``SEED.json`` per run in a folder), with the sweep's own aggregates and intervals
(:func:`waiterbt.tools.stats.aggregate`; docs/benchmarks.md, "Table service"):

    python bench/tables_report.py DIR [DIR2]

With two folders (multi-stop and one table per trip on the same world), only the seeds both
have are counted, and the ratio of their orders delivered per hour is printed with the 95 %
percentile bootstrap of ``bench/tables_ratio.py`` (each folder's runs resampled on their own),
with the bootstrap that resamples the seeds as pairs (the same seed is the same orders and
guests for both), and the ratio's ceiling: every order placed delivered by multi-stop.

With ``--paired`` (two folders of the same mission and world, before and after a change),
the differences second minus first of the share of the first 480 s delivered and of the
pooled order-to-table p50 and p95 are printed with the 95 % bootstrap that resamples the
seeds as pairs (4000 resamples; a p95 the pooled curve does not reach counts as the longest
time seen, so a difference to it is a bound):

    python bench/tables_report.py --paired BEFORE AFTER
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from waiterbt.core.survival import kaplan_meier
from waiterbt.tools.stats import aggregate


def read(folder: Path) -> dict[int, dict[str, Any]]:
    out = {}
    for path in folder.glob("*.json"):
        if path.stem.isdigit():
            with path.open(encoding="utf-8") as f:
                out[int(path.stem)] = json.load(f)
    return out


def pct(share: dict[str, Any], n: int) -> str:
    lo, hi = share["ci95"]
    k, rate = share["count"], share["rate"] or 0.0
    return f"{k} of {n} = {100 * rate:.1f} % (Wilson {100 * lo:.1f}-{100 * hi:.1f} %)"


def sec(v: dict[str, Any]) -> str:
    lo, hi = ("over" if x is None else f"{x:.0f}" for x in v["ci95"])
    value = "over the evening" if v["value"] is None else f"{v['value']:.0f} s"
    return f"{value} (bootstrap {lo}-{hi} s)"


def report(name: str, runs: list[dict[str, Any]]) -> dict[str, Any]:
    a = aggregate(runs)
    t = a["table_service"]
    oph = t["orders_per_hour"]
    print(f"## {name}: {a['runs']} runs, {a['status']}")
    print(f"orders placed {t['orders']}")
    due = sum(int(r["orders_due"]) for r in runs)
    print(f"placed in the first 480 s, delivered: {pct(t['orders_due_delivered'], due)}")
    print(f"all delivered by the end: {pct(t['orders_delivered'], t['orders'])}")
    print(f"order-to-table p50 {sec(t['order_to_table_p50_s'])}")
    print(f"order-to-table p95 {sec(t['order_to_table_p95_s'])}")
    print(
        f"orders delivered per hour {oph['value']:.1f} ({oph['ci95'][0]:.1f}-{oph['ci95'][1]:.1f})"
    )
    c, s = a["collided_runs"], a["spilled_runs"]
    print(
        f"runs collided {c['count']}, spilled {s['count']}"
        f" (Wilson up to {100 * c['ci95'][1]:.1f} %)"
    )
    m = t["runs_every_glass_in_margin"]
    print(
        f"delivered glass slosh max {t['delivered_glass_slosh_max']},"
        f" every glass in margin in {m['count']} of {len(runs)} runs"
    )
    e = a["estops_per_hour"]
    print(f"e-stops per hour {e['value']:.0f} ({e['ci95'][0]:.0f}-{e['ci95'][1]:.0f})")
    return a


def quantile_s(runs: list[dict[str, Any]], q: float) -> float:
    """The pooled Kaplan-Meier quantile of the runs' order-to-table times (s); the longest
    time seen when the curve does not get there."""
    times, seen = [], []
    for r in runs:
        end = r["sim_time_s"]
        for at, _table, _drinks, handed in r["order_log"]:
            times.append((end if handed is None else handed) - at)
            seen.append(handed is not None)
    value = kaplan_meier(times, seen).quantile(q)
    return max(times, default=0.0) if value is None else value


def differences(before: list[dict[str, Any]], after: list[dict[str, Any]]) -> None:
    """The paired bootstrap of the after - before differences (the module docstring)."""
    n = len(before)
    rng = np.random.default_rng(0)
    picks = rng.integers(0, n, size=(4000, n))

    def share(runs: list[dict[str, Any]], idx: np.ndarray) -> float:
        due = sum(runs[i]["orders_due"] for i in idx)
        return sum(runs[i]["orders_due_delivered"] for i in idx) / due if due else 0.0

    every = np.arange(n)
    d = share(after, every) - share(before, every)
    ds = [share(after, i) - share(before, i) for i in picks]
    lo, hi = np.percentile(ds, [2.5, 97.5])
    print(
        f"paired by seed, after - before: first 480 s delivered {100 * d:+.1f} points "
        f"(95 % bootstrap {100 * lo:+.1f} to {100 * hi:+.1f})"
    )
    for q in (0.5, 0.95):
        d = quantile_s(after, q) - quantile_s(before, q)
        ds = [
            quantile_s([after[k] for k in i], q) - quantile_s([before[k] for k in i], q)
            for i in picks
        ]
        lo, hi = np.percentile(ds, [2.5, 97.5])
        print(
            f"  order-to-table p{round(100 * q)} {d:+.0f} s "
            f"(95 % bootstrap {lo:+.0f} to {hi:+.0f} s)"
        )


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(
        description="The table-service figures of folders of summaries (SEED.json)."
    )
    parser.add_argument("folders", nargs="+", metavar="DIR", help="one or two folders")
    parser.add_argument(
        "--paired", action="store_true", help="before and after: the differences by seed"
    )
    args = parser.parse_args(argv)
    folders: list[str] = args.folders
    pair = args.paired
    if len(folders) > 2 or (pair and len(folders) != 2):
        parser.error("give one folder, or two (with --paired: exactly two)")
    for f in folders:
        if not Path(f).is_dir():
            parser.error(f"{f}: not a folder")
    runs = [read(Path(f)) for f in folders]
    seeds = sorted(set.intersection(*(set(r) for r in runs)))
    if not seeds:
        parser.error(f"no SEED.json summaries common to {', '.join(folders)}")
    print(f"seeds {seeds[0]}..{seeds[-1]} ({len(seeds)})")
    for folder, r in zip(folders, runs, strict=True):
        report(folder, [r[s] for s in seeds])
    if pair and len(runs) == 2:
        differences([runs[0][s] for s in seeds], [runs[1][s] for s in seeds])
        return
    if len(runs) == 2:
        a, b = (np.array([r[s]["orders_delivered"] for s in seeds], float) for r in runs)
        ha, hb = (np.array([r[s]["sim_time_s"] / 3600 for s in seeds]) for r in runs)
        rng = np.random.default_rng(0)
        ia = rng.integers(0, len(a), size=(4000, len(a)))
        ib = rng.integers(0, len(b), size=(4000, len(b)))
        ratios = (a[ia].sum(1) / ha[ia].sum(1)) / (b[ib].sum(1) / hb[ib].sum(1))
        lo, hi = np.percentile(ratios, [2.5, 97.5])
        ratio = (a.sum() / ha.sum()) / (b.sum() / hb.sum())
        print(f"ratio of orders delivered per hour {ratio:.2f} (95 % bootstrap {lo:.2f}-{hi:.2f})")
        # the same seeds are the same orders and guests: resampled together, as pairs
        paired = (a[ia].sum(1) / ha[ia].sum(1)) / (b[ia].sum(1) / hb[ia].sum(1))
        plo, phi = np.percentile(paired, [2.5, 97.5])
        print(f"  paired by seed: 95 % bootstrap {plo:.2f}-{phi:.2f}")
        # what one table per trip leaves for multi-stop to win: every order placed, delivered
        placed = sum(r[s]["orders"] for s in seeds for r in runs[1:])
        print(f"  at most {placed / b.sum():.2f} x (multi-stop delivering every order placed)")


if __name__ == "__main__":
    main(sys.argv[1:])
