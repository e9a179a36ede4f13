"""What a photograph's set-up says: ``FRAME.json`` (the markers and the reference) and ``CAMERA.json`` (the lens).

``FRAME.json``::

    {"reference": {...}, "marker": {"diameter_mm": 2.0, "appearance": "220,40,40"}, "mirror": false}

with one of four references, the ones labs use:

- ``{"kind": "markers", "reference_mm": [x, y]}``: a marker R on the fixed base, whose coordinates
  are known; R and A0 fix a similarity (scale, rotation, translation), as the paper does (Figure 9d).
  The older form, ``"reference_mm"`` at the top level, means the same.
- ``{"kind": "checkerboard", "inner_corners": [cols, rows], "square_mm": s, "corner_mm": [x, y]}``: a
  checkerboard in the bending plane beside the finger. Its rows of inner corners run along the
  actuator's x axis and inner corner (i, j) sits at ``corner_mm + s (i, j)``; it fixes the whole
  perspective map (a homography), so a camera out of square costs no accuracy. A board looks the same
  turned half a turn: the orientation taken is the one that puts A0 at the geometry's ``base_mm``.
- ``{"kind": "points", "points_mm": [[x, y], ...], "appearance": "dark", "diameter_mm": d}``: four or
  more reference dots at known places (printed on the sheet under the finger, say), which give a
  homography too. They must differ from the markers in appearance, or in size by half as much again.
- ``{"kind": "tag", "id": 1, "side_mm": s, "centre_mm": [x, y], "angle_deg": 0, "dictionary": "auto"}``: a
  printed tag (ArUco or AprilTag, :mod:`dak.vision.tags`) of side ``s`` on the fixed base, its centre at
  ``centre_mm`` and its top edge, left to right as printed, along ``angle_deg`` (counter-clockwise from the actuator's
  x axis; 0 by default). Its side gives the scale and its edges the orientation: a similarity, as R and A0 give.

A finger without marks (``dak measure --markers outline``) needs no ``marker``, only a checkerboard or dots.

``mirror`` is true when the camera sees the bending plane from its other side, so that the finger,
which bends counter-clockwise in the actuator frame, bends clockwise in the photograph.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dak.core._files import NamedBytes, is_json_number
from dak.core.exceptions import DataError
from dak.vision.detection import parse_appearance

FRAME_KEYS = ("reference", "reference_mm", "marker", "mirror", "notes")
KINDS = ("markers", "checkerboard", "points", "tag")


@dataclass(frozen=True)
class Reference:
    """The object in the bending plane whose coordinates fix the map from the photograph to the plane."""

    kind: str
    reference_mm: tuple[float, float] | None = None  # markers: R
    inner_corners: tuple[int, int] | None = None  # checkerboard: (cols, rows)
    square_mm: float | None = None
    corner_mm: tuple[float, float] | None = None
    points_mm: tuple[tuple[float, float], ...] = ()  # points
    appearance: str | tuple[float, float, float] = "dark"
    diameter_mm: float | None = None
    tag_id: int | None = None  # tag: which tag, its side, its centre and its top edge's direction
    side_mm: float | None = None
    centre_mm: tuple[float, float] | None = None
    angle_deg: float = 0.0
    dictionary: str = "auto"


@dataclass(frozen=True)
class Frame:
    """How a photograph relates to the actuator frame (``FRAME.json``).

    Attributes
    ----------
    reference
        The reference (:class:`Reference`): markers R and A0, a checkerboard, or reference dots.
    diameter_mm
        The markers' diameter; NaN when ``FRAME.json`` has no ``marker`` (a finger without marks).
    appearance
        ``"dark"``, ``"bright"`` or an RGB colour (0..1).
    mirror
        True when the camera sees the bending plane from the other side.
    shape
        ``"round"`` (discs and beads, centred on their fitted outline) or ``"any"`` (tape bands, painted
        dots, stickers: regions of the look at their centroid, :mod:`dak.vision.regions`).
    """

    reference: Reference | tuple[float, float]
    diameter_mm: float
    appearance: str | tuple[float, float, float] = "dark"
    mirror: bool = False
    shape: str = "round"

    def __post_init__(self) -> None:
        if not isinstance(self.reference, Reference):  # Frame((x, y), d): R at (x, y), as before
            ref = tuple(float(v) for v in self.reference)
            object.__setattr__(self, "reference", Reference("markers", reference_mm=ref))

    @property
    def reference_mm(self) -> tuple[float, float] | None:
        """R, for the ``markers`` reference; None for the others."""
        return self.reference.reference_mm

    @property
    def has_markers(self) -> bool:
        """Whether ``FRAME.json`` describes markers (a ``marker`` object); a finger without marks has none."""
        return bool(np.isfinite(self.diameter_mm))

    @property
    def uses_r(self) -> bool:
        """Whether the photograph must show R (a ``markers`` reference): N + 2 markers, else N + 1."""
        return self.reference.kind == "markers"


def _pair(value: Any, name: str, source) -> tuple[float, float]:
    if not (isinstance(value, list) and len(value) == 2 and all(is_json_number(v) for v in value)):
        raise DataError(f"'{name}' must be a list of two finite numbers [x, y], not {value!r}", source)
    return float(value[0]), float(value[1])


def _appearance(value: Any, name: str, source):
    try:
        return parse_appearance(value)
    except ValueError:
        raise DataError(
            f'\'{name}\' must be "dark", "bright", "R,G,B" or [r, g, b] (0-255), not {value!r}', source
        ) from None


def _reference(raw: Any, source) -> Reference:
    if not isinstance(raw, dict):
        raise DataError("'reference' must be an object with a 'kind' (markers, checkerboard, points or tag)", source)
    kind = raw.get("kind")
    if kind not in KINDS:
        raise DataError(f"'reference.kind' must be one of {', '.join(KINDS)}, not {kind!r}", source)
    allowed = {
        "markers": ("kind", "reference_mm"),
        "checkerboard": ("kind", "inner_corners", "square_mm", "corner_mm"),
        "points": ("kind", "points_mm", "appearance", "diameter_mm"),
        "tag": ("kind", "id", "side_mm", "centre_mm", "angle_deg", "dictionary"),
    }[kind]
    unknown = [k for k in raw if k not in allowed]
    if unknown:
        raise DataError(f"unknown key 'reference.{unknown[0]}' for kind {kind} (allowed: {', '.join(allowed)})", source)
    if kind == "markers":
        return Reference("markers", reference_mm=_pair(raw.get("reference_mm"), "reference.reference_mm", source))
    if kind == "checkerboard":
        corners = raw.get("inner_corners")
        if not (
            isinstance(corners, list)
            and len(corners) == 2
            and all(isinstance(v, int) and not isinstance(v, bool) and v >= 2 for v in corners)
        ):
            raise DataError(
                f"'reference.inner_corners' must be two whole numbers [cols, rows], each 2 or more, not {corners!r}",
                source,
            )
        square = raw.get("square_mm")
        if not (is_json_number(square) and square > 0):
            raise DataError(f"'reference.square_mm' must be a positive number, not {square!r}", source)
        return Reference(
            "checkerboard",
            inner_corners=(corners[0], corners[1]),
            square_mm=float(square),
            corner_mm=_pair(raw.get("corner_mm"), "reference.corner_mm", source),
        )
    if kind == "tag":
        return _tag_reference(raw, source)
    points = raw.get("points_mm")
    if not isinstance(points, list):
        raise DataError("'reference.points_mm' must be a list of [x, y] points", source)
    pts = tuple(_pair(p, f"reference.points_mm[{k}]", source) for k, p in enumerate(points))
    if len(pts) < 4:
        raise DataError(f"'reference.points_mm' has {len(pts)} points; a homography needs 4 or more", source)
    d = raw.get("diameter_mm")
    if not (is_json_number(d) and d > 0):
        raise DataError(f"'reference.diameter_mm' must be a positive number, not {d!r}", source)
    look = _appearance(raw.get("appearance", "dark"), "reference.appearance", source)
    return Reference("points", points_mm=pts, appearance=look, diameter_mm=float(d))


def _tag_reference(raw: dict, source) -> Reference:
    from dak.vision.tags import dictionary_names

    tag_id = raw.get("id")
    if not (isinstance(tag_id, int) and not isinstance(tag_id, bool) and tag_id >= 0):
        raise DataError(f"'reference.id' must be the tag's id, a whole number of 0 or more, not {tag_id!r}", source)
    side = raw.get("side_mm")
    if not (is_json_number(side) and side > 0):
        raise DataError(f"'reference.side_mm' must be the tag's printed side, a positive number, not {side!r}", source)
    angle = raw.get("angle_deg", 0.0)
    if not is_json_number(angle):
        raise DataError(f"'reference.angle_deg' must be a number of degrees, not {angle!r}", source)
    dictionary = raw.get("dictionary", "auto")
    if not (isinstance(dictionary, str) and (dictionary == "auto" or dictionary.upper() in dictionary_names())):
        raise DataError(
            f"'reference.dictionary' must be \"auto\" or one of {', '.join(dictionary_names())}, not {dictionary!r}",
            source,
        )
    return Reference(
        "tag",
        centre_mm=_pair(raw.get("centre_mm"), "reference.centre_mm", source),
        tag_id=tag_id,
        side_mm=float(side),
        angle_deg=float(angle),
        dictionary=dictionary if dictionary == "auto" else dictionary.upper(),
    )


def frame_from_dict(raw: Any, source: str | Path | None = None) -> Frame:
    """Validate a ``FRAME.json`` document (see the module's docstring for its forms).

    Raises
    ------
    DataError
        Naming ``source`` and the key at fault.
    """
    if not isinstance(raw, dict):
        raise DataError("the frame must be a JSON object with 'reference' (or 'reference_mm') and 'marker'", source)
    unknown = [k for k in raw if k not in FRAME_KEYS]
    if unknown:
        raise DataError(f"unknown key '{unknown[0]}' (allowed: {', '.join(FRAME_KEYS)})", source)
    if ("reference" in raw) == ("reference_mm" in raw):
        raise DataError(
            "give either 'reference' (an object with a 'kind') or the older 'reference_mm' [x, y], not "
            + ("both" if "reference" in raw else "neither"),
            source,
        )
    if "reference" in raw:
        reference = _reference(raw["reference"], source)
    else:
        reference = Reference("markers", reference_mm=_pair(raw["reference_mm"], "reference_mm", source))
    marker = raw.get("marker")
    mirror = raw.get("mirror", False)
    if not isinstance(mirror, bool):
        raise DataError(f"'mirror' must be true or false, not {mirror!r}", source)
    if marker is None and reference.kind != "markers":  # a finger without marks: the board or the dots alone
        return Frame(reference, float("nan"), "dark", mirror)
    if not isinstance(marker, dict):
        raise DataError("missing object 'marker' with 'diameter_mm' and 'appearance'", source)
    d = marker.get("diameter_mm")
    if not is_json_number(d) or d <= 0:
        raise DataError(f"'marker.diameter_mm' must be a positive number, not {d!r}", source)
    look = _appearance(marker.get("appearance", "dark"), "marker.appearance", source)
    shape = marker.get("shape", "round")
    if shape not in ("round", "any"):
        raise DataError(f'\'marker.shape\' must be "round" or "any", not {shape!r}', source)
    unknown_marker = [k for k in marker if k not in ("diameter_mm", "appearance", "shape")]
    if unknown_marker:
        raise DataError(f"unknown key 'marker.{unknown_marker[0]}' (allowed: diameter_mm, appearance, shape)", source)
    if reference.kind == "points" and reference.appearance == look:
        ratio = reference.diameter_mm / float(d)
        if 1 / 1.5 < ratio < 1.5:
            raise DataError(
                "the reference dots look like the markers (same appearance, diameters within a factor 1.5): "
                "give them another appearance or size, so that the two can be told apart",
                source,
            )
    return Frame(reference, float(d), look, mirror, shape)


def load_frame(path: str | Path | NamedBytes) -> Frame:
    """Read and check ``FRAME.json`` (a path, or a :class:`~dak.core.NamedBytes` held in memory)."""
    from dak.core._files import as_file, read_json

    return frame_from_dict(read_json(as_file(path), "frame"), path)


@dataclass(frozen=True)
class Lens:
    """A calibrated camera (``CAMERA.json``, from ``dak calibrate-camera``): OpenCV's pinhole and distortion model.

    Attributes
    ----------
    image_size_px
        ``(width, height)`` of the photographs it was calibrated on.
    camera_matrix
        ``K``, 3 x 3.
    dist_coeffs
        ``(k1, k2, p1, p2, k3)``.
    rms_px
        The calibration's RMS reprojection error.
    """

    image_size_px: tuple[int, int]
    camera_matrix: np.ndarray
    dist_coeffs: np.ndarray
    rms_px: float = float("nan")

    def check_size(self, shape: tuple[int, ...], source) -> None:
        """A photograph of another size than the calibration's is refused: the lens model would not fit it."""
        h, w = shape[:2]
        if (w, h) != tuple(self.image_size_px):
            cw, ch = self.image_size_px
            raise DataError(
                f"the camera file is for {cw} x {ch} photographs, this one is {w} x {h}: calibrate with "
                "board photographs of the same size (and orientation)",
                source,
            )

    def undistort(self, points_px: np.ndarray) -> np.ndarray:
        """Image points ``(n, 2)`` as a distortion-free pinhole with the same ``K`` would have seen them."""
        import cv2

        pts = np.asarray(points_px, dtype=np.float64).reshape(-1, 1, 2)
        if len(pts) == 0:
            return np.empty((0, 2))
        criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-10)
        out = cv2.undistortPoints(
            pts, self.camera_matrix, self.dist_coeffs, R=None, P=self.camera_matrix, criteria=criteria
        )
        return out.reshape(-1, 2)

    def distort(self, points_px: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`undistort`: where undistorted points appear in the photograph."""
        p = np.asarray(points_px, dtype=float)
        k1, k2, p1, p2, k3 = (list(self.dist_coeffs) + [0.0] * 5)[:5]
        f, c = np.array([self.camera_matrix[0, 0], self.camera_matrix[1, 1]]), self.camera_matrix[:2, 2]
        x, y = ((p - c) / f).T
        r2 = x * x + y * y
        radial = 1 + k1 * r2 + k2 * r2**2 + k3 * r2**3
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        return np.column_stack([xd, yd]) * f + c

    def to_dict(self) -> dict:
        """The camera file's keys, at the precision a calibration carries (its RMS is a few hundredths of a pixel):
        the matrix to 1e-4 px, the distortion to 6 significant digits, so that another CPU's last digits in the
        optimiser rarely reach the file (:mod:`dak.io.precision`)."""
        from dak.io.precision import round_decimals, round_significant

        w, h = self.image_size_px
        return {
            "image_size_px": [int(w), int(h)],
            "camera_matrix": [round_decimals(row, 4).tolist() for row in np.asarray(self.camera_matrix, dtype=float)],
            "dist_coeffs": round_significant(np.asarray(self.dist_coeffs, dtype=float).ravel(), 6).tolist(),
            "rms_px": float(round_decimals([self.rms_px], 6)[0]),
        }


def lens_from_dict(raw: Any, source: str | Path | None = None) -> Lens:
    """Validate a ``CAMERA.json`` document."""
    if not isinstance(raw, dict):
        raise DataError("the camera file must be a JSON object (as dak calibrate-camera writes it)", source)
    size = raw.get("image_size_px")
    if not (isinstance(size, list) and len(size) == 2 and all(isinstance(v, int) and v > 0 for v in size)):
        raise DataError(f"'image_size_px' must be [width, height] in whole pixels, not {size!r}", source)
    matrix = raw.get("camera_matrix")
    try:
        K = np.array(matrix, dtype=float)
    except (TypeError, ValueError):
        K = np.zeros(0)
    if K.shape != (3, 3) or not np.isfinite(K).all() or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise DataError("'camera_matrix' must be a 3 x 3 matrix of numbers with positive focal lengths", source)
    dist = raw.get("dist_coeffs")
    try:
        D = np.array(dist, dtype=float).ravel()
    except (TypeError, ValueError):
        D = np.zeros(0)
    if D.size not in (4, 5, 8) or not np.isfinite(D).all():
        raise DataError("'dist_coeffs' must be 4, 5 or 8 numbers (k1, k2, p1, p2[, k3...])", source)
    rms = raw.get("rms_px", float("nan"))
    return Lens((size[0], size[1]), K, D, float(rms) if is_json_number(rms) else float("nan"))


def load_lens(path: str | Path | NamedBytes) -> Lens:
    """Read and check ``CAMERA.json`` (a path, or a :class:`~dak.core.NamedBytes` held in memory)."""
    from dak.core._files import as_file, read_json

    return lens_from_dict(read_json(as_file(path), "camera"), path)
