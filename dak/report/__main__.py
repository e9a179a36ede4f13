"""``python -m dak.report [flags]``: the same program, flags and exit codes as ``dak report``."""

from __future__ import annotations

import sys

from dak.cli import main

if __name__ == "__main__":
    sys.exit(main(["report", *sys.argv[1:]]))
