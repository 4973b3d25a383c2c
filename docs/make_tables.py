"""Make the tables in docs/ that are derived from the code's one list of them.

    .venv/bin/python docs/make_tables.py           # rewrite every stale table in docs/
    .venv/bin/python docs/make_tables.py --check   # exit 1 if one differs from today's code

A generated table sits between two markers in its page::

    <!-- NAME: made by ... -->
    | ... |
    <!-- /NAME -->

and :data:`TABLES` says which function makes it. The summary's fields are listed once, as
``FIELDS`` in ``waiterbt/runtime/summary.py``: the field table of ``docs/outcomes.md``, the
serving and table-service fields of ``docs/serving.md`` and the results CSV columns of
``docs/sweep.md`` are all made from it, and ``tests/test_doc_tables.py`` fails when one is
stale (run this script, then read the diff).
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from waiterbt.runtime.summary import csv_table, fields_table, topic_table  # noqa: E402

#: (page in docs/, marker name) -> the function that makes the table
TABLES: dict[tuple[str, str], Callable[[], str]] = {
    ("outcomes.md", "summary-fields"): fields_table,
    ("serving.md", "serving-fields"): lambda: topic_table("serving"),
    ("serving.md", "table-service-fields"): lambda: topic_table("tables"),
    ("sweep.md", "csv-columns"): csv_table,
}


def _block(name: str) -> re.Pattern[str]:
    return re.compile(
        rf"(<!-- {re.escape(name)}:[^\n]*-->\n)(.*?)(<!-- /{re.escape(name)} -->)", re.S
    )


def current(page: str, name: str) -> str | None:
    """The table between the markers ``name`` of ``docs/page`` (None: no markers)."""
    found = _block(name).search((ROOT / "docs" / page).read_text(encoding="utf-8"))
    return found.group(2) if found else None


def stale() -> list[str]:
    """Every table that is missing or differs from what its function makes today."""
    return [
        f"docs/{page}#{name}"
        for (page, name), make in TABLES.items()
        if current(page, name) != make()
    ]


def write() -> list[str]:
    """Rewrite every stale table in place; the pages changed."""
    changed = []
    for (page, name), make in TABLES.items():
        path = ROOT / "docs" / page
        text = path.read_text(encoding="utf-8")
        pattern = _block(name)
        if not pattern.search(text):  # the markers are placed by hand, once
            raise SystemExit(f"docs/{page} has no '<!-- {name}: ... -->' markers")
        found = pattern.search(text)
        assert found is not None
        new = text[: found.start(2)] + make() + text[found.end(2) :]
        if new != text:
            path.write_text(new, encoding="utf-8")
            changed.append(f"docs/{page}#{name}")
    return changed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if a table is stale")
    args = parser.parse_args(argv)
    if args.check:
        bad = stale()
        for where in bad:
            print(f"stale: {where}", file=sys.stderr)
        return 1 if bad else 0
    for where in write():
        print(f"wrote {where}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
