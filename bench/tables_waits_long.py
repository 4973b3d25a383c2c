"""The waits to a first offer of cocktail.yaml against evening.yaml on evenings long enough
for both medians to exist (docs/benchmarks.md, "Waits to a first offer").

A 600 s evening cannot show the cocktail roam's median (its curve never reaches one half),
so this runs both missions on the ballroom's random evenings (``ballroom_random.yaml``) for
``--duration`` seconds, seed by seed, the two missions alternated, each run done exactly as
``waiterbt sweep`` does it (:func:`waiterbt.tools.sweep.run_job`), and appends each run's
summary to a JSON-lines file as it finishes (so a run cut short keeps every finished seed):

    nice -n 10 python bench/tables_waits_long.py run --duration 2400 --seeds 0..199 \\
        --out /tmp/waits_long.jsonl
    python bench/tables_waits_long.py report /tmp/waits_long.jsonl

``report`` pools the seeds both missions finished with the sweep's own aggregates
(:func:`waiterbt.tools.stats.aggregate`: the Kaplan-Meier curve over every guest, bootstrap
over evenings) and prints the figures of the issue's bar.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

MISSIONS = ("missions/cocktail.yaml", "missions/evening.yaml")
WORLD = "missions/worlds/ballroom_random.yaml"


def run(seeds: list[int], duration: float, out: Path, missions: list[str]) -> None:
    from waiterbt.tools.sweep import plan_sweep, run_job

    done = {(r["mission"], r["seed"]) for r in read(out)} if out.exists() else set()
    plans = {m: plan_sweep(m, seeds, [WORLD], duration) for m in missions}
    for i, seed in enumerate(seeds):
        for m in missions:
            if (m, seed) in done:
                continue
            start = time.process_time()
            result = run_job(plans[m].jobs[i])
            if "summary" not in result:
                sys.exit(f"{m} seed {seed}: {result['error']}")
            row = {"mission": m, "seed": seed, "duration": duration}
            row["cpu_s"] = round(time.process_time() - start, 1)
            row["summary"] = result["summary"]
            with out.open("a", encoding="utf-8") as f:
                f.write(json.dumps(row) + "\n")
            print(f"{m} seed {seed}: {row['cpu_s']} s CPU", flush=True)


def read(path: Path) -> list[dict[str, Any]]:
    with path.open(encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


def fmt(v: dict[str, Any]) -> str:
    value = "over {:.0f}".format(v["over_s"]) if v["value"] is None else f"{v['value']:.0f}"
    lo, hi = ("over" if x is None else f"{x:.0f}" for x in v["ci95"])
    return f"{value} s ({lo}-{hi} s)"


def report(path: Path) -> None:
    """Each mission's pooled figures (on the seeds both ran, when both did)."""
    from waiterbt.tools.stats import aggregate

    rows = read(path)
    by = {m: {r["seed"]: r["summary"] for r in rows if r["mission"] == m} for m in MISSIONS}
    ran = [m for m in MISSIONS if by[m]]
    seeds = sorted(set.intersection(*(set(by[m]) for m in ran)))
    durations = sorted({r["duration"] for r in rows})
    print(f"{len(seeds)} evenings (seeds {seeds[0]}..{seeds[-1]}), {durations} s")
    aggs = {m: aggregate([by[m][s] for s in seeds]) for m in ran}
    for m, a in aggs.items():
        curve = a["first_offer_curve"]
        share = a["offered_within_5min"]
        lo, hi = share["ci95"]
        print(f"{m}: guests {curve['guests']}, offered {curve['offered']}")
        print(
            f"  median {fmt(a['wait_first_offer_p50_s'])}, p90 {fmt(a['wait_first_offer_p90_s'])}"
        )
        print(f"  within 5 min {100 * share['value']:.1f} % ({100 * lo:.1f}-{100 * hi:.1f} %)")
        grid, band = curve["grid_s"], curve["survival_ci95"]
        print(f"  not yet offered at {grid[-1]:.0f} s: {band[-1][0]:.3f}-{band[-1][1]:.3f} (95 %)")
        c, s = a["collided_runs"], a["spilled_runs"]
        print(f"  runs collided {c['count']}, spilled {s['count']} (Wilson up to {c['ci95'][1]})")
        e = a["estops_per_hour"]
        print(
            f"  e-stops per hour {e['value']:.1f}, guests offered per hour "
            f"{a['guests_offered_per_hour']['value']:.1f}"
        )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--duration", type=float, default=2400.0)
    r.add_argument("--seeds", default="0..199")
    r.add_argument("--out", type=Path, required=True)
    r.add_argument("--missions", nargs="+", default=list(MISSIONS))
    q = sub.add_parser("report")
    q.add_argument("path", type=Path)
    args = p.parse_args()
    if args.cmd == "run":
        first, last = (int(x) for x in args.seeds.split(".."))
        run(list(range(first, last + 1)), args.duration, args.out, args.missions)
    else:
        report(args.path)


if __name__ == "__main__":
    main()
