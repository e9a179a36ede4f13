"""DAKModel: evaluation, shapes, and the calibrated range."""

from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest

from dak.core.exceptions import DataError, ExtrapolationWarning


def test_scalar_and_array_shapes(model_m2):
    assert model_m2.angles(0.5).shape == (7,)
    assert model_m2.shape(0.5).shape == (8, 2)
    assert model_m2.relative_angles(0.5).shape == (7,)
    grid = np.linspace(0, 1.2, 12).reshape(3, 4)
    assert model_m2.angles(grid).shape == (3, 4, 7)
    assert model_m2.shape(grid).shape == (3, 4, 8, 2)
    np.testing.assert_allclose(model_m2.shape(grid)[1, 2], model_m2.shape(grid[1, 2]))


def test_angles_are_the_polynomials_of_the_coefficient_table(model_m2):
    coef = model_m2.coefficients
    p = 0.37
    expected = coef["b0"] + coef["b1"] * p + coef["b2"] * p**2
    np.testing.assert_allclose(model_m2.angles(p), expected, rtol=1e-13)


def test_shape_starts_at_the_base(model_m2, geometry):
    np.testing.assert_allclose(model_m2.shape([0.0, 0.6, 1.2])[:, 0], np.tile(geometry.base_mm, (3, 1)))


def test_relative_angles_sum_to_the_tip_angle(model_m2):
    p = np.linspace(0, 1.2, 25)
    np.testing.assert_allclose(model_m2.relative_angles(p).sum(axis=-1), model_m2.angles(p)[:, -1], rtol=1e-12)


def test_calibrated_range(model_m2):
    assert model_m2.pressure_range_bar == (0.0, 1.2)


def test_outside_the_range_warns(model_m2):
    with pytest.warns(ExtrapolationWarning, match="outside the calibrated range 0-1.2 bar"):
        model_m2.shape(1.3)


def test_outside_the_range_raises_when_asked(model_m2):
    with pytest.raises(DataError, match="1.5 bar is outside the calibrated range"):
        model_m2.angles([0.2, 1.5], extrapolate=False)
    with pytest.raises(DataError, match="outside"):
        model_m2.shape(-0.1, extrapolate=False)


def test_inside_the_range_is_silent(model_m2):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model_m2.shape(np.linspace(0, 1.2, 50))


def test_nan_raises(model_m2):
    with pytest.raises(DataError, match="NaN"):
        model_m2.angles(np.nan)
    with pytest.raises(DataError, match="NaN"):
        model_m2.shape([0.1, np.nan])


def test_coefficients_frame(model_m2):
    frame = model_m2.coefficients
    assert list(frame["angle"]) == [f"phi{j}" for j in range(1, 8)]
    assert {"b0", "b1", "b2", "adj_r2", "S", "order"} <= set(frame.columns)


def test_coefficients_are_read_only(model_m2):
    with pytest.raises(ValueError):
        model_m2.coefficient_array[0, 0] = 1.0


def test_import_dak_model_needs_only_numpy():
    code = (
        "import sys, dak; from dak.core import DAKModel, load_model; "
        "bad = [m for m in ('pandas', 'statsmodels', 'matplotlib') if m in sys.modules]; "
        "print(','.join(bad))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
