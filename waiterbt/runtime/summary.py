"""The run's summary: what happened, in the fields ``docs/outcomes.md`` and the README list.

:func:`summarise` reads a run's commanded velocities, counters and ground truth (in
simulation) and returns a JSON-ready dict; the runner writes it about once a wall second
during a run and a final time at its end.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from waiterbt.runtime.analysis import peaks, trapezoid_distance
from waiterbt.runtime.view import RunView


def summarise(run: RunView) -> dict[str, Any]:
    """The summary fields of ``run`` so far.

    Args:
        run: a run, during or after its loop.

    Returns:
        A dict of JSON-ready values (floats rounded to 6 decimals; NaN and inf become None).
    """
    n = len(run.vx)
    t = np.arange(n) * run.dt
    v = np.column_stack([np.frombuffer(run.vx), np.frombuffer(run.vy)]) if n else np.zeros((0, 2))
    peak_speed, peak_accel, peak_jerk = peaks(t, v)
    obs = run.ctx.obs
    # the ground truth and the serving figures are a simulated world's (SimulatedDriver)
    truth = run.truth if run.sim is not None else None
    out: dict[str, Any] = {
        "mission": run.mission.name,
        "driver": run.driver_name,
        "seed": run.seed,
        "status": run.status,
        "sim_time_s": round(n * run.dt, 6),
        "wall_time_s": round(time.monotonic() - run.wall_start, 3),
        "ticks": run.ticks,
        "distance_m": rounded(trapezoid_distance(t, v) if n >= 2 else 0.0),
        "peak_speed": rounded(peak_speed),
        "peak_accel": rounded(peak_accel),
        "peak_jerk": rounded(peak_jerk),
        "estops": run.ctx.counters.estops,
        "docks": run.ctx.counters.docks,
        "collisions": truth.collisions if truth else 0,
        "spilled": bool(truth.spilled) if truth else False,
        "slosh_peak_ratio": rounded(truth.slosh_peak_ratio) if truth else None,
        "final_pose": [rounded(obs.pose[0]), rounded(obs.pose[1])] if obs else [0.0, 0.0],
    }
    if truth is not None:
        out["true_distance_m"] = rounded(truth.distance_m)
        out["true_final_pose"] = [rounded(truth.x), rounded(truth.y)]
        out.update(truth.metrics)
    out["longest_stall_s"] = round(run.stall.longest_s, 6)
    if run.status == "running" and run.stall.stalled_s > 0 and run.ctx.guard.hold.reason:
        out["holding"] = {"for_s": round(run.stall.stalled_s, 3), "by": run.ctx.guard.hold.reason}
    out["estops_in_place"] = run.stall.estops_in_place
    if run.ending is not None:
        out["end"] = run.ending.as_dict()
    out.update(run.notes)
    if run.jitter:
        out["tick_jitter_s"] = jitter_stats(run.jitter)
    return out


def slosh_share(ratio: float) -> str:
    """A slosh ratio (rise / freeboard) as a person reads it: ``22 % of the freeboard``.

    The run's summary line and the plot's slosh panel both print their peak with this, so
    the two show the same number (both are the largest of the trace's ``slosh_ratio``).
    """
    return f"{100 * ratio:.0f} % of the freeboard"


def wait_text(value: float | None, over_s: float) -> str:
    """A wait quantile as a person reads it: ``246 s``, or ``over 600 s`` when the curve of
    the waits never got there (``over_s``: the longest any guest was followed, the run's
    length; rounded down, so the statement stays true)."""
    return f"over {math.floor(over_s + 1e-9):d} s" if value is None else f"{value:.0f} s"


def interval_text(v: dict[str, Any], over: float) -> str:
    """A pooled wait quantile of a sweep (``{value, ci95}``) and its interval, as a person
    reads it: ``476 s (416-528 s)``, ``over 600 s (416 s to over 600 s)`` or, when not one
    resample reaches it, ``over 600 s (in every resample)``."""
    value, (lo, hi) = v["value"], v["ci95"]
    if value is None and lo is None and hi is None:
        return f"{wait_text(None, over)} (in every resample)"
    if lo is None or hi is None:
        return f"{wait_text(value, over)} ({wait_text(lo, over)} to {wait_text(hi, over)})"
    return f"{wait_text(value, over)} ({lo:.0f}-{hi:.0f} s)"


def first_offer_text(s: dict[str, Any]) -> str | None:
    """The run summary's line on the waits to a first offer (``docs/serving.md``), or None
    when the summary has none (not a simulation, or no guest came)."""
    if s.get("offered_within_5min") is None:
        return None
    waits = s.get("first_offer_waits_s") or [s.get("sim_time_s") or 0.0]
    over = max(waits)
    return (
        f"  waits to a first offer: median {wait_text(s['wait_first_offer_p50_s'], over)},"
        f" 90th percentile {wait_text(s['wait_first_offer_p90_s'], over)},"
        f" {100 * s['offered_within_5min']:.0f} % offered within 5 min"
        f" ({s['guests_offered']} of {s['guests']} guests offered)"
    )


def rounded(value: float | None) -> float | None:
    """``value`` rounded to 6 decimals, or None for None, NaN and inf (JSON has neither)."""
    if value is None or math.isnan(value) or math.isinf(value):
        return None
    return round(float(value), 6)


def jitter_stats(jitter: list[float]) -> dict[str, float]:
    """p50, p99 and max of the ticks' lateness (s)."""
    ordered = sorted(jitter)

    def q(p: float) -> float:
        return ordered[min(len(ordered) - 1, int(p * len(ordered)))]

    return {"p50": round(q(0.5), 6), "p99": round(q(0.99), 6), "max": round(ordered[-1], 6)}
