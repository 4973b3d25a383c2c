"""Two checkouts side by side: CPU time per simulated tick, runs alternated.

Each round runs every mission once in a fresh process of each tree (``--before`` first on
even rounds, ``--after`` first on odd ones), so a slow spell of a shared machine falls on both;
a run reports the CPU time (``time.process_time``) of its loop per tick, start-up (imports,
loading, sampling the world) left out. The figure is the median over the rounds, and the
median of the rounds' after/before ratios.

    python bench/before_after.py --before /work/main --after . [--seconds 600] [--rounds 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_line  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
MISSIONS = ["missions/cocktail.yaml", "missions/evening.yaml"]

CHILD = """
import json, sys, time
import waiterbt
from waiterbt.runtime.runner import Run, RunOptions
mission = waiterbt.load_mission(sys.argv[1])
run = Run(mission, RunOptions(duration_s=float(sys.argv[2]), seed=int(sys.argv[3])))
start = []
tick = run.tick
def first(tree):
    if not start:
        start.append(time.process_time())
    return tick(tree)
run.tick = first
run.execute()
print(json.dumps({"us": 1e6 * (time.process_time() - start[0]) / run.ticks, "ticks": run.ticks}))
"""


def one(tree: Path, mission: str, seconds: float, seed: int) -> float:
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(tree / mission), str(seconds), str(seed)],
        env={"PYTHONPATH": str(tree), "PYTHONHASHSEED": "0", "PATH": "/usr/bin:/bin"},
        cwd=tree,  # ``python -c`` imports from the working directory first: the tree's own
        capture_output=True,
        text=True,
        check=True,
    )
    return float(json.loads(out.stdout.strip().splitlines()[-1])["us"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", type=Path, required=True)
    parser.add_argument("--after", type=Path, default=ROOT)
    parser.add_argument("--seconds", type=float, default=600.0)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("missions", nargs="*", default=MISSIONS)
    args = parser.parse_args(argv)
    print(machine_line())
    print(f"{args.seconds:g} s a run, seed {args.seed}, {args.rounds} rounds alternated")
    print("| mission | before µs/tick | after µs/tick | after / before (min-max) |")
    print("|---|---|---|---|")
    for mission in args.missions:
        before, after, ratio = [], [], []
        for r in range(args.rounds):
            pair = [(args.before.resolve(), before), (args.after.resolve(), after)]
            for tree, out in pair if r % 2 == 0 else pair[::-1]:
                out.append(one(tree, mission, args.seconds, args.seed))
            ratio.append(after[-1] / before[-1])
        print(
            f"| {Path(mission).name} | {statistics.median(before):.1f} | "
            f"{statistics.median(after):.1f} | {statistics.median(ratio):.3f} "
            f"({min(ratio):.3f}-{max(ratio):.3f}) |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
