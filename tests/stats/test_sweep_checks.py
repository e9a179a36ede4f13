"""What notebook 11 reports of a video sweep, computed by dak.workflows.sweeps: on example sweeps drawn without a
video (dak.examples.sweep.sweep_angles), whose curves, hysteresis and cycle offsets are known."""

from __future__ import annotations

import numpy as np
import pytest

from dak.examples.sweep import branch_coefficients, drawn_hysteresis, sweep_angles
from dak.io.config import DATA_DIR
from dak.io.inputs import load_geometry
from dak.stats.hysteresis import fit_branches, hysteresis_table
from dak.workflows import sweeps

GEOMETRY = load_geometry(DATA_DIR / "examples" / "geometry.json")


@pytest.fixture(scope="module")
def sweep():
    angles = sweep_angles(4, seed=3, offsets_seed=103)
    return angles, fit_branches(angles, GEOMETRY, None)


def test_the_summary_counts_frames_and_cycles_and_the_drawn_angles_are_matched_frame_by_frame(sweep):
    angles, _ = sweep
    summary, by_branch = sweeps.sweep_summary(angles)
    assert summary["cycles"].iloc[0] == 4 and summary["frames"].iloc[0] == angles["frame"].nunique()
    assert set(by_branch.columns) == {"hold", "inflate", "deflate"} and len(by_branch) == 4
    # the drawn angles, 0.25 deg off everywhere and on one branch the log got wrong
    frames = angles.drop_duplicates("frame")[["frame", "branch"]]
    true = angles.pivot_table(index="frame", columns="chamber", values="phi_deg") - 0.25
    true.columns = [f"phi{j}_deg" for j in true.columns]
    true = true.join(frames.set_index("frame")).reset_index()
    true.loc[true["frame"] == frames["frame"].iloc[10], "branch"] = "deflate"
    accuracy, branches = sweeps.accuracy_against_drawn(angles, frames, true)
    assert np.allclose(accuracy["max_abs_error_deg"], 0.25) and np.allclose(accuracy["rms_error_deg"], 0.25)
    assert int(branches.to_numpy().sum()) == len(frames) and int(np.trace(branches.to_numpy())) == len(frames) - 1


def test_the_fitted_branches_find_the_drawn_tip_and_hysteresis(sweep):
    angles, model = sweep
    tip = sweeps.tip_accuracy(model, branch_coefficients(), GEOMETRY)
    assert list(tip["branch"].unique()) == list(model.branches) and (tip["tip_error_mm"] < 1.0).all(), tip
    table = sweeps.with_drawn_hysteresis(hysteresis_table(angles, model))
    gap, area = drawn_hysteresis()
    assert np.allclose(table["drawn_max_gap"].iloc[:-1], gap) and np.isnan(table["drawn_loop_area"].iloc[-1])
    assert np.allclose(table["max_gap"].iloc[:-1].abs(), gap, atol=0.5), table  # the drawn gap is found
    assert sweeps.orders_by_branch(model).shape == (GEOMETRY.n_chambers, 2)


def test_the_mixed_orders_are_chosen_for_each_branch_and_angle(sweep):
    angles, model = sweep
    selection = sweeps.order_selection(angles, model)
    assert len(selection) == 2 * GEOMETRY.n_chambers * 3  # orders 1-3 of every angle on both branches
    assert list(selection.columns[:3]) == ["branch", "angle", "order"]


def test_the_deflation_branch_sets_a_deflating_grippers_opening_best(sweep):
    angles, model = sweep
    control = sweeps.controller_comparison(model, angles, GEOMETRY, 80.0)
    worst = control.assign(error=control["error_mm"].abs()).groupby("controller")["error"].max()
    assert worst["deflation branch"] < 0.05 < worst["inflation branch"], worst


def test_held_out_cycles_the_mixed_interval_covers_what_ols_misses(sweep):
    angles, model = sweep
    held = sweeps.held_out_cycles(angles, model, GEOMETRY.n_chambers)
    assert len(held.table) == 2 * 4 and set(held.means.index) == {"inflate", "deflate"}
    assert held.mixed_coverage > held.ols_coverage and held.width_ratio > 1


def test_over_sweeps_only_the_mixed_models_interval_covers_near_its_level():
    table = sweeps.ci_coverage(n_sweeps=12).set_index("errors")
    assert (table["sweeps"] == 12).all()
    assert table.loc["mixed model by trial", "coverage"] >= 0.75 > table.loc["OLS on the frames", "coverage"], table


def test_one_cycle_cannot_fit_a_mixed_model_and_all_show_the_sd_between_cycles(sweep):
    angles, model = sweep
    one = sweeps.one_cycle(angles, model, GEOMETRY.n_chambers)
    assert one.mixed_refusal and one.n_cycles == 4 and one.tau_deg > one.sigma_deg > 0
    assert one.half_width_deg < one.tau_deg  # one cycle's interval knows only the SD within a cycle
