"""The reproduction ledger.

Its reproduced values are checked against least squares done here with numpy alone (:func:`_ols`), on Table 2 read
with pandas, so that a fault in the package's fits or in the ledger's arithmetic shows as a difference.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

import dak
from dak.io.config import ROOT
from dak.paper.claims import _verdict, claims_ledger
from dak.paper.printed import last_digit_unit


def _ols(order: int) -> pd.DataFrame:
    """Per angle of Table 2 (13 points with the rest point): adjusted R^2, S and the largest exact 95 % prediction
    half-width over the measured pressures, by the textbook formulas on ``numpy.linalg.lstsq``."""
    table = pd.read_csv(ROOT / "data" / "table2_angles.csv")
    p = table["pressure_bar"].to_numpy()
    X = np.vander(p, order + 1, increasing=True)
    n, k = X.shape
    xtx_inv = np.linalg.inv(X.T @ X)
    rows = {}
    for column in [c for c in table.columns if c.startswith("phi")]:
        y = table[column].to_numpy()
        b, *_ = np.linalg.lstsq(X, y, rcond=None)
        rss = float(np.sum((y - X @ b) ** 2))
        tss = float(np.sum((y - y.mean()) ** 2))
        s = np.sqrt(rss / (n - k))
        adj = 1 - (rss / (n - k)) / (tss / (n - 1))
        half = stats.t.ppf(0.975, n - k) * s * np.sqrt(1 + np.einsum("ij,jk,ik->i", X, xtx_inv, X))
        rows[column.removesuffix("_deg")] = {"adj_r2": adj, "S": s, "pi95_half": float(half.max())}
    return pd.DataFrame(rows).T


@pytest.fixture(scope="module")
def ledger(table3, model_m2, angles, validation):
    return claims_ledger(table3, model_m2, angles, dak.validation_table(model_m2, validation)).set_index("claim_id")


def test_every_printed_claim_is_checked(ledger):
    printed = dak.load_paper_reported("claims")
    assert list(ledger.index) == list(printed["claim_id"])
    assert {"claim", "section", "paper_value", "reproduced_value", "verdict", "note"} <= set(ledger.columns)


@pytest.mark.parametrize(
    ("kind", "paper", "value", "tolerance", "verdict"),
    [
        ("value", 8.54, 8.5449, 0.01, "reproduced"),  # within one unit of the last printed digit
        ("value", 8.54, 15.0, 0.01, "differs"),  # the S ratio's maximum
        ("value", 8.54, 8.5301, 0.01, "reproduced"),
        ("value", 8.54, 8.5299, 0.01, "differs"),  # just past the tolerance, below
        ("upper_bound", 1.5, 1.2, 0.0, "reproduced"),  # MAE < 1.5 mm
        ("upper_bound", 1.5, 1.5, 0.0, "differs"),  # "less than" is strict
        ("upper_bound", 2.5, 3.3, 0.0, "differs"),
        ("lower_bound", 0.95, 0.924, 0.0, "differs"),  # M1's adjusted R² of phi1
        ("lower_bound", 0.95, 0.99, 0.0, "reproduced"),
    ],
)
def test_verdicts_on_claims_whose_answer_is_known(kind, paper, value, tolerance, verdict):
    assert _verdict(kind, paper, value, tolerance) == verdict


def test_an_unknown_claim_kind_is_refused():
    with pytest.raises(ValueError, match="unknown claim kind 'median'"):
        _verdict("median", 1.0, 1.0, 0.0)


def test_the_ledger_s_known_verdicts(ledger):
    """The verdicts the README states, from the paper's data: the adjusted R² "in general", the S ratio's
    maximum and "95% within 2.5 deg" differ, the conclusions' MRE and MAE bounds hold."""
    m1, m2 = _ols(1), _ols(2)
    assert ledger.loc["adj_r2_min_M1", "verdict"] == "differs"
    assert ledger.loc["adj_r2_min_M1", "reproduced_value"] == pytest.approx(m1["adj_r2"].min(), rel=1e-9)
    assert ledger.loc["s_ratio_max", "verdict"] == "differs"
    assert ledger.loc["mre_bound", "verdict"] == ledger.loc["mae_bound", "verdict"] == "reproduced"
    # the exact 95% prediction half-width of M2 goes beyond the paper's +-2.5 deg
    assert ledger.loc["m2_pi95_bound", "verdict"] == "differs"
    assert ledger.loc["m2_pi95_bound", "reproduced_value"] == pytest.approx(m2["pi95_half"].max(), rel=1e-9)
    assert m2["pi95_half"].max() > 2.5


def test_printed_claims_keep_their_printed_precision(ledger):
    """Claims are read as printed text: "2.42" has a last-digit unit of 0.01 and section "5" stays "5"."""
    printed = dak.load_paper_reported("claims", as_text=True).set_index("claim_id")
    for claim_id in ("s_ratio_min", "m1_2s_max", "m2_2s_max", "phi_max"):
        assert ledger.loc[claim_id, "tolerance"] == last_digit_unit(printed.loc[claim_id, "paper_value"])
    assert ledger.loc["mre_bound", "section"] == "5" and ledger.loc["s_ratio_min", "section"] == "4.1"
    assert last_digit_unit(printed.loc["relative_error_bound", "paper_value"]) == 1.0


def test_s_ratio_maximum_differs_from_the_paper(ledger):
    ratio = _ols(1)["S"] / _ols(2)["S"]
    assert ledger.loc["s_ratio_max", "reproduced_value"] == pytest.approx(ratio.max(), rel=1e-9)
    assert ratio.idxmax() == "phi5" and ratio.max() > 14
    printed = dak.load_paper_reported("claims").set_index("claim_id").loc["s_ratio_max", "paper_value"]
    assert ratio["phi6"] == pytest.approx(float(printed), abs=0.01)  # the paper's figure is phi6's ratio, of rounded S
    assert ledger.loc["s_ratio_max", "verdict"] == "differs"
    assert ledger.loc["s_ratio_min", "verdict"] == "reproduced"


def test_two_s_ranges(ledger):
    for claim, order, fn in [
        ("m1_2s_min", 1, min),
        ("m1_2s_max", 1, max),
        ("m2_2s_min", 2, min),
        ("m2_2s_max", 2, max),
    ]:
        expected = 2 * fn(_ols(order)["S"])
        assert ledger.loc[claim, "reproduced_value"] == pytest.approx(expected, rel=1e-9)
        assert ledger.loc[claim, "verdict"] == "reproduced"


def test_exact_prediction_interval_exceeds_2_5_deg(ledger):
    assert ledger.loc["m2_pi95_bound", "reproduced_value"] > 2.5
    assert ledger.loc["m2_pi95_bound", "verdict"] == "differs"


def test_validation_bounds_of_the_conclusions_hold(ledger):
    assert ledger.loc["mre_bound", "verdict"] == "reproduced"
    assert ledger.loc["mae_bound", "verdict"] == "reproduced"
    for p in ("0.3", "0.6", "0.9", "1.1"):
        assert ledger.loc[f"mae_{p}", "verdict"] == "reproduced"


def test_last_digit_unit():
    assert last_digit_unit("0.65") == 0.01
    assert last_digit_unit("119.050") == 0.001
    assert last_digit_unit("3") == 1
    assert last_digit_unit("1.1") == pytest.approx(0.1)
