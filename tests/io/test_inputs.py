"""Raw data integrity and the loaders' schema checks."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

import dak
from dak.core.exceptions import DataError
from dak.io.config import DATA_DIR
from table2_edits import TABLE2, replace_cell, write_lines


def test_raw_files_match_their_checksums():
    lines = (DATA_DIR / "SHA256SUMS").read_text().splitlines()
    assert len(lines) == 11
    for line in lines:
        digest, name = line.split()
        assert hashlib.sha256((DATA_DIR / name).read_bytes()).hexdigest() == digest, name


def test_every_data_file_is_listed_in_the_checksums():
    listed = {line.split()[1] for line in (DATA_DIR / "SHA256SUMS").read_text().splitlines()}
    present = {str(p.relative_to(DATA_DIR)) for p in DATA_DIR.rglob("*") if p.suffix in (".csv", ".json")}
    assert present == listed


def test_transcription_counts(angles, validation, geometry):
    assert len(angles) == 13 * 7
    assert sorted(angles["pressure_bar"].unique().round(1)) == [round(0.1 * i, 1) for i in range(13)]
    assert len(validation) == 28
    assert sorted(validation["pressure_bar"].unique()) == [0.3, 0.6, 0.9, 1.1]
    assert geometry.lengths_mm == (8.5,) * 6 + (10.75,)
    assert geometry.n_chambers == 7
    assert len(dak.load_paper_reported("table3")) == 14
    assert len(dak.load_paper_reported("tables4_7_estimates")) == 28


def test_printed_mre_mae_rows_are_the_means_of_their_columns():
    printed = dak.load_paper_reported("tables4_7_estimates")
    summary = dak.load_paper_reported("tables4_7_summary").set_index("pressure_bar")
    recomputed = dak.validation_summary(printed).set_index("pressure_bar")
    assert np.abs(summary - recomputed).to_numpy().max() < 0.01


def test_angles_are_cumulative(angles):
    wide = dak.io.inputs.angles_wide(angles).drop(columns="pressure_bar").to_numpy()
    assert (np.diff(wide, axis=1) >= 0).all()


def test_long_and_wide_forms_load_identically(tmp_path, angles):
    long_csv = tmp_path / "long.csv"
    angles[["pressure_bar", "chamber", "phi_deg"]].to_csv(long_csv, index=False)
    again = dak.load_angles(long_csv)
    assert again.equals(angles)


# -- bad input -------------------------------------------------------------------------
def _write(tmp_path: Path, lines: list[str], name: str = "angles.csv") -> Path:
    return write_lines(tmp_path, lines, name)


@pytest.mark.parametrize(
    ("lines", "row", "column", "fragment"),
    [
        (replace_cell(3, 4, "abc"), 3, "phi4_deg", "'abc' is not a finite number"),
        (replace_cell(5, 2, ""), 5, "phi2_deg", "missing value"),
        (replace_cell(5, 2, "NaN"), 5, "phi2_deg", "missing value"),
        (replace_cell(2, 0, "-0.1"), 2, "pressure_bar", "negative pressure"),
        (replace_cell(4, 0, "0.2"), 4, "pressure_bar", "duplicate pressure 0.2"),
    ],
    ids=["non-numeric", "empty", "nan", "negative", "duplicate"],
)
def test_bad_cells_name_file_row_and_column(tmp_path, lines, row, column, fragment):
    path = _write(tmp_path, lines)
    with pytest.raises(DataError) as info:
        dak.load_angles(path)
    err = info.value
    assert (err.path, err.row, err.column) == (str(path), row, column)
    message = str(err)
    assert fragment in message and str(path) in message and f"row {row}" in message and column in message
    assert sorted(p.name for p in tmp_path.iterdir()) == ["angles.csv"]  # nothing written


def test_missing_column(tmp_path):
    lines = [",".join(c for i, c in enumerate(line.split(",")) if i != 3) for line in TABLE2]
    with pytest.raises(DataError, match="missing column 'phi3_deg'"):
        dak.load_angles(_write(tmp_path, lines))


def test_misspelt_column(tmp_path):
    lines = list(TABLE2)
    lines[0] = lines[0].replace("pressure_bar", "presure_bar")
    with pytest.raises(DataError, match="missing column 'pressure_bar'"):
        dak.load_angles(_write(tmp_path, lines))


def test_wrong_chamber_count(tmp_path):
    with pytest.raises(DataError, match="7 chambers but 5 are expected"):
        dak.load_angles(DATA_DIR / "table2_angles.csv", n_chambers=5)


def test_fit_rejects_geometry_with_other_chamber_count(angles):
    geometry = dak.core.geometry.geometry_from_dict({"base_mm": [0, 0], "lengths_mm": [1.0, 2.0]})
    with pytest.raises(DataError, match="7 chambers but the geometry has 2 links"):
        dak.fit(angles, geometry=geometry)


def test_empty_file(tmp_path):
    with pytest.raises(DataError, match="empty"):
        dak.load_angles(_write(tmp_path, [""]))


def test_header_only(tmp_path):
    with pytest.raises(DataError, match="no data rows"):
        dak.load_angles(_write(tmp_path, TABLE2[:1]))


def test_missing_file(tmp_path):
    with pytest.raises(DataError, match="cannot read file"):
        dak.load_angles(tmp_path / "nope.csv")


@pytest.mark.parametrize(
    ("payload", "fragment"),
    [
        ({"lengths_mm": [1.0]}, "missing key 'base_mm'"),
        ({"base_mm": [0, 0], "lengths_mm": [1.0, 0.0]}, "entry 2 (0.0) is not positive"),
        ({"base_mm": [0, 0], "lengths_mm": [1.0, -2.0]}, "entry 2 (-2.0) is not positive"),
        ({"base_mm": [0], "lengths_mm": [1.0]}, "two finite numbers"),
        ({"base_mm": [0, 0], "lengths_mm": []}, "non-empty list"),
        ({"base_mm": [0, 0], "lengths_mm": ["a"]}, "not a finite number"),
    ],
)
def test_bad_geometry(tmp_path, payload, fragment):
    path = tmp_path / "geometry.json"
    path.write_text(json.dumps(payload))
    with pytest.raises(DataError) as info:
        dak.load_geometry(path)
    assert fragment in str(info.value) and str(path) in str(info.value)


def test_bad_validation_row(tmp_path):
    lines = (DATA_DIR / "validation_markers.csv").read_text().splitlines()
    lines[9] = "0.6,3,39.82,x"
    path = _write(tmp_path, lines, "markers.csv")
    with pytest.raises(DataError) as info:
        dak.load_validation(path)
    assert (info.value.row, info.value.column) == (9, "y_mm")


def test_duplicate_marker(tmp_path):
    lines = (DATA_DIR / "validation_markers.csv").read_text().splitlines()
    lines.append(lines[1])
    with pytest.raises(DataError, match="joint 1 at 0.3 bar appears twice"):
        dak.load_validation(_write(tmp_path, lines, "markers.csv"))


def test_marker_joint_beyond_geometry(tmp_path):
    lines = (DATA_DIR / "validation_markers.csv").read_text().splitlines() + ["0.3,8,1.0,1.0"]
    with pytest.raises(DataError, match="joint 8 out of range"):
        dak.load_validation(_write(tmp_path, lines, "markers.csv"), n_chambers=7)
