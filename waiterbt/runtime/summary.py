"""The run's summary: what happened, in the fields :data:`FIELDS` lists.

:func:`summarise` reads a run's commanded velocities, counters and ground truth (in
simulation) and returns a JSON-ready dict; the runner writes it about once a wall second
during a run and a final time at its end.

:data:`FIELDS` is the one list of the summary's fields: what each means, which columns it
has in ``waiterbt sweep``'s results CSV, and whether ``waiterbt.Summary`` has it as an
attribute of its own (the rest go to ``Summary.extra``). ``Summary.KEYS``, the sweep's
``CSV_FIELDS`` and the table in ``docs/outcomes.md#summary-fields`` (:func:`fields_table`;
a test compares) are derived from it, so adding a field is one entry here (and the code
that computes it).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from waiterbt.runtime.analysis import peaks, trapezoid_distance
from waiterbt.runtime.view import RunView


@dataclass(frozen=True)
class SummaryField:
    """One field of the summary.

    Args:
        name: its key in the summary JSON.
        doc: what it means, for the docs table (Markdown, one line).
        csv: its columns in the sweep's results CSV, in order: none (not in the CSV), its
            name (a value), or one per item of a list (``final_pose``: ``final_x, final_y``).
        attribute: ``waiterbt.Summary`` has it as an attribute of its own (else: ``extra``).
    """

    name: str
    doc: str
    csv: tuple[str, ...] = ()
    attribute: bool = False


def _field(name: str, doc: str, csv: bool | tuple[str, ...] = True, attribute: bool = False):
    columns = (name,) if csv is True else () if csv is False else csv
    return SummaryField(name, doc, columns, attribute)


#: every field a summary may have, in the order a summary has them
FIELDS: tuple[SummaryField, ...] = (
    _field("mission", "the mission's name", attribute=True),
    _field("driver", "the driver that ran it (`sim`, `hardware`, a plug-in's)", attribute=True),
    _field("seed", "the random seed", attribute=True),
    _field("status", "how the run ended (the table above)", attribute=True),
    _field("sim_time_s", "mission time at the end (s)", attribute=True),
    _field(
        "wall_time_s",
        "wall-clock time of the run (s; the machine's, not the mission's)",
        attribute=True,
    ),
    _field("ticks", "ticks run, the stop at the end included", attribute=True),
    _field(
        "distance_m", "distance of the commanded velocity (trapezoidal rule; m)", attribute=True
    ),
    _field("peak_speed", "largest commanded speed (m/s)", attribute=True),
    _field(
        "peak_accel", "largest commanded acceleration (central differences; m/s²)", attribute=True
    ),
    _field("peak_jerk", "largest commanded jerk (central differences; m/s³)", attribute=True),
    _field("estops", "emergency stops of the `estop_guard`s", attribute=True),
    _field("docks", "`dock` nodes that brought the robot to rest", attribute=True),
    _field(
        "collisions",
        "simulation: times the robot touched something (a collision ends the run: 0 or 1)",
        attribute=True,
    ),
    _field(
        "spilled",
        "simulation: the drink rose over the rim (`true`/`false` in the CSV)",
        attribute=True,
    ),
    _field(
        "slosh_peak_ratio",
        "simulation: the largest liquid rise over the freeboard (`null` on hardware)",
        attribute=True,
    ),
    _field(
        "final_pose",
        "the odometry position at the end, start frame (m)",
        ("final_x", "final_y"),
        True,
    ),
    _field(
        "true_distance_m", "simulation: the distance the robot truly travelled (m)", attribute=True
    ),
    _field(
        "true_final_pose",
        "simulation: the true position at the end, start frame (m)",
        ("true_x", "true_y"),
        True,
    ),
    _field(
        "guests", "simulation: guests in the room at some time during the run (`docs/serving.md`)"
    ),
    _field(
        "guests_total",
        "simulation, only when some guest arrives late or leaves: every guest of the world",
    ),
    _field("serves", "simulation: `serve` nodes started"),
    _field(
        "offers", "simulation: serves with a guest within reach in front and a glass on the tray"
    ),
    _field("guests_offered", "simulation: distinct guests offered at least one drink"),
    _field("drinks_served", "simulation: drinks taken"),
    _field("wasted_docks", "simulation: serves with no guest within reach in front"),
    _field(
        "longest_wait_s",
        "simulation: the longest time any guest went without an offer while in the room (s)",
    ),
    _field("offers_per_hour", "simulation: offers over the simulated hours", False),
    _field("guests_offered_per_hour", "simulation: guests offered over the simulated hours", False),
    _field("drinks_per_hour", "simulation: drinks taken over the simulated hours", False),
    _field("tray_glasses", "simulation, with a tray: glasses on it at the end", False),
    _field(
        "empty_tray_serves",
        "simulation, with a tray: serves to guests in reach with no glass left",
        False,
    ),
    _field("restocks", "simulation, with a tray: restocks done", False),
    _field(
        "glass_slosh_peak_ratio",
        "simulation, with a tray: the largest peak slosh of any one glass",
        False,
    ),
    _field(
        "delivered_slosh_peak_ratios",
        "simulation, with a tray: the peak slosh of each glass taken, in order",
        False,
    ),
    _field("longest_stall_s", "the longest time a working node ran without progress (s)", False),
    _field(
        "holding",
        "while a run is held, in the summary written during it: `for_s` and `by` (what holds it)",
        False,
    ),
    _field(
        "estops_in_place",
        "e-stops less than 5 cm from the previous one (a livelock's signature)",
        False,
    ),
    _field(
        "end", "where and why the run ended: `node`, `t_s`, `pose`, `true_pose`, `reason`", False
    ),
    _field(
        "trace_capped_at_s",
        "only when the trace reached its row cap: the mission time it stopped writing",
        False,
    ),
    _field("trace_rows", "only when the trace reached its row cap: the rows written", False),
    _field(
        "tick_jitter_s",
        "realtime runs: `p50`, `p99` and `max` lateness of the ticks (s)",
        False,
        True,
    ),
    # newer fields go last, so the results CSV's earlier columns keep their places
    # the waits to a first offer (docs/serving.md#waits-that-do-not-saturate): a Kaplan-Meier
    # curve over the run's guests, censored at a departure or the run's end
    _field(
        "wait_first_offer_p50_s",
        "simulation: median wait from arrival to a first offer (s; `null`: over the run)",
    ),
    _field(
        "wait_first_offer_p90_s",
        "simulation: 90th percentile of that wait (s; `null`: the curve does not get there)",
    ),
    _field("offered_within_5min", "simulation: share of guests offered within 5 minutes (KM)"),
    _field(
        "first_offer_waits_s", "simulation: each guest's wait, or time seen unoffered (s)", False
    ),
    _field(
        "first_offer_observed", "simulation: whether each of those waits ended in an offer", False
    ),
    # table service (docs/serving.md#table-service): only for a world with orders
    _field("orders", "table service: orders placed during the run"),
    _field("orders_delivered", "table service: orders whose drinks were handed over"),
    _field("drinks_delivered", "table service: glasses handed over at the tables"),
    _field("orders_due", "table service: orders placed at least 120 s before the end"),
    _field("orders_due_delivered", "table service: of those, the delivered ones"),
    _field(
        "order_to_table_p50_s",
        "table service: median time from an order to its drinks handed over (s; `null`: over)",
    ),
    _field("order_to_table_p95_s", "table service: 95th percentile of that time (s; KM)"),
    _field("orders_per_hour", "table service: orders delivered over the simulated hours"),
    _field(
        "delivered_glass_slosh_max",
        "table service: the largest peak slosh of a delivered glass (of the freeboard)",
    ),
    _field(
        "delivered_glasses_in_margin",
        "table service: every delivered glass's peak inside the mission's margin",
    ),
    _field("order_log", "table service: each order as `[at_s, table, drinks, handed_s]`", False),
)


def attribute_keys() -> tuple[str, ...]:
    """The fields ``waiterbt.Summary`` has as attributes of their own, in order."""
    return tuple(f.name for f in FIELDS if f.attribute)


def csv_columns() -> tuple[str, ...]:
    """The sweep's results CSV header: ``seed``, ``world`` (the sweep's), then every field's
    columns in order."""
    return ("seed", "world", *(c for f in FIELDS if f.name != "seed" for c in f.csv))


def csv_values(summary: Mapping[str, Any]) -> dict[str, Any]:
    """The CSV columns of ``summary``'s fields (a list split into its columns, a boolean as
    ``true``/``false``, a field it lacks as ``""``); ``seed`` and ``world`` are the sweep's."""
    out: dict[str, Any] = {}
    for f in FIELDS:
        value = summary.get(f.name)
        if len(f.csv) > 1:
            items = value or [None] * len(f.csv)
            out.update(zip(f.csv, items, strict=True))
        elif f.csv:
            out[f.name] = ("true" if value else "false") if isinstance(value, bool) else value
    return {k: "" if v is None else v for k, v in out.items()}


def fields_table() -> str:
    """The Markdown table of :data:`FIELDS` that ``docs/outcomes.md`` shows."""
    rows = ["| field | meaning | sweep CSV |", "|---|---|---|"]
    for f in FIELDS:
        csv = ", ".join(f"`{c}`" for c in f.csv) or "--"
        rows.append(f"| `{f.name}` | {f.doc} | {csv} |")
    return "\n".join(rows) + "\n"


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
