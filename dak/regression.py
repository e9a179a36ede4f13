"""Per-angle polynomial regressions of bending angle on pressure (Eq. 4, Eq. 5).

One statsmodels OLS per angle. Every statistic (adjusted R^2, S, intervals)
comes from statsmodels' results, not from hand-written formulas.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import pandas as pd
import statsmodels.api as sm
from numpy.typing import ArrayLike
from statsmodels.regression.linear_model import RegressionResultsWrapper

from dak.errors import DataError
from dak.geometry import Geometry, load_geometry
from dak.model import DAKModel

MODEL_ORDERS = {"M1": 1, "M2": 2}


def design_matrix(pressure_bar: ArrayLike, order: int) -> pd.DataFrame:
    """Columns ``b0 .. b{order}`` holding ``P**0 .. P**order`` (the regressors of Eq. 4/5)."""
    p = np.asarray(pressure_bar, dtype=float).ravel()
    return pd.DataFrame({f"b{k}": p**k for k in range(order + 1)})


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
        raise ValueError(f"order must be >= 0, not {order}")
    phi = np.asarray(phi_deg, dtype=float).ravel()
    X = design_matrix(pressure_bar, order)
    if len(phi) <= order + 1:
        raise DataError(f"{len(phi)} observations cannot fit a polynomial of order {order} with a residual error")
    return sm.OLS(phi, X).fit()


def fit_statistics(result: RegressionResultsWrapper) -> dict[str, float]:
    """adjusted R^2, S (deg), R^2, number of observations and residual degrees of freedom."""
    return {
        "adj_r2": float(result.rsquared_adj),
        "S": float(np.sqrt(result.scale)),
        "r2": float(result.rsquared),
        "n_obs": int(result.nobs),
        "df_resid": float(result.df_resid),
    }


def fit(angles: pd.DataFrame, order: int | Sequence[int] = 2, geometry: Geometry | None = None) -> DAKModel:
    """Fit the DAK approximation functions phi_j(P), one OLS per angle.

    Parameters
    ----------
    angles
        Long table from :func:`dak.load_angles` (``pressure_bar, chamber, phi_deg[, trial]``).
        Every row is an observation, so repeated trials are all fitted.
    order
        Polynomial order for all angles (2 = the paper's M2, Eq. 5; 1 = M1, Eq. 4),
        or one order per angle.
    geometry
        Mechanism geometry; the paper's finger by default.

    Returns
    -------
    DAKModel
        Evaluates angles, relative angles and joint positions at any pressure.
    """
    geometry = geometry if geometry is not None else load_geometry()
    chambers = sorted(int(c) for c in angles["chamber"].unique())
    if len(chambers) != geometry.n_chambers:
        raise DataError(
            f"the angle data have {len(chambers)} chambers but the geometry has {geometry.n_chambers} links"
        )
    orders = [int(order)] * len(chambers) if np.ndim(order) == 0 else [int(o) for o in order]
    if len(orders) != len(chambers):
        raise ValueError(f"{len(orders)} orders given for {len(chambers)} angles")
    width = max(orders) + 1
    coef = np.zeros((len(chambers), width))
    fits, stats = [], []
    for j, k in zip(chambers, orders):
        sub = angles[angles["chamber"] == j]
        result = fit_polynomial(sub["pressure_bar"], sub["phi_deg"], k)
        coef[j - 1, : k + 1] = result.params.to_numpy()
        fits.append(result)
        stats.append(fit_statistics(result))
    p = angles["pressure_bar"]
    return DAKModel(coef, geometry, (float(p.min()), float(p.max())), orders, stats, fits)


def coefficient_table(angles: pd.DataFrame, models: dict[str, int] | None = None) -> pd.DataFrame:
    """Table 3: b0, b1, b2, adjusted R^2 and S per angle for models M1 and M2 (unrounded).

    Parameters
    ----------
    angles
        Long angle table.
    models
        Model name to polynomial order; ``{"M1": 1, "M2": 2}`` by default.

    Returns
    -------
    pandas.DataFrame
        Columns ``angle, model, b0, ..., bK, adj_r2, S``; coefficients a model does
        not have are 0 (M1's b2).
    """
    models = models if models is not None else MODEL_ORDERS
    width = max(models.values()) + 1
    rows = []
    for name, k in models.items():
        for j, sub in angles.groupby("chamber", sort=True):
            result = fit_polynomial(sub["pressure_bar"], sub["phi_deg"], k)
            row = {"angle": f"phi{j}", "model": name}
            row.update({f"b{i}": float(result.params.iloc[i]) if i <= k else 0.0 for i in range(width)})
            row.update({"adj_r2": float(result.rsquared_adj), "S": float(np.sqrt(result.scale))})
            rows.append(row)
    return pd.DataFrame(rows)


def prediction_frame(result: RegressionResultsWrapper, pressure_bar: ArrayLike, alpha: float = 0.05) -> pd.DataFrame:
    """Fitted value with confidence and prediction intervals from ``get_prediction``.

    Returns
    -------
    pandas.DataFrame
        ``pressure_bar, fit, ci_lower, ci_upper, pi_lower, pi_upper``.
    """
    p = np.asarray(pressure_bar, dtype=float).ravel()
    if np.isnan(p).any():
        raise ValueError("pressure is NaN")  # statsmodels would silently drop the row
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
