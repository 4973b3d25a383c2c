"""The minimum-time bound of a rest-to-rest leg for the lagging base with a glass on it.

The plant is the simulator's (:class:`waiterbt.sim.base.OmniBase`), along the leg:
position ``p``, velocity ``v`` with the 0.1 s motor lag ``v' = (u - v) / tau``, the command
``u`` capped by the wheel speed limit in the leg's direction (0.488 m/s on the rhombus's
diagonals), and the glass's first slosh mode driven by the true acceleration ``a = (u - v) /
tau`` (:mod:`waiterbt.motion.slosh`); the rise ``eta - (1 - C) R a / g`` is held under
``margin`` times the freeboard at every sample. Rest to rest: everything starts at zero and
ends with ``p = D``, ``v = 0`` and the liquid at rest (``eta = eta' = 0``).

The solve: the command is piecewise constant on ``N`` equal intervals of ``T / N`` (the exact
zero-order-hold discretisation, :func:`waiterbt.motion.lti.zoh`), so for a fixed ``T`` every
constraint is linear in ``u`` and feasibility is a linear programme (scipy's HiGHS,
``scipy.optimize.linprog``). Feasibility only grows with ``T`` (a feasible command can wait at
rest), so bisection on ``T`` gives the global minimum of the discretised problem -- where a
general NLP solver (SLSQP, IPOPT) on ``(T, u)`` would give a local one. The rise is checked at
both ends and the middle of every interval. The bound falls as ``N`` grows (the continuous
optimum is below every discretised one): ``--n`` sets it (400 by default; 200 gives +0.02 s
on the rhombus).

The same run then drives the rhombus with the ``slosh`` profile (the engine, 20 Hz, on the
simulator's base) at the fastest accel and jerk of a small grid that keep the peak under the
margin, and prints its time over the bound.

    pip install -e '.[bound]'      # scipy
    PYTHONPATH=. python bench/min_time_bound.py [--n 400] [--margin 0.5] [--cap 0.47]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_line  # noqa: E402

from waiterbt.motion.engine import MotionEngine, MotionState  # noqa: E402
from waiterbt.motion.limits import Limits  # noqa: E402
from waiterbt.motion.lti import zoh  # noqa: E402
from waiterbt.motion.slosh import Glass  # noqa: E402
from waiterbt.robot.profile import DEFAULT  # noqa: E402
from waiterbt.sim.base import OmniBase  # noqa: E402

DT = 0.05
LAG_S = DEFAULT.wheels.motor_lag_s
RHOMBUS = [(1.03, 1.03), (1.03, -1.03), (-1.03, -1.03), (-1.03, 1.03)]


def wheel_cap(direction: tuple[float, float]) -> float:
    """The fastest the default robot moves along ``direction`` (m/s): its wheel limit."""
    base = OmniBase(DEFAULT.wheels, LAG_S, Glass())
    n = math.hypot(*direction)
    ux, uy = direction[0] / n, direction[1] / n
    return base.wheel_limit / max(abs(a * ux + b * uy) for a, b in base._wheel_rows)


def plant(glass: Glass, lag_s: float) -> tuple[np.ndarray, np.ndarray, float]:
    """``(A, B, s)``: state ``[p, v, eta, eta']`` driven by the command; rise ``= eta - s (u -
    v)``."""
    w, z, k = glass.omega1, glass.damping, glass.gain
    a = np.array(
        [[0, 1, 0, 0], [0, -1 / lag_s, 0, 0], [0, 0, 0, 1], [0, k / lag_s, -w * w, -2 * z * w]]
    )
    b = np.array([[0.0], [1 / lag_s], [0.0], [-k / lag_s]])
    return a, b, glass.static_gain / lag_s


def rest_to_rest_lp(
    n: int,
    h: float,
    distance: float,
    cap: float,
    rise_max: float,
    glass: Glass,
    checks: tuple[float, ...],
    lag_s: float = LAG_S,
    static: bool = True,
) -> np.ndarray | None:
    """The one LP of this script: ``n`` commands held ``h`` s each moving the plant
    ``distance`` m rest to rest, the rise under ``rise_max`` at the fractions ``checks`` of
    every interval (0: its start); the commands (m/s), or None when infeasible.

    ``static=False`` bounds only the mode's ``eta`` (not the share that follows the
    acceleration at once): a weaker constraint, kept to compare with other formulations.
    """
    from scipy.optimize import linprog

    a, b, s = plant(glass, lag_s)
    phi, gam = zoh(a, b, h)
    points = [(np.eye(4), np.zeros((4, 1))) if f == 0.0 else zoh(a, b, f * h) for f in checks]
    s = s if static else 0.0
    x = np.zeros((4, n))  # the state as a linear map of the commands
    rows = []
    for i in range(n):
        for p, g in points:
            st = p @ x
            st[:, i] += g[:, 0]
            r = st[2] + s * st[1]
            r[i] -= s
            rows.append(r)
        x = phi @ x
        x[:, i] += gam[:, 0]
    r_mat = np.array(rows)
    res = linprog(
        np.zeros(n),
        A_ub=np.vstack([r_mat, -r_mat]),
        b_ub=np.full(2 * len(rows), rise_max),
        A_eq=x,
        b_eq=np.array([distance, 0.0, 0.0, 0.0]),
        bounds=[(-cap, cap)] * n,
        method="highs",
    )
    return res.x if res.status == 0 else None


def feasible(
    duration: float,
    distance: float,
    cap: float,
    rise_max: float,
    glass: Glass,
    n: int,
    lag_s: float = LAG_S,
    static: bool = True,
) -> np.ndarray | None:
    """A command (``n`` values, m/s) moving ``distance`` rest to rest in ``duration``, or None;
    the rise checked at both ends and the middle of every interval."""
    return rest_to_rest_lp(
        n, duration / n, distance, cap, rise_max, glass, (0.0, 0.5, 1.0), lag_s, static
    )


def bound(
    distance: float,
    cap: float,
    rise_max: float,
    glass: Glass,
    n: int = 400,
    tol_s: float = 1e-4,
    **kw,
) -> float:
    """The minimum rest-to-rest time (s) by bisection on the LP's feasibility."""
    lo = distance / cap  # at the cap from the first instant: never feasible
    hi = lo + 1.0
    while feasible(hi, distance, cap, rise_max, glass, n, **kw) is None:
        lo, hi = hi, hi + 1.0
    while hi - lo > tol_s:
        mid = 0.5 * (lo + hi)
        if feasible(mid, distance, cap, rise_max, glass, n, **kw) is None:
            lo = mid
        else:
            hi = mid
    return hi


def grid_bound(
    distance: float, dt: float, cap: float, rise_max: float, glass: Glass, sub: int = 4
) -> int:
    """The fewest commands held ``dt`` each (the control step's grid: the bound of the plant
    sampled at the control rate, a zero-order hold) that move the plant ``distance`` m rest
    to rest, the rise checked at ``sub`` points of every step."""
    checks = (0.0, *((m + 1) / sub for m in range(sub)))

    def ok(n: int) -> bool:
        return rest_to_rest_lp(n, dt, distance, cap, rise_max, glass, checks) is not None

    lo = math.ceil(distance / (cap * dt)) - 1  # at the cap from the first step: infeasible
    hi = lo + 8
    while not ok(hi):
        lo, hi = hi, hi + 2 * (hi - lo)
    while hi - lo > 1:  # feasibility grows with n: a feasible command may wait at rest
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


def drive(route, engine: MotionEngine, glass: Glass, dt: float = DT, settle_s: float = 3.0):
    """Drive ``route`` leg after leg on the lagging base: (time s, peak rise / freeboard, true
    distance m)."""
    base = OmniBase(DEFAULT.wheels, LAG_S, glass)
    state, ticks, peak = MotionState(), 0, 0.0
    for dx, dy in route:
        engine.move_by(dx, dy)
        while True:
            out = engine.step(state, dt)
            state = out.state
            base.command(*state.velocity)
            peak = max(peak, base.advance(dt))
            ticks += 1
            if out.reached:
                break
    base.command(0.0, 0.0)
    for _ in range(round(settle_s / dt)):
        peak = max(peak, base.advance(dt))
    return ticks * dt, peak / glass.freeboard_m, math.hypot(*base.position)


def fastest_slosh(route, speed: float, glass: Glass, margin: float, dt: float):
    """The fastest (time, peak ratio, accel, jerk) of a grid of the ``slosh`` profile (ZV)
    with the peak under ``margin``; among equal times, the lowest peak."""
    best = None
    for a in np.round(np.arange(1.30, 1.61, 0.02), 2):
        for j in (64.0, 256.0, 512.0, 1000.0):  # a mission's jerk is at most 1000
            engine = MotionEngine(Limits(speed, float(a), j), profile="slosh", glass=glass)
            t, ratio, _ = drive(route, engine, glass, dt)
            if ratio < margin and (best is None or (t, ratio) < best[:2]):
                best = (round(t, 9), ratio, float(a), j)
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=400, help="command intervals per leg")
    parser.add_argument("--margin", type=float, default=0.5, help="rise / freeboard held")
    parser.add_argument("--cap", type=float, default=None, help="speed cap, m/s (the wheels')")
    parser.add_argument("--variants", action="store_true", help="also other formulations")
    parser.add_argument("--hz", type=float, nargs="+", default=[20.0, 100.0], help="tick rates")
    args = parser.parse_args(argv)
    began = time.perf_counter()
    glass = Glass.from_config(DEFAULT.glass)
    cap = args.cap or wheel_cap(RHOMBUS[0])
    rise = args.margin * glass.freeboard_m
    leg = math.hypot(*RHOMBUS[0])
    print(machine_line())
    print(
        f"plant: lag {LAG_S:g} s, cap {cap:.4f} m/s, glass R {glass.radius_m:g} m fill "
        f"{glass.fill_m:g} m ({glass.frequency_hz:.2f} Hz, damping {glass.damping:g}), rise < "
        f"{args.margin:g} x {1e3 * glass.freeboard_m:g} mm; leg {leg:.4f} m, N {args.n}"
    )
    per_leg = bound(leg, cap, rise, glass, args.n)
    route_bound = 4 * per_leg
    print(f"bound: {per_leg:.4f} s per leg, rhombus {route_bound:.3f} s")
    if args.variants:
        modal = 4 * bound(leg, cap, rise, glass, args.n, static=False)
        print(f"  variant, only the mode's eta bounded (no static share): rhombus {modal:.3f} s")
    for hz in args.hz:
        dt = 1.0 / hz
        n = grid_bound(leg, dt, cap, rise, glass)
        sampled = 4 * n * dt
        print(
            f"{hz:g} Hz commands (held a step each): at least {n} steps per leg, rhombus "
            f"{sampled:.2f} s (the bound of the plant sampled at {hz:g} Hz)"
        )
        best = fastest_slosh(RHOMBUS, cap, glass, args.margin, dt)
        if best is None:
            print("  slosh profile: no accel/jerk of the grid keeps the peak under the margin")
            continue
        t, ratio, a, j = best
        print(
            f"  slosh profile (zv), {hz:g} Hz, speed {cap:.4f}, accel {a:g}, jerk {j:g}: rhombus "
            f"{t:.2f} s, peak {ratio:.3f} of the freeboard: {t / route_bound:.4f} x the bound,"
            f" {t / sampled:.4f} x the {hz:g} Hz sampled plant's"
        )
    print(f"({time.perf_counter() - began:.0f} s wall)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
