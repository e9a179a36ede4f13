"""Printed square tags (ArUco and AprilTag) found by ``cv2.aruco``: each tag's id, centre and in-plane rotation.

A lab that prints tags puts few on a finger: one on the base, one on the tip cap. Each tag is found by OpenCV's
ArUco detector (``cv2.aruco.ArucoDetector``); its corners are then refined as where its four edges meet
(:func:`refine_corners`): each edge is where the picture crosses halfway from the tag's black border to the white
around it, along many short profiles across it, and a line is fitted through those points. OpenCV's own
refinements were each off on drawn tags of known corners: ``CORNER_REFINE_SUBPIX`` by up to 1.4 deg in rotation,
``CORNER_REFINE_CONTOUR`` by 1 px in side (its contour runs half a pixel inside), ``CORNER_REFINE_APRILTAG`` by
0.4 px in both u and v. Its centre is the mean of its four corners; its rotation is the direction of its top edge (corner 0 to corner 1),
averaged with the other three edges turned onto it, in degrees counter-clockwise from +u as seen, with v up, as
:func:`dak.vision.outline`'s tangents and ``dak outline``'s are. The difference of two tags' rotations is the angle
the finger turned between them, whatever the camera's roll.

``dictionary="auto"`` tries the common dictionaries (:data:`DICTIONARIES`) and keeps the one that finds the most
tags in the picture (the first, on a tie), so that a user need not know which family was printed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dak.core.exceptions import UsageError

#: the dictionaries ``"auto"`` tries, most common first: the 4x4 to 7x7 ArUco families (their largest sets, which
#: hold the smaller ones' codes as their first ids), the original ArUco and AprilTag 36h11
DICTIONARIES = (
    "4X4_50",
    "4X4_1000",
    "5X5_1000",
    "6X6_1000",
    "7X7_1000",
    "ARUCO_ORIGINAL",
    "APRILTAG_36H11",
)


@dataclass(frozen=True)
class Tag:
    """A printed tag found in a picture: its ``id`` in ``dictionary``, its centre ``(u_px, v_px)``, its rotation
    ``angle_deg`` (counter-clockwise from +u as seen, v up) and its mean side ``side_px``; ``corners_px`` is
    ``(4, 2)``, in the tag's own order (top-left, top-right, bottom-right, bottom-left as printed)."""

    id: int
    u_px: float
    v_px: float
    angle_deg: float
    side_px: float
    dictionary: str
    corners_px: np.ndarray = field(repr=False, compare=False)

    def row(self) -> dict:
        """The tag as a row of ``DETECTIONS.csv``."""
        return {
            "id": self.id,
            "u_px": self.u_px,
            "v_px": self.v_px,
            "angle_deg": self.angle_deg,
            "side_px": self.side_px,
            "dictionary": self.dictionary,
        }


def dictionary_names() -> tuple[str, ...]:
    """Every dictionary ``cv2.aruco`` offers, as :func:`detect_tags` takes them (any case: ``"4x4_50"``)."""
    import cv2

    return tuple(sorted({n[5:].upper() for n in dir(cv2.aruco) if n.startswith("DICT_")}))


def _detector(name: str):
    import cv2

    found = {n[5:].upper(): n for n in dir(cv2.aruco) if n.startswith("DICT_")}
    if name.upper() not in found:
        raise UsageError(f"the tag dictionary must be auto or one of {', '.join(dictionary_names())}, not {name!r}")
    parameters = cv2.aruco.DetectorParameters()
    parameters.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, found[name.upper()]))
    return cv2.aruco.ArucoDetector(dictionary, parameters)


def parse_tags(appearance: str) -> str | None:
    """The dictionary an appearance names for printed tags: ``"aruco"`` is ``"auto"``, ``"aruco:4X4_50"`` that one;
    None for any other appearance.

    Raises
    ------
    UsageError
        For ``"aruco:NAME"`` with a name ``cv2.aruco`` does not have.
    """
    text = str(appearance).strip()
    if text.lower() == "aruco":
        return "auto"
    if text.lower().startswith("aruco:"):
        name = text.split(":", 1)[1].strip()
        _detector(name)
        return name.upper()
    return None


def tag_angle_deg(corners_px: np.ndarray) -> float:
    """A tag's in-plane rotation from its corners (top-left, top-right, bottom-right, bottom-left as printed): the
    mean direction of its four edges, each turned onto the top edge's, counter-clockwise from +u as seen, v up."""
    c = np.asarray(corners_px, np.float64)
    # in picture coordinates (v down): the top and bottom edges run along the tag's x axis, the left and right
    # edges along its y axis, which turned by -90 deg as seen is the x axis: (du, dv) -> (dv, -du)
    along = [c[1] - c[0], c[2] - c[3]]
    down = [c[3] - c[0], c[2] - c[1]]
    edges = along + [np.array([d[1], -d[0]]) for d in down]
    unit = np.array([e / max(float(np.hypot(*e)), 1e-12) for e in edges]).mean(axis=0)
    return float(math.degrees(math.atan2(-unit[1], unit[0])))  # v up


#: the profiles across an edge reach this share of a cell (the border's width) either side of it
PROFILE_CELLS = 0.45
#: an edge's crossing points farther than this (px) from their line are left out, and the line fitted again
EDGE_OUTLIER_PX = 0.5


def _edge_points(grey: np.ndarray, a: np.ndarray, b: np.ndarray, cell_px: float) -> np.ndarray:
    """Where the picture crosses halfway from dark (inside) to light (outside) across the edge ``a -> b`` of a tag
    whose corners run clockwise as seen: ``(n, 2)`` points, from profiles along the middle 70 % of the edge."""
    import cv2

    length = float(np.hypot(*(b - a)))
    along = (b - a) / max(length, 1e-9)
    outward = np.array([along[1], -along[0]])  # clockwise as seen, v down: the outside is to the left of a -> b
    reach = PROFILE_CELLS * cell_px
    steps = np.arange(-reach, reach + 1e-9, 0.25)
    at = np.linspace(0.15, 0.85, max(8, int(length / 2)))
    base = a + at[:, None] * (b - a)
    xy = base[:, None, :] + steps[None, :, None] * outward
    map_x, map_y = xy[..., 0].astype(np.float32), xy[..., 1].astype(np.float32)
    profiles = cv2.remap(grey, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE).astype(np.float64)
    k = max(2, len(steps) // 6)
    dark, light = profiles[:, :k].mean(axis=1), profiles[:, -k:].mean(axis=1)
    points = []
    for p, lo, hi, origin in zip(profiles, dark, light, base):
        if hi - lo < 0.1 * 255:
            continue
        half = (lo + hi) / 2
        above = np.flatnonzero(p >= half)
        if not len(above) or above[0] == 0:
            continue
        j = int(above[0])
        s = steps[j - 1] + (half - p[j - 1]) / max(p[j] - p[j - 1], 1e-9) * (steps[j] - steps[j - 1])
        points.append(origin + s * outward)
    return np.array(points).reshape(-1, 2)


def _fit_line(points: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """A point on the line through ``points`` and its direction (total least squares), refitted without the points
    farther than :data:`EDGE_OUTLIER_PX` from it; None with fewer than 4 points."""
    keep = np.ones(len(points), bool)
    for _ in range(2):
        if keep.sum() < 4:
            return None
        centre = points[keep].mean(axis=0)
        _, _, vt = np.linalg.svd(points[keep] - centre)
        direction = vt[0]
        normal = np.array([-direction[1], direction[0]])
        keep = np.abs((points - centre) @ normal) <= EDGE_OUTLIER_PX
    return centre, direction


def refine_corners(grey: np.ndarray, corners_px: np.ndarray, cells: int) -> np.ndarray:
    """A tag's corners where its edges meet (see the module); ``corners_px`` as found (clockwise as seen), ``cells``
    the tag's side in cells, its black border included. The corners are returned as they are when an edge cannot be
    fitted (too little contrast, or off the picture)."""
    c = np.asarray(corners_px, np.float64)
    cell = float(np.hypot(*(np.roll(c, -1, axis=0) - c).T).mean()) / cells
    lines = []
    for i in range(4):
        line = _fit_line(_edge_points(grey, c[i], c[(i + 1) % 4], cell))
        if line is None:
            return c
        lines.append(line)
    out = np.empty_like(c)
    for i in range(4):  # corner i is where edge i - 1 (ending there) meets edge i (starting there)
        (p, d), (q, e) = lines[i - 1], lines[i]
        system = np.column_stack([d, -e])
        if abs(np.linalg.det(system)) < 1e-9:
            return c
        t, _ = np.linalg.solve(system, q - p)
        out[i] = p + t * d
    if np.max(np.hypot(*(out - c).T)) > 0.5 * cell:  # the edges found are not this tag's
        return c
    return out


def detect_tags(image: np.ndarray, dictionary: str = "auto") -> list[Tag]:
    """Every printed tag in a picture (see the module), sorted by id, then top to bottom.

    Parameters
    ----------
    image
        ``(H, W)`` grey or ``(H, W, 3)`` RGB, float in 0..1 or 8-bit.
    dictionary
        ``"auto"`` (:data:`DICTIONARIES`, the one finding the most tags), or a name of :func:`dictionary_names`.

    Raises
    ------
    UsageError
        For a dictionary that is not one of those.
    """
    import cv2

    grey = np.asarray(image)
    if grey.dtype != np.uint8:
        grey = np.round(np.clip(grey.astype(np.float32), 0.0, 1.0) * 255).astype(np.uint8)
    if grey.ndim == 3:
        grey = cv2.cvtColor(np.ascontiguousarray(grey), cv2.COLOR_RGB2GRAY)
    names = DICTIONARIES if dictionary == "auto" else (dictionary.upper(),)
    best: list[Tag] = []
    for name in names:
        detector = _detector(name)
        corners, ids, _ = detector.detectMarkers(grey)
        if ids is None:
            continue
        cells = detector.getDictionary().markerSize + 2
        tags = []
        for quad, tag_id in zip(corners, ids.ravel()):
            c = refine_corners(grey, quad.reshape(4, 2), cells)
            sides = np.hypot(*(np.roll(c, -1, axis=0) - c).T)
            u, v = c.mean(axis=0)
            tags.append(Tag(int(tag_id), float(u), float(v), tag_angle_deg(c), float(sides.mean()), name, c))
        if len(tags) > len(best):
            best = tags
    return sorted(best, key=lambda t: (t.id, round(t.v_px), round(t.u_px)))


def relative_angle_deg(a: float, b: float) -> float:
    """``b - a`` in degrees, wrapped into [-180, 180)."""
    return (b - a + 180.0) % 360.0 - 180.0


#: the columns of ``DETECTIONS.csv`` for tags, after ``image`` (or a video's ``frame, time_s``)
TAG_COLUMNS = ["id", "u_px", "v_px", "angle_deg", "side_px", "dictionary"]
