"""The CI job (``.ci/run``) runs with bytecode caching on, whatever its caller's environment
says (``.ci/env``; docs/benchmarks.md#the-ci-jobs-time)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_the_ci_job_s_first_command_runs_with_bytecode_caching_on(tmp_path):
    # a stand-in python3 that writes what it was started with and fails, so that .ci/run
    # stops at its first command (creating the venv) and touches nothing
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    seen = tmp_path / "seen.txt"
    stub = bin_dir / "python3"
    stub.write_text(
        "#!/bin/sh\n"
        f'echo "$* PYTHONDONTWRITEBYTECODE=${{PYTHONDONTWRITEBYTECODE-unset}}" > {seen}\n'
        "exit 1\n"
    )
    stub.chmod(0o755)
    env = {"PATH": f"{bin_dir}:/usr/bin:/bin", "PYTHONDONTWRITEBYTECODE": "1"}
    done = subprocess.run(
        ["bash", str(ROOT / ".ci" / "run")],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 1, done.stdout + done.stderr
    assert seen.read_text().split() == ["-m", "venv", ".venv", "PYTHONDONTWRITEBYTECODE=unset"]


def test_a_python_started_after_ci_env_writes_bytecode(tmp_path):
    module = tmp_path / "cached_module.py"
    module.write_text("X = 1\n")
    code = f"import sys; sys.path.insert(0, {str(tmp_path)!r}); import cached_module"
    done = subprocess.run(
        ["bash", "-c", f'source {ROOT / ".ci" / "env"} && exec {sys.executable} -c "{code}"'],
        env={"PATH": os.environ["PATH"], "PYTHONDONTWRITEBYTECODE": "1"},
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    assert list((tmp_path / "__pycache__").glob("cached_module.*.pyc")), "no bytecode written"
