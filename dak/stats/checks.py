"""Checks of measured data against what the model assumes (Section 3.2)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from dak.io.inputs import angles_wide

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
