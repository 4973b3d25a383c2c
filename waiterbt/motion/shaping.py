"""Input shaping for the ``slosh`` profile: the S-curve command convolved with impulses tuned
to the glass's first slosh mode (docs/motion.md#the-slosh-profile).

A shaper is a few impulses ``(A_i, t_i)`` with ``A_i > 0`` and ``sum A_i = 1``. Convolving any
command with it cancels the residual vibration of a mode of frequency ``omega`` and damping
``zeta`` (Singer & Seering, "Preshaping command inputs to reduce system vibration", *J. Dyn.
Sys., Meas., Control* 112, 1990; Singhose, Seering & Singer, "Residual vibration reduction
using vector diagrams to generate shaped inputs", *J. Mech. Design* 116, 1994):

- ``zv``: two impulses, ``[1, K] / (1 + K)`` at ``[0, Td/2]``, ``K = exp(-zeta pi / sqrt(1 -
  zeta^2))`` and ``Td`` the damped period; zero residual at the modelled frequency only;
- ``zvd``: three, ``[1, 2K, K^2] / (1 + K)^2`` at ``[0, Td/2, Td]``: also a zero derivative in
  frequency, so a glass off its model still leaves little residual;
- ``ei``: the extra-insensitive shaper for a 5 % residual, ``[(1 + V)/4, (1 - V)/2,
  (1 + V)/4]`` at ``[0, Td/2, Td]`` (undamped design, ``V = 0.05``): the widest tolerance of
  the three-impulse shapers.

Because the impulses are positive and sum to one, the shaped speed, acceleration and jerk are
convex combinations of the unshaped ones: they never exceed the limits the S-curve was planned
under, and a position target is reached exactly (a delay of ``t_n``, the last impulse's time).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

SHAPERS = ("zv", "zvd", "ei")
#: the residual the EI shaper is designed for (5 %, the usual choice)
EI_V = 0.05


@dataclass(frozen=True)
class Shaper:
    """Impulses ``amplitudes`` (sum 1, all > 0) at ``times`` (s, from 0, increasing)."""

    amplitudes: tuple[float, ...]
    times: tuple[float, ...]

    @property
    def delay_s(self) -> float:
        """The shaper's length: how much later than the unshaped command the shaped one ends."""
        return self.times[-1]

    @classmethod
    def design(cls, kind: str, omega: float, zeta: float) -> Shaper:
        """The ``kind`` shaper (``zv``, ``zvd``, ``ei``) for a mode of ``omega`` rad/s, ``zeta``.

        Raises:
            ValueError: an unknown kind, or a mode that is not a positive frequency with
                damping in [0, 1).
        """
        if kind not in SHAPERS:
            raise ValueError(f"unknown shaper {kind!r}; expected one of {SHAPERS}")
        if not (omega > 0 and math.isfinite(omega) and 0.0 <= zeta < 1.0):
            raise ValueError(f"a shaper needs omega > 0 and 0 <= zeta < 1, got {omega}, {zeta}")
        root = math.sqrt(1.0 - zeta * zeta)
        half = math.pi / (omega * root)  # half the damped period
        k = math.exp(-zeta * math.pi / root)
        if kind == "zv":
            amps: tuple[float, ...] = (1.0, k)
            times: tuple[float, ...] = (0.0, half)
        elif kind == "zvd":
            amps, times = (1.0, 2.0 * k, k * k), (0.0, half, 2.0 * half)
        else:
            amps = ((1.0 + EI_V) / 4.0, (1.0 - EI_V) / 2.0, (1.0 + EI_V) / 4.0)
            times = (0.0, half, 2.0 * half)
        total = sum(amps)
        return cls(tuple(a / total for a in amps), times)

    def residual(self, omega: float, zeta: float) -> float:
        """Residual vibration left by the shaper on a mode (``omega``, ``zeta``), as a fraction
        of the unshaped one (0: cancelled; 1: as without shaping)."""
        root = math.sqrt(1.0 - zeta * zeta)
        wd = omega * root
        tn = self.times[-1]
        c = sum(a * math.exp(zeta * omega * (t - tn)) * math.cos(wd * t) for a, t in self._pairs)
        s = sum(a * math.exp(zeta * omega * (t - tn)) * math.sin(wd * t) for a, t in self._pairs)
        return math.hypot(c, s)

    @property
    def _pairs(self) -> list[tuple[float, float]]:
        return list(zip(self.amplitudes, self.times))


class ShapedRun:
    """The ``slosh`` profile's executor: a *reference* S-curve timeline, shaped.

    The reference is a chain of plans (each a list of pieces ending in a ``Hold``, sampled by
    the time since it began); a new intent appends a plan that starts from the reference's own
    state at that moment, so a retarget mid-motion keeps the shaped command continuous (the
    older plan still feeds the delayed impulses). The command at ``t`` is
    ``sum A_i R(t - t_i)``. Before the first plan the reference is the start state held
    (constant velocity, zero acceleration).
    """

    replans = True  # a state from outside (not the one this run produced) starts a new run

    def __init__(self, shaper: Shaper, start: tuple) -> None:
        self.shaper = shaper
        self.start = start
        self.t = 0.0
        self.plans: list[tuple[float, list, float]] = []  # (begins, pieces, settles at)

    def reference(self) -> tuple:
        """The reference state now: where the next plan starts."""
        return self._sample(self.t)

    def add(self, pieces: list) -> None:
        """Follow ``pieces`` (a plan from :meth:`reference`) from now on."""
        settle = sum(p.duration for p in pieces[:-1])
        self.plans.append((self.t, pieces, self.t + settle))
        delay = self.shaper.delay_s
        # plans no impulse can reach any more: all but the last that began before t - delay
        while len(self.plans) > 1 and self.plans[1][0] <= self.t - delay:
            self.plans.pop(0)

    def _sample(self, t: float) -> tuple:
        plans = self.plans
        if not plans or t < plans[0][0]:
            x, y, vx, vy, _, _ = self.start
            d = t - (plans[0][0] if plans else 0.0)
            return (x + vx * d, y + vy * d, vx, vy, 0.0, 0.0)
        i = len(plans) - 1
        while plans[i][0] > t:
            i -= 1
        begins, pieces, _ = plans[i]
        local = t - begins
        for piece in pieces:
            if local < piece.duration:
                return piece.sample(local)
            local -= piece.duration
        return pieces[-1].sample(local)  # not reached: the Hold lasts forever

    def step(self, s: tuple, dt: float) -> tuple:
        self.t += dt
        out = [0.0] * 6
        for amp, delay in zip(self.shaper.amplitudes, self.shaper.times):
            sample = self._sample(self.t - delay)
            for k in range(6):
                out[k] += amp * sample[k]
        reached = self.t - self.shaper.delay_s >= self.plans[-1][2] - 1e-9
        if reached:  # every impulse on the last plan's Hold: exactly its state
            hold = self._sample(self.t - self.shaper.delay_s)
            if hold[2] == 0.0 and hold[3] == 0.0:
                out[0], out[1] = hold[0], hold[1]
            out[2], out[3], out[4], out[5] = hold[2], hold[3], 0.0, 0.0
        return (*out, reached)
