"""The clearance field's one-point lookups against its array forms (docs/benchmarks.md, "Issue
27, ninth round"): ``one`` is ``many`` for one point, and ``at`` reads the cell its docstring
names, or the cap outside the grid -- on a room and on a world without one, inside, at the
edges and beyond them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import waiterbt
from waiterbt.world.geometry import ClearanceField
from waiterbt.world.model import load_world

WORLDS = Path(waiterbt.__file__).parent / "data" / "worlds"


@pytest.mark.parametrize("name", ["ballroom.yaml", "ballroom_tables.yaml"])
def test_one_and_at_are_the_array_lookups(name):
    world = load_world(WORLDS / name)
    field = ClearanceField(world, cap_m=0.6)
    (x0, y0), (ni, nj), h = field.origin, field.shape, field.cell_m
    rng = np.random.default_rng(27)
    # points over the grid and 1 m beyond each edge, and every cell's corners at the edges
    pts = np.column_stack(
        [
            rng.uniform(x0 - 1.0, x0 + ni * h + 1.0, 4000),
            rng.uniform(y0 - 1.0, y0 + nj * h + 1.0, 4000),
        ]
    )
    edges = np.array(
        [[x0, y0], [x0 + ni * h, y0 + nj * h], [x0 - 1e-12, y0], [x0 + ni * h - 1e-9, y0]]
    )
    pts = np.concatenate([pts, edges])
    many = field.many(pts)
    assert not np.all(many == field.cap_m)  # the sample reaches the solids
    for (x, y), expected in zip(pts.tolist(), many.tolist()):
        got = field.one(x, y)
        assert got == expected and type(got) is float
        i, j = int((x - x0) / h), int((y - y0) / h)
        inside = x >= x0 and y >= y0 and i < ni and j < nj
        assert field.at(x, y) == (float(field.dist[i, j]) if inside else field.cap_m)
