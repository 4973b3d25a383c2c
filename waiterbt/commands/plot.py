"""Plot a trace: which leaf ran when, commanded velocity and the IR range ahead, the slosh
against the freeboard, and the path over the world map with the guests' paths and the
e-stops; or, with --waits, the waits to a first offer of two or more sweeps side by side
(needs the 'plot' extra: matplotlib)."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "trace",
        metavar="TRACE.csv",
        nargs="?",
        help="a trace written by 'waiterbt run --trace' (not with --waits)",
    )
    parser.add_argument("-o", "--output", required=True, metavar="FIG.png", help="image to write")
    parser.add_argument(
        "--world", metavar="FILE", help="draw this world (a shipped name or a file) under the path"
    )
    parser.add_argument(
        "--mission",
        metavar="FILE",
        help="the run's mission: its world (unless --world), keep-out zones, serve leaves",
    )
    parser.add_argument(
        "--seed", type=int, help="the run's seed, to draw a randomised world as it was sampled"
    )
    parser.add_argument(
        "--guests",
        metavar="FILE.csv",
        help="the guests' paths (default: NAME.guests.csv next to the trace, if there)",
    )

    parser.add_argument(
        "--waits",
        nargs="+",
        metavar="SWEEP.json",
        help="instead of a trace: the waits to a first offer of 2-6 sweeps"
        " ('waiterbt sweep --summary'), side by side",
    )


def run(args: argparse.Namespace) -> int:
    from waiterbt.core.errors import UsageError

    if args.waits:
        if args.trace is not None:
            raise UsageError("give a trace or --waits, not both")
        from waiterbt.tools.waits_plot import plot_waits

        print(f"wrote {plot_waits(args.waits, args.output)}")
        return 0
    if args.trace is None:
        raise UsageError("give a trace (TRACE.csv) or --waits SWEEP.json SWEEP.json")
    from waiterbt.mission.resolve import world_option
    from waiterbt.record.guest_trace import guests_path_for
    from waiterbt.robot.profile import DEFAULT
    from waiterbt.tools.plot import plot_trace
    from waiterbt.world.model import World
    from waiterbt.world.randomise import sample_world

    given = world_option(args.world, "--world") if args.world else None
    mission = None
    if args.mission:
        from waiterbt.mission import load_mission
        from waiterbt.mission.loader import Given

        # its files read once, here; a --world in place of its own (then not read)
        mission = load_mission(args.mission, given=Given(world=given))
    base: World | None
    if given is not None:
        base = given
    else:
        base = mission.world if mission is not None else None
    world = None
    if base is not None:
        seed = args.seed if args.seed is not None else (mission.seed if mission else 0)
        world = sample_world(base, seed)
    guests: Path | None = Path(args.guests) if args.guests else guests_path_for(args.trace)
    if not args.guests and guests is not None and not guests.exists():
        guests = None
    robot = mission.robot if mission is not None else DEFAULT
    out = plot_trace(
        args.trace,
        args.output,
        world,
        mission=mission,
        guests=guests,
        robot_radius_m=robot.radius_m,
    )
    print(f"wrote {out}")
    return 0
