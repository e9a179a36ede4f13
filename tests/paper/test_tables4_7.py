"""Tables 4-7 reproduced: estimated positions, AE and RE within the printed precision, and Eq. 6's index."""

from __future__ import annotations

import numpy as np
import pytest

import dak
from dak.core.kinematics import joint_positions
from dak.paper.printed import relative_error_tolerance


# -- Tables 4-7 -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def reproduced(model_m2, validation):
    table = dak.validation_table(model_m2, validation)
    printed = dak.load_paper_reported("tables4_7_estimates")
    return table.merge(printed, on=["pressure_bar", "joint"], suffixes=("", "_printed"), validate="1:1")


def test_estimated_positions_reproduced_within_0_02_mm(reproduced):
    for q in ("Ax_est", "Ay_est"):
        assert (reproduced[q] - reproduced[f"{q}_printed"]).abs().max() <= 0.02, q


def test_absolute_errors_reproduced_within_0_02(reproduced):
    for q in ("AE_x", "AE_y"):
        assert (reproduced[q] - reproduced[f"{q}_printed"]).abs().max() <= 0.02, q


def test_relative_errors_reproduced_within_the_propagated_tolerance(reproduced):
    # RE = AE / |meas|: 0.02 mm on a position is 100 * 0.02 / |meas| percentage points on RE
    for q, meas in (("RE_x", "Ax_meas"), ("RE_y", "Ay_meas")):
        tol = relative_error_tolerance(reproduced[meas])
        assert ((reproduced[q] - reproduced[f"{q}_printed"]).abs() <= tol).all(), q


def test_printed_re_is_not_recomputable_to_0_02_from_printed_positions(reproduced):
    # the finding behind the RE tolerance: even the paper's own printed positions miss its RE by more than 0.02
    from dak.stats.metrics import relative_error

    from_printed = relative_error(reproduced["Ay_est_printed"], reproduced["Ay_meas"])
    assert (from_printed - reproduced["RE_y_printed"]).abs().max() > 0.02


def test_printed_eq6_index_does_not_reproduce_the_tables(model_m2, reproduced, geometry):
    phi = model_m2.angles(reproduced["pressure_bar"].to_numpy())
    chain = joint_positions(phi, geometry.lengths_array(), geometry.base_mm, convention="printed")
    est = chain[np.arange(len(reproduced)), reproduced["joint"].to_numpy()]
    assert np.abs(est[:, 0] - reproduced["Ax_est_printed"]).max() > 1.0


def test_summary_reproduced(model_m2, validation):
    table = dak.validation_table(model_m2, validation)
    summary = dak.validation_summary(table).set_index("pressure_bar")
    printed = dak.load_paper_reported("tables4_7_summary").set_index("pressure_bar")
    assert (summary[["MAE_x", "MAE_y"]] - printed[["MAE_x", "MAE_y"]]).abs().to_numpy().max() <= 0.02
    # MRE is a mean of RE, so its tolerance is the mean of the per-joint RE tolerances
    for axis, meas in (("x", "Ax_meas"), ("y", "Ay_meas")):
        tol = table.assign(t=relative_error_tolerance(table[meas])).groupby("pressure_bar")["t"].mean()
        diff = (summary[f"MRE_{axis}"] - printed[f"MRE_{axis}"]).abs()
        assert (diff <= tol).all(), axis


def test_the_printed_estimates_fix_a0_within_their_printing():
    """A0 by least squares from Tables 4-7's estimates is the geometry's to within their 0.01 mm printing (the one
    constant the paper omits, :func:`dak.paper.evidence.base_from_printed_estimates`)."""
    from dak.paper import evidence

    model = dak.fit_models(dak.paper.angles(), dak.paper.geometry())["M2"]
    bases = evidence.base_from_printed_estimates(model, dak.paper.validation())
    row = bases.loc["from the paper's estimates"]
    assert np.allclose(row[["A0_x_mm", "A0_y_mm"]].to_numpy(float), model.geometry.base_mm, atol=0.01), row
    assert evidence.base_sentence(bases).startswith("A0 from the estimates: (")
