"""The sweep's results CSV writes its booleans as ``docs/sweep.md`` says: every boolean
column ``true`` or ``false``, and the docs name each of them."""

from __future__ import annotations

import json
import re
from pathlib import Path

from waiterbt.runtime.summary import csv_columns, csv_values

ROOT = Path(__file__).resolve().parent.parent
#: every shipped mission's 60 s summaries on seeds 0-9 (tests/test_identical_summaries.py)
RECORDED = json.loads((ROOT / "tests" / "data" / "summaries_60s.json").read_text())


def test_every_boolean_column_is_written_and_documented_true_or_false():
    columns = set(csv_columns())
    booleans = {k for s in RECORDED.values() for k, v in s.items() if isinstance(v, bool)}
    booleans &= columns
    assert {"spilled", "delivered_glasses_in_margin"} <= booleans
    for summary in RECORDED.values():
        row = csv_values(summary)
        for name in booleans:
            assert row[name] in ("true", "false", ""), (name, row[name])
            if name in summary:
                assert row[name] == ("true" if summary[name] else "false")
    text = (ROOT / "docs" / "sweep.md").read_text()
    sentence = re.search(r"Every boolean column[^.]*\.", text.replace("\n", " "))
    assert sentence, "docs/sweep.md does not say how the CSV writes a boolean"
    named = set(re.findall(r"`(\w+)`", sentence.group(0)))
    assert {"true", "false"} <= named
    assert booleans <= named, booleans - named
