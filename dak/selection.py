"""Choosing the polynomial order of each angle: nested F-tests, AIC, BIC and PRESS.

Every statistic comes from statsmodels: ``compare_f_test`` for the nested F-test,
``aic``/``bic`` of the results, and PRESS from the leave-one-out residuals of
``get_influence().resid_press`` (computed from the hat matrix, no refitting).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from dak.regression import fit_polynomial

DEFAULT_ORDERS = (1, 2, 3)
DEFAULT_ALPHA = 0.05


def order_statistics(pressure_bar, phi_deg, orders=DEFAULT_ORDERS) -> pd.DataFrame:
    """Fit statistics of one angle for each polynomial order.

    Returns
    -------
    pandas.DataFrame
        ``order, aic, bic, press, adj_r2, S, f_stat, f_pvalue``; the F-test compares each
        order with the next lower one in ``orders`` (NaN for the first).
    """
    rows, previous = [], None
    for k in orders:
        result = fit_polynomial(pressure_bar, phi_deg, k)
        press = float(np.sum(result.get_influence().resid_press ** 2))
        f_stat = f_p = np.nan
        if previous is not None:
            f_stat, f_p, _ = result.compare_f_test(previous)
        rows.append(
            {
                "order": k,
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


def choose_order(stats: pd.DataFrame, alpha: float = DEFAULT_ALPHA) -> int:
    """Forward selection by nested F-tests: raise the order while the added term is significant at ``alpha``."""
    chosen = int(stats["order"].iloc[0])
    for row in stats.iloc[1:].itertuples(index=False):
        if row.f_pvalue < alpha:
            chosen = int(row.order)
        else:
            break
    return chosen


def model_selection(angles: pd.DataFrame, orders=DEFAULT_ORDERS, alpha: float = DEFAULT_ALPHA) -> pd.DataFrame:
    """Model-selection table for every angle (``reports/tables/model_selection.csv``).

    Returns
    -------
    pandas.DataFrame
        ``angle, order, aic, bic, press, adj_r2, S, f_stat, f_pvalue, chosen`` plus
        ``best_aic``, ``best_bic``, ``best_press`` (bool: the order each criterion would pick).
        ``chosen`` is the F-test forward selection of :func:`choose_order`.
    """
    frames = []
    for j, sub in angles.groupby("chamber", sort=True):
        stats = order_statistics(sub["pressure_bar"], sub["phi_deg"], orders)
        chosen = choose_order(stats, alpha)
        stats.insert(0, "angle", f"phi{j}")
        stats["chosen"] = stats["order"] == chosen
        for crit in ("aic", "bic", "press"):
            stats[f"best_{crit}"] = stats[crit] == stats[crit].min()
        frames.append(stats)
    return pd.concat(frames, ignore_index=True)


def selected_orders(angles: pd.DataFrame, orders=DEFAULT_ORDERS, alpha: float = DEFAULT_ALPHA) -> list[int]:
    """The F-test-selected order of each angle, in chamber order (for ``dak.fit(angles, order=...)``)."""
    table = model_selection(angles, orders, alpha)
    return [int(o) for o in table.loc[table["chosen"], "order"]]
