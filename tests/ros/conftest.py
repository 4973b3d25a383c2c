"""Helpers for the ROS drivers' tests (``ros`` and ``ros2``): a profile pointing at a test
robot, a run through the command line, its one error line."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ROOT / "robots"

#: drives forward at once (the hallway mission first draws directions): the stale-odometry runs
FORWARD = """\
mission: forward
description: 1 m forward, guarded
limits: {speed: 0.1, accel: 0.1, jerk: 0.1}
duration: 30
tree:
  reactive_sequence:
    - estop_guard: {range: 0.3, mode: abort}
    - move: {by: [1.0, 0.0]}
"""

#: a box 1.5 cm from the robot's rim, closer than the IR sensors' minimum range
CLOSE_BOX = """\
world: box_ahead
room: {width: 6.4, height: 1.5}
robot: {start: [0.75, 0.75]}
objects:
  - box: {name: box 1, at: [0.2, 0.75], size: [0.4, 1.0]}
  - box: {name: ahead, at: [1.215, 0.75], size: [0.4, 0.6]}   # its face 1.5 cm from the rim
goals: []
"""

#: 30 cm forward into CLOSE_BOX's box, unless the guard sees it
PUSH = """\
mission: push
description: move 30 cm forward, into the box, unless the guard sees it
limits: {speed: 0.1, accel: 0.1, jerk: 0.1}
duration: 5
tree:
  reactive_sequence:
    - estop_guard: {range: 0.3, mode: abort}
    - move: {by: [0.3, 0.0]}
"""


def profile_for(source: Path, url: str, tmp_path: Path, **ros: object) -> Path:
    """A copy of the profile ``source`` whose ros section points at ``url`` (and sets ``ros``
    keys, e.g. ``use_sim_time=True``)."""
    text = source.read_text()
    text, n = re.subn(r"(?m)^(\s+url:\s*)\S+", rf"\g<1>{url}", text, count=1)
    assert n == 1, "the profile has no ros url"
    for key, value in ros.items():
        shown = str(value).lower() if isinstance(value, bool) else str(value)
        text, n = re.subn(rf"(?m)^(\s+{key}:\s*)\S+.*$", rf"\g<1>{shown}", text)
        if n == 0:
            text = text.replace("\nros:\n", f"\nros:\n  {key}: {shown}\n", 1)
    path = tmp_path / f"{source.stem}.test.yaml"
    path.write_text(text)
    return path


def run_cli(tmp_path: Path, driver: str, mission: Path, profile: Path, *extra: str):
    """``waiterbt run MISSION --driver DRIVER --robot PROFILE --summary ... --quiet EXTRA``:
    (exit code, the summary's path)."""
    from waiterbt.cli import main

    summary = tmp_path / "summary.json"
    code = main([
        "run", str(mission), "--driver", driver, "--robot", str(profile),
        "--summary", str(summary), "--quiet", *extra,
    ])  # fmt: skip
    return code, summary


def cli_process(driver: str, mission: Path, profile: Path) -> subprocess.Popen[str]:
    """``waiterbt run MISSION --driver DRIVER --robot PROFILE --quiet`` as a subprocess (to be
    signalled), its stdout and stderr piped."""
    return subprocess.Popen(
        [sys.executable, "-m", "waiterbt", "run", str(mission), "--driver", driver,
         "--robot", str(profile), "--quiet"],
        cwd=ROOT, env=dict(os.environ), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip


def one_error_line(capsys) -> str:  # noqa: ANN001 - pytest's fixture
    """The run's stderr, which must be one ``waiterbt run: error:`` line."""
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("waiterbt run: error: ")
    return err[0]
