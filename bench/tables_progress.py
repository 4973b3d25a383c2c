"""How often the progress watch's ``no progress for 90 s`` fails a leg, and what it costs the
table service (docs/benchmarks.md, "Table service", sixth round): reads the timelines kept by
``bench/tables_breakdown.py --keep DIR`` (or ``waiterbt run --timeline DIR/S.timeline.json``)
and, for each such failure, tells which leg it ended -- the drive back to the bar
(``navigate``) or a leg of ``deliver`` -- and how long after that leg's start it came. One
that comes within ``--fresh`` seconds of its leg's start is a fresh navigate failed by a stale
watch (the known bug of ``waiterbt/nodes/navigate.py``, see the benchmarks); for those in
``deliver`` it prints what followed (the table tried again or deferred, or given up and its
orders taken back to the bar) and the time from the failure to that table's next hand-over:

    python bench/tables_progress.py DIR [--fresh 5]
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path
from typing import Any

from tables_breakdown import events, spans


def analyse(timeline: list[dict[str, Any]], fresh_s: float) -> list[dict[str, Any]]:
    """Each ``no progress`` failure: when, the leg's goal, how long after the leg's start,
    what ``deliver`` said next and when that table got its drinks (its legs only)."""
    sp = [s for s in spans(timeline) if s[0] in ("Navigate", "Deliver")]
    evs = sorted(events(timeline))
    rows = []
    for i, (t, name) in enumerate(evs):
        if not name.startswith("navigate: no progress for"):
            continue
        node = next((s for s in sp if s[1] - 1e-6 <= t <= s[2] + 1e-6), None)
        if node is None:
            continue
        if node[0] == "Navigate":
            target, start = "bar", node[1]
        else:  # a leg of deliver: from the trip's start or its last hand-over or failed leg
            start = max(
                [node[1]]
                + [
                    tt
                    for tt, n in evs[:i]
                    if node[1] <= tt
                    and n.startswith(("delivered ", "deliver: ", "navigate: no progress"))
                ]
            )
            named = [
                m.group(1)
                for tt, n in evs[:i]
                if tt >= start and (m := re.search(r" to (table \S+|t\d+)", n))
            ]
            target = named[0] if named else "?"
        since = t - start
        after = [n for _, n in evs[i + 1 :] if n.startswith("deliver: ")][:1]
        handed = [
            tt for tt, n in evs[i + 1 :] if n.startswith("delivered ") and n.endswith(f" {target}")
        ]
        table = target != "bar"
        replan = [
            tt for tt, n in evs[i + 1 :] if re.match(rf"navigate: \d+ legs? to {target}$", n)
        ][:1]
        rows.append(
            {
                "t": t,
                "to": target,
                "since_leg_s": since,
                "fresh": since < fresh_s,
                "then": after[0] if after and table else "",
                "to_hand_over_s": (handed[0] - t) if handed and table else None,
                "to_replan_s": (replan[0] - t) if replan else None,
            }
        )
    return rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("folder", type=Path)
    p.add_argument("--fresh", type=float, default=5.0, help="within this of the leg's start (s)")
    args = p.parse_args()
    total = {"bar": [0, 0], "table": [0, 0]}
    lost: list[float] = []  # a fresh leg's failure to its next plan to the same place (s)
    done = args.folder / "progress"  # runs.sh's list of the runs finished, when there is one
    progress = done.read_text().splitlines() if done.exists() else None
    for path in sorted(
        args.folder.glob("*.timeline.json"), key=lambda q: int(q.name.split(".")[0])
    ):
        seed = int(path.name.split(".")[0])
        if progress is not None and not any(line.endswith(f" {seed} done") for line in progress):
            continue  # a run still under way
        with path.open(encoding="utf-8") as f:
            rows = analyse(json.load(f), args.fresh)
        for r in rows:
            kind = "bar" if r["to"] == "bar" else "table"
            total[kind][0] += 1
            total[kind][1] += r["fresh"]
            if r["fresh"] and r["to_replan_s"] is not None:
                lost.append(r["to_replan_s"])
            if kind == "table":
                late = r["to_hand_over_s"]
                print(
                    f"seed {seed} {r['t']:7.2f} s, leg to {r['to']}, {r['since_leg_s']:.2f} s "
                    f"after its start; then {r['then'] or '-'}; its hand-over "
                    + (f"{late:.1f} s later" if late is not None else "never")
                )
    for kind, (n, fresh) in total.items():
        print(f"legs to {kind}: {n} failed 'no progress', {fresh} of them within {args.fresh} s")
    if lost:
        print(
            f"the fresh ones to their next plan to the same place: {sum(lost):.1f} s in all, "
            f"mean {sum(lost) / len(lost):.2f} s, longest {max(lost):.2f} s ({len(lost)})"
        )


if __name__ == "__main__":
    main()
