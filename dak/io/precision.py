"""The precision every table is written at: per quantity, from the unit at the end of a column's name.

A float computed from the same inputs differs in its last digits from one CPU to another: OpenBLAS picks its
kernels by CPU and numpy its SIMD paths, so sums are taken in other orders. Written with 17 significant digits,
that noise reaches every file. Written at the precision the quantity carries, it rarely does:

======================  ============  =======================================================================
column name ends in     written to    why this much
======================  ============  =======================================================================
``_mm``                 1e-9 mm       positions and errors; the finest claim is a few µm (1e-3 mm)
``_deg``                1e-9 deg      angles; the finest claim is 0.01 deg
``_rad``                1e-11 rad     the same angles in radians
``_bar``                1e-12 bar     pressures; a psi or kPa value converted to bar keeps 12 decimals
``_kpa``, ``_psi``      1e-9          the same pressures in the user's unit
``_px``                 1e-6 px       image positions; a detector is good to about 0.01 px
``_s``                  1e-9 s        times in a video (a frame lasts 0.03 s)
anything else           12 sig. dig.  statistics (S, R², F, p-values), counts and ratios
======================  ============  =======================================================================

A value is rounded once, correctly (Python's ``round`` and ``format``), and minus zero is written as zero, so
that a value of -1e-15 on one machine and 1e-15 on another give the same text. Integer and text columns are
written as they are. Results that depend on the CPU beyond these digits (image measurement, iterative
optimisers) are compared across machines by :mod:`dak.report.record`, within stated tolerances, not by bytes.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

#: decimals written for a column whose name ends in the unit (case-insensitive)
DECIMALS: dict[str, int] = {"_mm": 9, "_deg": 9, "_rad": 11, "_bar": 12, "_kpa": 9, "_psi": 9, "_px": 6, "_s": 9}
#: significant digits written for any other float column
SIGNIFICANT = 12


def unit_suffix(name: object) -> str | None:
    """The unit ending a column's name, as a key of :data:`DECIMALS` (``"x_mm"``: ``"_mm"``), or ``None``."""
    lower = str(name).lower()
    return next((suffix for suffix in DECIMALS if lower.endswith(suffix)), None)


def column_decimals(name: object) -> int | None:
    """The decimals a column named ``name`` is written with, or ``None`` for :data:`SIGNIFICANT` digits."""
    return DECIMALS.get(unit_suffix(name))


def round_decimals(values: np.ndarray, decimals: int) -> np.ndarray:
    """``values`` rounded to ``decimals`` places, each correctly (``round``), minus zero made zero; NaN kept."""
    return np.array([round(v, decimals) + 0.0 if math.isfinite(v) else v for v in map(float, values)], dtype=float)


def round_significant(values: np.ndarray, digits: int = SIGNIFICANT) -> np.ndarray:
    """``values`` rounded to ``digits`` significant digits, each correctly (``format``), minus zero made zero."""
    return np.array([float(f"{v:.{digits}g}") + 0.0 if math.isfinite(v) else v for v in map(float, values)])


def written_precision(frame: pd.DataFrame) -> pd.DataFrame:
    """A copy of ``frame`` whose float columns are rounded as every table of dak is written (see the module)."""
    out = frame.copy()
    for name in out.columns:
        column = out[name]
        if column.dtype.kind != "f":
            continue
        decimals = column_decimals(name)
        values = column.to_numpy(dtype=float)
        rounded = round_significant(values) if decimals is None else round_decimals(values, decimals)
        out[name] = rounded.astype(column.dtype, copy=False)
    return out
