"""A local server for a browser test: started on a free port, waited for, always stopped."""

from __future__ import annotations

import contextlib
import socket
import subprocess
import time
import urllib.request
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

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
