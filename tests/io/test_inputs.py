"""Raw data integrity and the loaders' schema checks."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
from table2_edits import TABLE2, replace_cell, write_lines

import dak
from dak.core.exceptions import DataError
from dak.io.config import DATA_DIR


def test_raw_files_match_their_checksums():
    lines = (DATA_DIR / "SHA256SUMS").read_text().splitlines()
    assert len(lines) == 61  # the paper's files and the examples (outline/: nine photographs, IMAGES.csv, FRAME.json)
    for line in lines:
        digest, name = line.split()
        assert hashlib.sha256((DATA_DIR / name).read_bytes()).hexdigest() == digest, name


def test_every_data_file_is_listed_in_the_checksums():
    listed = {line.split()[1] for line in (DATA_DIR / "SHA256SUMS").read_text().splitlines()}
    present = {
        str(p.relative_to(DATA_DIR)) for p in DATA_DIR.rglob("*") if p.suffix in (".csv", ".json", ".jpg", ".mp4")
    }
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
    ],
    ids=["non-numeric", "empty", "nan", "negative"],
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


# -- inputs as labs write them ---------------------------------------------------------------
def test_trials_may_carry_any_label(tmp_path):
    rows = ["pressure_bar,chamber,phi_deg,trial"]
    for label, offset in (("run-B", 0.1), ("2026-03-01", 0.0), ("run-A", -0.1)):
        rows += [f"{p},1,{10 * p + offset:.3f},{label}" for p in (0.0, 0.5, 1.0, 1.5)]
    angles = dak.load_angles(write_lines(tmp_path, rows, "trials.csv"))
    assert list(angles["trial"].unique()) == ["run-B", "2026-03-01", "run-A"]  # in the order they first appear
    assert len(angles) == 12
    model = dak.fit(angles, order=1, geometry=dak.core.geometry_from_dict({"base_mm": [0, 0], "lengths_mm": [5.0]}))
    assert model.statistics[0]["n_obs"] == 12
    rows.append("1.0,1,10.2,run-A")  # a second observation at 1.0 bar in run-A: a replicate, kept
    assert len(dak.load_angles(write_lines(tmp_path, rows, "trials.csv"))) == 13


def test_pressure_in_kpa_is_converted_exactly(tmp_path, angles):
    lines = ["pressure_kpa" + TABLE2[0][len("pressure_bar") :]]
    for line in TABLE2[1:]:
        bar, rest = line.split(",", 1)
        lines.append(f"{round(float(bar) * 100):d},{rest}")  # 0.3 bar is written 30 kPa
    kpa = dak.load_angles(write_lines(tmp_path, lines, "kpa.csv"))
    assert kpa.attrs["pressure_unit"] == "kpa"
    # 30 kPa is 3/10 bar exactly, whose nearest double is what "0.3" parses to
    assert kpa["pressure_bar"].tolist() == angles["pressure_bar"].tolist()
    assert kpa.drop(columns="pressure_bar").equals(angles.drop(columns="pressure_bar"))


def test_pressure_in_psi_is_converted_by_the_exact_definition(tmp_path):
    path = write_lines(tmp_path, ["pressure_psi,phi1_deg", "0,0", "14.5,30", "29,50"], "psi.csv")
    angles = dak.load_angles(path)
    # 1 psi = 0.45359237 kg x 9.80665 m/s^2 / (0.0254 m)^2 = 6894.757293168361 Pa (NIST SP 811)
    np.testing.assert_allclose(
        angles["pressure_bar"], [0.0, 14.5 * 0.06894757293168361, 29 * 0.06894757293168361], rtol=1e-15
    )
    assert angles.attrs["pressure_unit"] == "psi"
    bad = write_lines(tmp_path, ["pressure_psi,phi1_deg", "0,0", "-1,30"], "bad_psi.csv")
    with pytest.raises(DataError) as info:
        dak.load_angles(bad)
    assert (info.value.row, info.value.column) == (2, "pressure_psi")


def test_two_pressure_columns_are_refused(tmp_path):
    path = write_lines(tmp_path, ["pressure_bar,pressure_kpa,phi1_deg", "0,0,0", "1,100,5"], "two.csv")
    with pytest.raises(DataError, match="two pressure columns"):
        dak.load_angles(path)


def test_validation_markers_in_kpa(tmp_path, validation):
    lines = (DATA_DIR / "validation_markers.csv").read_text().splitlines()
    out = ["pressure_kpa" + lines[0][len("pressure_bar") :]]
    out += [f"{round(float(line.split(',')[0]) * 100)},{line.split(',', 1)[1]}" for line in lines[1:]]
    markers = dak.load_validation(write_lines(tmp_path, out, "markers.csv"))
    assert markers.equals(validation)


def test_the_papers_files_are_recognised_by_checksum_wherever_they_are(tmp_path):
    from dak.io.config import ANGLES_CSV, GEOMETRY_JSON, VALIDATION_CSV

    copies = {}
    for source in (ANGLES_CSV, GEOMETRY_JSON, VALIDATION_CSV):
        copies[source.name] = tmp_path / f"copy_of_{source.name}"
        copies[source.name].write_bytes(source.read_bytes())
    inputs = dak.load_inputs(copies["table2_angles.csv"], copies["geometry.json"])
    assert inputs.is_paper_data and inputs.validation is not None  # the paper's markers go with the paper's finger
    assert dak.load_inputs(ANGLES_CSV, GEOMETRY_JSON, copies["validation_markers.csv"]).is_paper_data
    edited = tmp_path / "edited.csv"
    edited.write_text(ANGLES_CSV.read_text().replace("4.85", "4.86"))
    other = dak.load_inputs(edited, GEOMETRY_JSON)
    assert not other.is_paper_data and other.validation is None


# -- files as other tools save them ----------------------------------------------------------------------
def test_a_byte_order_mark_is_not_content(tmp_path, angles, geometry):
    csv = tmp_path / "bom.csv"
    csv.write_bytes(b"\xef\xbb\xbf" + (DATA_DIR / "table2_angles.csv").read_bytes())
    json_file = tmp_path / "bom.json"
    json_file.write_bytes(b"\xef\xbb\xbf" + (DATA_DIR / "geometry.json").read_bytes())
    assert dak.load_angles(csv).equals(angles)
    assert dak.load_geometry(json_file) == geometry


@pytest.mark.parametrize(("separator", "said"), [(";", "semicolon-separated"), ("\t", "tab-separated")])
def test_a_csv_with_another_separator_is_read_and_says_so(tmp_path, separator, said, angles):
    path = tmp_path / "other.csv"
    path.write_text("\n".join(line.replace(",", separator) for line in TABLE2) + "\n")
    read = dak.load_angles(path)
    assert read.drop(columns=[]).equals(angles) and said in read.attrs["read_as"]


def test_a_german_locale_file_is_read_and_a_row_of_another_width_is_refused_with_its_line(tmp_path, angles):
    """Semicolons and decimal commas, as a spreadsheet in a comma locale saves them; then the same file with its
    semicolons turned to commas, which made every row one field longer than the header: the columns shifted."""
    german = tmp_path / "german.csv"
    german.write_text("\n".join(line.replace(",", ";").replace(".", ",") for line in TABLE2) + "\n")
    read = dak.load_angles(german)
    assert read.equals(angles) and "decimal commas" in read.attrs["read_as"]
    shifted = tmp_path / "shifted.csv"
    shifted.write_text(german.read_text().replace(";", ","))
    with pytest.raises(DataError, match=r"line 2 has \d+ fields, more than the header's 8.*decimal commas\?"):
        dak.load_angles(shifted)
    short = tmp_path / "short.csv"
    lines = TABLE2[:3] + [TABLE2[3].rsplit(",", 1)[0]] + TABLE2[4:]
    short.write_text("\n".join(lines) + "\n")
    with pytest.raises(DataError, match="line 4 has 7 fields, fewer than the header's 8"):
        dak.load_angles(short)
    pipes = tmp_path / "pipes.csv"
    pipes.write_text("\n".join(line.replace(",", "|") for line in TABLE2) + "\n")
    with pytest.raises(DataError, match="one column only: .*save the file as CSV"):
        dak.load_angles(pipes)


def test_pressure_units_are_not_case_sensitive_and_messages_use_the_files_unit(tmp_path):
    path = tmp_path / "kpa.csv"
    path.write_text("pressure_kPa,chamber,phi_deg\n0,1,0\n10,1,5\n20,1,9\n30,1,12\n")
    angles = dak.load_angles(path)
    assert angles.attrs["pressure_unit"] == "kpa" and angles["pressure_bar"].tolist() == [0.0, 0.1, 0.2, 0.3]
    path.write_text("pressure_KPA,chamber,phi_deg\n0,1,0\n10,1,5\n10,1,9\n30,1,12\n")
    assert dak.load_angles(path)["pressure_bar"].tolist() == [0.0, 0.1, 0.1, 0.3]  # replicates at 10 kPa
    path.write_text("pressure_psi,chamber,phi_deg\n0,1,0\n-1.5,1,5\n")
    with pytest.raises(DataError, match="negative pressure -1.5 psi"):
        dak.load_angles(path)


def test_a_geometry_key_the_schema_does_not_have_is_refused(tmp_path):
    path = tmp_path / "g.json"
    path.write_text('{"base_mm": [0, 0], "lengths_mm": [10, 10], "units": "cm"}')
    with pytest.raises(DataError, match="unknown key 'units'"):
        dak.load_geometry(path)
    path.write_text('{"base_mm": [0, 0], "lengths_mm": [10, 10], "name": 3}')
    with pytest.raises(DataError, match="'name' must be text"):
        dak.load_geometry(path)


def test_a_sweeps_markers_keep_their_unit_and_refuse_a_branch_that_is_not_one(tmp_path):
    """load_validation on a video sweep's MARKERS.csv set no pressure unit, and took any branch."""
    csv = "pressure_kpa,joint,x_mm,y_mm,time_s,branch,frame\n10,1,1,2,0.0,inflate,0\n10,2,1,2,0.0,inflate,0\n"
    (tmp_path / "sweep.csv").write_text(csv)
    assert dak.load_validation(tmp_path / "sweep.csv").attrs["pressure_unit"] == "kpa"
    (tmp_path / "bad.csv").write_text(csv.replace("inflate,0\n10,2", "sideways,0\n10,2"))
    with pytest.raises(DataError, match=r"row 1 \(line 2\), column 'branch': branch 'sideways' is not one of"):
        dak.load_validation(tmp_path / "bad.csv")


def test_the_papers_data_load_by_name_and_a_loader_needs_a_file():
    """``dak.paper.angles()`` (and ``.geometry()``, ``.validation()``) are the one place the paper's files are read
    without naming one; a loader called with no file is a mistake, not a quiet switch to the paper's finger."""
    from dak.io.config import ANGLES_CSV

    assert dak.paper.angles().equals(dak.load_angles(ANGLES_CSV))
    assert dak.paper.geometry().n_chambers == 7 and len(dak.paper.validation()) == 28
    for loader in (dak.load_angles, dak.load_geometry, dak.load_validation):
        with pytest.raises(TypeError):
            loader()
