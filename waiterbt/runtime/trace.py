"""The run's records: a trace CSV row per tick and a summary JSON, both written as the run goes.

The trace is flushed after every row, so a run that is killed keeps every tick up to its last.
The runner rewrites the summary (atomically: a temporary file renamed over it) about once a
wall second with ``"status": "running"``, and a final time when the run ends, so even a
killed run leaves a summary of what it had done.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

BASE_COLUMNS = (
    "t",
    "node",
    "cmd_vx",
    "cmd_vy",
    "x",
    "y",
    "direction",
    *(f"range_{i}" for i in range(8)),
    "event",
)
SIM_COLUMNS = ("true_x", "true_y", "slosh_ratio")


def fmt(value: float) -> str:
    """A float as the trace writes it: ``inf``, ``-inf``, ``nan`` or up to 6 decimals."""
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    text = f"{value:.6f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


_TEXT_COLUMNS = {"node", "event", "direction"}
_NEEDS_QUOTES = re.compile(r'[,"\r\n]')


class TraceWriter:
    """Streams one CSV row per tick to ``path``; ``sim`` adds the ground-truth columns."""

    def __init__(self, path: str | Path, sim: bool):
        self.path = Path(path)
        self.columns = BASE_COLUMNS + (SIM_COLUMNS if sim else ())
        #: the text columns' places: only their fields can need CSV quoting
        self._text = [i for i, name in enumerate(self.columns) if name in _TEXT_COLUMNS]
        self._file: IO[str] = self.path.open("w", newline="", encoding="utf-8")
        self._file.write(",".join(self.columns) + "\n")
        self._file.flush()

    def row(self, values: Sequence[str]) -> None:
        """Write one row of already formatted fields (in ``self.columns`` order) and flush; a
        text field with a comma, a quote or a line break is quoted as CSV quotes it (RFC 4180),
        so that any CSV reader, :func:`read_trace` too, reads it back whole."""
        if any(_NEEDS_QUOTES.search(values[i]) for i in self._text):
            values = list(values)
            for i in self._text:
                if _NEEDS_QUOTES.search(values[i]):
                    values[i] = '"' + values[i].replace('"', '""') + '"'
        self._file.write(",".join(values) + "\n")
        self._file.flush()

    def close(self) -> None:
        if not self._file.closed:
            self._file.close()


@dataclass
class Trace:
    """A trace read back from CSV: one list per column (floats where numeric)."""

    columns: dict[str, list[Any]]

    def __len__(self) -> int:
        return len(self.columns.get("t", []))

    def __getitem__(self, name: str) -> list[Any]:
        return self.columns[name]

    def has(self, name: str) -> bool:
        return name in self.columns


def read_trace(path: str | Path) -> Trace:
    """Read a trace CSV written by :class:`TraceWriter` (``inf``/``nan`` become floats)."""
    with Path(path).open(newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames is None or "t" not in reader.fieldnames:
            raise ValueError(f"{path}: not a waiterbt trace (no 't' column)")
        columns: dict[str, list[Any]] = {name: [] for name in reader.fieldnames}
        for line, row in enumerate(reader, start=2):
            for name, value in row.items():
                if name in _TEXT_COLUMNS:
                    columns[name].append(value or "")
                    continue
                try:
                    columns[name].append(float(value))
                except (TypeError, ValueError):
                    raise ValueError(
                        f"{path}:{line}: column '{name}': bad number {value!r}"
                    ) from None
    return Trace(columns)


class SummaryWriter:
    """Keeps ``path`` (if any) holding the latest summary; each write replaces it atomically."""

    def __init__(self, path: str | Path | None):
        self.path = Path(path) if path else None

    def write(self, summary: dict[str, Any]) -> None:
        if self.path is None:
            return
        tmp = self.path.with_name(self.path.name + ".tmp")
        tmp.write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n", encoding="utf-8")
        os.replace(tmp, self.path)
