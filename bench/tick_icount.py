"""Instructions per simulated tick (callgrind), for one or more checkouts: load-independent.

For each tree and mission the mission runs under ``valgrind --tool=callgrind`` for ``A``
and ``B`` simulated seconds (seed 0, recording off, ``PYTHONHASHSEED=0``); the difference of
the two counts over the ticks between is the instructions per tick, start-up (imports,
loading, sampling the world, building the tree) cancelled out. Another job's load does not
move a count, so two trees measured one after the other on a busy machine compare fairly.
Every counted run is preceded by one uncounted run of the same tree, so no counted run
compiles a module.

    python bench/tick_icount.py [--seconds 20 120] TREE [TREE ...]

valgrind runs Python some 50 times slower: 120 s of the evening take about 5 minutes.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_line  # noqa: E402

MISSIONS = ["missions/cocktail.yaml", "missions/evening.yaml"]
CHILD = """
import sys
import waiterbt.runtime.runner as runner
import waiterbt
runner.PROGRESS_PERIOD_S = float("inf")  # nothing by the wall clock in a counted run
mission = waiterbt.load_mission(sys.argv[1])
waiterbt.run_mission(mission, seed=0, duration=float(sys.argv[2]))
"""


def count(tree: Path, mission: str, seconds: float) -> int:
    # one BLAS thread: no worker spinning while it waits, counted or not from run to run
    env = {
        **os.environ,
        "PYTHONPATH": str(tree),
        "PYTHONHASHSEED": "0",
        "OPENBLAS_NUM_THREADS": "1",
    }
    args = [sys.executable, "-c", CHILD, str(tree / mission), str(seconds)]
    # run in the tree: ``python -c`` puts the working directory first on sys.path, so a run
    # started in another checkout would import that checkout's waiterbt, not ``tree``'s
    subprocess.run(args, env=env, check=True, capture_output=True, cwd=tree)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        subprocess.run(
            ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", *args],
            env=env,
            check=True,
            capture_output=True,
            cwd=tree,
        )
        match = re.search(r"^totals: (\d+)", out.read_text(), re.MULTILINE)
    if match is None:
        raise SystemExit(f"tick_icount: no totals in callgrind's output for {tree} {mission}")
    return int(match.group(1))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trees", nargs="+", type=Path)
    parser.add_argument("--seconds", type=float, nargs=2, default=(20.0, 120.0))
    parser.add_argument("--mission", action="append", dest="missions")
    parser.add_argument("--hz", type=float, default=20.0, help="the missions' tick rate")
    args = parser.parse_args(argv)
    a, b = args.seconds
    print(machine_line())
    print(f"instructions per tick: ({b:g} s run - {a:g} s run) / {(b - a) * args.hz:.0f} ticks")
    print("| mission | tree | instructions per tick |")
    print("|---|---|---|")
    for mission in args.missions or MISSIONS:
        for tree in args.trees:
            tree = tree.resolve()
            per_tick = (count(tree, mission, b) - count(tree, mission, a)) / ((b - a) * args.hz)
            print(f"| {Path(mission).name} | {tree} | {per_tick:,.0f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
