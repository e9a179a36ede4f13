"""Notebook 08 in JupyterLab, as a new user runs it: the live explorer shows exactly one figure.

JupyterLab is started on a free local port in a temporary folder (its settings, workspaces and
runtime files there too, and no update or news checks), with a copy of notebook 08 whose
``reports_dir`` points into that folder. Chromium opens it, runs every cell from the Run menu and
waits for the last output. The cell that builds the explorer must show nothing: the inline backend
used to draw its figure there, as an empty set of axes above the widget. The widget's cell must
show one image, the live figure.
"""

from __future__ import annotations

import json
import os
import sys

import pytest
from servers import serve

from dak.io.config import NOTEBOOKS_DIR, REPORTS_DIR

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("lab")]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    root = tmp_path_factory.mktemp("lab")
    nb = json.loads((NOTEBOOKS_DIR / "08-explorer.ipynb").read_text())
    for cell in nb["cells"]:
        if "parameters" in cell["metadata"].get("tags", []):
            cell["source"] = [line for line in cell["source"] if not line.startswith("reports_dir")]
            cell["source"].append(f"\nreports_dir = {str(root / 'reports')!r}\n")
    (root / "08-explorer.ipynb").write_text(json.dumps(nb))
    env = dict(os.environ)
    env.pop("DAK_HEADLESS", None)
    for name, sub in (
        ("JUPYTER_CONFIG_DIR", "config"),
        ("JUPYTER_RUNTIME_DIR", "runtime"),
        ("JUPYTERLAB_SETTINGS_DIR", "settings"),
        ("JUPYTERLAB_WORKSPACES_DIR", "workspaces"),
    ):
        env[name] = str(root / sub)

    def command(port: int) -> list[str]:
        return [
            sys.executable,
            "-m",
            "jupyterlab",
            "--no-browser",
            f"--port={port}",
            "--ServerApp.ip=127.0.0.1",
            "--IdentityProvider.token=",
            "--ServerApp.password=",
            f"--ServerApp.root_dir={root}",
            "--allow-root",
            "--LabApp.news_url=None",
            "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
            "--LabApp.expose_app_in_browser=True",  # window.jupyterapp: run the cells by command, not by menu clicks
        ]

    log_path = root / "lab.log"
    with serve(command, log_path, "/api", env=env, cwd=root, name="JupyterLab") as url:
        yield url, log_path


def test_notebook_08_in_jupyterlab_shows_exactly_one_figure_for_the_live_explorer(browser, lab):
    url, log_path = lab
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    try:
        page.goto(f"{url}/lab/tree/08-explorer.ipynb", wait_until="load")
        page.wait_for_selector(".jp-Notebook .jp-CodeCell", timeout=90_000)
        page.wait_for_function("() => window.jupyterapp && window.jupyterapp.shell.currentWidget", timeout=90_000)
        # what Run > Run All Cells does, once the notebook's kernel is ready
        page.evaluate(
            "async () => { const app = window.jupyterapp; await app.shell.currentWidget.sessionContext.ready;"
            " await app.commands.execute('notebook:run-all-cells'); }"
        )
        cells = page.locator(".jp-Notebook .jp-CodeCell")
        last = cells.nth(cells.count() - 1)
        try:
            last.locator(".jp-OutputArea img").wait_for(timeout=150_000)  # the GIF: every cell has run
        except Exception:
            page.screenshot(path=str(REPORTS_DIR / "lab_explorer_timeout.png"))
            pytest.fail(f"notebook 08 did not finish in JupyterLab\n{log_path.read_text()[-3000:]}")
        page.locator(".dak-figure").first.wait_for(timeout=30_000)
        shown = page.evaluate(
            "() => Array.from(document.querySelectorAll('.jp-Notebook .jp-CodeCell')).map(c => "
            "[c.querySelector('.jp-InputArea').textContent, c.querySelectorAll('.jp-OutputArea img').length])"
        )
        builds = [i for i, (source, _) in enumerate(shown) if "explorer = Explorer(" in source]
        live = [i for i, (source, _) in enumerate(shown) if "explorer.widget()" in source]
        assert len(builds) == 1 and len(live) == 1 and builds[0] < live[0], [s for s, _ in shown]
        images = [n for _, n in shown]
        assert sum(images[: live[0]]) == 0, f"a figure is shown before the live explorer (the empty axes): {images}"
        assert images[live[0]] == 1, f"the live explorer's cell shows {images[live[0]]} images"
        live_cell = cells.nth(live[0])
        assert live_cell.locator(".dak-figure").count() == 1
        REPORTS_DIR.mkdir(exist_ok=True)
        live_cell.screenshot(path=str(REPORTS_DIR / "lab_explorer.png"))
        assert errors == []
    finally:
        page.close()
