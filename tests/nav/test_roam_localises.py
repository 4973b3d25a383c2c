"""The roam corrects its belief against the map as ``navigate`` does.

``seek_guest`` plans its roaming paths on the map, and the guard leaves the furniture the map
explains to the planner's clearance. Before, only ``navigate`` folded the IR into the map
correction and only it converted through it: the evening's roam, most of the evening,
planned by the raw odometry. In generated restaurant 97 (the tenth round's at-rest guard)
the belief was 16 cm off after 447 s and the roam brushed a table beside the path, in the
gap between two cones (``docs/navigation.md#localisation-against-the-map``).
"""

from __future__ import annotations

import math

import pytest

import waiterbt
from waiterbt.nav.localise import localiser, to_map


class _BeliefError:
    """The worst error (m) of the belief the roam plans by, and of the raw odometry, over
    the ticks ``seek_guest`` runs."""

    def open(self, run) -> None:  # noqa: ANN001
        self.belief = self.odometry = 0.0
        self.ticks = 0

    def tick(self, run, record) -> None:  # noqa: ANN001
        ctx, truth = run.ctx, record.truth
        roaming = any(
            type(n).__name__ == "SeekGuest" and n.status.name == "RUNNING"
            for n in run.tree.iterate()
        )
        if not roaming or ctx.nav_map is None or truth is None:
            return
        pose, start = ctx.pose(), ctx.nav_map.start
        x, y = to_map(ctx, pose)
        self.belief = max(self.belief, math.dist((x - start[0], y - start[1]), (truth.x, truth.y)))
        self.odometry = max(self.odometry, math.dist(pose, (truth.x, truth.y)))
        self.ticks += 1
        self.ctx = ctx

    def close(self, run) -> None:  # noqa: ANN001
        pass


@pytest.mark.parametrize("seed", [0, 1])
def test_the_evenings_roam_plans_by_a_corrected_belief(seed):
    # main bce0157, the same 180 s: the roam's belief was the odometry's, 0.105 m and
    # 0.081 m off at worst; now 0.035 m and 0.021 m, with the odometry 7-9 cm off
    mission = waiterbt.load_mission("missions/evening.yaml")
    rec = _BeliefError()
    summary = waiterbt.run_mission(mission, seed=seed, recorders=[rec], duration=180).as_dict()
    assert summary["collisions"] == 0
    assert rec.ticks > 500  # the roam ran (20 ticks a second)
    assert localiser(rec.ctx).used > 0  # the roam's readings were folded in
    assert rec.odometry > 0.07  # the drift was there ...
    assert rec.belief < 0.05  # ... and the belief the roam plans by kept within 5 cm
