"""The reproduction ledger: every numeric claim of Sections 4.1, 4.3 and 5, checked by code.

The paper's values come from ``data/paper_reported/claims.csv`` and are used only
as the targets of the comparison; every reproduced value is computed here from
the project's own fits.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

from dak.core.exceptions import UsageError
from dak.core.model import DAKModel
from dak.paper.printed import POSITION_TOLERANCE_MM, last_digit_unit, load_paper_reported, relative_error_tolerance
from dak.stats.metrics import validation_summary
from dak.stats.regression import prediction_frame, s_ratios


def _verdict(kind: str, paper: float, value: float, tolerance: float) -> str:
    if kind == "value":
        ok = abs(value - paper) <= tolerance + 1e-12
    elif kind == "upper_bound":
        ok = value < paper
    elif kind == "lower_bound":
        ok = value > paper
    else:
        raise UsageError(f"unknown claim kind {kind!r}")
    return "reproduced" if ok else "differs"


def claims_ledger(
    table3: pd.DataFrame,
    model_m2: DAKModel,
    angles: pd.DataFrame,
    validation: pd.DataFrame,
) -> pd.DataFrame:
    """Check each numeric claim of the paper against the project's results.

    Parameters
    ----------
    table3
        Output of :func:`dak.stats.regression.coefficient_table` (models M1 and M2).
    model_m2
        The fitted M2 model (its statsmodels fits give the exact prediction intervals).
    angles
        The long angle table the models were fitted on.
    validation
        Output of :func:`dak.stats.metrics.validation_table` for the M2 model.

    Returns
    -------
    pandas.DataFrame
        ``claim, section, paper_value, reproduced_value, verdict, note``.
    """
    S = table3.pivot(index="angle", columns="model", values="S")
    adj = table3.pivot(index="angle", columns="model", values="adj_r2")
    ratio = s_ratios(table3)["ratio M1/M2"]
    # exact 95 % prediction half-widths of M2 at the observed pressures
    half_widths = {}
    for j, result in enumerate(model_m2.fits, start=1):
        p = np.sort(angles.loc[angles["chamber"] == j, "pressure_bar"].unique())
        frame = prediction_frame(result, p)
        half_widths[f"phi{j}"] = float(((frame["pi_upper"] - frame["pi_lower"]) / 2).max())
    hw = pd.Series(half_widths)
    inside = sum(int((np.abs(result.resid) <= 2.5).sum()) for result in model_m2.fits)
    n_obs = int(sum(r.nobs for r in model_m2.fits))
    phi_max = float(angles["phi_deg"].max())
    per_p = validation_summary(validation).set_index("pressure_bar")
    max_re = float(validation[["RE_x", "RE_y"]].to_numpy().max())

    values: dict[str, tuple[float, str]] = {
        "adj_r2_min_M1": (float(adj["M1"].min()), f"lowest is {adj['M1'].idxmin()}; 'in general' hides it"),
        "adj_r2_min_M2": (float(adj["M2"].min()), f"lowest is {adj['M2'].idxmin()}"),
        "s_ratio_min": (float(ratio.min()), f"S_M1/S_M2 at {ratio.idxmin()}; the paper truncates rather than rounds"),
        "s_ratio_max": (
            float(ratio.max()),
            f"the largest ratio is at {ratio.idxmax()}; the paper's 8.54 is the ratio at phi6 "
            f"({ratio['phi6']:.3f} here), not the maximum",
        ),
        "m1_2s_min": (float(2 * S["M1"].min()), f"2 S of M1 at {S['M1'].idxmin()}"),
        "m1_2s_max": (float(2 * S["M1"].max()), f"2 S of M1 at {S['M1'].idxmax()}"),
        "m2_2s_min": (float(2 * S["M2"].min()), f"2 S of M2 at {S['M2'].idxmin()}; printed value is truncated"),
        "m2_2s_max": (float(2 * S["M2"].max()), f"2 S of M2 at {S['M2'].idxmax()}"),
        "m2_pi95_bound": (
            float(hw.max()),
            f"largest exact 95% prediction half-width of M2 over the data (t-based, with leverage) is at "
            f"{hw.idxmax()}; 2S understates it because t(0.975, {int(model_m2.fits[0].df_resid)}) = "
            f"{_t975(model_m2.fits[0].df_resid):.3f} > 2. Still, {inside} of {n_obs} observations lie within "
            f"+-2.5 deg of the M2 fit",
        ),
        "phi_max": (phi_max, "largest angle in Table 2 (phi7 at 1.2 bar)"),
        "relative_error_bound": (
            float(hw.max() / phi_max * 100),
            f"the paper's arithmetic, 2.5 deg / {phi_max:g} deg = {2.5 / phi_max * 100:.2f}%, holds, but its 2.5 deg "
            f"rests on the 2S reading; with the exact largest 95% half-width ({hw.max():.2f} deg) it is "
            f"{hw.max() / phi_max * 100:.2f}%. Either way this bounds the angle error only: joint-position RE in "
            f"Tables 4-7 reaches {max_re:.2f}%",
        ),
        "mre_bound": (float(per_p[["MRE_x", "MRE_y"]].to_numpy().max()), "largest MRE over pressures and axes"),
        "mae_bound": (float(per_p[["MAE_x", "MAE_y"]].to_numpy().max()), "largest MAE over pressures and axes"),
    }
    tolerances: dict[str, float] = {}
    for p, group in validation.groupby("pressure_bar", sort=True):
        tolerances[f"mae_{p:g}"] = POSITION_TOLERANCE_MM
        tol_x = float(relative_error_tolerance(group["Ax_meas"]).mean())
        tol_y = float(relative_error_tolerance(group["Ay_meas"]).mean())
        x_wins = per_p.loc[p, "MRE_x"] >= per_p.loc[p, "MRE_y"]
        tolerances[f"mre_{p:g}"] = tol_x if x_wins else tol_y
    for p in per_p.index:
        mre_axis = "x" if per_p.loc[p, "MRE_x"] >= per_p.loc[p, "MRE_y"] else "y"
        mae_axis = "x" if per_p.loc[p, "MAE_x"] >= per_p.loc[p, "MAE_y"] else "y"
        values[f"mre_{p:g}"] = (
            float(per_p.loc[p, ["MRE_x", "MRE_y"]].max()),
            f"the text quotes the larger of MRE_x and MRE_y (here MRE_{mre_axis}); tolerance "
            f"{tolerances[f'mre_{p:g}']:.3f} points, propagated from {POSITION_TOLERANCE_MM} mm on each position",
        )
        values[f"mae_{p:g}"] = (
            float(per_p.loc[p, ["MAE_x", "MAE_y"]].max()),
            f"the text quotes the larger of MAE_x and MAE_y (here MAE_{mae_axis})",
        )

    paper = load_paper_reported("claims", as_text=True)  # "3" keeps its last-digit unit of 1
    rows = []
    for record in paper.itertuples(index=False):
        if record.claim_id not in values:
            raise KeyError(f"claim {record.claim_id!r} has no computation")
        value, note = values[record.claim_id]
        kind = record.kind
        paper_value = float(record.paper_value)
        tol = tolerances.get(record.claim_id, last_digit_unit(record.paper_value))
        rows.append(
            {
                "claim": record.statement,
                "claim_id": record.claim_id,
                "section": str(record.section),
                "kind": kind,
                "paper_value": paper_value,
                "reproduced_value": value,
                "verdict": _verdict(kind, paper_value, value, tol),
                "tolerance": tol if kind == "value" else np.nan,
                "note": note,
            }
        )
    return pd.DataFrame(rows)


def _t975(df: float) -> float:
    return float(stats.t.ppf(0.975, df))
