"""Where the order-to-table time of a table-service mission goes (docs/benchmarks.md, "Table
service"): runs the mission seed by seed with a timeline (``waiterbt run --timeline``) and
splits each delivered order's time, from its placing to its hand-over, into

- ``out``: the robot was away on an earlier trip (``deliver``) when the order was waiting,
- ``back``: it was driving back to the bar (``navigate`` to the bar),
- ``idle``: it stood at the bar (``next_orders``) or loaded another trip's glasses,
- ``load``: its own trip's glasses were filled,
- ``trip``: from leaving the bar to the hand-over at its table;

and, across all of them, how much of the robot's evening went to each node, how long it was
held by the e-stop guard (``estop`` to ``resume``, or to ``hold timeout``: the guard
gave the hold up), and how often a leg failed:

    python bench/tables_breakdown.py missions/tables.yaml --seeds 0..19 [--world W] \\
        [--duration 600] [--keep DIR] [--tail 0.08]

With ``--tail F``, the slowest share ``F`` of the orders placed at least 120 s before the end
(undelivered ones counted to the end) is listed order by order, and on average, split into

- ``away``: from its placing to the start of its trip's load, the robot was out on a trip
  that had already left, or driving back to the bar,
- ``queue``: in that time it stood at the bar or filled another trip's glasses (the tray
  full, or another table's turn),
- ``load``: its own glasses filled (from its placing, when it joined a load under way),
- ``stops``: on its trip, the time to the hand-over before its own (the trip's earlier tables),
- ``leg``: the leg to its table (the rest of the trip);

with the time it was held by the guard and its e-stops, and how long after the robot's last
departure it was placed (a robot that waited that long at the bar would have taken it).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

NODES = {"Navigate": "back", "Next Orders": "idle", "Load": "idle", "Deliver": "out"}


def spans(timeline: list[dict[str, Any]]) -> list[tuple[str, float, float]]:
    """(node name, begin s, end s) of every span of the four service nodes."""
    names = {e["tid"]: e["args"]["name"] for e in timeline if e.get("name") == "thread_name"}
    wanted = {tid for tid, n in names.items() if n.strip("· ") in NODES}
    out, open_ = [], {}
    for e in timeline:
        tid = e.get("tid")
        if tid not in wanted or e.get("ph") not in ("B", "E", "i"):
            continue
        t = e["ts"] / 1e6
        if e["ph"] == "i":  # done on its first tick: a span of no length
            out.append((names[tid].strip("· "), t, t))
        elif e["ph"] == "B":
            open_[tid] = t
        elif tid in open_:
            out.append((names[tid].strip("· "), open_.pop(tid), t))
    end = max((e.get("ts", 0) for e in timeline), default=0) / 1e6
    out += [(names[tid].strip("· "), t0, end) for tid, t0 in open_.items()]
    return sorted(out, key=lambda s: s[1])


def events(timeline: list[dict[str, Any]]) -> list[tuple[float, str]]:
    return [
        (e["ts"] / 1e6, e["name"]) for e in timeline if e.get("ph") == "i" and e.get("tid") == 0
    ]


def held(evs: list[tuple[float, str]], end: float) -> list[tuple[float, float]]:
    out, since = [], None
    for t, name in evs:
        if name == "estop" and since is None:
            since = t
        elif name in ("resume", "hold timeout") and since is not None:
            # released, or given up after hold_timeout (the leg fails, navigate plans again)
            out.append((since, t))
            since = None
    if since is not None:
        out.append((since, end))
    return out


def overlap(a: float, b: float, intervals: list[tuple[float, float]]) -> float:
    return sum(max(0.0, min(b, y) - max(a, x)) for x, y in intervals)


def analyse(summary: dict[str, Any], timeline: list[dict[str, Any]]) -> dict[str, Any]:
    sp = spans(timeline)
    evs = events(timeline)
    end = summary["sim_time_s"]
    holds = held(evs, end)
    by_kind: dict[str, list[tuple[float, float]]] = {}
    for name, a, b in sp:
        by_kind.setdefault(name, []).append((a, b))
    parts: list[dict[str, float]] = []
    for at, _table, _drinks, handed in summary["order_log"]:
        if handed is None:
            continue
        trip = next((s for s in sp if s[0] == "Deliver" and s[1] <= handed <= s[2] + 1e-6), None)
        load = (
            max((s for s in sp if s[0] == "Load" and s[2] <= trip[1] + 1e-6), key=lambda s: s[2])
            if trip
            else None
        )
        if trip is None or load is None or load[1] < at - 1e-6:
            # loaded before it was placed (a glass left on the tray): all of it is the trip
            start = trip[1] if trip else at
            start = max(start, at)
            parts.append(
                {"out": 0.0, "back": 0.0, "idle": 0.0, "load": 0.0, "trip": handed - start}
                | {"held": overlap(at, handed, holds), "total": handed - at}
            )
            continue
        p = {k: 0.0 for k in ("out", "back", "idle")}
        for name, intervals in by_kind.items():
            p[NODES[name]] += overlap(at, load[1], intervals)
        p["load"] = load[2] - load[1]
        p["trip"] = handed - trip[1]
        p["held"] = overlap(at, handed, holds)
        p["total"] = handed - at
        parts.append(p)
    budget = {name: sum(b - a for a, b in intervals) / end for name, intervals in by_kind.items()}
    counts = Counter()
    for _t, name in evs:
        if name == "estop":
            counts["estops"] += 1
        elif "not reached" in name:
            counts["retries"] += 1
        elif "out of reach" in name:
            counts["out_of_reach"] += 1
        elif "stepping aside" in name:
            counts["step_aside"] += 1
        elif "; waiting" in name:
            counts["people_wait"] += 1
        elif name.startswith("orders:"):
            counts["trips"] += 1
    trips = []  # (tables, orders, s from leaving the bar to the end of deliver)
    for name, a, b in sp:
        if name != "Deliver":
            continue
        plan = next((n for t, n in evs if abs(t - a) < 0.2 and n.startswith("deliver: ")), "")
        # the trip's orders: the last "orders: N for M tables" before it left the bar
        taken = next((n for t, n in reversed(evs) if t <= a + 0.2 and n.startswith("orders:")), "")
        tables = plan.count(" then ") + 1 if plan else 0
        orders = int(taken.split()[1]) if taken else 0
        trips.append((tables, orders, b - a))
    return {
        "events": evs,
        "holds": holds,
        "trips": trips,
        "spans": sp,
        "parts": parts,
        "budget": budget,
        "held_frac": sum(b - a for a, b in holds) / end,
        "counts": counts,
        "summary": summary,
    }


def slowest(result: dict[str, Any], due_s: float = 120.0) -> list[dict[str, Any]]:
    """Each order placed at least ``due_s`` before the end, its time split as ``--tail``
    says (the module docstring)."""
    s, sp, evs = result["summary"], result["spans"], result["events"]
    end = s["sim_time_s"]
    delivers = [(a, b) for n, a, b in sp if n == "Deliver"]
    loads = [(a, b) for n, a, b in sp if n == "Load"]
    handovers = sorted(t for t, name in evs if name.startswith("delivered "))
    rows = []
    for at, table, drinks, handed in s["order_log"]:
        if at > end - due_s:
            continue
        fin = end if handed is None else handed
        row = {"seed": s["seed"], "at": at, "table": table, "drinks": drinks}
        row |= {"delivered": handed is not None, "total": fin - at, "load": 0.0}
        row |= {"stops": 0.0, "leg": 0.0, "stop": "", "joined": False}
        until = fin
        trip = next(
            ((a, b) for a, b in delivers if handed is not None and a <= handed <= b + 1e-6), None
        )
        if trip is not None:
            load = max(
                (x for x in loads if x[1] <= trip[0] + 1e-6), key=lambda x: x[1], default=None
            )
            until = trip[0]
            if load is not None and load[1] >= at - 1e-6:  # its glasses were filled then
                until = max(load[0], at)
                row["load"] = load[1] - until
                row["joined"] = load[0] < at
            plan = next(
                (n for t, n in evs if abs(t - trip[0]) < 0.2 and n.startswith("deliver: ")), ""
            )
            tables = plan.removeprefix("deliver: ").split(" then ")
            row["stop"] = f"{tables.index(table) + 1 if table in tables else '?'}/{len(tables)}"
            before = [t for t in handovers if trip[0] <= t < fin - 1e-6]
            row["stops"] = before[-1] - trip[0] if before else 0.0
            row["leg"] = fin - trip[0] - row["stops"]
        row["away"] = sum(
            overlap(at, until, [(a, b)]) for n, a, b in sp if n in ("Deliver", "Navigate")
        )
        row["queue"] = sum(
            overlap(at, until, [(a, b)]) for n, a, b in sp if n in ("Next Orders", "Load")
        )
        row["held"] = overlap(at, fin, result["holds"])
        row["estops"] = sum(1 for t, n in evs if at <= t <= fin and n == "estop")
        during = next((n for n, a, b in sp if a <= at < b), "")
        left = max((a for a, _ in delivers if a <= at), default=None)
        row["placed"] = during + (
            f" {at - left:.0f} s after the robot left"
            if during == "Deliver" and left is not None
            else ""
        )
        rows.append(row)
    return rows


def print_tail(results: list[dict[str, Any]], share: float) -> None:
    rows = sorted((r for res in results for r in slowest(res)), key=lambda r: -r["total"])
    if not rows:
        return
    k = max(1, round(share * len(rows)))
    keys = ("away", "queue", "load", "stops", "leg")
    print(
        f"the slowest {k} of {len(rows)} orders placed at least 120 s before the end "
        f"(from {rows[k - 1]['total']:.0f} s; {sum(not r['delivered'] for r in rows[:k])} of "
        "them not delivered, counted to the end):"
    )
    for name, sel in (("slowest", rows[:k]), ("all", rows)):
        total = sum(r["total"] for r in sel)
        parts = ", ".join(
            f"{key} {sum(r[key] for r in sel) / len(sel):.0f} s "
            f"({100 * sum(r[key] for r in sel) / total:.0f} %)"
            for key in keys
        )
        print(
            f"  {name:>7}, mean {total / len(sel):.0f} s: {parts}; held "
            f"{sum(r['held'] for r in sel) / len(sel):.0f} s, e-stops "
            f"{sum(r['estops'] for r in sel) / len(sel):.1f}"
        )
    for r in rows[:k]:
        print(
            f"  seed {r['seed']:>3} {r['at']:5.0f} s {r['table']:>8} x{r['drinks']} "
            f"{r['total']:4.0f} s{'' if r['delivered'] else ' (not delivered)'}: "
            + ", ".join(f"{key} {r[key]:.0f}" for key in keys)
            + f"; stop {r['stop'] or '-'}{' (joined while loading)' if r['joined'] else ''}"
            f"; held {r['held']:.0f} s, {r['estops']} e-stops; placed during {r['placed']}"
        )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("mission")
    p.add_argument("--seeds", default="0..19")
    p.add_argument("--world")
    p.add_argument("--duration", default="600")
    p.add_argument("--keep", type=Path, help="keep each run's timeline and summary here")
    p.add_argument("--tail", type=float, help="list the slowest share of the orders (0..1)")
    args = p.parse_args()
    first, last = (int(x) for x in args.seeds.split(".."))
    keep = args.keep or Path(tempfile.mkdtemp())
    keep.mkdir(parents=True, exist_ok=True)
    results = []
    for seed in range(first, last + 1):
        tl, sm = keep / f"{seed}.timeline.json", keep / f"{seed}.summary.json"
        if not sm.exists():
            cmd = [sys.executable, "-m", "waiterbt", "run", args.mission, "--seed", str(seed)]
            cmd += ["--duration", args.duration, "--timeline", str(tl), "--summary", str(sm)]
            cmd += ["--quiet"] + (["--world", args.world] if args.world else [])
            subprocess.run(cmd, check=False, env=os.environ, stdout=subprocess.DEVNULL)
        with sm.open() as f, tl.open() as g:
            results.append(analyse(json.load(f), json.load(g)))
    parts = [p for r in results for p in r["parts"]]
    print(
        f"{args.mission}, seeds {first}..{last}, {args.duration} s; {len(parts)} delivered orders"
    )
    keys = ("out", "back", "idle", "load", "trip", "held", "total")
    print("order-to-table, s: " + "  ".join(k.ljust(7) for k in keys))
    for name, fn in (
        ("mean", np.mean),
        ("p50", np.median),
        ("p95", lambda x: np.percentile(x, 95)),
    ):
        print(f"{name:>17}: " + "  ".join(f"{fn([p[k] for p in parts]):7.1f}" for k in keys))
    s = [r["summary"] for r in results]
    orders = sum(x["orders"] for x in s)
    due = sum(x["orders_due"] for x in s)
    print(
        f"orders {orders}, delivered {sum(x['orders_delivered'] for x in s)}, "
        f"due {due}, due delivered {sum(x['orders_due_delivered'] for x in s)}"
    )
    hours = sum(x["sim_time_s"] for x in s) / 3600
    print(f"orders/h {sum(x['orders_delivered'] for x in s) / hours:.1f}")
    budget = Counter()
    for r in results:
        budget.update(r["budget"])
    print(
        "robot's time: "
        + ", ".join(f"{k} {100 * v / len(results):.1f} %" for k, v in budget.items())
        + f"; held by the guard {100 * np.mean([r['held_frac'] for r in results]):.1f} %"
    )
    trips = [t for r in results for t in r["trips"]]
    by_n: dict[int, list[float]] = {}
    for tables, _orders, secs in trips:
        by_n.setdefault(tables, []).append(secs)
    if trips:
        print(
            f"trips {len(trips)}: {np.mean([t[0] for t in trips]):.2f} tables and "
            f"{np.mean([t[1] for t in trips]):.2f} orders a trip; deliver's time by tables: "
            + ", ".join(
                f"{n}: {len(v)} trips, mean {np.mean(v):.0f} s" for n, v in sorted(by_n.items())
            )
        )
    backs = [b - a for r in results for n, a, b in r["spans"] if n == "Navigate"]
    if backs:
        print(f"drives back to the bar {len(backs)}: mean {np.mean(backs):.0f} s")
    counts = Counter()
    for r in results:
        counts.update(r["counts"])
    print("per hour: " + ", ".join(f"{k} {v / hours:.0f}" for k, v in sorted(counts.items())))
    print(
        f"collisions {sum(x['collisions'] for x in s)}, spills {sum(bool(x['spilled']) for x in s)}"
    )
    if args.tail:
        print_tail(results, args.tail)


if __name__ == "__main__":
    main()
