"""One consistent public API: argument order, return types, exceptions, ``dak.<name>`` and ``import *``."""

from __future__ import annotations

import importlib
import inspect
import subprocess
import sys

import numpy as np
import pytest

import dak
from dak.core.exceptions import DataError, UsageError
from dak.gripper import ObjectSize


def test_import_star_gives_the_numpy_only_names_and_loads_nothing_heavy():
    code = (
        "import sys\nfrom dak import *\n"
        "heavy = [m for m in ('pandas', 'statsmodels', 'matplotlib', 'scipy') if m in sys.modules]\n"
        "print(','.join(heavy)); print(DAKModel.__name__, DataError.__name__, UsageError.__name__)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.splitlines()
    assert out == ["", "DAKModel DataError UsageError"]


def test_every_public_name_resolves_to_a_documented_object_at_a_public_home_and_the_lazy_ones_are_not_in_import_star():
    for name in dak.__all__ + list(dak.LAZY):
        obj = getattr(dak, name)
        home = getattr(obj, "__module__", None) or ""
        assert home.split(".")[0] == "dak" and not any(part.startswith("_") for part in home.split(".")), (name, home)
        assert (obj.__doc__ or "").strip(), f"dak.{name} has no docstring"
        assert getattr(importlib.import_module(home), name) is obj, (name, home)  # importable where it says it lives
    assert not set(dak.LAZY) & set(dak.__all__)
    assert dak.UsageError is UsageError and dak.joint_jacobian is dak.core.kinematics.joint_jacobian


def test_fitting_functions_take_angles_then_geometry():
    from dak.stats.fitting import fit
    from dak.stats.regression import fit_curves, fit_models
    from dak.stats.selection import fit_orders

    for function in (fit, fit_curves, fit_models, fit_orders):
        assert list(inspect.signature(function).parameters)[:2] == ["angles", "geometry"], function.__name__


def test_an_order_where_the_geometry_goes_is_a_clear_error():
    with pytest.raises(TypeError, match=r"fit\(angles, geometry, order\)"):
        dak.fit(dak.load_angles(), 2)


def test_pressure_for_opening_gives_a_float_for_one_width_and_an_array_for_many(model_m2):
    gripper = dak.Gripper(model_m2)
    one = [30, 30.0, np.float64(30.0), np.array(30.0)]
    answers = [gripper.pressure_for_opening(w) for w in one]
    assert all(type(a) is float for a in answers) and len(set(answers)) == 1
    safe = [gripper.pressure_for_opening(w, confidence=0.95) for w in one]
    assert all(type(a) is float for a in safe)
    many = gripper.pressure_for_opening(np.array([[30.0, 40.0]]))
    assert isinstance(many, np.ndarray) and many.shape == (1, 2)
    assert many[0, 0] == pytest.approx(answers[0], abs=1e-12)


def test_object_size_at_contact_always_gives_an_object_size(model_m2):
    gripper = dak.Gripper(model_m2)
    size = gripper.object_size_at_contact(0.6)
    assert isinstance(size, ObjectSize) and size.lower_mm < size.size_mm < size.upper_mm
    bare = dak.Gripper(dak.DAKModel(model_m2.coefficient_array, model_m2.geometry, model_m2.pressure_range_bar))
    assert (
        isinstance(bare.object_size_at_contact(0.6), ObjectSize) and bare.object_size_at_contact(0.6).lower_mm is None
    )


def test_the_model_raises_data_error_as_the_rest_of_the_package(model_m2):
    with pytest.raises(DataError, match="links in the geometry"):
        dak.DAKModel(model_m2.coefficient_array[:2], model_m2.geometry, (0.0, 1.2))
    with pytest.raises(DataError, match="NaN"):
        model_m2.shape(float("nan"))


@pytest.mark.parametrize("order", ["auto", "2"])
def test_dak_fit_gives_the_model_dak_fit_writes_on_a_sweep_with_both_branches(tmp_path, order):
    """Issue 32: dak.fit fitted a sweep's inflate, deflate and hold rows as one curve; dak fit fitted each branch."""
    from cli_run import run

    from dak.examples.sweep import sweep_angles
    from dak.io.config import DATA_DIR

    angles_csv, geometry_json = tmp_path / "angles.csv", DATA_DIR / "examples" / "geometry.json"
    sweep_angles(3).to_csv(angles_csv, index=False)
    written = run("fit", angles_csv, "--geometry", geometry_json, "--order", order, "-o", tmp_path / "model.json")
    assert written.returncode == 0, written.stderr
    on_disk = dak.load_model(tmp_path / "model.json")
    here = dak.fit(dak.load_angles(angles_csv), dak.load_geometry(geometry_json), order if order == "auto" else 2)
    assert here.branches == on_disk.branches == ("inflate", "deflate")
    for branch in here.branches:
        np.testing.assert_array_equal(
            here.branch_model(branch).coefficient_array, on_disk.branch_model(branch).coefficient_array
        )
    np.testing.assert_array_equal(here.shape(0.5, branch="deflate"), on_disk.shape(0.5, branch="deflate"))
