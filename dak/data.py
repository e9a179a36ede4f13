"""Loading the measured data into validated, tidy DataFrames.

Every check raises one :class:`~dak.errors.DataError` that names the file, the
row and the column, so a user can fix the file without reading a traceback.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from dak.errors import DataError
from dak.geometry import Geometry, load_geometry  # noqa: F401  (re-exported)
from dak.paths import ANGLES_CSV, PAPER_REPORTED_DIR, VALIDATION_CSV

_WIDE_COLUMN = re.compile(r"^phi(\d+)_deg$")
LONG_COLUMNS = ("pressure_bar", "chamber", "phi_deg")
VALIDATION_COLUMNS = ("pressure_bar", "joint", "x_mm", "y_mm")


def _read_raw(path: Path) -> pd.DataFrame:
    """Read a CSV as strings, so that every cell can be checked and located."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise DataError(f"cannot read file ({exc.strerror or exc})", path) from None
    if not text.strip():
        raise DataError("the file is empty", path)
    try:
        frame = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise DataError(f"not a readable CSV file ({str(exc).strip()})", path) from None
    frame.columns = [str(c).strip() for c in frame.columns]
    if len(frame) == 0:
        raise DataError("the file has a header but no data rows", path)
    return frame


def _numeric(frame: pd.DataFrame, column: str, path: Path | None, integer: bool = False) -> np.ndarray:
    """Convert one string column to numbers, failing on the first bad cell."""
    raw = frame[column].astype(str).str.strip()
    values = pd.to_numeric(raw, errors="coerce").to_numpy(dtype=float)
    for i, (text, value) in enumerate(zip(raw, values), start=1):
        if text == "" or text.lower() in ("nan", "na", "null", "none"):
            raise DataError("missing value (empty or NaN)", path, i, column)
        if not np.isfinite(value):
            raise DataError(f"{text!r} is not a finite number", path, i, column)
        if integer and value != round(value):
            raise DataError(f"{text!r} is not a whole number", path, i, column)
    return values


def _check_pressures(pressure: np.ndarray, path: Path | None, groups: pd.DataFrame | None = None) -> None:
    for i, value in enumerate(pressure, start=1):
        if value < 0:
            raise DataError(f"negative pressure {value:g} bar", path, i, "pressure_bar")
    keys = pd.DataFrame({"pressure_bar": pressure})
    if groups is not None:
        keys = pd.concat([groups.reset_index(drop=True), keys], axis=1)
    dup = keys.duplicated(keep="first").to_numpy()
    if dup.any():
        i = int(np.flatnonzero(dup)[0]) + 1
        scope = " within the same " + " and ".join(groups.columns) if groups is not None else ""
        raise DataError(f"duplicate pressure {pressure[i - 1]:g} bar{scope}", path, i, "pressure_bar")


def angles_from_frame(frame: pd.DataFrame, path: Path | None = None, n_chambers: int | None = None) -> pd.DataFrame:
    """Validate a table of measured angles (wide or long form) and return it in long form.

    Parameters
    ----------
    frame
        Either the wide form of Table 2 (``pressure_bar, phi1_deg, ..., phiN_deg``)
        or the long form (``pressure_bar, chamber, phi_deg`` and optionally ``trial``).
        Cells may be strings (as read from a file) or numbers.
    path
        The file the frame came from, for error messages.
    n_chambers
        If given, the number of chambers the data must have.

    Returns
    -------
    pandas.DataFrame
        Columns ``pressure_bar`` (float), ``chamber`` (int, 1..N), ``phi_deg`` (float),
        ``trial`` (int), sorted by chamber, trial and pressure.
    """
    frame = frame.astype(str)
    columns = list(frame.columns)
    if "pressure_bar" not in columns:
        raise DataError(f"missing column 'pressure_bar' (found: {', '.join(columns)})", path)
    wide = [c for c in columns if _WIDE_COLUMN.match(c)]
    if "phi_deg" in columns or "chamber" in columns:
        for col in LONG_COLUMNS:
            if col not in columns:
                raise DataError(f"missing column '{col}' (long form needs pressure_bar, chamber, phi_deg)", path)
        unknown = [c for c in columns if c not in (*LONG_COLUMNS, "trial")]
        if unknown:
            raise DataError(f"unknown column '{unknown[0]}' (long form allows pressure_bar, chamber, phi_deg, trial)", path)
        pressure = _numeric(frame, "pressure_bar", path)
        chamber = _numeric(frame, "chamber", path, integer=True).astype(int)
        phi = _numeric(frame, "phi_deg", path)
        trial = _numeric(frame, "trial", path, integer=True).astype(int) if "trial" in columns else np.ones(len(frame), int)
        for i, c in enumerate(chamber, start=1):
            if c < 1:
                raise DataError(f"chamber numbers start at 1, found {c}", path, i, "chamber")
        groups = pd.DataFrame({"chamber": chamber, "trial": trial})
        _check_pressures(pressure, path, groups if "trial" in columns else groups[["chamber"]])
        long = pd.DataFrame({"pressure_bar": pressure, "chamber": chamber, "phi_deg": phi, "trial": trial})
    elif wide:
        unknown = [c for c in columns if c != "pressure_bar" and c not in wide]
        if unknown:
            raise DataError(f"unknown column '{unknown[0]}' (wide form allows pressure_bar, phi1_deg, ..., phiN_deg)", path)
        numbers = sorted(int(_WIDE_COLUMN.match(c).group(1)) for c in wide)
        expected = list(range(1, len(numbers) + 1))
        if numbers != expected:
            missing = sorted(set(range(1, max(numbers) + 1)) - set(numbers))
            what = f"phi{missing[0]}_deg" if missing else "phi1_deg"
            raise DataError(f"missing column '{what}' (angle columns must be phi1_deg .. phiN_deg)", path)
        pressure = _numeric(frame, "pressure_bar", path)
        _check_pressures(pressure, path)
        parts = []
        for j in numbers:
            col = f"phi{j}_deg"
            parts.append(pd.DataFrame({"pressure_bar": pressure, "chamber": j, "phi_deg": _numeric(frame, col, path), "trial": 1}))
        long = pd.concat(parts, ignore_index=True)
    else:
        raise DataError(
            "no angle columns: expected phi1_deg .. phiN_deg (wide form) or chamber, phi_deg (long form)", path
        )
    found = sorted(long["chamber"].unique())
    if found != list(range(1, len(found) + 1)):
        missing = sorted(set(range(1, max(found) + 1)) - set(found))
        raise DataError(f"chambers must be numbered 1..N without gaps; chamber {missing[0]} has no data", path, column="chamber")
    if n_chambers is not None and len(found) != n_chambers:
        raise DataError(f"the data have {len(found)} chambers but {n_chambers} are expected (geometry)", path)
    long = long.sort_values(["chamber", "trial", "pressure_bar"], kind="stable").reset_index(drop=True)
    return long.astype({"pressure_bar": float, "chamber": int, "phi_deg": float, "trial": int})


def load_angles(path: str | Path | None = None, n_chambers: int | None = None) -> pd.DataFrame:
    """Load measured absolute angles phi_j(P); the paper's Table 2 by default.

    Parameters
    ----------
    path
        CSV in wide form (``pressure_bar, phi1_deg .. phiN_deg``) or long form
        (``pressure_bar, chamber, phi_deg[, trial]``).
    n_chambers
        Number of chambers expected (e.g. ``geometry.n_chambers``); not checked if ``None``.

    Returns
    -------
    pandas.DataFrame
        Long form: ``pressure_bar, chamber, phi_deg, trial``.

    Raises
    ------
    DataError
        Naming the file, row and column of the first problem found.
    """
    path = Path(path) if path is not None else ANGLES_CSV
    return angles_from_frame(_read_raw(path), path, n_chambers)


def angles_wide(angles: pd.DataFrame) -> pd.DataFrame:
    """The long angle table pivoted to Table 2's layout (mean over trials)."""
    wide = angles.pivot_table(index="pressure_bar", columns="chamber", values="phi_deg", aggfunc="mean")
    wide.columns = [f"phi{c}_deg" for c in wide.columns]
    return wide.reset_index()


def load_validation(path: str | Path | None = None, n_chambers: int | None = None) -> pd.DataFrame:
    """Load image-measured marker positions A1..AN (Tables 4-7 by default).

    Parameters
    ----------
    path
        CSV with columns ``pressure_bar, joint, x_mm, y_mm``.
    n_chambers
        If given, joints must be numbered 1..n_chambers.

    Returns
    -------
    pandas.DataFrame
        Sorted by pressure and joint.
    """
    path = Path(path) if path is not None else VALIDATION_CSV
    frame = _read_raw(path)
    for col in VALIDATION_COLUMNS:
        if col not in frame.columns:
            raise DataError(f"missing column '{col}' (found: {', '.join(frame.columns)})", path)
    unknown = [c for c in frame.columns if c not in VALIDATION_COLUMNS]
    if unknown:
        raise DataError(f"unknown column '{unknown[0]}' (allowed: {', '.join(VALIDATION_COLUMNS)})", path)
    pressure = _numeric(frame, "pressure_bar", path)
    joint = _numeric(frame, "joint", path, integer=True).astype(int)
    x = _numeric(frame, "x_mm", path)
    y = _numeric(frame, "y_mm", path)
    for i, (p, j) in enumerate(zip(pressure, joint), start=1):
        if p < 0:
            raise DataError(f"negative pressure {p:g} bar", path, i, "pressure_bar")
        if j < 1 or (n_chambers is not None and j > n_chambers):
            top = f"1..{n_chambers}" if n_chambers is not None else ">= 1"
            raise DataError(f"joint {j} out of range (must be {top})", path, i, "joint")
    dup = pd.DataFrame({"p": pressure, "j": joint}).duplicated().to_numpy()
    if dup.any():
        i = int(np.flatnonzero(dup)[0]) + 1
        raise DataError(f"duplicate marker: joint {joint[i - 1]} at {pressure[i - 1]:g} bar appears twice", path, i, "joint")
    out = pd.DataFrame({"pressure_bar": pressure, "joint": joint, "x_mm": x, "y_mm": y})
    return out.sort_values(["pressure_bar", "joint"], kind="stable").reset_index(drop=True)


def load_paper_reported(name: str) -> pd.DataFrame:
    """Read one of the paper's printed tables from ``data/paper_reported/``.

    These are targets to compare against; no result of this package is computed from them.

    Parameters
    ----------
    name
        ``"table3"``, ``"tables4_7_estimates"``, ``"tables4_7_summary"`` or ``"claims"``.
    """
    path = PAPER_REPORTED_DIR / f"{name}.csv"
    if not path.exists():
        choices = sorted(p.stem for p in PAPER_REPORTED_DIR.glob("*.csv"))
        raise DataError(f"no such paper table; choose one of {', '.join(choices)}", path)
    return pd.read_csv(path)


class Inputs(NamedTuple):
    """The three inputs of a DAK analysis, validated together."""

    geometry: Geometry
    angles: pd.DataFrame
    validation: pd.DataFrame | None
    is_paper_data: bool


def load_inputs(
    angles_path: str | Path | None = None,
    geometry_path: str | Path | None = None,
    validation_path: str | Path | None = None,
) -> Inputs:
    """Load geometry, angles and (optionally) markers, checking that their chamber counts agree.

    ``None`` for a path means the paper's file, with one exception: the paper's markers
    are used only with the paper's angles and geometry, so a user's actuator without a
    validation file has ``validation = None``.
    """
    is_paper = angles_path is None and geometry_path is None and validation_path is None
    geometry = load_geometry(geometry_path)
    angles = load_angles(angles_path, n_chambers=geometry.n_chambers)
    if validation_path is not None or (angles_path is None and geometry_path is None):
        validation = load_validation(validation_path, n_chambers=geometry.n_chambers)
    else:
        validation = None
    return Inputs(geometry, angles, validation, is_paper)
