"""Checks of measured data against what the model assumes (Section 3.2)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from dak.io.inputs import angles_wide


def increases_with_chamber(angles: pd.DataFrame) -> pd.DataFrame:
    """Sanity check of Section 3.2: each absolute angle accumulates chambers 1..j, so it grows with j.

    Parameters
    ----------
    angles
        Long-form angles (:func:`dak.io.inputs.load_angles`).

    Returns
    -------
    pandas.DataFrame
        ``pressure_bar`` and ``phi increases with j`` (bool) per pressure of the trial means.
    """
    wide = angles_wide(angles)
    ok = (np.diff(wide.drop(columns="pressure_bar").to_numpy(), axis=1) >= 0).all(axis=1)
    return pd.DataFrame({"pressure_bar": wide["pressure_bar"], "phi increases with j": ok})
