"""Uncertainty of the DAK model: exact prediction intervals, and their propagation to the joints.

Angles. For each angle's OLS fit, statsmodels' ``get_prediction`` gives the exact t-based
intervals: the confidence interval of the mean curve, ``fit +- t * S * sqrt(h)``, and the
prediction interval of a new observation, ``fit +- t * S * sqrt(1 + h)``, where ``h`` is the
leverage of the pressure. The paper read the 95 % prediction interval as "roughly 2S".

Positions. The joints (Eq. 6) are a smooth function of the angles. The angle uncertainty
carried to them is the *prediction* uncertainty (a new finger shape at pressure ``p`` scatters
like a new observation of each angle), with standard deviation ``se_obs = S sqrt(1 + h)``
per angle, treated as normal. It is propagated two ways:

* Monte Carlo: ``n_samples`` draws of the seven angles (seeded), each pushed through Eq. 6;
* first-order delta method: ``Cov(A) = J Cov(phi) J^T`` with the exact Jacobian of Eq. 6.

Correlation assumption. The paper measured the angles one sensor position at a time
(Section 3.2), so the errors of different angles come from different runs: **independent** is
the default. The bound on the other side is **fully correlated** errors (one shared standard
normal, each angle moved by its own ``se_obs``), as if one systematic error (a pressure
offset, say) moved every angle at once. Both are reported.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Literal, NamedTuple

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy import stats

from dak.core import kernel
from dak.core.exceptions import UsageError
from dak.core.kinematics import joint_jacobian
from dak.core.model import DAKModel
from dak.stats.levels import alpha_of
from dak.stats.regression import _results, design_matrix, prediction_frame

Correlation = Literal["independent", "correlated"]
DEFAULT_SAMPLES = 20_000
DEFAULT_SEED = 20220126
CHI2_2DOF_95 = float(stats.chi2.ppf(0.95, 2))


def prediction_intervals(
    models: Mapping[str, DAKModel], pressure_bar: ArrayLike, confidence: float = 0.95
) -> pd.DataFrame:
    """Exact intervals beside the paper's ``fit +- 2S`` for every angle and model.

    Parameters
    ----------
    models
        Model name to fitted model (:func:`dak.stats.regression.fit_models`: M1 and M2).
    pressure_bar
        Where to evaluate the intervals.

    Returns
    -------
    pandas.DataFrame
        ``angle, model, pressure_bar, fit, pi_lower, pi_upper, ci_lower, ci_upper,
        two_S_lower, two_S_upper`` (``reports/tables/prediction_intervals.csv``).
    """
    p = np.asarray(pressure_bar, dtype=float)
    frames = []
    for name, model in models.items():
        for j, result in enumerate(_results(model), start=1):
            frame = prediction_frame(result, p, confidence)
            S = float(np.sqrt(result.scale))
            frame.insert(0, "model", name)
            frame.insert(0, "angle", f"phi{j}")
            frame["two_S_lower"] = frame["fit"] - 2 * S
            frame["two_S_upper"] = frame["fit"] + 2 * S
            frames.append(frame)
    columns = ["angle", "model", "pressure_bar", "fit", "pi_lower", "pi_upper", "ci_lower", "ci_upper"]
    return pd.concat(frames, ignore_index=True)[columns + ["two_S_lower", "two_S_upper"]]


def interval_summary(intervals: pd.DataFrame) -> pd.DataFrame:
    """Per model and angle of :func:`prediction_intervals`' table: 2S, the smallest and largest exact half-width,
    and their ratios to 2S (``two_S_deg, pi_half_min_deg, pi_half_max_deg, ratio_min, ratio_max``)."""
    half = (intervals["pi_upper"] - intervals["pi_lower"]) / 2
    two_s = (intervals["two_S_upper"] - intervals["two_S_lower"]) / 2
    frame = intervals.assign(pi_half=half, two_S=two_s, ratio=half / two_s)
    return frame.groupby(["model", "angle"]).agg(
        two_S_deg=("two_S", "first"),
        pi_half_min_deg=("pi_half", "min"),
        pi_half_max_deg=("pi_half", "max"),
        ratio_min=("ratio", "min"),
        ratio_max=("ratio", "max"),
    )


def half_widths_at(intervals: pd.DataFrame, pressure_bar: ArrayLike, model: str = "M2") -> pd.DataFrame:
    """Exact 95 % prediction half-widths of one model at the given pressures: angles by pressure (deg)."""
    rows = intervals[intervals["pressure_bar"].isin(np.asarray(pressure_bar, float)) & (intervals["model"] == model)]
    rows = rows.assign(pi_half=(rows["pi_upper"] - rows["pi_lower"]) / 2)
    return rows.pivot(index="angle", columns="pressure_bar", values="pi_half")


def coefficient_intervals(models: Mapping[str, DAKModel], confidence: float = 0.95) -> pd.DataFrame:
    """95 % confidence intervals of Table 3's coefficients (statsmodels ``conf_int``).

    Returns
    -------
    pandas.DataFrame
        ``angle, model, coefficient, estimate, std_error, ci_lower, ci_upper``.
    """
    alpha = alpha_of(confidence)
    rows = []
    for name, model in models.items():
        for j, result in enumerate(_results(model), start=1):
            ci = result.conf_int(alpha)
            for coef in result.params.index:
                rows.append(
                    {
                        "angle": f"phi{j}",
                        "model": name,
                        "coefficient": coef,
                        "estimate": float(result.params[coef]),
                        "std_error": float(result.bse[coef]),
                        "ci_lower": float(ci.loc[coef, 0]),
                        "ci_upper": float(ci.loc[coef, 1]),
                    }
                )
    return pd.DataFrame(rows)


def angle_prediction_sd(model: DAKModel, pressure_bar: ArrayLike) -> np.ndarray:
    """Standard deviation of a new observation of each angle: ``S sqrt(1 + h)`` (deg), shape ``(..., N)``.

    ``pressure_bar`` is a float (giving ``(N,)``) or an array of pressures.
    """
    p = np.asarray(pressure_bar, dtype=float)
    results = _results(model)
    out = np.empty((p.size, len(results)))
    for j, result in enumerate(results):  # statsmodels' standard error of a new observation, se_obs
        out[:, j] = result.get_prediction(design_matrix(p.ravel(), len(result.params) - 1)).se_obs
    return out.reshape(p.shape + (len(results),))


def _angle_covariance(sd: np.ndarray, correlation: Correlation) -> np.ndarray:
    if correlation == "independent":
        return np.diag(sd**2)
    if correlation == "correlated":
        return np.outer(sd, sd)
    raise UsageError(f"correlation must be 'independent' or 'correlated', not {correlation!r}")


class JointDistribution(NamedTuple):
    """Where the joints A1..AN lie at one pressure: their means and 2x2 covariances, and for Monte Carlo the draws.

    A tuple too, so that ``mean, cov = delta_method(...)`` unpacks as before.
    """

    mean: np.ndarray  #: ``(N, 2)``, mm
    cov: np.ndarray  #: ``(N, 2, 2)``, mm^2


class SampledJoints(NamedTuple):
    """:class:`JointDistribution` with the draws it was estimated from (``mean, cov, samples = monte_carlo(...)``)."""

    mean: np.ndarray  #: ``(N, 2)``, mm
    cov: np.ndarray  #: ``(N, 2, 2)``, mm^2
    samples: np.ndarray  #: ``(n_samples, N, 2)``, the simulated joints A1..AN (A0 is the fixed base)


def delta_method(model: DAKModel, pressure_bar: float, correlation: Correlation = "independent") -> JointDistribution:
    """First-order propagation: mean joints and their 2x2 covariances.

    Returns
    -------
    JointDistribution
        ``mean`` ``(N, 2)``: the joints A1..AN at the fitted angles (mm); ``cov`` ``(N, 2, 2)``:
        ``J_i Cov(phi) J_i^T`` per joint (mm^2).
    """
    sd = angle_prediction_sd(model, pressure_bar)
    J = joint_jacobian(model.angles(pressure_bar), model.geometry.lengths_mm)  # Eq. 6, d A_i / d phi_k
    C = _angle_covariance(sd, correlation)
    cov = np.einsum("iak,kl,ibl->iab", J, C, J)
    return JointDistribution(model.shape(pressure_bar)[1:], cov)


def monte_carlo(
    model: DAKModel,
    pressure_bar: float,
    correlation: Correlation = "independent",
    n_samples: int = DEFAULT_SAMPLES,
    seed: int = DEFAULT_SEED,
) -> SampledJoints:
    """Monte Carlo propagation: draw angles, push each draw through Eq. 6.

    Returns
    -------
    SampledJoints
        ``mean`` ``(N, 2)`` and ``cov`` ``(N, 2, 2)`` as :func:`delta_method` gives them, and ``samples``
        ``(n_samples, N, 2)``, the simulated joints A1..AN (A0 is the fixed base).
    """
    if n_samples < 2:
        raise UsageError("n_samples must be at least 2")
    rng = np.random.default_rng(seed)
    sd = angle_prediction_sd(model, pressure_bar)
    n = model.n_chambers
    z = (
        rng.standard_normal((n_samples, n))
        if correlation == "independent"
        else np.repeat(rng.standard_normal((n_samples, 1)), n, axis=1)
    )
    if correlation not in ("independent", "correlated"):
        raise UsageError(f"correlation must be 'independent' or 'correlated', not {correlation!r}")
    phi = model.angles(pressure_bar) + z * sd
    samples = kernel.chain(np.deg2rad(phi), model.kernel.lengths, model.kernel.base)
    joints = samples[:, 1:, :]
    mean = joints.mean(axis=0)
    centred = joints - mean
    cov = np.einsum("sia,sib->iab", centred, centred) / (n_samples - 1)
    return SampledJoints(mean, cov, joints)


def inside_ellipse(
    point: ArrayLike, mean: ArrayLike, cov: ArrayLike, level_chi2: float = CHI2_2DOF_95, null_tolerance_mm: float = 1e-6
) -> np.ndarray:
    """Whether each point lies inside the ellipse ``(x - m)^T C^+ (x - m) <= chi2_2(0.95)``.

    A covariance of rank one (joint A1 moves only along a circle about A0 when only phi_1
    is uncertain; every joint under fully correlated errors) describes a segment, not an
    ellipse: a point off the segment by more than ``null_tolerance_mm`` is outside.
    """
    d = np.asarray(point, float) - np.asarray(mean, float)
    values, vectors = np.linalg.eigh(np.asarray(cov, float))  # stacked: (n, 2) and (n, 2, 2)
    keep = values > 1e-12 * np.maximum(values.max(axis=1, keepdims=True), 1e-300)
    along = np.einsum("nab,na->nb", vectors, d)  # each point in its covariance's axes
    off_null = np.any(~keep & (np.abs(along) > null_tolerance_mm), axis=1)
    inside = np.sum(np.where(keep, along**2 / np.where(keep, values, 1.0), 0.0), axis=1) <= level_chi2
    return inside & ~off_null


def position_uncertainty(
    model: DAKModel, validation: pd.DataFrame, n_samples: int = DEFAULT_SAMPLES, seed: int = DEFAULT_SEED
) -> pd.DataFrame:
    """Joint uncertainty at each validation pressure, by both methods and both correlation assumptions.

    Returns
    -------
    pandas.DataFrame
        ``pressure_bar, joint, x_mean, y_mean, x_sd, y_sd, method, correlation,
        measured_inside_95, xy_cov`` (``reports/tables/position_uncertainty.csv``). The 95 % region of
        a joint is the ellipse of its 2x2 covariance at the chi-square(2) 95 % level.
    """
    rows = []
    for p, group in validation.groupby("pressure_bar", sort=True):
        joints = group["joint"].to_numpy()
        measured = group[["x_mm", "y_mm"]].to_numpy()
        for correlation in ("independent", "correlated"):
            mc_mean, mc_cov, _ = monte_carlo(model, p, correlation, n_samples, seed)
            dm_mean, dm_cov = delta_method(model, p, correlation)
            for method, mean, cov in (("mc", mc_mean, mc_cov), ("delta", dm_mean, dm_cov)):
                inside = inside_ellipse(measured, mean[joints - 1], cov[joints - 1])
                for k, j in enumerate(joints):
                    c = cov[j - 1]
                    rows.append(
                        {
                            "pressure_bar": float(p),
                            "joint": int(j),
                            "x_mean": float(mean[j - 1, 0]),
                            "y_mean": float(mean[j - 1, 1]),
                            "x_sd": float(np.sqrt(c[0, 0])),
                            "y_sd": float(np.sqrt(c[1, 1])),
                            "method": method,
                            "correlation": correlation,
                            "measured_inside_95": bool(inside[k]),
                            "xy_cov": float(c[0, 1]),
                        }
                    )
    return pd.DataFrame(rows)


def method_agreement(uncertainty: pd.DataFrame, floor_mm: float = 0.05) -> pd.DataFrame:
    """How far the Monte Carlo and delta-method SDs differ, per correlation and axis: the largest difference in mm,
    and the largest relative difference where the SD is at least ``floor_mm``.

    A relative difference of two SDs near zero (a joint near the base, a pressure near rest) says nothing: two
    SDs of 0.003 and 0.005 mm differ by 67 %, and by 0.002 mm. So the relative column leaves them out (NaN where
    every SD of a row is below the floor).

    Parameters
    ----------
    uncertainty
        Output of :func:`position_uncertainty`.
    floor_mm
        The smallest SD (mm) whose relative difference is quoted.

    Returns
    -------
    pandas.DataFrame
        Indexed by correlation: ``x_mm`` and ``y_mm`` (largest absolute difference), ``x`` and ``y`` (largest
        relative difference, a fraction, over SDs of at least ``floor_mm``).
    """
    wide = uncertainty.pivot_table(
        index=["pressure_bar", "joint", "correlation"], columns="method", values=["x_sd", "y_sd"]
    )
    out = {}
    for axis in ("x", "y"):
        mc, delta = wide[f"{axis}_sd"]["mc"], wide[f"{axis}_sd"]["delta"]
        out[f"{axis}_mm"] = (mc - delta).abs().groupby(level="correlation").max()
        relative = (mc / delta - 1).abs().where(delta >= floor_mm)
        out[axis] = relative.groupby(level="correlation").max()
    return pd.DataFrame(out)[["x_mm", "y_mm", "x", "y"]]


def agreement_text(agreement: pd.DataFrame, floor_mm: float = 0.05) -> str:
    """One sentence of :func:`method_agreement`'s table: the largest difference of the two methods' SDs in mm, and
    the largest relative one only where an SD is ``floor_mm`` or more (a relative difference near zero says
    nothing)."""
    worst_mm, relative = agreement[["x_mm", "y_mm"]].to_numpy().max(), agreement[["x", "y"]].to_numpy()
    text = f"the two methods' SDs differ by {worst_mm:.3f} mm at most"
    if np.isfinite(relative).any():
        text += f", {100 * np.nanmax(relative):.1f}% at most where the SD is {floor_mm:g} mm or more"
    return text


def coverage_counts(uncertainty: pd.DataFrame, method: str = "delta") -> pd.DataFrame:
    """How many measured markers fall inside their 95 % region, per correlation and pressure (with the total ``of``).

    The columns are the pressures in bar, then ``of``; their axis is named ``pressure_bar``, so that a report shows
    them in the data's unit (:func:`dak.notebook.in_unit`)."""
    rows = uncertainty[uncertainty["method"] == method]
    inside = rows.groupby(["correlation", "pressure_bar"])["measured_inside_95"].sum().unstack("pressure_bar")
    inside["of"] = rows.groupby(["correlation", "pressure_bar"]).size().unstack("pressure_bar").iloc[0, 0]
    inside.columns = pd.Index(list(inside.columns), name="pressure_bar", dtype=object)
    return inside


def tip_band_ratio(uncertainty: pd.DataFrame, method: str = "delta") -> pd.Series:
    """Size of the tip's region under fully correlated errors over its size under independent ones, per pressure."""
    rows = uncertainty[uncertainty["method"] == method]
    tip = rows[rows["joint"] == rows["joint"].max()].set_index(["pressure_bar", "correlation"])[["x_sd", "y_sd"]]
    tip = tip.unstack()
    return np.hypot(tip["x_sd"]["correlated"], tip["y_sd"]["correlated"]) / np.hypot(
        tip["x_sd"]["independent"], tip["y_sd"]["independent"]
    )
