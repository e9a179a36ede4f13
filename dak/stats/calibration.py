"""A shape-level error model that covers the measured markers, checked out of sample.

The angle fits' uncertainty carried through Eq. 6 (:func:`~dak.stats.uncertainty.delta_method`)
explains a small part of the validation error (notebook 05). What it cannot see (the markers'
placement on the strain-limiting layer, the image measurement with its per-image scale factor,
the gap between the rigid links and the real finger) is modelled here by one term:

    Cov(A_i | P) = J Cov(phi | P) J^T  +  tau^2 I,

an isotropic error of variance ``tau^2`` (mm^2) per coordinate, the same at every joint and pressure.
``tau^2`` is estimated by maximum likelihood from marker residuals, with the angle-fit covariance of
each marker taken as known. One parameter, because there are 28 markers, and because the residuals
of Tables 4-7 show no structure that more parameters would buy out of sample: their size does not
start from zero at the base (the first marker is already off by more than half as much as the tip),
the along- and across-finger components are of one size, and forms with a variance growing with arc
length or different along and across the finger cover no better under leave-one-pressure-out
(:func:`compare_error_forms`; notebook 05 shows the comparison). The residuals are correlated within a pressure (one image,
one scale factor), so 28 markers are closer to four independent samples than to 28: coverage
figures carry that caveat.

Regions are the ellipses ``(x - m)^T C^-1 (x - m) <= chi2_2(confidence)``; their size is reported as the
radius of the circle of equal area, ``sqrt(chi2_2(confidence) sqrt(det C))``, so that coverage cannot be
bought with large regions unnoticed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy import optimize, stats

from dak.core import kernel
from dak.core.exceptions import UsageError
from dak.core.model import DAKModel
from dak.stats.levels import alpha_of
from dak.stats.regression import fit_polynomial
from dak.stats.uncertainty import delta_method, inside_ellipse

CONFIDENCES = (0.5, 0.8, 0.9, 0.95)

#: the error forms compared, with their number of parameters; "isotropic" is the one the package uses
FORMS = {"isotropic": 1, "arc_length": 1, "anisotropic": 2}


@dataclass(frozen=True)
class ShapeErrorTerm:
    """The error term of the calibrated shape model, added to every joint's angle-fit covariance.

    Attributes
    ----------
    form
        ``"isotropic"``: ``tau^2 I``; ``"arc_length"``: ``tau^2 (s_i / L) I``, growing along the finger;
        ``"anisotropic"``: ``tau_t^2 t t^T + tau_n^2 n n^T``, along (t) and across (n) link i.
    variances_mm2
        ``(tau^2,)`` or ``(tau_t^2, tau_n^2)`` (mm^2).
    n_markers
        Markers it was estimated from.
    """

    form: str
    variances_mm2: tuple[float, ...]
    n_markers: int

    @property
    def variance_mm2(self) -> float:
        """The mean variance per coordinate over the two directions (mm^2), at the tip for ``arc_length``."""
        return float(np.mean(self.variances_mm2))

    @property
    def sd_mm(self) -> float:
        """``sqrt(variance_mm2)`` (mm)."""
        return float(np.sqrt(self.variance_mm2))

    def covariance(self, s_over_length: np.ndarray, phi_rad: np.ndarray) -> np.ndarray:
        """The error covariances ``(n, 2, 2)`` at joints at relative arc lengths ``s / L`` with link angles ``phi``."""
        return _error_covariance(self.form, np.asarray(self.variances_mm2), s_over_length, phi_rad)


def _error_covariance(form: str, variances: np.ndarray, s_over_length: np.ndarray, phi_rad: np.ndarray) -> np.ndarray:
    n = len(s_over_length)
    if form == "isotropic":
        return np.broadcast_to(variances[0] * np.eye(2), (n, 2, 2))
    if form == "arc_length":
        return variances[0] * s_over_length[:, None, None] * np.eye(2)
    if form == "anisotropic":
        t = np.stack([np.cos(phi_rad), np.sin(phi_rad)], axis=-1)
        normal = np.stack([-t[:, 1], t[:, 0]], axis=-1)
        return variances[0] * np.einsum("ia,ib->iab", t, t) + variances[1] * np.einsum("ia,ib->iab", normal, normal)
    raise UsageError(f"form must be one of {', '.join(FORMS)}, not {form!r}")


def _joint_frame(model: DAKModel, p: float) -> tuple[np.ndarray, np.ndarray]:
    """Relative arc length ``s_i / L`` and link angle (rad) of every joint A1..AN at pressure ``p``."""
    s = np.cumsum(model.kernel.lengths) / model.geometry.total_length_mm
    return s, np.deg2rad(model.angles(float(p)))


@dataclass(frozen=True)
class ShapeRegion:
    """Each joint's predictive mean, covariance and ``confidence`` region at one pressure.

    Attributes
    ----------
    pressure_bar, confidence
        Where and at which probability.
    mean_mm
        Joints A1..AN, ``(N, 2)``.
    cov_mm2
        Their 2x2 covariances, ``(N, 2, 2)``.
    """

    pressure_bar: float
    confidence: float
    mean_mm: np.ndarray
    cov_mm2: np.ndarray

    @property
    def threshold(self) -> float:
        """``chi2_2(confidence)``: the squared Mahalanobis radius of the region."""
        return float(stats.chi2.ppf(self.confidence, 2))

    @property
    def radius_mm(self) -> np.ndarray:
        """Per joint, the radius of the circle with the area of the region (0 for a degenerate region)."""
        det = np.clip(np.linalg.det(self.cov_mm2), 0, None)
        return np.sqrt(self.threshold * np.sqrt(det))

    def contains(self, points_mm: ArrayLike, joints: ArrayLike) -> np.ndarray:
        """Whether each point lies in the region of its joint (1-based joint numbers)."""
        index = np.asarray(joints, dtype=int) - 1
        return inside_ellipse(points_mm, self.mean_mm[index], self.cov_mm2[index], self.threshold)


def _residual_rows(model: DAKModel, validation: pd.DataFrame):
    """Per marker: residual from the model's mean (mm), angle-fit covariance, ``s / L`` and link angle of its joint."""
    residuals, covariances, s_rel, phi = [], [], [], []
    for p, group in validation.groupby("pressure_bar", sort=True):
        mean, cov = delta_method(model, float(p))
        s, angles = _joint_frame(model, float(p))
        index = group["joint"].to_numpy() - 1
        residuals.append(group[["x_mm", "y_mm"]].to_numpy() - mean[index])
        covariances.append(cov[index])
        s_rel.append(s[index])
        phi.append(angles[index])
    return tuple(np.concatenate(parts) for parts in (residuals, covariances, s_rel, phi))


def fit_shape_error(model: DAKModel, validation: pd.DataFrame, form: str = "isotropic") -> ShapeErrorTerm:
    """Maximum-likelihood error term of ``Cov(A_i) = J Cov(phi) J^T + E_i`` from measured markers.

    Parameters
    ----------
    model
        A fitted model (it carries its statsmodels fits, for the angle-fit covariance).
    validation
        Markers ``pressure_bar, joint, x_mm, y_mm``.
    form
        The form of ``E_i`` (:data:`FORMS`): ``"isotropic"`` (the default, one parameter),
        ``"arc_length"`` or ``"anisotropic"``.
    """
    if form not in FORMS:
        raise UsageError(f"form must be one of {', '.join(FORMS)}, not {form!r}")
    r, C, s_rel, phi = _residual_rows(model, validation)

    def nll(log_variances: np.ndarray) -> float:
        S = C + _error_covariance(form, np.exp(np.atleast_1d(log_variances)), s_rel, phi)
        _, logdet = np.linalg.slogdet(S)
        return float(0.5 * (np.einsum("ia,ia->", r, np.linalg.solve(S, r[..., None])[..., 0]) + logdet.sum()))

    start = np.full(FORMS[form], np.log(max(np.mean(r**2), 1e-12)))
    result = optimize.minimize(nll, start, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-12})
    return ShapeErrorTerm(form, tuple(float(v) for v in np.exp(result.x)), int(len(r)))


class ShapeErrorModel(DAKModel):
    """A :class:`DAKModel` whose shape uncertainty includes the error term estimated from markers.

    It evaluates angles and shapes exactly as the model it wraps, and adds :meth:`shape_region`.
    :class:`dak.gripper.Gripper` built on it widens its opening band by the error term. Of a model with
    branches it is the one branch it was calibrated on (``model.branch``, kept as its ``branch``): markers
    do not say which branch they were measured on, so the other branch is not calibrated with them.
    """

    def __init__(self, model: DAKModel, shape_error: ShapeErrorTerm) -> None:
        if model.fits is None:
            raise UsageError("calibration needs the angle fits' uncertainty: fit the model, do not load it")
        super().__init__(
            model.coefficient_array,
            model.geometry,
            model.pressure_range_bar,
            model.orders,
            model.statistics,
            model.fits,
            branch=model.branch,  # a branch's model stays that branch's
        )
        self.shape_error = shape_error

    def __repr__(self) -> str:
        return super().__repr__()[:-1] + f", tau_mm={self.shape_error.sd_mm:.3g})"

    def shape_region(self, pressure_bar: float, confidence: float = 0.95) -> ShapeRegion:
        """Each joint's mean, covariance and ``confidence`` region at ``pressure_bar`` (angle fits plus error term)."""
        mean, cov = delta_method(self, float(pressure_bar))
        return ShapeRegion(
            float(pressure_bar),
            float(confidence),
            mean,
            cov + self.shape_error.covariance(*_joint_frame(self, pressure_bar)),
        )


def with_shape_error(model: DAKModel, validation: pd.DataFrame, form: str = "isotropic") -> ShapeErrorModel:
    """The model with its shape error term estimated from ``validation`` (:func:`fit_shape_error`)."""
    return ShapeErrorModel(model, fit_shape_error(model, validation, form))


def angle_fit_region(model: DAKModel, pressure_bar: float, confidence: float = 0.95) -> ShapeRegion:
    """The region of the angle fits alone (delta method, independent angle errors), as notebook 05 had it."""
    mean, cov = delta_method(model, float(pressure_bar))
    return ShapeRegion(float(pressure_bar), float(confidence), mean, cov)


def leave_one_pressure_out(
    model: DAKModel, validation: pd.DataFrame, form: str = "isotropic"
) -> dict[float, ShapeErrorModel]:
    """For each validation pressure, the model calibrated on the markers of the other pressures only."""
    out = {}
    for p in np.sort(validation["pressure_bar"].unique()):
        out[float(p)] = with_shape_error(model, validation[validation["pressure_bar"] != p], form)
    return out


def _coverage_row(regions, validation: pd.DataFrame, confidence: float) -> dict:
    """Markers inside their regions (``regions(p, confidence)`` gives a :class:`ShapeRegion`) and the mean equal-area radius."""
    covered, radii = 0, []
    for p, group in validation.groupby("pressure_bar", sort=True):
        region = regions(float(p), confidence)
        joints = group["joint"].to_numpy()
        covered += int(region.contains(group[["x_mm", "y_mm"]].to_numpy(), joints).sum())
        radii.extend(region.radius_mm[joints - 1])
    n = len(validation)
    return {
        "nominal": confidence,
        "n": n,
        "covered": covered,
        "coverage": covered / n,
        "mean_radius_mm": float(np.mean(radii)),
    }


def compare_error_forms(
    model: DAKModel, validation: pd.DataFrame, confidences: Sequence[float] = CONFIDENCES
) -> pd.DataFrame:
    """Leave-one-pressure-out coverage of every error form of :data:`FORMS`, to choose one from the data:
    a table of ``form, n_params, nominal, n, covered, coverage, mean_radius_mm``."""
    rows = []
    for form, n_params in FORMS.items():
        held_out = leave_one_pressure_out(model, validation, form)

        def regions(p, confidence, held_out=held_out):
            return held_out[p].shape_region(p, confidence)

        for confidence in confidences:
            rows.append({"form": form, "n_params": n_params, **_coverage_row(regions, validation, confidence)})
    return pd.DataFrame(rows)


def marker_residuals(model: DAKModel, validation: pd.DataFrame) -> pd.DataFrame:
    """Each marker's error (measured minus model, mm) along and across its link, with its arc length.

    Returns
    -------
    pandas.DataFrame
        ``pressure_bar, joint, s_mm, along_mm, across_mm, distance_mm``.
    """
    r, _, s_rel, phi = _residual_rows(model, validation)
    ordered = validation.sort_values(["pressure_bar", "joint"], kind="stable")
    along = r[:, 0] * np.cos(phi) + r[:, 1] * np.sin(phi)
    across = -r[:, 0] * np.sin(phi) + r[:, 1] * np.cos(phi)
    return pd.DataFrame(
        {
            "pressure_bar": ordered["pressure_bar"].to_numpy(),
            "joint": ordered["joint"].to_numpy(),
            "s_mm": s_rel * model.geometry.total_length_mm,
            "along_mm": along,
            "across_mm": across,
            "distance_mm": np.hypot(r[:, 0], r[:, 1]),
        }
    )


def residual_rms(residuals: pd.DataFrame, by: str) -> pd.DataFrame:
    """Root-mean-square of the along, across and total marker errors of :func:`marker_residuals`, by joint or pressure."""
    columns = ["along_mm", "across_mm", "distance_mm"]
    return residuals.groupby(by)[columns].agg(lambda x: float(np.sqrt(np.mean(np.square(x)))))


def shape_coverage(
    model: DAKModel, validation: pd.DataFrame, confidences: Sequence[float] = CONFIDENCES
) -> pd.DataFrame:
    """Coverage of the measured markers by the angle-fit and the calibrated regions.

    ``angle_fit`` regions use no markers, so every marker is out of sample for them. The calibrated
    regions are evaluated leave-one-pressure-out (the error term fitted on three pressures, the fourth
    predicted) and, for comparison only, in sample (fitted on all four).

    Returns
    -------
    pandas.DataFrame
        ``method, evaluation, nominal, n, covered, coverage, mean_radius_mm``
        (``reports/tables/shape_coverage.csv``).
    """
    held_out = leave_one_pressure_out(model, validation)
    everything = with_shape_error(model, validation)
    regions = {
        ("angle_fit", "leave-one-pressure-out"): lambda p, confidence: angle_fit_region(model, p, confidence),
        ("calibrated", "leave-one-pressure-out"): lambda p, confidence: held_out[p].shape_region(p, confidence),
        ("calibrated", "in-sample"): lambda p, confidence: everything.shape_region(p, confidence),
    }
    rows = [
        {"method": method, "evaluation": evaluation, **_coverage_row(region_at, validation, confidence)}
        for (method, evaluation), region_at in regions.items()
        for confidence in confidences
    ]
    return pd.DataFrame(rows)


def binomial_band(n: int, nominal: float, confidence: float = 0.95) -> tuple[float, float]:
    """The coverage a correct ``nominal`` region shows on ``n`` independent points, with probability ``confidence``.

    The exact binomial central interval of ``covered / n`` (``scipy.stats.binom.ppf``).
    """
    alpha = alpha_of(confidence)
    lower = stats.binom.ppf(alpha / 2, n, nominal) / n
    upper = stats.binom.ppf(1 - alpha / 2, n, nominal) / n
    return float(lower), float(upper)


def with_binomial_band(coverage: pd.DataFrame, n: int, confidence: float = 0.95) -> pd.DataFrame:
    """:func:`shape_coverage`'s table with ``binomial_band``: the counts of ``n`` markers a correct region covers with
    probability ``confidence`` (:func:`binomial_band`), as ``"lo-hi of n"``."""
    bands = (binomial_band(n, q, confidence) for q in coverage["nominal"])
    return coverage.assign(binomial_band=[f"{lo * n:.0f}-{hi * n:.0f} of {n}" for lo, hi in bands])


def angle_cv(angles: pd.DataFrame, orders: Sequence[int] = (1, 2, 3)) -> pd.DataFrame:
    """Leave-one-pressure-out prediction error of each polynomial order, beside PRESS.

    Every observation at one pressure (all trials) is left out, the polynomial refitted on the rest,
    and the left-out angles predicted. With one observation per pressure (Table 2's means) this is
    leave-one-out, and ``lopo_rmse_deg**2 * n`` equals PRESS: a check of both.

    Returns
    -------
    pandas.DataFrame
        ``order, angle, lopo_rmse_deg, press`` (``reports/tables/angle_cv.csv``).
    """
    rows = []
    for k in orders:
        for j, sub in angles.groupby("chamber", sort=True):
            p, phi = sub["pressure_bar"].to_numpy(), sub["phi_deg"].to_numpy()
            errors = []
            for held in np.unique(p):
                keep = p != held
                result = fit_polynomial(p[keep], phi[keep], k)
                predicted = kernel.polyval(result.params.to_numpy()[None, :], p[~keep])[:, 0]
                errors.extend(phi[~keep] - predicted)
            press = float(np.sum(fit_polynomial(p, phi, k).get_influence().resid_press ** 2))
            rows.append(
                {
                    "order": k,
                    "angle": f"phi{j}",
                    "lopo_rmse_deg": float(np.sqrt(np.mean(np.square(errors)))),
                    "press": press,
                }
            )
    return pd.DataFrame(rows)
