"""The console-script entry point, kept import-light so that Ctrl-C is clean from the first instant.

``grasp2f`` starts here: importing :mod:`grasp2f.cli` (typer, rich, pydantic) takes a
few hundred milliseconds, and a Ctrl-C during that import would otherwise end in a
Python traceback.  Here it ends like a Ctrl-C during a run: one line, exit 130.
"""

from __future__ import annotations

import sys

INTERRUPTED = 130  # = grasp2f.cli.ExitCode.INTERRUPTED (128 + SIGINT), without importing the CLI


def main() -> None:
    """Import the command line and run it; a Ctrl-C while importing exits 130 with one line."""
    try:
        from .cli import main as run
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        raise SystemExit(INTERRUPTED) from None
    run()
