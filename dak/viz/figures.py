"""The paper's figures, redrawn from the project's own results.

Each function takes fitted models (the statsmodels results travel with the model, so the model's curves
are never refitted; only :func:`branches` fits, for the one-regression gap of both branches and each branch's
band by trial, what no single model carries) and data, draws on the axes it is given (``ax=None``/``axes=None`` makes a new
figure, as statsmodels' ``plot_fit`` does) and returns the figure; the notebooks save it
with :func:`dak.viz.style.savefig`. Titles and labels come from the data: the pressure
range, the number of angles, the model's orders. Nothing here reads the paper's printed numbers.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns
from matplotlib.patches import Arc

from dak.baselines import MODEL_LABELS, ArcModel, arc_points
from dak.core.model import DAKModel
from dak.stats.regression import MODEL_ORDERS, prediction_frame
from dak.viz.style import (
    FULL_WIDTH_IN,
    covariance_ellipse,
    label_shape_axes,
    new_axes,
    pressure_axis,
    pressure_colors,
    pressure_text,
    pressure_value,
)

GREY = "0.55"

#: every figure ``make report`` writes (stem names under reports/figures/, each as .pdf and .png)
FIGURES = {
    "fig02_constant_curvature": "Figure 2: constant-curvature arcs C_i(O_i, R_i) (03-kinematics)",
    "fig04_mechanism": "Figure 4: the equivalent mechanism and its angles (03-kinematics)",
    "fig07_fits": "Figure 7: M1 and M2 fits with 95% prediction bands (02-regression)",
    "fig07b_residuals": "residuals of M1 and M2 per angle (02-regression)",
    "fig08_shapes": "Figure 8: DAK shape over the calibrated range (03-kinematics)",
    "fig10_measured": "Figure 10: measured marker shapes (04-validation)",
    "fig11_estimated_vs_measured": "Figure 11: estimated vs measured, with joint errors (04-validation)",
    "baselines_shapes": "every baseline and DAK against the markers (06-baselines)",
    "gripper_opening": "gripper opening vs pressure with its 95% band (07-gripper)",
    "gripper_shapes": "two opposed fingers and fruit-sized objects at contact (07-gripper)",
    "diagnostics_m2": "residual diagnostics of M2: Q-Q, residuals, influence (05-uncertainty)",
    "fig11_uncertainty": "Figure 11 with each joint's 95% region, calibrated and angle-fit only (05-uncertainty)",
    "shape_coverage": "coverage of the measured markers, nominal against observed, out of sample (05-uncertainty)",
    "hysteresis_branches": "both branches with 95% bands for a new trial, and the gap between them (11-video-sweeps)",
}


def model_label(model) -> str:
    """``"M1"``/``"M2"`` for a DAK model of the paper's orders, else its orders (``"orders 1, 2, 3"``)."""
    orders = set(getattr(model, "orders", ()))
    names = {order: name for name, order in MODEL_ORDERS.items()}
    if len(orders) == 1 and next(iter(orders)) in names:
        return names[next(iter(orders))]
    return "orders " + ", ".join(str(o) for o in model.orders)


def constant_curvature(model: ArcModel, pressure_bar: Sequence[float], pressure_range_bar=None, ax=None):
    """Figure 2: the constant-curvature assumption, arcs C_i(O_i, R_i) for a few pressures.

    The arc starts at A0 tangent to the x axis; its centre O_i lies on the vertical through A0
    at the radius R_i = L / theta_i; the tip B_i is Eq. 3. Colours span ``pressure_range_bar``
    (default: 0 to the largest pressure drawn).
    """
    fig, ax = new_axes(ax, "column", aspect=1.0)
    base = np.asarray(model.geometry.base_mm)
    L = model.geometry.total_length_mm
    low, high = pressure_range_bar if pressure_range_bar is not None else (0.0, float(np.max(pressure_bar)))
    colors, mappable = pressure_colors(pressure_bar, low, high)
    s = np.linspace(0, L, 200)
    ax.plot([base[0], base[0] + L], [base[1]] * 2, color=GREY, lw=0.8, ls="--", label="P = 0 (straight)")
    for p, color in zip(pressure_bar, colors):
        theta = float(model.tip_angle(p))
        R = L / np.deg2rad(theta)
        curve = model.shape(p)
        arc = arc_points(theta, L, s, base)
        centre = base + [0.0, R]
        tip = arc[-1]
        ax.plot(
            arc[:, 0], arc[:, 1], color=color, lw=1.4, label=f"{pressure_text(p)}: θ = {theta:.0f}°, R = {R:.0f} mm"
        )
        ax.plot(curve[1:, 0], curve[1:, 1], "o", color=color, ms=2.5)
        ax.plot(*centre, "+", color=color, ms=6)
        ax.plot([centre[0], tip[0]], [centre[1], tip[1]], color=color, lw=0.6, ls=":")
        ax.text(
            centre[0] + 1.5,
            centre[1] + 1.0,
            f"$O$, {pressure_text(p)}",
            color=color,
            ha="left",
            va="bottom",
            fontsize=6.5,
        )
        ax.text(tip[0] + 1.5, tip[1], "$B$", color=color, ha="left", va="bottom", fontsize=7)
    ax.plot(*base, "ko", ms=3.5)
    ax.annotate("$A_0$", base, xytext=(-11, 3), textcoords="offset points", fontsize=7)
    ax.axvline(base[0], color=GREY, lw=0.5)
    label_shape_axes(ax)
    ax.legend(loc="upper right", fontsize=6)  # the arcs bend up and left of it; the straight P = 0 line stays visible
    ax.set_title(f"Constant curvature (Eq. 2-3), fitted to $\\varphi_{{{model.geometry.n_chambers}}}$")
    return fig


def mechanism(
    model: DAKModel, pressure_bar: float, frame_length_mm: float | None = None, detail_joint: int = 3, axes=None
):
    """Figure 4: the equivalent mechanism on one bent shape, and a close-up of its angles.

    Left: links l_0..l_N and joints A_0..A_N. Right: around joint ``A_detail_joint``, the
    absolute angles phi_j, phi_{j+1} from the horizontal and the relative angle q_{j+1} (Eq. 7).
    """
    if axes is None:
        fig, (ax, zoom) = plt.subplots(1, 2, figsize=(FULL_WIDTH_IN, 0.5 * FULL_WIDTH_IN))
    else:
        (ax, zoom), fig = axes, axes[0].figure
    joints = model.shape(pressure_bar)
    phi = model.angles(pressure_bar)
    q = model.relative_angles(pressure_bar)
    n = model.n_chambers
    base = joints[0]
    # every distance of the drawing (a label's offset, the close-up's margin, an arc's radius) in the finger's own
    # link length, so that a finger of any size is drawn as the paper's 8.5 mm links are
    u = float(np.median(model.geometry.lengths_mm))
    for axis in (ax, zoom):
        if frame_length_mm:
            axis.plot([base[0] - frame_length_mm, base[0]], [base[1]] * 2, color="0.3", lw=4, solid_capstyle="butt")
        axis.plot(joints[:, 0], joints[:, 1], "-", color="C0", lw=2.2, solid_capstyle="round", zorder=2)
        axis.plot(joints[:, 0], joints[:, 1], "o", mfc="white", mec="k", ms=4.5, zorder=3)
    if frame_length_mm:
        ax.text(base[0] - frame_length_mm / 2, base[1] - 0.3 * u, "$l_0$ (frame)", ha="center", va="top", fontsize=7)
    for i, (x, y) in enumerate(joints):
        ax.annotate(f"$A_{i}$", (x, y), xytext=(-13, 2) if i else (-4, 6), textcoords="offset points", fontsize=7)
    for i in range(1, n + 1):
        mid = (joints[i - 1] + joints[i]) / 2
        normal = np.array([-np.sin(np.deg2rad(phi[i - 1])), np.cos(np.deg2rad(phi[i - 1]))])
        ax.text(*(mid - 0.33 * u * normal), f"$l_{i}$", color="C0", ha="center", va="center", fontsize=7)
    ax.set_title(f"Equivalent mechanism at P = {pressure_text(pressure_bar)}")
    ax.set_ylim(joints[:, 1].min() - 0.82 * u, joints[:, 1].max() + 0.47 * u)
    label_shape_axes(ax, adjustable="box")

    # close-up of the angles at joints A_{j-1} and A_j
    if n < 2:
        zoom.set_visible(False)
        return fig
    j = max(1, min(detail_joint, n - 1))
    lo_pt, hi_pt = joints[j - 1], joints[j + 1]
    pad = 0.41 * u
    zoom.set_xlim(min(lo_pt[0], hi_pt[0]) - pad, max(lo_pt[0], hi_pt[0]) + pad + 0.47 * u)
    zoom.set_ylim(min(lo_pt[1], hi_pt[1]) - pad, max(lo_pt[1], hi_pt[1]) + pad)
    for k in (j, j + 1):  # absolute angles phi_k of links k at joints A_{k-1}
        start = joints[k - 1]
        zoom.plot([start[0], start[0] + 0.82 * u], [start[1]] * 2, color=GREY, lw=0.6, ls="--")
        r = (0.35 if k == j else 0.53) * u
        zoom.add_patch(Arc(start, 2 * r, 2 * r, theta1=0, theta2=phi[k - 1], color="C1", lw=0.9))
        ang = np.deg2rad(phi[k - 1] / 2)
        zoom.text(
            start[0] + (r + 0.14 * u) * np.cos(ang),
            start[1] + (r + 0.14 * u) * np.sin(ang) - 0.035 * u,
            f"$\\varphi_{k}$ = {phi[k - 1]:.1f}°",
            color="C1",
            fontsize=7,
            ha="left",
            va="center",
        )
    start = joints[j]
    prev = np.deg2rad(phi[j - 1])
    zoom.plot(
        [start[0], start[0] + 0.7 * u * np.cos(prev)],
        [start[1], start[1] + 0.7 * u * np.sin(prev)],
        color=GREY,
        lw=0.6,
        ls=":",
    )
    zoom.add_patch(Arc(start, 0.82 * u, 0.82 * u, theta1=phi[j - 1], theta2=phi[j], color="C2", lw=0.9))
    ang = np.deg2rad((phi[j - 1] + phi[j]) / 2)
    zoom.text(
        start[0] + 0.5 * u * np.cos(ang) - 0.06 * u,
        start[1] + 0.5 * u * np.sin(ang),
        f"$q_{j + 1}$ = {q[j]:.1f}°",
        color="C2",
        fontsize=7,
        ha="right",
        va="bottom",
    )
    for i in (j - 1, j, j + 1):
        zoom.annotate(f"$A_{i}$", joints[i], xytext=(6, -8), textcoords="offset points", fontsize=7)
    zoom.set_title(f"angles at $A_{j - 1}$ and $A_{j}$: $q_{j + 1} = \\varphi_{j + 1} - \\varphi_{j}$ (Eq. 7)")
    label_shape_axes(zoom, adjustable="box")
    return fig


def _panels(n: int, height: float, axes=None, sharey: bool = True):
    """``(fig, axes)``: ``n`` panels in a row across the page, or the axes given."""
    if axes is not None:
        axes = np.atleast_1d(axes)
        return axes.flat[0].figure, axes
    fig, axes = plt.subplots(1, n, figsize=(FULL_WIDTH_IN, height * FULL_WIDTH_IN), sharey=sharey, squeeze=False)
    return fig, axes[0]


def fits(models: Mapping[str, DAKModel], angles: pd.DataFrame, confidence: float = 0.95, n_grid: int = 121, axes=None):
    """Figure 7: best fits phi_j(P) with 95 % prediction bands, one panel per model (M1 beside M2).

    Parameters
    ----------
    models
        Model name to fitted model; each model's statsmodels results give its curves and bands.
    angles
        The observations the models were fitted on (drawn as points).
    """
    fig, axes = _panels(len(models), 0.5, axes)
    grid = np.linspace(angles["pressure_bar"].min(), angles["pressure_bar"].max(), n_grid)
    chambers = sorted(angles["chamber"].unique())
    palette = sns.color_palette("viridis", len(chambers))
    for ax, (name, model) in zip(axes, models.items()):
        for j, color, result in zip(chambers, palette, model.fits):
            sub = angles[angles["chamber"] == j]
            band = prediction_frame(result, grid, confidence)
            ax.fill_between(grid, band["pi_lower"], band["pi_upper"], color=color, alpha=0.22, lw=0)
            ax.plot(grid, band["fit"], color=color, lw=1.0, label=f"$\\varphi_{j}$")
            ax.plot(sub["pressure_bar"], sub["phi_deg"], "o", color=color, ms=2.5, mec="none")
        order = max(model.orders)
        ax.set_title(
            f"{name} (Eq. {4 if order == 1 else 5 if order == 2 else '-'}): order {order}, band = {100 * confidence:g}% prediction interval"
        )
        pressure_axis(ax.xaxis)
    axes[0].set_ylabel("absolute angle $\\varphi_j$ (deg)")
    axes[-1].legend(loc="upper left", ncol=2)
    return fig


def residuals(models: Mapping[str, DAKModel], angles: pd.DataFrame, axes=None):
    """Residuals of each model (M1 and M2) against pressure, one panel per angle (seaborn)."""
    rows = []
    for name, model in models.items():
        for (j, sub), result in zip(angles.groupby("chamber"), model.fits):
            rows.append(
                pd.DataFrame(
                    {
                        "pressure_bar": sub["pressure_bar"].to_numpy(),
                        "residual_deg": result.resid.to_numpy(),
                        "angle": f"$\\varphi_{j}$",
                        "model": name,
                    }
                )
            )
    data = pd.concat(rows, ignore_index=True)
    fig, axes = _panels(angles["chamber"].nunique(), 0.3, axes)
    low, high = angles["pressure_bar"].min(), angles["pressure_bar"].max()
    for ax, (angle, sub) in zip(axes, data.groupby("angle", sort=False)):
        ax.axhline(0, color=GREY, lw=0.6)
        sns.lineplot(
            sub,
            x="pressure_bar",
            y="residual_deg",
            hue="model",
            style="model",
            markers=True,
            dashes=False,
            ax=ax,
            legend=ax is axes[0],
            lw=0.7,
            ms=3.5,
        )
        ax.set_title(angle)
        pressure_axis(ax.xaxis, "$P$")
        ax.set_xticks([low, (low + high) / 2, high])
    axes[0].set_ylabel("residual (deg)")
    return fig


def shapes(model: DAKModel, pressure_bar: Sequence[float] | None = None, ax=None):
    """Figure 8: the DAK shape over the working range, coloured by pressure, with a colour bar."""
    low, high = model.pressure_range_bar
    pressures = np.linspace(low, high, 25) if pressure_bar is None else np.asarray(pressure_bar, float)
    fig, ax = new_axes(ax, "column", aspect=0.95)
    colors, mappable = pressure_colors(pressures, low, high)
    joints = model.shape(pressures)
    for xy, color in zip(joints, colors):
        ax.plot(xy[:, 0], xy[:, 1], "-", color=color, lw=0.9)
        ax.plot(xy[1:, 0], xy[1:, 1], "o", color=color, ms=1.8)
    ax.plot(*joints[0, 0], "ks", ms=3.5)
    label_shape_axes(ax)
    pressure_axis(fig.colorbar(mappable, ax=ax, shrink=0.85).ax.yaxis)
    ax.set_title(f"DAK shape, {model_label(model)}, {pressure_value(low):g}-{pressure_text(high)}")
    return fig


def measured(validation: pd.DataFrame, base_mm: Sequence[float], pressure_range_bar=None, ax=None):
    """Figure 10: the measured marker shapes at each validation pressure.

    Colours span ``pressure_range_bar`` (the model's calibrated range, say); by default the pressures drawn.
    """
    fig, ax = new_axes(ax, "column", aspect=0.95)
    groups = list(validation.groupby("pressure_bar"))
    colors, mappable = pressure_colors([p for p, _ in groups], *(pressure_range_bar or (None, None)))
    for (p, g), color in zip(groups, colors):
        xy = np.vstack([base_mm, g[["x_mm", "y_mm"]].to_numpy()])
        ax.plot(xy[:, 0], xy[:, 1], "s-", color=color, ms=3, mfc="white", lw=0.8, label=pressure_text(p))
    ax.plot(*base_mm, "ks", ms=3.5)
    label_shape_axes(ax)
    ax.legend(title="measured", loc="upper left")
    ax.set_title("Measured marker positions (image processing)")
    return fig


def _pressure_panels(validation: pd.DataFrame, height: float, axes=None):
    """One panel per validation pressure, two to a row, full page width (or the axes given): ``(fig, axes, groups)``."""
    groups = list(validation.groupby("pressure_bar"))
    if axes is not None:
        axes = np.atleast_2d(axes)
        return axes.flat[0].figure, axes, groups
    ncols = 2 if len(groups) > 1 else 1
    nrows = int(np.ceil(len(groups) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(FULL_WIDTH_IN, height * FULL_WIDTH_IN * nrows), squeeze=False)
    return fig, axes, groups


def _share_shape_limits(axes, n_panels: int, points: list[np.ndarray], pad_mm: float) -> None:
    """Give the used panels one x/y range (all ``points`` plus ``pad_mm``), equal aspect; hide the rest."""
    allp = np.vstack(points)
    lo, hi = allp.min(axis=0) - pad_mm, allp.max(axis=0) + pad_mm
    for ax in axes.flat[:n_panels]:
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        label_shape_axes(ax, adjustable="box")
    for ax in axes.flat[n_panels:]:
        ax.set_visible(False)


def estimated_vs_measured(model: DAKModel, validation: pd.DataFrame, error_scale: float = 2.0, axes=None):
    """Figure 11: estimated vs measured shapes at each validation pressure, each joint's error drawn.

    Each joint's error vector (measured minus estimated) is drawn as an arrow from the estimate,
    magnified ``error_scale`` times so millimetre errors stay visible. All panels share one scale.
    """
    fig, axes, groups = _pressure_panels(validation, 0.42, axes)
    points = []
    for ax, (p, g) in zip(axes.flat, groups):
        est = model.shape(p)
        meas = g[["x_mm", "y_mm"]].to_numpy()
        joints = g["joint"].to_numpy()
        tips = est[joints] + (meas - est[joints]) * error_scale
        points.extend([est, meas, tips])
        ax.plot(est[:, 0], est[:, 1], "o-", color="C0", ms=3, lw=1.0, label=f"DAK estimate ({model_label(model)})")
        ax.plot(meas[:, 0], meas[:, 1], "s", color="C1", ms=3.5, mfc="none", mew=0.8, label="measured")
        for e, t in zip(est[joints], tips):
            ax.annotate(
                "",
                xy=t,
                xytext=e,
                arrowprops={
                    "arrowstyle": "-|>",
                    "color": "k",
                    "lw": 0.7,
                    "shrinkA": 0,
                    "shrinkB": 0,
                    "mutation_scale": 6,
                },
            )
        err = np.linalg.norm(meas - est[joints], axis=1)
        ax.set_title(f"P = {pressure_text(p)}: joint error mean {err.mean():.2f} mm, max {err.max():.2f} mm")
    _share_shape_limits(axes, len(groups), points, 3.0)
    axes.flat[0].plot([], [], color="k", lw=0.7, label=f"error (measured − estimated) × {error_scale:g}")
    axes.flat[0].legend(loc="upper left")
    return fig


MODEL_STYLES = {
    "eb_cc": {"color": "C4", "ls": "--"},
    "linear_cc": {"color": "C5", "ls": ":"},
    "euler_spiral": {"color": "C2", "ls": "-."},
    "dak_m1": {"color": "C3", "ls": (0, (5, 1, 1, 1))},
    "dak_m2": {"color": "C0", "ls": "-"},
}


def baselines_shapes(models: dict, validation: pd.DataFrame, axes=None):
    """Measured markers and every model's shape at each validation pressure (one panel each)."""
    fig, axes, groups = _pressure_panels(validation, 0.45, axes)
    points = []
    for ax, (p, g) in zip(axes.flat, groups):
        for name, model in models.items():
            xy = model.shape(p)
            points.append(xy)
            style = MODEL_STYLES.get(name, {})
            ax.plot(xy[:, 0], xy[:, 1], marker="o", ms=2, lw=1.0, label=MODEL_LABELS.get(name, name), **style)
        meas = g[["x_mm", "y_mm"]].to_numpy()
        points.append(meas)
        ax.plot(meas[:, 0], meas[:, 1], "s", color="k", mfc="none", ms=4, mew=0.8, label="measured markers")
        ax.set_title(f"P = {pressure_text(p)}")
    _share_shape_limits(axes, len(groups), points, 2.0)
    axes.flat[0].legend(loc="upper left", fontsize=6)
    return fig


def diagnostics(model: DAKModel, angles: pd.DataFrame | None = None, axes=None):
    """Residual diagnostics of a fitted model: normal Q-Q, residuals vs pressure, influence (from its statsmodels results).

    Each residual's pressure is read from its fit's own design matrix (the column of P), so the figure is of the
    rows the model was fitted on whatever table is at hand (a model of a sweep's inflation branch was fitted on
    some of its frames only); ``angles`` is not needed and kept for the call's old form.
    """
    from statsmodels.graphics.gofplots import qqplot

    rows = []
    for j, result in enumerate(model.fits, start=1):
        infl = result.get_influence()
        rows.append(
            pd.DataFrame(
                {
                    "angle": f"$\\varphi_{j}$",
                    "pressure_bar": np.asarray(result.model.exog)[:, 1],
                    "studentized": infl.resid_studentized_internal,
                    "leverage": infl.hat_matrix_diag,
                    "cooks_d": infl.cooks_distance[0],
                }
            )
        )
    data = pd.concat(rows, ignore_index=True)
    fig, (qq, rp, lev) = _panels(3, 0.36, axes, sharey=False)
    qqplot(data["studentized"].to_numpy(), line="45", ax=qq, markersize=2.5, color="C0")
    qq.set_title(f"normal Q-Q ({len(data)} residuals)")
    qq.set_xlabel("theoretical quantile")
    qq.set_ylabel("studentized residual")
    sns.scatterplot(data, x="pressure_bar", y="studentized", hue="angle", palette="viridis", s=10, ax=rp, legend=False)
    rp.axhline(0, color=GREY, lw=0.6)
    for level in (-2, 2):
        rp.axhline(level, color=GREY, lw=0.5, ls="--")
    pressure_axis(rp.xaxis)
    rp.set_ylabel("studentized residual")
    rp.set_title("residuals vs pressure")
    sns.scatterplot(
        data,
        x="leverage",
        y="studentized",
        size="cooks_d",
        hue="angle",
        palette="viridis",
        sizes=(4, 60),
        ax=lev,
        legend="brief",
    )
    lev.set_xlabel("leverage $h_{ii}$")
    lev.set_ylabel("studentized residual")
    lev.set_title("influence (area: Cook's D)")
    handles, labels = lev.get_legend_handles_labels()
    lev.legend(handles, labels, fontsize=5.5, ncol=2, loc="lower left", bbox_to_anchor=(1.0, 0.0))
    return fig


def uncertainty_shapes(
    model: DAKModel, validation: pd.DataFrame, regions: Mapping[str, Mapping[float, object]], axes=None
):
    """Measured markers and each joint's region at every validation pressure, for several kinds of region.

    Parameters
    ----------
    model
        The model whose shape is drawn.
    validation
        The measured markers.
    regions
        Label to ``{pressure: ShapeRegion}`` (:mod:`dak.stats.calibration`), e.g. the calibrated regions
        held out pressure by pressure and the angle-fit regions. The first label's regions are filled,
        and each title counts the markers inside them.
    """
    fig, axes, groups = _pressure_panels(validation, 0.42, axes)
    colors = {label: f"C{i + 1}" for i, label in enumerate(regions)}
    first = next(iter(regions))
    points = []
    for ax, (p, g) in zip(axes.flat, groups):
        est = model.shape(float(p))
        ax.plot(est[:, 0], est[:, 1], "-", color="C0", lw=0.7, label=f"DAK ({model_label(model)})")
        for label, by_pressure in regions.items():
            region = by_pressure[float(p)]
            filled = label == first
            for mean, cov in zip(region.mean_mm, region.cov_mm2):
                ax.add_patch(
                    covariance_ellipse(
                        mean,
                        cov,
                        region.confidence,
                        fill=filled,
                        alpha=0.45 if filled else 1.0,
                        color=colors[label],
                        lw=0.7,
                        zorder=4,
                    )
                )
            reach = np.sqrt(region.threshold * np.linalg.eigvalsh(region.cov_mm2).max(axis=-1).clip(0))
            points.extend([region.mean_mm - reach[:, None], region.mean_mm + reach[:, None]])
        meas = g[["x_mm", "y_mm"]].to_numpy()
        points.extend([est, meas])
        ax.plot(meas[:, 0], meas[:, 1], "s", color="k", mfc="none", ms=3.5, mew=0.7, label="measured")
        inside = int(regions[first][float(p)].contains(meas, g["joint"].to_numpy()).sum())
        ax.set_title(f"P = {pressure_text(p)}: {inside} of {len(g)} inside")
    _share_shape_limits(axes, len(groups), points, 1.0)
    for label in regions:
        level = next(iter(regions[label].values())).confidence
        filled = label == first
        axes.flat[0].plot(
            [],
            [],
            color=colors[label],
            lw=3 if filled else 0.7,
            alpha=0.45 if filled else 1.0,
            label=f"{level:.0%} region, {label}",
        )
    axes.flat[0].legend(loc="upper left", fontsize=6)
    return fig


def coverage(table: pd.DataFrame, ax=None):
    """Nominal against observed coverage of the shape regions, with the exact binomial band for the markers.

    Parameters
    ----------
    table
        :func:`dak.stats.calibration.shape_coverage` (``method, evaluation, nominal, n, covered, coverage``).
    """
    from dak.stats.calibration import binomial_band

    fig, ax = new_axes(ax, "column", aspect=0.9)
    n = int(table["n"].iloc[0])
    grid = np.linspace(0.01, 0.99, 197)
    band = np.array([binomial_band(n, q) for q in grid])
    ax.fill_between(
        grid, band[:, 0], band[:, 1], color=GREY, alpha=0.3, lw=0, label=f"95% band of a correct region, n = {n}"
    )
    ax.plot([0, 1], [0, 1], color=GREY, lw=0.7, ls="--")
    styles = {"leave-one-pressure-out": {"ls": "-", "mfc": None}, "in-sample": {"ls": ":", "mfc": "white"}}
    for (method, evaluation), rows in table.groupby(["method", "evaluation"], sort=False):
        color = "C1" if method == "calibrated" else "C3"
        style = styles.get(evaluation, {"ls": "-", "mfc": None})
        ax.plot(
            rows["nominal"],
            rows["coverage"],
            marker="o",
            ms=3.5,
            color=color,
            ls=style["ls"],
            lw=0.9,
            mfc=style["mfc"] or color,
            label=f"{method.replace('_', ' ')}, {evaluation}",
        )
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("nominal coverage")
    ax.set_ylabel("markers inside their region")
    ax.legend(loc="upper left", fontsize=6)
    ax.set_title("Coverage of the measured markers")
    return fig


def gripper_opening(gripper, n_grid: int = 121, band: bool = True, ax=None):
    """Opening level vs pressure: fingertip gap and narrowest gap, with the 95 % band of the tip gap."""
    low, high = gripper.model.pressure_range_bar
    p = np.linspace(low, high, n_grid)
    op = gripper.opening(p)
    fig, ax = new_axes(ax, "column", aspect=0.75)
    if band and gripper.model.fits is not None:
        _, lo, hi = gripper.opening_band(p)
        calibrated = getattr(gripper.model, "shape_error", None) is not None  # as opening_sd decides
        what = "calibrated" if calibrated else "angle fits only"
        ax.fill_between(p, lo, hi, color="C0", alpha=0.25, lw=0, label=f"95% band ({what})")
    ax.plot(p, op.tip_gap_mm, color="C0", label="fingertip gap")
    ax.plot(p, op.narrowest_gap_mm, color="C1", ls="--", label="narrowest gap")
    pressure_axis(ax.xaxis)
    ax.set_ylabel("opening (mm)")
    ax.legend(loc="upper right")
    ax.set_title("Gripper opening level")
    return fig


def gripper_shapes(gripper, pressure_bar: Sequence[float], objects: dict[str, float] | None = None, ax=None):
    """The gripper's fingers at a few pressures, with round objects of the given sizes at their contact pressures."""
    from matplotlib.patches import Circle

    fig, ax = new_axes(ax, "column", aspect=1.0)
    colors, mappable = pressure_colors(pressure_bar, *gripper.model.pressure_range_bar)
    for p, color in zip(pressure_bar, colors):
        surfaces = gripper.finger_surfaces(float(p))  # (F, N, 2, 2)
        for f, seg in enumerate(surfaces):
            xy = np.vstack([seg[:, 0, :], seg[-1:, 1, :]])
            ax.plot(xy[:, 0], xy[:, 1], "-", color=color, lw=1.2, label=pressure_text(p) if f == 0 else None)
    for (name, size), ls in zip((objects or {}).items(), (":", "--", "-.", (0, (1, 3)))):
        p = gripper.pressure_for_opening(float(size))
        tips = gripper.fingertips(float(p))
        centre = tips[:2].mean(axis=0)
        ax.add_patch(
            Circle(
                centre,
                size / 2,
                fill=False,
                ls=ls,
                color="0.25",
                lw=0.8,
                label=f"{name}, {size:g} mm: contact at {pressure_text(p, '.2f')}",
            )
        )
    ax.axvline(0, color=GREY, lw=0.5)
    label_shape_axes(ax, adjustable="datalim")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=6, ncol=2)
    ax.set_title(f"{len(gripper.fingers)} DAK fingers, objects at contact")
    return fig


def branches(
    model: DAKModel, angles: pd.DataFrame, gaps: pd.DataFrame, confidence: float = 0.95, n_grid: int = 121, axes=None
):
    """Both branches of a sweep in the style of Figure 7, and the gap between them.

    Left: each angle's inflation (solid) and deflation (dashed) curve with its 95 % prediction band for a frame
    of a new trial (the mixed model of :mod:`dak.stats.trials` with 3 trials or more, OLS otherwise) and the
    frames as dots. Right: deflation minus inflation per angle with its confidence band
    (:func:`dak.stats.hysteresis.gap_curves`).
    """
    from dak.stats.regression import fit_polynomial
    from dak.stats.trials import MIN_TRIALS, fit_mixed, mixed_prediction

    fig, axes = _panels(2, 0.5, axes, sharey=False)
    chambers = sorted(angles["chamber"].unique())
    palette = sns.color_palette("viridis", len(chambers))
    mixed = angles["trial"].nunique() >= MIN_TRIALS
    for branch, style in (("inflate", "-"), ("deflate", "--")):
        sub_model = model.branch_model(branch)
        low, high = sub_model.pressure_range_bar
        grid = np.linspace(low, high, n_grid)
        rows = angles[angles["branch"] == branch]
        for j, color in zip(chambers, palette):
            sub = rows[rows["chamber"] == j]
            k = sub_model.orders[j - 1]
            if mixed:
                band = mixed_prediction(
                    fit_mixed(sub["pressure_bar"], sub["phi_deg"], sub["trial"], k), grid, confidence
                )
            else:
                band = prediction_frame(fit_polynomial(sub["pressure_bar"], sub["phi_deg"], k), grid, confidence)
            axes[0].fill_between(grid, band["pi_lower"], band["pi_upper"], color=color, alpha=0.15, lw=0)
            label = f"$\\varphi_{j}$" if branch == "inflate" else None
            axes[0].plot(grid, band["fit"], style, color=color, lw=1.0, label=label)
            axes[0].plot(sub["pressure_bar"], sub["phi_deg"], ".", color=color, ms=1.2, mec="none", alpha=0.5)
    what = "a new trial (mixed model)" if mixed else "a frame (OLS: one or two trials)"
    axes[0].set_title(f"inflate (solid), deflate (dashed)\nband: {100 * confidence:g}% prediction for {what}")
    pressure_axis(axes[0].xaxis)
    axes[0].set_ylabel("absolute angle $\\varphi_j$ (deg)")
    axes[0].legend(loc="upper left", ncol=2)
    for (quantity, curve), color in zip(gaps[gaps["unit"] == "deg"].groupby("quantity", sort=False), palette):
        axes[1].fill_between(curve["pressure_bar"], curve["ci_lower"], curve["ci_upper"], color=color, alpha=0.25, lw=0)
        axes[1].plot(curve["pressure_bar"], curve["gap"], color=color, lw=1.0, label=f"$\\varphi_{quantity[3:]}$")
    axes[1].axhline(0, color=GREY, lw=0.6)
    errors = gaps["errors"].iloc[0]
    axes[1].set_title(f"deflate minus inflate\nband: {100 * confidence:g}% confidence, {errors}")
    pressure_axis(axes[1].xaxis)
    axes[1].set_ylabel("gap (deg)")
    axes[1].legend(loc="upper right", ncol=2)
    return fig
