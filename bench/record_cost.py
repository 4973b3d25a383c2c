"""What recording costs per tick: the cocktail on the simulator, recording off and on.

Each configuration runs ``missions/cocktail.yaml`` on the simulator (ballroom, 24 guests)
through the real runner for ``--ticks`` ticks; the configurations are run in turn, round
after round, so they share the machine's load, and the best round of each is kept. Times
are CPU seconds of this process (``time.process_time``: another job's use of the CPU does
not count, though sharing a core still slows it) per tick, in microseconds:

- ``off``: no recorder;
- ``--trace``: the CSV trace (the existing recorder, for scale);
- ``--record``: the MCAP recording (every topic of ``docs/recording.md``);
- ``--timeline``: the Chrome trace;
- ``--record --timeline``: both.

The "extra" column is the difference to ``off``: all that recording costs a tick, the
runner's part (the tick record, the node transitions) and the writing of the files (the
kernel's work included) as well as the recorders' own. "in the recorder" is the time
inside the recorders' ``tick`` calls alone, measured around each call in runs of their own
(the clock calls around each tick would inflate the totals), and is less disturbed by
other jobs. The target for ``--record`` is at most 30 µs per tick. The load average is
printed before and after: figures taken at a load above 1 on this 2-core machine are
inflated, the "off" run's too. ``bench/record_icount.py`` counts instructions instead,
which no other job disturbs.

    PYTHONPATH=. python bench/record_cost.py [--ticks 4000] [--rounds 5]

It takes about 15 s a round.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_line  # noqa: E402

from waiterbt.mission import load_mission  # noqa: E402
from waiterbt.record.mcap_recorder import McapRecorder  # noqa: E402
from waiterbt.record.timeline import TimelineRecorder  # noqa: E402
from waiterbt.runtime.records import CsvTrace, Recorder, TickRecord  # noqa: E402
from waiterbt.runtime.runner import Run, RunOptions  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
COCKTAIL = ROOT / "missions" / "cocktail.yaml"
CONFIGS = ("off", "--trace", "--record", "--timeline", "--record --timeline")


class Timed:
    """A recorder around another, adding up the CPU time of its ``tick`` calls."""

    def __init__(self, inner: Recorder):
        self.inner = inner
        self.wants_transitions = getattr(inner, "wants_transitions", False)
        self.spent = 0.0

    def open(self, run: Run) -> None:
        self.inner.open(run)

    def tick(self, run: Run, record: TickRecord) -> None:
        start = time.process_time()
        self.inner.tick(run, record)
        self.spent += time.process_time() - start

    def close(self, run: Run) -> None:
        self.inner.close(run)


def time_run(config: str, ticks: int, tmp: str, timed_calls: bool) -> tuple[float, float, int]:
    """CPU seconds per tick of one run and (``timed_calls``) of its recorders' ``tick``
    calls, and the bytes it recorded."""
    mission = load_mission(COCKTAIL)
    recorders: list[Recorder] = []
    files = []
    if "--record" in config:
        files.append(Path(tmp) / "run.mcap")
        recorders.append(McapRecorder(files[-1]))
    if "--timeline" in config:
        files.append(Path(tmp) / "run.json")
        recorders.append(TimelineRecorder(files[-1]))
    if config == "--trace":
        files.append(Path(tmp) / "run.csv")
        recorders.append(CsvTrace(files[-1]))
    timed = [Timed(r) for r in recorders] if timed_calls else []
    options = RunOptions(duration_s=ticks / mission.tick_hz, recorders=timed or recorders)
    run = Run(mission, options)
    start = time.process_time()
    run.execute()
    cpu = time.process_time() - start
    inside = sum(t.spent for t in timed)
    return cpu / run.ticks, inside / run.ticks, sum(f.stat().st_size for f in files)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=4000)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument(
        "--paired",
        type=int,
        default=0,
        metavar="N",
        help="instead: N pairs of runs, off and --record back to back (order alternating);"
        " the median and quartiles of the pairs' differences",
    )
    args = parser.parse_args(argv)
    if args.paired:
        return paired(args.paired, args.ticks)
    best = {c: float("inf") for c in CONFIGS}
    inside = {c: float("inf") for c in CONFIGS}
    size = dict.fromkeys(CONFIGS, 0)
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.rounds):
            for config in CONFIGS:
                per_tick, _, size[config] = time_run(config, args.ticks, tmp, False)
                best[config] = min(best[config], per_tick)
            for config in CONFIGS[1:]:
                _, in_recorders, _ = time_run(config, args.ticks, tmp, True)
                inside[config] = min(inside[config], in_recorders)
    load_after = os.getloadavg()
    print(machine_line())
    print(
        f"cocktail on the simulator, {args.ticks} ticks, best of {args.rounds} rounds; "
        f"load average {load_before[0]:.2f} before, {load_after[0]:.2f} after"
    )
    print("| recording | µs/tick | extra µs/tick | in the recorder µs/tick | bytes/tick |")
    print("|---|---|---|---|---|")
    for config in CONFIGS:
        extra = best[config] - best["off"]
        off = config == "off"
        print(
            f"| {config} | {best[config] * 1e6:.1f} | {'' if off else f'{extra * 1e6:+.1f}'} | "
            f"{'' if off else f'{inside[config] * 1e6:.1f}'} | {size[config] / args.ticks:.0f} |"
        )
    return 0


def paired(pairs: int, ticks: int) -> int:
    """``off`` and ``--record`` back to back, ``pairs`` times: the extra per tick of each pair.

    A slow spell of the machine (another job, the host) lasts longer than two runs, so it
    falls on both runs of a pair and cancels in their difference, where a best-of-rounds
    table can pair one configuration's lucky round with another's unlucky one."""
    diffs, offs = [], []
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(pairs):
            order = ("off", "--record") if k % 2 == 0 else ("--record", "off")
            got = {c: time_run(c, ticks, tmp, False)[0] for c in order}
            diffs.append(got["--record"] - got["off"])
            offs.append(got["off"])
    load_after = os.getloadavg()
    q1, med, q3 = statistics.quantiles(diffs, n=4) if pairs >= 2 else (diffs[0],) * 3
    print(machine_line())
    print(
        f"cocktail on the simulator, {ticks} ticks a run, {pairs} pairs (off, --record);"
        f" load average {load_before[0]:.2f} before, {load_after[0]:.2f} after"
    )
    print(f"off: median {statistics.median(offs) * 1e6:.1f} µs/tick")
    print(
        f"--record extra: median {med * 1e6:+.1f} µs/tick (quartiles {q1 * 1e6:+.1f}"
        f" .. {q3 * 1e6:+.1f}; pairs: {', '.join(f'{d * 1e6:+.0f}' for d in diffs)})"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
