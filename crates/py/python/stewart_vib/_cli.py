"""The ``stewart-sweep`` command of the wheel: its console script and ``python -m
stewart_vib``. The command runs inside the extension module: the same code, and the same
output byte for byte, as the binary that ``cargo install`` builds."""

from __future__ import annotations

import signal
import sys
from typing import NoReturn

from ._native import _cli_main


def main() -> NoReturn:
    """Run ``stewart-sweep`` with this process's arguments and exit with its status."""
    # The signals as a Rust binary starts with them. SIGINT (Ctrl-C) at its default: it stops
    # the process at once, or, in a sweep, the sweep's own handler stops it and discards the
    # output; Python's handler would only raise KeyboardInterrupt after the command returned.
    # SIGXFSZ (a file over `ulimit -f`), which Python ignores, at its default too. SIGPIPE
    # stays ignored, as Rust's runtime ignores it.
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    if hasattr(signal, "SIGXFSZ"):
        signal.signal(signal.SIGXFSZ, signal.SIG_DFL)
    sys.exit(_cli_main(["stewart-sweep", *sys.argv[1:]]))
