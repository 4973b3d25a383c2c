"""The table-service report scripts answer bad input with a usage error, not a traceback
(``bench/tables_report.py --help`` raised IndexError at b33afab; ``bench/tables_ratio.py``
without its two files, TypeError)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(script: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(ROOT / "bench" / script), *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=60,
    )


@pytest.mark.parametrize(
    ("script", "args", "message"),
    [
        ("tables_report.py", [], "the following arguments are required: DIR"),
        ("tables_report.py", ["no/such/folder"], "no/such/folder: not a folder"),
        (
            "tables_report.py",
            ["--paired", "bench"],
            "give one folder, or two (with --paired: exactly two)",
        ),
        ("tables_report.py", ["bench"], "no SEED.json summaries common to bench"),
        ("tables_ratio.py", [], "the following arguments are required: MULTI.csv, SINGLE.csv"),
        ("tables_ratio.py", ["a.csv", "b.csv"], "a.csv: no such file"),
    ],
)
def test_bad_input_is_a_usage_error(script, args, message):
    done = _run(script, *args)
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert done.stderr.strip().splitlines()[-1] == f"{script}: error: {message}"


@pytest.mark.parametrize("script", ["tables_report.py", "tables_ratio.py"])
def test_help_is_help(script):
    done = _run(script, "--help")
    assert done.returncode == 0 and done.stdout.startswith("usage:")
