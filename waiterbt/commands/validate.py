"""waiterbt validate (not available yet: issue 3)."""

from __future__ import annotations

import argparse

from waiterbt.errors import UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("args", nargs="*", help=argparse.SUPPRESS)


def run(args: argparse.Namespace) -> int:
    raise UsageError("'waiterbt validate' is not implemented yet (issue 3)")
