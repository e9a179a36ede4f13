"""Helpers for the command-line tests: ``dak ARGS`` in this process, or ``python -m MODULE ARGS`` in a new one."""

from __future__ import annotations

import contextlib
import io
import subprocess
import sys

from dak import cli


def run(*args: str) -> subprocess.CompletedProcess:
    """``dak ARGS`` in this process (the same :func:`dak.cli.main` the console script calls), as a finished process."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main([str(a) for a in args])
        except SystemExit as exc:  # argparse's --help and usage errors
            code = exc.code
    return subprocess.CompletedProcess(["dak", *map(str, args)], code, out.getvalue(), err.getvalue())


def run_process(*args: str, module: str = "dak") -> subprocess.CompletedProcess:
    """``python -m MODULE ARGS`` in a new process: the real exit code, standard error and no traceback."""
    return subprocess.run([sys.executable, "-m", module, *map(str, args)], capture_output=True, text=True)
