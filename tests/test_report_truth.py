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
