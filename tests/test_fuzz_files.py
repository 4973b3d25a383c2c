"""Property fuzzing: mutants of every shipped mission, world and robot file, through the CLI.

Each example takes one shipped file, applies a few random mutations (line deletions and
duplications, indentation changes, scalar and key replacements, truncation, inserted control
and bidirectional characters, huge numbers) and writes the mutant next to copies of the
files it refers to. ``waiterbt validate`` (in-process, :func:`waiterbt.cli.main`) must then
either say ``ok`` with exit 0, or print at least one located ``FILE:LINE:COL: error:`` line
and exit 2 -- never a traceback, never any other exit code. A mutant that validates runs for
3 simulated seconds (a world or robot mutant under a small roam) and must end with a status
of ``docs/outcomes.md``, not with an exception.

Derandomised (hypothesis' ``derandomize``), so CI runs the same examples every time;
``WAITERBT_FUZZ_EXAMPLES`` sets the number per file kind (default 500).
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.conftest import MISSIONS, ROOT
from waiterbt import cli
from waiterbt.mission.files import peek_kind
from waiterbt.runtime.outcome import EXIT_CODES

EXAMPLES = int(os.environ.get("WAITERBT_FUZZ_EXAMPLES", "500"))
FILES = {
    "mission": sorted(MISSIONS.glob("*.yaml")),
    "world": sorted((MISSIONS / "worlds").glob("*.yaml")),
    "robot": sorted((ROOT / "robots").glob("*.yaml")),
}
TEXTS = {kind: [(p, p.read_text()) for p in paths] for kind, paths in FILES.items()}
#: the three tests may run on different pytest-xdist workers (tests/conftest.py): each
#: worker makes its own sandbox copy and CLI, which take well under a second
XDIST_SPREAD = True
LOCATED = re.compile(r"^\S.*:\d+:\d+: error: \S")
#: a small roam to run world and robot mutants under (and the valid extremes of
#: tests/test_numeric_extremes.py, which give ``--duration``)
ROAM = """\
mission: fuzz roam
duration: 3
world: {world}
robot: {robot}
tree:
  repeat:
    child:
      selector:
        - estop_guard: {{range: 0.3}}
        - sequence: [random_direction: {{warmup: 0, samples: 1}}, accelerate, cruise, dock]
"""

SCALARS = st.sampled_from(
    ["0", "-1", "1e308", "-1e308", "9" * 40, ".nan", ".inf", "-.inf", "null", "true", "~",
     "''", '"x"', "[]", "{}", "[1, 2, 3]", "3 s", "10 km/h", "5 min", "-0.0", "0x1F", "1_000",
     "&a x", "*a", "!!python/object:os.system", "forever", "x" * 300]
)  # fmt: skip
KEYS = st.sampled_from(
    ["mission", "tree", "world", "robot", "room", "objects", "guests", "radius", "ir", "wheels",
     "limits", "duration", "define", "include", "seed", "start", "at", "speed", "jerk", "x",
     "<<", "? a", "- b", ""]
)  # fmt: skip
CHARS = st.sampled_from(
    ["\x00", "\x01", "\x07", "\x1b", "\x7f", "\x85", "\u202e", "\u2066", "\ufeff", "\ufffe",
     "\t", "\r", "\u00a0", "\u2028", "é", "😀", ":", "#", "-", "{", "]", "'", '"', "&", "*", "%"]
)  # fmt: skip


@st.composite
def mutations(draw: st.DrawFn, text: str) -> str:
    """``text`` after one to four random mutations."""
    lines = text.split("\n")
    for _ in range(draw(st.integers(1, 4))):
        if not lines:
            lines = [""]
        i = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.integers(0, 8))
        if kind == 0:
            del lines[i]
        elif kind == 1:
            lines.insert(i, lines[i])
        elif kind == 2:  # indentation
            delta = draw(st.sampled_from([-4, -2, -1, 1, 2, 4]))
            line = lines[i]
            lines[i] = line[-delta:] if delta < 0 else " " * delta + line
        elif kind == 3:  # a scalar after a colon or in a list replaced
            line = lines[i]
            spots = [m.end() for m in re.finditer(r"[:\[,]\s*", line)]
            if spots:
                at = draw(st.sampled_from(spots))
                end = re.search(r"[,\]}#]|$", line[at:])
                stop = at + (end.start() if end else 0)
                lines[i] = line[:at] + draw(SCALARS) + line[stop:]
        elif kind == 4:  # a key replaced
            lines[i] = re.sub(r"[A-Za-z_]+(?=\s*:)", draw(KEYS), lines[i], count=1)
        elif kind == 5:  # truncation
            joined = "\n".join(lines)
            cut = draw(st.integers(0, len(joined)))
            lines = joined[:cut].split("\n")
        elif kind == 6:  # an inserted character
            line = lines[i]
            at = draw(st.integers(0, len(line)))
            lines[i] = line[:at] + draw(CHARS) + line[at:]
        elif kind == 7:  # a huge or tiny number
            lines[i] = re.sub(
                r"\d+(\.\d+)?",
                draw(st.sampled_from(["1e300", "1e-300", "9" * 30])),
                lines[i],
                count=1,
            )
        else:  # two lines swapped
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
    return "\n".join(lines)


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of ``missions/`` (with ``worlds/`` and ``lib/``) and ``robots/`` to mutate in."""
    root = tmp_path_factory.mktemp("fuzz")
    shutil.copytree(MISSIONS, root / "missions")
    shutil.copytree(ROOT / "robots", root / "robots")
    return root


class _CachedMetadata:
    """``importlib.metadata`` whose ``entry_points(group=...)`` is looked up once per group:
    scanning every installed distribution takes longer than checking a mutant."""

    def __init__(self, real: Any):
        self._real = real
        self._groups: dict[str | None, Any] = {}

    def entry_points(self, group: str | None = None) -> Any:
        if group not in self._groups:
            found = self._real.entry_points() if group is None else None
            self._groups[group] = found or self._real.entry_points(group=group)
        return self._groups[group]

    def __getattr__(self, name: str) -> Any:
        return getattr(self._real, name)


@pytest.fixture(scope="module")
def cli_main():
    """``waiterbt.cli.main`` with its parser built once and the plugin entry points looked up
    once: the same CLI, without repeating the slow start-up for each of 1500 mutants."""
    import waiterbt.plugins as plugins

    real = plugins.metadata
    plugins.metadata = _CachedMetadata(real)
    parser = cli.build_parser()
    original = cli.build_parser
    cli.build_parser = lambda: parser
    try:
        yield cli.main
    finally:
        cli.build_parser = original
        plugins.metadata = real


def _check(cli_main, capsys, sandbox: Path, kind: str, index: int, text: str) -> None:
    seen = sandbox / "seen"  # a mutant already checked (hypothesis repeats some) is skipped
    key = f"{kind}-{index}-{hashlib.sha256(text.encode('utf-8', 'surrogatepass')).hexdigest()}"
    if (seen / key).exists():
        return
    seen.mkdir(exist_ok=True)
    (seen / key).touch()
    source, _ = TEXTS[kind][index]
    where = {"mission": "missions", "world": "missions/worlds", "robot": "robots"}[kind]
    path = sandbox / where / f"mutant_{source.name}"
    path.write_bytes(text.encode("utf-8", "surrogatepass"))
    code = cli_main(["validate", str(path)])
    out, err = capsys.readouterr()
    assert "Traceback" not in err + out
    if code == 0:
        assert out.startswith(f"{path}: ok"), out
    else:
        assert code == 2, (code, err)
        assert any(LOCATED.match(line) for line in err.splitlines()), err
        return
    if kind == "mission" and peek_kind(path) not in (None, "mission"):
        # the mutant became another kind of file (a truncated mission that is only a
        # 'robot: NAME' line): validate checked it as that; run refuses it, saying what it is
        code = cli_main(["run", str(path), "--duration", "3", "--quiet"])
        out, err = capsys.readouterr()
        assert code == 2 and "not a mission" in err, (code, err)
        return
    if kind == "mission":
        argv = ["run", str(path), "--duration", "3", "--quiet"]
    else:
        world = path if kind == "world" else sandbox / "missions/worlds/hallway.yaml"
        robot = path if kind == "robot" else sandbox / "robots/esther.yaml"
        roam = sandbox / "missions" / "mutant_roam.yaml"
        roam.write_text(ROAM.format(world=world, robot=robot))
        argv = ["run", str(roam), "--quiet"]
    code = cli_main(argv)
    out, err = capsys.readouterr()
    assert "Traceback" not in err + out
    # a valid file may still be refused at the start (a world's start too close for the
    # robot, a randomised world with no room for a seed): exit 2 with a located line
    assert code in set(EXIT_CODES.values()) | {2}, (code, err)
    if code == 2:
        assert any(LOCATED.match(line) for line in err.splitlines()), err


def _fuzz(kind: str):
    texts = TEXTS[kind]

    @settings(
        max_examples=EXAMPLES,
        derandomize=True,
        deadline=None,
        database=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )
    @given(data=st.data())
    def test(cli_main, capsys, sandbox, data):
        index = data.draw(st.integers(0, len(texts) - 1), label="file")
        text = data.draw(mutations(texts[index][1]), label="mutant")
        _check(cli_main, capsys, sandbox, kind, index, text)

    return test


test_fuzz_missions = _fuzz("mission")
test_fuzz_worlds = _fuzz("world")
test_fuzz_robots = _fuzz("robot")
