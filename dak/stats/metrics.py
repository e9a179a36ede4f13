"""Validation metrics of Tables 4-7: RE, MRE, AE and MAE."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from dak.core.model import DAKModel


def absolute_error(estimated: ArrayLike, measured: ArrayLike) -> np.ndarray:
    """AE (Tables 4-7, e_Axi, e_Ayi): ``|estimated - measured|`` in mm."""
    return np.abs(np.asarray(estimated, float) - np.asarray(measured, float))


def relative_error(estimated: ArrayLike, measured: ArrayLike) -> np.ndarray:
    """RE (Tables 4-7, delta_Axi, delta_Ayi): ``|estimated - measured| / |measured| * 100`` in %."""
    measured = np.asarray(measured, float)
    return absolute_error(estimated, measured) / np.abs(measured) * 100.0


def joints_at_markers(model: Any, validation: pd.DataFrame) -> np.ndarray:
    """The model's joint (mm) for each marker row, at its pressure: ``(M, 2)``, in the rows' order (Eq. 6)."""
    shapes = model.shape(validation["pressure_bar"].to_numpy(dtype=float))  # (M, N + 1, 2), one shape per row
    return shapes[np.arange(len(validation)), validation["joint"].to_numpy()]


def marker_errors_mm(model: Any, validation: pd.DataFrame) -> np.ndarray:
    """Euclidean distance (mm) of each measured marker from the model's joint at its pressure, row by row.

    ``validation`` is a markers table (:func:`dak.load_validation`; ``dak.paper.validation()`` is the paper's,
    Tables 4-7); ``model`` is a :class:`DAKModel` or any model with ``shape(pressure_bar)`` (the baselines).
    """
    return np.linalg.norm(joints_at_markers(model, validation) - validation[["x_mm", "y_mm"]].to_numpy(), axis=1)


def validation_table(model: DAKModel, validation: pd.DataFrame) -> pd.DataFrame:
    """Estimated vs measured joint positions with RE and AE per coordinate (Tables 4-7).

    Parameters
    ----------
    model
        A fitted :class:`DAKModel`, or any model with a ``shape(pressure_bar)`` method returning
        joints A0..AN of shape ``(..., N + 1, 2)`` (the baselines of :mod:`dak.baselines`).
    validation
        Measured markers from :func:`dak.load_validation`.

    Returns
    -------
    pandas.DataFrame
        ``pressure_bar, joint, Ax_est, Ay_est, Ax_meas, Ay_meas, RE_x, RE_y, AE_x, AE_y``.
    """
    joints = validation["joint"].to_numpy()
    est = joints_at_markers(model, validation)
    out = pd.DataFrame(
        {
            "pressure_bar": validation["pressure_bar"].to_numpy(),
            "joint": joints,
            "Ax_est": est[:, 0],
            "Ay_est": est[:, 1],
            "Ax_meas": validation["x_mm"].to_numpy(),
            "Ay_meas": validation["y_mm"].to_numpy(),
        }
    )
    out["RE_x"] = relative_error(out["Ax_est"], out["Ax_meas"])
    out["RE_y"] = relative_error(out["Ay_est"], out["Ay_meas"])
    out["AE_x"] = absolute_error(out["Ax_est"], out["Ax_meas"])
    out["AE_y"] = absolute_error(out["Ay_est"], out["Ay_meas"])
    return out


def validation_summary(table: pd.DataFrame) -> pd.DataFrame:
    """MRE and MAE per pressure: the means over joints of RE and AE (last row of Tables 4-7)."""
    grouped = table.groupby("pressure_bar", sort=True)
    return pd.DataFrame(
        {
            "MRE_x": grouped["RE_x"].mean(),
            "MRE_y": grouped["RE_y"].mean(),
            "MAE_x": grouped["AE_x"].mean(),
            "MAE_y": grouped["AE_y"].mean(),
        }
    ).reset_index()


def joint_error_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Euclidean joint errors of a :func:`validation_table` per pressure: their mean and maximum over the
    joints, and the error at the tip (``pressure_bar, mean_euclid_mm, max_euclid_mm, tip_error_mm``)."""
    err = np.hypot(table["Ax_est"] - table["Ax_meas"], table["Ay_est"] - table["Ay_meas"])
    frame = table[["pressure_bar", "joint"]].assign(e=err.to_numpy())
    rows = []
    for p, g in frame.groupby("pressure_bar", sort=True):
        rows.append(
            {
                "pressure_bar": p,
                "mean_euclid_mm": float(g["e"].mean()),
                "max_euclid_mm": float(g["e"].max()),
                "tip_error_mm": float(g.loc[g["joint"].idxmax(), "e"]),
            }
        )
    return pd.DataFrame(rows)


def compare_summaries(models: dict[str, DAKModel], validation: pd.DataFrame) -> pd.DataFrame:
    """MRE and MAE per pressure for several models side by side (columns: model, then metric)."""
    return pd.concat(
        {
            name: validation_summary(validation_table(model, validation)).set_index("pressure_bar")
            for name, model in models.items()
        },
        axis=1,
    )
