"""A trace's text fields (node, event, direction) survive any text: a comma, a quote or a
line break in an event is quoted as CSV quotes it, so the trace reads back whole -- by
:func:`read_trace` and by Python's own CSV reader (any spreadsheet's, pandas')."""

from __future__ import annotations

import csv

import pytest

from waiterbt.runtime.trace import TraceWriter, read_trace


@pytest.mark.parametrize(
    "event",
    [
        "plain",
        "navigate: held for 3 s, a way round",
        'say: "hello"',
        "two\nlines",
        'all, of "them"\r\n',
    ],
)
def test_an_event_with_any_text_reads_back_whole(tmp_path, event):
    path = tmp_path / "t.csv"
    writer = TraceWriter(path, sim=True)
    rows = []
    for tick in range(3):
        row = ["0"] * len(writer.columns)
        row[writer.columns.index("t")] = str(tick * 0.05)
        row[writer.columns.index("node")] = "a, node" if tick == 1 else "n"
        row[writer.columns.index("event")] = event if tick == 1 else ""
        row[writer.columns.index("x")] = "1.5"
        rows.append(row)
        writer.row(row)
    writer.close()

    trace = read_trace(path)
    assert len(trace) == 3
    assert trace["event"] == ["", event, ""]
    assert trace["node"] == ["n", "a, node", "n"]
    assert trace["x"] == [1.5, 1.5, 1.5]
    with path.open(newline="", encoding="utf-8") as f:
        assert list(csv.reader(f))[1:] == rows
