"""Loading the measured data into validated, tidy DataFrames.

Every check raises one :class:`~dak.core.exceptions.DataError` that names the file, the
row and the column, so a user can fix the file without reading a traceback.

Pressures may be logged in any unit of :data:`UNIT_NAMES` (bar, mbar, kPa, Pa, MPa, psi, inH2O, cmH2O, mmHg,
atm): the column is named ``pressure_<unit>`` (``pressure_bar``, ``pressure_mbar``, ``pressure_kpa``, any case), and
every loader returns ``pressure_bar``, converted from the cell's decimal text exactly (one rounding, to the nearest
double). The unit the file
used is kept in ``frame.attrs["pressure_unit"]``.
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Mapping
from fractions import Fraction
from pathlib import Path

import numpy as np
import pandas as pd

from dak.core._files import FileLike, NamedBytes, as_file, read_json
from dak.core.exceptions import DataError
from dak.core.geometry import Geometry, geometry_from_dict
from dak.io.units import PRESSURE_COLUMNS, PRESSURE_UNITS, UNIT_NAMES, unit_key

_WIDE_COLUMN = re.compile(r"^phi(\d+)_deg$")
LONG_COLUMNS = ("pressure_bar", "chamber", "phi_deg")
#: the columns ``dak measure`` adds to a video sweep's angles (all optional in an angles file)
SWEEP_COLUMNS = ("branch", "time_s", "frame")
#: a row's branch: the sign of dP/dt when it was measured (``dak measure`` on a video)
BRANCH_VALUES = ("inflate", "deflate", "hold")
VALIDATION_COLUMNS = ("pressure_bar", "joint", "x_mm", "y_mm")


def pressures_to_bar(texts: list[str], unit: str) -> np.ndarray:
    """Pressures given as decimal text in ``unit`` (any of :data:`UNIT_NAMES`, any case), in bar, each converted
    exactly.

    The same conversion as the loaders': the decimal text as an exact fraction times the unit's exact
    factor, rounded once to the nearest double.

    Raises
    ------
    UsageError
        For a unit dak does not know.
    """
    factor = PRESSURE_UNITS[unit_key(unit)]
    return np.array([float(_exact(str(t), float(t)) * factor) for t in texts], dtype=float)


def read_cells(path: Path | NamedBytes) -> pd.DataFrame:
    """A CSV file's cells as strings, so that every cell can be checked and located (the loaders' first step).

    A byte-order mark is skipped; a file of semicolons with decimal commas, or of tabs, is read as such and says so
    in ``attrs["read_as"]``.

    Raises
    ------
    DataError
        Naming ``path``: unreadable, not UTF-8, empty, or a row with more or fewer fields than the header.
    """
    try:
        text = path.read_text(
            encoding="utf-8-sig"
        )  # a byte-order mark, as Excel and Windows editors write, is not content
    except OSError as exc:
        raise DataError(f"cannot read file ({exc.strerror or exc})", path) from None
    except UnicodeDecodeError as exc:
        raise DataError(
            f"not a UTF-8 text file ({exc.reason} at byte {exc.start}); save it as UTF-8 CSV", path
        ) from None
    if not text.strip():
        raise DataError("the file is empty", path)
    header = text.lstrip().splitlines()[0]
    separator, read_as = ",", None
    if "," not in header:
        if ";" in header:  # a spreadsheet's export where the comma is the decimal mark (German, French, ...)
            separator = ";"
            read_as = "read as semicolon-separated with decimal commas (a spreadsheet's export in a comma locale)"
        elif "\t" in header:
            separator = "\t"
            read_as = "read as tab-separated"
    rows = list(csv.reader(io.StringIO(text), delimiter=separator, skipinitialspace=True))
    lines = [k for k, row in enumerate(rows, start=1) if any(cell.strip() for cell in row)]
    width = len(rows[lines[0] - 1])
    for line in lines[1:]:
        fields = len(rows[line - 1])
        if fields != width:
            where = "more" if fields > width else "fewer"
            hint = ""
            if separator == "," and fields > width and re.search(r"\d,\d", text.splitlines()[line - 1]):
                hint = " (decimal commas? dak reads them in a file separated by ';', as a spreadsheet in a comma locale saves it)"
            raise DataError(
                f"line {line} has {fields} fields, {where} than the header's {width}: a field too many or missing, or a "
                f"separator inside a value{hint}",
                path,
            )
    if width == 1 and any(s in header for s in ("|", " ")):
        raise DataError(
            f"one column only: dak reads comma-separated files, or ';' with decimal commas, or tabs; save the file as "
            f"CSV (comma-separated) from your spreadsheet (header: {header.strip()!r})",
            path,
        )
    try:
        frame = pd.read_csv(
            io.StringIO(text), sep=separator, dtype=str, keep_default_na=False, skipinitialspace=True, index_col=False
        )
    except pd.errors.ParserError as exc:
        raise DataError(f"not a readable CSV file ({str(exc).strip()})", path) from None
    if separator == ";":
        commas = frame.apply(lambda column: column.str.contains(",", regex=False)).to_numpy().any()
        frame = frame.apply(lambda column: column.str.replace(",", ".", regex=False))  # 0,45 is 0.45
        if not commas:
            read_as = "read as semicolon-separated"
    frame.attrs["read_as"] = read_as
    frame.columns = [_column_name(c) for c in frame.columns]
    if len(frame) == 0:
        raise DataError("the file has a header but no data rows", path)
    return frame


def _column_name(name: object) -> str:
    """A header cell, stripped; a pressure column's unit is not case-sensitive (``pressure_kPa`` is ``pressure_kpa``)."""
    text = str(name).strip()
    return text.lower() if text.lower() in PRESSURE_COLUMNS else text


def numeric_cells(frame: pd.DataFrame, column: str, path: Path | None, integer: bool = False) -> np.ndarray:
    """One column of :func:`read_cells`'s strings as numbers (whole numbers with ``integer``).

    Raises
    ------
    DataError
        Naming ``path``, the first bad cell's row (1-based) and ``column``: a cell empty or NaN, not a finite
        number, or not whole.
    """
    raw = frame[column].astype(str).str.strip()
    values = pd.to_numeric(raw, errors="coerce").to_numpy(dtype=float)
    missing = ((raw == "") | raw.str.lower().isin(("nan", "na", "null", "none"))).to_numpy()
    infinite = ~missing & ~np.isfinite(values)
    fractional = ~missing & ~infinite & integer & (values != np.round(np.nan_to_num(values)))
    bad = np.flatnonzero(missing | infinite | fractional)
    if len(bad):
        i = int(bad[0])
        text = raw.iloc[i]
        what = (
            "missing value (empty or NaN)" if missing[i]
            else f"{text!r} is not a finite number" if infinite[i]
            else f"{text!r} is not a whole number"
        )  # fmt: skip
        raise DataError(what, path, i + 1, column)
    return values


def pressure_column(frame: pd.DataFrame, path: Path | None) -> str:
    """The one pressure column of a table: ``pressure_<unit>`` in any unit of ``PRESSURE_COLUMNS``.

    Raises
    ------
    DataError
        Naming ``path``: no pressure column, one in a unit dak does not know (naming those it knows), or two.
    """
    found = [c for c in frame.columns if c in PRESSURE_COLUMNS]
    if not found:
        known = ", ".join(PRESSURE_COLUMNS)
        unknown = [c for c in frame.columns if str(c).lower().startswith("pressure_")]
        if unknown:
            raise DataError(
                f"a pressure in a unit dak does not know; the pressure column is one of {known}",
                path,
                column=unknown[0],
            )
        raise DataError(
            f"missing column 'pressure_bar' (or another unit: {known}; found: {', '.join(frame.columns)})", path
        )
    if len(found) > 1:
        raise DataError(f"two pressure columns ({found[0]}, {found[1]}): give one", path, column=found[1])
    return found[0]


def pressures_bar_of(frame: pd.DataFrame, column: str, path: Path | None) -> np.ndarray:
    """The pressure ``column`` of :func:`read_cells`'s strings in bar: each cell's decimal text converted exactly,
    then rounded once.

    Raises
    ------
    DataError
        As :func:`numeric_cells`.
    """
    values = numeric_cells(frame, column, path)
    factor = PRESSURE_UNITS[PRESSURE_COLUMNS[column]]
    if factor == 1:
        return values
    return np.array([float(_exact(text, value) * factor) for text, value in zip(frame[column].astype(str), values)])


def _exact(text: str, value: float) -> Fraction:
    """The cell's decimal text as an exact fraction (``"0.15"`` is 3/20, not the double nearest it)."""
    try:
        return Fraction(text.strip())
    except ValueError:  # a form Fraction does not read (e.g. "1_0"): the parsed double, exactly
        return Fraction(value)


def _in_file_unit(frame: pd.DataFrame, column: str, row: int) -> str:
    """The pressure of 1-based ``row`` as the file writes it, with its unit (``"10 kPa"``)."""
    unit = UNIT_NAMES[PRESSURE_COLUMNS[column]]
    return f"{str(frame[column].iloc[row - 1]).strip()} {unit}"


def _check_pressures(
    pressure: np.ndarray,
    path: Path | None,
    groups: pd.DataFrame | None = None,
    column: str = "pressure_bar",
    frame: pd.DataFrame | None = None,
    repeats: bool = False,
) -> None:
    """No negative pressure, and (unless ``repeats``) no pressure twice within a group; ``frame`` (the raw table)
    names values in its unit. Angles allow repeats: rows at one pressure of one chamber are replicates."""

    def shown(i: int) -> str:
        return _in_file_unit(frame, column, i) if frame is not None else f"{pressure[i - 1]:g} bar"

    for i, value in enumerate(pressure, start=1):
        if value < 0:
            raise DataError(f"negative pressure {shown(i)}", path, i, column)
    if repeats:
        return
    keys = pd.DataFrame({"pressure_bar": pressure})
    if groups is not None:
        keys = pd.concat([groups.reset_index(drop=True), keys], axis=1)
    dup = keys.duplicated(keep="first").to_numpy()
    if dup.any():
        i = int(np.flatnonzero(dup)[0]) + 1
        scope = " within the same " + " and ".join(groups.columns) if groups is not None else ""
        raise DataError(f"duplicate pressure {shown(i)}{scope}", path, i, column)


def _first(mask: np.ndarray) -> int | None:
    """The 1-based row of the first True of ``mask``, or None."""
    rows = np.flatnonzero(mask)
    return int(rows[0]) + 1 if len(rows) else None


def _long_angles(frame: pd.DataFrame, pcol: str, path: Path | None) -> pd.DataFrame:
    """The long form (``pressure_*, chamber, phi_deg[, trial][, branch, time_s, frame]``), each cell checked."""
    columns = list(frame.columns)
    for col in LONG_COLUMNS[1:]:
        if col not in columns:
            raise DataError(f"missing column '{col}' (long form needs {pcol}, chamber, phi_deg)", path)
    optional = ("trial", *SWEEP_COLUMNS)
    unknown = [c for c in columns if c not in (pcol, *LONG_COLUMNS[1:], *optional)]
    if unknown:
        raise DataError(
            f"unknown column '{unknown[0]}' (long form allows {pcol}, chamber, phi_deg, {', '.join(optional)})", path
        )
    pressure = pressures_bar_of(frame, pcol, path)
    chamber = numeric_cells(frame, "chamber", path, integer=True).astype(int)
    phi = numeric_cells(frame, "phi_deg", path)
    trial = _labels(frame, "trial", path) if "trial" in columns else np.full(len(frame), "1", dtype=object)
    if (i := _first(chamber < 1)) is not None:
        raise DataError(f"chamber numbers start at 1, found {chamber[i - 1]}", path, i, "chamber")
    long = pd.DataFrame({"pressure_bar": pressure, "chamber": chamber, "phi_deg": phi, "trial": trial})
    long["_row"] = np.arange(1, len(long) + 1)  # the file's data row, for a warning that names it
    long["_column"] = "phi_deg"
    if "branch" in columns:
        branch = _labels(frame, "branch", path)
        if (i := _first(~np.isin(branch, BRANCH_VALUES))) is not None:
            raise DataError(f"branch {branch[i - 1]!r} is not one of {', '.join(BRANCH_VALUES)}", path, i, "branch")
        long["branch"] = branch
    if "time_s" in columns:  # a sweep: rows are told apart by their time, and one pressure may recur
        long["time_s"] = numeric_cells(frame, "time_s", path)
    if "frame" in columns:
        long["frame"] = numeric_cells(frame, "frame", path, integer=True).astype(int)
    if "time_s" not in columns:
        _check_pressures(pressure, path, column=pcol, frame=frame, repeats=True)  # replicates are data
        return long
    if (i := _first(pressure < 0)) is not None:
        raise DataError(f"negative pressure {_in_file_unit(frame, pcol, i)}", path, i, pcol)
    if (i := _first(long[["chamber", "trial", "time_s"]].duplicated().to_numpy())) is not None:
        raise DataError(
            f"duplicate time {long['time_s'].iloc[i - 1]:g} s within the same chamber and trial", path, i, "time_s"
        )
    return long


def _wide_angles(frame: pd.DataFrame, pcol: str, wide: list[str], path: Path | None) -> pd.DataFrame:
    """The wide form of Table 2 (``pressure_*, phi1_deg .. phiN_deg``) in long form, each cell checked."""
    unknown = [c for c in frame.columns if c != pcol and c not in wide]
    if unknown:
        raise DataError(f"unknown column '{unknown[0]}' (wide form allows {pcol}, phi1_deg, ..., phiN_deg)", path)
    numbers = sorted(int(_WIDE_COLUMN.match(c).group(1)) for c in wide)
    if numbers != list(range(1, len(numbers) + 1)):
        missing = sorted(set(range(1, max(numbers) + 1)) - set(numbers))
        what = f"phi{missing[0]}_deg" if missing else "phi1_deg"
        raise DataError(f"missing column '{what}' (angle columns must be phi1_deg .. phiN_deg)", path)
    pressure = pressures_bar_of(frame, pcol, path)
    _check_pressures(pressure, path, column=pcol, frame=frame, repeats=True)  # replicates are data
    angles = pd.DataFrame({j: numeric_cells(frame, f"phi{j}_deg", path) for j in numbers})  # each cell checked
    angles.insert(0, "pressure_bar", pressure)
    long = angles.melt(id_vars="pressure_bar", var_name="chamber", value_name="phi_deg")  # chamber by chamber
    long["trial"] = "1"
    long["_row"] = np.tile(np.arange(1, len(angles) + 1), len(numbers))
    long["_column"] = np.repeat([f"phi{j}_deg" for j in numbers], len(angles))
    return long


def angles_from_frame(frame: pd.DataFrame, path: Path | None = None, n_chambers: int | None = None) -> pd.DataFrame:
    """Validate a table of measured angles (wide or long form) and return it in long form.

    Parameters
    ----------
    frame
        Either the wide form of Table 2 (``pressure_bar, phi1_deg, ..., phiN_deg``)
        or the long form (``pressure_bar, chamber, phi_deg`` and optionally ``trial``; a video sweep's, as
        ``dak measure`` writes it, also has ``branch`` (``inflate``, ``deflate`` or ``hold``), ``time_s``
        and ``frame``, and may hold one pressure at several times).
        ``pressure_kpa`` or ``pressure_psi`` may replace ``pressure_bar``. A ``trial`` is any
        label (``1``, ``run-A``, ``2026-03-01``). Cells may be strings (as read from a file) or numbers.
    path
        The file the frame came from, for error messages.
    n_chambers
        If given, the number of chambers the data must have.

    Returns
    -------
    pandas.DataFrame
        Columns ``pressure_bar`` (float), ``chamber`` (int, 1..N), ``phi_deg`` (float),
        ``trial`` (str), and ``branch``, ``time_s`` and ``frame`` when given, sorted by chamber, trial (in
        order of first appearance) and pressure;
        ``attrs["pressure_unit"]`` is the unit of the input column.
    """
    read_as = frame.attrs.get("read_as")
    frame = frame.astype(str)
    columns = list(frame.columns)
    pcol = pressure_column(frame, path)
    wide = [c for c in columns if _WIDE_COLUMN.match(c)]
    if "phi_deg" in columns or "chamber" in columns:
        long = _long_angles(frame, pcol, path)
    elif wide:
        long = _wide_angles(frame, pcol, wide, path)
    else:
        raise DataError(
            "no angle columns: expected phi1_deg .. phiN_deg (wide form) or chamber, phi_deg (long form)", path
        )
    found = sorted(long["chamber"].unique())
    if found != list(range(1, len(found) + 1)):
        missing = sorted(set(range(1, max(found) + 1)) - set(found))
        raise DataError(
            f"chambers must be numbered 1..N without gaps; chamber {missing[0]} has no data", path, column="chamber"
        )
    if n_chambers is not None and len(found) != n_chambers:
        raise DataError(f"the data have {len(found)} chambers but {n_chambers} are expected (geometry)", path)
    order = pd.factorize(long["trial"])[0]  # trials in the order they first appear, whatever their labels
    long = long.assign(_t=order).sort_values(["chamber", "_t", "pressure_bar"], kind="stable")
    long = long.drop(columns="_t").reset_index(drop=True)
    # each row's place in the file, as tuples (attrs must compare with ==, as pandas' concat does: no arrays)
    file_rows = tuple(long.pop("_row").tolist())
    file_columns, column_names = pd.factorize(long.pop("_column"))
    long = long.astype({"pressure_bar": float, "chamber": int, "phi_deg": float, "trial": str})
    if "branch" in long.columns:
        long["branch"] = long["branch"].astype(str)
    long.attrs["pressure_unit"] = PRESSURE_COLUMNS[pcol]
    long.attrs["repeated_rows"] = repeated_rows(frame, pcol)
    long.attrs["file_rows"] = file_rows  # each row's data row in the file, and its column, for dak.stats.checks
    long.attrs["file_columns"] = (tuple(file_columns.tolist()), tuple(column_names))
    long.attrs["read_as"] = read_as  # how a file of another locale was read (dak fit says so)
    return long


def repeated_rows(frame: pd.DataFrame, pressure_column: str) -> list[tuple[int, int]]:
    """Rows that repeat an earlier row in every column, as ``(row, earlier row)`` (1-based data rows).

    A row pasted twice looks like this; a replicate, measured again, almost never does (its angles differ in the
    last digits). Rows whose angles are all zero (a finger at rest, zeroed each cycle) are left out. The table is
    compared as the file's text, with its cells stripped.
    """
    text = frame.astype(str).apply(lambda col: col.str.strip())
    angle_cols = [c for c in text.columns if c == "phi_deg" or _WIDE_COLUMN.match(c)]
    at_rest = (
        text[angle_cols].apply(pd.to_numeric, errors="coerce").fillna(1.0).eq(0.0).all(axis=1)
        if angle_cols
        else pd.Series(False, index=text.index)
    )
    first = {}
    pairs = []
    for i, (row, rest) in enumerate(zip(text.itertuples(index=False, name=None), at_rest), start=1):
        if rest:
            continue
        if row in first:
            pairs.append((i, first[row]))
        else:
            first[row] = i
    return pairs


def _labels(frame: pd.DataFrame, column: str, path: Path | None) -> np.ndarray:
    """A column of free-text labels (e.g. ``trial``): every cell must be non-empty."""
    raw = frame[column].astype(str).str.strip()
    for i, text in enumerate(raw, start=1):
        if text == "":
            raise DataError("missing value (empty label)", path, i, column)
    return raw.to_numpy(dtype=object)


def load_angles(path: FileLike, n_chambers: int | None = None) -> pd.DataFrame:
    """Load measured absolute angles phi_j(P) (the paper's Table 2: :func:`dak.paper.data.angles`).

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
    path = as_file(path)
    return angles_from_frame(read_cells(path), path, n_chambers)


def angles_wide(angles: pd.DataFrame) -> pd.DataFrame:
    """The long angle table pivoted to Table 2's layout (mean over trials)."""
    wide = angles.pivot_table(index="pressure_bar", columns="chamber", values="phi_deg", aggfunc="mean")
    wide.columns = [f"phi{c}_deg" for c in wide.columns]
    return wide.reset_index()


def load_validation(path: FileLike, n_chambers: int | None = None) -> pd.DataFrame:
    """Load image-measured marker positions A1..AN (the paper's Tables 4-7: :func:`dak.paper.data.validation`).

    Parameters
    ----------
    path
        CSV with columns ``pressure_bar, joint, x_mm, y_mm`` (or ``pressure_kpa``, ``pressure_psi``), and
        optionally ``trial`` (any label), as ``dak measure`` writes it; a video sweep's also has ``time_s``,
        ``branch`` and ``frame`` (each frame's markers, told apart by their time).
    n_chambers
        If given, joints must be numbered 1..n_chambers.

    Returns
    -------
    pandas.DataFrame
        Sorted by pressure and joint.
    """
    path = as_file(path)
    frame = read_cells(path)
    pcol = pressure_column(frame, path)
    optional = [c for c in ("trial", *SWEEP_COLUMNS) if c in frame.columns]
    allowed = (pcol, *VALIDATION_COLUMNS[1:], *optional)
    for col in allowed:
        if col not in frame.columns:
            raise DataError(f"missing column '{col}' (found: {', '.join(frame.columns)})", path)
    unknown = [c for c in frame.columns if c not in allowed]
    if unknown:
        raise DataError(f"unknown column '{unknown[0]}' (allowed: {', '.join(allowed)})", path)
    pressure = pressures_bar_of(frame, pcol, path)
    joint = numeric_cells(frame, "joint", path, integer=True).astype(int)
    x = numeric_cells(frame, "x_mm", path)
    y = numeric_cells(frame, "y_mm", path)
    negative = pressure < 0
    outside = (joint < 1) | (joint > n_chambers if n_chambers is not None else False)
    if (i := _first(negative | outside)) is not None:  # the first bad row, whichever its fault
        if negative[i - 1]:
            raise DataError(f"negative pressure {_in_file_unit(frame, pcol, i)}", path, i, pcol)
        top = f"1..{n_chambers}" if n_chambers is not None else ">= 1"
        raise DataError(f"joint {joint[i - 1]} out of range (must be {top})", path, i, "joint")
    trial = _labels(frame, "trial", path) if "trial" in frame.columns else None
    time_s = numeric_cells(frame, "time_s", path) if "time_s" in frame.columns else None
    keys = {"p": pressure if time_s is None else time_s, "j": joint, **({"t": trial} if trial is not None else {})}
    dup = pd.DataFrame(keys).duplicated().to_numpy()
    if dup.any():
        i = int(np.flatnonzero(dup)[0]) + 1
        within = " in one trial" if trial is not None else ""
        at = _in_file_unit(frame, pcol, i) if time_s is None else f"{time_s[i - 1]:g} s"
        message = f"duplicate marker: joint {joint[i - 1]} at {at} appears twice{within}"
        raise DataError(message, path, i, "joint")
    out = pd.DataFrame({"pressure_bar": pressure, "joint": joint, "x_mm": x, "y_mm": y})
    if trial is not None:
        out["trial"] = pd.Series(trial, dtype=str)
    if time_s is not None:  # a sweep: every frame's markers, in time order, with their branch
        out["time_s"] = time_s
        if "branch" in frame.columns:  # checked as load_angles checks it
            branch = _labels(frame, "branch", path)
            for i, b in enumerate(branch, start=1):
                if b not in BRANCH_VALUES:
                    raise DataError(f"branch {b!r} is not one of {', '.join(BRANCH_VALUES)}", path, i, "branch")
            out["branch"] = branch
        if "frame" in frame.columns:
            out["frame"] = frame["frame"].str.strip().to_numpy()
        out = out.sort_values(["time_s", "joint"], kind="stable").reset_index(drop=True)
    else:
        out = out.sort_values(["pressure_bar", "joint"], kind="stable").reset_index(drop=True)
    out.attrs["pressure_unit"] = PRESSURE_COLUMNS[pcol]
    return out


def load_images_table(path: FileLike, photographs: Mapping[str, bytes] | None = None) -> pd.DataFrame:
    """Read ``IMAGES.csv`` for ``dak measure``: ``image, pressure_bar[, trial]``, one photograph a row.

    Image paths are relative to the CSV's folder; a ``pressure_<unit>`` column may replace ``pressure_bar``. Two
    photographs at one pressure in one trial are refused. With ``photographs`` (the photographs held in memory, by
    file name: the app's uploads) each row's image is the one of that name, as a :class:`~dak.core.NamedBytes`.

    Returns
    -------
    pandas.DataFrame
        ``image`` (absolute paths, or the photographs' NamedBytes), ``pressure_bar``, ``trial`` (str, "1" when not
        given), ``row`` (1-based file row); ``attrs["has_trial"]`` says whether the file gave trials.

    Raises
    ------
    DataError
        Naming the file, row and column: a malformed cell, or a photograph not among ``photographs``.
    """
    path = as_file(path)
    frame = read_cells(path)
    if "image" not in frame.columns:
        raise DataError(f"missing column 'image' (found: {', '.join(frame.columns)})", path)
    pcol = pressure_column(frame, path)
    unknown = [c for c in frame.columns if c not in ("image", pcol, "trial")]
    if unknown:
        raise DataError(f"unknown column '{unknown[0]}' (allowed: image, {pcol}, trial)", path)
    images = _labels(frame, "image", path)
    pressure = pressures_bar_of(frame, pcol, path)
    trial = _labels(frame, "trial", path) if "trial" in frame.columns else np.full(len(frame), "1", dtype=object)
    _check_pressures(pressure, path, pd.DataFrame({"trial": trial}), pcol, frame)
    table = pd.DataFrame(
        {
            "image": _photographs(images, photographs, path),
            "pressure_bar": pressure,
            "trial": pd.Series(trial, dtype=str),
            "row": np.arange(1, len(frame) + 1),
        }
    )
    table.attrs["has_trial"] = "trial" in frame.columns
    return table


def _photographs(names, photographs: Mapping[str, bytes] | None, path: Path | NamedBytes) -> list:
    """Each row's photograph: a path beside the table, or the one of that name held in memory."""
    if photographs is None:
        folder = path.parent if isinstance(path, Path) else Path.cwd()
        return [str((folder / name).resolve()) for name in names]
    out = []
    for i, name in enumerate(names, start=1):
        key = Path(str(name)).name
        if key not in photographs:
            raise DataError(
                f"{name!r} is not among the photographs ({', '.join(sorted(photographs))})", path, i, "image"
            )
        out.append(NamedBytes(key, photographs[key]))
    return out


def angles_for_geometry(
    angles_path: FileLike, geometry: Geometry, geometry_path: FileLike | None = None
) -> pd.DataFrame:
    """Load an angles file for a geometry; a chamber count that differs from the links is the geometry's error.

    The angles file is read on its own first, so that a geometry with a link too few or too many is
    reported against the geometry file, with both counts, rather than against the angles.
    """
    angles = load_angles(angles_path)
    found = int(angles["chamber"].max())
    if found != geometry.n_chambers:
        raise DataError(
            f"'lengths_mm' has {geometry.n_chambers} link{'s' if geometry.n_chambers != 1 else ''} but "
            f"{as_file(angles_path).name} has {found} chambers (one link per chamber)",
            geometry_path,
        )
    return angles


def load_geometry(path: FileLike) -> Geometry:
    """Read a geometry JSON file (the paper's finger: :func:`dak.paper.data.geometry`).

    Parameters
    ----------
    path
        A JSON file ``{"base_mm": [x, y], "lengths_mm": [l1, ..., lN]}``.

    Returns
    -------
    Geometry

    Raises
    ------
    DataError
        On a missing file, invalid JSON, or an invalid value (see :func:`dak.core.geometry.geometry_from_dict`).
    """
    path = as_file(path)
    return geometry_from_dict(read_json(path, "geometry"), path)
