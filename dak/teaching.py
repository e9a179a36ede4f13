"""Checks for the classroom pack (``notebooks/teaching/``): each says what is right, or what is wrong and why.

Each exercise notebook ends its tasks with a check cell, ``dak.teaching.check_...(answer)``. A
check recomputes the answer with the project's own code (statsmodels fits, :mod:`dak.core`,
:mod:`dak.baselines`) and returns a :class:`Check`. A notebook shows it as a line starting with
✓ or ✗. When the answer is wrong, the check tries the typical mistakes one by one and, when one
of them reproduces the answer, names it in a hint:

- the paper's own φ_{i-1} misprint in Eq. 6 (the tables were computed with φ_i);
- degrees against radians;
- forgetting the rest point (P = 0, φ = 0), which Table 2 does not print;
- S computed with n instead of n − p (and its relatives: n − 1, the variance for the deviation);
- in adjusted R², plain R², or n in place of n − p;
- ``numpy.polyfit``'s highest-power-first order, a missing A0, swapped sine and cosine.

An answer left as ``...`` gets "not answered yet". With ``DAK_TEACHING_STRICT=1`` in the
environment a failed check raises :class:`AssertionError` instead (the tests run the solutions so).

``python -m dak.teaching handout DIR`` writes the exercise notebooks without their solutions
(:func:`write_handout`), which is what an instructor hands out.
"""

from __future__ import annotations

import functools
import html
import os
import re
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from dak.io.config import NOTEBOOKS_DIR
from dak.stats.metrics import marker_errors_mm

TEACHING_DIR = NOTEBOOKS_DIR / "teaching"
SOLUTIONS_DIR = TEACHING_DIR / "solutions"
STRICT_ENV = "DAK_TEACHING_STRICT"
RTOL = 1e-4  # an answer within 0.01 % of the reference is right (students round)


@dataclass(frozen=True)
class Check:
    """The verdict of one check: right or not, what was found, and a hint when it is wrong."""

    task: str
    passed: bool
    message: str
    hint: str | None = None

    def __str__(self) -> str:
        mark = "✓" if self.passed else "✗"
        text = f"{mark} {self.task}: {self.message}"
        return text + (f"\n  hint: {self.hint}" if self.hint else "")

    __repr__ = __str__

    def _repr_html_(self) -> str:
        colour = "#1b7d2c" if self.passed else "#b3261e"
        mark = "✓" if self.passed else "✗"
        hint = f"<br><i>hint:</i> {html.escape(self.hint)}" if self.hint else ""
        return (
            f"<div style='border-left:4px solid {colour};padding:0.3em 0.8em'><b style='color:{colour}'>{mark} "
            f"{html.escape(self.task)}</b>: {html.escape(self.message)}{hint}</div>"
        )


def _verdict(check: Check) -> Check:
    if not check.passed and os.environ.get(STRICT_ENV) == "1":
        raise AssertionError(str(check))
    return check


def _right(task: str, message: str) -> Check:
    return _verdict(Check(task, True, message))


def _wrong(task: str, message: str, hint: str | None) -> Check:
    return _verdict(Check(task, False, message, hint))


def _unanswered(answer: Any) -> bool:
    return answer is Ellipsis or answer is None


def _as_numbers(value: Any) -> np.ndarray:
    """An answer as a float array: any real number type (int, Fraction, Decimal, numpy scalars) or array of them.

    Raises TypeError or ValueError when it is not numbers.
    """
    if isinstance(value, (list, tuple)) and value and all(np.size(v) == 1 for v in value):
        # [D, C], each a number or a one-element array
        return np.array([np.asarray(v, dtype=float).reshape(-1)[0] for v in value], dtype=float)
    return np.asarray(value, dtype=float)


def _close(answer: Any, reference: Any, rtol: float = RTOL, atol: float = 1e-9) -> bool:
    """Whether the answer is the reference; a one-element array (``np.linalg.lstsq``'s residuals) counts as its number."""
    try:
        a, r = _as_numbers(answer), np.asarray(reference, dtype=float)
    except (TypeError, ValueError):
        return False
    if a.shape != r.shape and a.size == r.size and np.squeeze(a).shape == np.squeeze(r).shape:
        a, r = np.squeeze(a), np.squeeze(r)
    return a.shape == r.shape and bool(np.allclose(a, r, rtol=rtol, atol=atol))


def _shown(answer: Any) -> str:
    """An answer as a check's message prints it: a number with four significant digits, else its repr."""
    try:
        values = _as_numbers(answer)
    except (TypeError, ValueError):
        return repr(answer)
    return f"{float(values.reshape(-1)[0]):.4g}" if values.size == 1 else np.array2string(values, precision=4)


def _first_mistake(answer: Any, mistakes: Sequence[tuple[str, Callable[[], Any]]]) -> str | None:
    """The hint of the first typical mistake whose result is the answer, or None."""
    for hint, compute in mistakes:
        try:
            value = compute()
        except (ValueError, TypeError, ArithmeticError):
            continue
        if _close(answer, value):
            return hint
    return None


# --- exercise 1: fit the angles yourself -----------------------------------------------------------

REST_POINT_HINT = (
    "you fitted without the rest point. Table 2 starts at 0.1 bar, but at P = 0 the finger is straight "
    "(phi = 0), and the data file (and the paper's fit) include that row: keep the P = 0 rows."
)


def _angles(angles: pd.DataFrame | None) -> pd.DataFrame:
    from dak.io.inputs import load_angles

    return load_angles() if angles is None else angles


@functools.lru_cache(maxsize=8)
def _paper_model(order: int = 2, rest_point: bool = True) -> Any:
    """The package's fit of the paper's angles (M2 by default), made once for every check that needs it."""
    from dak.io.inputs import load_angles, load_geometry
    from dak.stats.regression import fit

    angles = load_angles()
    return fit(angles if rest_point else angles[angles["pressure_bar"] != 0], load_geometry(), order)


def _fit_angle(angle: int, order: int, angles: pd.DataFrame | None = None, rest_point: bool = True):
    """The package's statsmodels fit of phi_angle on 1, P, ..., P^order (the reference of exercise 1).

    The paper's angles are fitted once (:func:`_paper_model`); other angles are fitted by
    :func:`dak.stats.regression.fit` on a geometry of as many unit links (the lengths do not enter the angle fits).
    """
    if angles is None:
        return _paper_model(order, rest_point).fits[angle - 1]
    from dak.core.geometry import Geometry
    from dak.stats.regression import fit

    data = angles if rest_point else angles[angles["pressure_bar"] != 0]
    n = int(data["chamber"].max())
    return fit(data, Geometry(base_mm=(0.0, 0.0), lengths_mm=(1.0,) * n), order).fits[angle - 1]


def check_coefficients(b: Any, angle: int = 7, order: int = 2, angles: pd.DataFrame | None = None) -> Check:
    """Task 1a: the least-squares coefficients ``b0, b1, ...`` (increasing powers) of phi_angle, Eq. 4 or 5."""
    task = f"coefficients of phi{angle}, order {order}"
    if _unanswered(b):
        return _wrong(task, "not answered yet", "replace the ... with your array b0, b1, ...")
    ref = _fit_angle(angle, order, angles).params
    if _close(b, ref):
        return _right(task, "b = " + ", ".join(f"{v:.4f}" for v in ref) + " (statsmodels agrees)")
    hint = _first_mistake(
        b,
        [
            (
                "numpy.polyfit returns the highest power first; reverse it (b[::-1]) to get b0, b1, ...",
                lambda: ref[::-1],
            ),
            (REST_POINT_HINT, lambda: _fit_angle(angle, order, angles, rest_point=False).params),
            (
                "the angles are in degrees: do not convert them to radians before fitting",
                lambda: np.deg2rad(ref),
            ),
        ],
    )
    if np.size(b) != len(ref):
        hint = hint or f"order {order} has {order + 1} coefficients b0..b{order}"
    return _wrong(
        task,
        "not the least-squares fit",
        hint or "build X with columns 1, P, P^2 (up to the order) and solve X b = phi by least squares",
    )


def _check_number(
    task: str,
    answer: Any,
    missing: str,
    reference: float,
    right: str,
    mistakes: Sequence[tuple[str, Callable[[], Any]]],
    wrong: str,
    fallback: str,
    rtol: float = RTOL,
) -> Check:
    """The check of one number: not answered yet (hint ``missing``), right (saying ``right``), or wrong with the
    hint of the first typical mistake it is (else ``fallback``)."""
    if _unanswered(answer):
        return _wrong(task, "not answered yet", missing)
    if _close(answer, reference, rtol=rtol):
        return _right(task, right)
    return _wrong(task, wrong, _first_mistake(answer, mistakes) or fallback)


def check_s(S: Any, angle: int = 7, order: int = 2, angles: pd.DataFrame | None = None) -> Check:
    """Task 1b: S, the standard error of the regression, ``sqrt(SSR / (n - p))`` with p = order + 1."""
    result = _fit_angle(angle, order, angles)
    n, p, ssr = result.nobs, order + 1, result.ssr
    ref = float(np.sqrt(result.scale))
    mistakes = [
        (
            f"you divided SSR by n = {n:g}; S divides by the residual degrees of freedom n - p = {n - p:g} "
            f"(p = {p} coefficients were estimated from the same data)",
            lambda: np.sqrt(ssr / n),
        ),
        (
            f"divide by n - p = {n - p:g}, not n - 1: the fit estimated p = {p} coefficients",
            lambda: np.sqrt(ssr / (n - 1)),
        ),
        ("that is S squared (the residual variance): take the square root", lambda: ssr / (n - p)),
        (REST_POINT_HINT, lambda: np.sqrt(_fit_angle(angle, order, angles, rest_point=False).scale)),
        ("S is in degrees, like the angles: do not convert to radians", lambda: np.deg2rad(ref)),
    ]
    right = f"S = {ref:.4f} deg on n - p = {n:g} - {p} = {n - p:g} degrees of freedom (statsmodels agrees)"
    fallback = "S = sqrt(SSR / (n - p)), SSR the sum of squared residuals"
    task, missing = f"S of phi{angle}, order {order}", "replace the ... with your S in degrees"
    return _check_number(task, S, missing, ref, right, mistakes, f"S is not {_shown(S)}", fallback)


def check_adjusted_r2(value: Any, angle: int = 7, order: int = 2, angles: pd.DataFrame | None = None) -> Check:
    """Task 1c: adjusted R², ``1 - (1 - R^2) (n - 1) / (n - p)``."""
    result = _fit_angle(angle, order, angles)
    n, p, r2 = result.nobs, order + 1, result.rsquared
    ref = float(result.rsquared_adj)
    mistakes = [
        ("that is plain R²; the adjusted R² penalises each coefficient: 1 - (1 - R²)(n - 1)/(n - p)", lambda: r2),
        (f"use n - p = {n - p:g} in the denominator, not n", lambda: 1 - (1 - r2) * (n - 1) / n),
        (
            f"p counts every coefficient, b0 included: p = {p}, so the denominator is n - p, not n - p - 1",
            lambda: 1 - (1 - r2) * (n - 1) / (n - p - 1),
        ),
        (REST_POINT_HINT, lambda: _fit_angle(angle, order, angles, rest_point=False).rsquared_adj),
    ]
    right = f"adjusted R² = {ref:.6f} (statsmodels' rsquared_adj agrees)"
    fallback = "adjusted R² = 1 - (1 - R²)(n - 1)/(n - p), R² = 1 - SSR/SST"
    task, missing = f"adjusted R² of phi{angle}, order {order}", "replace the ... with your adjusted R²"
    return _check_number(task, value, missing, ref, right, mistakes, "not the adjusted R²", fallback, rtol=1e-6)


def residual_pattern(angle: int = 7, order: int = 1, angles: pd.DataFrame | None = None) -> str:
    """The sign pattern of a fit's mean residual per pressure, lowest pressure first (``"--+++++-"``)."""
    result = _fit_angle(angle, order, angles)
    data = _angles(angles)
    data = data[data["chamber"] == angle]
    means = pd.Series(result.resid, index=data["pressure_bar"].to_numpy()).groupby(level=0).mean()
    return "".join("+" if r > 0 else "-" for r in means)


def check_residual_reading(answer: Any, angle: int = 7, angles: pd.DataFrame | None = None) -> Check:
    """Task 1d: which model, ``"M1"`` or ``"M2"``, leaves a systematic (curved) pattern in its residuals?"""
    task = f"reading the residuals of phi{angle}"
    if _unanswered(answer):
        return _wrong(task, "not answered yet", 'answer "M1" or "M2"')
    patterns = {m: residual_pattern(angle, k, angles) for m, k in (("M1", 1), ("M2", 2))}
    runs = {m: len(re.findall(r"\++|-+", pattern)) for m, pattern in patterns.items()}  # blocks of one sign
    curved = min(runs, key=runs.get)  # fewer, longer runs of one sign: a shape the model misses
    said = str(answer).strip().upper()
    evidence = f"mean residual signs by pressure: M1 {patterns['M1']}, M2 {patterns['M2']}"
    if said == curved:
        return _right(
            task, f"{curved}'s residuals run in long blocks of one sign, a curve it cannot follow ({evidence})"
        )
    if said not in ("M1", "M2"):
        return _wrong(task, f"{answer!r} is neither model", 'answer "M1" or "M2"')
    return _wrong(
        task,
        f"{said}'s residuals change sign often, like noise",
        f"look for long runs of one sign: {evidence}. A straight line through a bending curve is wrong in the middle and at both ends.",
    )


# --- exercise 2: write Eq. 6 --------------------------------------------------------------------------


def _fk_cases() -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Angles, lengths and bases to try a student's forward kinematics on: the paper's finger and a random one."""
    from dak.io.inputs import load_geometry

    geometry = load_geometry()
    model = _paper_model()
    lengths, base = geometry.lengths_array(), np.asarray(geometry.base_mm, dtype=float)
    cases = [(model.angles(p), lengths, base) for p in (0.3, 0.9, 1.2)]
    rng = np.random.default_rng(2022)
    cases.append((np.cumsum(rng.uniform(2, 25, 5)), rng.uniform(5, 15, 5), rng.uniform(-5, 5, 2)))
    return cases


def _fk_case(forward_kinematics: Callable, task: str, phi, lengths, base) -> Check | None:
    """None when the student's function agrees with Eq. 6 on one finger; else the failed check."""
    from dak.core.kinematics import joint_positions

    ref = joint_positions(phi, lengths, base)
    try:
        got = np.asarray(forward_kinematics(phi.copy(), lengths.copy(), base.copy()), dtype=float)
    except Exception as exc:  # noqa: BLE001 - the student's code may fail in any way; say how
        return _wrong(task, f"your function raised {type(exc).__name__}: {exc}", None)
    if _close(got, ref, atol=1e-6):
        return None
    n = len(phi)
    if got.shape == (n, 2) and _close(got, ref[1:], atol=1e-6):
        return _wrong(task, f"{n} points instead of {n + 1}", "return A0 (the base) too, as the first row")
    if got.shape != ref.shape:
        return _wrong(task, f"shape {got.shape}, expected {ref.shape}", "one row per joint A0..AN, columns x and y")
    hint = _first_mistake(
        got,
        [
            (
                "you used phi_{i-1} for link i, as Eq. 6 is printed. The printed index is a misprint: the "
                "tables of Section 4.3 were computed with phi_i (notebook 03 measures both); link i points at phi_i",
                lambda: joint_positions(phi, lengths, base, convention="printed"),
            ),
            (
                "numpy's cos and sin take radians: convert phi with np.deg2rad first",
                lambda: _kernel_chain(phi, lengths, base),
            ),
            ("start at A0 = base_mm, not at the origin", lambda: joint_positions(phi, lengths, (0.0, 0.0))),
            (
                "angles are measured from the x axis: x grows with l cos(phi), y with l sin(phi)",
                lambda: (ref - base)[:, ::-1] + base,
            ),
        ],
    )
    return _wrong(
        task, "the joints are not where Eq. 6 puts them", hint or "A_i = A_{i-1} + l_i (cos phi_i, sin phi_i)"
    )


def check_forward_kinematics(forward_kinematics: Any) -> Check:
    """Task 2a: your Eq. 6, ``forward_kinematics(phi_deg, lengths_mm, base_mm)`` -> joints A0..AN, shape (N + 1, 2)."""
    task = "Eq. 6, forward kinematics"
    if _unanswered(forward_kinematics) or not callable(forward_kinematics):
        return _wrong(
            task, "not answered yet", "define forward_kinematics(phi_deg, lengths_mm, base_mm) and pass the function"
        )
    for phi, lengths, base in _fk_cases():
        wrong = _fk_case(forward_kinematics, task, phi, lengths, base)
        if wrong is not None:
            return wrong
    return _right(task, "your loop puts every joint where dak's Eq. 6 does, on the paper's finger and on a random one")


def _kernel_chain(phi_deg: np.ndarray, lengths: np.ndarray, base: np.ndarray) -> np.ndarray:
    """Eq. 6 with the angles' degrees taken as radians (the mistake)."""
    from dak.core import _kernel

    return _kernel.chain(np.asarray(phi_deg, dtype=float), lengths, base)


def check_relative_angles(q: Any, pressure_bar: float = 0.9) -> Check:
    """Task 2b: the relative angles q_1..q_N of Eq. 7 on the paper's finger (M2) at ``pressure_bar``."""

    task = f"Eq. 7, relative angles at {pressure_bar:g} bar"
    if _unanswered(q):
        return _wrong(task, "not answered yet", "replace the ... with q_1..q_N")
    phi = _paper_model().angles(pressure_bar)
    ref = np.diff(phi, prepend=0.0)
    if _close(q, ref):
        return _right(task, f"q = {', '.join(f'{v:.2f}' for v in ref)} deg; they sum to phi_N = {phi[-1]:.2f} deg")
    hint = _first_mistake(
        q,
        [
            (
                "q_1 = phi_1 - phi_0 with phi_0 = 0: keep the first link's angle (np.diff(phi, prepend=0))",
                lambda: np.diff(phi),
            ),
            ("q_i = phi_i - phi_{i-1}, not phi_{i-1} - phi_i", lambda: -ref),
            ("the relative angles are in degrees, like phi", lambda: np.deg2rad(ref)),
        ],
    )
    return _wrong(task, "not the relative angles", hint or "q_i = phi_i - phi_{i-1}, phi_0 = 0")


# --- exercise 3: constant curvature or not -------------------------------------------------------------


def _cc_model():
    from dak.baselines import fit_constant_curvature
    from dak.io.inputs import load_geometry

    return fit_constant_curvature(_angles(None), load_geometry())


def check_eq2_coefficients(D: Any, C: Any) -> Check:
    """Task 3a: Eq. 2's tip-angle law ``theta = D P + C P^2`` (no constant term) fitted to phi_N by least squares."""
    from statsmodels.regression.linear_model import OLS

    task = "Eq. 2 fitted to the tip angle"
    if _unanswered(D) or _unanswered(C):
        return _wrong(task, "not answered yet", "replace the ... with D (deg/bar) and C (deg/bar^2)")
    ref = np.asarray(_cc_model().coefficients)
    if _close([D, C], ref):
        sign = "+" if ref[1] >= 0 else "-"
        return _right(task, f"theta(P) = {ref[0]:.3f} P {sign} {abs(ref[1]):.3f} P^2 deg")

    def with_intercept():
        tip = _angles(None)
        tip = tip[tip["chamber"] == tip["chamber"].max()]
        p = tip["pressure_bar"].to_numpy(dtype=float)
        return OLS(tip["phi_deg"].to_numpy(dtype=float), np.column_stack([np.ones_like(p), p, p**2])).fit().params[1:]

    hint = _first_mistake(
        [D, C],
        [
            ("Eq. 2 has no constant term (theta(0) = 0): leave the column of ones out of X", with_intercept),
            ("D multiplies P and C multiplies P^2: you swapped them", lambda: ref[::-1]),
            ("theta is in degrees: fit the angles as they are", lambda: np.deg2rad(ref)),
        ],
    )
    return _wrong(
        task, "not the least-squares fit of Eq. 2", hint or "regress phi_N on P and P^2, without an intercept"
    )


def _arc_case(arc_joints: Callable, task: str, theta: float, lengths, base) -> Check | None:
    """None when the student's arc agrees with Eq. 3 on one finger; else the failed check."""
    from dak.baselines import arc_points

    s = np.r_[0.0, np.cumsum(lengths)]
    L = lengths.sum()
    ref = arc_points(theta, L, s, base)
    try:
        got = np.asarray(arc_joints(theta, lengths.copy(), base.copy()), dtype=float)
    except Exception as exc:  # noqa: BLE001 - the student's code may fail in any way; say how
        return _wrong(task, f"your function raised {type(exc).__name__}: {exc}", None)
    if _close(got, ref, atol=1e-6):
        return None
    if got.shape != ref.shape:
        return _wrong(
            task,
            f"shape {got.shape}, expected {ref.shape}",
            "one row per joint A0..AN, at arc lengths 0, l1, l1 + l2, ...",
        )
    hint = _first_mistake(
        got,
        [
            (
                "theta is in degrees: R = L / theta needs theta in radians (np.deg2rad)",
                lambda: arc_points(np.rad2deg(theta), L, s, base),
            ),
            ("start the arc at A0 = base_mm", lambda: arc_points(theta, L, s)),
            (
                "the finger bends towards +y: y = R (1 - cos(k s)), not R (cos(k s) - 1)",
                lambda: ref * [1, -1] + [0, 2 * base[1]],
            ),
        ],
    )
    return _wrong(
        task,
        "the joints are not on the arc of Eq. 3",
        hint or "k = theta / L; x = sin(k s)/k, y = (1 - cos(k s))/k, from A0",
    )


def check_arc(arc_joints: Any) -> Check:
    """Task 3b: ``arc_joints(theta_deg, lengths_mm, base_mm)``: the joints on a constant-curvature arc (Eq. 3)."""
    task = "the constant-curvature joints (Eq. 3)"
    if _unanswered(arc_joints) or not callable(arc_joints):
        return _wrong(
            task, "not answered yet", "define arc_joints(theta_deg, lengths_mm, base_mm) and pass the function"
        )
    fingers = [
        (60.0, np.array([8.5, 8.5, 10.0, 10.0, 10.0, 10.0, 8.5]), np.array([16.75, 10.0])),
        (95.0, np.full(4, 12.0), np.zeros(2)),
    ]
    for theta, lengths, base in fingers:
        wrong = _arc_case(arc_joints, task, theta, lengths, base)
        if wrong is not None:
            return wrong
    return _right(task, "your joints lie on dak's arc for both test fingers")


def check_marker_error(mean_error_mm: Any) -> Check:
    """Task 3c: the mean Euclidean distance between the constant-curvature joints and the 28 markers."""
    from dak.io.inputs import load_validation

    task = "mean marker error of constant curvature"
    if _unanswered(mean_error_mm):
        return _wrong(task, "not answered yet", "replace the ... with the mean distance in mm")
    markers = load_validation()
    errors = marker_errors_mm(_cc_model(), markers)
    ref = float(errors.mean())
    dak_error = float(marker_errors_mm(_paper_model(), markers).mean())
    if _close(mean_error_mm, ref):
        return _right(task, f"{ref:.2f} mm over {len(errors)} markers, against {dak_error:.2f} mm for DAK (M2)")
    tips = markers["joint"] == markers["joint"].max()
    hint = _first_mistake(
        mean_error_mm,
        [
            (
                "that is the root-mean-square distance; the task asks for the mean",
                lambda: float(np.sqrt((errors**2).mean())),
            ),
            (
                "you used the tip markers only; average over all markers A1..AN",
                lambda: float(errors[tips.to_numpy()].mean()),
            ),
            ("that is DAK's error; the task asks for the constant-curvature arc's", lambda: dak_error),
        ],
    )
    return _wrong(
        task,
        "not the mean distance",
        hint or "for each marker, the distance to the arc's joint of the same number, then the mean",
    )


#: the answers task 3d offers, by letter
WHY_CHOICES = {
    "A": "the pressure range is too small to fit Eq. 2",
    "B": "the chambers do not bend alike: the relative angles q_j differ along the finger, so its curvature is not constant",
    "C": "the markers are too noisy to tell",
    "D": "Eq. 2 lacks a constant term",
}


def check_why_constant_curvature_fails(answer: Any, pressure_bar: float = 0.9) -> Check:
    """Task 3d: why does constant curvature fail on this finger? One of :data:`WHY_CHOICES`' letters."""
    from dak.io.inputs import load_geometry

    task = "why constant curvature fails"
    if _unanswered(answer):
        return _wrong(
            task, "not answered yet", "answer one letter: " + "; ".join(f"{k}: {v}" for k, v in WHY_CHOICES.items())
        )
    geometry = load_geometry()
    model = _paper_model()
    q = model.relative_angles(pressure_bar)
    per_mm = q / geometry.lengths_array()  # a constant curvature would bend every millimetre alike
    evidence = (
        f"at {pressure_bar:g} bar the links bend {per_mm.min():.2f} to {per_mm.max():.2f} deg/mm "
        f"(q = {q.min():.1f} to {q.max():.1f} deg), a constant curvature would give one value"
    )
    said = str(answer).strip().upper()[:1]
    if said == "B":
        return _right(task, evidence)
    hints = {
        "A": "13 pressures over 0-1.2 bar fit Eq. 2 with a small S; the fit is not the problem",
        "C": "the markers agree with DAK to about 1 mm, far closer than to the arc",
        "D": "theta(0) = 0 is right for a straight finger at rest; a constant term would not change the shape of the arc",
    }
    return _wrong(
        task, f"not {said or answer!r}", hints.get(said, "answer A, B, C or D") + f"; look at the data: {evidence}"
    )


# --- the handout ------------------------------------------------------------------------------------------

SOLUTION_BLOCK = re.compile(r"^([ \t]*)# BEGIN SOLUTION\n.*?^[ \t]*# END SOLUTION\n?", re.S | re.M)
EXERCISE_PLACEHOLDER = "...  # your code here"


def exercise_source(source: str) -> str:
    """A solution cell's code with each ``# BEGIN SOLUTION`` .. ``# END SOLUTION`` block cut (nbgrader's markers).

    The block's lines ``# ANSWER: name = ...`` are what the student sees instead (``name = ...``);
    a block without one becomes ``...  # your code here``.
    """

    def cut(match: re.Match) -> str:
        indent, block = match.group(1), match.group(0)
        shown = re.findall(r"^[ \t]*# ANSWER: (.*)$", block, re.M) or [EXERCISE_PLACEHOLDER]
        return "".join(f"{indent}{line}\n" for line in shown)

    return SOLUTION_BLOCK.sub(cut, source)


def exercise_notebook(solution: Any) -> Any:
    """The exercise a solution notebook gives: solution blocks cut, outputs cleared, ``solution``-tagged markdown dropped."""
    import copy

    nb = copy.deepcopy(solution)
    cells = []
    for cell in nb.cells:
        tags = cell.get("metadata", {}).get("tags", [])
        if "solution" in tags:
            continue
        if cell.cell_type == "code":
            cell.source = exercise_source(cell.source)
            cell.outputs, cell.execution_count = [], None
        cells.append(cell)
    nb.cells = cells
    return nb


def write_handout(destination: str | Path, solutions: Path = SOLUTIONS_DIR) -> list[Path]:
    """Write the exercise notebooks (no solutions) into ``destination``; returns the files written."""
    import nbformat

    from dak.core._files import atomic_write

    destination = Path(destination)
    destination.mkdir(parents=True, exist_ok=True)
    written = []
    for path in sorted(Path(solutions).glob("*.ipynb")):
        nb = exercise_notebook(nbformat.read(path, as_version=4))
        target = destination / path.name
        with atomic_write(target) as stream:
            stream.write(nbformat.writes(nb) + "\n")
        written.append(target)
    return written


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m dak.teaching handout DIR``: write the exercises without their solutions into DIR."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m dak.teaching", description=main.__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    handout = sub.add_parser("handout", help="write the exercise notebooks, without solutions, into DIR")
    handout.add_argument("destination", type=Path, metavar="DIR")
    args = parser.parse_args(argv)
    from dak.io.config import missing_checkout

    if missing := missing_checkout("python -m dak.teaching handout"):
        print(f"python -m dak.teaching: error: {missing}", file=sys.stderr)
        return 2
    for path in write_handout(args.destination):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
