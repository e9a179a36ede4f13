"""The record of the paper's build: a build on another CPU passes it, a real change does not (issue 29)."""

from __future__ import annotations

import shutil

import matplotlib
import numpy as np
import pandas as pd
import pytest
from PIL import Image

from dak.io.precision import written_precision
from dak.report.record import (
    COMPUTED,
    MEASURED,
    RECORD_DIR,
    TOLERANCES,
    check_record,
    main,
    table_differences,
    tolerance_for,
    write_record,
)
from dak.viz import style

matplotlib.use("Agg")


def _figure(folder, shift_deg: float = 0.0, label: str = "M2") -> None:
    """A figure as the report draws one (its PDF and PNG), with a curve that a real change would move."""
    style.use_style()
    fig, ax = style.figure()
    p = np.linspace(0, 1.2, 50)
    ax.plot(p, 80 * p + shift_deg, label=label)
    ax.plot(p, 60 * p**2, label="M1")
    ax.legend()
    style.savefig(fig, "fits", folder, formats=("pdf", "png"))
    matplotlib.pyplot.close(fig)


def _build(folder, **figure):
    """A small build: two tables of two kinds, a figure, a thumbnail."""
    tables = folder / "tables"
    tables.mkdir(parents=True)
    table3 = pd.DataFrame({"angle": ["phi1", "phi2"], "b1": [124.2081234, 37.0001], "S": [1.25, 5.06], "n": [13, 13]})
    table3.to_csv(tables / "table3.csv", index=False)
    photo = pd.DataFrame({"image": ["a.jpg"], "max_error_mm": [0.0936], "mean_error_mm": [0.0386]})
    photo.to_csv(tables / "photo_accuracy.csv", index=False)
    _figure(folder, **figure)
    (folder / "html" / "thumbs").mkdir(parents=True)
    shutil.copyfile(folder / "figures" / "fits.png", folder / "html" / "thumbs" / "02-regression.png")
    return folder


@pytest.fixture
def recorded(tmp_path):
    build = _build(tmp_path / "build")
    write_record(build, tmp_path / "record")
    return build, tmp_path / "record"


def test_a_build_is_its_own_record_and_another_cpus_last_digits_pass(recorded, tmp_path):
    build, record = recorded
    assert check_record(build, record) == []
    assert (record / "FILES").read_text().split() == [
        "figures/fits.pdf",
        "figures/fits.png",
        "html/thumbs/02-regression.png",
        "tables/photo_accuracy.csv",
        "tables/table3.csv",
    ]
    # what another CPU does: the last digits of every float, a grey level on a few antialiased pixels
    table = pd.read_csv(build / "tables" / "table3.csv")
    table[["b1", "S"]] *= 1 + 3e-14
    table.to_csv(build / "tables" / "table3.csv", index=False)
    pixels = np.asarray(Image.open(build / "figures" / "fits.png").convert("RGB")).astype(int)
    rng = np.random.default_rng(29)
    noisy = pixels + rng.integers(-1, 2, pixels.shape) * (rng.random(pixels.shape[:2]) < 0.01)[..., None]
    Image.fromarray(np.clip(noisy, 0, 255).astype(np.uint8)).save(build / "figures" / "fits.png")
    assert check_record(build, record) == []


def test_a_real_change_of_a_table_is_caught_naming_file_row_and_column(recorded):
    build, record = recorded
    table = pd.read_csv(build / "tables" / "table3.csv")
    table.loc[1, "b1"] += 1e-3  # the paper's last printed digit
    table.loc[0, "angle"] = "phi0"
    table.to_csv(build / "tables" / "table3.csv", index=False)
    lines = check_record(build, record)
    assert len(lines) == 2
    assert lines[0].startswith("tables/table3.csv row 1 column angle: 'phi0', recorded 'phi1'")
    assert lines[1].startswith("tables/table3.csv row 2 column b1: 37.0011")


def test_a_real_change_of_a_figure_is_caught(recorded, tmp_path):
    build, record = recorded
    _figure(build, shift_deg=0.5)  # a curve moved by half a degree on a 0-100 deg axis
    moved = check_record(build, record)
    assert len(moved) == 1 and moved[0].startswith("figures/fits.png: differs from its record by RMS")
    _figure(build, label="M3")  # the same curves, another label
    assert len(check_record(build, record)) == 1


def test_a_file_gone_or_new_is_caught(recorded):
    build, record = recorded
    (build / "tables" / "photo_accuracy.csv").rename(build / "tables" / "photo_accuracy_v2.csv")
    assert check_record(build, record) == [
        "tables/photo_accuracy.csv: recorded, but the build did not write it",
        "tables/photo_accuracy_v2.csv: written, but not in the record",
    ]


def test_measured_tables_have_room_for_the_pixels_and_computed_ones_do_not():
    recorded = pd.DataFrame({"max_error_mm": [0.0936]})
    another_cpu = pd.DataFrame({"max_error_mm": [0.0936 + 3e-6]})  # seen between two CPUs (notebook 10)
    assert table_differences(another_cpu, recorded, "photo_accuracy") == []
    assert table_differences(another_cpu, recorded, "validation") != []  # a closed form moves by 1e-13, not this
    assert tolerance_for("photo_accuracy") is MEASURED and tolerance_for("table3") is COMPUTED


def test_the_committed_record_is_complete_and_catches_a_change_of_table_3():
    listed = (RECORD_DIR / "FILES").read_text().split()
    tables = sorted(p.name for p in (RECORD_DIR / "tables").glob("*.csv"))
    assert tables == sorted(name.split("/")[-1] for name in listed if name.startswith("tables/"))
    for name in listed:  # every PDF has its PNG, which the record compares
        if name.endswith(".pdf"):
            assert name[:-4] + ".png" in listed, name
    for pattern in TOLERANCES:  # no stale pattern: each names a recorded table
        assert any(pd.Series(tables).str.fullmatch(pattern.replace("*", ".*") + r"\.csv")), pattern
    table3 = pd.read_csv(RECORD_DIR / "tables" / "table3.csv")
    assert written_precision(table3).equals(table3)  # recorded as written: each quantity at its precision
    numbers = table3.select_dtypes("float").columns
    nudged, changed = table3.copy(), table3.copy()
    nudged[numbers] *= 1 + 1e-13
    changed.loc[3, numbers[0]] += 1e-3
    assert table_differences(nudged, table3, "table3") == []
    assert len(table_differences(changed, table3, "table3")) == 1


def test_the_command_line_checks_and_records(recorded, tmp_path, capsys, monkeypatch):
    build, record = recorded
    monkeypatch.setattr("dak.report.record.RECORD_DIR", record)
    assert main(["check", str(build)]) == 0
    (build / "tables" / "table3.csv").write_text("angle,b1\nphi1,1\n")
    assert main(["check", str(build)]) == 1
    err = capsys.readouterr().err
    assert "tables/table3.csv: columns" in err and "1 difference(s) from the record" in err
