"""Figures: files, sizes, determinism, and the README's pictures."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from PIL import Image, ImageSequence

from dak.io.config import REPORTS_DIR, ROOT
from dak.synthetic import default_coefficients, make_angles, make_geometry
from dak.viz import figures
from dak.viz import style as plotting
from dak.workflows.reporting import build

matplotlib.use("Agg")


def _hashes(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and "mathjax" not in p.parts
    }


def _pdf_size_pt(path: Path) -> tuple[float, float]:
    match = re.search(rb"/MediaBox \[\s*0 0 ([\d.]+) ([\d.]+)\s*\]", path.read_bytes())
    assert match, f"{path.name} has no MediaBox"
    return float(match.group(1)), float(match.group(2))


@pytest.fixture(scope="module")
def report(built_report):
    return built_report


@pytest.mark.slow
@pytest.mark.xdist_group("report")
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
@pytest.mark.xdist_group("report")
def test_pdf_fonts_are_embedded_truetype(report):
    data = (report / "figures" / "fig08_shapes.pdf").read_bytes()
    assert b"/FontFile2" in data and b"/Type3" not in data


@pytest.mark.slow
@pytest.mark.xdist_group("report")
def test_readme_figures_exist_and_the_committed_ones_are_what_the_build_draws(report):
    readme = (ROOT / "README.md").read_text()
    table = (ROOT / "docs" / "guide" / "reproduce.md").read_text()  # every figure, mapped to its notebook
    listed = set(re.findall(r"reports/figures/([\w.]+\.(?:png|pdf))", table + readme))
    assert {f"{n}.pdf" for n in figures.FIGURES} <= listed
    shown = re.findall(r"!\[[^\]]*\]\(reports/figures/([\w.]+\.(?:png|gif))\)", readme)
    assert 2 <= len([s for s in shown if s.endswith(".png")]) <= 3
    assert "finger_bending.gif" in shown
    for name in listed:
        assert (report / "figures" / name).exists(), name
    from dak.report.record import RMS_TOLERANCE, image_rms

    for name in shown:  # by image difference: another CPU antialiases a few pixels otherwise
        committed = [
            np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(Image.open(REPORTS_DIR / "figures" / name))
        ]
        built = [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(Image.open(report / "figures" / name))]
        assert len(committed) == len(built) and all(a.shape == b.shape for a, b in zip(committed, built)), name
        worst = max(image_rms(b, a) for a, b in zip(committed, built))
        assert worst <= RMS_TOLERANCE, f"{name}: RMS {worst:.3f} from the committed one: run make report and commit"


REBUILT = ["04-validation"]  # tables, figures and the claims (the GIF's determinism: tests/viz/test_explorer.py)


@pytest.mark.slow
@pytest.mark.xdist_group("cli_report")  # after the other full build, on the worker that is not building the first
def test_a_second_build_is_byte_identical(shared_tmp, tmp_path):
    """A notebook built again in another process gives the same bytes: tables, figures, thumbnail, both HTML pages.

    Every other output is checked against the committed run by
    :func:`test_every_table_and_figure_is_what_the_committed_run_wrote`, which makes a full second build
    unnecessary.
    """
    from conftest import build_once

    again = tmp_path / "again"
    build(again, notebooks=[ROOT / "notebooks" / f"{stem}.ipynb" for stem in REBUILT], log=lambda *_: None, jobs=2)
    report = build_once(shared_tmp / "paper_report")
    first, second = _hashes(report), _hashes(again)
    rebuilt = {k: v for k, v in second.items() if k.startswith(("tables/", "figures/", "html/thumbs/"))}
    assert rebuilt and {k: first[k] for k in rebuilt} == rebuilt
    pages = [f"html/{stem}.html" for stem in REBUILT] + [f"html/supplement/{stem}.html" for stem in REBUILT]
    for page in pages:  # the injected reports_dir differs between the two folders; nothing else may
        a = (report / page).read_text().replace(str(report), "<REPORT>")
        b = (again / page).read_text().replace(str(again), "<REPORT>")
        assert a == b, page
    assert any(k.endswith(".pdf") for k in rebuilt) and any(k.startswith("tables/") for k in rebuilt)


@pytest.mark.slow
@pytest.mark.xdist_group("report")
def test_every_table_and_figure_is_what_the_committed_record_holds(report):
    """The build is the committed record (``reports/record/``) by what it means, on any CPU; its ``SHA256SUMS``
    describes its files.

    A difference is either a changed result (``make record``, then commit ``reports/record/`` naming the change)
    or a build that is not reproducible. That the check catches a real change: ``tests/test_record.py``.
    """
    from dak.report import MANIFEST
    from dak.report.record import check_record

    built = (report / MANIFEST).read_text().splitlines()
    for line in built:
        digest, name = line.split("  ", 1)
        assert hashlib.sha256((report / name).read_bytes()).hexdigest() == digest, name
    on_disk = {k for k in _hashes(report) if k.startswith(("tables/", "figures/", "html/thumbs/"))}
    assert {line.split("  ", 1)[1] for line in built} == on_disk
    differences = check_record(report)
    assert differences == [], "make record, and commit reports/record/ naming the change:\n" + "\n".join(differences)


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


def _texts(fig) -> str:
    """Every piece of text a figure shows: titles, labels, tick labels, legends, annotations."""
    return "\n".join(t.get_text() for t in fig.findobj(matplotlib.text.Text))


def test_figure_labels_come_from_the_data(tmp_path):
    """A 3-chamber actuator calibrated over 0-2 bar: no figure speaks of phi_7, 0-1.2 bar or M2 it is not."""
    import dak
    from dak.baselines import fit_all, fit_constant_curvature
    from dak.gripper import Gripper

    p = np.round(np.arange(0, 2.01, 0.2), 10)
    angles = make_angles(default_coefficients(3) / 2, pressure_bar=p, seed=3)
    geometry = make_geometry(3, 12.0)
    models = dak.fit_models(angles, geometry)
    model = dak.fit(angles, order=[1, 2, 3], geometry=geometry)
    markers = (
        dak.shape_table(model, [0.5, 1.5])
        .query("joint > 0")
        .rename(columns={})[["pressure_bar", "joint", "x_mm", "y_mm"]]
    )
    drawn = [
        figures.constant_curvature(fit_constant_curvature(angles, geometry), [1.0, 2.0], model.pressure_range_bar),
        figures.shapes(model),
        figures.fits(models, angles),
        figures.residuals(models, angles),
        figures.measured(markers, geometry.base_mm, model.pressure_range_bar),
        figures.estimated_vs_measured(model, markers),
        figures.baselines_shapes(fit_all(angles, geometry), markers),
        figures.gripper_opening(Gripper(model)),
    ]
    text = "\n".join(_texts(fig) for fig in drawn)
    assert "varphi_7" not in text and "1.2 bar" not in text and "M2, 0" not in text
    assert "varphi_{3}" in text and "0-2 bar" in text and "orders 1, 2, 3" in text


def test_figure_functions_draw_on_the_axes_they_are_given(model_m2, models, angles):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    assert figures.shapes(model_m2, ax=ax) is fig and ax.lines
    fig2, axes = plt.subplots(1, 2)
    assert figures.fits(models, angles, axes=axes) is fig2 and all(a.lines for a in axes)


def test_the_constant_curvature_legend_covers_no_line(model_m2, angles, geometry):
    """Figure 2's legend sits where nothing is drawn: not on the straight P = 0 line, an arc or a radius."""
    from dak.baselines import fit_constant_curvature

    low, high = model_m2.pressure_range_bar
    pressures = np.round(np.linspace(low, high, 5)[2:], 10)  # what notebook 03 draws
    fig = figures.constant_curvature(fit_constant_curvature(angles, geometry), pressures, model_m2.pressure_range_bar)
    fig.canvas.draw()
    ax = fig.axes[0]
    box = ax.get_legend().get_window_extent()
    covered = []
    for line in ax.lines:
        data = np.c_[line.get_xdata(), line.get_ydata()]
        t = np.linspace(0, 1, 50)[:, None, None]  # points along every segment, not only its ends
        along = (data[:-1] + t * (data[1:] - data[:-1])).reshape(-1, 2) if len(data) > 1 else data
        if box.count_contains(ax.transData.transform(along)):
            covered.append(line.get_label())
    assert covered == []
    assert any(line.get_label() == "P = 0 (straight)" for line in ax.lines)


def test_the_fit_curves_span_the_calibrated_range_only(models, angles):
    """Figure 7 (and the app's page 2) draws each curve and band from the lowest to the highest pressure fitted."""
    import matplotlib.pyplot as plt

    fig = figures.fits(models, angles)
    low, high = angles["pressure_bar"].min(), angles["pressure_bar"].max()
    for ax in fig.axes:
        for line in ax.get_lines():
            x = np.asarray(line.get_xdata(), dtype=float)
            assert x.min() >= low and x.max() <= high, (x.min(), x.max())
        for band in ax.collections:
            x = np.concatenate([path.vertices[:, 0] for path in band.get_paths()])
            assert x.min() >= low - 1e-12 and x.max() <= high + 1e-12
    plt.close(fig)


@pytest.fixture
def in_kpa():
    plotting.set_pressure_unit("kPa")
    yield
    plotting.set_pressure_unit("bar")


def test_figures_show_pressures_in_the_unit_the_data_came_in(models, angles, in_kpa):
    """Issue 31: every figure was in bar although the data came in psi or kPa. The data stay in bar; the axes,
    their ticks (round numbers of the unit), titles and legends are in the data's unit."""
    import matplotlib.pyplot as plt

    fig = figures.fits(models, angles)
    ax = fig.axes[0]
    fig.canvas.draw()
    assert ax.get_xlabel() == "pressure $P$ (kPa)"
    ticks = [t.get_text() for t in ax.get_xticklabels() if t.get_text()]
    assert ticks and all(float(t) == round(float(t)) and float(t) % 10 == 0 for t in ticks), ticks
    assert max(ax.get_xlim()) < 2  # drawn in bar, shown in kPa
    plt.close(fig)
    fig = figures.shapes(models["M2"], [0.3, 0.6])
    assert "kPa" in fig.axes[0].get_title() and fig.axes[1].get_ylabel() == "pressure $P$ (kPa)"
    plt.close(fig)
    assert plotting.pressure_text(0.3) == "30 kPa" and plotting.pressure_unit() == "kPa"
    with pytest.raises(ValueError, match="bar, mbar, kPa, Pa, MPa, psi, inH2O, cmH2O, mmHg, atm"):
        plotting.set_pressure_unit("torr")


def test_the_coefficients_per_the_datas_unit_give_the_same_curve(models):
    from dak.stats.regression import coefficient_table, coefficients_in_unit

    table = coefficient_table(models)
    per_psi = coefficients_in_unit(table, "psi")
    psi = 14.503773773  # psi per bar
    row, bar_row = per_psi.iloc[3], table.iloc[3]
    for p_bar in (0.2, 0.7):
        in_bar = sum(bar_row[f"b{k}"] * p_bar**k for k in range(3))
        assert np.isclose(sum(row[f"b{k}"] * (p_bar * psi) ** k for k in range(3)), in_bar, rtol=1e-8)
    assert (per_psi[["adj_r2", "S"]] == table[["adj_r2", "S"]]).all().all()
