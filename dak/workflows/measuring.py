"""Measuring photographs, from files to tables: what ``dak detect``, ``dak measure`` and ``dak calibrate-camera`` do before they write.

The command line parses its arguments and calls the ``*_to_files`` functions, which write; the web app
and notebooks call the others, which return tables. Each checks every input before the first photograph is measured, reads
photographs one at a time, and raises :class:`~dak.core.exceptions.DataError` (naming the file) or
:class:`~dak.core.exceptions.UsageError` (naming the option), never a half-done result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dak.core.exceptions import DataError, UsageError
from dak.vision.measure import MeasuredPhotographs  # what dak measure gives for photographs (a video: MeasuredSweep)

if TYPE_CHECKING:  # the other result types, for the signatures only: their modules load when a command runs
    import pandas as pd

    from dak.vision.frame import Frame
    from dak.vision.plane import LensCalibration
    from dak.vision.sweep import MeasuredSweep

#: ``--link-tolerance-mm``'s default: a photograph whose measured link lengths differ from the geometry by more (mm)
#: is refused as a misplaced marker. The app's page 3 measures with the same.
LINK_TOLERANCE_MM = 1.0


def parse_inner_corners(text: str) -> tuple[int, int]:
    """``"9x6"`` to ``(9, 6)``: a board's inner corners, columns by rows."""
    parts = str(text).lower().replace("×", "x").split("x")
    try:
        cols, rows = (int(p) for p in parts)
    except ValueError:
        raise UsageError(f"--inner-corners must be COLSxROWS, e.g. 9x6, not {text!r}") from None
    if cols < 2 or rows < 2:
        raise UsageError(f"--inner-corners must count 2 or more corners each way, not {text!r}")
    return cols, rows


@dataclass(frozen=True)
class Detected:
    """What ``dak detect`` found: the table and, when asked, one overlay per photograph."""

    table: Any  # pandas.DataFrame: image, u_px, v_px, radius_px, score
    overlays: list  # (file name, PNG bytes)
    notes: tuple[str, ...] = ()  # a line for each photograph whose marks may not be round


#: fewer round markers than this in a photograph (a chain needs three) make dak detect look for regions of the
#: look, and suggest --shape any when there are more of them
FEW_MARKERS = 3


def _shape(shape: str) -> str:
    from dak.vision.regions import SHAPES

    if shape not in SHAPES:
        raise UsageError(f"--shape must be round or any, not {shape!r}")
    return shape


def detect_files(
    paths: list[Path],
    appearance: str,
    diameter_px: float | None = None,
    overlays: bool = False,
    shape: str = "round",
    count: int | None = None,
) -> Detected:
    """Every marker in each photograph, not named: the rows of ``DETECTIONS.csv``.

    ``count`` (``--count``) is how many marks there are: the ``count`` most mark-like are kept, and a
    photograph (or a video's frames) with fewer that stand out gets a note saying so.

    ``shape`` is ``"round"`` (discs, :func:`dak.vision.detection.detect`) or ``"any"`` (regions at their
    centroid, :mod:`dak.vision.regions`). With ``round``, a photograph with fewer than :data:`FEW_MARKERS` discs
    but more regions of the look gets a note suggesting ``--shape any``.

    Raises
    ------
    UsageError
        For an appearance or diameter that is not one of the allowed forms.
    DataError
        Naming a photograph that cannot be read.
    """
    import pandas as pd

    from dak.vision.detection import parse_appearance
    from dak.vision.images import read_image
    from dak.vision.overlay import detection_overlay_png
    from dak.vision.regions import detect_marks, shape_hint
    from dak.vision.tags import parse_tags

    try:
        dictionary = parse_tags(appearance)
        look = parse_appearance(appearance) if dictionary is None else None
    except UsageError as exc:
        raise UsageError(f"--appearance: {exc}") from None
    if dictionary is not None:
        return detect_tag_files(paths, dictionary, overlays)
    if diameter_px is not None and not (math.isfinite(diameter_px) and diameter_px > 0):
        raise UsageError(f"--diameter-px must be a positive number, not {diameter_px:g}")
    if count is not None and count < 1:
        raise UsageError(f"--count must be 1 or more, not {count}")
    shape = _shape(shape)
    from dak.vision.video import is_video

    videos = [p for p in paths if is_video(p)]
    if videos:
        if len(paths) > 1:
            raise UsageError(f"dak detect takes one video, or photographs, not both or several videos ({videos[0]})")
        from dak.vision.overlay import tracks_overlay_png

        kept: list = []
        table = detect_video(Path(videos[0]), look, diameter_px, shape, last_frame=kept, count=count)
        pictures = []
        if overlays and kept:
            counts = table.groupby("frame").size().reindex(range(int(kept[0][0]) + 1), fill_value=0)
            low, high = int(counts.min()), int(counts.max())
            title = (
                f"{Path(videos[0]).name}: {low if low == high else f'{low}-{high}'} marks a frame, {len(counts)} frames"
                f"\npaths dark to light in time; circled: frame {int(kept[0][0])}"
            )
            pictures.append((f"{Path(videos[0]).stem}_tracks.png", tracks_overlay_png(kept[0][1], table, title)))
        notes = []
        if count is not None:
            frames = table.groupby("frame").size().reindex(range(video_frames(table, kept)), fill_value=0)
            short = int((frames < count).sum())
            if short:
                notes.append(
                    f"{Path(videos[0]).name}: fewer than {count} marks stand out in {short} of {len(frames)} frames"
                )
        if shape == "round" and (table.groupby("frame").size().median() if len(table) else 0) < FEW_MARKERS:
            from dak.vision.video import read_frames

            first = next(iter(read_frames(Path(videos[0]))))
            hint = shape_hint(first, look, int((table["frame"] == 0).sum()))
            if hint:
                notes.append(f"{Path(videos[0]).name}: fewer than {FEW_MARKERS} round markers in most frames{hint}")
        return Detected(table, pictures, tuple(notes))
    rows, pictures, notes = [], [], []
    for path in paths:
        image = read_image(path)
        if not isinstance(look, str) and image.ndim != 3:
            raise DataError("a coloured marker needs a colour photograph (this one is grey)", path)
        found = detect_marks(image, look, diameter_px, shape, count=count)
        if count is not None and len(found) < count:
            notes.append(f"{Path(path).name}: only {len(found)} marks stand out, fewer than --count {count}")
        if shape == "round" and len(found) < FEW_MARKERS:
            hint = shape_hint(image, look, len(found))
            if hint:
                notes.append(f"{Path(path).name}: {len(found)} round markers found{hint}")
        rows += [
            {"image": Path(path).name, "u_px": d.u_px, "v_px": d.v_px, "radius_px": d.radius_px, "score": d.score}
            for d in found
        ]
        if overlays:
            title = f"{Path(path).name}: {len(found)} markers"
            pictures.append((f"{Path(path).stem}_detections.png", detection_overlay_png(image, found, title)))
        del image
    table = pd.DataFrame(rows, columns=["image", "u_px", "v_px", "radius_px", "score"])
    return Detected(table, pictures, tuple(notes))


def detect_tag_files(paths: list[Path], dictionary: str = "auto", overlays: bool = False) -> Detected:
    """Every printed tag in each photograph, or in each frame of one video (``dak detect --appearance aruco``):
    ``image`` (a video: ``frame, time_s``) and :data:`dak.vision.tags.TAG_COLUMNS`.

    A video's dictionary is the one its first frame with tags is found in (``"auto"`` tries them all there), so
    that each later frame is searched with one. A photograph or frame without a tag gets a note.

    Raises
    ------
    UsageError
        For several videos, or a video with photographs.
    DataError
        Naming a photograph or video that cannot be read.
    """
    import pandas as pd

    from dak.vision.images import read_image
    from dak.vision.overlay import tags_overlay_png
    from dak.vision.tags import TAG_COLUMNS, detect_tags
    from dak.vision.video import is_video, read_frames, video_info

    videos = [p for p in paths if is_video(p)]
    rows, pictures, notes = [], [], []
    if videos:
        if len(paths) > 1:
            raise UsageError(f"dak detect takes one video, or photographs, not both or several videos ({videos[0]})")
        path = Path(videos[0])
        info = video_info(path)
        empty, last = 0, None
        for k, image in enumerate(read_frames(path, ahead=8)):
            tags = detect_tags(image, dictionary)
            if tags and dictionary == "auto":
                dictionary = tags[0].dictionary
            empty += not tags
            rows += [{"frame": k, "time_s": float(info.times_s[k]), **t.row()} for t in tags]
            last = (k, image, tags)
        if empty:
            notes.append(f"{path.name}: no tag found in {empty} of {info.n_frames} frames")
        if overlays and last is not None:
            title = f"{path.name}: frame {last[0]}, {len(last[2])} tags"
            pictures.append((f"{path.stem}_tags.png", tags_overlay_png(last[1], last[2], title)))
        return Detected(pd.DataFrame(rows, columns=["frame", "time_s", *TAG_COLUMNS]), pictures, tuple(notes))
    for path in paths:
        image = read_image(path)
        tags = detect_tags(image, dictionary)
        if not tags:
            notes.append(f"{Path(path).name}: no tag found")
        rows += [{"image": Path(path).name, **t.row()} for t in tags]
        if overlays:
            title = f"{Path(path).name}: {len(tags)} tags"
            pictures.append((f"{Path(path).stem}_tags.png", tags_overlay_png(image, tags, title)))
        del image
    return Detected(pd.DataFrame(rows, columns=["image", *TAG_COLUMNS]), pictures, tuple(notes))


def video_frames(table: Any, last_frame: list) -> int:
    """How many frames a video's detections cover: to its last frame read, or its last row."""
    if last_frame:
        return int(last_frame[0][0]) + 1
    return int(table["frame"].max()) + 1 if len(table) else 0


def detect_video(
    path: Path,
    look: Any,
    diameter_px: float | None = None,
    shape: str = "round",
    last_frame: list | None = None,
    count: int | None = None,
) -> pd.DataFrame:
    """The markers of every frame of a video, followed from frame to frame: ``frame, time_s, u_px, v_px, radius_px,
    score`` (``time_s`` is the frame's time from the first frame's: ``frame / fps`` at a constant frame rate).

    ``last_frame``, when given, receives ``(k, image)`` of the video's last frame, for the overlay."""
    import pandas as pd

    from dak.vision.tracking import Tracker
    from dak.vision.video import read_frames, video_info

    info = video_info(path)
    tracker = Tracker(look, diameter_px, expected=count, shape=shape, count=count)
    rows = []
    image = None
    for k, image in enumerate(read_frames(path, ahead=8)):  # PyAV gives RGB, so a colour always applies
        rows += [
            {"frame": k, "time_s": float(info.times_s[k]), "u_px": d.u_px, "v_px": d.v_px, "radius_px": d.radius_px,
             "score": d.score}
            for d in tracker.update(image)
        ]  # fmt: skip
    if last_frame is not None and image is not None:
        last_frame.append((k, image))
    return pd.DataFrame(rows, columns=["frame", "time_s", "u_px", "v_px", "radius_px", "score"])


def parse_share(option: str, text: str | float) -> float:
    """A share of frames given as ``"5%"`` or a fraction ``0.05``, between 0 and 1.

    Raises
    ------
    UsageError
        Naming the option, for anything else.
    """
    raw = str(text).strip()
    try:
        value = float(raw[:-1]) / 100 if raw.endswith("%") else float(raw)
    except ValueError:
        raise UsageError(f"{option} must be a share such as 5% or 0.05, not {text!r}") from None
    if not (math.isfinite(value) and 0 <= value <= 1):
        raise UsageError(f"{option} must be between 0% and 100%, not {text!r}")
    return value


#: ``--max-skipped``'s default: the share of a sweep's frames that may fail before the command does
MAX_SKIPPED = 0.05


def sweep_files(
    video_path: Path,
    log_path: Path,
    geometry_path: Path,
    frame_path: Path,
    camera_path: Path | None = None,
    offset_s: float = 0.0,
    every_bar: float | None = None,
    max_skipped: str | float = MAX_SKIPPED,
    link_tolerance_mm: float | None = LINK_TOLERANCE_MM,
    shape: str | None = None,
) -> MeasuredSweep:
    """``dak measure SWEEP.mp4 --pressure-log LOG.csv``: every input checked, then every frame measured.

    Frame k is at its time in the video plus ``offset_s`` on the log's clock (``k / fps + offset_s`` at a
    constant frame rate); its pressure is interpolated from the log, its
    branch is the sign of dP/dt and its trial the log's cycle (or the video's name for one cycle), as
    :mod:`dak.io.pressure_log` says.

    Returns
    -------
    MeasuredSweep
        See :class:`dak.vision.sweep.MeasuredSweep`.

    Raises
    ------
    DataError
        Naming the file: a log that does not cover the video, whose time does not increase or whose
        unit is unknown; a video that cannot be decoded; more frames skipped than ``max_skipped``.
    UsageError
        For an offset, step or share that is not a number in its range.
    """

    from dak.core.exceptions import DataError
    from dak.io.inputs import load_geometry
    from dak.io.pressure_log import every_step, frames_table, load_pressure_log
    from dak.vision.frame import load_frame, load_lens
    from dak.vision.sweep import measure_video
    from dak.vision.video import video_info

    share = parse_share("--max-skipped", max_skipped)
    if not math.isfinite(offset_s):
        raise UsageError(f"--offset-s must be a number of seconds, not {offset_s!r}")
    if every_bar is not None and not (math.isfinite(every_bar) and every_bar > 0):
        raise UsageError(f"--every-bar must be a positive pressure step in bar, not {every_bar:g}")
    geometry = load_geometry(geometry_path)
    frame = _with_shape(load_frame(frame_path), shape, frame_path)
    lens = load_lens(camera_path) if camera_path is not None else None
    log = load_pressure_log(log_path)
    info = video_info(video_path)
    times = info.times_s + offset_s
    table = frames_table(log, times, Path(video_path).stem)
    keep = every_step(table, every_bar) if every_bar is not None else None
    measured = measure_video(video_path, geometry, frame, table, lens, link_tolerance_mm, keep)
    failed = len(measured.skipped)
    if failed > share * measured.n_frames:
        k, reason = measured.skipped[0]
        raise DataError(
            f"{failed} of {measured.n_frames} frames could not be measured ({failed / measured.n_frames:.1%}, more "
            f"than --max-skipped {share:.0%}); the first, frame {k}: {reason}",
            video_path,
        )
    return measured


@dataclass(frozen=True)
class OutlineOptions:
    """``dak measure --markers outline``: where the finger leaves its clamp (``--base U,V``), the direction it leaves
    in (``--toward``, degrees) and its look (``--appearance``; None: ``FRAME.json``'s marker appearance)."""

    base: str | tuple[float, float]
    toward_deg: float | None = None
    appearance: str | None = None


def measure_files(
    images_path: Path,
    geometry_path: Path,
    frame_path: Path,
    camera_path: Path | None = None,
    points_path: Path | None = None,
    link_tolerance_mm: float | None = LINK_TOLERANCE_MM,
    overlays: bool = False,
    shape: str | None = None,
    outline: OutlineOptions | None = None,
) -> MeasuredPhotographs:
    """``dak measure``: every input checked, then every photograph measured (:func:`dak.vision.measure.measure_images`).

    ``outline``: a finger without marks, measured by its centreline (:func:`dak.vision.measure.measure_outline`).

    Returns
    -------
    MeasuredPhotographs
        With ``markers`` without the ``trial`` column when the images table gave none.
    """
    from dak.io.inputs import load_geometry, load_images_table
    from dak.vision.clicked import load_clicked_points
    from dak.vision.colour import parse_appearance
    from dak.vision.frame import load_frame, load_lens
    from dak.vision.measure import measure_images

    geometry = load_geometry(geometry_path)
    frame = load_frame(frame_path)
    if outline is None:
        frame = _with_shape(frame, shape, frame_path)
    elif shape is not None:
        raise UsageError("--shape is the markers' outline; a finger measured by its outline has no markers")
    lens = load_lens(camera_path) if camera_path is not None else None
    table = load_images_table(images_path)
    points = load_clicked_points(points_path, table) if points_path is not None else None
    if outline is not None:
        if points is not None:
            raise UsageError("--points and --markers outline are two ways to measure: give one")
        from dak.workflows.outlining import parse_base

        base = parse_base(outline.base)
        if outline.appearance is None and not frame.has_markers:
            raise UsageError(f"--markers outline needs --appearance: {frame_path} describes no markers' look")
        look = outline.appearance if outline.appearance is not None else frame.appearance
        if outline.appearance is not None:
            try:
                parse_appearance(outline.appearance)
            except UsageError as exc:
                raise UsageError(f"--appearance: {exc}") from None
        outline_of = (base, look, outline.toward_deg)
    else:
        outline_of = None
    measured = measure_images(
        table, geometry, frame, lens=lens, points=points, link_tolerance_mm=link_tolerance_mm, overlays=overlays,
        outline=outline_of,
    )  # fmt: skip
    return as_written(measured, table.attrs["has_trial"])


def _with_shape(frame: Frame, shape: str | None, frame_path: Path | None = None) -> Frame:
    """The frame file's marks, with ``--shape`` in place of its ``marker.shape`` when given.

    Raises
    ------
    UsageError
        Naming ``frame_path`` when it describes no markers (a finger without marks).
    """
    import dataclasses

    if not frame.has_markers:
        raise UsageError(
            f"{frame_path}: no 'marker' object, so no markers to find; a finger without marks is measured with "
            "--markers outline --base U,V"
        )
    return frame if shape is None else dataclasses.replace(frame, shape=_shape(shape))


def as_written(measured: MeasuredPhotographs, has_trial: bool) -> MeasuredPhotographs:
    """The tables as ``dak measure`` writes them: without the ``trial`` column when the images table gave none."""

    if has_trial:
        return measured
    return MeasuredPhotographs(
        measured.markers.drop(columns="trial"),
        measured.angles,  # dak fit reads the trial column, "1" when the images table names none
        measured.detections,
        measured.quality.drop(columns="trial"),
        measured.shots,
        measured.overlays,
    )


def calibrate_files(
    paths: list[Path],
    inner_corners: str,
    square_mm: float,
    fix_principal_point: bool = False,
    fix_aspect_ratio: bool = False,
) -> LensCalibration:
    """``dak calibrate-camera``: the lens from board photographs (:class:`dak.vision.plane.LensCalibration`: the
    lens, the views used with each one's RMS reprojection error in px, the views skipped with why, the intrinsics'
    standard deviations and the share of the frame the boards covered). The two flags hold the principal point at
    the centre and fx = fy."""
    from dak.vision.plane import calibrate_lens

    corners = parse_inner_corners(inner_corners)
    if not (math.isfinite(square_mm) and square_mm > 0):
        raise UsageError(f"--square-mm must be a positive number, not {square_mm:g}")
    return calibrate_lens([Path(p) for p in paths], corners, square_mm, fix_principal_point, fix_aspect_ratio)


def detect_to_files(
    paths: list[Path],
    appearance: str,
    output: Path,
    diameter_px: float | None = None,
    overlay_dir: Path | None = None,
    shape: str = "round",
    count: int | None = None,
) -> Detected:
    """``dak detect``: :func:`detect_files`, then ``DETECTIONS.csv`` and the overlays written (nothing before)."""
    from dak.core._files import writable_folder
    from dak.io.outputs import write_csv

    writable_folder(output)
    found = detect_files(paths, appearance, diameter_px, overlay_dir is not None, shape, count)
    write_csv(found.table, output)
    from dak.io.outputs import write_pictures

    write_pictures(overlay_dir, found.overlays)
    return found


def measure_to_files(
    images_path: Path,
    geometry_path: Path,
    frame_path: Path,
    output: Path,
    *,
    angles_out: Path | None = None,
    detections_out: Path | None = None,
    quality_out: Path | None = None,
    overlay_dir: Path | None = None,
    camera_path: Path | None = None,
    points_path: Path | None = None,
    link_tolerance_mm: float | None = LINK_TOLERANCE_MM,
    pressure_log: Path | None = None,
    offset_s: float | None = None,
    every_bar: float | None = None,
    max_skipped: str | float = MAX_SKIPPED,
    shape: str | None = None,
    outline: OutlineOptions | None = None,
) -> MeasuredPhotographs | MeasuredSweep:
    """``dak measure``: :func:`measure_files` (photographs) or :func:`sweep_files` (a video and its pressure
    log), then every table asked for and the overlays.

    Every output folder is checked before the first photograph or frame is read, and nothing is written
    until every one is measured.
    """
    from dak.core._files import writable_folder
    from dak.io.outputs import write_csv
    from dak.vision.video import is_video

    for path in (output, angles_out, detections_out, quality_out):
        if path is not None:
            writable_folder(path)
    if is_video(images_path):
        if pressure_log is None:
            raise UsageError(f"a video needs its pressure log: --pressure-log LOG.csv ({images_path})")
        for option, given in (("--points", points_path), ("--overlay", overlay_dir), ("--markers outline", outline)):
            if given is not None:
                raise UsageError(f"{option} applies to photographs, not to a video")
        measured = sweep_files(
            images_path, pressure_log, geometry_path, frame_path, camera_path, offset_s or 0.0, every_bar, max_skipped,
            link_tolerance_mm, shape,
        )  # fmt: skip
    else:
        for option, given in (
            ("--pressure-log", pressure_log),
            ("--every-bar", every_bar),
            ("--offset-s", offset_s),
        ):
            if given is not None:
                raise UsageError(f"{option} applies to a video sweep, not to IMAGES.csv")
        measured = measure_files(
            images_path, geometry_path, frame_path, camera_path, points_path, link_tolerance_mm,
            overlay_dir is not None, shape, outline,
        )  # fmt: skip
    for path, table in (
        (output, measured.markers),
        (angles_out, measured.angles),
        (detections_out, measured.detections),
        (quality_out, measured.quality),
    ):
        if path is not None:
            write_csv(table, path)
    from dak.io.outputs import write_pictures

    write_pictures(overlay_dir, getattr(measured, "overlays", []))
    return measured


def tags_to_file(images_path: Path, frame_path: Path, output: Path, camera_path: Path | None = None) -> pd.DataFrame:
    """``dak measure --markers tags``: every photograph's tags but the reference, in the actuator frame
    (:func:`dak.vision.measure.measure_tags`), one row a tag: ``pressure_bar[, trial], image, id, x_mm, y_mm,
    angle_deg``. Nothing is written until every photograph is measured.

    Raises
    ------
    DataError
        Naming the first photograph that cannot be read, has no reference tag, or no other tag.
    """
    import pandas as pd

    from dak.core._files import writable_folder
    from dak.io.inputs import load_images_table
    from dak.io.outputs import write_csv
    from dak.vision.frame import load_frame, load_lens
    from dak.vision.images import read_image
    from dak.vision.measure import TAG_TABLE_COLUMNS, measure_tags

    writable_folder(output)
    frame = load_frame(frame_path)
    lens = load_lens(camera_path) if camera_path is not None else None
    table = load_images_table(images_path)
    rows = []
    for row in table.itertuples(index=False):
        found = measure_tags(read_image(row.image), frame, lens, row.image)
        if not found:
            raise DataError(f"no tag but the reference (id {frame.reference.tag_id}) found", row.image)
        rows += [
            {"pressure_bar": row.pressure_bar, "trial": row.trial, "image": Path(row.image).name, **t} for t in found
        ]
    columns = ["pressure_bar", "trial", "image", *TAG_TABLE_COLUMNS]
    out = pd.DataFrame(rows, columns=columns)
    if not table.attrs["has_trial"]:
        out = out.drop(columns="trial")
    write_csv(out, output)
    return out


def calibrate_to_file(
    paths: list[Path],
    inner_corners: str,
    square_mm: float,
    output: Path,
    fix_principal_point: bool = False,
    fix_aspect_ratio: bool = False,
) -> LensCalibration:
    """``dak calibrate-camera``: :func:`calibrate_files`, then ``CAMERA.json`` with the board, the views used, each
    with its RMS, the intrinsics' standard deviations (``std``), the share of the frame the boards covered and what
    was held fixed (the views skipped are not in the file: the command line names them)."""
    import json

    from dak.core._files import atomic_write, writable_folder

    writable_folder(output)
    calibration = calibrate_files(paths, inner_corners, square_mm, fix_principal_point, fix_aspect_ratio)
    record = calibration.lens.to_dict() | {
        "inner_corners": list(parse_inner_corners(inner_corners)),
        "square_mm": square_mm,
        "views": [{"image": name, "rms_px": round(e, 4)} for name, e in calibration.views],
        "std": {name: round(v, 4) for name, v in calibration.std.items()},
        "board_coverage": round(calibration.coverage, 3),
        "fixed": list(calibration.fixed),
    }
    with atomic_write(output) as stream:
        stream.write(json.dumps(record, indent=2) + "\n")
    return calibration
