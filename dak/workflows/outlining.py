"""``dak outline``: a finger without marks measured by its centreline, in photographs or a video frame by frame.

:func:`outline_files` measures every picture first and :func:`outline_to_files` writes ``CENTRELINE.csv`` and the
overlays only once every picture has a centreline, so that a picture in which no finger leaves the base stops the
command with one line naming it, and nothing is written.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dak.core.exceptions import DataError, UsageError

#: the columns of ``CENTRELINE.csv`` after ``image`` (a video: ``frame, time_s``)
CENTRELINE_COLUMNS = ["s_px", "u_px", "v_px", "tangent_deg", "width_px"]


@dataclass(frozen=True)
class Outlined:
    """What ``dak outline`` found: the rows of ``CENTRELINE.csv`` and the overlays ``(file name, PNG bytes)``."""

    table: Any
    overlays: list


def parse_base(text: str | tuple[float, float]) -> tuple[float, float]:
    """``--base U,V``: a pixel of the picture (u right, v down, the centre of the top-left pixel at 0, 0).

    Raises
    ------
    UsageError
        For anything but two finite numbers of 0 or more.
    """
    if isinstance(text, str):
        try:
            u, v = (float(p) for p in text.split(","))
        except ValueError:
            raise UsageError(f"--base must be a pixel U,V such as 570,285, not {text!r}") from None
    else:
        u, v = (float(p) for p in text)
    if not (math.isfinite(u) and math.isfinite(v) and u >= 0 and v >= 0):
        raise UsageError(f"--base must be a pixel of the picture (u, v >= 0), not {text!r}")
    return u, v


def _checked_toward(toward_deg: float | None) -> float | None:
    if toward_deg is not None and not math.isfinite(toward_deg):
        raise UsageError(f"--toward must be an angle in degrees, not {toward_deg!r}")
    return toward_deg


def outline_files(
    paths: list[Path],
    appearance: str,
    base_px: str | tuple[float, float],
    toward_deg: float | None = None,
    overlays: bool = False,
) -> Outlined:
    """The centreline of the finger leaving ``base_px`` in each photograph, or each frame of one video.

    Raises
    ------
    UsageError
        For a bad option, several videos, or a video with photographs.
    DataError
        Naming the picture (and a video's frame) where no finger of that look leaves the base, or a file that
        cannot be read.
    """
    import pandas as pd

    from dak.vision.centreline import centreline
    from dak.vision.images import read_image
    from dak.vision.overlay import centreline_overlay_png
    from dak.vision.video import is_video, read_frames, video_info

    base = parse_base(base_px)
    toward = _checked_toward(toward_deg)
    try:
        from dak.vision.colour import parse_appearance

        parse_appearance(appearance)
    except UsageError as exc:
        raise UsageError(f"--appearance: {exc}") from None
    videos = [p for p in paths if is_video(p)]
    frames_out, pictures = [], []
    if videos:
        if len(paths) > 1:
            raise UsageError(f"dak outline takes one video, or photographs, not both or several videos ({videos[0]})")
        path = Path(videos[0])
        info = video_info(path)
        last = None
        for k, image in enumerate(read_frames(path, ahead=8)):
            try:
                line = centreline(image, appearance, base, toward)
            except UsageError as exc:
                raise DataError(f"frame {k}: {exc}", path) from None
            table = line.table()
            table.insert(0, "time_s", float(info.times_s[k]))
            table.insert(0, "frame", k)
            frames_out.append(table)
            last = (k, image, line)
        if overlays and last is not None:
            title = f"{path.name}: frame {last[0]}, centreline {last[2].length_px:.0f} px"
            pictures.append((f"{path.stem}_centreline.png", centreline_overlay_png(last[1], last[2], base, title)))
        return Outlined(pd.concat(frames_out, ignore_index=True), pictures)
    for path in paths:
        image = read_image(path)
        try:
            line = centreline(image, appearance, base, toward)
        except UsageError as exc:
            raise DataError(str(exc), path) from None
        table = line.table()
        table.insert(0, "image", Path(path).name)
        frames_out.append(table)
        if overlays:
            title = f"{Path(path).name}: centreline {line.length_px:.0f} px"
            pictures.append((f"{Path(path).stem}_centreline.png", centreline_overlay_png(image, line, base, title)))
        del image
    return Outlined(pd.concat(frames_out, ignore_index=True), pictures)


def outline_to_files(
    paths: list[Path],
    appearance: str,
    base_px: str | tuple[float, float],
    output: Path,
    toward_deg: float | None = None,
    overlay_dir: Path | None = None,
) -> Outlined:
    """``dak outline``: :func:`outline_files`, then ``CENTRELINE.csv`` and the overlays (nothing before)."""
    from dak.core._files import writable_folder
    from dak.io.outputs import write_csv, write_pictures

    writable_folder(output)
    found = outline_files(paths, appearance, base_px, toward_deg, overlay_dir is not None)
    write_csv(found.table, output)
    write_pictures(overlay_dir, found.overlays)
    return found
