"""Tables a gripper's user reads: the opening over pressure, object size from contact pressure, a grasp plan."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from dak.core.exceptions import OpeningError
from dak.gripper.inverse import monotone_inverse
from dak.gripper.surfaces import GripperLike


def opening_table(gripper: GripperLike, pressure_bar: ArrayLike) -> pd.DataFrame:
    """``pressure_bar, tip_gap_mm, narrowest_gap_mm[, tip_gap_lower_mm, tip_gap_upper_mm]`` (:meth:`Gripper.opening_table`)."""
    grid = np.asarray(pressure_bar, dtype=float)
    opening = gripper.opening(grid)
    table = pd.DataFrame(
        {"pressure_bar": grid, "tip_gap_mm": opening.tip_gap_mm, "narrowest_gap_mm": opening.narrowest_gap_mm}
    )
    if gripper.model.fits is not None:
        _, table["tip_gap_lower_mm"], table["tip_gap_upper_mm"] = gripper.opening_band(grid)
    return table


def size_recognition(gripper: GripperLike, contact_pressures_bar: ArrayLike) -> pd.DataFrame:
    """``contact_pressure_bar, object_size_mm[, size_lower_mm, size_upper_mm]`` (:meth:`Gripper.size_recognition`)."""
    pressures = np.asarray(contact_pressures_bar, dtype=float)
    size = gripper.object_size_at_contact(pressures)
    table = pd.DataFrame({"contact_pressure_bar": pressures, "object_size_mm": size.size_mm})
    if size.lower_mm is not None:
        table["size_lower_mm"], table["size_upper_mm"] = size.lower_mm, size.upper_mm
    return table


def grasp_plan(
    gripper: GripperLike,
    objects: Mapping[str, float],
    clearance_mm: float = 10.0,
    n_grid: int = 2001,
    confidence: float = 0.95,
) -> pd.DataFrame:
    """Approach and contact pressures for objects of known size (:meth:`Gripper.grasp_plan`)."""
    low, high = gripper.model.pressure_range_bar
    edges = None
    if gripper.model.fits is not None:
        p_band = np.linspace(low, high, n_grid)
        _, w_lo, w_hi = gripper.opening_band(p_band)
        edges = [monotone_inverse(w, p_band, "the opening band") for w in (w_lo, w_hi)]
    rows, unreachable = [], {}
    for name, size in objects.items():
        try:
            approach = gripper.pressure_for_opening(float(size) + clearance_mm)
            contact = gripper.pressure_for_opening(float(size))
        except OpeningError as exc:
            unreachable[name] = str(exc)
            continue
        row = {"object": name, "size_mm": size, "approach_pressure_bar": approach, "contact_pressure_bar": contact}
        if edges is not None:
            crossing = [edge(float(size)) for edge in edges]
            row["contact_pressure_low_bar"] = float(np.min(crossing))
            row["contact_pressure_high_bar"] = float(np.max(crossing))
            try:
                row["safe_pressure_bar"] = gripper.pressure_for_safe_opening(float(size), confidence=confidence)
            except OpeningError:
                row["safe_pressure_bar"] = float("nan")
        rows.append(row)
    plan = pd.DataFrame(rows)
    plan.attrs["unreachable"] = unreachable
    return plan
