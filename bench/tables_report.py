"""The table-service figures of runs kept as summary files (``waiterbt run --summary``, one
``SEED.json`` per run in a folder), with the sweep's own aggregates and intervals
(:func:`waiterbt.tools.stats.aggregate`; docs/benchmarks.md, "Table service"):

    python bench/tables_report.py DIR [DIR2]

With two folders (multi-stop and one table per trip on the same world), only the seeds both
have are counted, and the ratio of their orders delivered per hour is printed with the 95 %
percentile bootstrap of ``bench/tables_ratio.py`` (each folder's runs resampled on their own),
with the bootstrap that resamples the seeds as pairs (the same seed is the same orders and
guests for both), and the ratio's ceiling: every order placed delivered by multi-stop.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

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


def main(folders: list[str]) -> None:
    runs = [read(Path(f)) for f in folders]
    seeds = sorted(set.intersection(*(set(r) for r in runs)))
    print(f"seeds {seeds[0]}..{seeds[-1]} ({len(seeds)})")
    for folder, r in zip(folders, runs, strict=True):
        report(folder, [r[s] for s in seeds])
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
