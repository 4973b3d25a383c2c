"""Every ``waiterbt ...`` command in README.md's "What you can do" block runs as shown.

The commands are read from the README itself, so a command added there is tested here
without a line of this file changing. They run in the README's order (``plot`` reads the
first run's trace, ``import`` the exported XML) in a sandbox: a copy of ``missions/`` and
``robots/`` (links followed), the working directory of every command, so their outputs
(``run.csv``, ``tree.xml`` ...) land there and not in the repository. Each is run through a
shell as written (the ``missions/*.yaml`` glob, ``> mission.schema.json``) with ``waiterbt``
replaced by this interpreter's ``python -m waiterbt``.

Overrides (:data:`OVERRIDES`), to keep the whole test well under 90 s -- each leaves the
command doing what the README says, on a shorter evening:

- ``waiterbt run``, ``waiterbt sweep`` and ``waiterbt view`` without a ``--duration`` get
  ``--duration 10`` (``--duration 4`` with ``--live``, which ticks on the wall clock);
- ``waiterbt view`` serves on a free port and stops when its run ends (``--port 0
  --exit-when-done``);
- ``--seeds 200`` becomes ``--seeds 2``;
- ``--live`` with no port serves on a free port (``--live 0``: never 8765, which another
  program on the machine may hold);
- ``waiterbt tune`` gets ``--steps 2`` (6 runs of the grid instead of 90, ``docs/tune.md``).

Commands that need a device (:func:`needs_device`: ``--driver hardware``, ``--driver ros``,
``--driver ros2``, ``waiterbt probe``; the ROS 2 ones look on a domain of their own, on this
machine only) are run to their documented failure on a machine without the robot: a
nonzero exit and exactly one line on stderr, ``waiterbt CMD: error: WHAT`` (a driver fault,
exit 3, names the device and the port or URL), never a traceback. They are skipped where the
device is there (``/dev/ttyACM0`` or ``/dev/ttyUSB0`` exists, or something listens on
``localhost:9090``), since they would then talk to a real robot. Every other command must
exit 0, and every file it is asked to write (``-o``, ``--trace``, ``--summary``, ``--plot``,
``--record``, ``--timeline``, ``--btlog``, ``>``) must be there and not empty.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
SECTION = "## What you can do"

#: (pattern, replacement) applied to a command line in turn (see the module docstring)
OVERRIDES: list[tuple[str, str]] = [
    (r"--seeds 200\b", "--seeds 2"),
    (r"--live(?= --| *$)", "--live 0"),
]
#: sub-commands that run a mission and take --duration
TIMED = ("run", "sweep", "view")
DURATION_S = 10
LIVE_DURATION_S = 4
#: the options whose value is a file the command writes
OUTPUTS = ("-o", "--output", "--trace", "--summary", "--plot", "--record", "--timeline", "--btlog")
DEVICES = ("/dev/ttyACM0", "/dev/ttyUSB0")
ROSBRIDGE = ("localhost", 9090)


def readme_commands(text: str) -> list[str]:
    """The ``waiterbt ...`` lines of the first indented block after the section heading,
    without their trailing ``# comment``."""
    after = text.split(SECTION, 1)[1].splitlines()[1:]
    lines: list[str] = []
    started = False
    for line in after:
        if line.startswith("    "):
            started = True
            lines.append(line.strip())
        elif line.strip() and started:
            break  # the block ends at the first line that is not indented
        elif line.strip():
            raise AssertionError(f"no indented block right after {SECTION!r}")
    commands = []
    for line in lines:
        if line.startswith("waiterbt "):
            commands.append(re.sub(r"\s+#.*$", "", line))
    return commands


def needs_device(command: str) -> bool:
    """Whether the command talks to a robot (serial ports or rosbridge)."""
    words = shlex.split(command)
    return words[1] == "probe" or bool(re.search(r"--driver (hardware|ros2|ros)\b", command))


def as_run(command: str) -> str:
    """The command as the test runs it: the overrides applied."""
    for pattern, replacement in OVERRIDES:
        command = re.sub(pattern, replacement, command)
    words = shlex.split(command)
    if words[1] in TIMED and "--duration" not in words and not needs_device(command):
        command += f" --duration {LIVE_DURATION_S if '--live' in words else DURATION_S}"
    if words[1] == "tune" and "--steps" not in words:
        command += " --steps 2"
    if words[1] == "view":  # a free port, and the page goes when the run ends
        command += " --port 0 --exit-when-done"
    return command


def outputs(command: str) -> list[str]:
    """The files the command is asked to write."""
    words = shlex.split(command.replace(">", " > "))
    return [words[i + 1] for i, w in enumerate(words[:-1]) if w in OUTPUTS or w == ">"]


def _device_present(command: str) -> str | None:
    if "--driver ros" in command or command.split()[1:3] == ["probe", "ros"]:
        with socket.socket() as s:
            s.settimeout(0.5)
            if s.connect_ex(ROSBRIDGE) == 0:
                return f"something listens on {ROSBRIDGE[0]}:{ROSBRIDGE[1]} (a rosbridge?)"
        return None
    present = [d for d in DEVICES if os.path.exists(d)]
    return f"{', '.join(present)} exists (a robot?)" if present else None


COMMANDS = readme_commands(README.read_text(encoding="utf-8"))


@dataclass
class Done:
    command: str
    returncode: int | None  # None: skipped
    stdout: str = ""
    stderr: str = ""
    wall_s: float = 0.0
    skipped: str | None = None


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory) -> Path:
    where = tmp_path_factory.mktemp("readme")
    shutil.copytree(ROOT / "missions", where / "missions", symlinks=False)
    shutil.copytree(ROOT / "robots", where / "robots", symlinks=False)
    return where


@pytest.fixture(scope="module")
def ran(sandbox) -> dict[str, Done]:
    """Every command run once, in the README's order, in the sandbox."""
    python = shlex.quote(sys.executable)
    # a ROS 2 command looks for its robot on a graph of its own: this machine, its own domain
    env = dict(
        os.environ,
        PYTHONUNBUFFERED="1",
        ROS_DOMAIN_ID=str(100 + os.getpid() % 100),
        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
    )
    env.pop("WAITERBT_LOG_LEVEL", None)
    started: dict[str, tuple[subprocess.Popen[str], float]] = {}
    out: dict[str, Done] = {}

    def start(command: str) -> None:
        line = re.sub(r"^waiterbt ", f"{python} -m waiterbt ", as_run(command))
        # each ROS 2 command on a domain of its own, as they run side by side
        domain = int(env["ROS_DOMAIN_ID"]) + sum(1 for c in started if "ros2" in c)
        proc = subprocess.Popen(
            ["bash", "-c", line],
            cwd=sandbox,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env={**env, "ROS_DOMAIN_ID": str(domain)},
            stdin=subprocess.DEVNULL,
        )
        started[command] = (proc, time.monotonic())

    def finish(command: str) -> None:
        proc, t0 = started.pop(command)
        try:
            stdout, stderr = proc.communicate(timeout=max(1.0, 120 - (time.monotonic() - t0)))
        except subprocess.TimeoutExpired:
            proc.kill()
            stdout, stderr = proc.communicate()
            raise
        out[command] = Done(command, proc.returncode, stdout, stderr, time.monotonic() - t0)

    # the commands that mostly wait on the wall clock (a device that is not there, a page
    # or a live run paced in realtime) run beside the others, which run one after another
    # in the README's order; each still gets 120 s and is checked alike
    waiting = [c for c in COMMANDS if runs_aside(c)]
    for command in waiting:
        skipped = _device_present(command) if needs_device(command) else None
        if skipped:
            out[command] = Done(command, None, skipped=skipped)
        else:
            start(command)
    try:
        for command in COMMANDS:
            if command not in waiting:
                start(command)
                finish(command)
        for command in list(started):
            finish(command)
    finally:
        for proc, _ in started.values():
            proc.kill()
            proc.communicate()
    return out


def runs_aside(command: str) -> bool:
    """A command that waits on the wall clock and touches no file the others read: one
    needing a device, ``waiterbt view``, a ``--live`` run."""
    words = shlex.split(command)
    return needs_device(command) or words[1] == "view" or "--live" in words


def test_the_readme_block_is_found_and_read():
    # the block holds the commands the README is known for; a moved or reformatted block
    # that this parser no longer reads fails here rather than testing nothing
    assert len(COMMANDS) >= 20
    assert COMMANDS[0].startswith("waiterbt run missions/cocktail.yaml --seed 4")
    assert all("#" not in c for c in COMMANDS)
    assert "waiterbt schema > mission.schema.json" in COMMANDS


def test_only_commands_that_wait_and_write_nothing_run_aside():
    aside = [c for c in COMMANDS if runs_aside(c)]
    assert any("view" in c for c in aside) and any("--live" in c for c in aside)
    assert all(outputs(c) == [] for c in aside)


def test_the_overrides_only_shorten():
    assert as_run("waiterbt sweep missions/cocktail.yaml --seeds 200") == (
        "waiterbt sweep missions/cocktail.yaml --seeds 2 --duration 10"
    )
    assert as_run("waiterbt run m.yaml --live --speed 2") == (
        "waiterbt run m.yaml --live 0 --speed 2 --duration 4"
    )
    assert as_run("waiterbt run m.yaml --duration 5") == "waiterbt run m.yaml --duration 5"
    assert as_run("waiterbt nodes") == "waiterbt nodes"
    assert as_run("waiterbt tune m.yaml") == "waiterbt tune m.yaml --steps 2"
    assert (
        as_run("waiterbt probe ir --port /dev/ttyACM0") == "waiterbt probe ir --port /dev/ttyACM0"
    )
    assert outputs("waiterbt schema > s.json") == ["s.json"]
    assert outputs("waiterbt run m --trace a.csv --summary b.json") == ["a.csv", "b.json"]


@pytest.mark.parametrize("command", [c for c in COMMANDS if not needs_device(c)])
def test_a_readme_command_exits_0_and_writes_its_files(command, ran, sandbox):
    done = ran[command]
    assert done.returncode == 0, f"{as_run(command)} exited {done.returncode}:\n{done.stderr}"
    assert "Traceback" not in done.stderr, done.stderr
    for name in outputs(command):
        path = sandbox / name
        assert path.is_file() and path.stat().st_size > 0, f"{command}: no {name}"


@pytest.mark.parametrize("command", [c for c in COMMANDS if needs_device(c)])
def test_a_readme_command_needing_a_robot_fails_in_one_line_without_one(command, ran):
    done = ran[command]
    if done.skipped:
        pytest.skip(done.skipped)
    assert done.returncode not in (0, None), done.stdout
    sub = shlex.split(command)[1]
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(f"waiterbt {sub}: error: "), lines[0]
    assert "Traceback" not in done.stderr
