"""Table service in the generated restaurants (``missions/worlds/restaurants_tables.yaml``,
docs/serving.md#table-service): each seed draws its own room with a bar and tables t1, t2
..., so ``tables.yaml``'s ``navigate: {to: bar}`` is checked in the room of the seed, not
against the file's template, which has no room yet."""

from __future__ import annotations

import json
from pathlib import Path

from waiterbt.cli import main

ROOT = Path(__file__).resolve().parent.parent.parent
TABLES = ROOT / "missions" / "tables.yaml"
RESTAURANTS = ROOT / "missions" / "worlds" / "restaurants_tables.yaml"


def test_tables_runs_in_a_generated_restaurant(capsys, tmp_path):
    summary = tmp_path / "s.json"
    code = main(
        ["run", str(TABLES), "--world", str(RESTAURANTS), "--seed", "0", "--duration", "3"]
        + ["--quiet", "--summary", str(summary)]
    )
    err = capsys.readouterr().err
    assert code == 0, err
    assert "unknown place" not in err
    assert json.loads(summary.read_text(encoding="utf-8"))["status"] == "completed"
