"""Plot the waits to a first offer of two or more sweeps, side by side (``waiterbt plot
--waits A.json B.json -o waits.png``, ``docs/serving.md#waits-that-do-not-saturate``).

Each sweep's JSON summary (``waiterbt sweep --summary``) carries the pooled Kaplan–Meier
curve of every guest of every run (``first_offer_curve``) with a pointwise 95 % band from
the bootstrap over runs, and its median, 90th percentile and share offered within 5 minutes
(:func:`waiterbt.tools.stats.first_offer_waits`). Left: the share of guests offered a first
drink by each time since their arrival, one curve per sweep, the band shaded, 5 minutes and
the share by 5 minutes and each median marked. Right: a table of the figures with their
intervals, a quantile the curve never reaches written "over N s".

Needs matplotlib (``pip install 'waiterbt[plot]'``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from waiterbt.core.errors import UsageError
from waiterbt.runtime.summary import interval_text

#: colours of the sweeps, in the order given (colour-blind safe: Okabe-Ito)
COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9")
WITHIN_S = 300.0


def read_waits(path: str | Path) -> dict[str, Any]:
    """A sweep JSON summary with the waits to a first offer; UsageError (one line) if not."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UsageError(f"{p}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"{p}: cannot read it: {exc}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UsageError(f"{p}:{exc.lineno}:{exc.colno}: error: not JSON: {exc.msg}") from None
    if not isinstance(data, dict) or not isinstance(data.get("first_offer_curve"), dict):
        raise UsageError(
            f"{p}:1:1: error: not a sweep summary with waits to a first offer"
            " (write one with 'waiterbt sweep MISSION --summary FILE.json')"
        )
    curve = data["first_offer_curve"]
    for key in ("t_s", "survival", "grid_s", "survival_ci95", "guests", "offered"):
        if key not in curve:
            raise UsageError(f"{p}:1:1: error: first_offer_curve has no '{key}'")
    return data


def label_of(data: dict[str, Any], path: str | Path) -> str:
    """The sweep's name in the legend: its mission file's name, else the JSON's."""
    given = data.get("mission_file")
    return Path(given).name if isinstance(given, str) and given else Path(path).stem


def plot_waits(paths: list[str], out: str | Path, dpi: int = 100) -> Path:
    """Draw the sweeps of ``paths`` (two or more JSON summaries) into ``out``; returns it.

    Raises:
        UsageError: fewer than two files, more than six, a file that is not a sweep summary
            with waits, or no matplotlib.
    """
    if not 2 <= len(paths) <= len(COLOURS):
        raise UsageError(f"--waits takes 2 to {len(COLOURS)} sweep summaries, got {len(paths)}")
    sweeps = [(read_waits(p), p) for p in paths]
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise UsageError("plotting needs matplotlib: pip install 'waiterbt[plot]'") from None

    horizon = max(float(d["wait_first_offer_p50_s"]["over_s"] or 0.0) for d, _ in sweeps)
    horizon = horizon or 600.0
    fig, (curves, figures) = plt.subplots(
        1, 2, figsize=(14, 5.4), width_ratios=(1.4, 1), constrained_layout=True
    )
    labels = []
    for k, (data, path) in enumerate(sweeps):
        colour = COLOURS[k]
        label = label_of(data, path)
        labels.append(label)
        _curve(curves, data, label, colour)
    curves.axvline(WITHIN_S / 60.0, color="0.35", linestyle="--", linewidth=1)
    curves.text(
        WITHIN_S / 60.0 + 0.08, 0.015, "5 min", color="0.35", va="bottom", ha="left", fontsize=9
    )
    curves.axhline(0.5, color="0.7", linestyle=":", linewidth=1)
    curves.set_xlim(0.0, horizon / 60.0)
    curves.set_ylim(0.0, 1.0)
    curves.set_xlabel("minutes since the guest arrived")
    curves.set_ylabel("share of guests offered a first drink")
    curves.yaxis.set_major_formatter(matplotlib.ticker.PercentFormatter(1.0))
    curves.grid(True, alpha=0.3)
    curves.legend(loc="upper left", fontsize=9, framealpha=0.9)
    curves.set_title("Waits to a first offer: every guest of every run (Kaplan–Meier)", fontsize=11)
    _figures(figures, sweeps, labels)
    out = Path(out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=dpi)
    except OSError as exc:
        raise UsageError(f"cannot write {out}: {exc.strerror}") from None
    finally:
        plt.close(fig)
    return out


def _curve(ax: Any, data: dict[str, Any], label: str, colour: str) -> None:
    """One sweep's share offered by each time: the KM step, its band, its median marked."""
    c = data["first_offer_curve"]
    over = float(data["wait_first_offer_p50_s"]["over_s"] or 0.0)
    times = [0.0, *(float(t) / 60.0 for t in c["t_s"]), over / 60.0]
    shares = [0.0, *(1.0 - float(s) for s in c["survival"])]
    shares.append(shares[-1])
    runs = data.get("runs")
    median = data["wait_first_offer_p50_s"]["value"]
    within = data["offered_within_5min"]["value"]
    text = f"{label} ({runs} evenings; shaded: 95 %, bootstrap over runs)"
    ax.step(times, shares, where="post", color=colour, linewidth=2, label=text)
    grid = [float(t) / 60.0 for t in c["grid_s"]]
    lo = [_share(b) for _, b in c["survival_ci95"]]
    hi = [_share(a) for a, _ in c["survival_ci95"]]
    ax.fill_between(grid, lo, hi, step="post", color=colour, alpha=0.2, linewidth=0)
    if within is not None:
        ax.plot([WITHIN_S / 60.0], [within], "s", color=colour, markersize=6, zorder=5)
        ax.annotate(
            f"{100 * within:.0f} %",
            (WITHIN_S / 60.0, within),
            xytext=(-8, 6),
            textcoords="offset points",
            ha="right",
            color=colour,
            fontsize=9,
        )
    if median is not None:
        ax.plot([median / 60.0], [0.5], "o", color=colour, markersize=7, zorder=5)
        ax.annotate(
            f"{median:.0f} s",
            (median / 60.0, 0.5),
            xytext=(6, -14),
            textcoords="offset points",
            color=colour,
            fontsize=9,
        )


def _share(survival: float | None) -> float:
    return math.nan if survival is None else 1.0 - float(survival)


def figure_rows(data: dict[str, Any]) -> list[str]:
    """The table's cells of one sweep, in the order of :data:`ROWS`."""
    curve = data["first_offer_curve"]
    over = float(data["wait_first_offer_p50_s"]["over_s"] or 0.0)
    share = data["offered_within_5min"]
    lo, hi = share["ci95"]
    within = (
        "-"
        if share["value"] is None
        else f"{100 * share['value']:.1f} % ({100 * (lo or 0.0):.1f}-{100 * (hi or 0.0):.1f} %)"
    )
    return [
        f"{data.get('runs')}, {curve['guests']}",
        f"{curve['offered']} ({100 * curve['offered'] / max(curve['guests'], 1):.0f} %)",
        interval_text(data["wait_first_offer_p50_s"], over),
        interval_text(data["wait_first_offer_p90_s"], over),
        within,
    ]


#: the table's rows
ROWS = (
    "evenings, guests",
    "guests ever offered one",
    "median wait",
    "90th percentile",
    "offered within 5 min",
)


def _figures(ax: Any, sweeps: list[tuple[dict[str, Any], str]], labels: list[str]) -> None:
    """The figures of each sweep with their 95 % intervals, as a table."""
    ax.axis("off")
    cells = [figure_rows(data) for data, _ in sweeps]
    table = ax.table(
        cellText=[[cells[k][i] for k in range(len(cells))] for i in range(len(ROWS))],
        rowLabels=list(ROWS),
        colLabels=labels,
        colColours=[COLOURS[k] for k in range(len(labels))],
        loc="center",
        cellLoc="center",
    )
    table.auto_set_font_size(False)
    table.set_fontsize(9)
    table.scale(1.0, 2.0)
    for k in range(len(labels)):
        table[0, k].get_text().set_color("white")
        table[0, k].get_text().set_fontweight("bold")
    ax.set_title("The figures, 95 % interval: bootstrap over runs", fontsize=11)
    ax.text(
        0.5,
        0.02,
        "'over N s': the curve never gets there within the runs (N: the longest wait followed)",
        transform=ax.transAxes,
        ha="center",
        fontsize=8,
        color="0.35",
    )
