"""Side-by-side comparisons of the project's results with the paper's printed tables.

The printed numbers (``data/paper_reported/``) are read as text, so each
comparison knows the printed precision: "within one unit of the last printed
digit" is measured against the digits actually printed.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from dak.paper.printed import POSITION_TOLERANCE_MM, last_digit_unit, load_paper_reported, relative_error_tolerance

TABLE3_QUANTITIES = ("b0", "b1", "b2", "adj_r2", "S")

#: Printed cells of Table 3 whose last digit is not a computed digit, with the evidence.
TABLE3_PRINTING_NOTES = {
    ("phi6", "M2", "b1"): (
        "printed '119.050' but the fit gives 119.0467, which is 119.05 to two decimals; the neighbouring "
        "b1 of M2 (110.91, 123.77) are printed to two decimals, so the trailing 0 is padding, not a "
        "computed digit. Within one unit at two decimals."
    ),
}


def table3_comparison(ours: pd.DataFrame) -> pd.DataFrame:
    """Compare a computed Table 3 with the printed one, cell by cell.

    Parameters
    ----------
    ours
        Output of :func:`dak.stats.regression.coefficient_table`.

    Returns
    -------
    pandas.DataFrame
        ``angle, model, quantity, printed, reproduced, difference, unit, within_one_unit,
        truncation_consistent, rounding_consistent, note``, where ``unit`` is one unit of
        the printed value's last digit and ``note`` explains a known printing anomaly
        (:data:`TABLE3_PRINTING_NOTES`).
    """
    printed = load_paper_reported("table3", as_text=True)
    merged = printed.merge(ours, on=["angle", "model"], suffixes=("_printed", ""), how="left", validate="1:1")
    rows = []
    for record in merged.to_dict("records"):
        for q in TABLE3_QUANTITIES:
            text = record[f"{q}_printed"]
            value = float(record[q])
            unit = last_digit_unit(text)
            # an exact zero (M1's b2) is printed as "0" and is exact
            unit = 0.0 if float(text) == 0 and text.strip() == "0" else unit
            diff = value - float(text)
            rows.append(
                {
                    "angle": record["angle"],
                    "model": record["model"],
                    "quantity": q,
                    "printed": text,
                    "reproduced": value,
                    "difference": diff,
                    "unit": unit,
                    "within_one_unit": bool(abs(diff) <= unit + 1e-12),
                    "truncation_consistent": bool(_truncates_to(value, text)),
                    "rounding_consistent": bool(_rounds_to(value, text)),
                    "note": TABLE3_PRINTING_NOTES.get((record["angle"], record["model"], q), ""),
                }
            )
    return pd.DataFrame(rows)


def _truncates_to(value: float, text: str) -> bool:
    """True if ``text`` is ``value`` cut (not rounded) to the printed number of decimals."""
    unit = last_digit_unit(text)
    cut = np.trunc(value / unit) * unit
    return bool(abs(cut - float(text)) < unit / 2)


def _rounds_to(value: float, text: str) -> bool:
    """True if ``text`` is ``value`` rounded to the printed number of decimals."""
    unit = last_digit_unit(text)
    return bool(abs(np.round(value / unit) * unit - float(text)) < unit / 2)


def validation_comparison(ours: pd.DataFrame) -> pd.DataFrame:
    """Compare a computed validation table with the printed estimates and errors of Tables 4-7.

    The tolerance on each position and AE is :data:`dak.paper.printed.POSITION_TOLERANCE_MM`;
    on RE it is that tolerance carried through RE's definition (see
    :func:`dak.paper.printed.relative_error_tolerance`).

    Returns
    -------
    pandas.DataFrame
        ``pressure_bar, joint, quantity, printed, reproduced, difference, tolerance, within``.
    """
    printed = load_paper_reported("tables4_7_estimates", as_text=True)
    printed = printed.astype({"pressure_bar": float, "joint": int})
    merged = printed.merge(ours, on=["pressure_bar", "joint"], suffixes=("_printed", ""), how="left", validate="1:1")
    rows = []
    for record in merged.to_dict("records"):
        for q in ("Ax_est", "Ay_est", "AE_x", "AE_y", "RE_x", "RE_y"):
            if q.startswith("RE_"):
                meas = record["Ax_meas" if q.endswith("x") else "Ay_meas"]
                tol = float(relative_error_tolerance(meas))
            else:
                tol = POSITION_TOLERANCE_MM
            value = float(record[q])
            diff = value - float(record[f"{q}_printed"])
            rows.append(
                {
                    "pressure_bar": record["pressure_bar"],
                    "joint": record["joint"],
                    "quantity": q,
                    "printed": record[f"{q}_printed"],
                    "reproduced": value,
                    "difference": diff,
                    "tolerance": tol,
                    "within": bool(abs(diff) <= tol),
                }
            )
    return pd.DataFrame(rows)
