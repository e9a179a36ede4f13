"""The calibrated shape model: its coverage, recomputed; on synthetic markers of a known error model; the safe pressures."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

import dak
from dak.core.exceptions import OpeningError
from dak.stats.calibration import (
    FORMS,
    ShapeErrorModel,
    ShapeErrorTerm,
    angle_cv,
    angle_fit_region,
    binomial_band,
    compare_error_forms,
    fit_shape_error,
    shape_coverage,
    with_shape_error,
)
from dak.stats.uncertainty import delta_method, inside_ellipse
from dak.synthetic import default_coefficients, make_angles, make_geometry


@pytest.fixture(scope="module")
def coverage(model_m2, validation):
    return shape_coverage(model_m2, validation)


def test_the_coverage_table_is_recomputed_from_the_api(coverage, model_m2, validation):
    assert list(coverage.columns) == ["method", "evaluation", "nominal", "n", "covered", "coverage", "mean_radius_mm"]
    for level in (0.5, 0.8, 0.9, 0.95):
        covered, radii = 0, []
        for p in sorted(validation["pressure_bar"].unique()):
            train, test = validation[validation["pressure_bar"] != p], validation[validation["pressure_bar"] == p]
            tau2 = fit_shape_error(model_m2, train).variance_mm2
            mean, cov = delta_method(model_m2, p)
            cov = cov + tau2 * np.eye(2)
            j = test["joint"].to_numpy() - 1
            q = stats.chi2.ppf(level, 2)
            covered += inside_ellipse(test[["x_mm", "y_mm"]].to_numpy(), mean[j], cov[j], q).sum()
            radii.extend(np.sqrt(q * np.sqrt(np.linalg.det(cov[j]))))  # radius of the circle of equal area
        row = coverage[
            (coverage.method == "calibrated")
            & (coverage.evaluation == "leave-one-pressure-out")
            & (coverage.nominal == level)
        ].iloc[0]
        assert row.covered == covered and row.n == 28
        assert row.mean_radius_mm == pytest.approx(np.mean(radii), rel=1e-12)


def test_out_of_sample_95_percent_coverage_lies_in_the_binomial_band(coverage):
    lopo = coverage[(coverage.method == "calibrated") & (coverage.evaluation == "leave-one-pressure-out")]
    for row in lopo.itertuples():
        lo, hi = binomial_band(row.n, row.nominal)
        assert lo <= row.coverage <= hi, row
    angle_fit = coverage[(coverage.method == "angle_fit") & (coverage.nominal == 0.95)].iloc[0]
    assert angle_fit.coverage < binomial_band(28, 0.95)[0]  # today's regions fail, as notebook 05 found


def _synthetic_markers(model, pressures, tau_mm, seed):
    """Markers drawn from the model's angle-fit covariance plus tau^2 I, one per joint and pressure."""
    rng = np.random.default_rng(seed)
    rows = []
    for p in pressures:
        mean, cov = delta_method(model, p)
        for j, (m, c) in enumerate(zip(mean, cov + tau_mm**2 * np.eye(2)), start=1):
            x, y = rng.multivariate_normal(m, c)
            rows.append({"pressure_bar": p, "joint": j, "x_mm": x, "y_mm": y})
    import pandas as pd

    return pd.DataFrame(rows)


@pytest.mark.slow  # over 4 s of CPU: make test stays within its two minutes; CI runs it
def test_on_markers_of_a_known_error_model_the_calibrated_regions_reach_nominal_coverage(model_m2):
    """1,400 held-out markers: the calibrated regions cover as they should; the angle-fit regions fall well short.

    The error term is fitted on 1,050 other markers, so its own estimation error (about 1.5 % in tau) is small
    beside the binomial spread of the coverage.
    """
    train = _synthetic_markers(model_m2, np.round(np.linspace(0.0, 1.2, 150), 6), 0.9, seed=1)
    test = _synthetic_markers(model_m2, np.round(np.linspace(0.002, 1.198, 200), 6), 0.9, seed=2)
    calibrated = with_shape_error(model_m2, train)
    assert calibrated.shape_error.sd_mm == pytest.approx(0.9, rel=0.03)
    for level in (0.5, 0.8, 0.9, 0.95):
        inside = fit_inside = 0
        for p, group in test.groupby("pressure_bar"):
            points, joints = group[["x_mm", "y_mm"]].to_numpy(), group["joint"].to_numpy()
            inside += calibrated.shape_region(p, level).contains(points, joints).sum()
            fit_inside += angle_fit_region(model_m2, p, level).contains(points, joints).sum()
        lo, hi = binomial_band(len(test), level, confidence=0.999)
        assert lo <= inside / len(test) <= hi, (level, inside)
        assert fit_inside / len(test) < level / 2, (
            level,
            fit_inside,
        )  # the test can fail: this is what failing looks like


def test_error_forms_and_their_fits(model_m2, validation):
    forms = compare_error_forms(model_m2, validation)
    assert set(forms["form"]) == set(FORMS) and len(forms) == 4 * len(FORMS)
    aniso = fit_shape_error(model_m2, validation, "anisotropic")
    assert len(aniso.variances_mm2) == 2 and all(v > 0 for v in aniso.variances_mm2)
    with pytest.raises(ValueError, match="form must be one of"):
        fit_shape_error(model_m2, validation, "spherical")
    with pytest.raises(ValueError, match="fit the model"):
        ShapeErrorModel(dak.DAKModel(model_m2.coefficient_array, model_m2.geometry, (0.0, 1.2)), aniso)


# -- the gripper on a calibrated model -----------------------------------------------------------------
@pytest.fixture(scope="module")
def calibrated_gripper(model_m2, validation):
    return dak.Gripper(with_shape_error(model_m2, validation))


def test_the_calibrated_band_adds_the_error_term_at_the_tips(calibrated_gripper, model_m2):
    """Monte Carlo: mirrored tip errors of variance tau^2 widen the gap's variance by what opening_sd adds."""
    p = np.array([0.3, 0.8])
    plain = dak.Gripper(model_m2)
    _, sd_plain = plain.opening_sd(p)
    _, sd_cal = calibrated_gripper.opening_sd(p)
    tau = calibrated_gripper.model.shape_error.sd_mm
    rng = np.random.default_rng(0)
    e = rng.normal(0, tau, (200_000, 2))  # the same error in each finger's own frame: mirrored in the gripper's
    for k, q in enumerate(p):
        tips = plain.fingertips(float(q))
        moved = (tips[0] + e @ plain._R[0].T) - (tips[1] + e @ plain._R[1].T)
        extra = np.var(np.linalg.norm(moved, axis=1))
        assert sd_cal[k] ** 2 - sd_plain[k] ** 2 == pytest.approx(extra, rel=0.02)


def test_safe_pressure_is_monotone_in_the_confidence(calibrated_gripper):
    point = calibrated_gripper.pressure_for_opening(35.0)
    safe = [calibrated_gripper.pressure_for_opening(35.0, confidence=c) for c in (0.5, 0.7, 0.9, 0.99)]
    assert abs(safe[0] - point) < 1e-9  # at 50 % the one-sided bound is the point estimate
    assert all(a > b for a, b in zip(safe, safe[1:]))  # the opening falls with pressure: more confidence, less pressure
    many = calibrated_gripper.pressure_for_opening(np.array([30.0, 35.0, 40.0]), confidence=0.95)
    assert many[1] == pytest.approx(calibrated_gripper.pressure_for_opening(35.0, confidence=0.95), abs=1e-9)
    width, sd = calibrated_gripper.opening_sd(safe[2])
    assert width - stats.norm.ppf(0.9) * sd == pytest.approx(35.0, abs=1e-6)


def test_safe_pressure_equals_the_point_estimate_without_error():
    angles = make_angles(default_coefficients(3) / 2, noise_sd_deg=0.0, seed=0)  # no noise: the fits are exact
    exact = dak.fit(angles, geometry=make_geometry(3, 15.0))
    gripper = dak.Gripper(ShapeErrorModel(exact, ShapeErrorTerm("isotropic", (0.0,), 0)), base_gap_mm=100.0)
    for w in np.linspace(*gripper.reachable_range_mm(), 7)[1:-1]:
        point = gripper.pressure_for_opening(float(w))
        assert abs(gripper.pressure_for_opening(float(w), confidence=0.95) - point) < 1e-9


def test_a_safe_opening_out_of_reach_is_a_clear_error(calibrated_gripper):
    widest = float(calibrated_gripper.opening(0.0).tip_gap_mm)  # reachable as a point estimate, not safely
    with pytest.raises(OpeningError, match="with 95% confidence nowhere in 0-1.2 bar"):
        calibrated_gripper.pressure_for_opening(widest - 0.01, confidence=0.95)
    with pytest.raises(ValueError, match="strictly between 0 and 1"):
        calibrated_gripper.pressure_for_opening(30.0, confidence=1.0)


def test_size_at_contact_has_an_interval(calibrated_gripper):
    size, lo, hi = calibrated_gripper.object_size_at_contact(np.array([0.4, 0.9]), confidence=0.95)
    np.testing.assert_array_equal(size, calibrated_gripper.opening(np.array([0.4, 0.9])).narrowest_gap_mm)
    assert np.all(lo < size) and np.all(size < hi)


def test_grasp_plan_shows_the_safe_pressure_beside_the_point(calibrated_gripper):
    plan = calibrated_gripper.grasp_plan({"cherry tomato": 25.0, "strawberry": 35.0, "plum": 50.0})
    assert (plan["safe_pressure_bar"] < plan["contact_pressure_bar"]).all()
    for row in plan.itertuples():
        assert row.safe_pressure_bar == pytest.approx(
            calibrated_gripper.pressure_for_opening(row.size_mm, confidence=0.95), abs=1e-12
        )


# -- the angle models, leave one pressure out --------------------------------------------------------
def test_angle_cv_is_press_on_one_mean_per_pressure(angles):
    cv = angle_cv(angles)
    assert list(cv.columns) == ["order", "angle", "lopo_rmse_deg", "press"] and len(cv) == 21
    np.testing.assert_allclose(cv["lopo_rmse_deg"] ** 2 * 13, cv["press"], rtol=1e-9)


def test_angle_cv_leaves_out_every_trial_at_a_pressure():
    angles = make_angles(default_coefficients(1), noise_sd_deg=0.5, trials=2, seed=4)
    cv = angle_cv(angles, orders=(2,))
    p, phi = angles["pressure_bar"].to_numpy(), angles["phi_deg"].to_numpy()
    errors = []
    for held in np.unique(p):
        coef = np.polynomial.polynomial.polyfit(p[p != held], phi[p != held], 2)
        errors.extend(phi[p == held] - np.polynomial.polynomial.polyval(p[p == held], coef))
    assert cv["lopo_rmse_deg"].item() == pytest.approx(np.sqrt(np.mean(np.square(errors))), rel=1e-9)
    assert cv["lopo_rmse_deg"].item() ** 2 * len(p) > cv["press"].item()  # two left out at once: harder than PRESS
