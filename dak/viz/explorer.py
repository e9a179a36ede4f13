"""An interactive explorer of the DAK finger (JupyterLab, ipywidgets) and its bending animation.

:class:`Explorer` owns one matplotlib figure. :meth:`Explorer.update` redraws it for a
pressure and a set of overlays and returns a read-out of the angles, the relative angles
and the gripper opening; it is what the slider calls, and it can be called directly (tests,
headless reports). :meth:`Explorer.widget` wraps it in a pressure slider and toggles.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from dak.core._files import atomic_path
from dak.core.model import DAKModel
from dak.io.outputs import output_dirs
from dak.viz.figures import model_label
from dak.viz.style import COLUMN_WIDTH_IN, covariance_ellipse, label_shape_axes, pressure_colors


class Explorer:
    """Live view of the finger's shape at a pressure, with optional overlays.

    Parameters
    ----------
    model
        The DAK model (M2 in the notebooks).
    validation
        Measured markers, drawn at the validation pressure nearest to the slider's.
    baseline
        A constant-curvature baseline (:func:`dak.baselines.fit_constant_curvature`), or None.
    gripper
        A :class:`dak.gripper.Gripper` for the opening read-out, or None.

    Each joint's 95 % region (delta method, independent angle errors) is drawn by
    :meth:`update` with ``show_band=True``, when the model carries its fits.
    """

    def __init__(
        self, model: DAKModel, validation: pd.DataFrame | None = None, baseline: Any = None, gripper: Any = None
    ) -> None:
        self.model = model
        self.validation = validation
        self.baseline = baseline
        self.gripper = gripper
        self.fig, self.ax = plt.subplots(figsize=(COLUMN_WIDTH_IN * 1.3, COLUMN_WIDTH_IN * 1.2))
        self._limits = self._shape_limits()

    def _shape_limits(self):
        low, high = self.model.pressure_range_bar
        pts = [self.model.shape(np.linspace(low, high, 25)).reshape(-1, 2)]
        if self.validation is not None:
            pts.append(self.validation[["x_mm", "y_mm"]].to_numpy())
        if self.baseline is not None:
            pts.append(self.baseline.shape(np.linspace(low, high, 25)).reshape(-1, 2))
        allp = np.vstack(pts)
        return allp.min(axis=0) - 4, allp.max(axis=0) + 4

    def readout(self, pressure_bar: float) -> dict[str, Any]:
        """Angles phi_j, relative angles q_j (deg) and, with a gripper, the opening (mm) at one pressure."""
        p = float(pressure_bar)
        out: dict[str, Any] = {
            "pressure_bar": p,
            "phi_deg": self.model.angles(p, extrapolate=False),
            "q_deg": self.model.relative_angles(p, extrapolate=False),
        }
        if self.gripper is not None:
            op = self.gripper.opening(p)
            out["tip_gap_mm"] = float(op.tip_gap_mm)
            out["narrowest_gap_mm"] = float(op.narrowest_gap_mm)
        return out

    def update(
        self, pressure_bar: float, show_baseline: bool = False, show_markers: bool = False, show_band: bool = False
    ) -> dict[str, Any]:
        """Redraw the shape at ``pressure_bar`` with the chosen overlays; return the read-out."""
        p = float(pressure_bar)
        ax = self.ax
        ax.clear()
        joints = self.model.shape(p, extrapolate=False)
        if show_band and self.model.fits is not None:
            from dak.stats.calibration import angle_fit_region

            calibrated = hasattr(self.model, "shape_region")  # a calibrated model's regions cover the markers
            region = self.model.shape_region(p) if calibrated else angle_fit_region(self.model, p)
            for m, c in zip(region.mean_mm, region.cov_mm2):
                ax.add_patch(covariance_ellipse(m, c, region.level, color="C0", alpha=0.3, lw=0))
            what = "calibrated" if calibrated else "angle fits only"
            ax.plot([], [], color="C0", alpha=0.3, lw=4, label=f"95% region per joint ({what})")
        label = f"DAK ({model_label(self.model)})"
        ax.plot(joints[:, 0], joints[:, 1], "o-", color="C0", lw=1.6, ms=3.5, label=label, gid="dak-shape")
        if show_baseline and self.baseline is not None:
            arc = self.baseline.shape(p)
            ax.plot(arc[:, 0], arc[:, 1], "--", color="C4", lw=1.0, label="constant curvature (Eq. 2-3)")
        if show_markers and self.validation is not None:
            pressures = np.sort(self.validation["pressure_bar"].unique())
            nearest = float(pressures[np.argmin(np.abs(pressures - p))])
            g = self.validation[self.validation["pressure_bar"] == nearest]
            ax.plot(g["x_mm"], g["y_mm"], "s", color="k", mfc="none", ms=4, label=f"measured at {nearest:g} bar")
        info = self.readout(p)
        text = f"P = {p:.2f} bar\ntip angle {info['phi_deg'][-1]:.1f}°"
        if "tip_gap_mm" in info:
            text += f"\ngripper opening {info['tip_gap_mm']:.1f} mm"
        ax.text(0.02, 0.98, text, transform=ax.transAxes, va="top", ha="left", fontsize=7)
        lo, hi = self._limits
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        label_shape_axes(ax, adjustable="box")
        ax.legend(loc="lower right", fontsize=6)
        self.fig.canvas.draw_idle()
        return info

    def widget(self):
        """A pressure slider (calibrated range) and overlay toggles that redraw the figure live."""
        import ipywidgets as w
        from IPython.display import display

        low, high = self.model.pressure_range_bar
        slider = w.FloatSlider(
            value=round((low + high) / 2, 2),
            min=low,
            max=high,
            step=0.01,
            description="P (bar)",
            continuous_update=True,
            readout_format=".2f",
        )
        toggles = {
            "show_baseline": w.Checkbox(value=False, description="constant curvature", disabled=self.baseline is None),
            "show_markers": w.Checkbox(value=False, description="measured markers", disabled=self.validation is None),
            "show_band": w.Checkbox(value=False, description="95% band", disabled=self.model.fits is None),
        }
        table = w.Output()
        plot = w.Output()

        def redraw(*_):
            info = self.update(slider.value, **{k: t.value for k, t in toggles.items()})
            with table:
                table.clear_output(wait=True)
                display(readout_frame(info))
            with plot:
                plot.clear_output(wait=True)
                display(self.fig)

        slider.observe(redraw, names="value")
        for t in toggles.values():
            t.observe(redraw, names="value")
        redraw()
        plt.close(self.fig)  # shown through the Output widget only
        return w.VBox([slider, w.HBox(list(toggles.values())), w.HBox([plot, table])])


def readout_frame(info: dict[str, Any]) -> pd.DataFrame:
    """The read-out as a small table: one row per chamber."""
    n = len(info["phi_deg"])
    frame = pd.DataFrame(
        {"phi_deg": info["phi_deg"], "q_deg": info["q_deg"]},
        index=pd.Index([f"link {j}" for j in range(1, n + 1)], name=f"P = {info['pressure_bar']:.2f} bar"),
    )
    return frame.round(2)


def bending_animation(
    model: DAKModel,
    reports_dir: str | Path | None = None,
    step_bar: float = 0.05,
    name: str = "finger_bending",
    fps: int = 8,
) -> Path:
    """GIF of the finger bending over the calibrated range, one frame per pressure step; deterministic.

    Returns
    -------
    Path
        ``<reports_dir>/figures/<name>.gif``.
    """
    from matplotlib.animation import FuncAnimation, PillowWriter

    low, high = model.pressure_range_bar
    pressures = np.round(np.arange(low, high + step_bar / 2, step_bar), 10)
    joints = model.shape(pressures)
    lo, hi = joints.reshape(-1, 2).min(axis=0) - 4, joints.reshape(-1, 2).max(axis=0) + 4
    colors, _ = pressure_colors(pressures, low, high)
    fig, ax = plt.subplots(figsize=(3.2, 2.9), dpi=100)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    label_shape_axes(ax, adjustable="box")
    trail = [ax.plot([], [], "-", color=c, lw=0.6, alpha=0.5)[0] for c in colors]
    (line,) = ax.plot([], [], "o-", color="C0", lw=2.0, ms=4)
    title = ax.set_title("")

    def draw(k):
        for i in range(len(pressures)):
            trail[i].set_data(joints[i, :, 0], joints[i, :, 1]) if i < k else trail[i].set_data([], [])
        line.set_data(joints[k, :, 0], joints[k, :, 1])
        title.set_text(f"DAK finger, P = {pressures[k]:.2f} bar")
        return [line, title, *trail]

    anim = FuncAnimation(fig, draw, frames=len(pressures), blit=False)
    target = output_dirs(reports_dir)["figures"] / f"{name}.gif"
    try:
        with atomic_path(target) as tmp:
            anim.save(tmp, writer=PillowWriter(fps=fps), dpi=100)
    finally:
        plt.close(fig)
    return target
