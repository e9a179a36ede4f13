"""Exercise 1, fit the angles yourself: the coefficients, S, the adjusted R² and a residual plot (Eq. 4/5)."""

from __future__ import annotations

import re
from typing import Any

import numpy as np
import pandas as pd

from dak.teaching.checks import (
    Check,
    _angles,
    _check_number,
    _close,
    _first_mistake,
    _paper_model,
    _right,
    _shown,
    _unanswered,
    _wrong,
)

# --- exercise 1: fit the angles yourself -----------------------------------------------------------

REST_POINT_HINT = (
    "you fitted without the rest point. Table 2 starts at 0.1 bar, but at P = 0 the finger is straight "
    "(phi = 0), and the data file (and the paper's fit) include that row: keep the P = 0 rows."
)


def _fit_angle(angle: int, order: int, angles: pd.DataFrame | None = None, rest_point: bool = True):
    """The package's statsmodels fit of phi_angle on 1, P, ..., P^order (the reference of exercise 1).

    The paper's angles are fitted once (:func:`_paper_model`); other angles are fitted by
    :func:`dak.stats.regression.fit_curves` on a geometry of as many unit links (the lengths do not enter the angle fits).
    """
    if angles is None:
        return _paper_model(order, rest_point).fits[angle - 1]
    from dak.core.geometry import Geometry
    from dak.stats.regression import fit_curves

    data = angles if rest_point else angles[angles["pressure_bar"] != 0]
    n = int(data["chamber"].max())
    return fit_curves(data, Geometry(base_mm=(0.0, 0.0), lengths_mm=(1.0,) * n), order).fits[angle - 1]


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
