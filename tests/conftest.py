"""Shared fixtures: the paper's data, the fitted models, and one report built for the whole test run.

The notebook sequence is executed once per test run (``built_report``), even under pytest-xdist:
the first worker that needs it builds it into a folder shared by all workers, under a file lock,
and the notebook, figure, browser and prose tests all read that one build.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from filelock import FileLock

import dak


@pytest.fixture(scope="session")
def geometry():
    return dak.paper.geometry()


@pytest.fixture(scope="session")
def angles():
    return dak.paper.angles()


@pytest.fixture(scope="session")
def validation():
    return dak.paper.validation()


@pytest.fixture(scope="session")
def models(angles, geometry):
    """The paper's M1 and M2, fitted once for the session."""
    return dak.fit_models(angles, geometry)


@pytest.fixture(scope="session")
def model_m2(models):
    return models["M2"]


@pytest.fixture(scope="session")
def table3(models):
    return dak.coefficient_table(models)


@pytest.fixture(scope="session")
def shared_tmp(tmp_path_factory, worker_id) -> Path:
    """A temporary folder that every xdist worker of this run sees (the session's own without xdist)."""
    base = tmp_path_factory.getbasetemp()
    return base if worker_id == "master" else base.parent


def build_once(folder: Path, **kwargs) -> Path:
    """Build the report into ``folder`` unless a worker already did (``index.html`` is written last)."""
    from dak.workflows.reporting import build

    with FileLock(str(folder) + ".lock"):
        if not (folder / "index.html").exists():
            build(folder, log=lambda *_: None, jobs=2, **kwargs)
    return folder


@pytest.fixture(scope="session")
def built_report(shared_tmp) -> Path:
    """The paper's full report (every notebook executed), built once for the run."""
    return build_once(shared_tmp / "paper_report")


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMIUM_ARGS = [  # as the machine's notes advise: no background connections to a closed network
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


@pytest.fixture(scope="module")
def browser():
    """Headless Chromium (Debian's ``chromium``) driven by Playwright; skipped without it, except under CI."""
    if CHROMIUM is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed (apt-get install chromium); .ci/run installs it")
        pytest.skip("chromium is not installed (apt-get install chromium)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)
        yield browser
        browser.close()


def pytest_collection_modifyitems(items):
    """Start the long builds first, so that the short tests fill the workers' time around them."""
    first = ("report", "cli_report")  # the two full builds, one per worker, at once

    def rank(item) -> int:
        marker = item.get_closest_marker("xdist_group")
        name = (marker.args or [marker.kwargs.get("name")])[0] if marker else None
        return first.index(name) if name in first else len(first)

    items.sort(key=rank)
