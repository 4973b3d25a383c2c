"""waiterbt tune: the fastest accel and jerk that keep the glass's peak slosh under a margin.

    waiterbt tune MISSION.yaml [--glass radius=0.045,fill=0.08,freeboard=0.01,damping=0.01]
                  [--margin 0.5] [--seed N] [--roam S] [--steps N]
                  [--write OUT.yaml | --in-place]

Runs the mission in the simulator (the robot profile's motor lag and glass) at each candidate
of a grid (:func:`waiterbt.tools.tune.tune`), prints the best limits and the time saved, and with
``--write``/``--in-place`` puts them into the mission file (only the ``limits:`` values change;
the result is validated again). ``--write`` never overwrites an existing file.
Exit codes: 0 done, 1 no candidate kept the slosh under the margin, 2 bad usage or file.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from waiterbt.commands.progress import RunsProgress
from waiterbt.core.errors import UsageError
from waiterbt.core.options import fraction, seconds, seed

_GLASS_KEYS = {
    "radius": "radius_m",
    "fill": "fill_m",
    "freeboard": "freeboard_m",
    "damping": "damping",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("mission", metavar="MISSION.yaml", help="the mission file")
    parser.add_argument(
        "--glass",
        metavar="radius=R,fill=H,freeboard=F",
        help="the glass in metres (default: the robot profile's); also damping=Z",
    )
    parser.add_argument(
        "--margin",
        type=fraction,
        default=0.5,
        help="largest peak slosh, as a fraction of freeboard",
    )
    parser.add_argument("--seed", type=seed, help="random seed (default: the mission's)")
    parser.add_argument(
        "--roam",
        type=seconds,
        default=120.0,
        metavar="S",
        help="seconds to run open-ended missions",
    )
    parser.add_argument(
        "--steps",
        type=int,
        default=9,
        metavar="N",
        help="grid values per axis, accel and jerk (default 9: 90 runs; 2: a quick look)",
    )
    out = parser.add_mutually_exclusive_group()
    out.add_argument("--write", nargs="?", const="", metavar="OUT.yaml", help="write a new file")
    out.add_argument("--in-place", action="store_true", help="rewrite the mission file itself")


def parse_glass(text: str) -> dict[str, float]:
    """``radius=0.045,fill=0.08`` -> ``{"radius_m": 0.045, "fill_m": 0.08}`` (metres)."""
    out: dict[str, float] = {}
    for item in filter(None, (p.strip() for p in text.split(","))):
        key, sep, value = item.partition("=")
        if not sep or key.strip() not in _GLASS_KEYS:
            raise UsageError(
                f"--glass: '{item}' is not KEY=VALUE with KEY one of {', '.join(_GLASS_KEYS)}"
            )
        try:
            number = float(value)
        except ValueError:
            raise UsageError(
                f"--glass: {key.strip()} must be a number in metres, not '{value}'"
            ) from None
        if not number > 0 and key.strip() != "damping":
            raise UsageError(f"--glass: {key.strip()} must be positive")
        out[_GLASS_KEYS[key.strip()]] = number
    return out


def run(args: argparse.Namespace) -> int:
    from waiterbt.mission import load_mission
    from waiterbt.tools.tune import grids, mission_glass, rebase_paths, tune, write_limits

    if not 0 < args.margin <= 1:
        raise UsageError("--margin must be in (0, 1]: a fraction of the freeboard")
    if args.roam <= 0:
        raise UsageError("--roam must be positive")
    if not 2 <= args.steps <= 50:
        raise UsageError(f"--steps must be a whole number from 2 to 50, not {args.steps}")
    source = Path(args.mission)
    target = None
    if args.in_place:
        target = source
    elif args.write is not None:
        target = Path(args.write) if args.write else source.with_suffix(".tuned.yaml")
        if target.exists():
            raise UsageError(f"{target} exists; choose another --write file or use --in-place")
    mission = load_mission(source)  # every file of the mission read once, here
    glass = mission_glass(mission, **parse_glass(args.glass or ""))
    accels, jerks = grids(args.steps, mission.profile)
    # a tune takes seconds to minutes: on a terminal, a line says how far it has come
    progress = RunsProgress("tune", "within the margin", every_s=None)
    result = tune(
        mission, glass, args.margin, accels, jerks, roam_s=args.roam, seed=args.seed,
        progress=progress,
    )  # fmt: skip
    progress.done()
    print(report(result))
    if result.best is None:
        return 1
    if target is not None:
        best = result.best.limits
        # an emergency stop must brake at least as hard as a normal one: raise its limits
        # with the tuned ones when they would be softer (the loader warns otherwise)
        em = mission.emergency
        raise_em = best.accel > em.accel or best.jerk > em.jerk
        emergency = (max(em.accel, best.accel), max(em.jerk, best.jerk)) if raise_em else None
        text = write_limits(mission.text, best.accel, best.jerk, emergency)
        if target.parent.resolve() != source.parent.resolve():
            # elsewhere: the robot, world, map and includes are named relative to the copy
            text = rebase_paths(text, source.parent, target.parent)
        tmp = target.with_name(target.name + ".tmp")
        tmp.write_text(text, encoding="utf-8")
        try:
            load_mission(tmp)  # the edited file must still be a valid mission
        except Exception:
            tmp.unlink()
            raise
        tmp.replace(target)
        print(f"wrote {target}")
        if emergency is not None:
            print(
                f"raised limits.emergency to accel {emergency[0]:g} m/s², jerk"
                f" {emergency[1]:g} m/s³ (it was softer than the tuned limits)"
            )
    return 0


def report(result) -> str:  # noqa: ANN001 - a waiterbt.tools.tune.TuneResult
    """What ``waiterbt tune`` prints."""
    g, s = result.glass, result.start
    lines = [
        f"glass R {100 * g.radius_m:g} cm, fill {100 * g.fill_m:g} cm, freeboard "
        f"{1000 * g.freeboard_m:g} mm (slosh period {g.period_s:.3f} s); margin "
        f"{result.margin:g} x freeboard; {len(result.trials)} runs",
        "current: " + _line(s, result.ends),
    ]
    if result.best is None:
        lines.append("no candidate kept the peak slosh under the margin")
        return "\n".join(lines)
    lines.append("tuned:   " + _line(result.best, result.ends))
    if result.ends:
        pct = 100 * result.saved_s / s.time_s if s.time_s else 0.0
        lines.append(f"saved {result.saved_s:.1f} s of {s.time_s:.1f} s ({pct:.0f} %)")
    else:
        gain = result.best.pace / s.pace if s.pace else float("inf")
        lines.append(f"{gain:.2f}x the distance per second of the current limits")
    return "\n".join(lines)


def _line(t, ends: bool) -> str:  # noqa: ANN001 - a waiterbt.tools.tune.Trial
    lim = t.limits
    what = f"{t.time_s:.1f} s" if ends else f"{t.distance_m:.2f} m in {t.time_s:.0f} s"
    tuned = " (slosh-tuned jerk)" if t.slosh_tuned else ""
    return (
        f"speed {lim.speed:g} m/s, accel {lim.accel:.4g} m/s², jerk {lim.jerk:.4g} m/s³{tuned}: "
        f"{what}, peak slosh {t.slosh_peak_ratio:.2f} x freeboard, {t.status}"
    )
