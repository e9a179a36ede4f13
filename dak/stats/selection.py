"""Choosing the polynomial order of each angle: nested F-tests, AIC, BIC and PRESS.

Every statistic comes from statsmodels: ``compare_f_test`` for the nested F-test,
``aic``/``bic`` of the results, and PRESS from the leave-one-out residuals of
``get_influence().resid_press`` (computed from the hat matrix, no refitting). The
functions take a family of fitted models (:func:`fit_orders`), so each order is fitted once.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

import numpy as np
import pandas as pd
from statsmodels.regression.linear_model import RegressionResultsWrapper

from dak.core.exceptions import UsageError
from dak.core.geometry import Geometry
from dak.core.model import DAKModel
from dak.stats.regression import fit_curves, from_results

DEFAULT_ORDERS = (1, 2, 3)
DEFAULT_ALPHA = 0.05


def fit_orders(
    angles: pd.DataFrame, geometry: Geometry, orders: Sequence[int] = DEFAULT_ORDERS, fitted: Iterable[DAKModel] = ()
) -> dict[int, DAKModel]:
    """The family of candidate models, one per polynomial order, each fitted once: ``{order: DAKModel}``.

    Parameters
    ----------
    fitted
        Models already fitted on these same ``angles`` with one order for every angle (the notebooks'
        M1 and M2); they are reused instead of refitted.
    """
    known = {m.orders[0]: m for m in fitted if len(set(m.orders)) == 1}
    return {int(k): known[int(k)] if int(k) in known else fit_curves(angles, geometry, int(k)) for k in orders}


def order_statistics(results: Sequence[RegressionResultsWrapper]) -> pd.DataFrame:
    """Fit statistics of one angle for each polynomial order.

    Parameters
    ----------
    results
        The angle's fits in increasing order (e.g. ``[family[k].fits[j] for k in (1, 2, 3)]``).

    Returns
    -------
    pandas.DataFrame
        ``order, aic, bic, press, adj_r2, S, f_stat, f_pvalue``; the F-test compares each
        order with the previous one in ``results`` (NaN for the first).
    """
    rows, previous = [], None
    for result in results:
        press = float(np.sum(result.get_influence().resid_press ** 2))
        f_stat = f_p = np.nan
        if previous is not None:
            f_stat, f_p, _ = result.compare_f_test(previous)
        rows.append(
            {
                "order": len(result.params) - 1,
                "aic": float(result.aic),
                "bic": float(result.bic),
                "press": press,
                "adj_r2": float(result.rsquared_adj),
                "S": float(np.sqrt(result.scale)),
                "f_stat": float(f_stat),
                "f_pvalue": float(f_p),
            }
        )
        previous = result
    return pd.DataFrame(rows)


def choose_order(stats: pd.DataFrame, alpha: float = DEFAULT_ALPHA, p_column: str = "f_pvalue") -> int:
    """Forward selection by nested tests: raise the order while the added term is significant at ``alpha``.

    ``p_column`` holds each order's p-value against the order below: the F-test's (``f_pvalue``, default), or
    the mixed model's likelihood-ratio test's (``lr_pvalue``, :func:`dak.stats.trials.choose_order_mixed`).
    """
    chosen = int(stats["order"].iloc[0])
    for order, p_value in zip(stats["order"].iloc[1:], stats[p_column].iloc[1:]):
        if p_value < alpha:
            chosen = int(order)
        else:
            break
    return chosen


def model_selection(family: Mapping[int, DAKModel], alpha: float = DEFAULT_ALPHA) -> pd.DataFrame:
    """Model-selection table for every angle (``reports/tables/model_selection.csv``).

    Parameters
    ----------
    family
        Fitted models keyed by polynomial order (:func:`fit_orders`).

    Returns
    -------
    pandas.DataFrame
        ``angle, order, aic, bic, press, adj_r2, S, f_stat, f_pvalue, chosen`` plus
        ``best_aic``, ``best_bic``, ``best_press`` (bool: the order each criterion would pick).
        ``chosen`` is the F-test forward selection of :func:`choose_order`.
    """
    orders = sorted(family)
    frames = []
    for j in range(family[orders[0]].n_chambers):
        stats = order_statistics([family[k].fits[j] for k in orders])
        chosen = choose_order(stats, alpha)
        stats.insert(0, "angle", f"phi{j + 1}")
        stats["chosen"] = stats["order"] == chosen
        for crit in ("aic", "bic", "press"):
            stats[f"best_{crit}"] = stats[crit] == stats[crit].min()
        frames.append(stats)
    return pd.concat(frames, ignore_index=True)


def selected_orders(selection: pd.DataFrame) -> list[int]:
    """The F-test-selected order of each angle, in chamber order, from a :func:`model_selection` table."""
    return [int(o) for o in selection.loc[selection["chosen"], "order"]]


def selected_model(family: Mapping[int, DAKModel], alpha: float = DEFAULT_ALPHA) -> DAKModel:
    """The model with each angle at its F-test-selected order, assembled from the family's fits (no refit)."""
    orders = selected_orders(model_selection(family, alpha))
    first = family[min(family)]
    results = [family[k].fits[j] for j, k in enumerate(orders)]
    return from_results(results, first.geometry, first.pressure_range_bar)


def picks(selection: pd.DataFrame) -> pd.DataFrame:
    """The order each criterion picks per angle: F-test, AIC, BIC, PRESS (one row per angle)."""
    columns = [("F-test", "chosen"), ("AIC", "best_aic"), ("BIC", "best_bic"), ("PRESS", "best_press")]
    return pd.DataFrame({crit: selection[selection[col]].set_index("angle")["order"] for crit, col in columns})


def stability(selection: pd.DataFrame, other: pd.DataFrame, labels: tuple[str, str]) -> pd.DataFrame:
    """The F-test picks of two selections side by side (e.g. with and without the rest point), and which change."""
    out = pd.DataFrame(
        {label: sel[sel["chosen"]].set_index("angle")["order"] for label, sel in zip(labels, (selection, other))}
    )
    out["changes"] = out.iloc[:, 0] != out.iloc[:, 1]
    return out


def lack_of_fit(model: DAKModel) -> pd.DataFrame:
    """The pure-error lack-of-fit F-test of each angle's polynomial order, where the data have replicates.

    Replicates (several observations at one pressure of one chamber: repeated trials, or cycles logged in one
    file) measure the scatter about the true curve whatever its shape, the *pure error*: the squares of each
    observation about its pressure's mean, on ``n - c`` degrees of freedom for ``c`` distinct pressures. What the
    fit's residual sum of squares has beyond it is *lack of fit*, on ``c - (k + 1)`` degrees of freedom for
    order ``k``, and ``F = (SS_lof / df_lof) / (SS_pe / df_pe)`` tests whether the curve misses the pressure
    means by more than the scatter explains (the textbook test, e.g. Draper & Smith, *Applied Regression
    Analysis*, 3rd ed., Sec. 2.1). statsmodels has no function of that name, but the test is its nested F-test
    of the polynomial against the saturated model, one mean per pressure
    (``RegressionResults.compare_f_test``), which is what this computes. A small p-value says the order is too
    low. Replicates from separate trials also hold any trial-to-trial shift, which the test counts as scatter.

    Parameters
    ----------
    model
        A fitted model (it carries its statsmodels fits, whose data are the observations).

    Returns
    -------
    pandas.DataFrame
        ``angle, order, n, pressures, ss_pure_error, df_pure_error, ss_lack_of_fit, df_lack_of_fit, f_stat,
        p_value``, one row per angle with replicates and a degree of freedom for each term; empty without.
    """
    import statsmodels.api as sm

    if model.fits is None:
        raise UsageError("lack_of_fit needs a fitted model (one that carries its statsmodels fits)")
    rows = []
    for j, (result, order) in enumerate(zip(model.fits, model.orders), start=1):
        pressure = np.asarray(result.model.exog[:, 1], dtype=float)
        levels, index = np.unique(pressure, return_inverse=True)
        n, c = len(pressure), len(levels)
        df_pe, df_lof = n - c, c - (order + 1)
        if df_pe <= 0 or df_lof <= 0:
            continue
        saturated = sm.OLS(result.model.endog, np.eye(c)[index]).fit()  # one mean per pressure: the pure error
        f, p_value, _ = saturated.compare_f_test(result)  # the unrestricted model tests the restricted one
        rows.append(
            {
                "angle": f"phi{j}",
                "order": int(order),
                "n": n,
                "pressures": c,
                "ss_pure_error": float(saturated.ssr),
                "df_pure_error": df_pe,
                "ss_lack_of_fit": float(result.ssr - saturated.ssr),
                "df_lack_of_fit": df_lof,
                "f_stat": float(f),
                "p_value": float(p_value),
            }
        )
    columns = ["angle", "order", "n", "pressures", "ss_pure_error", "df_pure_error", "ss_lack_of_fit",
               "df_lack_of_fit", "f_stat", "p_value"]  # fmt: skip
    return pd.DataFrame(rows, columns=columns)
