"""Order selection: PRESS, nested F-tests, forward selection, and the selection table."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

import dak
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


def test_lack_of_fit_is_the_textbook_pure_error_test_and_finds_a_missing_term():
    """Independent of statsmodels: the sums of squares about each pressure's mean and the F ratio by hand."""
    from scipy import stats as sp_stats

    from dak.stats.selection import lack_of_fit
    from dak.synthetic import make_angles, make_geometry

    coef = np.array([[0.0, 60.0, -25.0], [0.0, 90.0, -30.0]])
    angles = make_angles(coef, np.linspace(0, 1.2, 7), noise_sd_deg=0.4, trials=3, seed=8)
    for order, too_low in ((1, True), (2, False)):
        table = lack_of_fit(dak.fit(angles, make_geometry(2), order=order))
        for _, row in table.iterrows():
            sub = angles[angles["chamber"] == int(row["angle"][3:])]
            means = sub.groupby("pressure_bar")["phi_deg"].transform("mean")
            ss_pe = float(((sub["phi_deg"] - means) ** 2).sum())
            fitted = np.polynomial.polynomial.Polynomial.fit(sub["pressure_bar"], sub["phi_deg"], order)
            sse = float(((sub["phi_deg"] - fitted(sub["pressure_bar"])) ** 2).sum())
            df_pe, df_lof = len(sub) - 7, 7 - (order + 1)
            f = ((sse - ss_pe) / df_lof) / (ss_pe / df_pe)
            assert row["ss_pure_error"] == pytest.approx(ss_pe) and row["f_stat"] == pytest.approx(f)
            assert row["p_value"] == pytest.approx(sp_stats.f.sf(f, df_lof, df_pe))
            assert (row["p_value"] < 0.01) if too_low else (row["p_value"] > 0.01)
    assert lack_of_fit(dak.fit(dak.paper.angles(), dak.paper.geometry())).empty  # Table 2's means: no replicates
