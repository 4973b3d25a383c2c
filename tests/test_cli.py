import subprocess
import sys

from waiterbt import __version__
from waiterbt.cli import main


def test_version_flag(capsys):
    try:
        main(["--version"])
    except SystemExit as exc:
        assert exc.code == 0
    assert capsys.readouterr().out.strip() == f"waiterbt {__version__}"


def test_help_lists_every_command():
    out = subprocess.run(
        [sys.executable, "-m", "waiterbt", "--help"], capture_output=True, text=True, check=True
    ).stdout
    for command in ("run", "validate", "show", "nodes", "plot", "probe", "tune", "sweep"):
        assert command in out


def test_no_command_prints_help_and_exits_2(capsys):
    assert main([]) == 2
    assert "usage: waiterbt" in capsys.readouterr().out


def test_installed_console_script_answers_help_and_version():
    """The README's install puts a 'waiterbt' script beside the interpreter running the tests."""
    import shutil
    from pathlib import Path

    import pytest

    script = Path(sys.executable).parent / "waiterbt"
    if not script.exists():
        script = shutil.which("waiterbt")
        if script is None:
            pytest.skip("waiterbt is not installed in this environment (running from source)")
    version = subprocess.run([str(script), "--version"], capture_output=True, text=True)
    assert version.returncode == 0 and version.stdout.strip() == f"waiterbt {__version__}"
    help_text = subprocess.run([str(script), "--help"], capture_output=True, text=True)
    assert help_text.returncode == 0 and "usage: waiterbt" in help_text.stdout
