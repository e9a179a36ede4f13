"""What every check of the classroom pack shares: the :class:`Check` it returns, and how an answer is compared."""

from __future__ import annotations

import functools
import html
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from dak.io.config import NOTEBOOKS_DIR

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


def _angles(angles: pd.DataFrame | None) -> pd.DataFrame:
    from dak.paper.data import angles as paper_angles

    return paper_angles() if angles is None else angles


@functools.lru_cache(maxsize=8)
def _paper_model(order: int = 2, rest_point: bool = True) -> Any:
    """The package's fit of the paper's angles (M2 by default), made once for every check that needs it."""
    from dak.paper.data import angles as paper_angles
    from dak.paper.data import geometry as paper_geometry
    from dak.stats.regression import fit_curves

    angles = paper_angles()
    return fit_curves(angles if rest_point else angles[angles["pressure_bar"] != 0], paper_geometry(), order)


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
