"""Exact intervals, model selection and uncertainty propagation."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

import dak
from dak.core.kinematics import joint_jacobian
from dak.stats.uncertainty import (
    DEFAULT_SAMPLES,
    angle_prediction_sd,
    coefficient_intervals,
    delta_method,
    inside_ellipse,
    monte_carlo,
    position_uncertainty,
    prediction_intervals,
)
from dak.synthetic import default_coefficients, make_angles, make_geometry


def _t_interval(p_obs, y, order, p_new, obs=True):
    X = np.vander(p_obs, order + 1, increasing=True)
    beta, *_ = np.linalg.lstsq(X, y, rcond=None)
    resid = y - X @ beta
    dof = len(y) - order - 1
    s2 = resid @ resid / dof
    x0 = np.vander(p_new, order + 1, increasing=True)
    h = np.einsum("ij,jk,ik->i", x0, np.linalg.inv(X.T @ X), x0)
    half = stats.t.ppf(0.975, dof) * np.sqrt(s2 * ((1 if obs else 0) + h))
    fit = x0 @ beta
    return fit, half, np.sqrt(s2)


def test_prediction_intervals_match_the_design_matrix_computation(angles, models):
    grid = np.linspace(0, 1.2, 25)
    table = prediction_intervals(models, grid)
    assert (
        list(table.columns)
        == "angle model pressure_bar fit pi_lower pi_upper ci_lower ci_upper two_S_lower two_S_upper".split()
    )
    for (angle, model), rows in table.groupby(["angle", "model"]):
        order = {"M1": 1, "M2": 2}[model]
        sub = angles[angles["chamber"] == int(angle[3:])]
        p, y = sub["pressure_bar"].to_numpy(), sub["phi_deg"].to_numpy()
        fit, half_pi, S = _t_interval(p, y, order, grid)
        _, half_ci, _ = _t_interval(p, y, order, grid, obs=False)
        np.testing.assert_allclose(rows["fit"], fit, rtol=1e-10)
        np.testing.assert_allclose(rows["pi_upper"] - rows["fit"], half_pi, rtol=1e-9)
        np.testing.assert_allclose(rows["fit"] - rows["ci_lower"], half_ci, rtol=1e-9)
        np.testing.assert_allclose(rows["two_S_upper"] - rows["fit"], 2 * S, rtol=1e-10)


def test_how_much_two_S_understates_the_exact_interval(models, angles):
    """The ratio of the exact half-width to 2S is t(0.975, n - p) sqrt(1 + h) / 2, h the leverage, computed here by numpy."""
    grid = np.linspace(0, 1.2, 13)
    table = prediction_intervals(models, grid)
    for (angle, model), rows in table.groupby(["angle", "model"]):
        order = {"M1": 1, "M2": 2}[model]
        p = angles.loc[angles["chamber"] == int(angle[3:]), "pressure_bar"].to_numpy()
        X, x = (
            np.vander(p, order + 1, increasing=True),
            np.vander(rows["pressure_bar"].to_numpy(), order + 1, increasing=True),
        )
        h = np.einsum("ij,jk,ik->i", x, np.linalg.inv(X.T @ X), x)
        expected = stats.t.ppf(0.975, len(p) - order - 1) * np.sqrt(1 + h) / 2
        ratio = (rows["pi_upper"] - rows["fit"]) / (rows["two_S_upper"] - rows["fit"])
        np.testing.assert_allclose(ratio, expected, rtol=1e-9)
        assert ratio.min() > 1  # with 13 points, 2S understates the interval everywhere


def test_two_S_overstates_the_exact_interval_with_many_points():
    """With 400 points t(0.975, 397) < 2 and h is small mid-range: there 2S is wider than the exact interval."""
    angles = make_angles(default_coefficients(2), np.linspace(0, 1.2, 400), noise_sd_deg=0.5, seed=3)
    fitted = {"M2": dak.fit(angles, order=2, geometry=make_geometry(2))}
    table = prediction_intervals(fitted, np.array([0.6]))
    assert ((table["pi_upper"] - table["pi_lower"]) < (table["two_S_upper"] - table["two_S_lower"])).all()


def test_coefficient_intervals(models):
    ci = coefficient_intervals(models)
    row = ci[(ci["angle"] == "phi7") & (ci["model"] == "M2") & (ci["coefficient"] == "b2")].iloc[0]
    t = stats.t.ppf(0.975, 10)
    assert row["ci_upper"] - row["estimate"] == pytest.approx(t * row["std_error"], rel=1e-10)
    assert row["ci_lower"] < row["estimate"] < row["ci_upper"]


def test_jacobian_matches_finite_differences(model_m2):
    p = 0.7
    J = joint_jacobian(model_m2.angles(p), model_m2.geometry.lengths_mm)
    phi = model_m2.angles(p)
    eps = 1e-6
    for k in range(model_m2.n_chambers):
        step = np.zeros_like(phi)
        step[k] = eps
        plus = dak.joint_positions(phi + step, model_m2.geometry.lengths_array(), model_m2.geometry.base_mm)[1:]
        minus = dak.joint_positions(phi - step, model_m2.geometry.lengths_array(), model_m2.geometry.base_mm)[1:]
        np.testing.assert_allclose(J[:, :, k], (plus - minus) / (2 * eps), atol=1e-7)


def test_prediction_sd_is_statsmodels_obs_interval(model_m2):
    sd = angle_prediction_sd(model_m2, 0.9)
    frame = model_m2.fits[3].get_prediction(dak.stats.regression.design_matrix([0.9], 2)).summary_frame(alpha=0.05)
    half = (frame["obs_ci_upper"] - frame["mean"]).item()
    assert sd[3] * stats.t.ppf(0.975, 10) == pytest.approx(half, rel=1e-10)


@pytest.mark.parametrize("correlation", ["independent", "correlated"])
def test_monte_carlo_agrees_with_delta_method_within_5_percent(model_m2, correlation):
    for p in (0.3, 0.6, 0.9, 1.1):
        mc_mean, mc_cov, _ = monte_carlo(model_m2, p, correlation, DEFAULT_SAMPLES)
        dm_mean, dm_cov = delta_method(model_m2, p, correlation)
        mc_sd = np.sqrt(np.diagonal(mc_cov, axis1=1, axis2=2))
        dm_sd = np.sqrt(np.diagonal(dm_cov, axis1=1, axis2=2))
        np.testing.assert_allclose(mc_sd, dm_sd, rtol=0.05)
        np.testing.assert_allclose(mc_mean, dm_mean, atol=0.05)


def test_monte_carlo_is_reproducible_for_a_seed(model_m2):
    a = monte_carlo(model_m2, 0.6, n_samples=500, seed=7)[2]
    b = monte_carlo(model_m2, 0.6, n_samples=500, seed=7)[2]
    c = monte_carlo(model_m2, 0.6, n_samples=500, seed=8)[2]
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_inside_ellipse_handles_rank_one_regions():
    cov = np.array([[[1.0, 0.0], [0.0, 0.0]]])
    assert inside_ellipse([[1.0, 0.0]], [[0.0, 0.0]], cov)[0]
    assert not inside_ellipse([[1.0, 0.1]], [[0.0, 0.0]], cov)[0]
    assert not inside_ellipse([[3.0, 0.0]], [[0.0, 0.0]], cov)[0]
    full = np.array([[[1.0, 0.3], [0.3, 2.0]]])
    assert inside_ellipse([[1.0, 1.0]], [[0.0, 0.0]], full)[0]


def test_position_uncertainty_table(model_m2, validation):
    table = position_uncertainty(model_m2, validation, n_samples=2000)
    assert list(table.columns[:9]) == [
        "pressure_bar",
        "joint",
        "x_mean",
        "y_mean",
        "x_sd",
        "y_sd",
        "method",
        "correlation",
        "measured_inside_95",
    ]
    assert len(table) == 28 * 4
    # correlated errors never shrink a joint's spread below the independent one (same marginal SDs)
    wide = table[table["method"] == "delta"].pivot_table(
        index=["pressure_bar", "joint"], columns="correlation", values="y_sd"
    )
    assert (wide["correlated"] >= wide["independent"] - 1e-12).all()
