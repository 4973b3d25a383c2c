"""Motion quality: route time against slosh for five motion-profile families, side by side.

Routes: the rhombus (four 1.46 m diagonal legs) and a table run of six zig-zag legs of
0.58-1.30 m. Each route is driven leg after leg by a ``MotionEngine`` at 20 Hz; its commanded
velocity goes to the simulator's omni base (:class:`waiterbt.sim.base.OmniBase`: wheel limits
and the robot's 0.1 s motor lag), whose true acceleration drives the glass's slosh model. After
the last leg the robot rests 3 s; the *residual* is the largest rise 1-3 s after the end.

Families:

- ``step``: an instant velocity step (ROS move_base style): the engine with huge accel/jerk;
- ``trapezoid``: acceleration-limited, no jerk limit (Nav2 velocity smoother style): Ruckig
  with a jerk limit 10^4 times the acceleration;
- ``seed``: the report's incremental S-curve (engine ``profile="seed"``, synchronized), with
  one update per tick and ``step = jerk * dt²``, so its jerk is the limit's (it has no
  acceleration limit: its acceleration peaks at ``sqrt(speed * jerk)``);
- ``optimal``: waiterbt's time-optimal jerk-limited S-curve;
- ``slosh-tuned``: optimal with the jerk lowered to ``waiterbt.tools.tune.slosh_jerk`` (jerk phase a
  whole number of slosh periods).

Part A compares them at the same limits; part B searches, per family, the limits with the
shortest route time that keep the peak slosh under half the freeboard. Part C is the rhombus
at the spill limit: the top speed of the diagonals (the wheel cap), today's S-curve against the
``slosh`` profile (its ZV, ZVD and EI shapers) at 20 and 100 Hz, each at the fastest accel
and jerk of a grid under half the freeboard, side by side with the minimum-time bound of the
plant (``bench/min_time_bound.py``, the ``bound`` extra), and the peak with the glass 20 %
off its model.

    PYTHONPATH=. python bench/motion_quality.py [--quick] [--only-c] [--out FILE.md]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_line  # noqa: E402

from waiterbt.motion.engine import MotionEngine, MotionState, rest_to_rest_duration  # noqa: E402
from waiterbt.motion.limits import Limits
from waiterbt.motion.seed import SeedProfile  # noqa: E402
from waiterbt.motion.slosh import Glass  # noqa: E402
from waiterbt.robot.profile import DEFAULT  # noqa: E402
from waiterbt.runtime.analysis import peaks  # noqa: E402
from waiterbt.sim.base import OmniBase  # noqa: E402
from waiterbt.tools.tune import geometric, slosh_jerk  # noqa: E402

DT = 0.05
LAG_S = DEFAULT.wheels.motor_lag_s
ROBOT_SPEED = DEFAULT.max_speed
ROUTES = {
    "rhombus": [(1.03, 1.03), (1.03, -1.03), (-1.03, -1.03), (-1.03, 1.03)],
    "zigzag": [(0.5, 0.3), (0.8, -0.6), (1.2, 0.5), (0.6, -0.9), (1.0, 0.8), (0.7, -0.4)],
}
GLASSES = {
    "R 3.5 cm": Glass(radius_m=0.035),
    "R 4.5 cm": Glass(radius_m=0.045),
}
FAMILIES = ("step", "trapezoid", "seed", "optimal", "slosh-tuned")


@dataclass
class Drive:
    time_s: float
    bound_s: float
    peak_accel: float  # commanded, central differences (m/s²)
    peak_jerk: float  # commanded (m/s³)
    true_accel: float  # the base's true peak acceleration (m/s²)
    peak_mm: float
    residual_mm: float
    freeboard_mm: float

    @property
    def peak_ratio(self) -> float:
        return self.peak_mm / self.freeboard_mm

    @property
    def spilled(self) -> bool:
        return self.peak_mm > self.freeboard_mm


def engine_for(family: str, lim: Limits, glass: Glass) -> MotionEngine:
    """The engine that drives ``family`` at ``lim`` (see the module docstring)."""
    v, a, j = lim.speed, lim.accel, lim.jerk
    if family == "step":
        return MotionEngine(Limits(v, 1e4, 1e8))
    if family == "trapezoid":
        return MotionEngine(Limits(v, a, 1e4 * a))
    if family == "seed":
        seed = SeedProfile(step=j * DT * DT, accel_period_s=DT, decel_period_s=DT)
        return MotionEngine(lim, profile="seed", seed_profile=seed)
    if family == "slosh-tuned":
        return MotionEngine(Limits(v, a, slosh_jerk(a, v, glass, max_jerk=j)))
    return MotionEngine(lim)


def drive(route: list, family: str, lim: Limits, glass: Glass, settle_s: float = 3.0) -> Drive:
    """Drive ``route`` with ``family`` at ``lim`` on the lagging base; measure it."""
    engine = engine_for(family, lim, glass)
    base = OmniBase(DEFAULT.wheels, LAG_S, glass)
    state = MotionState()
    cmds = [(0.0, 0.0)]
    peak_rise = true_acc = 0.0
    max_ticks = 20000
    for dx, dy in route:
        engine.move_by(dx, dy)
        for _ in range(max_ticks):
            out = engine.step(state, DT)
            state = out.state
            base.command(*state.velocity)
            du = base.u - base.x[1]
            true_acc = max(true_acc, math.hypot(du[0], du[1]) / LAG_S)
            peak_rise = max(peak_rise, base.advance(DT))
            cmds.append(state.velocity)
            if out.reached:
                break
    route_s = (len(cmds) - 1) * DT
    base.command(0.0, 0.0)
    residual = 0.0
    for k in range(round(settle_s / DT)):
        rise = base.advance(DT)
        peak_rise = max(peak_rise, rise)
        if (k + 1) * DT > 1.0:
            residual = max(residual, rise)
    v = np.array(cmds)
    _, p_acc, p_jerk = peaks(np.arange(len(v)) * DT, v)
    bound = sum(rest_to_rest_duration(math.hypot(dx, dy), lim) for dx, dy in route)
    return Drive(
        route_s, bound, p_acc, p_jerk, true_acc, 1e3 * peak_rise, 1e3 * residual,
        1e3 * glass.freeboard_m,
    )  # fmt: skip


# --- part A: the same limits ------------------------------------------------------------------

LIMIT_SETS = {
    "mission defaults v 0.1, a 0.1, j 0.1": Limits(0.1, 0.1, 0.1),
    "brisk v 0.4, a 0.5, j 2.0": Limits(0.4, 0.5, 2.0),
}


def part_a() -> list[str]:
    lines = []
    for label, lim in LIMIT_SETS.items():
        for route_name, route in ROUTES.items():
            lines += [
                "",
                f"**{route_name}**, {label} (time-optimal bound: Ruckig rest-to-rest per leg)",
                "",
                "| profile | glass | time s | / bound | peak a | peak j | true a | peak slosh mm "
                "| / freeboard | residual mm | spilled |",
                "|---|---|---|---|---|---|---|---|---|---|---|",
            ]
            for family in FAMILIES:
                for gname, glass in GLASSES.items():
                    d = drive(route, family, lim, glass)
                    lines.append(
                        f"| {family} | {gname} | {d.time_s:.2f} | {d.time_s / d.bound_s:.3f} "
                        f"| {d.peak_accel:.2f} | {d.peak_jerk:.1f} | {d.true_accel:.2f} "
                        f"| {d.peak_mm:.2f} | {d.peak_ratio:.2f} | {d.residual_mm:.2f} "
                        f"| {'yes' if d.spilled else 'no'} |"
                    )
    return lines


# --- part B: the largest limits under half the freeboard --------------------------------------


def candidates(family: str, n: int) -> list[Limits]:
    """The family's search grid (speed capped at the robot's 0.5 m/s)."""
    v = ROBOT_SPEED
    if family == "step":
        return [Limits(s, 1.0, 1.0) for s in geometric(0.02, v, 2 * n)]
    if family in ("trapezoid", "slosh-tuned"):
        return [Limits(v, a, 1e6) for a in geometric(0.05, 4.0, 2 * n)]
    if family == "seed":
        return [Limits(v, 1.0, j) for j in geometric(0.05, 40.0, 2 * n)]
    return [Limits(v, a, j) for a in geometric(0.05, 4.0, 2 * n) for j in geometric(0.2, 40.0, n)]


def describe(family: str, lim: Limits, glass: Glass) -> str:
    if family == "step":
        return f"v {lim.speed:.3f}"
    if family == "trapezoid":
        return f"v {lim.speed:.2f}, a {lim.accel:.3f}"
    if family == "seed":
        peak = math.sqrt(lim.speed * lim.jerk)
        return f"v {lim.speed:.2f}, j {lim.jerk:.3f} (a peaks at {peak:.2f})"
    if family == "slosh-tuned":
        j = slosh_jerk(lim.accel, lim.speed, glass)
        return f"v {lim.speed:.2f}, a {lim.accel:.3f}, j {j:.3f}"
    return f"v {lim.speed:.2f}, a {lim.accel:.3f}, j {lim.jerk:.3f}"


def part_b(n: int, margin: float = 0.5) -> list[str]:
    lines = [
        "",
        f"Grid search (geometric, {2 * n} values per 1-D family, {2 * n} x {n} for optimal), "
        f"peak slosh < {margin:g} x freeboard, speed capped at {ROBOT_SPEED:g} m/s:",
        "",
        "| route | glass | profile | best limits | time s | peak slosh / freeboard | residual mm |",
        "|---|---|---|---|---|---|---|",
    ]
    for route_name, route in ROUTES.items():
        for gname, glass in GLASSES.items():
            for family in FAMILIES:
                best = None
                for lim in candidates(family, n):
                    d = drive(route, family, lim, glass)
                    if d.peak_ratio < margin and (best is None or d.time_s < best[1].time_s):
                        best = (lim, d)
                if best is None:
                    lines.append(f"| {route_name} | {gname} | {family} | none | - | - | - |")
                    continue
                lim, d = best
                lines.append(
                    f"| {route_name} | {gname} | {family} | {describe(family, lim, glass)} "
                    f"| {d.time_s:.2f} | {d.peak_ratio:.2f} | {d.residual_mm:.2f} |"
                )
    return lines


# --- part C: the rhombus at the spill limit, against the bound ------------------------------


def part_c(quick: bool, margin: float = 0.5) -> list[str]:
    from dataclasses import replace

    import min_time_bound as mtb

    glass = Glass.from_config(DEFAULT.glass)
    cap = mtb.wheel_cap(ROUTES["rhombus"][0])
    leg = math.hypot(*ROUTES["rhombus"][0])
    bound = 4 * mtb.bound(leg, cap, margin * glass.freeboard_m, glass, 200 if quick else 400)
    accels = [0.4, 0.8, 1.2, 1.4, 1.52, 1.7, 2.0]
    jerks = [4.0, 16.0, 64.0, 512.0]
    if not quick:
        accels = [0.4, 0.6, 0.8, 1.0, 1.2, 1.3, 1.4, 1.44, 1.48, 1.52, 1.56, 1.6, 1.7, 1.8, 2.0]
        jerks = [4.0, 16.0, 32.0, 64.0, 256.0, 512.0, 1000.0]
    lines = [
        "",
        f"**rhombus at the spill limit**: speed {cap:.4f} m/s (the diagonal wheel cap), peak "
        f"< {margin:g} x freeboard; minimum-time bound of the plant {bound:.3f} s "
        "(bench/min_time_bound.py)",
        "",
        "| profile | tick | accel / jerk | rhombus s | / bound | peak / freeboard | R -20 % | "
        "R +20 % | fill -20 % | fill +20 % |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    off = [
        replace(glass, radius_m=glass.radius_m * 0.8),
        replace(glass, radius_m=glass.radius_m * 1.2),
        replace(glass, fill_m=glass.fill_m * 0.8),
        replace(glass, fill_m=glass.fill_m * 1.2),
    ]
    for name, profile, shaper in (
        ("S-curve (optimal)", "optimal", "zv"),
        ("slosh ZV", "slosh", "zv"),
        ("slosh ZVD", "slosh", "zvd"),
        ("slosh EI", "slosh", "ei"),
    ):
        for hz in (20.0, 100.0) if shaper == "zv" else (20.0,):  # ZVD, EI: 20 Hz only
            dt = 1.0 / hz

            def make(lim: Limits, profile=profile, shaper=shaper) -> MotionEngine:
                return MotionEngine(lim, profile=profile, glass=glass, shaper=shaper)

            best = None
            for a in accels:
                for j in jerks:
                    lim = Limits(cap, a, j)
                    t, ratio, _ = mtb.drive(ROUTES["rhombus"], make(lim), glass, dt)
                    if ratio < margin and (best is None or (t, ratio) < best[:2]):
                        best = (round(t, 9), ratio, lim)
            if best is None:
                lines.append(f"| {name} | {hz:g} Hz | none | - | - | - | - | - | - | - |")
                continue
            t, ratio, lim = best
            rows = [mtb.drive(ROUTES["rhombus"], make(lim), real, dt)[1] for real in off]
            lines.append(
                f"| {name} | {hz:g} Hz | {lim.accel:.3f} / {lim.jerk:.3g} | {t:.2f} "
                f"| {t / bound:.3f} | {ratio:.3f} | " + " | ".join(f"{r:.3f}" for r in rows) + " |"
            )
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarse grids (a smoke run)")
    parser.add_argument("--out", type=Path, help="also write the tables to this file")
    parser.add_argument("--only-c", action="store_true", help="only part C (the spill limit)")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    lines = [machine_line()]
    if not args.only_c:
        lines += [*part_a(), *part_b(4 if args.quick else 14)]
    lines += part_c(args.quick)
    lines.append("")
    lines.append(f"({time.perf_counter() - start:.0f} s wall)")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
