"""Exercise 3, constant curvature or not: Eq. 2 fitted, its arc, its error on the markers, and why it fails."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from dak.stats.metrics import marker_errors_mm
from dak.teaching.checks import Check, _angles, _close, _first_mistake, _paper_model, _right, _unanswered, _wrong

# --- exercise 3: constant curvature or not -------------------------------------------------------------


def _cc_model():
    from dak.baselines import fit_constant_curvature
    from dak.paper.data import geometry

    return fit_constant_curvature(_angles(None), geometry())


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
    from dak.paper.data import validation

    task = "mean marker error of constant curvature"
    if _unanswered(mean_error_mm):
        return _wrong(task, "not answered yet", "replace the ... with the mean distance in mm")
    markers = validation()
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
    from dak.paper.data import geometry as paper_geometry

    task = "why constant curvature fails"
    if _unanswered(answer):
        return _wrong(
            task, "not answered yet", "answer one letter: " + "; ".join(f"{k}: {v}" for k, v in WHY_CHOICES.items())
        )
    geometry = paper_geometry()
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
