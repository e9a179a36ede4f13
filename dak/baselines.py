"""Baseline shape models that the paper argues against (Section 2, Section 4.3).

Each is fitted on the Table 2 angle data only, never on the validation positions:

* **E-B constant curvature** (Eq. 2-3, Alici et al.): tip angle ``theta(P) = C P^2 + D P``
  (no intercept), the finger a circular arc of length ``L = l1 + ... + lN`` that starts at
  A0 tangent to the x axis.
* **Linear constant curvature** (Eq. 1, Majidi et al.): the same arc with ``theta = D P``.
* **Variable curvature (Euler spiral)**: curvature linear in arc length,
  ``kappa(s, P) = a(P) + b(P) s`` with ``a``, ``b`` polynomials in P without constant term,
  so the tangent angle is ``theta(s, P) = a(P) s + b(P) s^2 / 2``; fitted to all N angles at
  once, link j's measured orientation taken as the tangent angle at the link's middle.

Joints of the arc models are the points of the curve at arc lengths ``s_i = l1 + ... + li``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from statsmodels.regression.linear_model import OLS

from dak.core import kernel
from dak.core.geometry import Geometry
from dak.core.model import DAKModel
from dak.stats.metrics import joint_error_summary, validation_summary, validation_table
from dak.stats.regression import MODEL_ORDERS, fit_curves

#: Gauss-Legendre nodes per link for integrating the Euler spiral
_QUAD_NODES = 16


def arc_points(
    theta_deg: ArrayLike, total_length_mm: float, s_mm: ArrayLike, base_mm: ArrayLike = (0.0, 0.0)
) -> np.ndarray:
    """Points of a constant-curvature arc (Eq. 3) at arc lengths ``s``.

    The arc starts at ``base`` tangent to the x axis, bends towards +y and turns through
    ``theta`` over ``total_length``: curvature ``k = theta / L`` and
    ``x(s) = sin(k s) / k``, ``y(s) = (1 - cos(k s)) / k``. At ``s = L`` this is Eq. 3,
    ``B_x = R sin(theta)``, ``B_y = R (1 - cos(theta))`` with ``R = L / theta``.

    Parameters
    ----------
    theta_deg
        Bending angle(s) at the tip, shape ``(...)``.
    total_length_mm
        Arc length L.
    s_mm
        Arc lengths of the points wanted, shape ``(M,)``.

    Returns
    -------
    numpy.ndarray
        Shape ``(..., M, 2)``.
    """
    theta = np.deg2rad(np.asarray(theta_deg, dtype=float))[..., None]
    s = np.asarray(s_mm, dtype=float)
    ks = theta * s / total_length_mm
    # sin(ks)/k and (1 - cos(ks))/k, written to stay exact as k -> 0
    small = np.abs(ks) < 1e-6
    safe = np.where(small, 1.0, ks)
    x = np.where(small, s * (1 - ks**2 / 6), s * np.sin(safe) / safe)
    y = np.where(small, s * ks / 2, s * (1 - np.cos(safe)) / safe)
    return np.stack([x, y], axis=-1) + np.asarray(base_mm, dtype=float)


@dataclass(frozen=True)
class ArcModel:
    """A constant-curvature baseline: tip angle polynomial without intercept, and an arc.

    Attributes
    ----------
    name
        ``"eb_cc"`` (Eq. 2) or ``"linear_cc"`` (Eq. 1).
    coefficients
        ``(D, C)`` for ``theta = D P + C P^2`` (C absent for the linear model), deg/bar^k.
    geometry
        Link lengths (for ``L`` and the joints' arc lengths) and A0.
    fit
        statsmodels results of the tip-angle regression.
    """

    name: str
    coefficients: tuple[float, ...]
    geometry: Geometry
    fit: object

    @property
    def n_params(self) -> int:
        """Number of fitted parameters."""
        return len(self.coefficients)

    def tip_angle(self, pressure_bar: ArrayLike) -> np.ndarray:
        """theta(P) in degrees (Eq. 2, or Eq. 1's linear law): a polynomial without intercept."""
        return _no_intercept(self.coefficients, pressure_bar)

    def angles(self, pressure_bar: ArrayLike) -> np.ndarray:
        """Orientation of the chord of each link, ``(..., N)``: the tangent angle at its middle."""
        s = _link_midpoints(self.geometry)
        return self.tip_angle(pressure_bar)[..., None] * s / self.geometry.total_length_mm

    def shape(self, pressure_bar: ArrayLike) -> np.ndarray:
        """Joints A0..AN on the arc, shape ``(..., N + 1, 2)``."""
        s = np.r_[0.0, np.cumsum(self.geometry.lengths_array())]
        return arc_points(self.tip_angle(pressure_bar), self.geometry.total_length_mm, s, self.geometry.base_mm)


def _no_intercept(coefficients: tuple[float, ...], p: ArrayLike) -> np.ndarray:
    """``sum_k c_k P**k`` for k = 1..K: the kernel's polynomial (Eq. 4/5 form) with ``b0 = 0``."""
    coef = np.array([[0.0, *coefficients]])
    return kernel.polyval(coef, np.asarray(p, dtype=float))[..., 0]


def _tip_rows(angles: pd.DataFrame) -> pd.DataFrame:
    tip = int(angles["chamber"].max())
    return angles[angles["chamber"] == tip]


def fit_constant_curvature(angles: pd.DataFrame, geometry: Geometry, quadratic: bool = True) -> ArcModel:
    """Fit Eq. 2 (``quadratic=True``, E-B) or Eq. 1 (linear) to the tip angle by least squares.

    Parameters
    ----------
    angles
        Long angle table; only the last chamber's angle (the tip, phi_N) is used.
    geometry
        Mechanism geometry (the arc's length is the sum of the link lengths).
    quadratic
        ``theta = C P^2 + D P`` if True, ``theta = D P`` if False; no intercept in either.
    """
    tip = _tip_rows(angles)
    p = tip["pressure_bar"].to_numpy()
    X = pd.DataFrame({"D": p, "C": p**2}) if quadratic else pd.DataFrame({"D": p})
    result = OLS(tip["phi_deg"].to_numpy(), X).fit()
    return ArcModel("eb_cc" if quadratic else "linear_cc", tuple(float(v) for v in result.params), geometry, result)


def _link_midpoints(geometry: Geometry) -> np.ndarray:
    ends = np.cumsum(geometry.lengths_array())
    return ends - geometry.lengths_array() / 2


@dataclass(frozen=True)
class EulerSpiralModel:
    """Variable-curvature baseline: ``kappa(s, P) = a(P) + b(P) s``.

    ``a(P) = sum_k a_k P^k`` and ``b(P) = sum_k b_k P^k`` for k = 1..order, so the tangent
    angle ``theta(s, P) = a(P) s + b(P) s^2 / 2`` is linear in the 2 * order parameters.
    """

    a: tuple[float, ...]
    b: tuple[float, ...]
    geometry: Geometry
    fit: object

    @property
    def n_params(self) -> int:
        """Number of fitted parameters."""
        return len(self.a) + len(self.b)

    def _ab(self, p: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        return _no_intercept(self.a, p), _no_intercept(self.b, p)

    def tangent_angle(self, pressure_bar: ArrayLike, s_mm: ArrayLike) -> np.ndarray:
        """theta(s, P) in degrees, shape ``(..., M)`` for pressures ``(...)`` and ``M`` arc lengths."""
        a, b = self._ab(pressure_bar)
        s = np.asarray(s_mm, dtype=float)
        return a[..., None] * s + b[..., None] * s**2 / 2

    def angles(self, pressure_bar: ArrayLike) -> np.ndarray:
        """Tangent angle at each link's middle, ``(..., N)``: the model's phi_j."""
        return self.tangent_angle(pressure_bar, _link_midpoints(self.geometry))

    def shape(self, pressure_bar: ArrayLike) -> np.ndarray:
        """Joints A0..AN: the curve integrated (Gauss-Legendre) up to each ``s_i``."""
        lengths = self.geometry.lengths_array()
        starts = np.r_[0.0, np.cumsum(lengths)[:-1]]
        nodes, weights = np.polynomial.legendre.leggauss(_QUAD_NODES)
        s = starts[:, None] + (nodes + 1)[None, :] / 2 * lengths[:, None]  # (N, Q)
        theta = np.deg2rad(self.tangent_angle(pressure_bar, s.ravel())).reshape(np.shape(pressure_bar) + s.shape)
        w = weights[None, :] * lengths[:, None] / 2
        steps = np.stack([(np.cos(theta) * w).sum(-1), (np.sin(theta) * w).sum(-1)], axis=-1)
        return kernel.place(steps, self.geometry.base_mm)


def fit_euler_spiral(angles: pd.DataFrame, geometry: Geometry, order: int = 2) -> EulerSpiralModel:
    """Fit the Euler-spiral baseline to all angles at once: one statsmodels OLS of phi on ``s P^k`` and ``s^2 P^k / 2``.

    Parameters
    ----------
    angles
        Long angle table (every chamber, every pressure).
    geometry
        Gives each link's mid arc length ``s_j``.
    order
        Degree of ``a(P)`` and ``b(P)`` (no constant term): ``2 * order`` parameters.
    """
    s_mid = _link_midpoints(geometry)
    s = s_mid[angles["chamber"].to_numpy() - 1]
    p = angles["pressure_bar"].to_numpy()
    columns = {}
    for k in range(1, order + 1):
        columns[f"a{k}"] = s * p**k
    for k in range(1, order + 1):
        columns[f"b{k}"] = s**2 / 2 * p**k
    result = OLS(angles["phi_deg"].to_numpy(), pd.DataFrame(columns)).fit()
    params = result.params
    return EulerSpiralModel(
        tuple(float(params[f"a{k}"]) for k in range(1, order + 1)),
        tuple(float(params[f"b{k}"]) for k in range(1, order + 1)),
        geometry,
        result,
    )


# -- comparison on the same work ------------------------------------------------------------
MODEL_NAMES = ("eb_cc", "linear_cc", "euler_spiral", "dak_m1", "dak_m2")
#: How figures and the report's index name each model.
MODEL_LABELS = {
    "eb_cc": "E-B constant curvature (Eq. 2)",
    "linear_cc": "linear constant curvature (Eq. 1)",
    "euler_spiral": "Euler spiral (variable curvature)",
    "dak_m1": "DAK, M1",
    "dak_m2": "DAK, M2",
}


def fit_all(
    angles: pd.DataFrame, geometry: Geometry, dak_models: dict[str, DAKModel] | None = None
) -> dict[str, object]:
    """Every model of the comparison, each fitted on the angle data only.

    Parameters
    ----------
    dak_models
        The DAK models already fitted on ``angles`` (``{"M1": ..., "M2": ...}``); fitted here if None.

    Returns
    -------
    dict
        ``{"eb_cc", "linear_cc", "euler_spiral", "dak_m1", "dak_m2"}`` to fitted models, each with
        ``angles(pressure_bar)`` and ``shape(pressure_bar)``.
    """
    if dak_models is None:
        dak_models = {name: fit_curves(angles, geometry, order) for name, order in MODEL_ORDERS.items()}
    return {
        "eb_cc": fit_constant_curvature(angles, geometry, quadratic=True),
        "linear_cc": fit_constant_curvature(angles, geometry, quadratic=False),
        "euler_spiral": fit_euler_spiral(angles, geometry),
        **{f"dak_{name.lower()}": model for name, model in dak_models.items()},
    }


def n_params(model: object) -> int:
    """Number of fitted parameters of a model of :func:`fit_all`."""
    if hasattr(model, "n_params"):
        return int(model.n_params)
    return int(sum(o + 1 for o in model.orders))  # DAKModel: one polynomial per angle


def compare_on_validation(models: dict[str, object], validation: pd.DataFrame) -> pd.DataFrame:
    """Tables 4-7's metrics and Euclidean joint errors for every model at every validation pressure.

    Returns
    -------
    pandas.DataFrame
        ``model, pressure_bar, MRE_x, MRE_y, MAE_x, MAE_y, mean_euclid_mm, max_euclid_mm,
        tip_error_mm, n_params``.
    """
    frames = []
    for name, model in models.items():
        table = validation_table(model, validation)
        summary = validation_summary(table).merge(joint_error_summary(table), on="pressure_bar")
        summary.insert(0, "model", name)
        summary["n_params"] = n_params(model)
        frames.append(summary)
    return pd.concat(frames, ignore_index=True)


def compare_on_angles(models: dict[str, object], angles: pd.DataFrame) -> pd.DataFrame:
    """Each model's error in phi_j on the angle data it was fitted on.

    Returns
    -------
    pandas.DataFrame
        ``model, angle, rmse_deg, max_abs_deg``.
    """
    rows = []
    for name, model in models.items():
        for j, sub in angles.groupby("chamber", sort=True):
            predicted = model.angles(sub["pressure_bar"].to_numpy())[..., j - 1]
            err = predicted - sub["phi_deg"].to_numpy()
            rows.append(
                {
                    "model": name,
                    "angle": f"phi{j}",
                    "rmse_deg": float(np.sqrt(np.mean(err**2))),
                    "max_abs_deg": float(np.max(np.abs(err))),
                }
            )
    return pd.DataFrame(rows)


def overall_comparison(comparison: pd.DataFrame) -> pd.DataFrame:
    """Each model's errors of :func:`compare_on_validation`, averaged over the pressures, best first.

    The verdict of Section 4.3, one row per model: ``n_params, mean_euclid_mm, worst_joint_mm,
    mean_tip_error_mm, MRE_x, MRE_y, MAE_x, MAE_y``, sorted by ``mean_euclid_mm``.
    """
    return (
        comparison.groupby("model", sort=False)
        .agg(
            n_params=("n_params", "first"),
            mean_euclid_mm=("mean_euclid_mm", "mean"),
            worst_joint_mm=("max_euclid_mm", "max"),
            mean_tip_error_mm=("tip_error_mm", "mean"),
            MRE_x=("MRE_x", "mean"),
            MRE_y=("MRE_y", "mean"),
            MAE_x=("MAE_x", "mean"),
            MAE_y=("MAE_y", "mean"),
        )
        .sort_values("mean_euclid_mm")
    )


def comparison_lines(
    comparison: pd.DataFrame, overall: pd.DataFrame, pressure_text: Callable[[float], str] = "{:g} bar".format
) -> list[str]:
    """What notebook 06 says of :func:`compare_on_validation` and :func:`overall_comparison`: each model's errors,
    the best model at each pressure (``pressure_text`` writes it, in the report's unit), and how many times DAK
    M2's mean joint error the E-B arc's is."""
    lines = [
        f"{name:13s} {int(row.n_params):2d} parameters: mean joint error {row.mean_euclid_mm:5.2f} mm, "
        f"worst joint {row.worst_joint_mm:5.2f} mm, mean tip error {row.mean_tip_error_mm:5.2f} mm"
        for name, row in overall.iterrows()
    ]
    lines += ["", "best model at each pressure (mean joint error):"]
    per_p = comparison.pivot(index="pressure_bar", columns="model", values="mean_euclid_mm")
    lines += [
        f"  {pressure_text(p)}: {row.idxmin()} ({row.min():.2f} mm); DAK M2 {row['dak_m2']:.2f} mm, E-B arc {row['eb_cc']:.2f} mm"
        for p, row in per_p.iterrows()
    ]
    ratio = overall.loc["eb_cc", "mean_euclid_mm"] / overall.loc["dak_m2", "mean_euclid_mm"]
    return [*lines, "", f"the E-B arc's mean joint error is {ratio:.1f} times DAK M2's"]
