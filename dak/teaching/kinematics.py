"""Exercise 2, write Eq. 6: the forward kinematics as a loop, and the relative angles of Eq. 7."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from dak.teaching.checks import Check, _close, _first_mistake, _paper_model, _right, _unanswered, _wrong

# --- exercise 2: write Eq. 6 --------------------------------------------------------------------------


def _fk_cases() -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Angles, lengths and bases to try a student's forward kinematics on: the paper's finger and a random one."""
    from dak.paper.data import geometry as paper_geometry

    geometry = paper_geometry()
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
    from dak.core import kernel

    return kernel.chain(np.asarray(phi_deg, dtype=float), lengths, base)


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
