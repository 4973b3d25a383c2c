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
