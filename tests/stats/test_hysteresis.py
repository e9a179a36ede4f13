"""Two branches: the fits, the model file, the hysteresis table and the statistics for correlated frames.

The angles are the example sweep's, drawn without frames (:func:`dak.examples.sweep.sweep_angles`):
its known branches, its cycle-to-cycle offsets, and measurement noise.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_run import run

import dak
from dak.core.exceptions import DataError, UsageError
from dak.core.modelfile import SCHEMA_VERSION, model_from_dict, model_to_dict, save_model
from dak.examples.sweep import HYSTERESIS_DEG_PER_BAR, branch_coefficients, sweep_angles
from dak.io.config import DATA_DIR
from dak.stats.hysteresis import fit_branches, hysteresis_table
from dak.stats.trials import MIN_TRIALS, fit_mixed, leave_one_trial_out, mixed_prediction

GEOMETRY = DATA_DIR / "examples" / "geometry.json"


@pytest.fixture(scope="module")
def geometry():
    return dak.load_geometry(GEOMETRY)


@pytest.fixture(scope="module")
def frames():
    return sweep_angles(6)


@pytest.fixture(scope="module")
def model(frames, geometry):
    return fit_branches(frames, geometry, None)


def test_each_branch_is_fitted_on_its_own_frames_and_hold_is_left_out(frames, model, geometry):
    assert model.branches == ("inflate", "deflate")
    assert model.branch == "inflate"
    for name in model.branches:  # least squares done here (numpy's polyfit) on the branch's own rows, hold left out
        rows = frames[frames["branch"] == name]
        branch = model.branch_model(name)
        for j, order in enumerate(branch.orders, start=1):
            sub = rows[rows["chamber"] == j]
            alone = np.polynomial.polynomial.polyfit(sub["pressure_bar"], sub["phi_deg"], order)
            np.testing.assert_allclose(branch.coefficient_array[j - 1, : order + 1], alone, rtol=1e-7, atol=1e-9)
    # the mixed model's order selection finds the drawn quadratics
    assert model.orders == (2,) * 5 and model.branch_model("deflate").orders == (2,) * 5
    assert all({"tau_deg", "sigma_deg", "n_trials"} <= set(s) for s in model.statistics)


def test_the_fitted_branches_put_the_tip_within_0_5_mm_at_0_3_0_6_0_9_bar(model, geometry):
    for name, coef in branch_coefficients().items():
        truth = dak.DAKModel(coef, geometry, (0.0, 1.0))
        for p in (0.3, 0.6, 0.9):
            assert np.linalg.norm(model.shape(p, branch=name)[-1] - truth.shape(p)[-1]) < 0.5


def test_the_model_without_a_branch_is_the_inflation_branch_and_an_unknown_one_is_refused(model):
    np.testing.assert_array_equal(model.shape(0.4), model.shape(0.4, branch="inflate"))
    assert not np.allclose(model.shape(0.4), model.shape(0.4, branch="deflate"))
    with pytest.raises(UsageError, match="has no branch 'down' \\(it has inflate, deflate\\)"):
        model.shape(0.4, branch="down")
    single = dak.fit(dak.paper.angles(), dak.paper.geometry())
    with pytest.raises(UsageError, match="one curve per angle"):
        single.shape(0.4, branch="deflate")


def test_the_model_file_keeps_both_branches_and_version_1_files_still_load(model, tmp_path):
    doc = model_to_dict(model)
    assert doc["schema_version"] == SCHEMA_VERSION == 2
    assert doc["default_branch"] == "inflate" and "inflate branch, used when no branch" in doc["branches_note"]
    loaded = model_from_dict(json.loads(json.dumps(doc)))
    for name in model.branches:
        for p in (0.1, 0.5, 0.95):
            np.testing.assert_array_equal(loaded.shape(p, branch=name), model.shape(p, branch=name))
    old = model_to_dict(dak.fit(dak.paper.angles(), dak.paper.geometry()))
    old["schema_version"] = 1  # a file written by an older dak: no branches
    assert model_from_dict(old).branches == ()
    old["schema_version"] = 3
    with pytest.raises(DataError, match="reads versions 1, 2"):
        model_from_dict(old)


def test_the_gripper_inverts_each_branch(model):
    gripper = dak.Gripper(model)
    for name in model.branches:
        width = float(gripper.opening(0.55, branch=name).tip_gap_mm)
        assert gripper.pressure_for_opening(width, branch=name) == pytest.approx(0.55, abs=1e-9)
    width = float(gripper.opening(0.55).tip_gap_mm)
    # on the way down the finger bends further: the same opening at a lower pressure
    assert gripper.pressure_for_opening(width, branch="deflate") < 0.55


def test_the_hysteresis_table_finds_the_drawn_gaps_within_their_intervals(frames, model):
    table = hysteresis_table(frames, model).set_index("quantity")
    assert list(table.index) == ["phi1", "phi2", "phi3", "phi4", "phi5", "tip"]
    for j, c in enumerate(HYSTERESIS_DEG_PER_BAR, start=1):
        row = table.loc[f"phi{j}"]
        assert row.ci_lower <= c / 4 <= row.ci_upper  # the drawn gap c P (1 - P) is c / 4 at 0.5 bar
        assert row.at_pressure_bar == pytest.approx(0.5, abs=0.05)
        assert row.loop_area == pytest.approx(c / 6, rel=0.05)  # its integral over 0-1 bar
        assert row.errors == "cluster-robust by trial"
    tip = table.loc["tip"]
    assert tip.unit == "mm" and tip.ci_lower < tip.max_gap < tip.ci_upper and tip.max_gap > 1


def test_one_trial_cannot_give_a_variance_between_trials(frames):
    one = frames[(frames["trial"] == "1") & (frames["chamber"] == 5) & (frames["branch"] == "inflate")]
    with pytest.raises(DataError, match=f"a variance between trials needs {MIN_TRIALS} or more"):
        fit_mixed(one["pressure_bar"], one["phi_deg"], one["trial"], 2)


def test_the_mixed_model_s_prediction_interval_is_wider_and_covers_a_held_out_trial_at_least_as_often(frames):
    tip = frames[(frames["chamber"] == 5) & (frames["branch"] == "inflate")]
    table = leave_one_trial_out(tip, 2)
    assert len(table) == 6
    assert (table["mixed_half_width_deg"] > table["ols_half_width_deg"]).all()
    assert (table["mixed_coverage"] >= table["ols_coverage"]).all()
    band = mixed_prediction(fit_mixed(tip["pressure_bar"], tip["phi_deg"], tip["trial"], 2), [0.5])
    assert band["pi_lower"].iloc[0] < band["ci_lower"].iloc[0] < band["fit"].iloc[0] < band["ci_upper"].iloc[0]


def test_naive_ols_confidence_intervals_on_frames_miss_the_true_curve_and_the_mixed_model_s_hold_it():
    # 40 sweeps of 4 cycles, each with its own cycle offsets: how often does the 95 % interval of the tip angle's
    # curve at 0.5 bar hold the curve the cycles were drawn around (offset 0)?
    from dak.stats.regression import fit_polynomial, prediction_frame

    truth = float(np.polynomial.polynomial.polyval(0.5, branch_coefficients()["inflate"][4]))
    hits = {"ols": 0, "mixed": 0}
    runs = 40
    for seed in range(runs):
        rows = sweep_angles(4, seed=seed, offsets_seed=100 + seed)
        rows = rows[(rows["chamber"] == 5) & (rows["branch"] == "inflate")]
        ols = prediction_frame(fit_polynomial(rows["pressure_bar"], rows["phi_deg"], 2), [0.5])
        mixed = mixed_prediction(fit_mixed(rows["pressure_bar"], rows["phi_deg"], rows["trial"], 2), [0.5])
        for name, band in (("ols", ols), ("mixed", mixed)):
            hits[name] += int(band["ci_lower"].iloc[0] <= truth <= band["ci_upper"].iloc[0])
    assert hits["ols"] / runs < 0.5  # frames taken as independent: intervals far too narrow
    assert hits["mixed"] / runs >= 0.85


def test_dak_fit_on_a_sweep_records_how_it_chose_and_dak_shape_says_which_branch(frames, tmp_path):
    frames.to_csv(tmp_path / "angles.csv", index=False)
    fitted = run("fit", tmp_path / "angles.csv", "--geometry", GEOMETRY, "--order", "auto", "-o", tmp_path / "m.json")
    assert fitted.returncode == 0, fitted.stderr
    source = json.loads((tmp_path / "m.json").read_text())["source"]
    assert source["branches"] == ["inflate", "deflate"] and source["n_trials"] == 6
    assert "likelihood-ratio tests of a mixed model" in source["order_selection"]
    assert source["hold_rows_left_out"] == int((frames["branch"] == "hold").sum())
    plain = run("shape", tmp_path / "m.json", "--pressure", "0.5")
    assert "using inflate, its default" in plain.stderr
    down = run("shape", tmp_path / "m.json", "--pressure", "0.5", "--branch", "deflate")
    assert down.stdout.splitlines()[1].startswith("0.5,deflate,0,")
    bad = run("shape", tmp_path / "m.json", "--pressure", "0.5", "--branch", "down")
    assert bad.returncode == 2 and "--branch down" in bad.stderr


def test_a_saved_branched_model_loads_from_disk(model, tmp_path):
    path = save_model(model, tmp_path / "m.json")
    assert dak.load_model(path).branches == ("inflate", "deflate")
