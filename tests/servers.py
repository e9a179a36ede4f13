"""Local servers for the browser tests (started on a free port, waited for, always stopped), and what a report page
in the browser is checked for."""

from __future__ import annotations

import contextlib
import socket
import subprocess
import time
import urllib.request
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def serve(
    command: Callable[[int], Sequence[str]],
    log_path: Path,
    ready_path: str = "/",
    env: dict[str, str] | None = None,
    cwd: Path | None = None,
    name: str = "the server",
    timeout_s: float = 90,
) -> Iterator[str]:
    """Run ``command(port)`` until the block ends; yield its URL once ``ready_path`` answers 200.

    Fails the test with the end of the server's log if it exits or does not answer within ``timeout_s``;
    the server is terminated (killed after 15 s) however the block ends.
    """
    port = free_port()
    with open(log_path, "w") as log:
        server = subprocess.Popen(list(command(port)), stdout=log, stderr=subprocess.STDOUT, env=env, cwd=cwd)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                with urllib.request.urlopen(url + ready_path, timeout=2) as response:
                    if response.status == 200:
                        break
            except OSError:
                pass
            if server.poll() is not None or time.monotonic() > deadline:
                pytest.fail(f"{name} did not start on {url}:\n{log_path.read_text()[-4000:]}")
            time.sleep(0.2)
        yield url
    finally:
        server.terminate()
        try:
            server.wait(timeout=15)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()


def visit(browser, url: str):
    page = browser.new_page(viewport={"width": 1200, "height": 900})
    problems: list[str] = []
    page.on("pageerror", lambda exc: problems.append(f"JavaScript error: {exc}"))
    page.on("console", lambda msg: problems.append(f"console {msg.type}: {msg.text}") if msg.type == "error" else None)
    page.on("requestfailed", lambda req: problems.append(f"request failed: {req.url} ({req.failure})"))
    page.on("response", lambda r: problems.append(f"HTTP {r.status}: {r.url}") if r.status >= 400 else None)
    page.goto(url, wait_until="load")
    # let MathJax finish typesetting (its queue), where a page uses it
    page.wait_for_function(
        "() => !window.MathJax || !MathJax.Hub || (MathJax.Hub.queue.pending === 0 && !MathJax.Hub.queue.running)",
        timeout=30_000,
    )
    return page, problems


@contextlib.contextmanager
def serve_folder(folder: Path) -> Iterator[str]:
    """``folder`` served over HTTP on the loopback interface until the block ends; yields its URL."""
    import functools
    import http.server
    import threading

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    handler = functools.partial(Quiet, directory=str(folder))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


def check_page(page, problems: list[str], folder: Path, root_url: str) -> list[str]:
    broken_images = page.evaluate(
        "() => Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src.slice(0, 80))"
    )
    problems += [f"broken image: {src}" for src in broken_images]
    if "IPython.core.display" in page.evaluate("() => document.body.innerText"):
        problems.append("an output shown as its text form (<IPython.core.display...>), not as what it is")
    for href in page.evaluate("() => Array.from(document.querySelectorAll('a[href]')).map(a => a.href)"):
        if not href.startswith(root_url):
            continue  # external links (the paper's DOI) are not followed offline
        target = folder / unquote(urlparse(href).path).lstrip("/")
        if not target.exists():
            problems.append(f"broken link: {href}")
    return problems
