"""The web app (``make app``, :mod:`dak.app`): its pages' logic, then both pages in a real browser.

The browser tests start Voila (``dak.app.voila_command``) on a free local port, wait for it, and
drive headless Chromium (Debian's ``chromium``) with Playwright: page 1 moves the slider and asks
for a target opening, page 2 uploads files, downloads the model and uploads a broken file. Every
expected value is computed here from the API (``dak.fit``, ``dak.Gripper``) or from the command
line (``dak fit``). Screenshots go to ``reports/app_*.png`` (git-ignored).
"""

from __future__ import annotations

import datetime
import io
import time
from pathlib import Path

import numpy as np
import pytest
from servers import serve

import dak
from dak.app import FitPage, voila_command
from dak.cli import main as cli_main
from dak.gripper import Gripper
from dak.io.config import DATA_DIR, REPORTS_DIR

EXAMPLES = DATA_DIR / "examples"
ANGLES, GEOMETRY, MARKERS = EXAMPLES / "angles_long.csv", EXAMPLES / "geometry.json", EXAMPLES / "validation.csv"


def _upload(widget, path: Path) -> None:
    """What the browser sends when a file is chosen in a FileUpload."""
    widget.value = (
        {
            "name": path.name,
            "type": "text/csv",
            "size": path.stat().st_size,
            "content": memoryview(path.read_bytes()),
            "last_modified": datetime.datetime(2026, 1, 1, tzinfo=datetime.UTC),
        },
    )


def _misspelt(folder: Path) -> Path:
    path = folder / "misspelt.csv"
    path.write_text(ANGLES.read_text().replace("phi_deg", "phi_dge", 1))
    return path


def _cli_error(args: list[str], cwd: Path, capsys, monkeypatch) -> str:
    monkeypatch.chdir(cwd)
    capsys.readouterr()
    assert cli_main(args) == 2
    return capsys.readouterr().err.strip()


def _cli_model(tmp_path: Path, order: str = "2") -> bytes:
    out = tmp_path / f"cli_model_{order}.json"
    assert cli_main(["fit", str(ANGLES), "--geometry", str(GEOMETRY), "--order", order, "-o", str(out)]) == 0
    return out.read_bytes()


# --- page 2's logic, without a browser --------------------------------------------------------------


@pytest.mark.parametrize("order", ["2", "auto"])
def test_the_download_is_dak_fits_model_file_byte_for_byte(tmp_path, order):
    page = FitPage()
    page.order.value = order
    _upload(page.angles_upload, ANGLES)
    _upload(page.geometry_upload, GEOMETRY)
    assert page.model_text.encode() == _cli_model(tmp_path, order)
    assert "dak-error" not in page.message.value and "download MODEL.json" in page.download.value


def test_a_misspelt_column_shows_the_command_lines_line_and_the_page_recovers(tmp_path, capsys, monkeypatch):
    page = FitPage()
    _upload(page.geometry_upload, GEOMETRY)
    _upload(page.angles_upload, _misspelt(tmp_path))
    expected = _cli_error(
        ["fit", "misspelt.csv", "--geometry", str(GEOMETRY), "-o", "m.json"], tmp_path, capsys, monkeypatch
    )
    assert expected.startswith("dak fit: error: misspelt.csv") and "phi_deg" in expected
    assert page.message.value == f"<span class='dak-error'>{expected.replace(chr(39), '&#x27;')}</span>"
    assert page.model is None and page.download.value == "" and page.shape.children == ()
    _upload(page.angles_upload, ANGLES)  # the page keeps working
    assert page.model is not None and "dak-error" not in page.message.value


def test_bad_markers_show_the_line_of_dak_report(tmp_path, capsys, monkeypatch):
    bad = tmp_path / "markers.csv"
    bad.write_text(MARKERS.read_text().replace("x_mm", "x_nm", 1))
    page = FitPage()
    _upload(page.angles_upload, ANGLES)
    _upload(page.geometry_upload, GEOMETRY)
    _upload(page.validation_upload, bad)
    args = ["report", "--angles", str(ANGLES), "--geometry", str(GEOMETRY), "--validation", "markers.csv"]
    expected = _cli_error(args, tmp_path, capsys, monkeypatch)
    assert expected.startswith("dak report: error: markers.csv")
    assert expected.replace("'", "&#x27;") in page.message.value


def test_markers_add_the_validation_table_and_the_coefficients_are_the_fits(model_m2):
    page = FitPage()
    _upload(page.angles_upload, ANGLES)
    _upload(page.geometry_upload, GEOMETRY)
    _upload(page.validation_upload, MARKERS)
    model = dak.fit(dak.load_angles(ANGLES), geometry=dak.load_geometry(GEOMETRY))
    for b in model.coefficient_array.ravel():
        assert f">{b:.6g}<" in page.coefficients.value
    assert "MAE_x" in page.validation.value and page.fits_image.value[:4] == b"\x89PNG"
    assert len(page.shape.children) == 1


def test_an_unexpected_failure_is_one_line_too(monkeypatch):
    import dak.workflows.fitting

    def broken(*args, **kwargs):
        raise RuntimeError("something no check foresaw")

    monkeypatch.setattr(dak.workflows.fitting, "fit_files", broken)
    page = FitPage()
    _upload(page.angles_upload, ANGLES)
    _upload(page.geometry_upload, GEOMETRY)
    assert (
        page.message.value == "<span class='dak-error'>dak fit: error: RuntimeError: something no check foresaw</span>"
    )
    assert page.model is None


def test_uploads_are_fitted_in_memory_and_nothing_is_written(tmp_path, monkeypatch):
    import tempfile

    work, scratch = tmp_path / "cwd", tmp_path / "scratch"
    work.mkdir()
    scratch.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))  # where a temporary file would go
    page = FitPage()
    for widget, path in (
        (page.angles_upload, ANGLES),
        (page.geometry_upload, GEOMETRY),
        (page.validation_upload, MARKERS),
    ):
        _upload(widget, path)
    _upload(page.angles_upload, _misspelt(tmp_path))
    assert list(work.iterdir()) == [] and list(scratch.iterdir()) == []


# --- both pages in Chromium, served by Voila -----------------------------------------------------------


@pytest.fixture(scope="module")
def voila(tmp_path_factory):
    """Voila serving the app on a free port; fails with the server's log if it does not come up."""
    log_path = tmp_path_factory.mktemp("voila") / "voila.log"
    env = voila_command(0)[1]  # the environment is the same for every port
    with serve(lambda port: voila_command(port)[0], log_path, "/", env=env, name="Voila") as url:
        yield url, log_path


@pytest.fixture
def page(browser, voila):
    """A new page that records JavaScript errors and every request beyond 127.0.0.1."""
    url, log_path = voila
    page = browser.new_page(viewport={"width": 1280, "height": 1000}, accept_downloads=True)
    problems: list[str] = []
    page.on("pageerror", lambda exc: problems.append(f"JavaScript error: {exc}"))
    page.on("console", lambda msg: problems.append(f"console error: {msg.text}") if msg.type == "error" else None)
    local = ("http://127.0.0.1", "ws://127.0.0.1", "data:", "blob:", "about:")
    page.on("request", lambda r: None if r.url.startswith(local) else problems.append(f"network request: {r.url}"))
    page.problems = problems
    page.base_url = url
    page.server_log = log_path
    yield page
    page.close()


def _open(page, name: str, selector: str) -> None:
    page.goto(f"{page.base_url}/voila/render/{name}", wait_until="load")
    try:
        page.wait_for_selector(selector, timeout=120_000)  # the kernel ran the notebook and the widgets rendered
    except Exception:
        pytest.fail(f"{name}: {selector} never appeared\n{page.server_log.read_text()[-4000:]}\n{page.problems}")


def _pixels(locator) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(locator.screenshot())).convert("RGB"), dtype=np.int16)


def _wait_for_change(locator, before: np.ndarray, timeout_s: float = 15) -> np.ndarray:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        now = _pixels(locator)
        if now.shape != before.shape or np.abs(now - before).sum() > 0:
            return now
        time.sleep(0.2)
    pytest.fail("the figure's pixels did not change")


def _choose(page, which: str, path) -> None:
    """Click an upload button and choose ``path`` in the file chooser it opens (ipywidgets' input is not in the page)."""
    with page.expect_file_chooser() as chooser:
        page.locator(f".dak-upload-{which}").click()
    chooser.value.set_files(str(path))


def _set_pressure(page, p: float) -> None:
    readout = page.locator(".dak-pressure .widget-readout")
    readout.click()
    page.keyboard.press("Control+A")
    page.keyboard.type(f"{p:g}")
    page.keyboard.press("Enter")
    page.wait_for_function(
        f"() => document.querySelector('.dak-readout') && document.querySelector('.dak-readout').innerText.includes('P = {p:.2f} bar')",
        timeout=30_000,
    )


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_page_1_slider_readout_and_target_opening(page, model_m2):
    gripper = Gripper(model_m2)
    _open(page, "paper-finger.ipynb", ".dak-pressure")
    figure = page.locator(".dak-figure")
    before = _pixels(figure)
    for p in (0.3, 1.1):
        _set_pressure(page, p)
        phi = page.locator(".dak-readout .dak-phi").all_inner_texts()
        assert len(phi) == model_m2.n_chambers and phi[-1] == f"{model_m2.angles(p)[-1]:.2f}", p
        opening = page.locator(".dak-readout .dak-opening").inner_text()
        assert opening == f"{float(gripper.opening(p).tip_gap_mm):.2f}", p
        before = _wait_for_change(figure, before)
    page.get_by_text("95% band").click()  # a toggle redraws too
    before = _wait_for_change(figure, before)
    target = page.locator(".dak-target input")
    target.fill("40")
    target.press("Enter")
    expected = f"{gripper.pressure_for_opening(40.0):.4f}"
    page.wait_for_function(
        f"() => (document.querySelector('.dak-target-pressure') || {{}}).innerText === '{expected}'", timeout=30_000
    )
    REPORTS_DIR.mkdir(exist_ok=True)
    page.screenshot(path=str(REPORTS_DIR / "app_paper_finger.png"), full_page=True)
    assert page.problems == []


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_page_2_upload_fit_download_and_a_broken_file(page, tmp_path, capsys, monkeypatch):
    _open(page, "your-finger.ipynb", ".dak-upload-angles")
    _choose(page, "angles", str(ANGLES))
    _choose(page, "geometry", str(GEOMETRY))
    page.wait_for_selector(".dak-coefficients table", timeout=60_000)
    model = dak.fit(dak.load_angles(ANGLES), geometry=dak.load_geometry(GEOMETRY))
    for k in range(model.coefficient_array.shape[1]):
        shown = page.locator(f".dak-coefficients .dak-b{k}").all_inner_texts()
        assert shown == [f"{b:.6g}" for b in model.coefficient_array[:, k]], k
    page.wait_for_selector(".dak-shape .dak-figure", timeout=60_000)
    with page.expect_download() as download:
        page.locator(".dak-download a").click()
    assert Path(download.value.path()).read_bytes() == _cli_model(tmp_path)
    REPORTS_DIR.mkdir(exist_ok=True)
    page.screenshot(path=str(REPORTS_DIR / "app_your_finger.png"), full_page=True)

    _choose(page, "angles", str(_misspelt(tmp_path)))
    page.wait_for_selector(".dak-message .dak-error", timeout=60_000)
    expected = _cli_error(
        ["fit", "misspelt.csv", "--geometry", str(GEOMETRY), "-o", "m.json"], tmp_path, capsys, monkeypatch
    )
    assert page.locator(".dak-message").inner_text().strip() == expected
    assert page.locator(".dak-coefficients table").count() == 0  # no stale result beside the error

    _choose(page, "angles", ANGLES)  # and the page keeps working
    page.wait_for_selector(".dak-message .dak-error", state="detached", timeout=60_000)
    page.wait_for_selector(".dak-coefficients table", timeout=60_000)
    assert page.locator(".dak-message").inner_text().startswith("Fitted 5 angles")
    assert page.problems == []
