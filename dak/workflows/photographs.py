"""Photographs measured one at a time and fixed by hand: what the web app's page 3 does.

:class:`PhotographSession` checks every input as ``dak measure`` does, then measures each photograph
as ``dak measure`` measures it (the same :func:`dak.vision.measure.measure_image`, the same
:data:`~dak.workflows.measuring.LINK_TOLERANCE_MM`). When a marker is placed by hand
(:meth:`PhotographSession.place`) only that photograph is measured again, from its clicked points, as
``dak measure --points`` would; its tables (:meth:`PhotographSession.tables`) and its
``POINTS.csv`` (:meth:`PhotographSession.points_csv`) are then what ``dak measure`` writes for the same
files, byte for byte.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dak.core._files import FileLike, file_name
from dak.core.exceptions import DataError
from dak.workflows.measuring import LINK_TOLERANCE_MM


@dataclass
class Shot:
    """One photograph's measurement, or why it failed, and the centres it was measured from.

    Attributes
    ----------
    name, pressure_bar
        The photograph's file name and its pressure (bar).
    result
        The :class:`~dak.vision.measurement.Measurement`, or ``None`` when it failed.
    error
        The :class:`~dak.core.exceptions.DataError` that refused it, or ``None``.
    centres_px
        ``(n, 2)`` pixel centres: the named markers (R?, A0..AN) when measured, else the clicked points or
        the markers detected.
    clicked
        Whether it was measured from clicked points.
    marker_names
        The names a click can place: R (when the frame uses it), A0..AN.
    """

    name: str
    pressure_bar: float
    result: Any = None
    error: DataError | None = None
    centres_px: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    clicked: bool = False
    marker_names: list[str] = field(default_factory=list)


def shot_picture(
    image: np.ndarray,
    shot: Shot,
    max_width_px: int = 960,
    named_rgb: tuple[int, int, int] = (230, 159, 0),
    clicked_rgb: tuple[int, int, int] = (0, 114, 178),
) -> tuple[bytes, float]:
    """The photograph with its markers circled and named (``clicked_rgb`` when measured from clicked points), or the
    marks found circled in red when it could not be measured; as PNG at most ``max_width_px`` wide, and the scale
    (:func:`dak.vision.overlay.marks_png`: the photograph's own pixels, so that a click names one)."""
    from dak.vision.overlay import marks_png

    if shot.result is not None:
        colour = clicked_rgb if shot.clicked else named_rgb
        return marks_png(image, shot.centres_px, shot.marker_names, colour, max_width_px)
    return marks_png(image, shot.centres_px if shot.centres_px is not None else [], None, (200, 0, 0), max_width_px)


class PhotographSession:
    """Every input of ``dak measure`` checked once; then photographs measured one at a time.

    Parameters
    ----------
    images_path, geometry_path, frame_path, camera_path
        As ``dak measure IMAGES.csv --geometry --frame [--camera]`` takes them: paths, or
        :class:`~dak.core.NamedBytes` held in memory (the app's uploads), named in errors as files are.
    link_tolerance_mm
        As ``--link-tolerance-mm`` (its default, :data:`~dak.workflows.measuring.LINK_TOLERANCE_MM`).
    photographs
        The photographs held in memory, by file name, which ``IMAGES.csv`` names (the app's uploads: nothing is
        written to disk); None: files beside ``IMAGES.csv``.

    Raises
    ------
    DataError
        For a malformed file, naming it (and the row and column where they apply).
    """

    def __init__(
        self,
        images_path: FileLike,
        geometry_path: FileLike,
        frame_path: FileLike,
        camera_path: FileLike | None = None,
        link_tolerance_mm: float | None = LINK_TOLERANCE_MM,
        photographs: Mapping[str, bytes] | None = None,
    ) -> None:
        from dak.io.inputs import load_geometry, load_images_table
        from dak.vision.frame import load_frame, load_lens

        self.geometry = load_geometry(geometry_path)
        self.frame = load_frame(frame_path)
        self.lens = load_lens(camera_path) if camera_path is not None else None
        self.table = load_images_table(images_path, photographs)
        self.link_tolerance_mm = link_tolerance_mm
        self.rows = {file_name(row.image): row for row in self.table.itertuples(index=False)}
        self.marker_names = (["R"] if self.frame.uses_r else []) + [
            f"A{i}" for i in range(self.geometry.n_chambers + 1)
        ]
        self.points: dict[str, np.ndarray] = {}  # photograph name -> clicked centres (n, 2)
        self.shots: dict[str, Shot] = {}
        #: ``(base_px, appearance, toward_deg)``: every photograph measured by the finger's outline, as
        #: ``dak measure --markers outline --base U,V --appearance A [--toward DEG]`` (a finger without marks), in
        #: place of markers; None: markers
        self.outline: tuple[tuple[float, float], Any, float | None] | None = None

    def measure(self, name: str) -> tuple[Shot, np.ndarray]:
        """Measure one photograph (from its clicked points when it has any): its :class:`Shot`, and the image read.

        Raises
        ------
        DataError
            When the photograph cannot be read (naming it). A photograph that is read but cannot be
            measured is not an error here: its shot carries the error, and the markers found.
        """
        from dak.vision.detection import detect
        from dak.vision.images import read_image
        from dak.vision.measure import measure_image

        row = self.rows[name]
        image = read_image(row.image)
        if self.outline is not None:
            return self._by_outline(name, row, image), image
        clicked = self.points.get(name)
        shot = Shot(name, float(row.pressure_bar), clicked=clicked is not None, marker_names=list(self.marker_names))
        try:
            shot.result = measure_image(
                image,
                self.geometry,
                self.frame,
                name,
                link_tolerance_mm=self.link_tolerance_mm,
                lens=self.lens,
                points_px=clicked,
            )
            named = ([shot.result.reference_px] if shot.result.reference_px is not None else []) + shot.result.chain_px
            shot.centres_px = np.array([(d.u_px, d.v_px) for d in named], dtype=float)
        except DataError as exc:
            shot.error = exc
            if clicked is not None:
                shot.centres_px = np.asarray(clicked, dtype=float)
            else:
                shot.centres_px = np.array(
                    [(d.u_px, d.v_px) for d in detect(image, self.frame.appearance)], dtype=float
                )
            shot.centres_px = shot.centres_px.reshape(-1, 2)
        self.shots[name] = shot
        return shot, image

    def _by_outline(self, name: str, row: Any, image: np.ndarray) -> Shot:
        """One photograph measured by the finger's outline (:func:`dak.vision.measure.measure_outline`): its joints
        A0..AN as the centres, or the base alone when it was refused."""
        from dak.vision.measure import measure_outline

        base, look, toward = self.outline  # type: ignore[misc]
        names = [f"A{i}" for i in range(self.geometry.n_chambers + 1)]
        shot = Shot(name, float(row.pressure_bar), marker_names=names)
        try:
            shot.result = measure_outline(image, self.geometry, self.frame, base, look, toward, name, self.lens)
            shot.centres_px = np.array([(d.u_px, d.v_px) for d in shot.result.chain_px], dtype=float)
        except DataError as exc:
            shot.error = exc
            shot.centres_px = np.array([base], dtype=float)
        self.shots[name] = shot
        return shot

    def picked_colour(self, name: str, u_px: float, v_px: float) -> tuple[float, float, float]:
        """The colour (sRGB, 0..1) of the mark under ``(u_px, v_px)`` of photograph ``name``, as ``pick:U,V`` takes
        it (:func:`dak.vision.colour.picked_colour`).

        Raises
        ------
        DataError
            When the photograph cannot be read.
        UsageError
            A grey photograph, or a pixel outside it.
        """
        from dak.vision.colour import picked_colour
        from dak.vision.images import read_image

        return picked_colour(read_image(self.rows[name].image), u_px, v_px)

    def place(self, name: str, marker: str, u_px: float, v_px: float) -> tuple[Shot, np.ndarray]:
        """Put ``marker`` of photograph ``name`` at ``(u_px, v_px)`` and measure that photograph again.

        A measured photograph's named centres become its clicked points with this one moved; a photograph
        that failed gets this point added to the centres it had (its detections, or earlier clicks). The
        other photographs are not measured again.
        """
        shot = self.shots[name]
        centres = np.array(shot.centres_px, dtype=float).reshape(-1, 2)
        if shot.result is not None and marker in shot.marker_names:
            centres[shot.marker_names.index(marker)] = (u_px, v_px)
        else:
            centres = np.vstack([centres, [(u_px, v_px)]])
        from dak.io.precision import column_decimals, round_decimals

        # as POINTS.csv carries them, so that dak measure --points POINTS.csv measures the same centres
        self.points[name] = round_decimals(centres.ravel(), column_decimals("u_px")).reshape(-1, 2)
        return self.measure(name)

    def tables(self) -> Any:
        """The tables ``dak measure`` writes (:class:`~dak.vision.measure.MeasuredPhotographs`), once every
        photograph is measured without error; ``None`` before."""
        from dak.vision.measure import photograph_tables
        from dak.workflows.measuring import as_written

        if set(self.shots) != set(self.rows) or any(s.error for s in self.shots.values()):
            return None
        shots = [(self.shots[name].result, row) for name, row in self.rows.items()]
        return as_written(photograph_tables(shots, self.geometry, self.frame), self.table.attrs["has_trial"])

    def points_csv(self) -> str | None:
        """The clicked points as ``dak measure --points POINTS.csv`` reads them, or ``None`` when none was placed."""
        import pandas as pd

        from dak.io.outputs import csv_text

        if not self.points:
            return None
        rows = [(name, u, v) for name, centres in sorted(self.points.items()) for u, v in centres]
        return csv_text(pd.DataFrame(rows, columns=["image", "u_px", "v_px"]))

    def files(self, measured: Any = None) -> dict[str, bytes]:
        """``markers.csv`` and ``angles.csv`` as ``dak measure -o markers.csv --angles-out angles.csv`` writes them
        (with ``--points POINTS.csv``, and that ``POINTS.csv``, once a marker was placed); none before every
        photograph is measured. ``measured`` is :meth:`tables`, when the caller has it already."""
        from dak.io.outputs import csv_text

        measured = self.tables() if measured is None else measured
        if measured is None:
            return {}
        out = {"markers.csv": csv_text(measured.markers).encode(), "angles.csv": csv_text(measured.angles).encode()}
        points = self.points_csv()
        if points is not None:
            out["POINTS.csv"] = points.encode()
        return out
