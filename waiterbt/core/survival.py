"""Kaplan–Meier survival estimates for waits that may never end in the run (docs/serving.md).

A wait that is still going when the guest leaves, or when the run ends, is *censored*: we
know it lasted at least that long, not how long. Dropping such waits would make the service
look better than it is; counting them as ended would too. The Kaplan–Meier product uses them
for exactly what they tell: at each time ``t`` an event happens, the share still waiting is
multiplied by ``1 - d/n``, where ``d`` is the number of waits that ended at ``t`` and ``n``
the number still at risk just before ``t`` (not ended and not censored before ``t``).

Ties: at one time, events come before censorings, so a subject censored at ``t`` is still in
the risk set of an event at ``t`` (the usual convention).

:func:`greenwood_interval` gives a pointwise interval of ``S(t)`` by Greenwood's formula for
the variance, for one sample of independent subjects. Guests of one evening are not
independent (they share the one robot), so the sweep's intervals over many runs are a
bootstrap over runs instead (``waiterbt/tools/stats.py``).

Pure Python and NumPy; no other waiterbt import.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

# 1 - S(t) is a product of floats: allow for rounding when comparing it with a quantile's q,
# so that 1 - (1 - 1/2) = 0.5 reaches q = 0.5.
_EPS = 1e-12


@dataclass(frozen=True)
class Survival:
    """A Kaplan–Meier curve: ``S(t)``, the share of subjects whose wait has not ended by ``t``."""

    times: tuple[float, ...]  # distinct event times, ascending
    survival: tuple[float, ...]  # S(t) just after each event time (Kaplan–Meier product)
    n: int  # subjects
    events: int  # observed events (not censored)

    def at(self, t: float) -> float:
        """``S(t)``: a right-continuous step, 1.0 before the first event."""
        i = int(np.searchsorted(np.asarray(self.times, dtype=float), t, side="right"))
        return 1.0 if i == 0 else self.survival[i - 1]

    def quantile(self, q: float) -> float | None:
        """The smallest ``t`` with ``1 - S(t) >= q``; None when the curve never gets there.

        None reads "over T s", T the longest time observed (the run's length for waits).
        """
        if not 0.0 <= q <= 1.0 or math.isnan(q):
            raise ValueError(f"quantile q must be within [0, 1], got {q}")
        if q == 0.0:
            return 0.0
        for t, s in zip(self.times, self.survival, strict=True):
            if 1.0 - s >= q - _EPS:
                return t
        return None

    def share_by(self, t: float) -> float:
        """``1 - S(t)``: the share whose wait has ended by ``t``."""
        return 1.0 - self.at(t)


def _check(durations: Sequence[float], observed: Sequence[bool]) -> tuple[np.ndarray, np.ndarray]:
    d = np.asarray(durations, dtype=float).reshape(-1)
    o = np.asarray(observed, dtype=bool).reshape(-1)
    if d.shape != o.shape:
        raise ValueError(f"{d.size} durations but {o.size} observed flags")
    if d.size and (not np.all(np.isfinite(d)) or np.any(d < 0.0)):
        raise ValueError("durations must be finite and >= 0")
    return d, o


def _table(d: np.ndarray, o: np.ndarray) -> list[tuple[float, int, int]]:
    """(event time, events there, at risk just before it), one row per distinct event time."""
    rows = []
    for t in np.unique(d[o]):
        at_risk = int(np.count_nonzero(d >= t))  # censored at t still count: events first
        ended = int(np.count_nonzero(o & (d == t)))
        rows.append((float(t), ended, at_risk))
    return rows


def kaplan_meier(durations: Sequence[float], observed: Sequence[bool]) -> Survival:
    """The Kaplan–Meier estimate from each subject's duration and whether its event was seen.

    A subject with ``observed`` False is censored: it leaves the risk set at its duration.
    """
    d, o = _check(durations, observed)
    times: list[float] = []
    survival: list[float] = []
    s = 1.0
    for t, ended, at_risk in _table(d, o):
        s *= 1.0 - ended / at_risk
        times.append(t)
        survival.append(s)
    return Survival(tuple(times), tuple(survival), int(d.size), int(np.count_nonzero(o)))


def greenwood_interval(
    durations: Sequence[float], observed: Sequence[bool], t: float, z: float = 1.96
) -> tuple[float, float]:
    """A pointwise interval of ``S(t)``: Greenwood's variance, log-log transformed.

    ``Var S(t) = S(t)^2 * sum d_i / (n_i (n_i - d_i))`` over event times ``<= t``; the
    interval ``S^exp(±z sqrt(v) / log S)`` with ``v = Var / (S log S)^2`` stays inside [0, 1].
    When ``S(t)`` is 0 or 1 the interval is that point (nothing to spread). Assumes the
    subjects are independent: for guests of several evenings use a bootstrap over runs.
    """
    d, o = _check(durations, observed)
    s = 1.0
    total = 0.0
    for when, ended, at_risk in _table(d, o):
        if when > t:
            break
        s *= 1.0 - ended / at_risk
        if at_risk > ended:
            total += ended / (at_risk * (at_risk - ended))
    if s <= 0.0 or s >= 1.0:
        return (s, s)
    log_s = math.log(s)
    half = z * math.sqrt(total) / abs(log_s)
    lo, hi = s ** math.exp(half), s ** math.exp(-half)
    return (lo, hi)
