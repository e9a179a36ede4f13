"""Order selection: PRESS, nested F-tests, forward selection, and the selection table."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from dak.stats.regression import fit_polynomial
from dak.stats.selection import choose_order, fit_orders, model_selection, order_statistics, selected_model


def test_press_is_the_leave_one_out_error(angles):
    sub = angles[angles["chamber"] == 3]
    p, y = sub["pressure_bar"].to_numpy(), sub["phi_deg"].to_numpy()
    table = order_statistics([fit_polynomial(p, y, k) for k in (1, 2, 3)])
    for order in (1, 2, 3):
        loo = 0.0
        for i in range(len(p)):
            keep = np.arange(len(p)) != i
            coef = np.polynomial.polynomial.polyfit(p[keep], y[keep], order)
            loo += (y[i] - np.polynomial.polynomial.polyval(p[i], coef)) ** 2
        assert table.loc[table["order"] == order, "press"].item() == pytest.approx(loo, rel=1e-9)


def test_f_test_against_the_lower_order(angles):
    sub = angles[angles["chamber"] == 1]
    p, y = sub["pressure_bar"].to_numpy(), sub["phi_deg"].to_numpy()
    table = order_statistics([fit_polynomial(p, y, k) for k in (1, 2, 3)])
    r1, r2 = fit_polynomial(p, y, 1), fit_polynomial(p, y, 2)
    f = (r1.ssr - r2.ssr) / (r2.scale)
    row = table[table["order"] == 2].iloc[0]
    assert row["f_stat"] == pytest.approx(f, rel=1e-10)
    assert row["f_pvalue"] == pytest.approx(stats.f.sf(f, 1, r2.df_resid), rel=1e-9)
    assert np.isnan(table.loc[table["order"] == 1, "f_pvalue"].item())


def test_choose_order_stops_at_the_first_insignificant_term():
    table = pd.DataFrame({"order": [1, 2, 3], "f_pvalue": [np.nan, 0.01, 0.2]})
    assert choose_order(table) == 2
    table = pd.DataFrame({"order": [1, 2, 3], "f_pvalue": [np.nan, 0.3, 0.001]})
    assert choose_order(table) == 1


def test_model_selection_table(angles, geometry):
    table = model_selection(fit_orders(angles, geometry))
    assert list(table.columns[:10]) == [
        "angle",
        "order",
        "aic",
        "bic",
        "press",
        "adj_r2",
        "S",
        "f_stat",
        "f_pvalue",
        "chosen",
    ]
    assert (table.groupby("angle")["chosen"].sum() == 1).all()
    # M2 beats M1 for every angle by every criterion
    for crit in ("aic", "bic", "press"):
        wide = table.pivot(index="angle", columns="order", values=crit)
        assert (wide[2] < wide[1]).all(), crit


def test_selected_model_reuses_the_family_fits(angles, geometry, models):
    family = fit_orders(angles, geometry, fitted=models.values())
    assert family[2] is models["M2"] and family[1] is models["M1"]
    chosen = selected_model(family)
    table = model_selection(family)
    assert list(chosen.orders) == list(table.loc[table["chosen"], "order"])
    for j, order in enumerate(chosen.orders):
        assert chosen.fits[j] is family[order].fits[j]
