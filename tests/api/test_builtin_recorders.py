"""``--trace`` and ``--summary`` are recorders of the registry (``waiterbt/record/registry.py``)
like ``--record`` or ``--btlog``, and write byte for byte what they wrote as the runner's own
records: ``data/rhombus_3s.*`` were written before, by
``waiterbt run missions/rhombus.yaml --duration 3 --trace ... --summary ... --quiet``."""

from __future__ import annotations

import contextlib
import json
import re
from pathlib import Path

import waiterbt
from waiterbt.cli import main
from waiterbt.record.registry import BUILTIN
from waiterbt.runtime.records import CsvTrace, SummaryJson

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "data"
RHOMBUS = ROOT / "missions" / "rhombus.yaml"


def _no_wall_time(text: str) -> str:
    """The summary JSON without its wall time (the machine's, not the run's)."""
    return re.sub(r'"wall_time_s": [0-9.]+', '"wall_time_s": 0', text)


def test_trace_and_summary_are_registry_recorders_with_the_same_output(tmp_path, capsys):
    kinds = {k.name: k for k in BUILTIN}
    assert kinds["trace"].recorder_class() is CsvTrace
    assert kinds["summary"].recorder_class() is SummaryJson
    assert (kinds["trace"].dest, kinds["summary"].dest) == ("trace", "summary")
    trace, summary = tmp_path / "t.csv", tmp_path / "s.json"
    code = main(["run", str(RHOMBUS), "--duration", "3", "--trace", str(trace)]
                + ["--summary", str(summary), "--quiet"])  # fmt: skip
    assert code == 0
    assert trace.read_bytes() == (DATA / "rhombus_3s.trace.csv").read_bytes()
    expected = (DATA / "rhombus_3s.summary.json").read_text()
    assert _no_wall_time(summary.read_text()) == _no_wall_time(expected)
    # through the API, as recorder objects: the same bytes again
    trace2, summary2 = tmp_path / "t2.csv", tmp_path / "s2.json"
    result = waiterbt.run_mission(
        RHOMBUS, duration=3, recorders=[CsvTrace(trace2), SummaryJson(summary2)]
    )
    assert trace2.read_bytes() == trace.read_bytes()
    assert json.loads(summary2.read_text()) == result.as_dict()
    with contextlib.suppress(SystemExit):
        main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--trace FILE.csv write one CSV row per tick" in text
    assert "--summary FILE.json write the summary as JSON" in text
