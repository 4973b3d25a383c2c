"""Every malformed mission under tests/missions/bad/ exits 2 with its expected diagnostic.

The first line of each file says what to expect: ``# expect: LINE:COL: fragment`` (in the
file itself) or ``# expect: OTHER.yaml:LINE:COL: fragment`` (in a file it includes, relative
to the mission's folder). Files under ``warn/`` must exit 0 with the expected warning.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from waiterbt.cli import main

HERE = Path(__file__).resolve().parent.parent / "missions"
ROOT = HERE.parent.parent
BAD = sorted((HERE / "bad").glob("*.yaml"))
WARN = sorted((HERE / "warn").glob("*.yaml"))
_EXPECT = re.compile(rb"^# expect: (?:(\S+\.yaml):)?(\d+):(\d+): (.+)$")


def expectation(path: Path) -> tuple[str, str]:
    """(the exact ``FILE:LINE:COL:`` prefix, the message fragment) for ``path``."""
    first = path.read_bytes().split(b"\n", 1)[0]
    found = _EXPECT.match(first)
    assert found, f"{path.name}: first line must be '# expect: LINE:COL: fragment'"
    other, line, col, fragment = found.groups()
    rel = path.relative_to(ROOT)
    file = rel.parent / other.decode() if other else rel
    return f"{file}:{int(line)}:{int(col)}:", fragment.decode()


def run_cli(args: list[str], capsys, monkeypatch) -> tuple[int, str, str]:
    monkeypatch.chdir(ROOT)
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_there_are_at_least_30_bad_missions():
    assert len(BAD) >= 30


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.stem)
def test_bad_mission_exits_2_at_line_and_column(path, capsys, monkeypatch):
    where, fragment = expectation(path)
    code, out, err = run_cli(["validate", str(path.relative_to(ROOT))], capsys, monkeypatch)
    assert code == 2
    assert out == ""
    assert "Traceback" not in err
    lines = err.splitlines()
    assert lines, "no diagnostic printed"
    assert all(re.match(r"^\S+:\d+:\d+: (error|warning): ", line) for line in lines), err
    matching = [line for line in lines if line.startswith(f"{where} error: ")]
    assert matching, f"no error at {where}; got:\n{err}"
    assert any(fragment in line for line in matching), f"{fragment!r} not in:\n{err}"


@pytest.mark.parametrize("path", WARN, ids=lambda p: p.stem)
def test_warning_mission_exits_0_with_the_warning(path, capsys, monkeypatch):
    where, fragment = expectation(path)
    rel = str(path.relative_to(ROOT))
    code, out, err = run_cli(["validate", rel], capsys, monkeypatch)
    assert code == 0
    assert out == f"{rel}: ok\n"
    assert "error:" not in err
    matching = [line for line in err.splitlines() if line.startswith(f"{where} warning: ")]
    assert any(fragment in line for line in matching), f"{fragment!r} not in:\n{err}"


def test_validate_reports_every_file_and_every_problem(capsys, monkeypatch):
    good = "tests/missions/good/cocktail.yaml"
    files = [good, "tests/missions/bad/move_both.yaml", "tests/missions/bad/unknown_type.yaml"]
    code, out, err = run_cli(["validate", *files], capsys, monkeypatch)
    assert code == 2
    assert out == f"{good}: ok\n"
    assert "move_both.yaml:5:30: error:" in err
    assert "unknown_type.yaml:5:7: error:" in err


def test_several_problems_in_one_file_are_all_reported(tmp_path, capsys, monkeypatch):
    text = (
        "mission: many\nlimits: {speed: -1, jerk: 0}\nprofile: fast\n"
        "tree:\n  sequence:\n    - crusie\n    - wait: {}\n    - serve: {seconds: x}\n"
    )
    (tmp_path / "m.yaml").write_text(text)
    monkeypatch.chdir(tmp_path)
    assert main(["validate", "m.yaml"]) == 2
    err = capsys.readouterr().err
    for where in ("m.yaml:2:17:", "m.yaml:2:27:", "m.yaml:3:10:", "m.yaml:6:7:", "m.yaml:7:7:"):
        assert f"{where} error:" in err, err
    assert "m.yaml:8:24: error:" in err, err


def test_huge_input_is_an_error_not_a_crash(tmp_path, capsys, monkeypatch):
    (tmp_path / "huge.yaml").write_text("mission: huge\ntree: dock\n# " + "x" * 1_100_000 + "\n")
    monkeypatch.chdir(tmp_path)
    assert main(["validate", "huge.yaml"]) == 2
    assert "huge.yaml:1:1: error: file is larger than" in capsys.readouterr().err


def test_many_nodes_are_bounded(tmp_path, capsys, monkeypatch):
    body = "".join("    - dock\n" for _ in range(6000))
    (tmp_path / "wide.yaml").write_text("mission: wide\ntree:\n  sequence:\n" + body)
    monkeypatch.chdir(tmp_path)
    assert main(["validate", "wide.yaml"]) == 2
    assert "error: the tree has more than 5000 nodes" in capsys.readouterr().err


def test_exponential_subtrees_are_bounded(tmp_path, capsys, monkeypatch):
    lines = ["mission: doubling", "define:", "  d0: {tree: dock}"]
    for i in range(1, 20):
        lines.append(f"  d{i}: {{tree: {{sequence: [d{i - 1}, d{i - 1}]}}}}")
    lines.append("tree: d19")
    (tmp_path / "exp.yaml").write_text("\n".join(lines) + "\n")
    monkeypatch.chdir(tmp_path)
    assert main(["validate", "exp.yaml"]) == 2
    assert "error: the tree has more than 5000 nodes" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["not_utf8", "python_tag", "deep_nesting", "yaml_syntax"])
def test_the_real_command_prints_one_line_per_problem(name):
    path = f"tests/missions/bad/{name}.yaml"
    where, fragment = expectation(ROOT / path)
    done = subprocess.run(
        [sys.executable, "-m", "waiterbt", "validate", path],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert done.stderr.startswith(f"{where} error: ")
    assert fragment in done.stderr
