"""The DAK model: polynomial approximation functions (Eq. 4/5) plus the mechanism (Eq. 6/7).

Numpy only at import time (pandas is imported lazily for the coefficient
table), so a model can be evaluated inside a control loop. The formulas live in
``dak.core.kernel``; this class validates pressures and holds the fit.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from dak.core.exceptions import ExtrapolationWarning, UsageError
from dak.core.geometry import Geometry
from dak.core.kernel import Kernel, relative


class DAKModel:
    """Data-driven approximation kinematic model of one planar bending actuator.

    Parameters
    ----------
    coefficients
        Array ``(N, K + 1)``: row j holds ``b_0j, b_1j, ..., b_Kj`` of
        ``phi_j(P) = sum_k b_kj P**k`` (Eq. 4 for K = 1, Eq. 5 for K = 2), in degrees
        and bar. Angles fitted with a lower order have trailing zeros.
    geometry
        Link lengths and base point of the equivalent mechanism.
    pressure_range_bar
        ``(low, high)``: the calibrated range, i.e. the pressures the fit saw.
    orders
        Polynomial order of each angle (defaults to K for all).
    statistics
        Optional per-angle fit statistics (``adj_r2``, ``S``, ...), kept for reports.
    fits
        Optional statsmodels results, one per angle (not needed to evaluate the model). A model
        from :func:`dak.fit` carries them, so tables, intervals and figures never refit; a model
        loaded from a file has none.
    branch
        The branch these curves describe (``"inflate"`` or ``"deflate"``) when the model was fitted on a
        sweep's frames with a ``branch`` column; ``None`` for a model with one curve per angle.

    Notes
    -----
    A model with two branches (hysteresis) is made by :meth:`with_branches`: it evaluates its default
    branch (the inflation's) unless a call asks for another with ``branch=``.
    """

    def __init__(
        self,
        coefficients: ArrayLike,
        geometry: Geometry,
        pressure_range_bar: tuple[float, float],
        orders: Sequence[int] | None = None,
        statistics: list[dict[str, Any]] | None = None,
        fits: list[Any] | None = None,
        branch: str | None = None,
    ) -> None:
        coef = np.array(coefficients, dtype=float, ndmin=2)
        if coef.shape[0] != geometry.n_chambers:
            raise UsageError(f"{coef.shape[0]} angle polynomials but {geometry.n_chambers} links in the geometry")
        coef.setflags(write=False)
        self._coef = coef
        self.geometry = geometry
        low, high = (float(v) for v in pressure_range_bar)
        if not low <= high:
            raise UsageError(f"invalid pressure range {pressure_range_bar}")
        self.pressure_range_bar = (low, high)
        self.orders = tuple(int(o) for o in orders) if orders is not None else (coef.shape[1] - 1,) * coef.shape[0]
        self.statistics = statistics
        self.fits = fits
        self.kernel = Kernel(coef, geometry.lengths_array(), geometry.base_mm)
        self._shape_scalar_path = self.kernel.shape_scalar
        self.branch = branch
        self._branches: dict[str, DAKModel] = {branch: self} if branch is not None else {}

    @classmethod
    def with_branches(cls, branches: Mapping[str, DAKModel], default: str = "inflate") -> DAKModel:
        """One model holding a curve set per branch: ``branches["inflate"]``, ``branches["deflate"]``.

        Parameters
        ----------
        branches
            Branch name to the model fitted on that branch's frames (same geometry).
        default
            The branch used when a call names none: the inflation's, as a controller that only inflates
            expects, and as the model file says.

        Returns
        -------
        DAKModel
            The default branch's model, which also evaluates the others (``shape(p, branch="deflate")``).
        """
        if default not in branches:
            raise UsageError(f"the default branch {default!r} is not among the branches ({', '.join(branches)})")
        named = {}
        for name, model in branches.items():
            if model.geometry != branches[default].geometry:
                raise UsageError(f"branch {name!r} has another geometry than branch {default!r}")
            named[name] = cls(
                model.coefficient_array, model.geometry, model.pressure_range_bar, model.orders, model.statistics,
                model.fits, branch=name,
            )  # fmt: skip
        first = named[default]
        first._branches = {default: first, **{k: v for k, v in named.items() if k != default}}
        for model in named.values():
            model._branches = first._branches
        return first

    @property
    def branches(self) -> tuple[str, ...]:
        """The branches the model holds, its default first (``()`` for a model with one curve per angle)."""
        return tuple(self._branches)

    def branch_model(self, branch: str | None) -> DAKModel:
        """The model of one branch (``None``: this one).

        Raises
        ------
        UsageError
            For a branch the model does not hold, naming the ones it does.
        """
        if branch is None or branch == self.branch:
            return self
        if branch not in self._branches:
            if not self._branches:
                raise UsageError(
                    f"this model has one curve per angle, no branch {branch!r}: it was fitted without a branch "
                    "column (dak measure on a video writes one)"
                )
            raise UsageError(f"this model has no branch {branch!r} (it has {', '.join(self._branches)})")
        return self._branches[branch]

    # -- description -------------------------------------------------------------
    @property
    def n_chambers(self) -> int:
        """Number of chambers / links N."""
        return self._coef.shape[0]

    @property
    def coefficient_array(self) -> np.ndarray:
        """Read-only ``(N, K + 1)`` array of polynomial coefficients (increasing powers)."""
        return self._coef

    @property
    def coefficients(self):  # -> pandas.DataFrame
        """Coefficient table: one row per angle with ``b0 .. bK``, the order and fit statistics."""
        import pandas as pd

        rows = []
        for j in range(self.n_chambers):
            row: dict[str, Any] = {"angle": f"phi{j + 1}", "order": self.orders[j]}
            row.update({f"b{k}": self._coef[j, k] for k in range(self._coef.shape[1])})
            if self.statistics is not None:
                row.update(self.statistics[j])
            rows.append(row)
        return pd.DataFrame(rows)

    def __repr__(self) -> str:
        low, high = self.pressure_range_bar
        extra = f", branches={self.branches}" if self.branches else ""
        return (
            f"DAKModel(n_chambers={self.n_chambers}, orders={self.orders}, pressure_range_bar=({low:g}, {high:g})"
            f"{extra})"
        )

    def pressure_grid(
        self, n: int, decimals: int | None = 10, interior: bool = False, unit_per_bar: float = 1.0
    ) -> np.ndarray:
        """``n`` evenly spaced pressures (bar) across the calibrated range, for tables and figures.

        Rounded to ``decimals`` places (``None``: not rounded) so that a table reads 0.1 rather than
        0.10000000000000002, then clipped to the range: rounding never lifts a pressure past its top (15 psi is
        1.0342135939752541 bar, which rounds up). The places are those of the unit the table shows,
        ``unit_per_bar`` of it to a bar (100 for kPa: 7.08 kPa, where rounding in bar gave 0.0708 bar = 7.08 kPa
        at 4 places and 7 kPa at 2). With ``interior`` the two ends are left out (``n`` points strictly inside).
        """
        low, high = self.pressure_range_bar
        grid = np.linspace(low, high, n + 2 if interior else n)
        grid = grid[1:-1] if interior else grid
        if decimals is not None:
            grid = np.round(grid * unit_per_bar, decimals) / unit_per_bar
        return np.clip(grid, low, high)

    # -- evaluation ------------------------------------------------------------------
    def check_pressure(self, pressure_bar: ArrayLike, extrapolate: bool = True) -> np.ndarray:
        """Validate pressures: NaN raises; outside the calibrated range warns, or raises if ``extrapolate=False``."""
        pressure = np.asarray(pressure_bar, dtype=float)
        if np.isnan(pressure).any():
            raise UsageError("pressure_bar is NaN")
        low, high = self.pressure_range_bar
        outside = (pressure < low) | (pressure > high)
        if outside.any():
            from dak.core._format import distinct, users_stacklevel

            worst, low_text, high_text = distinct(pressure[outside].flat[0], low, high)
            message = (
                f"pressure {worst} bar is outside the calibrated range "
                f"{low_text}-{high_text} bar; the polynomial is extrapolated"
            )
            if not extrapolate:
                raise UsageError(message.replace("; the polynomial is extrapolated", ""))
            warnings.warn(message, ExtrapolationWarning, stacklevel=users_stacklevel())
        return pressure

    def angles(self, pressure_bar: ArrayLike, extrapolate: bool = True, branch: str | None = None) -> np.ndarray:
        """Eq. 4/5: absolute angles phi_1 .. phi_N in degrees, shape ``(..., N)``.

        Parameters
        ----------
        pressure_bar
            Pressure(s) in bar, a float or an array of any shape.
        extrapolate
            If False, a pressure outside the calibrated range raises :class:`~dak.core.exceptions.UsageError` (a ``ValueError``);
            if True (default) it is evaluated with an :class:`ExtrapolationWarning`.
        branch
            ``"inflate"`` or ``"deflate"`` for a model with two branches (:meth:`with_branches`);
            ``None`` (default) is the model's default branch, the inflation's.
        """
        if branch is not None:
            return self.branch_model(branch).angles(pressure_bar, extrapolate)
        return self.kernel.angles(self.check_pressure(pressure_bar, extrapolate))

    def relative_angles(
        self, pressure_bar: ArrayLike, extrapolate: bool = True, branch: str | None = None
    ) -> np.ndarray:
        """Eq. 7: relative angles q_1 .. q_N (degrees), shape ``(..., N)``, on ``branch`` as :meth:`angles`."""
        return relative(self.angles(pressure_bar, extrapolate, branch))

    def shape(self, pressure_bar: ArrayLike, extrapolate: bool = True, branch: str | None = None) -> np.ndarray:
        """Eq. 6: joint positions A0 .. AN in mm, shape ``(..., N + 1, 2)``, on ``branch`` as :meth:`angles`.

        A single Python or numpy float takes a scalar path written for control loops
        (``math.cos``/``math.sin``, no temporary arrays); arrays are evaluated link by link
        on contiguous pressure vectors. Both compute the same formula; the scalar path may
        differ from the array path in the last bit, as ``math.cos`` and ``numpy.cos`` may.
        """
        if branch is not None:
            return self.branch_model(branch).shape(pressure_bar, extrapolate)
        if isinstance(pressure_bar, float):
            low, high = self.pressure_range_bar
            if not low <= pressure_bar <= high:
                self.check_pressure(pressure_bar, extrapolate)  # raises on NaN, warns or raises outside the range
            return self._shape_scalar_path(pressure_bar)
        return self.kernel.shape_array(self.check_pressure(pressure_bar, extrapolate))
