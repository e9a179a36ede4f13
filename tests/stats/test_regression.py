"""Table 3 reproduced, and the statsmodels fits checked against independent computations."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import dak
from dak.io.config import PAPER_REPORTED_DIR
from dak.paper.compare import TABLE3_PRINTING_NOTES, table3_comparison
from dak.paper.printed import last_digit_unit
from dak.stats.regression import fit_polynomial, prediction_frame


def _printed_table3() -> pd.DataFrame:
    return pd.read_csv(PAPER_REPORTED_DIR / "table3.csv", dtype=str)


def test_table3_reproduced_to_its_printed_precision(table3):
    printed = _printed_table3()
    ours = table3.set_index(["angle", "model"])
    exceptions = []
    for row in printed.itertuples(index=False):
        for q in ("b0", "b1", "b2", "adj_r2", "S"):
            text = getattr(row, q)
            value = ours.loc[(row.angle, row.model), q]
            unit = 0.0 if text == "0" else last_digit_unit(text)
            if abs(value - float(text)) > unit + 1e-12:
                exceptions.append((row.angle, row.model, q))
    # the one cell whose last printed digit is padding (119.050 for 119.0467), documented
    assert exceptions == list(TABLE3_PRINTING_NOTES)
    assert abs(ours.loc[("phi6", "M2"), "b1"] - 119.05) <= 0.01


def test_table3_has_the_expected_layout(table3):
    assert list(table3.columns) == ["angle", "model", "b0", "b1", "b2", "adj_r2", "S"]
    assert len(table3) == 14
    assert (table3.loc[table3["model"] == "M1", "b2"] == 0).all()


def test_twelve_points_do_not_reproduce_table3(angles, geometry):
    comparison = table3_comparison(dak.coefficient_table(dak.fit_models(angles[angles["pressure_bar"] > 0], geometry)))
    assert comparison["within_one_unit"].sum() < len(comparison) / 2


def test_coefficients_match_numpy_polyfit(angles):
    for order in (1, 2, 3):
        for _, sub in angles.groupby("chamber"):
            result = fit_polynomial(sub["pressure_bar"], sub["phi_deg"], order)
            expected = np.polynomial.polynomial.polyfit(sub["pressure_bar"], sub["phi_deg"], order)
            np.testing.assert_allclose(result.params.to_numpy(), expected, rtol=1e-9, atol=1e-9)


def test_adjusted_r2_and_S_match_their_definitions(angles):
    sub = angles[angles["chamber"] == 4]
    p, y = sub["pressure_bar"].to_numpy(), sub["phi_deg"].to_numpy()
    result = fit_polynomial(p, y, 2)
    resid = y - np.polyval(np.polyfit(p, y, 2), p)
    n, k = len(y), 3
    sse, sst = (resid**2).sum(), ((y - y.mean()) ** 2).sum()
    assert np.sqrt(result.scale) == pytest.approx(np.sqrt(sse / (n - k)), rel=1e-10)
    assert result.rsquared_adj == pytest.approx(1 - (sse / (n - k)) / (sst / (n - 1)), rel=1e-10)


def test_prediction_interval_matches_t_based_formula(angles):
    from scipy import stats

    sub = angles[angles["chamber"] == 7]
    result = fit_polynomial(sub["pressure_bar"], sub["phi_deg"], 2)
    grid = np.array([0.0, 0.35, 1.2])
    frame = prediction_frame(result, grid)
    X = np.vander(sub["pressure_bar"].to_numpy(), 3, increasing=True)
    x0 = np.vander(grid, 3, increasing=True)
    s2 = result.scale
    h = np.einsum("ij,jk,ik->i", x0, np.linalg.inv(X.T @ X), x0)
    t = stats.t.ppf(0.975, len(X) - 3)
    np.testing.assert_allclose(frame["pi_upper"] - frame["fit"], t * np.sqrt(s2 * (1 + h)), rtol=1e-9)
    np.testing.assert_allclose(frame["ci_upper"] - frame["fit"], t * np.sqrt(s2 * h), rtol=1e-9)


def test_prediction_rejects_nan(model_m2):
    with pytest.raises(ValueError, match="NaN"):
        prediction_frame(model_m2.fits[0], [0.1, np.nan])


def test_fit_per_angle_orders(angles):
    model = dak.fit(angles, dak.paper.geometry(), order=[1, 2, 2, 2, 2, 2, 3])
    assert model.orders == (1, 2, 2, 2, 2, 2, 3)
    assert model.coefficient_array.shape == (7, 4)
    assert model.coefficient_array[0, 2:].tolist() == [0.0, 0.0]


def test_repeated_trials_are_all_fitted(angles):
    # two identical trials: same coefficients, twice the observations
    sub = angles[angles["chamber"] == 1][["pressure_bar", "chamber", "phi_deg"]]
    both = pd.concat([sub.assign(trial=1), sub.assign(trial=2)], ignore_index=True)
    from dak.io.inputs import angles_from_frame

    data = angles_from_frame(both)
    geometry = dak.core.geometry.geometry_from_dict({"base_mm": [0, 0], "lengths_mm": [8.5]})
    model = dak.fit(data, geometry=geometry)
    assert model.statistics[0]["n_obs"] == 26
    single = fit_polynomial(sub["pressure_bar"], sub["phi_deg"], 2)
    np.testing.assert_allclose(model.coefficient_array[0], single.params.to_numpy(), rtol=1e-10)
