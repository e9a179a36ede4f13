"""DAKModel: evaluation, shapes, and the calibrated range."""

from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest

from dak.core.exceptions import ExtrapolationWarning, UsageError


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
    with pytest.raises(UsageError, match="1.5 bar is outside the calibrated range"):
        model_m2.angles([0.2, 1.5], extrapolate=False)
    with pytest.raises(UsageError, match="outside"):
        model_m2.shape(-0.1, extrapolate=False)


def test_inside_the_range_is_silent(model_m2):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model_m2.shape(np.linspace(0, 1.2, 50))


def test_nan_raises(model_m2):
    with pytest.raises(UsageError, match="NaN"):
        model_m2.angles(np.nan)
    with pytest.raises(UsageError, match="NaN"):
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


def test_a_pressure_just_outside_the_range_is_printed_so_that_it_differs_from_the_range():
    """15 psi is 1.0342135939752541 bar: "1.03421 bar is outside 0-1.03421 bar" told a user nothing (issue 31)."""
    from dak.core._format import distinct
    from dak.core.model import DAKModel
    from dak.synthetic import default_coefficients, make_geometry

    top = 15 * 0.0689475729316836
    model = DAKModel(default_coefficients(2), make_geometry(2), (0.0, top))
    with pytest.raises(UsageError) as info:
        model.angles(np.round(top, 10), extrapolate=False)
    value, high = str(info.value).split("pressure ")[1].split(" bar is outside the calibrated range 0-")
    assert value != high.removesuffix(" bar") and float(value) > float(high.removesuffix(" bar"))
    assert distinct(1.5, 0.0, 2.0) == ("1.5", "0", "2")  # as %g where that already differs
    assert distinct(0.1 + 0.2, 0.3) == ("0.30000000000000004", "0.3")


@pytest.mark.parametrize("top_bar", [15 * 0.0689475729316836, 12 * 0.0689475729316836, 25 * 0.0689475729316836,
                                     30 * 0.0689475729316836, 1.037, 0.8, 0.6])  # fmt: skip
@pytest.mark.parametrize("n, decimals, interior", [(13, 10, False), (5, None, False), (4, 2, True), (121, 10, False)])
def test_a_pressure_grid_never_leaves_the_calibrated_range(top_bar, n, decimals, interior):
    """Rounding 15 psi (1.0342135939752541 bar) to ten places lifted it past the top, and dak report failed (issue 31)."""
    from dak.core.model import DAKModel
    from dak.synthetic import default_coefficients, make_geometry

    model = DAKModel(default_coefficients(3), make_geometry(3), (0.0, top_bar))
    grid = model.pressure_grid(n, decimals, interior)
    assert len(grid) == n and np.all(np.diff(grid) > 0)
    assert grid.min() >= 0.0 and grid.max() <= top_bar
    if not interior:
        assert grid[0] == 0.0 and abs(grid[-1] - top_bar) <= 1e-10
    else:
        assert grid[0] > 0.0 and grid[-1] < top_bar
    model.angles(grid, extrapolate=False)  # no pressure refused
