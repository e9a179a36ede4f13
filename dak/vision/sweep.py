"""Measuring every frame of a video sweep: the markers followed, mapped to the plane and checked, frame by frame.

The camera does not move during a sweep, so a checkerboard or reference dots are found once, in the
first frame, and their map is used for every frame. The markers are followed with
:class:`dak.vision.tracking.Tracker`, and so are their names: once a frame is measured, each marker of the
next frame is the mark nearest where it was (:func:`follow_names`), so that a mark of the same colour that
also fits the chain (the other half of a two-sided actuator, a spot that comes into view) does not take a
marker's name in one frame and give it back in the next. A frame in which a marker is hidden, or whose
markers do not make the finger, is skipped and counted with its reason; it does not stop the sweep.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dak.core.exceptions import DataError
from dak.core.geometry import Geometry
from dak.vision.detection import Detection
from dak.vision.frame import Frame, Lens
from dak.vision.measure import Measurement, measure_image, named_markers, reference_maps
from dak.vision.tracking import Tracker
from dak.vision.video import read_frames

#: a marker's name follows it to the nearest mark of the next frame when that is nearer than this share of the
#: smallest distance between two named markers (farther, the frame is named afresh from the geometry)
FOLLOW_SHARE = 0.5


def follow_names(named: list[Detection], found: list[Detection]) -> list[Detection] | None:
    """The marks of a new frame that continue ``named`` (the last measured frame's R, A0..AN, in that order).

    The pairing moves the named markers least in total (``scipy.optimize.linear_sum_assignment``); each must
    have moved less than :data:`FOLLOW_SHARE` of the smallest distance between two of them.

    Returns
    -------
    list of Detection or None
        The marks in the order of ``named``; None when a marker has no mark near enough (it is hidden, or the
        finger moved too far between frames), and the frame is then named afresh.
    """
    from scipy.optimize import linear_sum_assignment

    if len(found) < len(named) or len(named) < 2:
        return None
    old = np.array([[d.u_px, d.v_px] for d in named])
    new = np.array([[d.u_px, d.v_px] for d in found])
    gaps = np.linalg.norm(old[:, None] - old[None], axis=-1)
    reach = FOLLOW_SHARE * float(gaps[~np.eye(len(old), dtype=bool)].min())
    moved = np.linalg.norm(old[:, None] - new[None], axis=-1)
    rows, cols = linear_sum_assignment(moved)
    if (moved[rows, cols] >= reach).any():
        return None
    return [found[j] for j in cols[np.argsort(rows)]]


@dataclass(frozen=True)
class MeasuredSweep:
    """A video sweep measured: the tables ``dak measure`` writes, and the frames it skipped.

    Attributes
    ----------
    markers
        ``frame, time_s, pressure_bar, branch, trial, joint, x_mm, y_mm``.
    angles
        ``frame, time_s, pressure_bar, branch, trial, chamber, phi_deg``: what ``dak fit`` reads.
    detections
        ``frame, time_s, marker, u_px, v_px, radius_px, scale_mm_per_px, link_residual_mm``.
    quality
        One row per frame: ``frame, time_s, pressure_bar, branch, trial, status, reason``.
    skipped
        ``(frame, reason)`` of every frame that could not be measured.
    n_frames
        Frames in the video.
    """

    markers: Any
    angles: Any
    detections: Any
    quality: Any
    skipped: list = field(default_factory=list)
    n_frames: int = 0
    full_searches: int = 0


def measure_video(
    path: str | Path,
    geometry: Geometry,
    frame: Frame,
    frames: Any,
    lens: Lens | None = None,
    link_tolerance_mm: float | None = 1.0,
    keep: np.ndarray | None = None,
) -> MeasuredSweep:
    """Measure a video frame by frame.

    Parameters
    ----------
    path
        The video.
    geometry, frame
        The finger and the set-up (``FRAME.json``), as for photographs.
    frames
        One row per frame of the video, in order: ``time_s, pressure_bar, branch, trial``
        (:func:`dak.io.pressure_log.frames_table`).
    lens
        A calibrated camera, as for photographs.
    link_tolerance_mm
        A frame whose measured link differs from its length by more is skipped.
    keep
        Positions of the frames to report (``--every-bar``); all are followed, as tracking needs.

    Raises
    ------
    DataError
        Naming the video: it cannot be decoded, it has more frames than the table, or its first frame
        in which the markers are found shows no checkerboard or reference dots.
    """
    import pandas as pd

    path = Path(path)
    n = geometry.n_chambers
    expected = n + 2 if frame.uses_r else n + 1
    tracker = Tracker(frame.appearance, expected=expected, shape=frame.shape)
    wanted = set(range(len(frames))) if keep is None else {int(k) for k in keep}
    maps = None
    named: list[Detection] | None = None  # the last measured frame's markers, R first when used
    markers, angles, detections, quality, skipped = [], [], [], [], []
    count = 0
    for k, image in enumerate(read_frames(path, ahead=8)):
        count += 1
        if k >= len(frames):
            raise DataError(f"the video has more frames than its header says ({len(frames)})", path)
        row = frames.iloc[k]
        found = tracker.update(image)
        result: Measurement | None = None
        reason = ""
        try:
            if frame.reference.kind != "markers" and maps is None:
                maps = reference_maps(image, frame, lens, found, path, geometry)
            followed = follow_names(named, found) if named is not None else None
            result = None
            if followed is not None:
                try:
                    result = measure_image(
                        image, geometry, frame, path, lens=lens, link_tolerance_mm=link_tolerance_mm,
                        detections=followed, maps=maps,
                    )  # fmt: skip
                except DataError:
                    result = None  # named afresh below, from every mark found
            if result is None:
                result = measure_image(
                    image, geometry, frame, path, lens=lens, link_tolerance_mm=link_tolerance_mm, detections=found,
                    maps=maps,
                )  # fmt: skip
            named = ([result.reference_px] if result.reference_px is not None else []) + list(result.chain_px)
        except DataError as exc:
            reason = exc.reason
            tracker.reset()
            named = None
        if result is None:
            skipped.append((k, reason))
        base = {
            "frame": k,
            "time_s": float(row.time_s),
            "pressure_bar": float(row.pressure_bar),
            "branch": row.branch,
            "trial": row.trial,
        }
        if k in wanted:
            quality.append(base | {"status": "measured" if result else "skipped", "reason": reason})
        if result is None or k not in wanted:
            continue
        for j, (x, y) in enumerate(result.joints_mm[1:], start=1):
            markers.append(base | {"joint": j, "x_mm": float(x), "y_mm": float(y)})
        for j, phi in enumerate(result.angles_deg, start=1):
            angles.append(base | {"chamber": j, "phi_deg": float(phi)})
        detections += [{"frame": k, "time_s": float(row.time_s)} | named for named in named_markers(result)]
    base_cols = ["frame", "time_s", "pressure_bar", "branch", "trial"]
    return MeasuredSweep(
        pd.DataFrame(markers, columns=[*base_cols, "joint", "x_mm", "y_mm"]),
        pd.DataFrame(angles, columns=[*base_cols, "chamber", "phi_deg"]),
        pd.DataFrame(
            detections,
            columns=["frame", "time_s", "marker", "u_px", "v_px", "radius_px", "scale_mm_per_px", "link_residual_mm"],
        ),
        pd.DataFrame(quality, columns=[*base_cols, "status", "reason"]),
        skipped,
        count,
        tracker.full_searches,
    )
