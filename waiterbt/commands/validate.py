"""Check mission files and report every problem as FILE:LINE:COL: error: WHAT.

Prints "FILE: ok" on stdout for each valid file (warnings, if any, go to stderr); exits 2
if any file has an error.
"""

from __future__ import annotations

import argparse
import sys

from waiterbt.mission import build_tree, check_mission


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("files", nargs="+", metavar="FILE", help="mission files to check")


def run(args: argparse.Namespace) -> int:
    status = 0
    for file in args.files:
        mission, diagnostics = check_mission(file)
        for diag in diagnostics:
            print(diag, file=sys.stderr)
        if mission is None:
            status = 2
            continue
        build_tree(mission)  # the factories accept every checked parameter set
        print(f"{file}: ok")
    return status
