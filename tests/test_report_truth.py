"""A report tells the truth about its data (issue 40): a card computed from its page's own checks, unique file names
for the photographs a page draws, one decision on the gripper, the data's unit in every table, and no relative
difference quoted of two numbers near zero."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from dak import gallery
from dak.examples.render import photograph_names


def test_every_drawn_photograph_gets_its_own_name_at_any_step():
    assert photograph_names([0.3, 0.6, 0.9, 1.1]) == [f"synthetic_{p}bar.jpg" for p in ("0.3", "0.6", "0.9", "1.1")]
    close = np.arange(0.0, 0.851, 0.05)  # 50 mbar apart: at one decimal, pairs of them shared a name
    assert len(set(photograph_names(close))) == len(close)
    assert len({f"synthetic_{p:.1f}bar.jpg" for p in close}) < len(close)  # what overwrote photographs before
    assert len(set(photograph_names([0.3, 0.3, 0.6]))) == 3  # a repeated pressure: the shot's number


def _tables(tmp_path, **frames):
    paths = []
    for name, frame in frames.items():
        path = tmp_path / f"{name}.csv"
        frame.to_csv(path, index=False)
        paths.append(path)
    return gallery.table_reader(paths)


def test_a_card_says_its_pages_failed_check_and_comes_first_on_the_index(tmp_path):
    from dak.gallery.page import Card, write_index
    from dak.notebook import check

    accuracy = pd.DataFrame({"pressure_bar": [0.3, 0.6], "max_error_mm": [0.007, 0.007]})
    good = pd.DataFrame([check("link angles measured, largest difference from those drawn", 0.02, 0.5, "deg")])
    bad = pd.DataFrame([check("link angles measured, largest difference from those drawn", 23.02, 0.5, "deg")])
    assert gallery.failed_checks("images", _tables(tmp_path, image_accuracy=accuracy, image_checks=good)) is None
    said = gallery.failed_checks("images", _tables(tmp_path, image_accuracy=accuracy, image_checks=bad))
    assert (
        said
        == "Check failed. link angles measured, largest difference from those drawn: 23.020 deg, over the 0.5 deg allowed."
    )
    unchecked = gallery.failed_checks("images", _tables(tmp_path, image_accuracy=accuracy))
    assert "unchecked" in unchecked  # a page that checks and wrote no checks has not checked
    assert gallery.failed_checks("validation", _tables(tmp_path)) is None  # a page that makes no checks
    cards = [
        Card("01-a", "first", "html/01-a.html", "s", None, "all well"),
        Card("09-b", "images", "html/09-b.html", "s", None, "within 0.007 mm of the truth", failed_check=said),
    ]
    write_index(cards, tmp_path / "index.html")
    page = (tmp_path / "index.html").read_text()
    assert page.index('id="09-b"') < page.index('id="01-a"') and 'class="card failed-card" id="09-b"' in page
    assert "Check failed." in page and "within 0.007 mm" not in page  # the failure, not the finding


def test_a_pages_checks_are_written_printed_and_answered(tmp_path, capsys):
    from dak.notebook import check, setup

    study = setup(reports_dir=tmp_path)
    assert study.save_checks([check("a", 0.2, 0.5, "deg"), check("b", float("nan"), 0.1, "mm")], "x_checks") is False
    written = pd.read_csv(tmp_path / "tables" / "x_checks.csv")
    assert list(written["passed"]) == [True, False]  # a NaN fails
    out = capsys.readouterr().out
    assert "check passed: a: 0.200 deg (at most 0.5 allowed)" in out and "check FAILED: b: nan mm" in out


def test_notebooks_07_and_08_take_one_decision_on_the_gripper(model_m2):
    import nbformat

    from dak.core.model import DAKModel
    from dak.gripper import report_gripper
    from dak.io.config import NOTEBOOKS_DIR

    assert report_gripper(model_m2).gripper is not None and report_gripper(model_m2).lines == ()
    curling = DAKModel(
        np.array([[0.0, 400.0, 0.0]] * 2), model_m2.geometry.__class__((0.0, 0.0), (30.0, 30.0)), (0.0, 1.0)
    )
    none = report_gripper(curling)
    assert none.gripper is None and none.lines[0].startswith("No gripper in this report:")
    for name in ("07-gripper", "08-explorer"):
        cells = nbformat.read(NOTEBOOKS_DIR / f"{name}.ipynb", as_version=4).cells
        source = "".join(c.source for c in cells if c.cell_type == "code")
        assert "report_gripper(model, gripper_base_gap_mm)" in source and "Gripper(model" not in source


def test_tables_a_page_displays_show_the_datas_unit():
    from dak.notebook import in_unit

    frame = pd.DataFrame({"joint": [1, 2], "pressure_bar": [0.0708, 0.85]})
    shown = in_unit(frame, "kpa")
    assert list(shown.columns) == ["joint", "pressure_kpa"] and list(shown["pressure_kpa"]) == [7.08, 85.0]
    assert in_unit(frame.set_index("pressure_bar"), "psi").index.name == "pressure_psi"
    assert in_unit(frame, "bar") is frame


def test_a_pressure_grid_is_rounded_in_the_unit_shown(model_m2):
    from dak.core.model import DAKModel

    model = DAKModel(model_m2.coefficient_array, model_m2.geometry, (0.0, 0.85))
    assert list(model.pressure_grid(4, decimals=0, interior=True, unit_per_bar=100.0) * 100) == [17, 34, 51, 68]
    assert list(model.pressure_grid(4, decimals=0, interior=True)) == [0.0, 0.0, 0.85, 0.85]  # rounded in bar


def test_a_relative_difference_is_quoted_only_where_the_sds_are_not_near_zero():
    from dak.stats.uncertainty import method_agreement

    rows = []
    for joint, (mc, delta) in enumerate([(0.003, 0.005), (1.01, 1.0)], start=1):
        for method, sd in (("mc", mc), ("delta", delta)):
            rows.append({"pressure_bar": 0.5, "joint": joint, "correlation": "independent", "method": method,
                         "x_sd": sd, "y_sd": sd})  # fmt: skip
    agreement = method_agreement(pd.DataFrame(rows)).loc["independent"]
    assert agreement["x"] == pytest.approx(0.01) and agreement["x_mm"] == pytest.approx(0.01)  # not 67 %


def test_the_chamber_order_check_allows_the_noise_of_angles_at_rest():
    from dak.stats.checks import increases_with_chamber

    angles = pd.DataFrame(
        {"pressure_bar": [0.0] * 3 + [1.0] * 3, "chamber": [1, 2, 3] * 2, "phi_deg": [0.4, 0.1, 0.3, 10, 25, 5]}
    )
    table = increases_with_chamber(angles)
    assert list(table["phi increases with j"]) == [True, False] and np.allclose(table["largest_fall_deg"], [0.3, 20.0])


def test_the_animation_is_embedded_so_the_html_shows_it(tmp_path):
    from dak.viz.explorer import animation_html

    gif = tmp_path / "a.gif"
    gif.write_bytes(b"GIF89a" + bytes(20))
    shown = animation_html(gif, "the <finger>")
    assert (
        shown.data.startswith('<img src="data:image/gif;base64,R0lGODlh') and 'alt="the &lt;finger&gt;"' in shown.data
    )


def test_a_figure_that_shows_the_same_keeps_its_bytes_and_one_that_changed_is_rewritten(tmp_path):
    """A fresh clone's make report left git status dirty: two committed PNGs rewritten by another CPU's antialiasing."""
    import io
    import os

    import matplotlib as mpl
    import matplotlib.pyplot as plt

    from dak.viz.style import savefig

    def draw(shift):
        fig, ax = plt.subplots(figsize=(2, 2), dpi=100)
        ax.plot([0, 1], [0, 1 + shift])
        ax.set_ylim(0, 2)
        return fig

    with plt.style.context("default"), mpl.rc_context({"savefig.dpi": 300}):  # whatever style ran before
        (png,) = savefig(draw(0.0), "f", tmp_path, formats=("png",))
        first = png.read_bytes()
        os.utime(png, (0, 0))
        moved = draw(3e-5)  # a line moved by 3e-5 of its height: a few pixels shaded otherwise, other bytes
        other = io.BytesIO()
        moved.savefig(other, format="png")
        assert other.getvalue() != first
        savefig(moved, "f", tmp_path, formats=("png",))
        assert png.read_bytes() == first and png.stat().st_mtime > 0  # the same picture: its bytes, written now
        savefig(draw(0.5), "f", tmp_path, formats=("png",))
        assert png.read_bytes() != first


def test_an_overlay_of_a_colour_a_rounding_past_one_says_nothing(caplog):
    """dak detect --overlay printed matplotlib's "Clipping input data to the valid range" for such photographs."""
    from dak.vision.overlay import detection_overlay_png

    image = np.full((60, 40, 3), 1.0, np.float32)
    image[::2] = np.nextafter(np.float32(1.0), np.float32(2.0))  # as a resampled photograph's white can come out
    assert detection_overlay_png(image, []).startswith(b"\x89PNG")
    assert "Clipping input data" not in caplog.text  # matplotlib logs it (its logger, not a warning)


# --- the report a lab logging in mbar gets, built as the README builds one ------------------------------------


def _mbar_finger(folder):
    """Issue 40's finger: 6 chambers logged in mbar, 0-850 mbar 50 mbar apart, three cycles, markers at four
    pressures (the drawn shape, 0.3 mm of noise)."""
    import json

    from dak.core.model import DAKModel
    from dak.synthetic import default_coefficients, make_angles, make_geometry

    folder.mkdir()
    mbar = np.arange(0, 851, 50)
    coefficients = default_coefficients(6)
    angles = make_angles(coefficients, mbar / 1000, trials=3, seed=40).drop(columns="pressure_bar")
    angles.insert(0, "pressure_mbar", np.tile(mbar, 6 * 3))
    angles.to_csv(folder / "angles.csv", index=False)
    geometry = make_geometry(6, 15.0)
    (folder / "geometry.json").write_text(json.dumps(geometry.to_dict() | {"name": "a 6-chamber finger in mbar"}))
    drawn = DAKModel(coefficients, geometry, (0.0, 0.85))
    rng = np.random.default_rng(40)
    rows = [
        {"pressure_mbar": p, "joint": j, "x_mm": x + rng.normal(0, 0.3), "y_mm": y + rng.normal(0, 0.3)}
        for p in (200, 400, 600, 800)
        for j, (x, y) in enumerate(drawn.shape(p / 1000)[1:], start=1)
    ]
    pd.DataFrame(rows).to_csv(folder / "validation.csv", index=False)
    return folder / "angles.csv", folder / "geometry.json", folder / "validation.csv"


@pytest.mark.slow
@pytest.mark.xdist_group("cli_report")
def test_a_report_on_a_finger_logged_in_mbar_is_true_to_its_data(tmp_path, browser):
    import re
    import subprocess
    import sys
    from pathlib import Path

    from servers import check_page, serve_folder, visit

    angles, geometry, validation = _mbar_finger(tmp_path / "data")
    dak = [str(Path(sys.executable).parent / "dak")]
    model = tmp_path / "model.json"
    fit = subprocess.run([*dak, "fit", angles, "--geometry", geometry, "--order", "auto", "-o", model],
                         capture_output=True, text=True)  # fmt: skip
    assert fit.returncode == 0, fit.stderr
    out = tmp_path / "report"
    built = subprocess.run([*dak, "report", "--angles", angles, "--geometry", geometry, "--validation", validation,
                            "--model", model, "--out", out, "--jobs", "2"], capture_output=True, text=True)  # fmt: skip
    assert built.returncode == 0, built.stderr[-3000:]
    # notebook 09 measured its photographs, 50 mbar apart, within 0.5 deg, and its card says what its page checked
    checks = pd.read_csv(out / "tables" / "image_checks.csv")
    assert checks["passed"].all() and checks.loc[0, "value"] < 0.5
    index = (out / "index.html").read_text()
    assert 'class="card failed-card"' not in index and "Check failed" not in index
    # every figure shows in Chromium, the animation included, and no output is shown as its text form
    with serve_folder(out) as url:
        pages = [f"{url}/index.html"] + [f"{url}/html/{p.name}" for p in sorted((out / "html").glob("*.html"))]
        problems = []
        for page_url in pages:
            page, found = visit(browser, page_url)
            problems += [f"{page_url.rsplit('/', 1)[1]}: {p}" for p in check_page(page, found, out, url)]
            if page_url.endswith("08-explorer.html"):
                gif = page.evaluate("() => Array.from(document.images).filter(i => i.src.startsWith('data:image/gif'))"
                                    ".map(i => i.naturalWidth)")  # fmt: skip
                assert gif and gif[0] > 0
            page.close()
    assert problems == []
    # mbar in every table and sentence of the pages about this finger (10 and 11 show the example actuator's)
    text = {p.stem: _visible(p) for p in (out / "html" / "supplement").glob("*.html")}
    for stem, words in text.items():
        if stem.startswith(("10", "11")):
            continue
        assert "pressure_bar" not in words and not re.search(r"\d bar\b", words), stem
        assert not re.search(r"DAKModel\(|\{'|\(\d+, \d+, \d+\)|IPython\.core", words), stem  # no stray output
    assert "pressure_mbar" in text["01-data-import"] and "mbar" in text["08-explorer"]
    gripperless = "No gripper in this report" in text["07-gripper"]
    assert gripperless == ("gripper opening at" not in text["08-explorer"])  # one decision, both pages


def _visible(path) -> str:
    import html
    import re

    page = re.sub(r"<script.*?</script>|<style.*?</style>", "", path.read_text(), flags=re.S)
    return " ".join(html.unescape(re.sub(r"<[^>]+>", " ", page)).split())


def test_a_typed_pressure_is_named_with_its_row_and_the_fit_goes_on(tmp_path, capsys):
    """Issue 40: 0.54 typed for 0.45 in one cycle made a 20 deg outlier in phi6, fitted without a word."""
    from dak.cli import main
    from dak.synthetic import default_coefficients, make_angles, make_geometry

    pressures = np.round(np.arange(0, 0.851, 0.05), 2)
    angles = make_angles(default_coefficients(6), pressures, trials=3, seed=6)
    typo = angles.index[
        (angles["trial"].astype(str) == "2") & (angles["chamber"] == 6) & (angles["pressure_bar"] == 0.45)
    ]
    angles.loc[typo, "pressure_bar"] = 0.54
    angles.to_csv(tmp_path / "angles.csv", index=False)
    (tmp_path / "g.json").write_text(__import__("json").dumps(make_geometry(6, 15.0).to_dict()))
    row = int(typo[0]) + 1  # the file's data row (the frame's index, from 0)
    assert main(["fit", str(tmp_path / "angles.csv"), "--geometry", str(tmp_path / "g.json"), "-o",
                 str(tmp_path / "m.json"), "--quiet"]) == 0  # fmt: skip
    warnings = [line for line in capsys.readouterr().err.splitlines() if "warning" in line]
    assert len(warnings) == 2 and all(f"row {row} (line {row + 1})" in w for w in warnings)
    assert "pressure goes back from 0.54 bar to 0.5 bar in trial 2 of chamber 6" in warnings[0]
    assert "phi = " in warnings[1] and "at 0.54 bar is an outlier of chamber 6's order-2 fit" in warnings[1]
    assert "Bonferroni p = " in warnings[1] and (tmp_path / "m.json").exists()
    clean = tmp_path / "clean.csv"
    make_angles(default_coefficients(6), pressures, trials=3, seed=6).to_csv(clean, index=False)
    assert main(["fit", str(clean), "--geometry", str(tmp_path / "g.json"), "-o", str(tmp_path / "c.json")]) == 0
    assert "warning" not in capsys.readouterr().err
