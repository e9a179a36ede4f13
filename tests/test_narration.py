"""The sentences and tables the report's notebooks show, computed by the library (the notebooks only call them)."""

from __future__ import annotations

import numpy as np
import pandas as pd

import dak
from dak.baselines import comparison_lines
from dak.gripper.gripper import report_gripper
from dak.stats.calibration import with_binomial_band
from dak.stats.uncertainty import agreement_text
from dak.vision.accuracy import errors_by_bead


def test_errors_are_told_apart_for_whole_and_partly_hidden_beads():
    truth = pd.DataFrame({"pressure_bar": [0.1, 0.1, 0.2], "joint": [1, 2, 1], "x_mm": [0.0, 10.0, 0.0], "y_mm": 0.0})
    run = truth.assign(x_mm=truth["x_mm"] + [0.1, 0.3, 0.2])
    table = errors_by_bead({("board", "detected"): run}, truth, {(0.1, 2)})
    assert table[["reference", "centres", "bead", "markers"]].values.tolist() == [
        ["board", "detected", "partly hidden", 1],
        ["board", "detected", "whole", 2],
    ]
    assert np.allclose(table["max_error_mm"], [0.3, 0.2]) and np.allclose(table["mean_error_mm"], [0.3, 0.15])


def test_a_relative_difference_is_quoted_only_where_an_sd_is_not_near_zero():
    near_zero = pd.DataFrame({"x_mm": [0.002], "y_mm": [0.001], "x": [np.nan], "y": [np.nan]})
    assert agreement_text(near_zero) == "the two methods' SDs differ by 0.002 mm at most"
    quoted = near_zero.assign(x=[0.031])
    assert agreement_text(quoted).endswith(", 3.1% at most where the SD is 0.05 mm or more")


def test_a_coverage_table_says_what_a_correct_region_covers_by_chance():
    from math import comb

    table = with_binomial_band(pd.DataFrame({"nominal": [0.5, 0.95]}), 28)
    assert table["binomial_band"].tolist() == ["9-19 of 28", "24-28 of 28"]
    below = sum(comb(28, k) * 0.95**k * 0.05 ** (28 - k) for k in range(24))  # P(covered <= 23): under 2.5 %
    assert below < 0.025 < below + comb(28, 24) * 0.95**24 * 0.05**4


def test_the_baselines_comparison_names_the_best_model_at_each_pressure():
    comparison = pd.DataFrame(
        {"pressure_bar": [0.2, 0.2, 0.4, 0.4], "model": ["dak_m2", "eb_cc"] * 2, "mean_euclid_mm": [1.0, 2.0, 3.0, 2.5]}
    )
    overall = pd.DataFrame(
        {
            "n_params": [10, 5],
            "mean_euclid_mm": [2.0, 2.25],
            "worst_joint_mm": [3.0, 4.0],
            "mean_tip_error_mm": [1.0, 2.0],
        },
        index=["dak_m2", "eb_cc"],
    )
    lines = comparison_lines(comparison, overall, "{:g} kPa".format)
    assert "  0.2 kPa: dak_m2 (1.00 mm); DAK M2 1.00 mm, E-B arc 2.00 mm" in lines
    assert "  0.4 kPa: eb_cc (2.50 mm); DAK M2 3.00 mm, E-B arc 2.50 mm" in lines
    assert lines[-1] == "the E-B arc's mean joint error is 1.1 times DAK M2's"


def test_the_report_gripper_says_where_its_fingers_are_and_what_they_reach():
    model = dak.fit_models(dak.paper.angles(), dak.paper.geometry())["M2"]
    lines = report_gripper(model, 100.0).summary()
    assert lines[0] == "base gap: 100.0 mm" and lines[1].startswith("fingertip gap reachable: [")
