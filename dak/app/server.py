"""Serving the app with Voila (``make app``, ``python -m dak.app``): the command line, the template, the pages' folder."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from dak.io.config import NOTEBOOKS_DIR, missing_checkout

APP_DIR = NOTEBOOKS_DIR / "app"
TEMPLATES_ROOT = Path(__file__).parent.parent / "templates"  # holds voila/templates/dak_app
TEMPLATE = "dak_app"
DEFAULT_PORT = 8866


def voila_command(port: int = DEFAULT_PORT, ip: str = "127.0.0.1") -> tuple[list[str], dict[str, str]]:
    """The Voila command line and environment that serve the app (``make app``, the browser test).

    Voila serves ``notebooks/app/`` (a page per notebook; ``/`` is the app's home page) with the offline
    template ``dak_app`` (found through ``JUPYTER_PATH``), without opening a browser, showing
    no tracebacks, and without the JupyterLab preview extension, which has no use inside Voila.
    """
    argv = [
        sys.executable,
        "-m",
        "voila",
        str(APP_DIR),
        "--no-browser",
        f"--port={int(port)}",
        f"--Voila.ip={ip}",
        f"--template={TEMPLATE}",
        "--show_tracebacks=False",
        "--VoilaConfiguration.extension_denylist",
        "@voila-dashboards/jupyterlab-preview",
    ]
    env = dict(os.environ)
    env["JUPYTER_PATH"] = os.pathsep.join(p for p in (str(TEMPLATES_ROOT), env.get("JUPYTER_PATH", "")) if p)
    env.pop("DAK_HEADLESS", None)  # the pages are live
    return argv, env


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m dak.app [--port N]``: serve the app at http://127.0.0.1:N (8866) until Ctrl-C."""
    parser = argparse.ArgumentParser(prog="python -m dak.app", description=main.__doc__)
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"port on 127.0.0.1 (default {DEFAULT_PORT})")
    args = parser.parse_args(argv)
    if missing := missing_checkout("the app (make app)"):
        print(f"dak app: error: {missing}", file=sys.stderr)
        return 2
    command, env = voila_command(args.port)
    print(f"dak app: http://127.0.0.1:{args.port}/ (the home page links the three pages); Ctrl-C stops it")
    sys.stdout.flush()
    os.execvpe(command[0], command, env)  # Voila in this process: Ctrl-C and signals reach it directly
    return 0  # not reached
