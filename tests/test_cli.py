"""The command line: fit, shape, report; the model file; bad input."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from cli_run import run, run_process
from scipy import stats
from table2_edits import TABLE2, replace_cell, write_lines

import dak
from dak.core.modelfile import SCHEMA_VERSION, load_model, save_model
from dak.io.config import DATA_DIR
from dak.synthetic import default_coefficients, make_angles, make_geometry

PAPER_ANGLES = DATA_DIR / "table2_angles.csv"
PAPER_GEOMETRY = DATA_DIR / "geometry.json"


def write_synthetic(folder: Path, n: int, seed: int = 1, trials: int = 2) -> tuple[Path, Path, np.ndarray]:
    coef = default_coefficients(n)
    angles = make_angles(coef, noise_sd_deg=0.5, trials=trials, seed=seed)
    angles_csv = folder / f"angles_{n}.csv"
    angles.to_csv(angles_csv, index=False)
    geometry_json = folder / f"geometry_{n}.json"
    geometry_json.write_text(json.dumps(make_geometry(n, 8.0, (5.0, 1.0)).to_dict()))
    return angles_csv, geometry_json, coef


# -- synthetic actuators -------------------------------------------------------------------------
@pytest.mark.parametrize("n", [1, 3, 7, 12])
def test_fit_and_shape_on_synthetic_actuators(tmp_path, n):
    angles_csv, geometry_json, coef = write_synthetic(tmp_path, n, seed=n)
    model_json = tmp_path / "model.json"
    result = run("fit", angles_csv, "--geometry", geometry_json, "-o", model_json)
    assert result.returncode == 0, result.stderr
    model = load_model(model_json)
    assert model.n_chambers == n and model.orders == (2,) * n
    shape = run("shape", model_json, "--pressure", 0.25, 0.8)
    assert shape.returncode == 0, shape.stderr
    table = pd.read_csv(io.StringIO(shape.stdout))
    assert list(table.columns) == ["pressure_bar", "joint", "x_mm", "y_mm", "phi_deg", "q_deg"]
    assert len(table) == 2 * (n + 1)
    expected = dak.joint_positions(model.angles(np.array([0.25, 0.8])), model.geometry.lengths_array(), (5.0, 1.0))
    # printed at 1e-9 mm (dak.io.precision): within half of that of the joints computed here
    np.testing.assert_allclose(table[["x_mm", "y_mm"]].to_numpy().reshape(2, n + 1, 2), expected, rtol=0, atol=5e-10)
    assert table.loc[table["joint"] == 0, "phi_deg"].isna().all()


def test_fit_recovers_known_coefficients_within_their_confidence_intervals(tmp_path):
    """Over 23 synthetic chambers (N = 1, 3, 7, 12), the 95 % CIs cover the true coefficients as they should."""
    inside95, inside_wide, total = 0, 0, 0
    for n in (1, 3, 7, 12):
        coef = default_coefficients(n)
        angles = make_angles(coef, noise_sd_deg=0.5, trials=2, seed=100 + n)
        model = dak.fit(angles, order=2, geometry=make_geometry(n))
        for j, result in enumerate(model.fits):
            ci95 = result.conf_int(0.05).to_numpy()
            ci_wide = result.conf_int(1e-4).to_numpy()
            inside95 += int(((ci95[:, 0] <= coef[j]) & (coef[j] <= ci95[:, 1])).sum())
            inside_wide += int(((ci_wide[:, 0] <= coef[j]) & (coef[j] <= ci_wide[:, 1])).sum())
            total += 3
    # every coefficient within its 99.99 % interval, and 95 % coverage not implausibly low
    assert inside_wide == total
    assert stats.binom.cdf(inside95, total, 0.95) > 0.001, (inside95, total)


def test_repeated_trials_are_fitted_as_observations(tmp_path):
    angles = make_angles(default_coefficients(3), trials=3, seed=5)
    model = dak.fit(angles, geometry=make_geometry(3))
    assert [s["n_obs"] for s in model.statistics] == [39, 39, 39]


def test_order_auto(tmp_path):
    angles_csv, geometry_json, _ = write_synthetic(tmp_path, 3)
    out = tmp_path / "auto.json"
    assert run("fit", angles_csv, "--geometry", geometry_json, "--order", "auto", "-o", out).returncode == 0
    doc = json.loads(out.read_text())
    assert doc["source"]["order_selection"].startswith("auto")
    # the forward selection by nested F-tests at 5 %, done here with numpy's least squares and scipy's F law
    from scipy import stats

    angles = pd.read_csv(angles_csv)
    for j, entry in enumerate(doc["angles"], start=1):
        sub = angles[angles["chamber"] == j]
        p, y = sub["pressure_bar"].to_numpy(), sub["phi_deg"].to_numpy()
        rss = {k: float(np.linalg.lstsq(np.vander(p, k + 1, increasing=True), y, rcond=None)[1][0]) for k in (1, 2, 3)}
        order = 1
        for k in (2, 3):
            dof = len(p) - k - 1
            f = (rss[k - 1] - rss[k]) / (rss[k] / dof)
            if stats.f.sf(f, 1, dof) >= 0.05:
                break
            order = k
        assert entry["order"] == order, (j, entry["order"], order)
        b = np.linalg.lstsq(np.vander(p, order + 1, increasing=True), y, rcond=None)[0]
        np.testing.assert_allclose(entry["coefficients"][: order + 1], b, rtol=1e-8, atol=1e-9)


# -- the paper's data through the command line -----------------------------------------------------
def test_fit_save_load_shape_is_bit_identical(tmp_path, model_m2):
    path = save_model(model_m2, tmp_path / "m.json")
    loaded = load_model(path)
    p = np.linspace(0, 1.2, 997)
    assert np.array_equal(loaded.shape(p), model_m2.shape(p))
    assert np.array_equal(loaded.angles(p), model_m2.angles(p))
    assert loaded.pressure_range_bar == model_m2.pressure_range_bar


def test_model_file_is_self_describing(tmp_path):
    out = tmp_path / "paper.json"
    assert run("fit", PAPER_ANGLES, "--geometry", PAPER_GEOMETRY, "-o", out).returncode == 0
    doc = json.loads(out.read_text())
    assert doc["schema"] == "dak-model" and doc["schema_version"] == SCHEMA_VERSION
    assert doc["pressure_range_bar"] == [0.0, 1.2]
    assert doc["geometry"]["lengths_mm"] == [8.5] * 6 + [10.75]
    assert {"adj_r2", "S"} <= set(doc["angles"][0]["statistics"])
    import hashlib

    assert doc["source"]["angles_sha256"] == hashlib.sha256(PAPER_ANGLES.read_bytes()).hexdigest()


@pytest.mark.slow
@pytest.mark.xdist_group("report")
def test_paper_data_through_the_cli_match_the_notebooks(tmp_path, built_report):
    notebook = pd.read_csv(built_report / "tables" / "validation.csv")
    model_json = tmp_path / "paper.json"
    assert run("fit", PAPER_ANGLES, "--geometry", PAPER_GEOMETRY, "-o", model_json).returncode == 0
    shape = run("shape", model_json, "--pressure", 0.3, 0.6, 0.9, 1.1)
    cli = pd.read_csv(io.StringIO(shape.stdout))
    merged = notebook.merge(cli, on=["pressure_bar", "joint"])
    assert len(merged) == 28
    # the same joints, each table at its written precision (x_mm to 1e-9 mm, Ax_est to 12 digits)
    np.testing.assert_allclose(merged["Ax_est"], merged["x_mm"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(merged["Ay_est"], merged["y_mm"], rtol=0, atol=1e-9)


def test_load_model_needs_only_numpy(tmp_path, model_m2):
    path = save_model(model_m2, tmp_path / "m.json")
    code = (
        "import sys, dak; m = dak.load_model(sys.argv[1]); m.shape(0.5); "
        "print(','.join(x for x in ('pandas', 'statsmodels', 'matplotlib', 'scipy') if x in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


# -- help --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("command", [[], ["fit"], ["shape"], ["measure"], ["export"], ["report"]])
def test_help_has_an_example(command):
    result = run(*command, "--help")
    assert result.returncode == 0
    assert "example" in result.stdout


# -- bad input ---------------------------------------------------------------------------------------
def _bad_file(tmp_path: Path, lines: list[str], name: str = "bad.csv") -> Path:
    return write_lines(tmp_path, lines, name)


BAD_ANGLES = {
    "missing column": (
        [",".join(c for k, c in enumerate(line.split(",")) if k != 3) for line in TABLE2],
        None,
        "phi3_deg",
    ),
    "misspelt column": ([TABLE2[0].replace("phi3_deg", "ph3_deg")] + TABLE2[1:], None, None),
    "non-numeric": (replace_cell(4, 2, "x1"), 4, "phi2_deg"),
    "nan": (replace_cell(6, 5, "nan"), 6, "phi5_deg"),
    "negative pressure": (replace_cell(2, 0, "-0.1"), 2, "pressure_bar"),
    "empty file": ([], None, None),
}


@pytest.mark.parametrize("case", list(BAD_ANGLES))
def test_bad_angle_files(tmp_path, case):
    lines, row, column = BAD_ANGLES[case]
    bad = _bad_file(tmp_path, lines)
    out = tmp_path / "model.json"
    result = (
        run_process("fit", bad, "--geometry", PAPER_GEOMETRY, "-o", out)
        if case == "non-numeric"
        else run("fit", bad, "--geometry", PAPER_GEOMETRY, "-o", out)
    )
    assert result.returncode == 2
    message = result.stderr.strip()
    assert len(message.splitlines()) == 1 and "Traceback" not in message
    assert str(bad) in message
    if row is not None:
        assert f"row {row}" in message
    if column is not None:
        assert column in message
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv"]


def test_three_cycles_in_one_file_without_a_trial_column_are_replicates(tmp_path):
    """Repeated measurements at one pressure were refused as 'duplicate pressure' (issue 31): they are replicates,
    every one fitted, and what the lack-of-fit test needs."""
    from dak.stats.selection import lack_of_fit
    from dak.synthetic import make_geometry

    rng = np.random.default_rng(31)
    p = np.tile(np.linspace(0.0, 1.0, 6), 3)  # three cycles, one after the other, no trial column
    lines = ["pressure_kpa,chamber,phi_deg"]
    for j in (1, 2):
        phi = 40 * j * p - 12 * j * p**2 + rng.normal(0, 0.3, p.size)
        lines += [f"{100 * x:g},{j},{y:.4f}" for x, y in zip(p, phi)]
    (tmp_path / "cycles.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "g.json").write_text(json.dumps(make_geometry(2).to_dict()))
    result = run("fit", tmp_path / "cycles.csv", "--geometry", tmp_path / "g.json", "-o", tmp_path / "m.json")
    assert result.returncode == 0, result.stderr
    assert json.loads((tmp_path / "m.json").read_text())["source"]["n_observations"] == 36
    model = dak.fit(dak.load_angles(tmp_path / "cycles.csv"), make_geometry(2), order=1)
    table = lack_of_fit(model)
    assert list(table["df_pure_error"]) == [12, 12] and list(table["df_lack_of_fit"]) == [4, 4]
    assert (table["p_value"] < 1e-3).all()  # a straight line misses the bend of a quadratic


def test_chamber_count_must_match_the_geometry(tmp_path):
    geometry = tmp_path / "g.json"
    geometry.write_text('{"base_mm": [0, 0], "lengths_mm": [10, 10, 10]}')
    result = run("fit", PAPER_ANGLES, "--geometry", geometry, "-o", tmp_path / "m.json")
    # the geometry is the file with the link too few: it is named, with both counts
    assert (
        result.returncode == 2
        and f"{geometry}: 'lengths_mm' has 3 links but table2_angles.csv has 7 chambers" in result.stderr
    )
    assert not (tmp_path / "m.json").exists()


@pytest.mark.parametrize("lengths", ["[8.5, 0, 8.5, 8.5, 8.5, 8.5, 10.75]", "[8.5, -1, 8.5, 8.5, 8.5, 8.5, 10.75]"])
def test_lengths_must_be_positive(tmp_path, lengths):
    geometry = tmp_path / "g.json"
    geometry.write_text(f'{{"base_mm": [0, 0], "lengths_mm": {lengths}}}')
    result = run("fit", PAPER_ANGLES, "--geometry", geometry, "-o", tmp_path / "m.json")
    assert result.returncode == 2 and "entry 2" in result.stderr and "not positive" in result.stderr
    assert str(geometry) in result.stderr


def test_unknown_schema_version(tmp_path, model_m2):
    path = save_model(model_m2, tmp_path / "m.json")
    doc = json.loads(path.read_text())
    doc["schema_version"] = 99
    path.write_text(json.dumps(doc))
    result = run("shape", path, "--pressure", 0.5)
    assert result.returncode == 2 and "unknown model schema version 99" in result.stderr and result.stdout == ""


def test_empty_model_file(tmp_path):
    path = tmp_path / "m.json"
    path.write_text("")
    result = run("shape", path, "--pressure", 0.5)
    assert result.returncode == 2 and "empty" in result.stderr


def test_shape_refuses_pressures_outside_the_calibrated_range(tmp_path, model_m2):
    path = save_model(model_m2, tmp_path / "m.json")
    result = run("shape", path, "--pressure", 0.5, 1.4)
    assert result.returncode == 2 and "1.4 bar is outside the calibrated range 0-1.2 bar" in result.stderr
    assert result.stdout == ""
    allowed = run("shape", path, "--pressure", 1.4, "--extrapolate")
    assert allowed.returncode == 0 and "warning" in allowed.stderr


def test_bad_order(tmp_path):
    result = run("fit", PAPER_ANGLES, "--geometry", PAPER_GEOMETRY, "--order", "two", "-o", tmp_path / "m.json")
    assert result.returncode == 2 and "--order" in result.stderr
    assert not (tmp_path / "m.json").exists()


def test_report_rejects_bad_input_before_running_and_leaves_nothing(tmp_path):
    bad = _bad_file(tmp_path, replace_cell(4, 2, "x1"))
    out = tmp_path / "report"
    result = run("report", "--angles", bad, "--geometry", PAPER_GEOMETRY, "--out", out)
    assert result.returncode == 2 and "row 4" in result.stderr
    assert not out.exists()


def test_report_and_python_m_dak_report_are_one_program(tmp_path):
    """The console script ``dak`` and ``python -m dak``: the same help, exit code and message for the same bad input."""
    script = Path(sys.executable).with_name("dak")

    def console(*args):
        return subprocess.run([script, *map(str, args)], capture_output=True, text=True)

    assert console("report", "--help").stdout == run_process("report", "--help").stdout
    bad = _bad_file(tmp_path, replace_cell(4, 2, "x1"))
    a = run_process("report", "--angles", bad, "--out", tmp_path / "a")
    b = console("report", "--angles", bad, "--out", tmp_path / "b")
    assert a.returncode == b.returncode == 2
    assert a.stderr == b.stderr and "row 4" in a.stderr and "Traceback" not in a.stderr


@pytest.mark.parametrize(("value", "shown"), [("NaN", "nan"), ("Infinity", "inf")])
def test_model_file_with_a_non_finite_coefficient_says_so(tmp_path, model_m2, value, shown):
    path = save_model(model_m2, tmp_path / "m.json")
    text = path.read_text()
    doc = json.loads(text)
    doc["angles"][2]["coefficients"][1] = "__BAD__"
    path.write_text(json.dumps(doc).replace('"__BAD__"', value))
    result = run("shape", path, "--pressure", 0.5)
    assert result.returncode == 2 and result.stdout == ""
    assert str(path) in result.stderr and f"angle 3: coefficient b1 is {shown}, not a finite number" in result.stderr


def test_model_file_with_a_reversed_pressure_range_names_the_file(tmp_path, model_m2):
    path = save_model(model_m2, tmp_path / "m.json")
    doc = json.loads(path.read_text())
    doc["pressure_range_bar"] = [1.2, 0.0]
    path.write_text(json.dumps(doc))
    result = run_process("shape", path, "--pressure", 0.5)
    assert result.returncode == 2 and str(path) in result.stderr and "pressure_range_bar" in result.stderr
    assert "Traceback" not in result.stderr


def test_model_file_records_the_pressure_unit_of_the_data(tmp_path):
    kpa = tmp_path / "kpa.csv"
    kpa.write_text("pressure_kpa,phi1_deg,phi2_deg\n0,0,0\n40,10,15\n80,18,30\n120,24,41\n")
    geometry = tmp_path / "g.json"
    geometry.write_text('{"base_mm": [0, 0], "lengths_mm": [10, 10]}')
    assert run("fit", kpa, "--geometry", geometry, "--order", "1", "-o", tmp_path / "m.json").returncode == 0
    doc = json.loads((tmp_path / "m.json").read_text())
    assert doc["source"]["angles_pressure_unit"] == "kpa" and doc["pressure_range_bar"] == [0.0, 1.2]


def test_shape_prints_the_shape_table(tmp_path, model_m2):
    path = save_model(model_m2, tmp_path / "m.json")
    printed = pd.read_csv(io.StringIO(run("shape", path, "--pressure", 0.3, 1.1).stdout))
    from dak.io.precision import written_precision

    table = dak.shape_table(model_m2, [0.3, 1.1])
    pd.testing.assert_frame_equal(printed, written_precision(table), check_exact=True)  # each quantity at its precision
    pd.testing.assert_frame_equal(printed, table, check_exact=False, rtol=0, atol=5e-10)
    assert max(len(cell) for cell in run("shape", path, "--pressure", 0.3).stdout.replace("\n", ",").split(",")) <= 14


# -- units and messages as a kPa user meets them -----------------------------------------------------------
EXAMPLE = DATA_DIR / "examples"


def _kpa_model(tmp_path: Path) -> Path:
    out = tmp_path / "kpa.json"
    assert run("fit", EXAMPLE / "angles_long.csv", "--geometry", EXAMPLE / "geometry.json", "-o", out).returncode == 0
    return out


def test_shape_takes_kpa_and_psi_and_says_which_unit_a_kpa_model_came_in(tmp_path):
    model = _kpa_model(tmp_path)
    in_bar = run("shape", model, "--pressure", "50")
    assert in_bar.returncode == 2 and in_bar.stderr.count("\n") == 1
    assert "--pressure 50 bar is outside the calibrated range 0-0.8 bar" in in_bar.stderr
    assert "this model's data came in kPa: use --pressure-kpa if 50 is in kPa" in in_bar.stderr
    kpa = run("shape", model, "--pressure-kpa", "50")
    bar = run("shape", model, "--pressure", "0.5")
    assert kpa.returncode == bar.returncode == 0
    a, b = pd.read_csv(io.StringIO(kpa.stdout)), pd.read_csv(io.StringIO(bar.stdout))
    assert list(a.columns)[0] == "pressure_kpa" and (a["pressure_kpa"] == 50).all()
    pd.testing.assert_frame_equal(a.drop(columns="pressure_kpa"), b.drop(columns="pressure_bar"))
    psi = run("shape", model, "--pressure-psi", "7.2519")  # 0.5 bar
    assert psi.returncode == 0 and "pressure_psi" in psi.stdout.splitlines()[0]
    outside = run("shape", model, "--pressure-kpa", "90")
    assert (
        outside.returncode == 2 and "--pressure-kpa 90 kPa is outside the calibrated range 0-80 kPa" in outside.stderr
    )
    assert (
        run("shape", model, "--pressure-kpa", "abc").stderr.strip()
        == "dak shape: error: --pressure-kpa: 'abc' is not a number"
    )


def test_order_zero_is_refused(tmp_path):
    out = tmp_path / "m.json"
    result = run("fit", EXAMPLE / "angles_long.csv", "--geometry", EXAMPLE / "geometry.json", "--order", "0", "-o", out)
    assert result.returncode == 2 and "order 0 is a constant angle, not a model of bending" in result.stderr
    assert not out.exists()
    with pytest.raises(ValueError, match="order must be at least 1"):
        dak.fit(dak.paper.angles(), dak.paper.geometry(), order=0)


def test_an_output_folder_that_does_not_exist_is_a_bad_argument(tmp_path):
    target = tmp_path / "nonexistent" / "dir" / "m.json"
    result = run("fit", EXAMPLE / "angles_long.csv", "--geometry", EXAMPLE / "geometry.json", "-o", target)
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert (
        f"cannot write m.json: the folder {target.parent} does not exist" in result.stderr
        and ".tmp" not in result.stderr
    )
    model = _kpa_model(tmp_path)
    result = run("export", model, "--lang", "c", "-o", tmp_path / "nowhere" / "dak_model.h")
    assert result.returncode == 2 and "the folder" in result.stderr and "does not exist" in result.stderr


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d["units"].update(pressure="kPa"), "'units' 'pressure' is 'kPa', not 'bar'"),
        (lambda d: d["units"].update(angle="rad"), "'units' 'angle' is 'rad', not 'deg'"),
        (
            lambda d: d["angles"][0]["coefficients"].__setitem__(1, "8.99"),
            "angle 1: coefficient b1 is '8.99', not a number",
        ),
        (lambda d: d["angles"][0].update(order="2"), "angle 1: 'order' is '2', not a whole number"),
        (lambda d: d["geometry"].update(units="cm"), "unknown key 'units'"),
        (
            lambda d: d["angles"][0].update(order=3),
            "angle 1: 3 coefficients for order 3, which has 4 (b0..b3)",
        ),
    ],
    ids=["pressure-kpa", "angle-rad", "string-coefficient", "string-order", "geometry-units", "order-3"],
)
def test_a_model_file_in_other_units_or_types_is_refused(tmp_path, model_m2, edit, message):
    path = save_model(model_m2, tmp_path / "m.json")
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc))
    result = run("shape", path, "--pressure", "0.5")
    assert result.returncode == 2 and message in result.stderr and str(path) in result.stderr, result.stderr


def test_a_geometry_with_a_link_too_few_is_named_with_both_counts(tmp_path):
    geometry = tmp_path / "four.json"
    doc = json.loads((EXAMPLE / "geometry.json").read_text())
    doc["lengths_mm"] = doc["lengths_mm"][:-1]
    geometry.write_text(json.dumps(doc))
    for command in (
        ["fit", EXAMPLE / "angles_long.csv", "--geometry", geometry, "-o", tmp_path / "m.json"],
        ["report", "--angles", EXAMPLE / "angles_long.csv", "--geometry", geometry, "--out", tmp_path / "r"],
    ):
        result = run(*command)
        assert result.returncode == 2
        assert f"{geometry}: 'lengths_mm' has 4 links but angles_long.csv has 5 chambers" in result.stderr


def test_written_files_have_the_mode_of_a_plain_open_under_the_umask(tmp_path):
    """Model, markers, C header, handout: 0644 under umask 022 and 0640 under 027, never the 0600 of a temporary file."""
    import os
    import stat

    from dak.teaching import write_handout

    previous = os.umask(0o022)
    try:
        for mask in (0o022, 0o027):
            os.umask(mask)
            folder = tmp_path / f"umask{mask:03o}"
            folder.mkdir()
            model = folder / "m.json"
            assert (
                run("fit", EXAMPLE / "angles_long.csv", "--geometry", EXAMPLE / "geometry.json", "-o", model).returncode
                == 0
            )
            assert run("export", model, "--lang", "c", "-o", folder / "dak_model.h").returncode == 0
            images = DATA_DIR / "examples" / "images"
            measured = run(
                "measure",
                images / "IMAGES.csv",
                "--geometry",
                DATA_DIR / "geometry.json",
                "--frame",
                images / "FRAME.json",
                "-o",
                folder / "markers.csv",
                "--angles-out",
                folder / "angles.csv",
            )
            assert measured.returncode == 0, measured.stderr
            written = [model, folder / "dak_model.h", folder / "markers.csv", folder / "angles.csv"]
            written += write_handout(folder / "handout")
            for path in written:
                assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask, (path, oct(path.stat().st_mode))
    finally:
        os.umask(previous)


def test_shape_writes_a_file_with_o_and_nothing_when_it_refuses(tmp_path, model_m2):
    """``dak shape ... > shape.csv`` left an empty file when it refused; ``-o`` writes only a whole table (issue 31)."""
    path = save_model(model_m2, tmp_path / "m.json")
    ok = run("shape", path, "--pressure", 0.3, 1.1, "-o", tmp_path / "shape.csv")
    assert ok.returncode == 0 and ok.stdout == "" and "wrote" in ok.stderr
    assert (tmp_path / "shape.csv").read_text() == run("shape", path, "--pressure", 0.3, 1.1).stdout
    refused = run("shape", path, "--pressure", 5, "-o", tmp_path / "bad.csv")
    assert refused.returncode == 2 and not (tmp_path / "bad.csv").exists()
    nowhere = run("shape", path, "--pressure", 0.3, "-o", tmp_path / "missing" / "shape.csv")
    assert nowhere.returncode == 2 and "missing" in nowhere.stderr


def test_a_row_pasted_twice_gets_a_warning_naming_it_and_replicates_or_a_zeroed_rest_do_not(tmp_path):
    """Issue 31: rows equal in every column may be a copy; the fit still runs, and counts them as they are."""
    from dak.io.inputs import load_angles

    (tmp_path / "g.json").write_text(json.dumps({"base_mm": [0, 0], "lengths_mm": [10, 10]}))
    rows = ["pressure_kpa,phi1_deg,phi2_deg"]
    for cycle in range(3):  # three cycles, no trial column: every cycle's rest is 0, 0
        rows += ["0,0,0"] + [f"{p},{0.3 * p + 0.01 * cycle:.2f},{0.6 * p - 0.02 * cycle:.2f}" for p in (20, 40, 60)]
    replicates = tmp_path / "replicates.csv"
    replicates.write_text("\n".join(rows) + "\n")
    fine = run("fit", replicates, "--geometry", tmp_path / "g.json", "-o", tmp_path / "a.json")
    assert fine.returncode == 0 and "warning" not in fine.stderr, fine.stderr
    pasted = tmp_path / "pasted.csv"
    pasted.write_text("\n".join(rows[:6] + [rows[3]] + rows[6:]) + "\n")  # data row 3 (40 kPa) again as row 6
    warned = run("fit", pasted, "--geometry", tmp_path / "g.json", "-o", tmp_path / "p.json")
    assert warned.returncode == 0 and (tmp_path / "p.json").exists()
    (line,) = [line for line in warned.stderr.splitlines() if "warning" in line]
    assert line.startswith("dak fit: warning: pasted.csv: row 6 (line 7) repeats row 3 (line 4) in every column")
    assert load_angles(pasted).attrs["repeated_rows"] == [(6, 3)]
    assert len(load_angles(pasted)) == len(load_angles(replicates)) + 2  # both copies are fitted, as the file says


def test_relative_angles_fit_with_a_warning_that_says_what_phi_j_is(tmp_path):
    """A file of each chamber's own bend (relative angles) fitted silently and gave a wrong shape (issue 31)."""
    from dak.synthetic import default_coefficients, make_angles, make_geometry

    absolute = make_angles(default_coefficients(5), noise_sd_deg=0.2, seed=3)
    wide = absolute.pivot_table(index="pressure_bar", columns="chamber", values="phi_deg")
    relative = wide.diff(axis=1).fillna(wide[1]).stack().rename("phi_deg").reset_index()
    (tmp_path / "g.json").write_text(json.dumps(make_geometry(5).to_dict()))
    for name, table in (("absolute.csv", absolute), ("relative.csv", relative)):
        table[["pressure_bar", "chamber", "phi_deg"]].to_csv(tmp_path / name, index=False)
    fine = run("fit", tmp_path / "absolute.csv", "--geometry", tmp_path / "g.json", "-o", tmp_path / "a.json")
    assert fine.returncode == 0 and "warning" not in fine.stderr
    warned = run("fit", tmp_path / "relative.csv", "--geometry", tmp_path / "g.json", "-o", tmp_path / "r.json")
    assert warned.returncode == 0 and (tmp_path / "r.json").exists()  # it still runs
    (line,) = [line for line in warned.stderr.splitlines() if "warning" in line and "top pressure" in line]
    assert line.startswith("dak fit: warning: relative.csv: at the top pressure (1.2 bar) phi")
    assert "relative angles" in line and "running sums" in line
