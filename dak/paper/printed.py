"""The paper's printed numbers (``data/paper_reported/``), read as text, and the precision they carry.

These are targets to compare against; no result of this package is computed from them
(the one documented exception is A0, see :func:`dak.paper.evidence.base_from_printed_estimates`).
"""

from __future__ import annotations

from decimal import Decimal

import numpy as np
import pandas as pd

from dak.core.exceptions import DataError
from dak.io.config import PAPER_REPORTED_DIR

#: tolerance on a position (mm) when comparing with Tables 4-7, which print positions to 0.01 mm
POSITION_TOLERANCE_MM = 0.02


def load_paper_reported(name: str, as_text: bool = False) -> pd.DataFrame:
    """Read one of the paper's printed tables from ``data/paper_reported/``.

    Parameters
    ----------
    name
        ``"table3"``, ``"tables4_7_estimates"``, ``"tables4_7_summary"`` or ``"claims"``.
    as_text
        Keep every cell as the text printed (``"3"`` stays ``"3"``, so its last digit is a unit),
        instead of parsing numbers.
    """
    path = PAPER_REPORTED_DIR / f"{name}.csv"
    if not path.exists():
        choices = sorted(p.stem for p in PAPER_REPORTED_DIR.glob("*.csv"))
        raise DataError(f"no such paper table; choose one of {', '.join(choices)}", path)
    return pd.read_csv(path, dtype=str) if as_text else pd.read_csv(path)


def last_digit_unit(text: str) -> float:
    """One unit of the last printed digit of a number as printed (``"0.65"`` -> 0.01, ``"3"`` -> 1)."""
    exponent = Decimal(text.strip()).as_tuple().exponent
    return float(Decimal(1).scaleb(int(exponent)))


def relative_error_tolerance(
    measured_mm: np.ndarray, position_tolerance_mm: float = POSITION_TOLERANCE_MM
) -> np.ndarray:
    """Tolerance on RE (percentage points) implied by a tolerance on the estimated position.

    ``RE = |est - meas| / |meas| * 100``, so an estimate known to within ``t`` mm fixes RE
    only to within ``100 t / |meas|``: about 0.2 percentage points at y = 10 mm.
    """
    return 100.0 * position_tolerance_mm / np.abs(np.asarray(measured_mm, dtype=float))
