"""The classroom pack: the solutions run with every check passing, and each check fails on its typical mistakes.

Feeding each check the wrong answers students give, and seeing it fail with the right hint, is
what shows that the checks can fail at all.
"""

from __future__ import annotations

import json
import re

import nbformat
import numpy as np
import pytest

import dak
from dak import teaching

SOLUTIONS = sorted(teaching.SOLUTIONS_DIR.glob("*.ipynb"))


def _strict(monkeypatch):
    monkeypatch.delenv(teaching.STRICT_ENV, raising=False)


@pytest.fixture(autouse=True)
def not_strict(monkeypatch):
    _strict(monkeypatch)


def _fails_with(check, *words):
    assert not check.passed, str(check)
    assert check.hint is not None and all(w in check.hint for w in words), str(check)
    assert str(check).startswith("✗")


# --- exercise 1 -----------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def phi7():
    angles = dak.paper.angles()
    tip = angles[angles["chamber"] == 7]
    return tip["pressure_bar"].to_numpy(), tip["phi_deg"].to_numpy()


def _lstsq(P, y, order):
    X = np.column_stack([P**k for k in range(order + 1)])
    b = np.linalg.lstsq(X, y, rcond=None)[0]
    return X, b, y - X @ b


def test_coefficients_right_and_their_typical_mistakes(phi7):
    P, y = phi7
    _, b, _ = _lstsq(P, y, 2)
    assert teaching.check_coefficients(b, 7, 2).passed
    _fails_with(teaching.check_coefficients(np.polyfit(P, y, 2), 7, 2), "highest power first")
    rest = P != 0
    _fails_with(teaching.check_coefficients(_lstsq(P[rest], y[rest], 2)[1], 7, 2), "rest point")
    _fails_with(teaching.check_coefficients(_lstsq(P, np.deg2rad(y), 2)[1], 7, 2), "degrees")
    assert not teaching.check_coefficients(..., 7, 2).passed


def test_s_right_and_n_instead_of_n_minus_p(phi7):
    P, y = phi7
    _, _, r = _lstsq(P, y, 2)
    n = len(y)
    ssr = float(r @ r)
    assert teaching.check_s(np.sqrt(ssr / (n - 3)), 7, 2).passed
    _fails_with(teaching.check_s(np.sqrt(ssr / n), 7, 2), "n - p")
    _fails_with(teaching.check_s(np.sqrt(ssr / (n - 1)), 7, 2), "not n - 1")
    _fails_with(teaching.check_s(ssr / (n - 3), 7, 2), "square root")
    rest = P != 0
    r12 = _lstsq(P[rest], y[rest], 2)[2]
    _fails_with(teaching.check_s(np.sqrt(r12 @ r12 / (len(r12) - 3)), 7, 2), "rest point")


def test_adjusted_r2_right_and_its_mistakes(phi7):
    P, y = phi7
    _, _, r = _lstsq(P, y, 1)
    n, p = len(y), 2
    r2 = 1 - (r @ r) / np.sum((y - y.mean()) ** 2)
    assert teaching.check_adjusted_r2(1 - (1 - r2) * (n - 1) / (n - p), 7, 1).passed
    _fails_with(teaching.check_adjusted_r2(r2, 7, 1), "plain R²")
    _fails_with(teaching.check_adjusted_r2(1 - (1 - r2) * (n - 1) / n, 7, 1), "not n")
    _fails_with(teaching.check_adjusted_r2(1 - (1 - r2) * (n - 1) / (n - p - 1), 7, 1), "b0 included")


def test_answers_from_lstsq_are_one_element_arrays_and_any_real_number_type_counts(phi7):
    """np.linalg.lstsq, as exercise 1 says to use it, returns the residual sum of squares with shape (1,)."""
    from decimal import Decimal
    from fractions import Fraction

    P, y = phi7
    X = np.column_stack([P**k for k in range(3)])
    b, res, *_ = np.linalg.lstsq(X, y, rcond=None)
    assert res.shape == (1,)
    n = len(y)
    S = np.sqrt(res / (n - 3))
    assert teaching.check_s(S, angle=7, order=2).passed
    _fails_with(teaching.check_s(np.sqrt(res / n), 7, 2), "n - p")
    assert "S is not 0.7722" in str(teaching.check_s(np.sqrt(res / n), 7, 2))
    r2 = 1 - res / np.sum((y - y.mean()) ** 2)
    adj = 1 - (1 - r2) * (n - 1) / (n - 3)
    assert teaching.check_adjusted_r2(adj, 7, 2).passed
    assert teaching.check_adjusted_r2(np.array([[float(adj[0])]]), 7, 2).passed  # (1, 1) too
    _fails_with(teaching.check_adjusted_r2(r2, 7, 2), "plain R²")
    value = float(S[0])
    for kind in (np.float32(value), Decimal(repr(value)), Fraction(value), [value]):
        assert teaching.check_s(kind, 7, 2).passed, type(kind)
    assert not teaching.check_s(S[:0], 7, 2).passed  # an empty array is not an answer


def test_the_handed_out_exercise_1_does_not_give_task_1a_away():
    exercise = next(p for p in (teaching.TEACHING_DIR).glob("1-*.ipynb"))
    code = [c["source"] for c in json.loads(exercise.read_text())["cells"] if c["cell_type"] == "code"]
    assert not any("lstsq" in "".join(source) for source in code), "a handed-out cell computes the coefficients"


def test_the_residual_reading_is_decided_by_the_data():
    assert teaching.check_residual_reading("M1").passed
    _fails_with(teaching.check_residual_reading("M2"), "runs of one sign")
    assert not teaching.check_residual_reading("M3").passed
    m1, m2 = teaching.residual_pattern(7, 1), teaching.residual_pattern(7, 2)
    assert len(m1) == len(m2) == 13 and m1.count("+-") + m1.count("-+") < m2.count("+-") + m2.count("-+")


# --- exercise 2 -----------------------------------------------------------------------------------------


def _loop(use_previous=False, radians=True, with_base=True, swap=False):
    def forward_kinematics(phi_deg, lengths_mm, base_mm):
        phi = np.asarray(phi_deg, dtype=float)
        if use_previous:
            phi = np.r_[0.0, phi[:-1]]
        if radians:
            phi = np.deg2rad(phi)
        x, y = base_mm if with_base else (0.0, 0.0)
        joints = [(x, y)]
        for a, length in zip(phi, lengths_mm):
            dx, dy = length * np.cos(a), length * np.sin(a)
            if swap:
                dx, dy = dy, dx
            x, y = x + dx, y + dy
            joints.append((x, y))
        return np.array(joints)

    return forward_kinematics


def test_forward_kinematics_right_and_each_typical_mistake():
    assert teaching.check_forward_kinematics(_loop()).passed
    _fails_with(teaching.check_forward_kinematics(_loop(use_previous=True)), "phi_{i-1}", "misprint")
    _fails_with(teaching.check_forward_kinematics(_loop(radians=False)), "radians")
    _fails_with(teaching.check_forward_kinematics(_loop(with_base=False)), "A0")
    _fails_with(teaching.check_forward_kinematics(_loop(swap=True)), "cos")
    _fails_with(teaching.check_forward_kinematics(lambda phi, lengths, base: _loop()(phi, lengths, base)[1:]), "A0")
    broken = teaching.check_forward_kinematics(lambda *a: 1 / 0)
    assert not broken.passed and "ZeroDivisionError" in broken.message
    assert not teaching.check_forward_kinematics(...).passed


def test_relative_angles_and_the_dropped_first_link(model_m2):
    phi = model_m2.angles(0.9)
    assert teaching.check_relative_angles(np.diff(phi, prepend=0.0), 0.9).passed
    _fails_with(teaching.check_relative_angles(np.diff(phi), 0.9), "prepend")
    _fails_with(teaching.check_relative_angles(-np.diff(phi, prepend=0.0), 0.9), "not phi_{i-1} - phi_i")


# --- exercise 3 -----------------------------------------------------------------------------------------


def test_eq2_right_and_with_an_intercept(phi7):
    P, y = phi7
    D, C = np.linalg.lstsq(np.column_stack([P, P**2]), y, rcond=None)[0]
    assert teaching.check_eq2_coefficients(D, C).passed
    b = np.linalg.lstsq(np.column_stack([np.ones_like(P), P, P**2]), y, rcond=None)[0]
    _fails_with(teaching.check_eq2_coefficients(b[1], b[2]), "no constant term")
    _fails_with(teaching.check_eq2_coefficients(C, D), "swapped")


def _arc(degrees=False, with_base=True, down=False):
    def arc_joints(theta_deg, lengths_mm, base_mm):
        s = np.concatenate([[0.0], np.cumsum(lengths_mm)])
        k = (theta_deg if degrees else np.deg2rad(theta_deg)) / np.sum(lengths_mm)
        y = (1 - np.cos(k * s)) / k
        points = np.column_stack([np.sin(k * s) / k, -y if down else y])
        return (np.asarray(base_mm, dtype=float) if with_base else 0.0) + points

    return arc_joints


def test_arc_right_and_its_mistakes():
    assert teaching.check_arc(_arc()).passed
    _fails_with(teaching.check_arc(_arc(degrees=True)), "radians")
    _fails_with(teaching.check_arc(_arc(with_base=False)), "A0")
    _fails_with(teaching.check_arc(_arc(down=True)), "+y")


def test_marker_error_right_and_its_mistakes():
    from dak.baselines import fit_constant_curvature

    errors = teaching.marker_errors_mm(
        fit_constant_curvature(dak.paper.angles(), dak.paper.geometry()), dak.paper.validation()
    )
    assert len(errors) == 28
    assert teaching.check_marker_error(errors.mean()).passed
    _fails_with(teaching.check_marker_error(np.sqrt((errors**2).mean())), "root-mean-square")
    dak_mean = teaching.marker_errors_mm(
        dak.fit(dak.paper.angles(), geometry=dak.paper.geometry()), dak.paper.validation()
    ).mean()
    _fails_with(teaching.check_marker_error(dak_mean), "DAK's error")
    assert errors.mean() > 3 * dak_mean  # what the exercise shows


def test_why_constant_curvature_fails():
    assert teaching.check_why_constant_curvature_fails("B").passed
    for wrong in "ACD":
        _fails_with(teaching.check_why_constant_curvature_fails(wrong), "deg/mm")


def test_strict_mode_raises_on_a_failed_check(monkeypatch):
    monkeypatch.setenv(teaching.STRICT_ENV, "1")
    with pytest.raises(AssertionError, match="✗"):
        teaching.check_why_constant_curvature_fails("A")
    assert teaching.check_why_constant_curvature_fails("B").passed


# --- the notebooks ----------------------------------------------------------------------------------------


def test_three_exercises_and_their_solutions():
    assert [p.name for p in SOLUTIONS] == ["1-fit-the-angles.ipynb", "2-write-eq6.ipynb", "3-constant-curvature.ipynb"]


@pytest.mark.parametrize("solution", SOLUTIONS, ids=[p.stem for p in SOLUTIONS])
def test_the_committed_exercise_is_its_solution_without_the_answers(solution):
    exercise = teaching.TEACHING_DIR / solution.name
    expected = teaching.exercise_notebook(nbformat.read(solution, as_version=4))
    assert nbformat.read(exercise, as_version=4) == expected, "run: python -m dak.teaching handout notebooks/teaching"
    text = exercise.read_text()
    assert "BEGIN SOLUTION" not in text and "= ..." in text
    for path in (solution, exercise):
        for cell in json.loads(path.read_text())["cells"]:
            assert cell.get("outputs", []) == [], f"{path.name}: commit without outputs"


def test_the_handout_leaves_the_solutions_out(tmp_path):
    written = teaching.write_handout(tmp_path / "handout")
    assert [p.name for p in written] == [p.name for p in SOLUTIONS]
    assert not (tmp_path / "handout" / "solutions").exists()
    assert all("BEGIN SOLUTION" not in p.read_text() for p in written)


@pytest.mark.slow
@pytest.mark.parametrize("solution", SOLUTIONS, ids=[p.stem for p in SOLUTIONS])
def test_the_solutions_run_and_every_check_passes(solution, monkeypatch):
    from dak.report import execute_notebook

    monkeypatch.setenv(teaching.STRICT_ENV, "1")  # a failed check raises, and the notebook stops
    executed = execute_notebook(solution)
    shown = [
        out.get("data", {}).get("text/plain", out.get("text", ""))
        for cell in executed.cells
        if cell.cell_type == "code"
        for out in cell.get("outputs", [])
    ]
    marks = "".join(shown)
    calls = sum(len(re.findall(r"\bcheck_\w+\(", c.source)) for c in executed.cells if c.cell_type == "code")
    assert calls >= 2 and marks.count("✓") == calls and "✗" not in marks


@pytest.mark.slow
@pytest.mark.parametrize("solution", SOLUTIONS, ids=[p.stem for p in SOLUTIONS])
def test_the_exercises_as_handed_out_run_to_the_end_and_every_check_says_what_is_missing(solution):
    from dak.report import execute_notebook

    executed = execute_notebook(teaching.TEACHING_DIR / solution.name)  # raises on any error in a cell
    marks = "".join(
        out.get("data", {}).get("text/plain", out.get("text", ""))
        for cell in executed.cells
        if cell.cell_type == "code"
        for out in cell.get("outputs", [])
    )
    assert "✓" not in marks and marks.count("✗") >= 2 and "hint:" in marks
