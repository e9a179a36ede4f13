"""The evidence behind the reproduction's findings about the paper, one function per finding.

Each returns the small table a notebook shows: which data reproduce Table 3 (the hidden rest
point), where A0 is, which index Eq. 6 used, and whether the printed tables are consistent
with themselves. They read the paper's printed numbers as targets only, except
:func:`base_from_printed_estimates`, which recovers the one constant the paper omits.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from dak.core.geometry import Geometry
from dak.core.kinematics import base_from_joints, joint_positions
from dak.core.model import DAKModel
from dak.paper.compare import table3_comparison
from dak.paper.printed import load_paper_reported
from dak.stats.metrics import relative_error, validation_summary
from dak.stats.regression import coefficient_table, fit_models

SUMMARY_COLUMNS = ["MRE_x", "MRE_y", "MAE_x", "MAE_y"]


def _printed_estimates(n_chambers: int) -> tuple[np.ndarray, np.ndarray]:
    """The printed estimates of Tables 4-7 as ``(pressures, joints (P, N, 2))``."""
    printed = load_paper_reported("tables4_7_estimates").sort_values(["pressure_bar", "joint"])
    pressures = np.sort(printed["pressure_bar"].unique())
    est = printed[["Ax_est", "Ay_est"]].to_numpy().reshape(len(pressures), n_chambers, 2)
    return pressures, est


def rest_point_evidence(angles: pd.DataFrame, geometry: Geometry) -> pd.DataFrame:
    """Table 3 fitted on 13 points (with the rest point) and on 12 (Table 2 as printed), cell by cell.

    Returns
    -------
    pandas.DataFrame
        One row per candidate data set: ``cells``, ``within one unit of last digit`` and
        ``largest |difference| / unit``.
    """
    candidates = {
        "13 points (with P = 0, phi = 0)": angles,
        "12 points (Table 2 as printed)": angles[angles["pressure_bar"] > 0],
    }
    evidence = {}
    for label, data in candidates.items():
        comparison = table3_comparison(coefficient_table(fit_models(data, geometry)))
        scaled = comparison["difference"].abs() / comparison["unit"].where(comparison["unit"] > 0)
        evidence[label] = {
            "cells": len(comparison),
            "within one unit of last digit": int(comparison["within_one_unit"].sum()),
            "largest |difference| / unit": float(scaled.max()),
        }
    return pd.DataFrame(evidence).T


def table3_agreement(comparison: pd.DataFrame) -> pd.Series:
    """How many cells of Table 3 are within one unit, consistent with truncation, with rounding (of how many)."""
    return pd.Series(
        {
            "cells": len(comparison),
            "within one unit of the last printed digit": int(comparison["within_one_unit"].sum()),
            "consistent with truncation": int(comparison["truncation_consistent"].sum()),
            "consistent with rounding": int(comparison["rounding_consistent"].sum()),
        }
    )


def base_from_printed_estimates(model: DAKModel, validation: pd.DataFrame) -> pd.DataFrame:
    """A0 by least squares from the paper's estimated positions, beside A0 from the measured markers.

    With the model's angles fixed, Eq. 6 places every joint at ``A0 + c_i(P)``, so A0 is the mean
    offset (:func:`dak.core.kinematics.base_from_joints`).

    Returns
    -------
    pandas.DataFrame
        Rows "from the paper's estimates", "from the measured markers", "geometry"; columns
        ``A0_x_mm, A0_y_mm, residual_sd_x_mm, residual_sd_y_mm``.
    """
    geometry = model.geometry
    n = geometry.n_chambers
    pressures, est = _printed_estimates(n)
    meas = validation.sort_values(["pressure_bar", "joint"])[["x_mm", "y_mm"]].to_numpy().reshape(len(pressures), n, 2)
    phi = model.angles(pressures)
    base_est, sd_est = base_from_joints(est, phi, geometry.lengths_array())
    base_meas, sd_meas = base_from_joints(meas, phi, geometry.lengths_array())
    return pd.DataFrame(
        {
            "A0_x_mm": [base_est[0], base_meas[0], geometry.base_mm[0]],
            "A0_y_mm": [base_est[1], base_meas[1], geometry.base_mm[1]],
            "residual_sd_x_mm": [sd_est[0], sd_meas[0], np.nan],
            "residual_sd_y_mm": [sd_est[1], sd_meas[1], np.nan],
        },
        index=["from the paper's estimates", "from the measured markers", "geometry"],
    )


def base_sentence(bases: pd.DataFrame) -> str:
    """What notebook 01 says of :func:`base_from_printed_estimates`: A0 from the paper's estimates and the scatter
    of the joints about it (µm)."""
    row = bases.loc["from the paper's estimates"]
    scatter_um = 1000 * row[["residual_sd_x_mm", "residual_sd_y_mm"]].max()
    return f"A0 from the estimates: ({row['A0_x_mm']:.2f}, {row['A0_y_mm']:.2f}) mm, scatter {scatter_um:.1f} µm"


def summary_transcription_check() -> pd.DataFrame:
    """Each printed MRE/MAE row of Tables 4-7 beside the mean of its own printed RE/AE columns."""
    printed = load_paper_reported("tables4_7_summary")
    recomputed = validation_summary(load_paper_reported("tables4_7_estimates"))
    return printed.merge(recomputed, on="pressure_bar", suffixes=("_printed", "_mean_of_rows"))


def eq6_index_deviation(model: DAKModel) -> pd.Series:
    """Largest distance (mm) of Eq. 6's two readings from the printed estimates: ``tables`` (phi_i) and ``printed`` (phi_{i-1})."""
    geometry = model.geometry
    pressures, est = _printed_estimates(geometry.n_chambers)
    phi = model.angles(pressures)
    deviation = {}
    for convention in ("tables", "printed"):
        chain = joint_positions(phi, geometry.lengths_array(), geometry.base_mm, convention=convention)[:, 1:]
        deviation[convention] = np.abs(chain - est).max()
    return pd.Series(deviation, name="largest |A_est - printed A_est| (mm)")


def validation_agreement(comparison: pd.DataFrame) -> pd.DataFrame:
    """Per quantity of Tables 4-7: the largest difference from the printed value, and whether all are within tolerance."""
    return comparison.groupby("quantity").agg(
        largest_difference=("difference", lambda d: d.abs().max()), within=("within", "all")
    )


def printed_re_consistency(validation: pd.DataFrame) -> float:
    """Largest ``|RE_y recomputed from the printed positions - printed RE_y|`` (percentage points)."""
    printed = load_paper_reported("tables4_7_estimates").merge(validation, on=["pressure_bar", "joint"])
    return float((relative_error(printed["Ay_est"], printed["y_mm"]) - printed["RE_y"]).abs().max())
