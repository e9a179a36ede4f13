"""The documentation site: ``make docs``'s build (warnings are errors), its pages, and two of them in Chromium.

The site is built here from the notebooks this test run executed (``built_report``), into a temporary
folder, with the options of ``make docs``; then the home page and an API page are opened in headless
Chromium over HTTP on the loopback interface. Any request beyond it, a JavaScript error, a failed
request or a broken image fails.
"""

from __future__ import annotations

import functools
import http.server
import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

import dak
from dak.io.config import ROOT

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def site(built_report, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("docs") / "html"
    env = dict(os.environ, DAK_EXECUTED_NOTEBOOKS=str(built_report / "notebooks"))
    command = [sys.executable, "-m", "sphinx", "-E", "-W", "--keep-going", "-q", "-b", "html", "docs", str(out)]
    result = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-4000:]
    assert "WARNING" not in result.stderr and "ERROR" not in result.stderr, result.stderr[-4000:]
    return out


@pytest.mark.xdist_group("report")
def test_every_public_name_and_every_subpackage_has_a_page(site):
    generated = site / "api" / "generated"
    for name in dak.SUBPACKAGES:
        assert (generated / f"dak.{name}.html").exists(), name
    for name in dak.__all__ + list(dak.LAZY):
        home = getattr(dak, name).__module__
        assert f'id="{home}.{name}"' in (generated / f"{home}.html").read_text(), name


@pytest.mark.xdist_group("report")
def test_the_cli_page_is_what_help_prints(site):
    import html
    import re

    from cli_run import run

    from dak.cli import _parser

    page = html.unescape((site / "cli.html").read_text())
    commands = sorted(_parser()._subparsers._group_actions[0].choices)  # every command the program has
    assert {"fit", "shape", "detect", "measure", "outline", "calibrate-camera", "export", "report"} <= set(commands)
    for command in commands:
        assert f'id="dak-{command}"' in page, command
        printed = run(command, "--help").stdout  # what a user's terminal shows
        for option in sorted(set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", printed))):
            assert option in page, (command, option)


@pytest.mark.xdist_group("report")
def test_every_executed_notebook_is_shown_with_its_figures(site, built_report):
    for path in sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb")):
        page = site / "notebooks" / f"{path.stem}.html"
        assert page.exists(), path.name
    assert (site / "notebooks" / "07-gripper.html").read_text().count("<img") >= 2


@pytest.fixture(scope="module")
def served_site(site):
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(Quiet, directory=str(site)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    server.server_close()


@pytest.mark.xdist_group("report")
@pytest.mark.parametrize(
    ("path", "text"),
    [("index.html", "Where to start"), ("api/generated/dak.core.model.html", "DAKModel")],
)
def test_the_home_page_and_an_api_page_load_cleanly_offline(browser, served_site, path, text):
    page = browser.new_page(viewport={"width": 1200, "height": 900})
    problems: list[str] = []
    page.on("pageerror", lambda exc: problems.append(f"JavaScript error: {exc}"))
    page.on("console", lambda msg: problems.append(f"console error: {msg.text}") if msg.type == "error" else None)
    page.on("requestfailed", lambda req: problems.append(f"request failed: {req.url}"))
    page.on("request", lambda req: None if req.url.startswith(served_site) else problems.append(f"outside: {req.url}"))
    page.goto(f"{served_site}/{path}", wait_until="networkidle")
    broken = page.evaluate("() => Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0)).length")
    assert broken == 0 and problems == [], problems
    assert text in page.inner_text("main")
    page.close()
