"""Per-angle polynomial regressions of bending angle on pressure (Eq. 4, Eq. 5).

One statsmodels OLS per angle. Adjusted R^2, S (the root of the results' ``scale``) and every interval come from
statsmodels' results.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from statsmodels.regression.linear_model import OLS, RegressionResultsWrapper

from dak.core.exceptions import DataError, UsageError
from dak.core.geometry import Geometry
from dak.core.model import DAKModel
from dak.stats.levels import alpha_of

#: the paper's two models, the only place their orders are spelled: M1 is Eq. 4, M2 is Eq. 5
MODEL_ORDERS: dict[str, int] = {"M1": 1, "M2": 2}


def powers(pressure_bar: ArrayLike, order: int) -> np.ndarray:
    """``(n, order + 1)``: ``P**0 .. P**order`` (:func:`numpy.polynomial.polynomial.polyvander`), the regressors of
    Eq. 4/5, the one place every fit and every contrast builds them."""
    return np.polynomial.polynomial.polyvander(np.asarray(pressure_bar, dtype=float).ravel(), order)


def design_matrix(pressure_bar: ArrayLike, order: int) -> pd.DataFrame:
    """Columns ``b0 .. b{order}`` holding ``P**0 .. P**order`` (:func:`powers`, as a table)."""
    return pd.DataFrame(powers(pressure_bar, order), columns=[f"b{k}" for k in range(order + 1)])


def fit_polynomial(pressure_bar: ArrayLike, phi_deg: ArrayLike, order: int) -> RegressionResultsWrapper:
    """Ordinary least squares fit of ``phi = b0 + b1 P + ... + bK P**K``.

    Parameters
    ----------
    pressure_bar, phi_deg
        Observations (one per row; repeated trials are separate rows).
    order
        Polynomial order K (1: Eq. 4, model M1; 2: Eq. 5, model M2).

    Returns
    -------
    statsmodels RegressionResults
        Its params are named ``b0 .. bK``; ``rsquared_adj`` is the adjusted R^2 and
        ``np.sqrt(scale)`` the standard error of the regression S.
    """
    if order < 0:
        raise UsageError(f"order must be >= 0, not {order}")
    phi = np.asarray(phi_deg, dtype=float).ravel()
    X = design_matrix(pressure_bar, order)
    if len(phi) <= order + 1:
        raise DataError(f"{len(phi)} observations cannot fit a polynomial of order {order} with a residual error")
    return OLS(phi, X).fit()


def fit_statistics(result: RegressionResultsWrapper) -> dict[str, float]:
    """adjusted R^2, S (deg), R^2, number of observations and residual degrees of freedom."""
    return {
        "adj_r2": float(result.rsquared_adj),
        "S": float(np.sqrt(result.scale)),
        "r2": float(result.rsquared),
        "n_obs": int(result.nobs),
        "df_resid": float(result.df_resid),
    }


def fit_curves(angles: pd.DataFrame, geometry: Geometry, order: int | Sequence[int] = 2) -> DAKModel:
    """Fit the DAK approximation functions phi_j(P), one OLS per angle, at given orders, on every row given.

    The primitive under :func:`dak.fit` (:func:`dak.stats.fitting.fit`), which also chooses orders and fits a
    sweep's branches; this one fits one curve per angle through all the rows, whatever their ``branch``.

    Every fitting function takes ``(angles, geometry, ...)`` in this order (:func:`fit_models`,
    :func:`dak.stats.selection.fit_orders`).

    Parameters
    ----------
    angles
        Long table from :func:`dak.load_angles` (``pressure_bar, chamber, phi_deg[, trial]``).
        Every row is an observation, so repeated trials are all fitted.
    geometry
        The mechanism's geometry (:func:`dak.load_geometry`; ``dak.paper.geometry()`` is the paper's finger).
    order
        Polynomial order for all angles (2 = the paper's M2, Eq. 5; 1 = M1, Eq. 4),
        or one order per angle.

    Returns
    -------
    DAKModel
        Evaluates angles, relative angles and joint positions at any pressure; carries the
        statsmodels results (``model.fits``), so nothing downstream refits.
    """
    if not isinstance(geometry, Geometry):
        raise TypeError(
            f"fit_curves(angles, geometry, order): geometry must be a Geometry, not {type(geometry).__name__}"
        )
    chambers = sorted(int(c) for c in angles["chamber"].unique())
    if len(chambers) != geometry.n_chambers:
        raise DataError(
            f"the angle data have {len(chambers)} chambers but the geometry has {geometry.n_chambers} links"
        )
    orders = [int(order)] * len(chambers) if np.ndim(order) == 0 else [int(o) for o in order]
    if len(orders) != len(chambers):
        raise UsageError(f"{len(orders)} orders given for {len(chambers)} angles")
    if min(orders) < 1:
        raise UsageError(
            f"order {min(orders)} is a constant angle, not a model of bending: the order must be at least 1"
        )
    results = []
    for j, k in zip(chambers, orders):
        sub = angles[angles["chamber"] == j]
        results.append(fit_polynomial(sub["pressure_bar"], sub["phi_deg"], k))
    p = angles["pressure_bar"]
    return from_results(results, geometry, (float(p.min()), float(p.max())))


def from_results(
    results: Sequence[RegressionResultsWrapper], geometry: Geometry, pressure_range_bar: tuple[float, float]
) -> DAKModel:
    """A :class:`DAKModel` from one fitted polynomial per angle (no refitting), e.g. orders picked from a family.

    Parameters
    ----------
    results
        statsmodels results of :func:`fit_polynomial`, in chamber order.
    geometry
        Mechanism geometry.
    pressure_range_bar
        The calibrated range (the pressures the fits saw).
    """
    orders = [len(r.params) - 1 for r in results]
    coef = np.zeros((len(results), max(orders) + 1))
    for j, (result, k) in enumerate(zip(results, orders)):
        coef[j, : k + 1] = result.params.to_numpy()
    stats = [fit_statistics(r) for r in results]
    return DAKModel(coef, geometry, pressure_range_bar, orders, stats, list(results))


def fit_models(
    angles: pd.DataFrame, geometry: Geometry, orders: Mapping[str, int | Sequence[int]] = MODEL_ORDERS
) -> dict[str, DAKModel]:
    """Fit several models on the same data once: the paper's M1 and M2 by default.

    Returns
    -------
    dict
        Model name to fitted :class:`DAKModel`, in the order of ``orders``.
    """
    return {name: fit_curves(angles, geometry, order) for name, order in orders.items()}


def _results(model: DAKModel) -> list[RegressionResultsWrapper]:
    if model.fits is None:
        raise UsageError("the model carries no fits (a model loaded from a file has no residual information)")
    return model.fits


def coefficient_table(models: Mapping[str, DAKModel]) -> pd.DataFrame:
    """Table 3: b0, b1, b2, adjusted R^2 and S per angle for each fitted model (unrounded).

    Parameters
    ----------
    models
        Model name to fitted model, e.g. :func:`fit_models` (M1 and M2).

    Returns
    -------
    pandas.DataFrame
        Columns ``angle, model, b0, ..., bK, adj_r2, S``; coefficients a model does
        not have are 0 (M1's b2).
    """
    width = max(max(m.orders) for m in models.values()) + 1
    rows = []
    for name, model in models.items():
        for j, result in enumerate(_results(model), start=1):
            k = len(result.params) - 1
            row = {"angle": f"phi{j}", "model": name}
            row.update({f"b{i}": float(result.params.iloc[i]) if i <= k else 0.0 for i in range(width)})
            row.update({"adj_r2": float(result.rsquared_adj), "S": float(np.sqrt(result.scale))})
            rows.append(row)
    return pd.DataFrame(rows)


def coefficients_in_unit(table: pd.DataFrame, unit: str) -> pd.DataFrame:
    """Table 3 with the coefficients per the data's own pressure unit: ``b_k`` times (bar per unit)^k.

    The fits are in bar. With ``P_bar = c P_unit``, ``sum b_k P_bar^k = sum (b_k c^k) P_unit^k``, so ``b_k`` deg per
    bar^k is ``b_k c^k`` deg per unit^k; adjusted R^2 and S (deg) do not depend on the unit.

    Parameters
    ----------
    table
        :func:`coefficient_table`'s table.
    unit
        ``"bar"``, ``"kPa"`` or ``"psi"`` (any case).

    Raises
    ------
    UsageError
        For another unit.
    """
    from dak.io.units import bar_per_unit

    c = bar_per_unit(unit)
    out = table.copy()
    for col in [c_ for c_ in table.columns if c_.startswith("b") and c_[1:].isdigit()]:
        out[col] = table[col] * c ** int(col[1:])
    return out


def prediction_frame(
    result: RegressionResultsWrapper, pressure_bar: ArrayLike, confidence: float = 0.95
) -> pd.DataFrame:
    """Fitted value with confidence and prediction intervals from ``get_prediction``.

    Returns
    -------
    pandas.DataFrame
        ``pressure_bar, fit, ci_lower, ci_upper, pi_lower, pi_upper``.
    """
    alpha = alpha_of(confidence)
    p = np.asarray(pressure_bar, dtype=float).ravel()
    if np.isnan(p).any():
        raise UsageError("pressure_bar is NaN")  # statsmodels would silently drop the row
    order = len(result.params) - 1
    frame = result.get_prediction(design_matrix(p, order)).summary_frame(alpha=alpha)
    return pd.DataFrame(
        {
            "pressure_bar": p,
            "fit": frame["mean"].to_numpy(),
            "ci_lower": frame["mean_ci_lower"].to_numpy(),
            "ci_upper": frame["mean_ci_upper"].to_numpy(),
            "pi_lower": frame["obs_ci_lower"].to_numpy(),
            "pi_upper": frame["obs_ci_upper"].to_numpy(),
        }
    )


def s_ratios(table3: pd.DataFrame, numerator: str = "M1", denominator: str = "M2") -> pd.DataFrame:
    """S of two models per angle and their ratio (Section 4.1 compares M1 with M2 this way).

    Parameters
    ----------
    table3
        Output of :func:`coefficient_table` with both models.

    Returns
    -------
    pandas.DataFrame
        Indexed by angle: the S of each model and ``ratio <numerator>/<denominator>``.
    """
    S = table3.pivot(index="angle", columns="model", values="S")[[numerator, denominator]]
    S[f"ratio {numerator}/{denominator}"] = S[numerator] / S[denominator]
    return S
