"""An interactive explorer of the DAK finger (JupyterLab, Voila, ipywidgets) and its bending animation.

:class:`Explorer` owns one matplotlib figure. :meth:`Explorer.update` redraws it for a
pressure and a set of overlays and returns a read-out of the angles, the relative angles
and the gripper opening; it is what the slider calls, and it can be called directly (tests,
headless reports). :meth:`Explorer.widget` wraps it in a pressure slider, toggles, a read-out
and a target-opening box.

The figure is a :class:`matplotlib.figure.Figure` that pyplot does not manage, so that the
inline backend never shows it on its own (in JupyterLab it used to appear, empty, above the
widget); the widget shows it as a PNG image, and ``display(explorer.fig)`` shows it on request.
"""

from __future__ import annotations

import html
import io
import math
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from dak.core._files import atomic_path
from dak.core.model import DAKModel
from dak.io.outputs import make_report_dirs
from dak.viz.figures import model_label
from dak.viz.style import (
    COLUMN_WIDTH_IN,
    covariance_ellipse,
    label_shape_axes,
    pressure_colors,
    pressure_readout,
    pressure_text,
)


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

    Notes
    -----
    Each joint's 95 % region (delta method, independent angle errors) is drawn by
    :meth:`update` with ``show_band=True``, when the model carries its fits.

    A model with two branches (fitted on a video sweep) is explored on one branch at a time
    (``branch=``; the widget's toggle), with the other branch's shape drawn thin for comparison.
    """

    def __init__(
        self, model: DAKModel, validation: pd.DataFrame | None = None, baseline: Any = None, gripper: Any = None
    ) -> None:
        self.model = model
        self.validation = validation
        self.baseline = baseline
        self.gripper = gripper
        self.fig = Figure(figsize=(COLUMN_WIDTH_IN * 1.3, COLUMN_WIDTH_IN * 1.2))  # not pyplot's: shown only when asked
        self.ax = self.fig.subplots()
        self._limits = self._shape_limits()

    @property
    def pressure_range_bar(self) -> tuple[float, float]:
        """The slider's range: the calibrated range, common to every branch of a model with two."""
        ranges = [self.model.branch_model(b).pressure_range_bar for b in self.model.branches]
        ranges = ranges or [self.model.pressure_range_bar]
        return max(r[0] for r in ranges), min(r[1] for r in ranges)

    def _shape_limits(self):
        low, high = self.pressure_range_bar
        grid = np.linspace(low, high, 25)
        pts = [self.model.shape(grid, branch=b).reshape(-1, 2) for b in self.model.branches or [None]]
        if self.validation is not None:
            pts.append(self.validation[["x_mm", "y_mm"]].to_numpy())
        if self.baseline is not None:
            pts.append(self.baseline.shape(np.linspace(low, high, 25)).reshape(-1, 2))
        allp = np.vstack(pts)
        return allp.min(axis=0) - 4, allp.max(axis=0) + 4

    def readout(self, pressure_bar: float, branch: str | None = None) -> dict[str, Any]:
        """Angles phi_j, relative angles q_j (deg) and, with a gripper, the opening (mm) at one pressure."""
        p = float(pressure_bar)
        out: dict[str, Any] = {
            "pressure_bar": p,
            "phi_deg": self.model.angles(p, extrapolate=False, branch=branch),
            "q_deg": self.model.relative_angles(p, extrapolate=False, branch=branch),
        }
        if branch is not None:
            out["branch"] = branch
        if self.gripper is not None:
            op = self.gripper.opening(p, branch=branch)
            out["tip_gap_mm"] = float(op.tip_gap_mm)
            out["narrowest_gap_mm"] = float(op.narrowest_gap_mm)
        return out

    def update(
        self,
        pressure_bar: float,
        show_baseline: bool = False,
        show_markers: bool = False,
        show_band: bool = False,
        branch: str | None = None,
    ) -> dict[str, Any]:
        """Redraw the shape at ``pressure_bar`` with the chosen overlays, on ``branch``; return the read-out."""
        p = float(pressure_bar)
        ax = self.ax
        ax.clear()
        model = self.model.branch_model(branch)
        joints = model.shape(p, extrapolate=False)
        for other in self.model.branches:
            if other != model.branch:
                alt = self.model.shape(p, extrapolate=False, branch=other)
                ax.plot(alt[:, 0], alt[:, 1], ".-", color="C3", lw=0.7, ms=2, label=f"{other} branch", gid="dak-other")
        if show_band and model.fits is not None:
            from dak.stats.calibration import angle_fit_region

            calibrated = hasattr(model, "shape_region")  # a calibrated model's regions cover the markers
            region = model.shape_region(p) if calibrated else angle_fit_region(model, p)
            for m, c in zip(region.mean_mm, region.cov_mm2):
                ax.add_patch(covariance_ellipse(m, c, region.confidence, color="C0", alpha=0.3, lw=0))
            what = "calibrated" if calibrated else "angle fits only"
            ax.plot([], [], color="C0", alpha=0.3, lw=4, label=f"95% region per joint ({what})")
        label = f"DAK ({model_label(model)})" + (f", {model.branch} branch" if model.branch else "")
        ax.plot(joints[:, 0], joints[:, 1], "o-", color="C0", lw=1.6, ms=3.5, label=label, gid="dak-shape")
        if show_baseline and self.baseline is not None:
            arc = self.baseline.shape(p)
            ax.plot(arc[:, 0], arc[:, 1], "--", color="C4", lw=1.0, label="constant curvature (Eq. 2-3)")
        if show_markers and self.validation is not None:
            pressures = np.sort(self.validation["pressure_bar"].unique())
            nearest = float(pressures[np.argmin(np.abs(pressures - p))])
            g = self.validation[self.validation["pressure_bar"] == nearest]
            ax.plot(
                g["x_mm"], g["y_mm"], "s", color="k", mfc="none", ms=4, label=f"measured at {pressure_text(nearest)}"
            )
        info = self.readout(p, branch)
        text = (
            f"P = {pressure_readout(p)}"
            + (f" ({model.branch})" if model.branch else "")
            + f"\ntip angle {info['phi_deg'][-1]:.1f}°"
        )
        if "tip_gap_mm" in info:
            text += f"\ngripper opening {info['tip_gap_mm']:.1f} mm"
        ax.text(0.02, 0.98, text, transform=ax.transAxes, va="top", ha="left", fontsize=7)
        lo, hi = self._limits
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        label_shape_axes(ax, adjustable="box")
        ax.legend(loc="lower right", fontsize=6)
        return info

    def png(self, dpi: int = 110) -> bytes:
        """The figure as it is now, as PNG bytes (what the widget shows)."""
        buffer = io.BytesIO()
        self.fig.savefig(buffer, format="png", dpi=dpi)
        return buffer.getvalue()

    def target_pressure(self, width_mm: float, branch: str | None = None) -> str:
        """The answer of the target-opening box: the pressure that opens the gripper to ``width_mm``, as HTML."""
        from dak.core.exceptions import OpeningError

        if self.gripper is None:
            return "no gripper: the opening is not defined"
        try:
            p = self.gripper.pressure_for_opening(float(width_mm), branch=branch)
        except OpeningError as exc:
            return f'<span class="dak-error">{html.escape(str(exc))}</span>'
        way = f" on the {branch} branch" if branch else ""
        return (
            f"apply <b>P = <span class='dak-target-pressure'>{p:.4f}</span> bar</b> "
            f"for a fingertip gap of {float(width_mm):g} mm{way}"
        )

    def widget(self):
        """The live explorer: pressure slider, overlay toggles, figure, read-out and target-opening box.

        The slider spans the calibrated range only. Every control redraws the figure and the
        read-out (angles phi_j, relative angles q_j, gripper opening); the target box answers with
        :meth:`dak.gripper.Gripper.pressure_for_opening`. Each part carries a CSS class
        (``dak-pressure``, ``dak-figure``, ``dak-readout``, ``dak-target``, ``dak-target-answer``)
        for the browser tests.
        """
        import ipywidgets as w

        low, high = self.pressure_range_bar
        # the slider's steps are min + k * step: a range from a sweep's log (0.0012-0.9988 bar) is rounded inwards to
        # whole steps, so that every position is a round pressure inside the calibrated range
        low, high = math.ceil(round(low * 100, 9)) / 100, math.floor(round(high * 100, 9)) / 100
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
        slider.add_class("dak-pressure")
        readout = w.HTML().add_class("dak-readout")
        plot = w.Image(format="png").add_class("dak-figure")
        target = w.BoundedFloatText(
            value=None if self.gripper is None else round(float(self.gripper.opening(slider.value).tip_gap_mm), 1),
            min=0.0,
            max=1e4,
            step=0.1,
            description="fingertip gap (mm)",
            style={"description_width": "initial"},
            disabled=self.gripper is None,
        ).add_class("dak-target")
        answer = w.HTML().add_class("dak-target-answer")
        branches = self.model.branches
        branch = w.ToggleButtons(
            options=list(branches) or ["one curve"],
            description="branch",
            disabled=not branches,
            tooltip="inflating or deflating" if branches else "this model has one curve per angle",
            style={"button_width": "auto"},
        ).add_class("dak-branch")

        def chosen() -> str | None:
            return branch.value if branches else None

        def redraw(*_):
            info = self.update(slider.value, **{k: t.value for k, t in toggles.items()}, branch=chosen())
            plot.value = self.png()
            readout.value = readout_html(info)

        def solve(*_):
            answer.value = self.target_pressure(target.value, chosen())

        slider.observe(redraw, names="value")
        for t in toggles.values():
            t.observe(redraw, names="value")
        branch.observe(redraw, names="value")
        branch.observe(solve, names="value")
        target.observe(solve, names="value")
        redraw()
        solve()
        aim = w.HBox([w.HTML("<b>Target opening</b>&nbsp;"), target, answer])
        return w.VBox([slider, w.HBox([*toggles.values(), branch]), w.HBox([plot, readout]), aim])


def readout_frame(info: dict[str, Any]) -> pd.DataFrame:
    """The read-out as a small table: one row per chamber."""
    n = len(info["phi_deg"])
    frame = pd.DataFrame(
        {"phi_deg": info["phi_deg"], "q_deg": info["q_deg"]},
        index=pd.Index([f"link {j}" for j in range(1, n + 1)], name=f"P = {pressure_readout(info['pressure_bar'])}"),
    )
    return frame.round(2)


def readout_html(info: dict[str, Any]) -> str:
    """The read-out as HTML: the table of :func:`readout_frame` and the gripper opening.

    Numbers carry CSS classes (``dak-phi``, ``dak-opening``) so that a browser test can read them.
    """
    rows = "".join(
        f"<tr><th>link {j}</th><td class='dak-phi'>{phi:.2f}</td><td>{q:.2f}</td></tr>"
        for j, (phi, q) in enumerate(zip(info["phi_deg"], info["q_deg"]), start=1)
    )
    table = (
        f"<table class='dak-readout-table'><thead><tr><th>P = {pressure_readout(info['pressure_bar'])}</th>"
        f"<th>φ (deg)</th><th>q (deg)</th></tr></thead><tbody>{rows}</tbody></table>"
    )
    if "tip_gap_mm" in info:
        table += (
            f"<p>gripper opening: fingertip gap <span class='dak-opening'>{info['tip_gap_mm']:.2f}</span> mm, "
            f"narrowest {info['narrowest_gap_mm']:.2f} mm</p>"
        )
    return table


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
        title.set_text(f"DAK finger, P = {pressure_readout(pressures[k])}")
        return [line, title, *trail]

    anim = FuncAnimation(fig, draw, frames=len(pressures), blit=False)
    target = make_report_dirs(reports_dir)["figures"] / f"{name}.gif"
    try:
        with atomic_path(target) as tmp:
            anim.save(tmp, writer=PillowWriter(fps=fps), dpi=100)
    finally:
        plt.close(fig)
    return target


def animation_html(path: str | Path, alt: str) -> Any:
    """The animated GIF at ``path`` as an ``<img>`` with its bytes inside (an IPython ``HTML`` object).

    ``IPython.display.Image`` of a GIF reaches nbconvert's HTML as ``<IPython.core.display.Image object>``, the text
    form, since the HTML exporter renders no ``image/gif``; embedded as HTML, the animation shows in the report
    wherever its file is opened from.
    """
    import base64

    from IPython.display import HTML

    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return HTML(f'<img src="data:image/gif;base64,{data}" alt="{html.escape(alt)}">')
