"""How well photographs are measured: errors against the truth they were drawn from, and the error budget."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from dak.core.geometry import Geometry
from dak.vision.frame import Frame, Lens


def marker_errors(measured: Any, truth: Any) -> Any:
    """Each measured marker beside the truth it was drawn from (``x_mm_true, y_mm_true``), with its distance from it,
    ``error_mm``; both tables ``pressure_bar, joint, x_mm, y_mm``, one row each per marker."""
    both = measured.merge(truth, on=["pressure_bar", "joint"], suffixes=("", "_true"), validate="1:1")
    both["error_mm"] = np.hypot(both["x_mm"] - both["x_mm_true"], both["y_mm"] - both["y_mm_true"])
    return both


def errors_against_truth(measured: Any, truth: Any) -> Any:
    """Per pressure: mean and largest distance (mm) of measured markers from the truth they were drawn from."""
    import pandas as pd

    both = marker_errors(measured, truth)
    return pd.DataFrame(
        both.groupby("pressure_bar")["error_mm"].agg(mean_error_mm="mean", max_error_mm="max")
    ).reset_index()


def errors_by_bead(runs: Mapping[tuple[str, str], Any], truth: Any, hidden: set[tuple[float, int]]) -> Any:
    """The errors of several measurements of the same photographs, whole beads apart from partly hidden ones.

    Parameters
    ----------
    runs
        ``{(reference, centres): markers}``: each measurement's markers (``pressure_bar, joint, x_mm, y_mm``).
    truth
        The markers drawn.
    hidden
        ``(pressure_bar, joint)`` of the beads partly hidden (:func:`dak.examples.photographs.hidden_beads`).

    Returns
    -------
    pandas.DataFrame
        ``reference, centres, bead, markers, mean_error_mm, max_error_mm``, ``bead`` being ``partly hidden`` or
        ``whole``.
    """
    import pandas as pd

    rows = []
    for (reference, centres), markers in runs.items():
        both = marker_errors(markers, truth)
        bead = ["partly hidden" if (p, j) in hidden else "whole" for p, j in zip(both["pressure_bar"], both["joint"])]
        for kind, group in both.groupby(pd.Series(bead, index=both.index, name="bead")):
            rows.append(
                {"reference": reference, "centres": centres, "bead": kind, "markers": len(group),
                 "mean_error_mm": group["error_mm"].mean(), "max_error_mm": group["error_mm"].max()}
            )  # fmt: skip
    return pd.DataFrame(rows)


def error_budget(
    geometry: Geometry,
    frame: Frame,
    scale_px_per_mm: float,
    centre_error_px: float,
    bound_mm: float = 1.5,
    lens: Lens | None = None,
    tilt_deg: float = 2.0,
    bead: bool = False,
) -> Any:
    """How a centre error in pixels becomes millimetres and degrees, and what is corrected and what is not.

    ``centre_error_px`` is the standard error of one marker centre; errors of different markers are
    taken as independent. The last rows say what the set-up corrects: lens distortion (corrected with a
    camera file, to its calibration residual), a camera out of square (corrected by a checkerboard or
    reference dots, whose homography carries the tilt; not by R and A0), and, for spherical beads, the
    parallax of a centre that sits a radius above the plane, which no plane map corrects.

    Returns
    -------
    pandas.DataFrame
        ``source, value, unit, note``.
    """
    import pandas as pd

    f, s = scale_px_per_mm, centre_error_px
    reach = geometry.total_length_mm
    shortest = float(min(geometry.lengths_mm))
    position = s / f
    angle = np.rad2deg(np.sqrt(2) * s / (f * shortest))
    rows = [
        ("one marker's position", position, "mm", f"{s:g} px / f at f = {f:g} px/mm"),
        ("link angle, shortest link", angle, "deg", f"sqrt(2) x centre error over l = {shortest:g} mm"),
    ]
    if frame.uses_r:
        ra0 = float(np.hypot(*np.subtract(frame.reference_mm, geometry.base_mm)))
        scale_rel = np.sqrt(2) * s / (f * ra0)
        rotation_tip = scale_rel * reach  # R-A0 also fixes the rotation: its error swings the tip
        tip = float(np.sqrt(position**2 + (scale_rel * reach) ** 2 + rotation_tip**2))
        rows += [
            ("scale factor f_k from R and A0", scale_rel * 100, "%", f"sqrt(2) x centre error over |R - A0| = {ra0:.1f} mm"),
            ("tip position, all of the above", tip, "mm", f"scale and rotation from R-A0 carried {reach:.1f} mm to the tip"),
        ]  # fmt: skip
    else:
        tip = float(np.sqrt(2) * position)
        rows.append(
            ("tip position, all of the above", tip, "mm", "the reference fixes the map; the tip's own centre and A0's")
        )
    rows.append(
        (f"resolution for the paper's {bound_mm:g} mm bound", tip * f / bound_mm, "px/mm", "the f at which the tip error reaches it")
    )  # fmt: skip
    distortion = 0.005
    if lens is None:
        rows.append(
            (
                "uncorrected: lens distortion",
                distortion * reach,
                "mm",
                f"{distortion:.1%} radial distortion across the finger",
            )
        )
    else:
        rows.append(
            (
                "corrected: lens distortion",
                lens.rms_px / f,
                "mm",
                f"camera file; calibration RMS {lens.rms_px:.3f} px at f",
            )
        )
    tilt = (1 - np.cos(np.deg2rad(tilt_deg))) * reach
    if frame.uses_r:
        rows.append(
            (
                "uncorrected: camera tilted",
                tilt,
                "mm",
                f"{tilt_deg:g} deg out of square: the finger foreshortened by 1 - cos",
            )
        )
    else:
        rows.append(
            (
                "corrected: camera tilted",
                0.0,
                "mm",
                f"the {frame.reference.kind} homography carries {tilt_deg:g} deg of tilt",
            )
        )
    if bead:
        parallax = frame.diameter_mm / 2 * np.sin(np.deg2rad(tilt_deg))
        rows.append(
            (
                "uncorrected: bead above the plane",
                parallax,
                "mm",
                f"a sphere's centre sits r above the plane: r sin({tilt_deg:g} deg)",
            )
        )
    return pd.DataFrame(rows, columns=["source", "value", "unit", "note"])


def centreline_errors(line: Any, camera: Any, midline_mm: np.ndarray) -> tuple[float, float, np.ndarray, float]:
    """A centreline (:class:`dak.vision.centreline.Centreline`) against the midline a finger was drawn on.

    Parameters
    ----------
    line
        The centreline found in the picture.
    camera
        The camera that drew it: ``to_plane`` maps pixels to the bending plane (mm), ``to_pixels`` back
        (:class:`dak.examples.scene.PhotoCamera`).
    midline_mm
        ``(N + 1, 2)``: the drawn midline's points at the joints, base first (:func:`dak.examples.scene.body_midline`).

    Returns
    -------
    tuple
        ``(length_mm, truth_mm, joint_errors_mm, tip_error_deg)``: the line's length in the plane and the drawn
        midline's; each joint's distance (mm) from the line's point at that joint's arc length (the line's end for a
        joint beyond it); and the line's tip tangent, its mean direction over the last 5 % of its arc (at least
        3 px, as ``dak outline``'s users read it), less the direction of the midline's last segment in the picture,
        in degrees within [-180, 180).
    """
    points = camera.to_plane(np.column_stack([line.u_px, line.v_px]))
    arc = np.r_[0.0, np.cumsum(np.hypot(*np.diff(points, axis=0).T))]
    truth_arc = np.r_[0.0, np.cumsum(np.hypot(*np.diff(midline_mm, axis=0).T))]
    at = np.minimum(truth_arc, arc[-1])
    found = np.column_stack([np.interp(at, arc, points[:, 0]), np.interp(at, arc, points[:, 1])])
    keep = line.s_px >= line.length_px - max(0.05 * line.length_px, 3.0)
    a = np.radians(line.tangent_deg[keep])
    step = np.diff(camera.to_pixels(np.asarray(midline_mm)[-2:]), axis=0)[0]
    tip = np.degrees(np.arctan2(np.sin(a).mean(), np.cos(a).mean())) - np.degrees(np.arctan2(-step[1], step[0]))
    return float(arc[-1]), float(truth_arc[-1]), np.hypot(*(found - midline_mm).T), float((tip + 180.0) % 360.0 - 180.0)
