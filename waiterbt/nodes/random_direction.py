"""``random_direction``: draw one of the eight directions until a free one is found."""

from __future__ import annotations

from py_trees.common import Status

from waiterbt.nodes.base import Leaf
from waiterbt.schema import Param


class RandomDirection(Leaf):
    """Start of the cocktail loop (report section 3.5): choose a free direction at random.

    Reads: the IR ranges of the latest observation (``sensors: cover`` takes the minimum
    over the sensors covering the heading, from the robot profile; ``report`` uses the
    report's table, SPEC section 2) and the run's random generator (seeded by the mission
    seed). Commands: nothing (the robot stands still). Writes ``direction`` (1..8) on the
    run's blackboard.

    RUNNING during the warm-up (``warmup`` ticks, the first time only) and while it averages
    ``samples`` readings of the drawn direction. A direction is accepted when its averaged
    range exceeds ``clear_range`` (inf counts as free, NaN never does) -> SUCCESS. A blocked
    direction is drawn again (``fallback: redraw``) or replaced by forward, direction 3
    (``fallback: forward``, the report's behaviour). FAILURE when ``max_draws`` draws were
    all blocked.
    """

    TYPE = "random_direction"
    SUMMARY = "draw directions 1..8 at random until one is free; writes 'direction'"
    PARAMS = (
        Param("warmup", "int", default=50, min=0, doc="ticks to let the IR array warm up (once)"),
        Param("samples", "int", default=3, min=1, max=100, doc="readings averaged per draw"),
        Param(
            "clear_range",
            "float",
            "m",
            0.8,
            "a direction is free when its averaged range exceeds this",
            min=0.0,
            exclusive_min=True,
        ),
        Param(
            "sensors",
            "choice",
            default="cover",
            choices=("cover", "report"),
            doc="min over covering sensors, or the report's table",
        ),
        Param(
            "fallback",
            "choice",
            default="redraw",
            choices=("redraw", "forward"),
            doc="on a blocked draw: draw again, or go forward (the report)",
        ),
        Param("max_draws", "int", default=16, min=1, doc="draws before FAILURE"),
    )

    def __init__(
        self,
        name: str,
        warmup: int,
        samples: int,
        clear_range: float,
        sensors: str,
        fallback: str,
        max_draws: int,
    ):
        super().__init__(name)
        self.warmup_ticks = warmup
        self.samples = samples
        self.clear_range_m = clear_range
        self.sensors = sensors
        self.fallback = fallback
        self.max_draws = max_draws

    def update(self) -> Status:
        return self.not_implemented()
