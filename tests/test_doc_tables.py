"""The tables in docs/ made from the code's one list (``docs/make_tables.py``) are today's:
the summary's fields in docs/outcomes.md, the serving and table-service fields in
docs/serving.md and the results CSV columns in docs/sweep.md (issue 22: one source for each
schema)."""

from __future__ import annotations

import importlib.util

import pytest

from tests.conftest import ROOT


def _script():
    spec = importlib.util.spec_from_file_location("make_tables", ROOT / "docs" / "make_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize(("page", "name"), sorted(_script().TABLES))
def test_a_table_in_docs_is_the_one_the_code_makes_today(page, name):
    script = _script()
    assert script.current(page, name) == script.TABLES[page, name](), (
        f"docs/{page}#{name} is stale (or has no markers): .venv/bin/python"
        " docs/make_tables.py, and read the diff"
    )


def test_every_field_of_a_page_s_topic_is_in_its_table():
    from waiterbt.runtime.summary import FIELDS

    script = _script()
    serving = script.current("serving.md", "serving-fields") or ""
    tables = script.current("serving.md", "table-service-fields") or ""
    for f in FIELDS:
        if f.topic:
            assert f"| `{f.name}` |" in (serving if f.topic == "serving" else tables), f.name
    columns = script.current("sweep.md", "csv-columns") or ""
    from waiterbt.tools.sweep import CSV_FIELDS

    assert [line.split("`")[1] for line in columns.splitlines()[2:]] == list(CSV_FIELDS)
