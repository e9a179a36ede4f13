"""Serving the app with Voila (``make app``, ``python -m dak.app``): the command line, the template, the kernels.

Every setting that decides how many kernels run, how long they live and who may open the pages is in
:class:`ServeSettings`, with the reason for its value; :func:`voila_command` turns them into Voila's
command line, and the browser tests serve the app through it too.
"""

from __future__ import annotations

import argparse
import ipaddress
import os
import re
import secrets
import socket
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from dak.core.exceptions import UsageError
from dak.io.config import NOTEBOOKS_DIR, missing_checkout

APP_DIR = NOTEBOOKS_DIR / "app"
TEMPLATES_ROOT = Path(__file__).parent.parent / "templates"  # holds voila/templates/dak_app
TEMPLATE = "dak_app"
DEFAULT_PORT = 8866
#: the page a class opens first, and the one that takes longest to start (it fits the paper's model)
FIRST_PAGE = "paper-finger.ipynb"
#: the address the app listens on unless ``--ip`` says otherwise: this machine only, and no token asked for
LOOPBACK = "127.0.0.1"
#: the resident memory of one page's kernel (MB), measured by ``benchmarks/app_class.py`` (``docs/guide/app.md``)
KERNEL_MB = 205
#: the share of the memory free when the server starts that its kernels may hold
MEMORY_SHARE = 0.8


@dataclass(frozen=True)
class ServeSettings:
    """How the app's kernels are kept, with the reason for each value (the docs quote them: ``docs/guide/app.md``).

    Attributes
    ----------
    cull_idle_timeout_s
        A kernel with no page connected and idle this long is shut down. A page closed in a browser
        shuts its kernel down at once (Voila's ``beforeunload`` beacon); a tab that crashed, a laptop
        that went to sleep or a lost network leave it behind, and this frees it. A page that stays open
        keeps its kernel however long its reader reads: a kernel with a page connected is never culled.
    cull_interval_s
        How often the culler looks: a kernel left behind is gone within ``cull_idle_timeout_s +
        cull_interval_s`` (75 s) of its page's last use.
    pool_size
        Kernels started in advance for :data:`FIRST_PAGE`, each having already run the page, so that a
        visitor's page costs the server only its rendering (0.2 CPU-s, ``benchmarks/app_class.py``). Each
        holds about :data:`KERNEL_MB`. 4 by default; a class sets it to its size (:meth:`for_class`), since a
        student who finds no ready kernel waits for one to run the page while the class competes for the CPU.
    fill_delay_s
        How long a taken pre-started kernel waits before it is replaced: long enough that a class
        opening the page together is served first, since a refill competes with them for the CPU.
    max_kernels
        The most kernels that run at once, the pool included: about 205 MB each, so 12 hold 2.5 GB.
        A page view beyond it is refused with a page that says so (:mod:`dak.app.kernels`).
    """

    cull_idle_timeout_s: int = 60
    cull_interval_s: int = 15
    pool_size: int = 4
    fill_delay_s: float = 30.0
    max_kernels: int = 12

    @classmethod
    def for_class(cls, class_size: int, free_mb: float | None = None) -> ServeSettings:
        """The settings for a class of ``class_size`` opening page 1 together (``--class-size``).

        Each student gets a kernel that has already run the page (the pool holds ``class_size``), so that a
        class costs the server only the pages' rendering, as one visitor does. Room is left for as many
        again (a second page each, a reload), within :data:`MEMORY_SHARE` of ``free_mb`` (the memory free
        now, by default) at :data:`KERNEL_MB` a kernel, and never fewer than the default bound.

        Raises
        ------
        UsageError
            When ``class_size`` is below 1, or the memory does not hold the pool and one kernel more; the message
            says how many it holds.
        """
        if class_size < 1:
            raise UsageError(f"--class-size must be 1 or more, not {class_size}")
        if free_mb is None:
            import psutil

            free_mb = psutil.virtual_memory().available / 2**20
        room = int(MEMORY_SHARE * free_mb // KERNEL_MB)
        if room < class_size + 1:
            raise UsageError(
                f"a class of {class_size} needs {class_size + 1} kernels of about {KERNEL_MB} MB "
                f"({(class_size + 1) * KERNEL_MB / 1024:.1f} GB); this machine has {free_mb / 1024:.1f} GB free, "
                f"which holds {room}: serve a class of at most {max(room - 1, 0)}, or free memory"
            )
        return cls(pool_size=class_size, max_kernels=min(room, max(cls.max_kernels, 2 * class_size)))


def is_loopback(ip: str) -> bool:
    """Whether ``ip`` (an address or a host name) is this machine only: ``127.0.0.1``, ``::1``, ``localhost``."""
    if ip == "localhost":
        return True
    try:
        return ipaddress.ip_address(ip).is_loopback
    except ValueError:
        return False


def voila_command(
    port: int = DEFAULT_PORT,
    ip: str = LOOPBACK,
    token: str | None = None,
    settings: ServeSettings | None = None,
) -> tuple[list[str], dict[str, str]]:
    """The Voila command line and environment that serve the app (``make app``, the browser tests).

    Voila serves ``notebooks/app/`` (a page per notebook; ``/`` is the app's home page) with the offline
    template ``dak_app`` (found through ``JUPYTER_PATH``), without opening a browser, showing no
    tracebacks, and without the JupyterLab preview extension, which has no use inside Voila. The
    kernels are kept as ``settings`` says: culled when left behind, a pool for :data:`FIRST_PAGE`, and
    at most ``settings.max_kernels`` (:class:`dak.app.kernels.AppKernelManager`). With ``token`` every
    request must carry it (``?token=...`` once, then a cookie); without, none is asked for, which is
    only right on :data:`LOOPBACK`.
    """
    settings = settings or ServeSettings()
    argv = [
        sys.executable,
        "-m",
        "dak.app.application",  # Voila, with the app's own error pages
        str(APP_DIR),
        "--no-browser",
        f"--port={int(port)}",
        f"--Voila.ip={ip}",
        f"--template={TEMPLATE}",
        "--show_tracebacks=False",
        "--VoilaConfiguration.extension_denylist",
        "@voila-dashboards/jupyterlab-preview",
        "--VoilaConfiguration.multi_kernel_manager_class=dak.app.kernels.AppKernelManager",
        f"--AppKernelManager.max_kernels={settings.max_kernels}",
        f"--AppKernelManager.cull_idle_timeout={settings.cull_idle_timeout_s}",
        f"--AppKernelManager.cull_interval={settings.cull_interval_s}",
        "--AppKernelManager.cull_connected=False",
        "--AppKernelManager.cull_busy=False",
        # a closed page shuts its kernel down by a beacon that carries the _xsrf cookie, but Voila's notebook
        # pages never set that cookie, so the shutdown is refused (403; voila-dashboards/voila#1458) and the
        # kernel lives on until culled. The check guards POSTs, and Voila's only POST is that shutdown, which
        # needs the kernel's id (a random UUID only its page knows): without the check the beacon works.
        # key=value, as traitlets wants a dict on the command line: the value is read as text, and any text is true
        "--Voila.tornado_settings=disable_check_xsrf=True",
    ]
    if settings.pool_size > 0:
        argv += [
            "--VoilaConfiguration.preheat_kernel=True",
            f"--VoilaConfiguration.default_pool_size={settings.pool_size}",
            # a pool for the first page only: every other notebook is on the deny list (a pattern it matches). Voila
            # matches it against the absolute path when it fills the pools, and the served name on a request
            f"--VoilaKernelManager.preheat_denylist=^(?!(.*/)?{re.escape(FIRST_PAGE)}$)",
            f"--VoilaKernelManager.fill_delay={settings.fill_delay_s}",
        ]
    if token:
        argv.append(f"--Voila.token={token}")
    env = dict(os.environ)
    env["JUPYTER_PATH"] = os.pathsep.join(p for p in (str(TEMPLATES_ROOT), env.get("JUPYTER_PATH", "")) if p)
    env.pop("DAK_HEADLESS", None)  # the pages are live
    return argv, env


#: what the command line says when the app is served beyond this machine
SHARED_NOTICE = (
    "Anyone who has this URL (with its token) can open the app's pages, upload files to them (photographs, "
    "CSV and JSON, within the limits dak measure and dak fit keep) and run the pages' own code on them on this "
    "machine. They cannot run code of their own: Voila runs only the pages' notebooks and takes no code from "
    "the browser. Share it with your class only, and stop the server (Ctrl-C) after the lesson."
)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m dak.app [--port N] [--ip ADDRESS] [--token T] [--class-size N | --pool N] [--max-kernels N]``:
    serve the app until Ctrl-C, on this machine only unless ``--ip`` says otherwise."""
    defaults = ServeSettings()
    parser = argparse.ArgumentParser(prog="python -m dak.app", description=main.__doc__)
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"port (default {DEFAULT_PORT})")
    parser.add_argument(
        "--ip",
        default=LOOPBACK,
        help=f"address to listen on (default {LOOPBACK}, this machine only); 0.0.0.0 or a host name serves a "
        "lab's network and then needs a token",
    )
    parser.add_argument(
        "--token", help="the token the URL carries when served to a network (default: a new random one)"
    )
    parser.add_argument(
        "--max-kernels",
        type=int,
        help=f"the most kernels at once, pre-started ones included (default {defaults.max_kernels}, about {KERNEL_MB} MB each)",
    )
    sizing = parser.add_mutually_exclusive_group()
    sizing.add_argument(
        "--class-size",
        type=int,
        help="how many students will open the app together: a kernel that has run page 1 is kept ready for each, "
        f"and --max-kernels follows (twice the class, within {MEMORY_SHARE:.0%} of the free memory)",
    )
    sizing.add_argument(
        "--pool",
        type=int,
        default=defaults.pool_size,
        help=f"kernels kept ready for the first page (default {defaults.pool_size}; 0: none)",
    )
    parser.set_defaults(max_kernels=None)
    args = parser.parse_args(argv)
    if args.class_size is not None:
        try:
            sized = ServeSettings.for_class(args.class_size)
        except UsageError as error:
            print(f"dak app: error: {error}", file=sys.stderr)
            return 2
        args.pool = sized.pool_size
        args.max_kernels = sized.max_kernels if args.max_kernels is None else args.max_kernels
    args.max_kernels = defaults.max_kernels if args.max_kernels is None else args.max_kernels
    if missing := missing_checkout("the app (make app)"):
        print(f"dak app: error: {missing}", file=sys.stderr)
        return 2
    for option, value, low in (("--max-kernels", args.max_kernels, 1), ("--pool", args.pool, 0)):
        if value < low:
            print(f"dak app: error: {option} must be {low} or more, not {value}", file=sys.stderr)
            return 2
    if args.pool >= args.max_kernels:
        print(
            f"dak app: error: --pool {args.pool} leaves no kernel for a page under --max-kernels {args.max_kernels}",
            file=sys.stderr,
        )
        return 2
    settings = ServeSettings(pool_size=args.pool, max_kernels=args.max_kernels)
    shared = not is_loopback(args.ip)
    token = (args.token or secrets.token_urlsafe(24)) if shared else args.token
    command, env = voila_command(args.port, args.ip, token, settings)
    host = socket.gethostname() if args.ip in ("0.0.0.0", "::") else args.ip
    query = f"?token={token}" if token else ""
    print(f"dak app: http://{host}:{args.port}/{query} (the home page links the three pages); Ctrl-C stops it")
    if settings.pool_size:
        print(
            f"dak app: {settings.pool_size} kernel(s) are being made ready for page 1 (each runs the page once; "
            f"the server's log says 'is filled with {settings.pool_size}' when all are), at most "
            f"{settings.max_kernels} kernels run at once"
        )
    if shared:
        print(f"dak app: {SHARED_NOTICE}")
    sys.stdout.flush()
    os.execvpe(command[0], command, env)  # Voila in this process: Ctrl-C and signals reach it directly
    return 0  # not reached
