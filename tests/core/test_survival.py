"""The Kaplan–Meier estimator (waiterbt/core/survival.py) against hand-computed values."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from waiterbt.core.survival import Survival, greenwood_interval, kaplan_meier

# Six guests of one 600 s evening, (wait to a first offer or to leaving the count, offered?):
#   a offered at 10 s; b left at 15 s before any offer (censored at its departure);
#   c offered at 20 s; d left at 20 s (a tie: the offer at 20 s counts d as still at risk);
#   e offered at 40 s; f never offered, still there at the end (censored at 600 s).
DURATIONS = [10.0, 15.0, 20.0, 20.0, 40.0, 600.0]
OBSERVED = [True, False, True, False, True, False]
# By hand: at 10 s 6 at risk, 1 offered: S = 5/6. At 20 s c, d, e, f at risk (b has left),
# 1 offered: S = 5/6 * 3/4 = 5/8. At 40 s e, f at risk, 1 offered: S = 5/8 * 1/2 = 5/16.
HAND = {10.0: 5 / 6, 20.0: 5 / 8, 40.0: 5 / 16}


def test_censored_guests_stay_in_the_risk_set_until_they_go() -> None:
    km = kaplan_meier(DURATIONS, OBSERVED)
    assert km.times == (10.0, 20.0, 40.0)
    assert km.survival == pytest.approx(tuple(HAND.values()), abs=1e-15)
    assert (km.n, km.events) == (6, 3)
    # Dropping the guest who left (b) would give 4/5, 3/5, 3/10; counting it as offered,
    # 4/6 at 15 s; censoring d before the offer at 20 s, 5/6 * 2/3. None of those here.
    assert km.at(20.0) != pytest.approx(3 / 5)
    assert km.at(0.0) == 1.0
    assert km.at(9.999) == 1.0
    assert km.at(10.0) == pytest.approx(5 / 6)  # right-continuous: the step is at 10 s
    assert km.at(19.999) == pytest.approx(5 / 6)
    assert km.at(599.0) == pytest.approx(5 / 16)
    assert km.at(1e9) == pytest.approx(5 / 16)  # censored at the end: the curve stays up


def test_quantiles_and_the_share_by_a_time() -> None:
    km = kaplan_meier(DURATIONS, OBSERVED)
    assert km.quantile(0.0) == 0.0
    assert km.quantile(1 / 6) == 10.0
    assert km.quantile(0.375) == 20.0  # 1 - 5/8 exactly: reached at 20 s
    assert km.quantile(0.5) == 40.0  # the median
    assert km.share_by(300.0) == pytest.approx(11 / 16)
    assert km.share_by(5.0) == 0.0


def test_a_quantile_the_curve_never_reaches_is_none() -> None:
    km = kaplan_meier(DURATIONS, OBSERVED)
    assert km.quantile(0.9) is None  # 1 - S never gets above 11/16: "over 600 s"
    nobody = kaplan_meier([600.0, 600.0, 120.0], [False, False, False])
    assert nobody.times == () and nobody.events == 0
    assert nobody.quantile(0.5) is None
    assert nobody.at(1000.0) == 1.0 and nobody.share_by(300.0) == 0.0
    empty = kaplan_meier([], [])
    assert empty == Survival((), (), 0, 0)
    assert empty.quantile(0.5) is None


def test_everybody_served_reaches_zero() -> None:
    km = kaplan_meier([3.0, 1.0, 2.0], [True, True, True])
    assert km.survival == pytest.approx((2 / 3, 1 / 3, 0.0))
    assert km.quantile(1.0) == 3.0
    assert km.quantile(0.5) == 2.0


def test_bad_input_is_refused() -> None:
    with pytest.raises(ValueError, match="durations"):
        kaplan_meier([1.0, 2.0], [True])
    with pytest.raises(ValueError, match="finite"):
        kaplan_meier([-1.0], [True])
    with pytest.raises(ValueError, match="quantile"):
        kaplan_meier([1.0], [True]).quantile(1.5)


def _redistribute_to_the_right(
    durations: list[float], observed: list[bool]
) -> dict[float, Fraction]:
    """Efron's construction, in exact fractions: a second way to the same curve.

    Every subject starts with mass 1/n. In time order (events before censorings at a tie), a
    censored subject hands its mass out equally to every subject after it. 1 - S(t) is then
    the mass of the events at or before t. Returns the cumulative mass at each event time.
    """
    order = sorted(range(len(durations)), key=lambda i: (durations[i], not observed[i]))
    mass = [Fraction(1, len(order))] * len(order)
    for k, i in enumerate(order):
        after = len(order) - k - 1
        if not observed[i] and after:
            for j in range(k + 1, len(order)):
                mass[j] += mass[k] / after
            mass[k] = Fraction(0)
    cumulative: dict[float, Fraction] = {}
    total = Fraction(0)
    for k, i in enumerate(order):
        if observed[i]:
            total += mass[k]
            cumulative[durations[i]] = total
    return cumulative


@pytest.mark.parametrize("seed", range(40))
def test_the_product_matches_the_brute_force_construction(seed: int) -> None:
    rng = np.random.default_rng(seed)
    size = int(rng.integers(1, 30))
    # Whole seconds, so ties (events with events, events with censorings) are frequent.
    durations = [float(x) for x in rng.integers(0, 12, size)]
    observed = [bool(x) for x in rng.random(size) < 0.6]
    km = kaplan_meier(durations, observed)
    brute = _redistribute_to_the_right(durations, observed)
    assert km.times == tuple(sorted(brute))
    for t, s in zip(km.times, km.survival, strict=True):
        assert s == pytest.approx(float(1 - brute[t]), abs=1e-12)


def test_greenwood_interval_by_hand() -> None:
    lo, hi = greenwood_interval(DURATIONS, OBSERVED, 20.0)
    s = 5 / 8
    var_sum = 1 / (6 * 5) + 1 / (4 * 3)
    half = 1.96 * math.sqrt(var_sum) / abs(math.log(s))
    assert (lo, hi) == pytest.approx((s ** math.exp(half), s ** math.exp(-half)))
    assert 0.0 < lo < s < hi < 1.0
    assert greenwood_interval(DURATIONS, OBSERVED, 5.0) == (1.0, 1.0)
