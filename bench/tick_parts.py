"""Where a simulated tick goes: each part's share, from one profiled run per mission.

The run is profiled with cProfile and each part is the cumulative time of the functions that
are its entry points, less the parts nested inside it (the planner inside the tree, the IR
inside the driver's ``read`` ...). cProfile slows Python calls more than C work (NumPy,
shapely), so the shares are of the *profiled* run: they rank the parts, and a part made of
many small Python calls looks dearer than it is. cProfile's clock is the wall clock: on a
loaded machine its µs include the waits for a core (only the shares compare between
runs). The unprofiled CPU time per tick is given too (``time.process_time``; it moves with
the machine's load, less).

    PYTHONPATH=. python bench/tick_parts.py [--seconds 600] [--seed 0] [MISSION ...]

Parts:

- guests: ``Crowd.step`` (the guests' steps and their politeness checks)
- IR ray casting: ``SimDriver._measure`` (the true ranges, noise and dropouts of a frame)
- base exact step: ``OmniBase.advance`` and ``OmniBase.command`` (motor lag, the liquid)
- collisions: ``SimDriver._near``, ``sweep_disc``, ``disc_gap``
- driver plumbing: the rest of the driver's ``read``, ``command``, ``advance``, ``truth``,
  ``notice`` (odometry, the serving bookkeeping, the ``Truth`` record)
- path planning: ``PathPlanner`` (building the visibility graph, queries) and
  ``PathFollower`` (the corner speeds), called from the navigating nodes
- tree and nodes: the tree's ``tick_once`` (py_trees and every node), less the planning
- motion engine: ``MotionEngine.step``
- runner: the rest of ``Run.tick`` and the loop (incidents, stall watch, progress)
- recorders / trace: the recorders' ``tick`` (none in these runs: recording off)
- summary: ``summarise`` (at the end, and each wall second for the progress)
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_line  # noqa: E402

import waiterbt  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
MISSIONS = [ROOT / "missions" / "cocktail.yaml", ROOT / "missions" / "evening.yaml"]

#: part -> (file suffix, function name) entry points; nested parts are subtracted
ENTRIES: dict[str, list[tuple[str, str]]] = {
    "guests": [("sim/guests.py", "step")],
    "IR ray casting": [("drivers/sim.py", "_measure")],
    "base exact step": [("sim/base.py", "advance"), ("sim/base.py", "command")],
    "collisions": [
        ("drivers/sim.py", "_near"),
        ("world/raycast.py", "sweep_disc"),
        ("world/raycast.py", "disc_gap"),
    ],
    "driver (all)": [
        ("drivers/sim.py", "read"),
        ("drivers/sim.py", "command"),
        ("drivers/sim.py", "advance"),
        ("drivers/sim.py", "truth"),
        ("drivers/sim.py", "notice"),
    ],
    "path planning": [("nav/planner.py", "__init__"), ("nav/planner.py", "plan")]
    + [("nav/follow.py", "__init__")],
    "tree (all)": [("py_trees/behaviour.py", "tick_once")],
    "motion engine": [("motion/engine.py", "step")],
    "recorders / trace": [("runtime/records.py", "tick"), ("runtime/trace.py", "tick")],
    "summary": [("runtime/summary.py", "summarise")],
    "run (all)": [("runtime/runner.py", "_loop")],
}


def cumulative(stats: pstats.Stats, entries: list[tuple[str, str]]) -> float:
    total = 0.0
    for (filename, _line, name), (_cc, _nc, _tt, ct, _callers) in stats.stats.items():  # type: ignore[attr-defined]
        if any(filename.endswith(f) and name == n for f, n in entries):
            total += ct
    return total


def parts(path: Path, seconds: float, seed: int) -> tuple[dict[str, float], int, float]:
    mission = waiterbt.load_mission(path)
    t0 = time.process_time()
    ticks = waiterbt.run_mission(mission, seed=seed, duration=seconds).as_dict()["ticks"]
    cpu = (time.process_time() - t0) / ticks
    profiler = cProfile.Profile()
    profiler.enable()
    waiterbt.run_mission(mission, seed=seed, duration=seconds)
    profiler.disable()
    stats = pstats.Stats(profiler)
    c = {name: cumulative(stats, e) for name, e in ENTRIES.items()}
    sim = c["guests"] + c["IR ray casting"] + c["base exact step"] + c["collisions"]
    out = {
        "guests": c["guests"],
        "IR ray casting": c["IR ray casting"],
        "base exact step": c["base exact step"],
        "collisions": c["collisions"],
        "driver plumbing": c["driver (all)"] - sim,
        "path planning": c["path planning"],
        "tree and nodes": c["tree (all)"] - c["path planning"],
        "motion engine": c["motion engine"],
        "recorders / trace": c["recorders / trace"],
        "summary": c["summary"],
    }
    out["runner"] = c["run (all)"] - sum(out.values()) + out["summary"]
    return out, ticks, cpu


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("missions", nargs="*", type=Path, default=MISSIONS)
    parser.add_argument("--seconds", type=float, default=600.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    print(machine_line())
    results = {p.name: parts(p, args.seconds, args.seed) for p in args.missions}
    names = list(next(iter(results.values()))[0])
    header = " | ".join(f"{m} µs/tick (share)" for m in results)
    print(f"{args.seconds:g} s, seed {args.seed}; profiled µs per tick and share of the run")
    print(f"| part | {header} |")
    print("|---|" + "---|" * len(results))
    for name in names:
        cells = []
        for part, ticks, _cpu in results.values():
            total = sum(part.values())
            cells.append(f"{1e6 * part[name] / ticks:.1f} ({100 * part[name] / total:.0f} %)")
        print(f"| {name} | " + " | ".join(cells) + " |")
    cells = [f"{1e6 * sum(p.values()) / t:.1f}" for p, t, _ in results.values()]
    print("| all, profiled | " + " | ".join(cells) + " |")
    cells = [f"{1e6 * cpu:.1f}" for _, _, cpu in results.values()]
    print("| all, not profiled (CPU time) | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
