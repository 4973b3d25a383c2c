"""waiterbt tune (not available yet: issue 7)."""

from __future__ import annotations

import argparse

from waiterbt.errors import UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("args", nargs="*", help=argparse.SUPPRESS)


def run(args: argparse.Namespace) -> int:
    raise UsageError("'waiterbt tune' is not implemented yet (issue 7)")
