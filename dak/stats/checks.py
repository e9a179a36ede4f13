"""Checks of measured data against what the model assumes (Section 3.2)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from dak.io.inputs import angles_wide
from dak.stats.regression import powers

#: an absolute angle may fall short of the one before it by this much (deg) before the data look relative: the
#: noise of two measured angles, and a last chamber that hardly bends
RELATIVE_TOLERANCE_DEG = 1.0


def increases_with_chamber(angles: pd.DataFrame, tolerance_deg: float | None = None) -> pd.DataFrame:
    """Sanity check of Section 3.2: each absolute angle accumulates chambers 1..j, so it grows with j.

    Near rest every angle is about zero and the measured ones differ by their noise alone, so an angle may fall
    short of the one before it by ``tolerance_deg`` (:data:`RELATIVE_TOLERANCE_DEG` by default) and still count
    as growing: without it the rest pressure read False on every finger.

    Parameters
    ----------
    angles
        Long-form angles (:func:`dak.io.inputs.load_angles`).
    tolerance_deg
        How far (deg) an angle may fall short of the one before it.

    Returns
    -------
    pandas.DataFrame
        ``pressure_bar``, ``phi increases with j`` (bool) and the largest fall from one angle to the next
        (``largest_fall_deg``, 0 where none falls) per pressure of the trial means.
    """
    tolerance = RELATIVE_TOLERANCE_DEG if tolerance_deg is None else float(tolerance_deg)
    wide = angles_wide(angles)
    steps = np.diff(wide.drop(columns="pressure_bar").to_numpy(), axis=1)
    fall = np.clip(-steps, 0.0, None).max(axis=1, initial=0.0)
    return pd.DataFrame(
        {"pressure_bar": wide["pressure_bar"], "phi increases with j": fall <= tolerance, "largest_fall_deg": fall}
    )


def relative_angles_hint(angles: pd.DataFrame) -> str | None:
    """A warning when the angles look like each chamber's own bend (relative angles q_j) rather than phi_j.

    Each absolute angle phi_j sums the bends of chambers 1..j (Section 3.2, Eq. 7 read backwards), so at the
    top pressure the angles grow, in the finger's bending direction, from phi_1 to phi_N. A file of relative
    angles, which are about equal from chamber to chamber, does not: it fits, and gives a wrong shape. Returns
    the line to show, naming the first angle that falls by more than :data:`RELATIVE_TOLERANCE_DEG`, or
    ``None`` when the angles grow (or there is one chamber).
    """
    top = float(angles["pressure_bar"].max())
    at_top = angles[np.isclose(angles["pressure_bar"], top)].groupby("chamber")["phi_deg"].mean().sort_index()
    if len(at_top) < 2:
        return None
    direction = 1.0 if at_top.iloc[-1] + at_top.iloc[0] >= 0 else -1.0
    steps = np.diff(direction * at_top.to_numpy())
    falls = np.flatnonzero(steps < -RELATIVE_TOLERANCE_DEG)
    if not falls.size:
        return None
    j = int(falls[0])
    a, b = at_top.index[j], at_top.index[j + 1]
    return (
        f"at the top pressure ({top:g} bar) phi{b} ({at_top.iloc[j + 1]:.1f} deg) is below phi{a} "
        f"({at_top.iloc[j]:.1f} deg): phi_j is the absolute angle of link j, the sum of the bends of chambers 1..j "
        "(Section 3.2), so it grows from phi1 to phiN. If the file gives each chamber's own bend (relative angles "
        f"q_j), give their running sums instead (phi{b} = q1 + ... + q{b})"
    )


def repeated_rows_hint(angles: pd.DataFrame) -> str | None:
    """A warning when rows of the angles file repeat an earlier row in every column (pasted twice, say).

    Replicates are data and are fitted (several rows at one pressure of one chamber); a row that is the same as
    another in every digit is more likely a copy, and counts twice in the fit. The rows are those
    :func:`dak.io.inputs.repeated_rows` found when the file was read; the line names the first and how many.
    """
    pairs = angles.attrs.get("repeated_rows") or []
    if not pairs:
        return None
    row, earlier = pairs[0]
    more = f" ({len(pairs)} rows in all)" if len(pairs) > 1 else ""
    return (
        f"row {row} (line {row + 1}) repeats row {earlier} (line {earlier + 1}) in every column{more}: a replicate "
        "measured again differs in its last digits, a row pasted twice does not, and counts twice in the fit (a "
        "replicate that happened to read the same may stay)"
    )


#: the level of the outlier test: each row's externally studentized residual against a Bonferroni bound
OUTLIER_ALPHA = 0.05


def _where(angles: pd.DataFrame, index: int, column: str | None = None) -> str:
    """``row R (line L), column C`` of the file row behind ``angles``' row ``index``, when the loader kept it: the
    angle's column, or ``column``."""
    rows, columns = angles.attrs.get("file_rows"), angles.attrs.get("file_columns")
    if rows is None or columns is None:
        return f"chamber {angles.at[index, 'chamber']}"
    codes, names = columns
    row = int(rows[index])
    return f"row {row} (line {row + 1}), column {column or names[codes[index]]}"


def _pressure_in_file_unit(angles: pd.DataFrame, pressure_bar: float) -> str:
    from dak.io.units import UNIT_NAMES, from_bar

    unit = str(angles.attrs.get("pressure_unit", "bar"))
    return f"{from_bar(pressure_bar, unit):g} {UNIT_NAMES.get(unit, unit)}"


def outlier_hints(angles: pd.DataFrame, orders: dict[int, int] | None = None) -> list[str]:
    """One warning per row whose angle is an outlier of its chamber's fit: statsmodels' ``outlier_test`` (the
    externally studentized residual, Bonferroni-corrected over the chamber's rows) rejects it at
    :data:`OUTLIER_ALPHA`. A typed 0.54 for 0.45 makes one. The fit goes on; the line names the file's row.

    ``orders`` gives each chamber's polynomial order (2, the paper's M2, by default). A sweep's angles (a ``branch``
    column: two curves) are not tested, nor is a rest row whose angle is exactly 0 at 0 bar: that is the zero the
    angles are measured from (the paper's Table 2 writes it), not a measurement, and a quadratic that does not pass
    through it (the paper's phi1) is the curve's misfit, not a typo.
    """
    import statsmodels.api as sm

    if "branch" in angles.columns:
        return []
    lines = []
    for chamber, group in angles.groupby("chamber"):
        order = (orders or {}).get(int(chamber), 2)
        if len(group) < order + 4:  # too few rows to tell an outlier from the curve
            continue
        exog = pd.DataFrame(powers(group["pressure_bar"].to_numpy(), order), index=group.index)
        fit = sm.OLS(group["phi_deg"], exog).fit()
        test = fit.outlier_test(method="bonf", alpha=OUTLIER_ALPHA)
        for index, row in test[test["bonf(p)"] < OUTLIER_ALPHA].iterrows():
            p = float(angles.at[index, "pressure_bar"])
            if p == 0.0 and float(angles.at[index, "phi_deg"]) == 0.0:
                continue
            lines.append(
                f"{_where(angles, index)}: phi = {angles.at[index, 'phi_deg']:g} deg at "
                f"{_pressure_in_file_unit(angles, p)} is an outlier of chamber {chamber}'s order-{order} fit "
                f"(externally studentized residual {row['student_resid']:.1f}, Bonferroni p = {row['bonf(p)']:.2g}): "
                "a typed pressure or angle? It is fitted as it is"
            )
    return lines


def backwards_pressure_hints(angles: pd.DataFrame) -> list[str]:
    """One warning per row whose pressure goes back within its chamber's trial, in the file's order, where the
    trial otherwise rises: a typed pressure (0.54 for 0.45). A trial that rises and then falls (a sweep down) is
    data, and is not named."""
    rows = angles.attrs.get("file_rows")
    if rows is None or "branch" in angles.columns or "time_s" in angles.columns:
        return []
    order = pd.Series(rows, index=angles.index)
    lines = []
    for _, group in angles.assign(_row=order).groupby(["chamber", "trial"], sort=False):
        group = group.sort_values("_row")
        pressure = group["pressure_bar"].to_numpy()
        back = np.flatnonzero(np.diff(pressure) < 0) + 1  # k: the pressure at k is below the one before it
        if back.size == 0 or back.size > 2:  # none, or a trial that comes down (a sweep): data
            continue
        if any(k + 1 < len(pressure) and pressure[k + 1] < pressure[k] for k in back):  # two falls in a row
            continue
        # one value out of order between its neighbours (0.4, 0.54, 0.5): a fall back to where the trial began or
        # below (a second run from rest in the same trial, replicates) is data
        back = [k for k in back if k >= 2 and pressure[k] > pressure[k - 2]]
        for k in back:
            before, at = group.index[k - 1], group.index[k]
            column = f"pressure_{angles.attrs.get('pressure_unit', 'bar')}"
            lines.append(
                f"{_where(angles, before, column)} and {_where(angles, at, column)}: the pressure goes back from "
                f"{_pressure_in_file_unit(angles, pressure[k - 1])} to {_pressure_in_file_unit(angles, pressure[k])} "
                f"in trial {group['trial'].iloc[k]} of chamber {group['chamber'].iloc[k]}, which otherwise rises: "
                "one of them typed wrong?"
            )
    return lines


def angle_hints(angles: pd.DataFrame, orders: dict[int, int] | None = None) -> list[str]:
    """Every warning about an angles file that still fits, one line each: the file read as a locale's CSV, angles
    that look relative, repeated rows, a pressure that goes back, outliers. ``dak fit`` and ``dak report`` print
    the same lines."""
    hints = [angles.attrs.get("read_as")] + [relative_angles_hint(angles), repeated_rows_hint(angles)]
    return [h for h in hints if h] + backwards_pressure_hints(angles) + outlier_hints(angles, orders)
