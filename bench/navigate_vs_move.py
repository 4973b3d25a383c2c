"""navigate from the ballroom's start to each table and the bar, against the same path driven
as ``move`` legs that stop at each corner (docs/navigation.md).

    python bench/navigate_vs_move.py [--seed S] [--no-drift] [--limits V A J] [--slosh]
                                     [--places NAME ...]

Both run in ``missions/worlds/ballroom_empty.yaml`` with the default robot (odometry drift
on), the limits of ``missions/evening.yaml`` and a resume-mode e-stop guard. The ``move``
legs follow the path ``navigate`` plans (recorded from it: its corners, in the odometry
frame; navigate takes two corners close together as one, and drives the legs in brackets),
so only the way of taking the corners differs. ``navigate``'s time is split
into its path and the short move that closes the last gap to the place with the IR
(docs/navigation.md#arriving-by-the-ir), which the ``move`` legs do not make; "faster"
compares the paths. "bound": the legs' time over the whole path's rest-to-rest time (plus
the shaper's length with ``--slosh``): navigate with corners that cost nothing, the path not
cut. The last column is how far the robot truly ends from the 0.45 m gap to the place's
outline. ``--limits`` replaces the evening's 0.3 m/s, 0.3 m/s², 0.5 m/s³; ``--slosh`` runs
both with ``profile: slosh``. The last lines total the trips with corners: the sum of the
legs' times over the sum of navigate's paths, and the same for the bound.
"""

from __future__ import annotations

import argparse
import csv
import math
import tempfile
from dataclasses import replace
from pathlib import Path

import waiterbt.nodes.navigate as navigate_node
from waiterbt.mission import load_mission
from waiterbt.motion.limits import Limits, rest_to_rest_duration
from waiterbt.motion.shaping import Shaper
from waiterbt.motion.slosh import Glass
from waiterbt.nav.follow import PathFollower, wider_corners
from waiterbt.nav.planner import path_length
from waiterbt.robot.profile import DEFAULT, RobotProfile
from waiterbt.runtime.runner import RunOptions, run_mission
from waiterbt.world.model import World, load_world
from waiterbt.world.randomise import clearance

ROOT = Path(__file__).resolve().parent.parent
WORLD = ROOT / "missions" / "worlds" / "ballroom_empty.yaml"
HEAD = """\
mission: {name}
duration: 300
limits: {{speed: {v}, accel: {a}, jerk: {j}, emergency: {{accel: 1.0, jerk: 5.0}}{profile}}}
world: {world}
tree:
  selector:
    - estop_guard: {{range: 0.3, mode: resume}}
"""


#: the paths navigate's followers were given (odometry frame), in order
FOLLOWED: list[list[tuple[float, float]]] = []
#: the paths navigate planned (map frame), before it took close corners as one
PLANNED: list[list[tuple[float, float]]] = []


def recording_wider_corners(path, free, *args, **kwargs):  # type: ignore[no-untyped-def]
    """navigate's :func:`~waiterbt.nav.follow.wider_corners`, recording the planned path."""
    PLANNED.append([(float(x), float(y)) for x, y in path])
    return wider_corners(path, free, *args, **kwargs)


class RecordingFollower(PathFollower):
    """navigate's path follower, recording each path it is given (for the legs)."""

    def __init__(self, path, *args, **kwargs):  # type: ignore[no-untyped-def]
        super().__init__(path, *args, **kwargs)
        FOLLOWED.append(list(self.path))


def run(text: str, seed: int, robot: RobotProfile) -> tuple[dict, float]:
    """The summary, and when the IR closing move began (the run's end if there was none)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "m.yaml"
        path.write_text(text)
        trace = Path(tmp) / "t.csv"
        summary = run_mission(
            load_mission(path), RunOptions(seed=seed, robot=robot, trace=str(trace))
        ).summary
        with trace.open() as f:
            closing = [float(r["t"]) for r in csv.DictReader(f) if "the IR puts" in r["event"]]
        return summary, closing[0] if closing else summary["sim_time_s"]


def true_gap(summary: dict, world: World, place: str) -> float:
    """The robot's true rim-to-outline gap to ``place`` at the end, in cm off 0.45 m."""
    x, y = summary["true_final_pose"]
    obj = next(o for o in world.objects if getattr(o, "name", "") == place)
    gap = clearance(obj, (x + world.start[0], y + world.start[1])) - DEFAULT.radius_m
    return (gap - 0.45) * 100


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-drift", action="store_true", help="perfect odometry")
    parser.add_argument("--limits", type=float, nargs=3, default=(0.3, 0.3, 0.5))
    parser.add_argument("--slosh", action="store_true", help="limits: {profile: slosh}")
    parser.add_argument("--places", nargs="+", help="only these (default: tables 1-8, bar)")
    args = parser.parse_args()
    v, a, j = args.limits
    head = HEAD.replace("{v}", f"{v:g}").replace("{a}", f"{a:g}").replace("{j}", f"{j:g}")
    head = head.replace("{profile}", ", profile: slosh" if args.slosh else "")
    robot = DEFAULT
    if args.no_drift:
        robot = replace(DEFAULT, sim=replace(DEFAULT.sim, odometry_slip=0.0, wheel_scale=0.0))
    glass = Glass.from_config(robot.glass)
    delay = Shaper.design("zv", glass.omega1, glass.damping).delay_s if args.slosh else 0.0
    world = load_world(WORLD)
    places = args.places or [f"table {k}" for k in range(1, 9)] + ["bar"]
    navigate_node.PathFollower = RecordingFollower  # type: ignore[misc]
    navigate_node.wider_corners = recording_wider_corners
    print(
        "| to | legs (driven) | navigate s (path + IR closing) | move legs s | faster (paths) |"
        " bound |"
        " collisions | peak slosh | belief error cm | gap off 0.45 m, cm (navigate / legs) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    sums = [0.0, 0.0, 0.0]  # legs, navigate's paths, corners free: over trips with corners
    for place in places:
        FOLLOWED.clear()
        PLANNED.clear()
        nav, closing_at = run(
            head.format(name="nav", world=WORLD) + f"    - navigate: {{to: {place}}}\n",
            args.seed,
            robot,
        )
        # the corners navigate planned, in the odometry frame (the start's)
        sx, sy = world.start
        path = [(x - sx, y - sy) for x, y in PLANNED[0]] if PLANNED else FOLLOWED[0]
        taken = len(FOLLOWED[0]) - 1  # the legs navigate drove (close corners taken as one)
        legs = "".join(f"        - move: {{to: [{x:.6f}, {y:.6f}]}}\n" for x, y in path[1:])
        moves, _ = run(
            head.format(name="legs", world=WORLD) + "    - sequence:\n" + legs, args.seed, robot
        )
        whole = rest_to_rest_duration(path_length(path), Limits(v, a, j)) + delay
        if len(path) > 2:
            sums = [sums[0] + moves["sim_time_s"], sums[1] + closing_at, sums[2] + whole]
        end = math.dist(nav["final_pose"], nav["true_final_pose"]) * 100
        closing = nav["sim_time_s"] - closing_at
        replans = "" if len(FOLLOWED) == 1 else f", {len(FOLLOWED)} paths"
        print(
            f"| {place} | {len(path) - 1} ({taken}) |"
            f" {closing_at:.2f} + {closing:.2f} ({nav['status']}{replans}) |"
            f" {moves['sim_time_s']:.2f} ({moves['status']}) |"
            f" {moves['sim_time_s'] / closing_at:.3f}x |"
            f" {moves['sim_time_s'] / whole:.3f}x |"
            f" {nav['collisions']} / {moves['collisions']} |"
            f" {100 * nav['slosh_peak_ratio']:.1f} % / {100 * moves['slosh_peak_ratio']:.1f} % |"
            f" {end:.1f} |"
            f" {true_gap(nav, world, place):+.1f} / {true_gap(moves, world, place):+.1f} |"
        )
    if sums[1] > 0:
        print(
            f"\ntrips with corners: legs {sums[0]:.2f} s, navigate {sums[1]:.2f} s:"
            f" {sums[0] / sums[1]:.3f}x (bound {sums[0] / sums[2]:.3f}x, corners free"
            f" {sums[2]:.2f} s)"
        )


if __name__ == "__main__":
    main()
