"""Statistics for correlated frames: a sweep's frames are not independent observations, its trials are.

The frames of one sweep share that cycle's state of the actuator (how it sits in its clamp, how warm
its silicone is), so OLS on hundreds of frames is far too confident: its standard errors shrink with
the number of frames, while what a new cycle will do is set by the few cycles seen. Two remedies from
statsmodels, both by trial (a cycle of the log, or a video):

- **A mixed model** (:class:`statsmodels.regression.mixed_linear_model.MixedLM`) with a random intercept
  per trial: ``phi = sum_k b_k P^k + u_trial + e``, ``u ~ N(0, tau^2)``, ``e ~ N(0, sigma^2)``. Its
  prediction interval for a frame of a *new* trial adds ``tau^2`` to the estimate's variance and
  ``sigma^2``, with Student's t on ``trials - 1`` degrees of freedom (the trials, not the frames, are the
  replicates). Orders are chosen by likelihood-ratio tests of nested fits by maximum likelihood. This is
  what dak uses for the prediction bands and ``--order auto`` on a sweep.
- **Cluster-robust standard errors** of OLS (``cov_type="cluster"`` by trial, t on ``trials - 1``
  degrees of freedom): no model of the trial effect, any correlation within a trial. dak uses them for the
  hysteresis gap (:mod:`dak.stats.hysteresis`), where the two branches of one cycle are correlated.

With one trial, neither can estimate the variation from trial to trial: the functions here refuse it
(:data:`MIN_TRIALS`), and the callers say so and fall back to OLS on the frames, labelled as such.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from dak.core.exceptions import DataError
from dak.stats.levels import alpha_of
from dak.stats.regression import design_matrix, fit_polynomial, prediction_frame

#: the fewest trials with which a variance between trials is estimated
MIN_TRIALS = 3
#: how ``--order auto`` chooses on a sweep with trials, as the model file records it
MIXED_ORDER = "auto (likelihood-ratio tests of a mixed model, random intercept per trial, orders 1-3, alpha 0.05)"


def n_trials(frames: pd.DataFrame) -> int:
    """The number of distinct trials in a table with a ``trial`` column."""
    return int(frames["trial"].nunique())


def fit_mixed(pressure_bar: ArrayLike, phi_deg: ArrayLike, trial: ArrayLike, order: int, reml: bool = True):
    """``phi = sum_k b_k P^k + u_trial + e``: statsmodels' MixedLM with a random intercept per trial.

    Parameters
    ----------
    reml
        Restricted maximum likelihood (default, for the variance components); ``False`` for maximum
        likelihood, whose log-likelihoods of nested orders can be compared.

    Returns
    -------
    statsmodels MixedLMResults
        ``fe_params`` named ``b0 .. bK``; ``cov_re`` is tau^2 and ``scale`` sigma^2.

    Raises
    ------
    DataError
        With fewer than :data:`MIN_TRIALS` trials.
    """
    from statsmodels.regression.mixed_linear_model import MixedLM

    groups = np.asarray(trial).astype(str)
    if len(np.unique(groups)) < MIN_TRIALS:
        raise DataError(
            f"{len(np.unique(groups))} trial(s): a variance between trials needs {MIN_TRIALS} or more "
            "(film more cycles, or log them as one video each)"
        )
    X = design_matrix(pressure_bar, order)
    y = np.asarray(phi_deg, dtype=float)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a variance at its boundary (tau = 0) is a result, reported as such
        return MixedLM(y, X, groups=groups).fit(reml=reml)


def trial_sd(result) -> tuple[float, float]:
    """``(tau, sigma)``: the standard deviations between trials and between frames of one trial (deg)."""
    return float(np.sqrt(max(float(np.asarray(result.cov_re)[0, 0]), 0.0))), float(np.sqrt(result.scale))


def mixed_prediction(result, pressure_bar: ArrayLike, confidence: float = 0.95) -> pd.DataFrame:
    """The fit with its confidence interval and the prediction interval for a frame of a new trial.

    ``pi = fit +- t(trials - 1) sqrt(x' V x + tau^2 + sigma^2)``, ``V`` the fixed effects' covariance.

    Returns
    -------
    pandas.DataFrame
        ``pressure_bar, fit, ci_lower, ci_upper, pi_lower, pi_upper``, as
        :func:`dak.stats.regression.prediction_frame` gives for OLS.
    """
    alpha = alpha_of(confidence)
    from scipy import stats

    p = np.asarray(pressure_bar, dtype=float).ravel()
    k = len(result.fe_params)
    X = design_matrix(p, k - 1).to_numpy()
    V = np.asarray(result.cov_params())[:k, :k]
    fit = X @ result.fe_params.to_numpy()
    var_fit = np.einsum("ij,jk,ik->i", X, V, X)
    tau, sigma = trial_sd(result)
    df = len(result.model.group_labels) - 1
    t = stats.t.ppf(1 - alpha / 2, df)
    ci, pi = t * np.sqrt(var_fit), t * np.sqrt(var_fit + tau**2 + sigma**2)
    return pd.DataFrame(
        {"pressure_bar": p, "fit": fit, "ci_lower": fit - ci, "ci_upper": fit + ci, "pi_lower": fit - pi,
         "pi_upper": fit + pi}
    )  # fmt: skip


def mixed_order_statistics(frames: pd.DataFrame, orders: Sequence[int] = (1, 2, 3)) -> pd.DataFrame:
    """Each order's maximum-likelihood fit of one angle, and the likelihood-ratio test against the order below.

    Parameters
    ----------
    frames
        One angle's rows: ``pressure_bar, phi_deg, trial``.

    Returns
    -------
    pandas.DataFrame
        ``order, llf, aic, lr_stat, lr_pvalue, tau_deg, sigma_deg`` (the test is chi-squared on one degree of
        freedom; NaN for the first order).
    """
    from scipy import stats

    rows, previous = [], None
    for k in orders:
        result = fit_mixed(frames["pressure_bar"], frames["phi_deg"], frames["trial"], k, reml=False)
        tau, sigma = trial_sd(result)
        lr = p_value = np.nan
        if previous is not None:
            lr = max(2 * (float(result.llf) - float(previous.llf)), 0.0)
            p_value = float(stats.chi2.sf(lr, len(result.fe_params) - len(previous.fe_params)))
        n_params = len(result.fe_params) + 2
        rows.append(
            {"order": k, "llf": float(result.llf), "aic": -2 * float(result.llf) + 2 * n_params, "lr_stat": lr,
             "lr_pvalue": p_value, "tau_deg": tau, "sigma_deg": sigma}
        )  # fmt: skip
        previous = result
    return pd.DataFrame(rows)


def choose_order_mixed(stats_table: pd.DataFrame, alpha: float = 0.05) -> int:
    """Forward selection: raise the order while the likelihood-ratio test of the added term is below ``alpha``
    (:func:`dak.stats.selection.choose_order` on the ``lr_pvalue`` column of :func:`mixed_order_statistics`)."""
    from dak.stats.selection import choose_order

    return choose_order(stats_table, alpha, "lr_pvalue")


def leave_one_trial_out(frames: pd.DataFrame, order: int, confidence: float = 0.95) -> pd.DataFrame:
    """How often each kind of 95 % prediction interval holds a held-out trial's frames.

    Each trial in turn is left out; both intervals are fitted on the others and scored on its frames:
    naive OLS on the frames (:func:`dak.stats.regression.prediction_frame`) and the mixed model's
    (:func:`mixed_prediction`).

    Parameters
    ----------
    frames
        One angle's rows of one branch: ``pressure_bar, phi_deg, trial``; at least ``MIN_TRIALS + 1`` trials.

    Returns
    -------
    pandas.DataFrame
        One row per held-out trial: ``trial, frames, ols_coverage, mixed_coverage, ols_half_width_deg,
        mixed_half_width_deg`` (mean half-widths over the trial's frames).
    """
    rows = []
    for trial in pd.unique(frames["trial"]):
        train, test = frames[frames["trial"] != trial], frames[frames["trial"] == trial]
        p, y = test["pressure_bar"].to_numpy(), test["phi_deg"].to_numpy()
        ols = prediction_frame(fit_polynomial(train["pressure_bar"], train["phi_deg"], order), p, confidence)
        mixed = mixed_prediction(
            fit_mixed(train["pressure_bar"], train["phi_deg"], train["trial"], order), p, confidence
        )
        row = {"trial": trial, "frames": len(test)}
        for name, band in (("ols", ols), ("mixed", mixed)):
            inside = (y >= band["pi_lower"].to_numpy()) & (y <= band["pi_upper"].to_numpy())
            row[f"{name}_coverage"] = float(inside.mean())
            row[f"{name}_half_width_deg"] = float(((band["pi_upper"] - band["pi_lower"]) / 2).mean())
        rows.append(row)
    return pd.DataFrame(rows)
