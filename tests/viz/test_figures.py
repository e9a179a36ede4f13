"""Figures: files, sizes, determinism, and the README's pictures."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from PIL import Image

from dak.viz import figures
from dak.viz import style as plotting
from dak.io.config import REPORTS_DIR, ROOT
from dak.report import build

matplotlib.use("Agg")


def _hashes(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _pdf_size_pt(path: Path) -> tuple[float, float]:
    match = re.search(rb"/MediaBox \[\s*0 0 ([\d.]+) ([\d.]+)\s*\]", path.read_bytes())
    assert match, f"{path.name} has no MediaBox"
    return float(match.group(1)), float(match.group(2))


@pytest.fixture(scope="module")
def report(built_report):
    return built_report


@pytest.mark.slow
def test_every_figure_is_a_valid_pdf_and_png_of_its_size(report):
    for name in figures.FIGURES:
        pdf = report / "figures" / f"{name}.pdf"
        png = report / "figures" / f"{name}.png"
        assert pdf.read_bytes().startswith(b"%PDF-"), name
        w_pt, h_pt = _pdf_size_pt(pdf)
        with Image.open(png) as image:
            image.verify()
        with Image.open(png) as image:
            w_px, h_px = image.size
            assert image.format == "PNG"
        # the PNG is the PDF's page at 300 dpi, and the width is the journal's column or page
        assert w_px == pytest.approx(w_pt / 72 * 300, abs=2) and h_px == pytest.approx(h_pt / 72 * 300, abs=2)
        assert min(abs(w_pt / 72 - plotting.COLUMN_WIDTH_IN), abs(w_pt / 72 - plotting.FULL_WIDTH_IN)) < 0.01, name


@pytest.mark.slow
def test_pdf_fonts_are_embedded_truetype(report):
    data = (report / "figures" / "fig08_shapes.pdf").read_bytes()
    assert b"/FontFile2" in data and b"/Type3" not in data


@pytest.mark.slow
def test_readme_figures_exist_and_committed_pngs_are_regenerated_identically(report):
    readme = (ROOT / "README.md").read_text()
    listed = set(re.findall(r"reports/figures/([\w.]+\.(?:png|pdf))", readme))
    assert {f"{n}.pdf" for n in figures.FIGURES} <= listed
    shown = re.findall(r"!\[[^\]]*\]\(reports/figures/([\w.]+\.(?:png|gif))\)", readme)
    assert 2 <= len([s for s in shown if s.endswith(".png")]) <= 3
    assert "finger_bending.gif" in shown
    for name in listed:
        assert (report / "figures" / name).exists(), name
    for name in shown:
        committed = REPORTS_DIR / "figures" / name
        assert committed.read_bytes() == (report / "figures" / name).read_bytes(), f"{name}: run make report and commit"


@pytest.mark.slow
def test_two_builds_are_byte_identical(report, tmp_path):
    import shutil

    again = tmp_path / "again"
    shutil.copytree(report, again)
    build(again, log=lambda *_: None)
    # the injected reports_dir differs between the two folders; everything else must be identical
    first = {k: v for k, v in _hashes(report).items() if not k.startswith("html/")}
    second = {k: v for k, v in _hashes(again).items() if not k.startswith("html/")}
    assert first == second
    for page in (report / "html").glob("*.html"):
        a = page.read_text().replace(str(report), "<REPORT>")
        b = (again / "html" / page.name).read_text().replace(str(again), "<REPORT>")
        assert a == b, page.name
    assert any(k.endswith(".html") for k in first) and any(k.endswith(".pdf") for k in first)


def test_savefig_is_deterministic_and_atomic(tmp_path):
    plotting.use_style()
    fig, ax = plotting.figure()
    ax.plot(np.arange(5), np.arange(5) ** 2)
    a = [p.read_bytes() for p in plotting.savefig(fig, "x", tmp_path, formats=("pdf", "png", "svg"))]
    b = [p.read_bytes() for p in plotting.savefig(fig, "x", tmp_path, formats=("pdf", "png", "svg"))]
    assert a == b
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == ["x.pdf", "x.png", "x.svg"]
    assert b"CreationDate" not in a[0]


def test_mechanism_figure_draws_the_model_shape(model_m2, geometry):
    fig = figures.mechanism(model_m2, 0.6, geometry.extra.get("frame_length_mm"))
    line = fig.axes[0].lines[1]  # the links
    np.testing.assert_allclose(np.c_[line.get_xdata(), line.get_ydata()], model_m2.shape(0.6))


def test_shape_axes_have_equal_aspect(model_m2, validation):
    for fig in (figures.shapes(model_m2), figures.estimated_vs_measured(model_m2, validation)):
        for ax in fig.axes:
            if ax.get_label() != "<colorbar>" and ax.get_visible():
                assert ax.get_aspect() == 1.0
                assert "mm" in ax.get_xlabel()
