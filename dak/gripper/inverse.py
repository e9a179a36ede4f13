"""Inverting a monotone opening curve: which pressure gives a width (a table, a Hermite spline, its checks)."""

from __future__ import annotations

import bisect
from collections.abc import Callable

import numpy as np

from dak.core.exceptions import OpeningError

#: a target width within this of an end of the reachable range (mm) is that end. The opening at an end is computed
#: on several arithmetic paths (the table's vectorised grid, one pressure, the control loop's plain Python), which
#: agree to about 1e-13 mm but not in the last digit, and which last digit depends on the CPU's kernels; a width
#: the gripper reaches must still invert. 1e-9 mm is far above that noise and far below anything a gripper can tell.
EDGE_MM = 1e-9


def monotone_order(width: np.ndarray, grid_bar: np.ndarray, what: str) -> slice:
    """The slice that sorts ``width`` (sampled on ``grid_bar``) increasing; :class:`OpeningError` if it turns.

    A width that rises and falls over the calibrated range does not fix one pressure, so nothing inverts it.
    """
    diffs = np.diff(width)
    if not (np.all(diffs < 0) or np.all(diffs > 0)):
        turn = grid_bar[1:][np.sign(diffs) != np.sign(diffs[0])]
        near = f" (it turns near {turn[0]:.3f} bar)" if turn.size else ""
        raise OpeningError(
            f"{what} is not monotone over the calibrated range {grid_bar[0]:g}-{grid_bar[-1]:g} bar{near}, "
            "so a width does not fix one pressure"
        )
    return slice(None) if diffs[0] > 0 else slice(None, None, -1)


def check_widths(widths: np.ndarray, low_mm: float, high_mm: float, what: str, pressure_range_bar) -> None:
    """:class:`OpeningError` naming the first target width that is NaN, negative or outside ``low_mm``-``high_mm``."""
    flat = np.asarray(widths, dtype=float).ravel()
    bad = np.flatnonzero(~((flat >= low_mm) & (flat <= high_mm)))
    if bad.size == 0:
        return
    i = int(bad[0])
    value = flat[i]
    where = f" (target {i})" if flat.size > 1 else ""
    plo, phi_ = pressure_range_bar
    if np.isnan(value):
        raise OpeningError(f"target width{where} is NaN")
    if value < 0:
        raise OpeningError(f"target width{where} {value:g} mm is negative")
    from dak.core._format import distinct

    shown, low_text, high_text = distinct(value, low_mm, high_mm, digits=4)
    raise OpeningError(
        f"target width{where} {shown} mm is outside the reachable {what} "
        f"{low_text}-{high_text} mm (pressures {plo:g}-{phi_:g} bar)"
    )


class InverseTable:
    """Pressure as a function of width: :class:`scipy.interpolate.CubicHermiteSpline` on a dense table.

    ``widths`` increase strictly; ``dp_dw`` is the exact slope of the inverse at each. Calling the table
    evaluates the spline on arrays; :meth:`scalar` evaluates the same piecewise cubics (the spline's own
    coefficients) in plain Python, for one width in a control loop.
    """

    def __init__(self, widths_mm: np.ndarray, pressures_bar: np.ndarray, dp_dw: np.ndarray) -> None:
        from scipy.interpolate import CubicHermiteSpline

        self.widths_mm, self.pressures_bar, self.dp_dw = widths_mm, pressures_bar, dp_dw
        self.spline = CubicHermiteSpline(widths_mm, pressures_bar, dp_dw, extrapolate=True)
        self._x = [float(x) for x in widths_mm]
        self._c = [[float(c) for c in row] for row in self.spline.c.T]  # per interval, highest power first
        self.low_mm, self.high_mm = self._x[0], self._x[-1]

    def at_edges(self, widths_mm: np.ndarray) -> np.ndarray:
        """``widths_mm`` with each width within :data:`EDGE_MM` outside an end of the table moved onto that end."""
        w = np.asarray(widths_mm, dtype=float)
        low = (w < self.low_mm) & (w >= self.low_mm - EDGE_MM)
        high = (w > self.high_mm) & (w <= self.high_mm + EDGE_MM)
        return np.where(low, self.low_mm, np.where(high, self.high_mm, w))

    def __call__(self, widths_mm: np.ndarray) -> np.ndarray:
        """Pressures (bar) at widths inside the table (unchecked)."""
        return self.spline(widths_mm)

    def scalar(self, w: float) -> float:
        """The pressure (bar) at one width inside the table, in plain Python (unchecked)."""
        i = bisect.bisect_right(self._x, w) - 1
        i = 0 if i < 0 else (len(self._c) - 1 if i >= len(self._c) else i)
        c3, c2, c1, c0 = self._c[i]
        dx = w - self._x[i]
        return ((c3 * dx + c2) * dx + c1) * dx + c0


def monotone_inverse(width: np.ndarray, grid_bar: np.ndarray, what: str) -> Callable[[float], float]:
    """The inverse of a strictly monotone curve, by linear interpolation; NaN outside its range."""
    order = monotone_order(width, grid_bar, what)
    w, p = width[order], grid_bar[order]

    def invert(target: float) -> float:
        if not w[0] <= target <= w[-1]:
            return float("nan")
        return float(np.interp(target, w, p))

    return invert
