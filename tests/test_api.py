"""One consistent public API: argument order, return types, exceptions, ``dak.<name>`` and ``import *``."""

from __future__ import annotations

import importlib
import inspect
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dak
from dak.core.exceptions import DataError, UsageError
from dak.gripper import ObjectSize

ROOT = Path(__file__).resolve().parents[1]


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


def test_every_public_module_is_an_attribute_after_a_plain_import_dak():
    """In a fresh interpreter, ``import dak`` and then ``dak.stats.fitting`` (and every other public module, read
    from the folders) resolves through its package's lazy ``__getattr__``, whatever was imported before; and
    ``dir(dak)`` holds no name an import left behind."""
    code = """
import functools, importlib, pkgutil, sys
import dak
missing = []
for info in pkgutil.walk_packages(dak.__path__, "dak."):
    if any(part.startswith("_") for part in info.name.split(".")[1:]):
        continue
    parent, _, child = info.name.rpartition(".")
    package = sys.modules.get(parent) or functools.reduce(getattr, parent.split(".")[1:], dak)
    try:
        package.__getattr__(child) if child not in vars(package) else None
    except AttributeError as exc:
        missing.append(f"{info.name}: {exc}")
stray = sorted({"Any", "annotations", "importlib"} & set(dir(dak)))
print(missing, stray)
sys.exit(1 if missing or stray else 0)
"""
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    result = subprocess.run(
        [sys.executable, "-c", "import dak; dak.stats.fitting; dak.io.pressure_log; dak.app.kernels; dak.io.precision"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr


def test_fitting_functions_take_angles_then_geometry():
    from dak.stats.fitting import fit
    from dak.stats.regression import fit_curves, fit_models
    from dak.stats.selection import fit_orders

    for function in (fit, fit_curves, fit_models, fit_orders):
        assert list(inspect.signature(function).parameters)[:2] == ["angles", "geometry"], function.__name__


def test_an_order_where_the_geometry_goes_is_a_clear_error():
    with pytest.raises(TypeError, match=r"fit\(angles, geometry, order\)"):
        dak.fit(dak.paper.angles(), 2)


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


def test_the_model_raises_usage_error_for_its_arguments_as_the_rest_of_the_package(model_m2):
    with pytest.raises(UsageError, match="links in the geometry"):
        dak.DAKModel(model_m2.coefficient_array[:2], model_m2.geometry, (0.0, 1.2))
    with pytest.raises(UsageError, match="NaN"):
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


def test_no_module_raises_a_bare_value_error():
    """The exception policy of dak.core.exceptions: DataError for data, UsageError for an argument, never a bare one."""
    import ast

    bare = []
    for path in sorted((ROOT / "dak").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Raise) and node.exc is not None:
                call = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
                if isinstance(call, ast.Name) and call.id == "ValueError":
                    bare.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert bare == []


def test_no_docstring_promises_a_bare_value_error():
    """Nor does any docstring's Raises section: it names the UsageError or DataError the code raises."""
    import ast

    promised = []
    for path in sorted((ROOT / "dak").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Module)):
                doc = ast.get_docstring(node) or ""
                if "Raises\n------" in doc:
                    section = doc.split("Raises\n------", 1)[1].split("\n\n", 1)[0]
                    if any(line.strip() == "ValueError" for line in section.splitlines()):
                        promised.append(f"{path.relative_to(ROOT)}:{getattr(node, 'lineno', 1)}")
    assert promised == []


def test_one_fault_one_exception_wherever_it_is_met(model_m2, tmp_path):
    """A NaN pressure, a branch the model lacks, a negative pad: UsageError naming the keyword, in every module."""
    from dak.core.exceptions import UsageError
    from dak.export import export_c
    from dak.stats.regression import prediction_frame

    for call in (lambda: model_m2.angles([np.nan]), lambda: prediction_frame(model_m2.fits[0], [np.nan])):
        with pytest.raises(UsageError, match="^pressure_bar is NaN$"):
            call()
    with pytest.raises(UsageError, match="no branch 'deflate'"):
        model_m2.branch_model("deflate")
    with pytest.raises(UsageError, match="outside the calibrated range"):
        model_m2.angles([9.0], extrapolate=False)
    for call in (
        lambda: dak.Gripper(model_m2, pad_thickness_mm=-1),
        lambda: export_c(model_m2, tmp_path / "m.h", 100.0, -1.0),
    ):
        with pytest.raises(UsageError, match="^pad_thickness_mm must be >= 0, not -1$"):
            call()
    bad = tmp_path / "angles.csv"
    bad.write_text("pressure_bar,chamber,phi_deg\n0.1,1,x\n")
    with pytest.raises(DataError, match="angles.csv"):
        dak.load_angles(bad)
    assert issubclass(DataError, ValueError) and issubclass(UsageError, ValueError)


#: a test's significance level, not an interval's: the forward selections keep ``alpha`` (dak.stats.levels)
TEST_SIZE_ALPHA = {"choose_order", "model_selection", "selected_model", "choose_order_mixed"}


def test_one_name_for_each_quantity_in_every_public_signature():
    """A pressure is ``pressure_bar`` (never p, pressures_bar, pressures) and an interval's level ``confidence``."""
    import ast

    wrong = []
    for path in sorted((ROOT / "dak").rglob("*.py")):
        if any(part.startswith("_") and part != "__init__.py" for part in path.relative_to(ROOT).parts):
            continue
        tree = ast.parse(path.read_text())
        defs = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
        defs += [m for c in tree.body if isinstance(c, ast.ClassDef) for m in c.body if isinstance(m, ast.FunctionDef)]
        for node in defs:  # the module's functions and its classes' methods: what a user calls
            if not node.name.startswith("_"):
                for arg in node.args.args + node.args.kwonlyargs:
                    if arg.arg in {"p", "pressures_bar", "pressures", "p_bar", "level"} or (
                        arg.arg == "alpha" and node.name not in TEST_SIZE_ALPHA
                    ):
                        wrong.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name}({arg.arg})")
    assert wrong == []


def test_the_two_pressures_for_an_opening_take_the_same_arguments_in_the_same_order(model_m2):
    head = list(inspect.signature(dak.Gripper.pressure_for_opening).parameters)
    assert list(inspect.signature(dak.Gripper.pressure_for_safe_opening).parameters) == head
    from scipy.stats import norm

    gripper = dak.Gripper(model_m2)
    p_safe = gripper.pressure_for_opening(40.0, "tip", 0.9)
    # by its definition: there the one-sided 90 % lower bound of the tip gap is the width asked for
    width, sd = gripper.opening_sd(p_safe, "tip")
    assert abs(float(width - norm.ppf(0.9) * sd) - 40.0) < 1e-6
    assert p_safe < gripper.pressure_for_opening(40.0)  # room left for the model's error


def test_one_return_type_for_each_kind_of_result(model_m2):
    from dak.gripper import OpeningBand
    from dak.stats.uncertainty import delta_method, monte_carlo

    gripper = dak.Gripper(model_m2)
    band, size = gripper.opening_band(0.6), gripper.object_size_at_contact(0.6)
    assert isinstance(band, OpeningBand) and isinstance(size, ObjectSize)
    assert band.lower_mm < band.width_mm < band.upper_mm and size.lower_mm < size.size_mm < size.upper_mm
    mean, cov = delta_method(model_m2, 0.6)
    mc_mean, mc_cov, samples = monte_carlo(model_m2, 0.6, n_samples=50)
    assert mean.shape == mc_mean.shape == samples.shape[1:] == (model_m2.n_chambers, 2)  # A1..AN, each of them


def test_a_calibrated_branch_stays_that_branch():
    from dak.examples.sweep import sweep_angles

    sweep = dak.fit(sweep_angles(), dak.load_geometry(ROOT / "data" / "examples" / "geometry.json"), 2)
    markers = _sweep_markers(sweep)
    deflate = dak.with_shape_error(sweep.branch_model("deflate"), markers)
    assert deflate.branch == "deflate" and deflate.branches == ("deflate",)  # the branch it was calibrated on
    np.testing.assert_array_equal(deflate.shape(0.5), sweep.shape(0.5, branch="deflate"))


def _sweep_markers(model):
    """Markers on the model's own deflation shape at a few pressures (their noise is the test's business)."""
    import pandas as pd

    rng = np.random.default_rng(1)
    low, high = model.branch_model("deflate").pressure_range_bar
    rows = []
    for p in np.linspace(low, high, 6)[1:]:
        for j, (x, y) in enumerate(model.shape(p, branch="deflate")[1:], start=1):
            rows.append({"pressure_bar": p, "joint": j, "x_mm": x + rng.normal(0, 0.3), "y_mm": y + rng.normal(0, 0.3)})
    return pd.DataFrame(rows)


def test_a_geometry_built_in_python_is_checked_as_a_file_is():
    from dak.core.geometry import Geometry

    for base, lengths, fragment in (
        ((0, 0), (-5.0,), "link length 1"),
        ((0, 0), (), "one link length or more"),
        ((0,), (10.0,), "base_mm must be two"),
        ((0, 0), (float("nan"),), "link length 1"),
    ):
        with pytest.raises(dak.UsageError, match=fragment):
            Geometry(base, lengths)
    assert Geometry((0, 0), (10, 12)).lengths_mm == (10.0, 12.0)


def test_a_gripper_given_fingers_refuses_a_base_gap_it_would_ignore(model_m2):
    from dak.gripper import opposed_pair

    with pytest.raises(dak.UsageError, match="base_gap_mm spaces the default opposed pair"):
        dak.Gripper(model_m2, fingers=opposed_pair(60.0), base_gap_mm=5.0)
    assert dak.Gripper(model_m2, fingers=opposed_pair(60.0)).base_gap_mm is None
    assert dak.Gripper(model_m2).base_gap_mm == 100.0


def test_an_extrapolation_warning_names_the_users_line_whichever_method_raised_it(model_m2):
    import warnings

    high = model_m2.pressure_range_bar[1] + 0.1
    for method in ("angles", "relative_angles", "shape", "check_pressure"):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            getattr(model_m2, method)(high)
        assert [w.filename for w in caught] == [__file__], method
