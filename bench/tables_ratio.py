"""Orders delivered per hour of two table-service sweeps, and their ratio with a 95 % interval
(percentile bootstrap over the runs of each sweep, resampled independently; docs/benchmarks.md).

    python bench/tables_ratio.py multi.csv single.csv
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np


def rates(path: str) -> tuple[np.ndarray, np.ndarray]:
    with open(path, encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    delivered = np.array([float(r["orders_delivered"]) for r in rows])
    hours = np.array([float(r["sim_time_s"]) / 3600.0 for r in rows])
    return delivered, hours


def main(multi: str, single: str) -> None:
    (a, ha), (b, hb) = rates(multi), rates(single)
    rng = np.random.default_rng(0)
    ia = rng.integers(0, len(a), size=(4000, len(a)))
    ib = rng.integers(0, len(b), size=(4000, len(b)))
    ratios = (a[ia].sum(1) / ha[ia].sum(1)) / (b[ib].sum(1) / hb[ib].sum(1))
    lo, hi = np.percentile(ratios, [2.5, 97.5])
    ra, rb = a.sum() / ha.sum(), b.sum() / hb.sum()
    print(f"{multi}: {ra:.1f} orders/h over {len(a)} runs; {single}: {rb:.1f} over {len(b)} runs")
    print(f"ratio {ra / rb:.2f} (95 % bootstrap {lo:.2f}-{hi:.2f})")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(
        description="Orders delivered per hour of two table-service sweeps, and their ratio."
    )
    parser.add_argument("multi", metavar="MULTI.csv", help="the multi-stop sweep's --out")
    parser.add_argument("single", metavar="SINGLE.csv", help="one table per trip's --out")
    args = parser.parse_args(sys.argv[1:])
    for path in (args.multi, args.single):
        if not Path(path).is_file():
            parser.error(f"{path}: no such file")
    main(args.multi, args.single)
