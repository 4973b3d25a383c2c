"""What recording costs per tick in instructions: callgrind, recording off and on.

CPU time on a shared machine moves with the other jobs' load (``bench/record_cost.py``
keeps the best of several rounds for that); an instruction count does not. Each
configuration of ``bench/record_cost.py`` runs the cocktail on the simulator through the
real runner under ``valgrind --tool=callgrind`` twice, for ``--ticks`` A and B ticks; the
difference of the two counts over ``B - A`` ticks is the instructions per tick, with the
start-up (imports, loading the mission, opening and closing the files) cancelled out.
Python's hash seed is fixed (``PYTHONHASHSEED=0``) and the recording's epoch too, and every
configuration is run once first (so no counted run compiles a module: a source file changed
since its ``.pyc`` costs millions of instructions to compile), so a count repeats to a few
hundred instructions a tick. Only user-space instructions are
counted: the kernel's work of writing the files is not (CPU time counts it).

    PYTHONPATH=. python bench/record_icount.py [--ticks 200 1200] [--jobs 1]

It takes about a minute and a half per run (valgrind runs Python some 50 times slower).
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_line  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
COCKTAIL = ROOT / "missions" / "cocktail.yaml"
CONFIGS = ("off", "--trace", "--record", "--timeline", "--record --timeline")
EPOCH_NS = 10**18


def child(config: str, ticks: int) -> None:
    """One run of ``config`` (``record+timeline`` for ``--record --timeline``) for ``ticks``
    ticks: what valgrind counts."""
    sys.path.insert(0, str(ROOT))
    import waiterbt.runtime.runner as runner
    from waiterbt.mission import load_mission
    from waiterbt.record.mcap_file import McapStream
    from waiterbt.record.mcap_recorder import McapRecorder
    from waiterbt.record.timeline import TimelineRecorder
    from waiterbt.runtime.records import CsvTrace
    from waiterbt.runtime.runner import Run, RunOptions

    # nothing done by the wall clock: under valgrind a wall second is a few ticks, not the
    # fifty thousand of a real run, and the summary rewritten each wall second or a chunk
    # written each wall second would be counted many times over
    runner.PROGRESS_PERIOD_S = math.inf
    opened = McapStream.__init__
    if not getattr(opened, "by_size_only", False):

        def by_size_only(self: McapStream, *args: Any, **kwargs: Any) -> None:
            opened(self, *args, **{**kwargs, "flush_s": math.inf})

        by_size_only.by_size_only = True  # type: ignore[attr-defined]
        McapStream.__init__ = by_size_only  # type: ignore[method-assign]

    mission = load_mission(COCKTAIL)
    with tempfile.TemporaryDirectory() as tmp:
        recorders: list[Any] = []  # McapRecorder and TimelineRecorder take the Run itself
        if "record" in config:
            recorders.append(McapRecorder(Path(tmp) / "run.mcap", epoch_ns=EPOCH_NS))
        if "timeline" in config:
            recorders.append(TimelineRecorder(Path(tmp) / "run.json"))
        if config == "trace":
            recorders.append(CsvTrace(Path(tmp) / "run.csv"))
        options = RunOptions(duration_s=ticks / mission.tick_hz, recorders=recorders)
        Run(mission, options).execute()


def count(config: str, ticks: int) -> int:
    """The instructions callgrind counts for one child run."""
    # one BLAS thread: no worker spinning while it waits, counted or not from run to run
    env = {
        **os.environ,
        "PYTHONHASHSEED": "0",
        "PYTHONPATH": str(ROOT),
        "OPENBLAS_NUM_THREADS": "1",
    }
    out = subprocess.run(
        ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", sys.executable]
        + [__file__, "--child", config.replace("--", "").replace(" ", "+") or "off", str(ticks)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    found = re.search(r"Collected : (\d+)", out.stderr)
    if found is None:
        raise SystemExit(f"record_icount: no count in valgrind's output:\n{out.stderr[-2000:]}")
    return int(found.group(1))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, nargs=2, default=(200, 1200), metavar=("A", "B"))
    parser.add_argument("--jobs", type=int, default=1, help="valgrind runs at once")
    parser.add_argument("--configs", default=",".join(CONFIGS), help="comma-separated")
    parser.add_argument("--child", nargs=2, metavar=("CONFIG", "TICKS"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        child(args.child[0], int(args.child[1]))
        return 0
    if shutil.which("valgrind") is None:
        raise SystemExit("record_icount: valgrind is not installed")
    configs = args.configs.split(",")
    a, b = args.ticks
    for config in configs:  # compile every module first: no run counts Python's compiler
        child(config.replace("--", "").replace(" ", "+") or "off", 2)
    jobs = [(c, n) for c in configs for n in (a, b)]
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        counts = dict(zip(jobs, pool.map(lambda job: count(*job), jobs), strict=True))
    per_tick = {c: (counts[c, b] - counts[c, a]) / (b - a) for c in configs}
    base = per_tick.get("off")
    print(machine_line())
    print(f"cocktail on the simulator, instructions per tick from runs of {a} and {b} ticks")
    print("| recording | instructions/tick | extra instructions/tick |")
    print("|---|---|---|")
    for c in configs:
        extra = "" if base is None or c == "off" else f"{per_tick[c] - base:+,.0f}"
        print(f"| {c} | {per_tick[c]:,.0f} | {extra} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
