"""Run a mission on the simulator (default) or the real robot, with a trace and a summary.

Exit codes (docs/outcomes.md): 0 success (the tree succeeded) or completed (the duration ran
out), 1 failure (the tree failed), 2 a bad mission/world/robot file or option, 3 a driver or
hardware fault (the robot is commanded to zero first), 4 collided, 5 spilled (simulation: the
run stops at once, the robot brought to rest), 6 held (no progress for the hold limit while a
motion node ran), 130 interrupted by Ctrl-C or a kill (SIGTERM). However a run ends, the robot
is brought to a stop and the trace and summary are closed first. A simulated run with no
duration stops after one hour of mission time.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from typing import Any

from waiterbt.core.options import seconds, seed
from waiterbt.plugins import driver_names
from waiterbt.runtime.summary import first_offer_text, slosh_share


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("mission", metavar="MISSION.yaml", help="the mission file")
    add_run_options(parser)
    parser.add_argument(
        "--hold-limit",
        type=seconds,
        metavar="TIME",
        help="end the run 'held' after this long without progress (default 60 s; 'inf': never)",
    )
    parser.add_argument(
        "--realtime", action="store_true", help="tick on the wall clock (always with hardware)"
    )
    parser.add_argument(
        "--speed",
        type=float,
        metavar="FACTOR",
        help="simulation: tick on the wall clock, FACTOR times as fast as life",
    )
    _add_recorder_flags(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress, no summary text")


def add_run_options(parser: argparse.ArgumentParser) -> None:
    """What a mission is run with, for ``waiterbt run`` and ``waiterbt view`` alike: ``--seed``,
    ``--duration``, ``--world``, ``--robot``, ``--driver`` (then :func:`resolve_files`)."""
    parser.add_argument("--seed", type=seed, help="random seed (default: the mission's seed)")
    parser.add_argument(
        "--duration",
        type=seconds,
        metavar="TIME",
        help="stop after this mission time: seconds, or a quantity such as '5 min'",
    )
    parser.add_argument(
        "--world", metavar="FILE", help="world: a shipped name or a file (default: the mission's)"
    )
    parser.add_argument(
        "--robot",
        metavar="FILE",
        help="robot profile: a shipped name or a file (default: the mission's)",
    )
    parser.add_argument(
        "--driver",
        choices=driver_names(),
        default="sim",
        help="sim (default), hardware, or an installed plug-in's driver",
    )


def resolve_files(args: argparse.Namespace) -> None:
    """``args.world`` and ``args.robot`` become the files they name: a name is a shipped file,
    a path is relative to the working directory and must be there (else a UsageError)."""
    from waiterbt.core.shipped import resolve_option

    if args.world:
        args.world = str(resolve_option("world", args.world, "--world"))
    if args.robot:
        args.robot = str(resolve_option("robot", args.robot, "--robot"))


def given_files(args: argparse.Namespace) -> Any:
    """``--world`` and ``--robot`` (resolved by :func:`resolve_files`) read once, here, to
    be checked and run in place of the mission's own (whose files are then not read; a
    randomised world is sampled per seed by the run)."""
    from pathlib import Path

    from waiterbt.mission.loader import Given
    from waiterbt.mission.resolve import robot_option, world_option

    world = world_option(args.world, "--world") if args.world else None
    robot = robot_option(args.robot, "--robot") if args.robot else None
    return Given(
        world=world,
        world_path=Path(args.world) if args.world else None,
        robot=robot,
        robot_path=Path(args.robot) if args.robot else None,
    )


def _add_recorder_flags(parser: argparse.ArgumentParser) -> None:
    """A flag per recorder of the registry (``waiterbt/record/registry.py``): the built-ins'
    and every installed plug-in's. A broken plug-in is told when the run starts."""
    from waiterbt.plugins import PluginError
    from waiterbt.record.registry import BUILTIN, OPTIONS, plugin_recorders

    kinds = list(BUILTIN)
    try:
        kinds += plugin_recorders()
    except PluginError as exc:
        parser.set_defaults(_recorder_error=exc)
    for kind in kinds:
        options: dict[str, Any] = {"help": kind.help, "dest": kind.dest}
        if kind.argument is None:
            options["action"] = "store_true"
        else:
            options.update(metavar=kind.argument, nargs=kind.nargs, const=kind.const)
            if kind.type is not None:
                options["type"] = kind.type
        try:
            parser.add_argument(kind.flag, **options)
        except argparse.ArgumentError:
            error = PluginError(f"recorder plug-in {kind.origin}: {kind.flag} is taken")
            parser.set_defaults(_recorder_error=error)
    for option in OPTIONS:  # what the built-ins read (--ros-distro)
        parser.add_argument(
            option.flag,
            dest=option.dest,
            choices=option.choices,
            default=option.default,
            metavar=option.metavar,
            help=option.help,
        )
    parser.set_defaults(_recorder_kinds=kinds)


def run(args: argparse.Namespace) -> int:
    from waiterbt.mission.files import load_runnable
    from waiterbt.runtime.runner import RunOptions, run_mission

    resolve_files(args)
    # every file of the mission read once, here; --world and --robot in place of its own
    mission = load_runnable(args.mission, given=given_files(args))
    recorders = _recorders(args)
    options = RunOptions(
        seed=args.seed,
        duration_s=args.duration,
        driver=args.driver,
        # --speed paces a simulation (a driver of something real always goes as fast as life)
        realtime=args.realtime or args.speed is not None,
        speed=1.0 if args.speed is None else args.speed,
        progress=None if args.quiet else _Progress(),
        recorders=recorders,
        hold_limit_s=args.hold_limit,
    )
    # a kill (SIGTERM) stops the robot and closes the records exactly like Ctrl-C
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        result = run_mission(mission, options)
    finally:
        signal.signal(signal.SIGTERM, previous)
    if not args.quiet:
        print("\r\033[K" if sys.stderr.isatty() else "", end="", file=sys.stderr)
        print(human_summary(result.summary))
    elif result.exit_code not in (0, 130):
        print(headline(result.summary), file=sys.stderr)
    plot = getattr(args, "recorder_plot", None)
    # the --plot recorder drew its image as the run closed
    if plot and not args.quiet and any(getattr(r, "plotted", None) for r in recorders):
        print(f"plot: {plot}")
    return result.exit_code


def _recorders(args: argparse.Namespace) -> list[Any]:
    """The recorders the flags ask for (each imported only when asked for)."""
    from waiterbt.record.registry import chosen

    error = getattr(args, "_recorder_error", None)
    if error is not None:
        raise error
    recorders = chosen(getattr(args, "_recorder_kinds", ()), vars(args))
    from waiterbt.plugins import driver_class
    from waiterbt.record.graph_tree import GraphTreeLog, publishes_tree_log

    if publishes_tree_log(driver_class(args.driver)):  # (--driver ros2: the tree on its graph)
        recorders.append(GraphTreeLog())
    return recorders


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


#: the statuses whose summary says where the run ended and why
_TOLD = ("failure", "collided", "spilled", "held", "fault", "interrupted", "error")


def headline(s: dict[str, Any]) -> str:
    """The summary's first line: the status, the mission time and, unless the run succeeded,
    which node was running, where the robot was and why it ended (``docs/outcomes.md``)."""
    end = s.get("end")
    # a collision or a spill is told at its own time (it may come during the closing stop)
    t = end["t_s"] if end and s["status"] in ("collided", "spilled") else s["sim_time_s"]
    text = f"{s['mission']}: {s['status']} after {t:.1f} s"
    if end and s["status"] in _TOLD:
        x, y = end["pose"]
        text += f" in '{end['node']}' at ({x:.3f}, {y:.3f}): {end['reason']}"
    return text


def human_summary(s: dict[str, Any]) -> str:
    """A few lines for a person; the JSON summary has everything."""
    lines = [
        headline(s)
        + ("\n " if s["status"] in _TOLD else "")
        + f" ({s['ticks']} ticks, {s['wall_time_s']:.2f} s wall, driver {s['driver']},"
        f" seed {s['seed']})",
        f"  distance {s['distance_m']:.2f} m, peak speed {s['peak_speed']:.3f} m/s, "
        f"peak accel {s['peak_accel']:.3f} m/s², peak jerk {s['peak_jerk']:.3f} m/s³",
        f"  e-stops {s['estops']}, docks {s['docks']}, collisions {s['collisions']}, "
        f"spilled {'YES' if s['spilled'] else 'no'}"
        + (
            f", slosh peak {slosh_share(s['slosh_peak_ratio'])}"
            if s.get("slosh_peak_ratio") is not None
            else ""
        ),
        f"  final pose ({s['final_pose'][0]:.3f}, {s['final_pose'][1]:.3f})"
        + (
            f", true ({s['true_final_pose'][0]:.3f}, {s['true_final_pose'][1]:.3f})"
            if "true_final_pose" in s
            else ""
        ),
    ]
    waits = first_offer_text(s)
    if waits is not None:
        lines.append(waits)
    if s.get("estops_in_place"):
        lines.append(
            f"  e-stops in place (within 5 cm of the previous one) {s['estops_in_place']}, "
            f"longest stall {s['longest_stall_s']:.0f} s"
        )
    if s.get("trace_capped_at_s") is not None:
        lines.append(
            f"  trace: capped at {s['trace_rows']} rows (t = {s['trace_capped_at_s']:.1f} s); "
            "the run went on"
        )
    if s["status"] == "completed" and "default cap" in (s.get("end") or {}).get("reason", ""):
        lines.append(f"  {s['end']['reason']} (give a duration: or --duration)")
    return "\n".join(lines)


def progress_line(summary: dict[str, Any]) -> str:
    """The progress line of a run so far, saying what holds the robot if anything does."""
    text = (
        f"{summary['mission']}: t={summary['sim_time_s']:.0f} s, e-stops {summary['estops']}, "
        f"docks {summary['docks']}, collisions {summary['collisions']}"
    )
    holding = summary.get("holding")
    if holding:
        text += f"; held {holding['for_s']:.0f} s by {holding['by']}"
    return text


class _Progress:
    """A progress line on stderr, shown once a run has taken more than a few wall seconds."""

    def __init__(self, after_s: float = 3.0):
        self.start = time.monotonic()
        self.after_s = after_s
        self.tty = sys.stderr.isatty()
        self.last = 0.0

    def __call__(self, summary: dict[str, Any]) -> None:
        now = time.monotonic()
        if now - self.start < self.after_s or now - self.last < (0.5 if self.tty else 10.0):
            return
        self.last = now
        text = progress_line(summary)
        if self.tty:
            print("\r\033[K" + text, end="", file=sys.stderr, flush=True)
        else:
            print(text, file=sys.stderr, flush=True)
