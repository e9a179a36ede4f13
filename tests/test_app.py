"""The web app (``make app``, :mod:`dak.app`): its pages' logic, then the home page and the pages in a real browser.

The browser tests start Voila (``dak.app.voila_command``) on a free local port, wait for it, and
drive headless Chromium (Debian's ``chromium``) with Playwright: the home page's cards each open
their page; page 1 moves the slider and asks for a target opening; page 2 uploads files, downloads
the model and uploads a broken file; page 3 uploads the example photographs, moves a marker by a
click and downloads the markers. Every expected value is computed here from the API (``dak.fit``,
``dak.Gripper``) or from the command line (``dak fit``, ``dak measure``). Screenshots go to
``reports/app_*.png`` (git-ignored).
"""

from __future__ import annotations

import datetime
import html
import io
import re
import time
from pathlib import Path

import numpy as np
import pytest
from servers import serve

import dak
from dak.app import FitPage, voila_command
from dak.app.kernels import culled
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


def test_a_sweeps_angles_fit_both_branches_on_page_2(tmp_path):
    from dak.examples.sweep import sweep_angles

    angles = tmp_path / "sweep_angles.csv"
    sweep_angles().to_csv(angles, index=False)
    page = FitPage()
    _upload(page.angles_upload, angles)
    _upload(page.geometry_upload, GEOMETRY)
    assert page.model.branches == ("inflate", "deflate")
    assert cli_main(["fit", str(angles), "--geometry", str(GEOMETRY), "-o", str(tmp_path / "m.json")]) == 0
    assert page.model_text == (tmp_path / "m.json").read_text()
    assert "<h4>inflate branch</h4>" in page.coefficients.value and "<h4>deflate branch</h4>" in page.coefficients.value
    assert "branch by branch" in page.message.value and "branch toggle" in page.message.value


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
    monkeypatch.delenv("DAK_DEBUG", raising=False)
    page = FitPage()
    _upload(page.angles_upload, ANGLES)
    _upload(page.geometry_upload, GEOMETRY)
    assert page.message.value.startswith(
        "<pre class='dak-error'>dak fit: error: RuntimeError: something no check foresaw"
    )
    assert "DAK_DEBUG=1" in page.message.value and "Traceback" not in page.message.value
    assert page.model is None
    monkeypatch.setenv("DAK_DEBUG", "1")  # a bug report: the traceback after the line
    page = FitPage()
    _upload(page.angles_upload, ANGLES)
    _upload(page.geometry_upload, GEOMETRY)
    assert "Traceback (most recent call last)" in page.message.value and "in broken" in page.message.value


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


def _set_pressure(page, p: float, scope: str = ".dak-finger-paper") -> None:
    readout = page.locator(f"{scope} .dak-pressure .widget-readout")
    readout.click()
    page.keyboard.press("Control+A")
    page.keyboard.type(f"{p:g}")
    page.keyboard.press("Enter")
    page.wait_for_function(
        f"() => document.querySelector('{scope} .dak-readout') && "
        f"document.querySelector('{scope} .dak-readout').innerText.includes('P = {p:.2f} bar')",
        timeout=30_000,
    )


def _aim(page, scope: str, width_mm: float, expected: str) -> None:
    """Type a target opening into the explorer in ``scope`` and wait for the pressure it answers."""
    target = page.locator(f"{scope} .dak-target input")
    target.fill(f"{width_mm:g}")
    target.press("Enter")
    page.wait_for_function(
        f"() => (document.querySelector('{scope} .dak-target-pressure') || {{}}).innerText === '{expected}'",
        timeout=30_000,
    )


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_page_1_slider_readout_and_target_opening(page, model_m2):
    gripper = Gripper(model_m2)
    _open(page, "paper-finger.ipynb", ".dak-finger-paper .dak-pressure")
    figure = page.locator(".dak-finger-paper .dak-figure")
    before = _pixels(figure)
    for p in (0.3, 1.1):
        _set_pressure(page, p)
        phi = page.locator(".dak-finger-paper .dak-readout .dak-phi").all_inner_texts()
        assert len(phi) == model_m2.n_chambers and phi[-1] == f"{model_m2.angles(p)[-1]:.2f}", p
        opening = page.locator(".dak-finger-paper .dak-readout .dak-opening").inner_text()
        assert opening == f"{float(gripper.opening(p).tip_gap_mm):.2f}", p
        before = _wait_for_change(figure, before)
    page.locator(".dak-finger-paper").get_by_text("95% band").click()  # a toggle redraws too
    before = _wait_for_change(figure, before)
    _aim(page, ".dak-finger-paper", 40.0, f"{gripper.pressure_for_opening(40.0):.4f}")
    REPORTS_DIR.mkdir(exist_ok=True)
    page.screenshot(path=str(REPORTS_DIR / "app_paper_finger.png"), full_page=True)
    assert page.problems == []


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_page_1_branch_toggle_of_a_filmed_finger(page):
    from dak.workflows.exploring import sweep_explorer

    explorer = sweep_explorer()
    model, gripper = explorer.model, explorer.gripper
    _open(page, "paper-finger.ipynb", ".dak-finger-paper .dak-pressure")
    page.get_by_text("a filmed sweep: two branches (synthetic)").click()
    page.wait_for_selector(".dak-finger-sweep .dak-branch", state="visible", timeout=30_000)
    _set_pressure(page, 0.5, ".dak-finger-sweep")
    figure = page.locator(".dak-finger-sweep .dak-figure")
    before = _pixels(figure)
    for branch in ("deflate", "inflate"):
        page.locator(".dak-finger-sweep .dak-branch").get_by_text(branch, exact=True).click()
        expected = f"{model.angles(0.5, branch=branch)[-1]:.2f}"
        page.wait_for_function(
            "() => { const c = document.querySelectorAll('.dak-finger-sweep .dak-readout .dak-phi');"
            f" return c.length && c[c.length - 1].innerText === '{expected}'; }}",
            timeout=30_000,
        )
        before = _wait_for_change(figure, before)
    page.locator(".dak-finger-sweep .dak-branch").get_by_text("deflate", exact=True).click()
    _aim(page, ".dak-finger-sweep", 40.0, f"{gripper.pressure_for_opening(40.0, branch='deflate'):.4f}")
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


# --- page 3: measure your photographs (its logic; the browser test is below) ------------------------------------
PHOTOS = EXAMPLES / "photos"


def _upload_many(widget, paths) -> None:
    widget.value = tuple(
        {
            "name": p.name,
            "type": "application/octet-stream",
            "size": p.stat().st_size,
            "content": memoryview(p.read_bytes()),
            "last_modified": datetime.datetime(2026, 1, 1, tzinfo=datetime.UTC),
        }
        for p in paths
    )


def _cli_measure(
    tmp_path: Path, images: Path, *extra: str, frame: Path = PHOTOS / "FRAME_checkerboard.json"
) -> tuple[bytes, bytes]:
    """``markers.csv`` and ``angles.csv`` as ``dak measure IMAGES.csv --geometry --frame [extra]`` writes them."""
    out = tmp_path / "cli"
    out.mkdir(exist_ok=True)
    args = ["measure", str(images), "--geometry", str(GEOMETRY), "--frame", str(frame)]
    args += ["-o", str(out / "markers.csv"), "--angles-out", str(out / "angles.csv"), *extra]
    assert cli_main(args) == 0
    return (out / "markers.csv").read_bytes(), (out / "angles.csv").read_bytes()


@pytest.fixture
def two_photos(tmp_path):
    """Two of the example photographs, with an IMAGES.csv of their typed pressures for the command line."""
    names = ["synthetic_16kPa.jpg", "synthetic_80kPa.jpg"]
    for name in names:
        (tmp_path / name).write_bytes((PHOTOS / name).read_bytes())
    (tmp_path / "IMAGES.csv").write_text("image,pressure_bar\nsynthetic_16kPa.jpg,0.16\nsynthetic_80kPa.jpg,0.8\n")
    return [tmp_path / n for n in names]


def _measure_page(photos, pressures: str = "0.16, 0.8", frame: Path = PHOTOS / "FRAME_checkerboard.json"):
    from dak.app import MeasurePage

    page = MeasurePage()
    _upload_many(page.photos_upload, photos)
    page.pressures.value = pressures
    _upload(page.geometry_upload, GEOMETRY)
    _upload(page.frame_upload, frame)
    return page


def test_page_3_downloads_what_dak_measure_writes_and_a_click_moves_a_marker(tmp_path, two_photos):
    page = _measure_page(two_photos)
    assert page.message.value == "Measured 2 of 2 photographs." and set(page.outputs) == {"markers.csv", "angles.csv"}
    markers, angles = _cli_measure(tmp_path, tmp_path / "IMAGES.csv")
    assert page.outputs["markers.csv"] == markers and page.outputs["angles.csv"] == angles
    shot = page.shots["synthetic_80kPa.jpg"]
    others = {name: s for name, s in page.shots.items() if name != "synthetic_80kPa.jpg"}
    u, v = shot.centres_px[shot.marker_names.index("A3")]
    page.place("synthetic_80kPa.jpg", "A3", u + 1.5, v - 1.0)
    assert page.message.value == "Measured 2 of 2 photographs." and "POINTS.csv" in page.outputs
    assert others and all(page.shots[name] is s for name, s in others.items())  # only the clicked one measured again
    moved = page.shots["synthetic_80kPa.jpg"]
    assert moved.clicked and np.allclose(moved.centres_px[moved.marker_names.index("A3")], (u + 1.5, v - 1.0))
    (tmp_path / "POINTS.csv").write_bytes(page.outputs["POINTS.csv"])
    markers, angles = _cli_measure(tmp_path, tmp_path / "IMAGES.csv", "--points", str(tmp_path / "POINTS.csv"))
    assert page.outputs["markers.csv"] == markers and page.outputs["angles.csv"] == angles
    assert "dak-download-points" in page.download.value


def test_page_3_a_hidden_marker_is_added_by_a_click(tmp_path, two_photos):
    """A bead painted over is not found, the photograph is refused with its line; one click puts it back."""
    from PIL import Image, ImageDraw

    page = _measure_page(two_photos)
    shot = page.shots["synthetic_80kPa.jpg"]
    u, v = shot.centres_px[shot.marker_names.index("A2")]
    with Image.open(two_photos[1]) as image:
        image = image.convert("RGB")
        background = image.getpixel((int(u), int(v) + 40))
        ImageDraw.Draw(image).ellipse((u - 25, v - 25, u + 25, v + 25), fill=background)
        image.save(two_photos[1], quality=95)
    page = _measure_page(two_photos)
    hidden = page.shots["synthetic_80kPa.jpg"]
    assert hidden.error and hidden.error.startswith("dak measure: error: synthetic_80kPa.jpg") and not page.outputs
    assert "Fix synthetic_80kPa.jpg" in page.message.value and page.choice.value == "synthetic_80kPa.jpg"
    page.place("synthetic_80kPa.jpg", "a missing marker", u, v)
    assert page.message.value == "Measured 2 of 2 photographs." and set(page.outputs) >= {"markers.csv", "POINTS.csv"}


def test_page_3_a_bad_upload_shows_the_line_of_dak_measure(tmp_path, two_photos, capsys, monkeypatch):
    broken = tmp_path / "FRAME.json"
    broken.write_text('{"reference": {"kind": "circle"}, "marker": {"diameter_mm": 2.0, "appearance": "dark"}}')
    page = _measure_page(two_photos, frame=broken)
    args = ["measure", "IMAGES.csv", "--geometry", str(GEOMETRY), "--frame", "FRAME.json", "-o", "m.csv"]
    expected = _cli_error(args, tmp_path, capsys, monkeypatch)
    assert expected.startswith("dak measure: error: FRAME.json")
    assert page.message.value == f"<span class='dak-error'>{expected.replace(chr(39), '&#x27;')}</span>"
    page.pressures.value = "0.16"  # one pressure for two photographs: the line says so, the page keeps working
    assert "1 pressures typed for 2 photographs" in page.message.value


def test_page_3_keeps_the_uploads_in_memory_and_writes_nothing(tmp_path, two_photos, monkeypatch):
    """The uploads are read as dak measure reads its files, from memory (NamedBytes): no file in the working
    folder, none in the temporary folder, before and after a click measures a photograph again."""
    import tempfile

    work, scratch = tmp_path / "cwd", tmp_path / "scratch"
    work.mkdir()
    scratch.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    page = _measure_page(two_photos)
    assert page.outputs and list(work.iterdir()) == [] and list(scratch.iterdir()) == []
    shot = page.shots["synthetic_80kPa.jpg"]
    u, v = shot.centres_px[shot.marker_names.index("A3")]
    page.place("synthetic_80kPa.jpg", "A3", u + 1.5, v - 1.0)  # a click: that photograph measured again
    assert "POINTS.csv" in page.outputs and list(work.iterdir()) == [] and list(scratch.iterdir()) == []
    page.refresh()  # the uploads measured again
    assert page.outputs and list(work.iterdir()) == [] and list(scratch.iterdir()) == []


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_the_home_page_is_the_apps_own_and_each_card_opens_its_page(page):
    page.goto(f"{page.base_url}/", wait_until="networkidle")
    cards = page.locator(".dak-card")
    assert cards.count() == 3 and "Select items to open" not in page.content()
    assert page.evaluate("() => Array.from(document.images).every(i => i.complete && i.naturalWidth > 0)")
    for card, selector in (
        ("paper-finger", ".dak-finger-paper .dak-pressure"),
        ("your-finger", ".dak-upload-angles"),
        ("measure-photographs", ".dak-upload-photos"),
    ):
        page.goto(f"{page.base_url}/", wait_until="networkidle")
        page.locator(f"#dak-card-{card}").click()
        page.wait_for_selector(selector, timeout=120_000)
    REPORTS_DIR.mkdir(exist_ok=True)
    page.goto(f"{page.base_url}/", wait_until="networkidle")
    page.screenshot(path=str(REPORTS_DIR / "app_home.png"), full_page=True)
    assert page.problems == []


def _page_3_uploads(page, folder: Path, frame: Path) -> None:
    """Page 3 opened in the browser, and the photographs of ``folder``, its IMAGES.csv, the geometry and ``frame``
    uploaded through its buttons."""
    _open(page, "measure-photographs.ipynb", ".dak-upload-photos")
    with page.expect_file_chooser() as chooser:
        page.locator(".dak-upload-photos").click()
    chooser.value.set_files([str(p) for p in sorted(folder.glob("*.jpg"))])
    _choose(page, "images", folder / "IMAGES.csv")
    _choose(page, "geometry", GEOMETRY)
    _choose(page, "frame", frame)


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_page_3_upload_click_a_marker_and_download_what_dak_measure_writes(page, tmp_path):
    _page_3_uploads(page, PHOTOS, PHOTOS / "FRAME_checkerboard.json")
    page.wait_for_selector(".dak-download-markers", timeout=120_000)
    page.locator(".dak-marker-choice select").select_option("A3")
    before = page.locator(".dak-centres-table tr:has(th:text-is('A3'))").inner_text().split()
    u, v = float(before[1]), float(before[2])
    image = page.locator(".dak-photo")
    size = image.evaluate("i => [i.naturalWidth, i.clientWidth]")
    scale = size[0] / size[1]  # shown pixels per CSS pixel
    shown = image.evaluate("i => i.naturalWidth")
    k = 1600 / shown  # photograph pixels per shown pixel (the examples are 1600 px wide)
    image.click(position={"x": ((u + 0.5) / k - 0.5 + 4) / scale, "y": ((v + 0.5) / k - 0.5) / scale})
    page.wait_for_selector(".dak-download-points", timeout=120_000)
    after = page.locator(".dak-centres-table tr:has(th:text-is('A3'))").inner_text().split()
    assert abs(float(after[1]) - (u + 4 * k)) < 2 * k and abs(float(after[2]) - v) < 2 * k
    downloads = {}
    for name in ("markers", "angles", "points"):
        with page.expect_download() as download:
            page.locator(f".dak-download-{name}").click()
        downloads[name] = Path(download.value.path()).read_bytes()
    (tmp_path / "POINTS.csv").write_bytes(downloads["points"])
    markers, angles = _cli_measure(tmp_path, PHOTOS / "IMAGES.csv", "--points", str(tmp_path / "POINTS.csv"))
    assert downloads["markers"] == markers and downloads["angles"] == angles
    REPORTS_DIR.mkdir(exist_ok=True)
    page.screenshot(path=str(REPORTS_DIR / "app_measure_photographs.png"), full_page=True)
    assert page.problems == []


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_page_3_a_click_on_a_finger_without_marks_is_its_base(page, tmp_path):
    """In the browser: the outline examples' FRAME.json describes no marks, so a click is the finger's base, and the
    downloads are what ``dak measure --markers outline --base U,V --appearance bright`` writes."""
    outline = EXAMPLES / "outline"
    _page_3_uploads(page, outline, outline / "FRAME.json")
    page.wait_for_selector(".dak-message:has-text('describes no marks')", timeout=120_000)
    image = page.locator(".dak-photo")
    natural, client = image.evaluate("i => [i.naturalWidth, i.clientWidth]")
    scale = natural / client  # shown pixels per CSS pixel; the examples are shown at their own size
    image.click(position={"x": (138 + 0.5 - 0.5) / scale, "y": (293 + 0.5 - 0.5) / scale})
    page.wait_for_selector(".dak-download-markers", timeout=120_000)
    text = page.locator(".dak-message").inner_text()
    (base,) = re.findall(r"from its base (\d+,\d+)", text)
    downloads = {}
    for name in ("markers", "angles"):
        with page.expect_download() as download:
            page.locator(f".dak-download-{name}").click()
        downloads[name] = Path(download.value.path()).read_bytes()
    by_outline = ("--markers", "outline", "--base", base, "--appearance", "bright")
    markers, angles = _cli_measure(tmp_path, outline / "IMAGES.csv", *by_outline, frame=outline / "FRAME.json")
    assert downloads["markers"] == markers and downloads["angles"] == angles
    assert page.problems == []


# --- serving a class: the kernels' settings and bound ------------------------------------------------------


def test_the_server_command_culls_left_kernels_keeps_a_pool_and_bounds_them():
    from dak.app.server import FIRST_PAGE, ServeSettings

    settings = ServeSettings()
    argv = voila_command(8866)[0]
    assert "--VoilaConfiguration.multi_kernel_manager_class=dak.app.kernels.AppKernelManager" in argv
    for option in (
        f"--AppKernelManager.max_kernels={settings.max_kernels}",
        f"--AppKernelManager.cull_idle_timeout={settings.cull_idle_timeout_s}",
        f"--AppKernelManager.cull_interval={settings.cull_interval_s}",
        "--AppKernelManager.cull_connected=False",  # a page that stays open keeps its kernel
        "--Voila.tornado_settings=disable_check_xsrf=True",  # so that a closed page's beacon shuts its kernel
        "--VoilaConfiguration.preheat_kernel=True",
        f"--VoilaKernelManager.fill_delay={settings.fill_delay_s}",
    ):
        assert option in argv
    assert f"--VoilaConfiguration.default_pool_size={settings.pool_size}" in argv
    (deny,) = [a.split("=", 1)[1] for a in argv if a.startswith("--VoilaKernelManager.preheat_denylist=")]
    from dak.app.server import APP_DIR

    pages = sorted(APP_DIR.glob("*.ipynb"))
    for name in (lambda p: p.name, str):  # as Voila matches it: the served name, and the path when it fills pools
        assert [p.name for p in pages if not re.match(deny, name(p))] == [FIRST_PAGE] and len(pages) == 3
    assert settings.cull_idle_timeout_s + settings.cull_interval_s <= 120 and settings.pool_size <= 4
    assert not any(a.startswith("--Voila.token") for a in argv) and "--Voila.ip=127.0.0.1" in argv
    shared = voila_command(8866, "0.0.0.0", "s3cret", ServeSettings(pool_size=0))[0]
    assert "--Voila.token=s3cret" in shared and not any("preheat" in a for a in shared)


def test_served_beyond_this_machine_the_app_needs_a_token_and_says_what_the_url_allows(monkeypatch, capsys):
    import os

    from dak.app import server

    seen = {}
    monkeypatch.setattr(os, "execvpe", lambda file, argv, env: seen.setdefault("argv", argv))
    server.main(["--ip", "0.0.0.0", "--port", "9001"])
    out = capsys.readouterr().out
    (token,) = [a.split("=", 1)[1] for a in seen["argv"] if a.startswith("--Voila.token=")]
    assert len(token) >= 24 and f":9001/?token={token}" in out and "cannot run code of their own" in out
    seen.clear()
    server.main(["--port", "9002"])  # on this machine only, as before: no token
    assert not any(a.startswith("--Voila.token") for a in seen["argv"]) and "--Voila.ip=127.0.0.1" in seen["argv"]
    assert server.main(["--pool", "3", "--max-kernels", "3"]) == 2
    assert "leaves no kernel for a page" in capsys.readouterr().err


def test_a_class_size_keeps_a_ready_kernel_for_each_student_within_the_memory(monkeypatch, capsys):
    import os

    import psutil

    from dak.app import server
    from dak.core.exceptions import UsageError

    sized = server.ServeSettings.for_class(8, free_mb=24 * 1024)
    assert (sized.pool_size, sized.max_kernels) == (8, 16)  # one each, and as many again for a second page
    assert server.ServeSettings.for_class(2, free_mb=24 * 1024).max_kernels == 12  # never below the default
    tight = server.ServeSettings.for_class(8, free_mb=2.5 * 1024)  # 0.8 x 2.5 GB holds 9 kernels of 205 MB
    assert (tight.pool_size, tight.max_kernels) == (8, 9)
    with pytest.raises(UsageError, match=r"a class of 30 needs 31 kernels .* holds 9: serve a class of at most 8"):
        server.ServeSettings.for_class(30, free_mb=2.5 * 1024)
    seen = {}
    monkeypatch.setattr(os, "execvpe", lambda file, argv, env: seen.setdefault("argv", argv))
    monkeypatch.setattr(psutil, "virtual_memory", lambda: type("Memory", (), {"available": 24 * 2**30})())
    server.main(["--class-size", "8"])
    assert "--VoilaConfiguration.default_pool_size=8" in seen["argv"]
    assert "--AppKernelManager.max_kernels=16" in seen["argv"]
    assert "8 kernel(s) are being made ready for page 1" in capsys.readouterr().out
    monkeypatch.setattr(psutil, "virtual_memory", lambda: type("Memory", (), {"available": 2**30})())
    assert server.main(["--class-size", "8"]) == 2
    assert "dak app: error: a class of 8 needs 9 kernels" in capsys.readouterr().err


def test_the_kernel_manager_refuses_a_page_beyond_its_bound_and_keeps_its_pool_from_the_culler(monkeypatch):
    """No kernel is started: jupyter_server's own start is replaced by one that only registers an id."""
    import asyncio
    import itertools

    from jupyter_server.services.kernels.kernelmanager import AsyncMappingKernelManager
    from tornado.web import HTTPError

    from dak.app.kernels import PREHEAT_ENV, AppKernelManager

    ids = itertools.count()

    async def fake_start(self, *args, **kwargs):
        from types import SimpleNamespace

        from jupyter_server._tz import utcnow

        kernel_id = f"k{next(ids)}"
        self._kernels[kernel_id] = SimpleNamespace(last_activity=utcnow())
        self._kernel_connections[kernel_id] = 0
        self.notify_connect(kernel_id)  # a page connected to it
        return kernel_id

    culled = []

    async def fake_cull(self, kernel_id):
        culled.append(kernel_id)

    monkeypatch.setattr(AsyncMappingKernelManager, "start_kernel", fake_start)
    monkeypatch.setattr(AsyncMappingKernelManager, "cull_kernel_if_idle", fake_cull)

    class Pooled(AppKernelManager):  # as Voila's pool subclasses the manager
        def get_pool_size(self, notebook_name):
            return len(self._pools.get(notebook_name, []))

    async def scenario():
        manager = Pooled(max_kernels=2)
        first = await manager.start_kernel()
        await manager.start_kernel(env={PREHEAT_ENV: "True"})
        with pytest.raises(HTTPError) as refused:
            await manager.start_kernel(env={})
        with pytest.raises(asyncio.TimeoutError):  # a pre-started kernel waits for a free place
            await asyncio.wait_for(manager.start_kernel(env={PREHEAT_ENV: "True"}), 0.2)
        ready, pending = asyncio.get_running_loop().create_future(), asyncio.get_running_loop().create_future()
        ready.set_result({"kernel_id": first})
        manager._pools = {"page.ipynb": [pending, ready]}
        size = manager.get_pool_size("page.ipynb")
        assert manager._pools["page.ipynb"][0] is ready  # Voila takes the first entry: the ready one
        await manager.cull_kernel_if_idle(first)  # in the pool: left alone
        await manager.cull_kernel_if_idle("k1")
        pending.cancel()
        return refused.value, size

    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(1) as thread:  # a loop of its own: Playwright's sync API may hold this thread's
        refused, size = thread.submit(asyncio.run, scenario()).result()
    assert refused.status_code == 503 and refused.reason == "The app is full" and "(2)" in refused.log_message
    assert size == 1 and culled == ["k1"]


def test_a_kernel_handed_to_a_page_is_not_culled_before_the_page_connects(monkeypatch):
    """Issue 42: a pre-started kernel taken by a page minutes after it was pre-started, and a kernel started for a
    page, are idle and have no page connected until the page, sent to the browser, opens its websocket: the culler
    took them then. Taking a kernel starts its idle time; one no page has connected to yet is kept for the grace."""
    import asyncio
    from datetime import timedelta
    from types import SimpleNamespace

    from jupyter_server._tz import utcnow
    from jupyter_server.services.kernels.kernelmanager import AsyncMappingKernelManager

    from dak.app.kernels import HANDOVER_GRACE_S, AppKernelManager

    culled = []

    async def fake_cull(self, kernel_id):
        culled.append(kernel_id)

    monkeypatch.setattr(AsyncMappingKernelManager, "cull_kernel_if_idle", fake_cull)

    class Pooled(AppKernelManager):  # as Voila's pool subclasses the manager, and hands its first entry to a page
        def get_pool_size(self, notebook_name):
            return len(self._pools.get(notebook_name, []))

        async def get_rendered_notebook(self, notebook_name, **kwargs):
            content = await self._pools[notebook_name].pop(0)
            return "render task", [], content["kernel_id"]

    async def scenario():
        manager = Pooled(cull_idle_timeout=75)
        minutes_ago = utcnow() - timedelta(seconds=300)
        manager._kernels.update(
            pre=SimpleNamespace(last_activity=minutes_ago),  # pre-started five minutes before the class came
            fresh=SimpleNamespace(last_activity=utcnow() - timedelta(seconds=100)),  # started for a slow page
            left=SimpleNamespace(last_activity=minutes_ago),  # its page connected, then was closed
            starting=SimpleNamespace(last_activity=None),
        )
        ready = asyncio.get_running_loop().create_future()
        ready.set_result({"kernel_id": "pre"})
        manager._pools = {"page.ipynb": [ready]}
        await manager.cull_kernel_if_idle("pre")  # waiting in the pool
        *_, taken = await manager.get_rendered_notebook("page.ipynb")
        assert taken == "pre" and (utcnow() - manager._kernels["pre"].last_activity).total_seconds() < 5
        for kernel_id in ("pre", "fresh", "starting"):  # no page connected yet: kept
            await manager.cull_kernel_if_idle(kernel_id)
        assert culled == []
        manager._kernel_connections["left"] = 0
        manager.notify_connect("left")  # its page connected and was closed between two looks of the culler
        manager.notify_disconnect("left")
        await manager.cull_kernel_if_idle("left")  # its page gone: culled as jupyter_server culls
        manager._kernels["fresh"].last_activity = utcnow() - timedelta(seconds=HANDOVER_GRACE_S + 1)
        await manager.cull_kernel_if_idle("fresh")  # a page that never connected frees its kernel after the grace
        assert culled == ["left", "fresh"]

    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(1) as thread:
        thread.submit(asyncio.run, scenario()).result()


def test_page_1_makes_the_filmed_finger_when_its_tab_is_first_opened():
    from dak.app import paper_page

    page = paper_page()
    tabs = page.children[1]
    assert "dak-finger-sweep" not in tabs.children[1].children[0]._dom_classes  # not fitted while the class waits
    tabs.selected_index = 1
    (sweep,) = tabs.children[1].children
    assert "dak-finger-sweep" in sweep._dom_classes
    tabs.selected_index = 0
    tabs.selected_index = 1
    assert tabs.children[1].children == (sweep,)  # made once


def test_page_3_refuses_a_photograph_over_the_pixel_limit_with_the_line_of_dak_measure(
    tmp_path, two_photos, monkeypatch, capsys
):
    from dak.vision import images

    monkeypatch.setattr(images, "MAX_PIXELS", 1000)  # the example photographs are over it
    page = _measure_page(two_photos)
    args = ["measure", str(tmp_path / "IMAGES.csv"), "--geometry", str(GEOMETRY)]
    args += ["--frame", str(PHOTOS / "FRAME_checkerboard.json"), "-o", str(tmp_path / "m.csv")]
    assert cli_main(args) == 2
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert "megapixels dak reads" in line and not page.outputs
    assert (
        html.unescape(page.message.value) == f"<span class='dak-error'>{line.replace(str(tmp_path) + '/', '')}</span>"
    )


def _kernels_of(url: str) -> list:
    """The kernel processes of the Voila server listening at ``url`` (found by its ``--port=``)."""
    import psutil

    port = url.rsplit(":", 1)[1]
    (server,) = [p for p in psutil.process_iter(["cmdline"]) if f"--port={port}" in (p.info["cmdline"] or [])]
    kernels = []
    for child in server.children(recursive=True):
        try:
            if child.status() != psutil.STATUS_ZOMBIE and "ipykernel_launcher" in " ".join(child.cmdline()):
                kernels.append(child)
        except psutil.Error:  # gone meanwhile, or a shut-down kernel not yet reaped
            pass
    return kernels


def _sessions(browser, url: str, name: str, n: int) -> tuple[list, list[str]]:
    """``n`` browser sessions opening page ``name`` at once (each its own context, as each student's browser is),
    and the list their JavaScript errors go to."""
    problems: list[str] = []
    pages = []
    for i in range(n):
        page = browser.new_context().new_page()
        page.on("pageerror", lambda exc, i=i: problems.append(f"session {i}: {exc}"))
        page.goto(f"{url}/voila/render/{name}", wait_until="commit")
        pages.append(page)
    return pages, problems


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_a_class_opening_page_1_together_is_served_then_its_kernels_go_and_the_bound_holds(browser, tmp_path):
    """Four sessions at once on a server with a pool of one and room for five kernels, and a short cull time.

    Each renders with no page error; a fifth takes the refilled pool's kernel and a sixth is refused with the
    app's full page; after they close (two as a tab closes, with Voila's beacon, the others as a crashed tab,
    without), the kernels come back to the pool within the cull time."""
    from dak.app.server import FIRST_PAGE, ServeSettings

    settings = ServeSettings(cull_idle_timeout_s=4, cull_interval_s=2, pool_size=1, fill_delay_s=1.0, max_kernels=5)
    env = voila_command(0, settings=settings)[1]
    command = lambda port: voila_command(port, settings=settings)[0]  # noqa: E731
    with serve(command, tmp_path / "voila.log", "/", env=env, name="Voila") as url:
        deadline = time.monotonic() + 120
        while len(_kernels_of(url)) < settings.pool_size and time.monotonic() < deadline:
            time.sleep(0.5)
        pages, problems = _sessions(browser, url, FIRST_PAGE, 4)
        for page in pages:
            page.wait_for_selector(".dak-finger-paper .dak-pressure", timeout=180_000)
        assert problems == []
        log = tmp_path / "voila.log"
        deadline = time.monotonic() + 120
        while log.read_text().count("is filled with") < 2 and time.monotonic() < deadline:
            time.sleep(0.5)  # the pool refilled: four pages and one kernel ready make the five allowed
        fifth = browser.new_context().new_page()  # takes the ready kernel
        fifth.goto(f"{url}/voila/render/{FIRST_PAGE}", wait_until="commit")
        fifth.wait_for_selector(".dak-finger-paper .dak-pressure", timeout=180_000)
        pages.append(fifth)
        full = browser.new_context().new_page()
        response = full.goto(f"{url}/voila/render/{FIRST_PAGE}", wait_until="load")
        assert response.status == 503 and "The app is full" in full.content() and "(5)" in full.content()
        full.close()
        time.sleep(settings.cull_idle_timeout_s + 2 * settings.cull_interval_s)  # the open pages sit idle: kept
        assert len(_kernels_of(url)) == settings.max_kernels  # five open pages, the pool's refill waiting for room
        for i, page in enumerate(pages):
            page.close(run_before_unload=i < 2)
        limit = settings.cull_idle_timeout_s + 2 * settings.cull_interval_s + settings.fill_delay_s + 10
        deadline = time.monotonic() + limit
        while len(_kernels_of(url)) != settings.pool_size and time.monotonic() < deadline:
            time.sleep(0.5)
        text = log.read_text()
        assert len(_kernels_of(url)) == settings.pool_size, text[-3000:]
        # the two closed as a tab closes went by Voila's beacon, not by the culler (voila-dashboards/voila#1458)
        assert "403 POST /voila/api/shutdown" not in text
        assert text.count("Kernel shutdown:") >= culled(text) + 2, text[-3000:]


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_a_class_of_8_arriving_after_the_cull_time_is_served_and_no_open_pages_kernel_is_culled(browser, tmp_path):
    """As ``--class-size 8`` serves a class, with a short cull time: the 8 sessions open page 1 together only once
    every pre-started kernel is older than the cull time (a class arrives minutes after the server starts). Each
    page shows its widgets, and while they stay open no kernel is culled (one was, before its page connected)."""
    import dataclasses

    from dak.app.server import FIRST_PAGE, ServeSettings

    settings = dataclasses.replace(
        ServeSettings.for_class(8, free_mb=24 * 1024), cull_idle_timeout_s=4, cull_interval_s=2, fill_delay_s=900.0
    )  # no refill while the class opens: on CI's shared cores the pages wait for the CPU, not for a kernel
    env = voila_command(0, settings=settings)[1]
    log = tmp_path / "voila.log"
    with serve(lambda port: voila_command(port, settings=settings)[0], log, "/", env=env, name="Voila") as url:
        deadline = time.monotonic() + 240
        while "is filled with 8" not in log.read_text() and time.monotonic() < deadline:
            time.sleep(0.5)
        assert "is filled with 8" in log.read_text(), log.read_text()[-3000:]
        time.sleep(settings.cull_idle_timeout_s + 2 * settings.cull_interval_s)  # the pool is older than the cull time
        pages, problems = _sessions(browser, url, FIRST_PAGE, 8)
        for i, page in enumerate(pages):
            try:  # a generous bound: 8 browsers render on the same 2 cores as the server and the other tests
                page.wait_for_selector(".dak-finger-paper .dak-pressure", timeout=400_000)
            except Exception:
                pytest.fail(f"session {i} never showed its widgets\n{log.read_text()[-3000:]}")
        time.sleep(settings.cull_idle_timeout_s + 2 * settings.cull_interval_s)  # the open pages sit idle: kept
        assert problems == [] and all(page.locator(".dak-notice").count() == 0 for page in pages)
        assert culled(log.read_text()) == 0, log.read_text()[-3000:]
        assert len(_kernels_of(url)) == 8  # the pages' own, the refill waiting its delay
        for page in pages:
            page.close(run_before_unload=True)


def test_page_3_a_click_picks_the_marks_colour_and_measures_as_dak_measure_with_it(tmp_path, two_photos):
    """The marker choice "the marks' colour" makes a click on one bead the colour of every photograph's marks:
    the page says which, and writes what ``dak measure`` writes with that colour in FRAME.json."""
    from dak.app.measure import PICK_COLOUR

    page = _measure_page(two_photos)
    assert PICK_COLOUR in page.marker.options
    shot = page.shots["synthetic_80kPa.jpg"]
    u, v = shot.centres_px[shot.marker_names.index("A3")]
    page.pick_colour("synthetic_80kPa.jpg", u, v)
    assert page.message.value.startswith("Measured 2 of 2 photographs.")
    typed = ",".join(str(round(c * 255)) for c in page.picked_rgb)
    assert f"The marks' colour picked: {typed}" in page.message.value
    red, green, blue = page.picked_rgb
    assert red > 0.4 and red > 2 * green and red > 2 * blue  # a red bead's colour, not the strip's or the board's
    import json

    frame = json.loads((PHOTOS / "FRAME_checkerboard.json").read_text())
    frame["marker"]["appearance"] = typed
    (tmp_path / "FRAME_picked.json").write_text(json.dumps(frame))
    markers, _ = _cli_measure(tmp_path, tmp_path / "IMAGES.csv", frame=tmp_path / "FRAME_picked.json")
    assert page.outputs["markers.csv"] == markers
    page.pick_colour("synthetic_80kPa.jpg", 99999, 5)  # outside: one line, nothing changed
    assert "outside the photograph" in page.message.value and "dak-error" in page.message.value


def test_page_3_a_finger_without_marks_is_measured_from_its_base_clicked_as_dak_measure_does(tmp_path):
    """The marker choice "the finger's base" makes a click the base of a finger without marks: every photograph is
    measured by its outline, and the downloads are what ``dak measure --markers outline --base U,V --appearance``
    writes (the base rounded to the pixel, as it is typed)."""
    from dak.app.measure import BASE_CLICK

    outline = EXAMPLES / "outline"
    names = ["finger_20kPa.jpg", "finger_60kPa.jpg"]
    for name in names:
        (tmp_path / name).write_bytes((outline / name).read_bytes())
    (tmp_path / "IMAGES.csv").write_text("image,pressure_bar\nfinger_20kPa.jpg,0.2\nfinger_60kPa.jpg,0.6\n")
    page = _measure_page([tmp_path / n for n in names], "0.2, 0.6", frame=outline / "FRAME.json")
    assert "FRAME.json describes no marks" in page.message.value and not page.outputs
    assert page.marker.value == BASE_CLICK  # the frame has no marks: a click is the base
    page.set_base("finger_20kPa.jpg", 138.3, 292.8)
    assert page.message.value == "Measured 2 of 2 photographs. By the finger's outline from its base 138,293."
    assert page.marker.options == (BASE_CLICK,)
    by_outline = ("--markers", "outline", "--base", "138,293", "--appearance", "bright")
    markers, angles = _cli_measure(tmp_path, tmp_path / "IMAGES.csv", *by_outline, frame=outline / "FRAME.json")
    assert page.outputs["markers.csv"] == markers and page.outputs["angles.csv"] == angles
    assert "--markers outline --base 138,293 --appearance bright" in page.download.value
    shot = page.shots["finger_60kPa.jpg"]
    assert shot.marker_names == [f"A{i}" for i in range(len(shot.centres_px))]
    page.finger_look.value = "0,0,255"  # no region of that look at the base: each photograph refused, with its line
    assert page.message.value.endswith(
        "fix finger_20kPa.jpg, finger_60kPa.jpg: click its base again, or change its look."
    )
    assert not page.outputs and page.shots["finger_20kPa.jpg"].error.startswith("dak measure: error: finger_20kPa.jpg")
