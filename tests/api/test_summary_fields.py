"""The summary's fields are written once (``waiterbt/runtime/summary.py`` ``FIELDS``): the
docs table, ``waiterbt.Summary``, its ``KEYS`` and the sweep's CSV columns follow from it."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import waiterbt
from waiterbt.runtime.summary import FIELDS, csv_columns, csv_values, fields_table
from waiterbt.tools.sweep import CSV_FIELDS

ROOT = Path(__file__).resolve().parents[2]
#: Summary's attributes that are not summary fields (the exit code, the rest, the record)
NOT_FIELDS = {"exit_code", "extra", "transitions", "data"}


def test_the_docs_table_is_the_one_made_from_the_fields():
    doc = (ROOT / "docs" / "outcomes.md").read_text()
    table = re.search(r"<!-- summary-fields:[^\n]*-->\n(.*?)<!-- /summary-fields -->", doc, re.S)
    assert table, "docs/outcomes.md has no summary-fields table"
    assert table.group(1) == fields_table(), (
        "paste waiterbt.runtime.summary.fields_table() into docs/outcomes.md#summary-fields"
    )


def test_summary_attributes_keys_and_csv_columns_follow_the_fields():
    names = [f.name for f in FIELDS]
    assert len(set(names)) == len(names)
    attributes = [f.name for f in dataclasses.fields(waiterbt.Summary)]
    assert [n for n in attributes if n not in NOT_FIELDS] == list(waiterbt.Summary.KEYS)
    assert list(waiterbt.Summary.KEYS) == [f.name for f in FIELDS if f.attribute]
    assert csv_columns() == CSV_FIELDS
    # the results CSV as it was before the fields were written once, column for column
    assert CSV_FIELDS[:2] == ("seed", "world")
    i = CSV_FIELDS.index("true_distance_m")
    assert CSV_FIELDS[i : i + 11] == (
        "true_distance_m", "true_x", "true_y", "guests", "guests_total", "serves", "offers",
        "guests_offered", "drinks_served", "wasted_docks", "longest_wait_s",
    )  # fmt: skip
    # newer fields after them: the waits to a first offer, then table service
    assert CSV_FIELDS[i + 11 : i + 14] == (
        "wait_first_offer_p50_s", "wait_first_offer_p90_s", "offered_within_5min"
    )  # fmt: skip
    # the docs table of Summary's attributes in docs/api.md names each of them
    doc = (ROOT / "docs" / "api.md").read_text()
    section = doc.split("### The summary", 1)[1].split("\n### ", 1)[0]
    listed = set(re.findall(r"`(\w+)`", " ".join(re.findall(r"^\| ([^|]+) \|", section, re.M))))
    assert listed == set(attributes) - {"data"}


def test_every_field_a_run_writes_is_listed_and_reaches_the_summary_and_csv():
    summary = waiterbt.run_mission(ROOT / "missions" / "evening.yaml", duration=2)
    data = summary.as_dict()
    assert set(data) <= {f.name for f in FIELDS}, set(data) - {f.name for f in FIELDS}
    assert "tray_glasses" in data  # the evening's tray fields too
    assert summary.final_pose == tuple(data["final_pose"])
    assert summary.true_final_pose == tuple(data["true_final_pose"])
    assert set(summary.extra) == set(data) - set(waiterbt.Summary.KEYS)
    row = csv_values(data)
    assert (row["final_x"], row["true_y"]) == (data["final_pose"][0], data["true_final_pose"][1])
    assert row["spilled"] == "false" and row["guests_total"] == ""
