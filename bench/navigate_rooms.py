"""`navigate` in rooms nobody drew: to two named places and back home, one generated room a seed.

For each seed the room is ``waiterbt world generate --kind KIND --seed S`` (the kinds taken
in turn: restaurant, lounge, two_rooms, corridor), the two places are drawn from the room's
bar, tables, sofas and counters (not its pillars), and the route is the one
``docs/missions.md`` teaches for routes: a resume-mode guard over a sequence of ``navigate``
legs. Odometry drift is on (the robot profile's defaults). Each run reports: success, the
distance of the robot's *true* final position from its start (home), collisions, e-stops
and the social-navigation measures (a recorder reads the simulator's ground truth every tick):
time to goal (the successful runs' time), e-stops per hour of driving, the least distance from
the robot's rim to a guest's, and personal-space intrusions -- ticks (and separate episodes) in
which a guest's rim is within 0.45 m of the robot's while the robot moves. Rooms whose
standing guests close the only way to a place of the route for the whole run (the
ground-truth check of ``waiterbt/nav/feasible.py``) are reported as such, and the share home
is given over all rooms and over the rooms that can be done.

    PYTHONPATH=. python bench/navigate_rooms.py [--rooms 500] [--guests none] [--workers 2]

The figures of ``docs/benchmarks.md`` ("Navigate in generated rooms") come from this script.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import statistics
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_line  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
KINDS = ("restaurant", "lounge", "two_rooms", "corridor")
HOME_M = 0.5
#: a guest's rim this near the robot's while the robot moves is a personal-space intrusion (m)
PERSONAL_M = 0.45
#: the trace events in which navigate says why it fails
REASONS = ("blocked for", "no free path for", "stuck for", "no way round", "no progress for")
#: the robot moves when its true speed is above this (m/s)
MOVING_MPS = 0.01
#: navigate's default gap at a place (m): where the feasibility check looks for a spot
GAP_M = 0.45


class Social:
    """A recorder of the social-navigation measures, from the simulator's ground truth: the
    least rim-to-rim distance to a guest, the ticks and episodes of personal-space intrusion
    (a guest's rim within ``PERSONAL_M`` while moving), and what each e-stop saw."""

    def __init__(self) -> None:
        self.min_m = math.inf
        self.intrusion_ticks = 0
        self.intrusions = 0
        self.inside = False
        self.last: tuple[float, float] | None = None
        self.estops: list[str] = []
        self.radius = 0.0
        self.dt = 0.05
        self.why = ""
        self.odom_err = math.nan
        self.belief_err = math.nan

    def open(self, run) -> None:  # noqa: ANN001 - the RunView protocol
        self.radius = run.robot.radius_m
        self.dt = run.dt
        self.run = run

    def tick(self, run, record) -> None:  # noqa: ANN001
        truth = record.truth
        if truth is None:
            return
        here = (truth.x, truth.y)
        moving = self.last is not None and math.dist(here, self.last) > MOVING_MPS * self.dt
        self.last = here
        for e in record.events:  # why navigate gave up (its trace event), the last one
            if e.startswith("navigate: ") and any(w in e for w in REASONS):
                self.why = e
        if "estop" in record.events:
            belief = run.ctx.pose()
            self.estops.append(
                f"t={record.t:.1f} true=({truth.x:.2f},{truth.y:.2f}) belief=({belief[0]:.2f},"
                f"{belief[1]:.2f}) {run.ctx.guard.last_estop} | "
                + "; ".join(e for e in record.events if e != "estop")
            )
        sim = run.sim
        if sim is None:
            return
        places = sim.guests().places
        if not len(places):
            return
        d = np.hypot(places[:, 0] - truth.x, places[:, 1] - truth.y) - places[:, 2] - self.radius
        d = d[np.isfinite(d)]
        if not len(d):
            return
        near = float(d.min())
        self.min_m = min(self.min_m, near)
        intruding = moving and near < PERSONAL_M
        if intruding:
            self.intrusion_ticks += 1
            if not self.inside:
                self.intrusions += 1
        self.inside = intruding

    def close(self, run) -> None:  # noqa: ANN001
        # the belief's error at the end: the odometry's, and the map-corrected one's
        # (waiterbt/nav/localise.py; the odometry's when nothing corrected it); the truth
        # is in the start frame, as the odometry
        truth, pose = run.truth, run.ctx.pose()
        if truth is None:
            return
        self.odom_err = self.belief_err = math.dist(pose, (truth.x, truth.y))
        loc = getattr(run.ctx, "_map_localiser", None)
        if loc is not None:
            x, y = loc.to_map(pose, applied=False)
            start = loc.nav_map.start
            self.belief_err = math.dist((x - start[0], y - start[1]), (truth.x, truth.y))


MISSION = """\
mission: round {seed}
duration: 600
limits: {{speed: 0.3, accel: 0.3, jerk: 0.5, emergency: {{accel: 1.0, jerk: 5.0}}}}
world: {world}
tree:
  selector:
    - estop_guard: {{range: 0.3, mode: resume, clear_for: 2 s}}
    - sequence:
        - navigate: {{to: {first}}}
        - navigate: {{to: {second}}}
        - navigate: {{to: [{home_x}, {home_y}]}}
"""


def route(seed: int, guests: str, folder: Path) -> tuple[str, str, str]:
    """The mission text of seed's round, its room's kind and the two places."""
    from waiterbt.world.randomise import crowd_problem
    from waiterbt.world.rooms import generate, world_yaml

    kind = KINDS[seed % len(KINDS)]
    data = generate(kind, seed, guests, accept=lambda w: crowd_problem(w, seed))
    world = folder / f"{kind}_{seed}.yaml"
    world.write_text(world_yaml(data))
    names = [
        next(iter(entry.values()))["name"]
        for entry in data["objects"]
        if "at" in next(iter(entry.values()))
        and not next(iter(entry.values()))["name"].startswith("pillar")
    ]
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0x6E6176,)))
    first, second = (names * 2)[:2] if len(names) < 2 else rng.choice(names, 2, replace=False)
    home_x, home_y = data["robot"]["start"]
    text = MISSION.format(
        seed=seed, world=world, first=first, second=second, home_x=home_x, home_y=home_y
    )
    return text, kind, f"{first} -> {second}"


def one(args: tuple[int, str]) -> dict:
    import waiterbt

    seed, guests = args
    with tempfile.TemporaryDirectory() as tmp:
        text, kind, places = route(seed, guests, Path(tmp))
        mission = waiterbt.load_mission(text)
        closed = closed_places(mission, seed, places)
        social = Social()
        summary = waiterbt.run_mission(mission, seed=seed, recorders=[social]).as_dict()
    tx, ty = summary["true_final_pose"]
    return {
        "seed": seed,
        "kind": kind,
        "places": places,
        "status": summary["status"],
        "home_m": math.hypot(tx, ty),
        "collisions": summary["collisions"],
        "estops": summary["estops"],
        "time_s": summary["sim_time_s"],
        "reason": (summary.get("end") or {}).get("reason", "")
        + (f" ({social.why})" if social.why else ""),
        "min_guest_m": social.min_m,
        "intrusion_s": social.intrusion_ticks * social.dt,
        "intrusions": social.intrusions,
        "estop_log": social.estops,
        "odom_err_m": social.odom_err,
        "belief_err_m": social.belief_err,
        "closed": closed,
    }


def closed_places(mission, seed: int, places: str) -> list[str]:  # noqa: ANN001 - a Mission
    """The places of the route that no navigation can reach while the room's standing
    guests stand: the ground-truth check of ``waiterbt/nav/feasible.py`` on the concrete
    world of ``seed`` (the robot's disc kept the guard's margin off everything)."""
    from waiterbt.nav.feasible import unreachable

    world = mission.world_for(seed)
    goals = list(dict.fromkeys(places.split(" -> ")))
    return [str(g) for g in unreachable(world, goals, mission.robot.radius_m, gap_m=GAP_M)]


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a share k/n."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(centre - half, 0.0), min(centre + half, 1.0))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rooms", type=int, default=500)
    parser.add_argument("--first", type=int, default=0, help="first seed")
    parser.add_argument("--guests", choices=("none", "some", "crowded"), default="none")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--failures", action="store_true", help="list every run not home")
    parser.add_argument("--estops", action="store_true", help="list what every e-stop saw")
    parser.add_argument(
        "--jsonl",
        help="also write each room's row to this file (JSON, one a line) as soon as it ends, "
        "so a run cut short keeps the rooms it finished",
    )
    args = parser.parse_args(argv)
    seeds = range(args.first, args.first + args.rooms)
    rows = []
    with contextlib.ExitStack() as stack:
        out = (
            stack.enter_context(Path(args.jsonl).open("w", encoding="utf-8"))
            if args.jsonl
            else None
        )
        pool = stack.enter_context(ProcessPoolExecutor(args.workers))
        for row in pool.map(one, [(s, args.guests) for s in seeds]):
            rows.append(row)
            if out is not None:
                out.write(json.dumps(row) + "\n")
                out.flush()
    print(machine_line())
    n = len(rows)
    home = [r for r in rows if r["status"] == "success" and r["home_m"] <= HOME_M]
    lo, hi = wilson(len(home), n)
    print(f"{n} generated rooms (seeds {seeds.start}..{seeds.stop - 1}), guests: {args.guests}")
    print(
        f"home within {HOME_M} m: {len(home)} of {n} = {len(home) / n:.1%} (95 % {lo:.1%}-{hi:.1%})"
    )
    # rooms no navigation can do: a standing guest closes the only way to a place for the
    # whole run (waiterbt/nav/feasible.py, on the ground truth; docs/navigation.md)
    closed = [r for r in rows if r.get("closed")]
    if closed:
        feasible = [r for r in rows if not r.get("closed")]
        ok = sum(r in home for r in feasible)
        flo, fhi = wilson(ok, len(feasible))
        print(
            f"closed by standing guests (cannot be done): {len(closed)} rooms (seeds "
            f"{', '.join(str(r['seed']) for r in closed)}); home in "
            f"{sum(r in home for r in closed)} of them"
        )
        print(
            f"home over the {len(feasible)} rooms that can be done: {ok} of {len(feasible)} = "
            f"{ok / max(len(feasible), 1):.1%} (95 % {flo:.1%}-{fhi:.1%})"
        )
    hits = sum(r["collisions"] for r in rows)
    print(f"collisions: {hits} in {sum(r['collisions'] > 0 for r in rows)} runs")
    estops = [r["estops"] for r in rows]
    print(f"e-stops: {sum(estops)} in {sum(e > 0 for e in estops)} runs")
    times = [r["time_s"] for r in home]
    if times:
        q = np.percentile(times, [25, 75])
        print(
            f"time to goal (home runs): median {statistics.median(times):.1f} s "
            f"(quartiles {q[0]:.1f}-{q[1]:.1f} s)"
        )
    hours = sum(r["time_s"] for r in rows) / 3600
    print(f"e-stops per hour: {sum(estops) / hours:.1f} (over {hours * 60:.0f} min simulated)")
    near = [r["min_guest_m"] for r in rows if math.isfinite(r["min_guest_m"])]
    if near:
        q = np.percentile(near, [5, 50])
        print(
            f"least rim distance to a guest: min {min(near):.3f} m, 5th percentile "
            f"{q[0]:.3f} m, median {q[1]:.3f} m (over {len(near)} runs)"
        )
        intr = sum(r["intrusions"] for r in rows)
        intr_s = sum(r["intrusion_s"] for r in rows)
        print(
            f"personal-space intrusions (a guest's rim within {PERSONAL_M} m while moving): "
            f"{intr} episodes, {intr_s:.0f} s, {intr / hours:.1f} an hour, "
            f"in {sum(r['intrusions'] > 0 for r in rows)} runs"
        )
    for key, what in (("odom_err_m", "odometry"), ("belief_err_m", "belief (map-corrected)")):
        errs = [r[key] for r in rows if math.isfinite(r[key])]
        if errs:
            q = np.percentile(errs, [50, 95])
            print(
                f"{what} error at the end: median {q[0]:.3f} m, 95th percentile {q[1]:.3f} m, "
                f"max {max(errs):.3f} m"
            )
    print("| kind | rooms | home | e-stops | collisions |")
    print("|---|---|---|---|---|")
    for kind in KINDS:
        mine = [r for r in rows if r["kind"] == kind]
        ok = sum(r in home for r in mine)
        print(
            f"| {kind} | {len(mine)} | {ok} | {sum(r['estops'] for r in mine)} | "
            f"{sum(r['collisions'] for r in mine)} |"
        )
    statuses: dict[str, int] = {}
    for r in rows:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    print("statuses:", ", ".join(f"{k} {v}" for k, v in sorted(statuses.items())))
    if args.failures:
        for r in rows:
            if r not in home:
                shut = r.get("closed")
                print(
                    f"seed {r['seed']} {r['kind']} {r['places']}: {r['status']}, home "
                    f"{r['home_m']:.2f} m, e-stops {r['estops']}, {r['reason']}"
                    + (f" [closed by standing guests: {', '.join(shut)}]" if shut else "")
                )
    if args.estops:
        for r in rows:
            for line in r["estop_log"]:
                print(f"seed {r['seed']} {r['kind']} {r['status']}: {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
