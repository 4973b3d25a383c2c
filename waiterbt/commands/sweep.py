"""Run a mission in the simulator over many seeds (and worlds) in parallel, and gate on them.

Every (seed, world) pair is one run, done exactly as ``waiterbt run MISSION --seed S
[--world W] [--duration D]`` would do it; a randomised world is a different evening per seed.
Runs go to one worker process per core (``--workers``) or to a Dask cluster
(``--scheduler tcp://HOST:PORT``, needs the 'cluster' extra). Each finished run is one row of
``--out`` (CSV); ``--summary`` gets the aggregates as JSON.

Exit codes: 0 every run was a success (``success`` or ``completed``, as ``waiterbt run`` exits
0); 1 at least one was not: it collided or spilled (an ``incident:`` line), or it ended held,
failed, faulted or in any other status (a ``not a success:`` line), each listed with the
command that replays it; 2 a bad mission/world/robot file or option (checked before any run
starts); 130 interrupted by Ctrl-C (the finished rows are kept).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from waiterbt.commands.progress import RunsProgress
from waiterbt.core.options import positive_int, seconds
from waiterbt.runtime.summary import interval_text


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("mission", metavar="MISSION.yaml", help="the mission file")
    parser.add_argument(
        "--seeds", required=True, metavar="N|A..B", help="seeds 0..N-1, or A..B inclusive"
    )
    parser.add_argument(
        "--world",
        action="extend",
        nargs="+",
        default=[],
        metavar="FILE",
        help="world(s): shipped names or files; every seed runs in each (default: the mission's)",
    )
    parser.add_argument(
        "--duration", type=seconds, metavar="TIME", help="stop each run after TIME (s or '5 min')"
    )
    parser.add_argument(
        "--workers",
        type=positive_int,
        metavar="K",
        help="local worker processes (default: one per core)",
    )
    parser.add_argument(
        "--scheduler", metavar="ADDRESS", help="run on a Dask cluster, e.g. tcp://host:8786"
    )
    parser.add_argument("--out", metavar="FILE.csv", help="one CSV row per run, as runs finish")
    parser.add_argument("--summary", metavar="FILE.json", help="write the aggregates as JSON")
    parser.add_argument("--quiet", action="store_true", help="no progress, no report")


def run(args: argparse.Namespace) -> int:
    from waiterbt.core.errors import UsageError
    from waiterbt.tools.sweep import parse_seeds, plan_sweep, run_sweep

    if args.workers is not None and args.workers < 1:
        raise UsageError("--workers must be at least 1")
    plan = plan_sweep(args.mission, parse_seeds(args.seeds), args.world, args.duration)
    progress = None if args.quiet else RunsProgress("sweep", "not a success")
    result = run_sweep(plan, args.workers, args.scheduler, args.out, progress)
    if progress is not None:
        progress.done()
    summary = result.summary()
    if args.summary:
        Path(args.summary).parent.mkdir(parents=True, exist_ok=True)
        Path(args.summary).write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    if not args.quiet:
        print(report(summary))
    for record in result.not_successes:
        s = record.summary
        replay = result.replay(record)
        if not record.incident:
            print(f"not a success: seed {record.seed}: {s['status']}; replay: {replay}")
            continue
        what = f"{s['collisions']} collision{'s' if s['collisions'] != 1 else ''}"
        if s["spilled"]:
            what = "spilled" if not s["collisions"] else what + ", spilled"
        print(f"incident: seed {record.seed}: {what}; replay: {replay}")
    if result.interrupted:
        where = f"results in {args.out}" if args.out else "no --out file"
        planned = len(plan.jobs)
        print(
            f"waiterbt sweep: interrupted after {len(result.records)} of {planned} runs; {where}",
            file=sys.stderr,
        )
    return result.exit_code


def report(s: dict) -> str:
    """A few lines for a person; the JSON summary has everything."""

    def share(key: str) -> str:
        v = s[key]
        lo, hi = v["ci95"]
        rate = 100 * (v["rate"] or 0.0)
        ci = f"95 % Wilson {100 * lo:.1f}-{100 * hi:.1f} %"
        return f"{v['count']} of {s['runs']} = {rate:.1f} % ({ci})"

    def rate(key: str) -> str:
        v = s[key]
        if v["value"] is None:
            return "-"
        lo, hi = v["ci95"]
        return f"{v['value']:.1f} (95 % bootstrap {_num(lo, 1)}-{_num(hi, 1)})"

    worlds = ", ".join(w or "the mission's" for w in s["worlds"])
    seeds = s["seeds"]
    duration = f"{s['duration_s']:g} s" if s["duration_s"] else "the mission's duration"
    lines = [
        f"{s['mission']}: {s['runs']} of {s['planned']} runs (seeds {seeds[0]}..{seeds[-1]},"
        f" world {worlds}, {duration}) in {s['wall_time_s']:.1f} s wall,"
        f" {s['runs_per_minute']:.1f} runs/min on {s['workers']}",
    ]
    if s["runs"]:
        d, slosh = s["distance_m"], s["slosh_peak_ratio"]
        lines += [
            f"  runs with a collision  {share('collided_runs')}, {s['collisions_total']} in all",
            f"  runs with a spill      {share('spilled_runs')}",
            f"  e-stops per hour       {rate('estops_per_hour')}",
            f"  docks per hour         {rate('docks_per_hour')}",
            f"  distance per run       {d['mean']:.2f} m (95 % bootstrap"
            f" {_num(d['ci95'][0])}-{_num(d['ci95'][1])}), {d['total']:.0f} m in all",
        ]
        if "offers_per_hour" in s:
            w = s["longest_wait_s"]
            lines += [
                f"  guests offered/hour    {rate('guests_offered_per_hour')}",
                f"  drinks served/hour     {rate('drinks_per_hour')}",
                f"  wasted docks/hour      {rate('wasted_docks_per_hour')}",
                f"  longest wait per run   {w['mean']:.0f} s (95 % bootstrap"
                f" {_num(w['ci95'][0], 0)}-{_num(w['ci95'][1], 0)}), max {w['max']:.0f} s"
                " (no target: it saturates)",
            ]
            lines += first_offer_lines(s)
        if "table_service" in s:
            lines += table_lines(s["table_service"])
        if slosh["max"] is not None:
            lines.append(
                f"  slosh peak             max {100 * slosh['max']:.0f} % of freeboard,"
                f" 95th percentile {100 * slosh['p95']:.0f} %"
            )
        statuses = ", ".join(f"{k} {n}" for k, n in s["status"].items())
        lines.append(f"  run status             {statuses}")
        outcomes = ", ".join(f"{k} {n}" for k, n in s["outcomes"].items())
        lines.append(f"  not a success          {outcomes}")
        ll = s["livelock"]
        stuck = ll["runs_stuck_over_60_s"]
        lines.append(
            f"  livelock               {ll['estops_in_place_total']} e-stops in place,"
            f" longest stall {_num(ll['longest_stall_s'], 0)} s,"
            f" {stuck} run{'' if stuck == 1 else 's'} stuck 60 s or more"
        )
    return "\n".join(lines)


def first_offer_lines(s: dict) -> list[str]:
    """The report's lines on the pooled waits to a first offer (none without them)."""
    if "wait_first_offer_p50_s" not in s:
        return []
    curve = s["first_offer_curve"]
    lines = [
        f"  waits to first offer   {curve['offered']} of {curve['guests']} guests offered"
        " (Kaplan-Meier, every guest of every run; 95 % bootstrap over runs)"
    ]
    for key, name in (("wait_first_offer_p50_s", "median"), ("wait_first_offer_p90_s", "p90")):
        v = s[key]
        over = v["over_s"] or 0.0
        lines.append(f"    {name:<20} {interval_text(v, over)}")
    share = s["offered_within_5min"]
    lo, hi = share["ci95"]
    if share["value"] is not None:
        lines.append(
            f"    offered within 5 min {100 * share['value']:.1f} %"
            f" ({_num(None if lo is None else 100 * lo, 1)}-"
            f"{_num(None if hi is None else 100 * hi, 1)} %)"
        )
    return lines


def table_lines(t: dict) -> list[str]:
    """The table-service lines of the report (docs/serving.md#table-service)."""

    def pct(v: dict) -> str:
        lo, hi = v["ci95"]
        rate = 100 * (v["rate"] or 0.0)
        return f"{v['count']} = {rate:.1f} % (95 % Wilson {100 * lo:.1f}-{100 * hi:.1f} %)"

    def secs(v: dict) -> str:
        value = "over the longest time seen" if v["value"] is None else f"{v['value']:.0f} s"
        lo, hi = v["ci95"]
        return f"{value} (95 % bootstrap {_num(lo, 0)}-{_num(hi, 0)} s; - is 'over')"

    o, slosh = t["orders_per_hour"], t["delivered_glass_slosh_max"]
    return [
        f"  orders delivered/hour  {_num(o['value'], 1)} (95 % bootstrap"
        f" {_num(o['ci95'][0], 1)}-{_num(o['ci95'][1], 1)}), of {t['orders']} orders placed",
        f"  orders delivered       {pct(t['orders_delivered'])}",
        f"  due orders delivered   {pct(t['orders_due_delivered'])} (placed 120 s before the end)",
        f"  order-to-table p50     {secs(t['order_to_table_p50_s'])}",
        f"  order-to-table p95     {secs(t['order_to_table_p95_s'])}",
        f"  delivered glass slosh  max {_num(slosh, 3)} of the freeboard; runs with every glass in"
        f" its margin {t['runs_every_glass_in_margin']['count']}",
    ]


def _num(value: float | None, digits: int = 2) -> str:
    return "-" if value is None else f"{value:.{digits}f}"
