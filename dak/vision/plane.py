"""From pixels to the bending plane: the map a reference fixes, and the checkerboard and lens behind it (OpenCV).

A photograph's pixels reach the actuator frame in two steps. The lens, when a ``CAMERA.json`` is
given, is undone first (``cv2.undistortPoints``); then a plane-to-plane map applies: a similarity
for the ``markers`` reference (R and A0, the paper's scale factor f_k, a rotation and a translation),
or a homography (``cv2.findHomography``) for a checkerboard (``cv2.findChessboardCornersSB``) or four
or more reference dots, which corrects a camera out of square as well. Each reference leaves some
orientations open (a board turned half a turn looks the same); :func:`board_maps` and :func:`dot_maps` give them
all, and the finger decides (:mod:`dak.vision.identify`).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dak.core.exceptions import DataError
from dak.vision.frame import Lens, Reference

#: the reduced copy a board is searched in, long side (px); corners are then refined at full resolution
BOARD_SEARCH_SIDE_PX = 1600


@dataclass(frozen=True)
class PlaneMap:
    """Image pixels to the bending plane (mm): the lens undone, then a homography.

    Attributes
    ----------
    homography
        ``3 x 3``, undistorted pixel ``(u, v, 1)`` to plane ``(x, y, 1)``.
    lens
        The calibrated camera, or None (the photograph taken as distortion-free).
    kind
        ``"similarity"`` (from R and A0) or ``"homography"`` (from a board or dots).
    residual_px
        RMS distance (px) between the reference's points as detected and as the map puts them; NaN
        for a similarity, which two points fix exactly.
    right_handed
        Whether the plane's x -> y turns counter-clockwise as seen in the photograph (the plane seen
        from the front, not mirrored).
    """

    homography: np.ndarray
    lens: Lens | None = None
    kind: str = "homography"
    residual_px: float = float("nan")
    right_handed: bool = True

    def undistort(self, points_px: np.ndarray) -> np.ndarray:
        """Photograph pixels ``(n, 2)`` with the lens's distortion removed (themselves, without a lens)."""
        p = np.asarray(points_px, dtype=float).reshape(-1, 2)
        return self.lens.undistort(p) if self.lens is not None else p

    def to_mm(self, points_px: np.ndarray) -> np.ndarray:
        """Photograph pixels ``(n, 2)`` to plane mm ``(n, 2)``."""
        return _apply(self.homography, self.undistort(points_px))

    def px_per_mm(self, at_mm: np.ndarray, step_mm: float = 1e-3) -> np.ndarray:
        """The map's Jacobian at a plane point: ``(2, 2)``, column j the picture's (u, v) change per mm along axis j
        (lens included; a central difference of :meth:`to_pixels`)."""
        at = np.asarray(at_mm, dtype=float)
        e = np.eye(2) * step_mm
        p = self.to_pixels(np.vstack([at + e[0], at - e[0], at + e[1], at - e[1]]))
        return np.column_stack([p[0] - p[1], p[2] - p[3]]) / (2 * step_mm)

    def to_pixels(self, points_mm: np.ndarray) -> np.ndarray:
        """Plane points ``(..., 2)`` back to photograph ``(u, v)``, lens included: the inverse of :meth:`to_mm`."""
        p = np.asarray(points_mm, dtype=float)
        flat = _apply(np.linalg.inv(self.homography), p.reshape(-1, 2))
        if self.lens is not None:
            flat = self.lens.distort(flat)
        return flat.reshape(p.shape)

    def scale_px_per_mm(self, at_mm: np.ndarray) -> float:
        """Pixels per millimetre near a plane point (the local f_k; it varies across a tilted view)."""
        at = np.asarray(at_mm, dtype=float)
        px = self.to_pixels(np.array([at, at + [1.0, 0.0], at + [0.0, 1.0]]))
        du, dv = px[1] - px[0], px[2] - px[0]
        return float(math.sqrt(abs(du[0] * dv[1] - du[1] * dv[0])))


def _apply(h: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points ``(..., 2)`` through the homography ``h``: ``cv2.perspectiveTransform``, as ``(n, 2)``."""
    import cv2

    p = np.asarray(points, dtype=np.float64).reshape(-1, 1, 2)
    if not len(p):
        return np.empty((0, 2))
    return cv2.perspectiveTransform(p, np.asarray(h, dtype=np.float64)).reshape(-1, 2)


def _handedness(h: np.ndarray, at_px: np.ndarray) -> bool:
    """Whether the plane's x -> y is counter-clockwise in the image (y up) near ``at_px``, under ``h`` (px -> mm)."""
    inv = np.linalg.inv(h)
    at = _apply(h, at_px.reshape(1, 2))[0]
    p = _apply(inv, np.array([at, at + [1.0, 0.0], at + [0.0, 1.0]]))
    ex, ey = p[1] - p[0], p[2] - p[0]
    # in (u, -v) coordinates, the image seen with y up
    return float(ex[0] * -ey[1] - (-ex[1]) * ey[0]) > 0


def similarity(r_px: np.ndarray, a0_px: np.ndarray, r_mm, a0_mm, mirror: bool, lens: Lens | None = None) -> PlaneMap:
    """The similarity (with a reflection when ``mirror``) that puts R and A0 at their coordinates (Figure 9d)."""
    pts = np.array([r_px, a0_px], dtype=float)
    if lens is not None:
        pts = lens.undistort(pts)
    z = pts[:, 0] - 1j * pts[:, 1]  # the image with y up
    m = (lambda p: -np.conj(p)) if mirror else (lambda p: p)
    R, A0 = complex(*r_mm), complex(*a0_mm)
    a = (z[0] - z[1]) / (m(R) - m(A0))  # image = a m(plane) + b
    b = z[1] - a * m(A0)

    def plane(u: float, v: float) -> np.ndarray:
        w = m((complex(u, -v) - b) / a)
        return np.array([w.real, w.imag])

    origin = plane(0.0, 0.0)
    h = np.eye(3)
    h[:2, 0], h[:2, 1], h[:2, 2] = plane(1.0, 0.0) - origin, plane(0.0, 1.0) - origin, origin
    return PlaneMap(h, lens, "similarity", float("nan"), not mirror)


def tag_map(corners_px: np.ndarray, side_mm: float, centre_mm, angle_deg: float, mirror: bool, lens=None) -> PlaneMap:
    """The similarity a printed tag of known side gives (``FRAME.json``'s ``"kind": "tag"``): its centre (the mean of
    its corners) at ``centre_mm``, its top edge (corner 0 to corner 1 as printed, averaged with the bottom edge) along
    ``angle_deg`` in the actuator frame, and its mean side ``side_mm`` long.

    ``corners_px`` is ``(4, 2)``: top-left, top-right, bottom-right, bottom-left as printed
    (:attr:`dak.vision.tags.Tag.corners_px`).
    """
    c = np.asarray(corners_px, dtype=float)
    if lens is not None:
        c = lens.undistort(c)
    centre = c.mean(axis=0)
    along = 0.5 * ((c[1] - c[0]) + (c[2] - c[3]))  # the tag's x axis, as seen
    down = 0.5 * ((c[3] - c[0]) + (c[2] - c[1]))  # its y axis, printed downwards
    side_px = 0.5 * (float(np.hypot(*along)) + float(np.hypot(*down)))
    x_axis = along / max(float(np.hypot(*along)), 1e-12) * side_px
    theta = np.radians(angle_deg)
    end_mm = np.asarray(centre_mm, dtype=float) + side_mm * np.array([np.cos(theta), np.sin(theta)])
    plane = similarity(centre, centre + x_axis, centre_mm, end_mm, mirror)
    return PlaneMap(plane.homography, lens, "similarity", float("nan"), plane.right_handed)


def _grey_uint8(image: np.ndarray) -> np.ndarray:
    """The 8-bit grey image OpenCV's board finders take: float in 0..1 (or 0..255), 8 or 16 bits, grey or RGB
    (:func:`skimage.util.img_as_float32`, then BT.601 luma by :func:`cv2.cvtColor`, then rounded to 8 bits)."""
    import cv2
    from skimage.util import img_as_float32

    img = np.asarray(image)
    if img.dtype == np.uint8 and img.ndim == 2:
        return img
    if img.dtype.kind == "f" and img.max() > 1.5:  # a float image in 0..255
        img = img / 255.0
    img = img_as_float32(img)
    if img.ndim == 3:
        img = cv2.cvtColor(np.ascontiguousarray(img), cv2.COLOR_RGB2GRAY)
    return np.clip(np.round(img * 255), 0, 255).astype(np.uint8)


def _board_searches(cv2) -> list[tuple[str, Any, int]]:
    """The finders :func:`find_board` tries, in order: OpenCV's sector-based finder, fast then exhaustive, then its
    classic finder with an adaptive threshold, which finds boards the sector-based one misses in some webcam views
    (seen on another lab's 14 views: all 14 by the classic finder, not all by the sector-based one)."""
    sector, classic = cv2.findChessboardCornersSB, cv2.findChessboardCorners
    return [
        ("sector-based", sector, cv2.CALIB_CB_NORMALIZE_IMAGE),
        ("sector-based, exhaustive", sector, cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_EXHAUSTIVE),
        ("classic, adaptive threshold", classic, cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE),
    ]


def find_board(image: np.ndarray, inner_corners: tuple[int, int]) -> np.ndarray | None:
    """The board's inner corners in the photograph, ``(rows, cols, 2)`` in OpenCV's order, or None if not found.

    Searched on a reduced copy (at most :data:`BOARD_SEARCH_SIDE_PX` on its long side) by each finder of
    ``_board_searches`` in turn (``cv2.findChessboardCornersSB``, then with ``CALIB_CB_EXHAUSTIVE``, then
    ``cv2.findChessboardCorners`` with an adaptive threshold), then at full resolution by the classic finder if the
    copy was reduced; refined with ``cv2.cornerSubPix`` at full resolution.
    """
    import cv2

    grey = _grey_uint8(image)
    cols, rows = inner_corners
    factor = max(1.0, max(grey.shape) / BOARD_SEARCH_SIDE_PX)
    small = grey if factor == 1 else cv2.resize(grey, None, fx=1 / factor, fy=1 / factor, interpolation=cv2.INTER_AREA)
    attempts = [(small, factor, finder, flags) for _, finder, flags in _board_searches(cv2)]
    if factor != 1:
        attempts.append((grey, 1.0, *_board_searches(cv2)[-1][1:]))
    found, corners = False, None
    for picture, scale, finder, flags in attempts:
        found, corners = finder(picture, (cols, rows), flags=flags)
        if found:
            factor = scale
            break
    if not found:
        return None
    corners = corners.reshape(-1, 2).astype(np.float32)
    if factor != 1:
        corners = (corners + 0.5) * factor - 0.5
    spacing = float(np.median(np.linalg.norm(np.diff(corners.reshape(rows, cols, 2), axis=1), axis=-1)))
    win = int(max(2, min(11, spacing / 4)))
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_MAX_ITER, 50, 0.001)
    refined = cv2.cornerSubPix(grey, corners.reshape(-1, 1, 2), (win, win), (-1, -1), criteria)
    return refined.reshape(rows, cols, 2).astype(np.float64)


def _orderings(cols: int, rows: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """The symmetries of a cols x rows grid of corners: index grids ``(i, j)`` for OpenCV's order."""
    j, i = np.mgrid[0:rows, 0:cols]
    out = [(i, j), (cols - 1 - i, rows - 1 - j), (cols - 1 - i, j), (i, rows - 1 - j)]
    return out


def board_maps(corners_px: np.ndarray, reference: Reference, lens: Lens | None) -> list[PlaneMap]:
    """One homography per orientation of the board (a board has four that keep its grid; two are mirror images)."""
    import cv2

    rows, cols = corners_px.shape[:2]
    if (cols, rows) != tuple(reference.inner_corners):
        corners_px = np.transpose(corners_px, (1, 0, 2))  # OpenCV found it the other way round
        rows, cols = corners_px.shape[:2]
    px = corners_px.reshape(-1, 2)
    undistorted = lens.undistort(px) if lens is not None else px
    maps = []
    for i, j in _orderings(cols, rows):
        mm = np.column_stack([i.ravel(), j.ravel()]) * reference.square_mm + reference.corner_mm
        h, _ = cv2.findHomography(undistorted, mm, 0)
        if h is None:
            continue
        back = _apply(np.linalg.inv(h), mm)
        residual = float(np.sqrt(np.mean(np.sum((back - undistorted) ** 2, axis=1))))
        maps.append(PlaneMap(h, lens, "homography", residual, _handedness(h, undistorted.mean(axis=0))))
    return maps


def dot_maps(dots_px: np.ndarray, reference: Reference, lens: Lens | None, tolerance_px: float) -> list[PlaneMap]:
    """Homographies that put detected reference dots on ``points_mm``, each within ``tolerance_px`` RMS.

    The dots' order in the photograph is not known. A homography keeps the cyclic order of points around
    their centroid (for points in convex position, as dots near a sheet's corners are), so each subset of
    the detected dots, as many as ``points_mm``, is tried in its cyclic order, every rotation, both ways.
    """
    import cv2

    mm = np.asarray(reference.points_mm, dtype=float)
    k = len(mm)
    px_all = np.asarray(dots_px, dtype=float)
    if len(px_all) < k:
        return []
    px_all = lens.undistort(px_all) if lens is not None else px_all
    mm_order = np.argsort(np.arctan2(*(mm - mm.mean(axis=0)).T[::-1]))
    subsets = list(itertools.combinations(range(len(px_all)), k))
    if len(subsets) > 300:
        raise DataError(
            f"found {len(px_all)} spots that look like the {k} reference dots: too many to try; "
            "give the dots another appearance or size than anything else in the picture"
        )
    maps = []
    for subset in subsets:
        px = px_all[list(subset)]
        order = np.argsort(np.arctan2(*(px - px.mean(axis=0)).T[::-1]))
        for direction in (1, -1):
            cyc = order[::direction]
            for shift in range(k):
                src = px[np.roll(cyc, shift)]
                dst = mm[mm_order]
                h, _ = cv2.findHomography(src, dst, 0)
                if h is None or not np.isfinite(h).all():
                    continue
                back = _apply(np.linalg.inv(h), dst)
                residual = float(np.sqrt(np.mean(np.sum((back - src) ** 2, axis=1))))
                if residual <= tolerance_px:
                    maps.append(PlaneMap(h, lens, "homography", residual, _handedness(h, src.mean(axis=0))))
    return maps


#: a calibration needs this many views in which the board is found (ten or so is good)
MIN_VIEWS = 5


#: an intrinsic is poorly fixed by the views when its standard deviation exceeds this share of the frame (the
#: principal point) or of the focal length (fx, fy), or when the principal point lies this far (in frames) from the
#: centre: boards held near the centre leave them free, and the fit puts them anywhere
POORLY_FIXED_SHARE = 0.01
OFF_CENTRE_SHARE = 0.1
#: boards that cover less of the frame than this leave the lens's distortion fitted there only, extrapolated elsewhere
MIN_COVERAGE = 0.2


@dataclass(frozen=True)
class LensCalibration:
    """What :func:`calibrate_lens` made of the board views: the lens, the views used with each one's RMS
    reprojection error (px), the views skipped with the reason, the standard deviations of the intrinsics
    (``cv2.calibrateCameraExtended``: ``fx, fy, cx, cy`` in px and the distortion's ``k1, k2, p1, p2, k3``), and the
    share of the frame the boards covered (the union of their outlines)."""

    lens: Lens
    views: list[tuple[str, float]]
    skipped: list[tuple[str, str]]
    std: dict[str, float] | None = None
    coverage: float = float("nan")
    fixed: tuple[str, ...] = ()  #: what was held fixed: ``"principal point"``, ``"aspect ratio"``

    def poorly_fixed(self) -> str | None:
        """One line when the views do not fix the principal point or the focal lengths, naming the remedy, or None."""
        if self.std is None:
            return None
        w, h = self.lens.image_size_px
        K = self.lens.camera_matrix
        fx, fy, cx, cy = float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2])
        problems = []
        if "principal point" not in self.fixed:
            loose = self.std["cx"] > POORLY_FIXED_SHARE * w or self.std["cy"] > POORLY_FIXED_SHARE * h
            off = abs(cx - w / 2) > OFF_CENTRE_SHARE * w or abs(cy - h / 2) > OFF_CENTRE_SHARE * h
            if loose or off:
                problems.append(
                    f"the principal point ({cx:.0f}, {cy:.0f}) px, +- ({self.std['cx']:.0f}, {self.std['cy']:.0f}), "
                    f"against the frame's centre ({w / 2:.0f}, {h / 2:.0f})"
                )
        if "aspect ratio" not in self.fixed:
            if self.std["fx"] > POORLY_FIXED_SHARE * fx or self.std["fy"] > POORLY_FIXED_SHARE * fy:
                problems.append(
                    f"the focal lengths fx {fx:.0f} +- {self.std['fx']:.0f} and fy {fy:.0f} +- {self.std['fy']:.0f} px "
                    f"({abs(fx / fy - 1):.1%} apart)"
                )
        if self.coverage < MIN_COVERAGE:
            problems.append(f"the distortion beyond the {self.coverage:.0%} of the frame the boards covered")
        if not problems:
            return None
        remedy = "take more views with the board toward the corners and edges, tilted"
        unfixed = [
            flag
            for flag, what in (("--fix-principal-point", "principal point"), ("--fix-aspect-ratio", "aspect ratio"))
            if what not in self.fixed
        ]
        if unfixed:
            remedy += f", or calibrate again with {' '.join(unfixed)} (the principal point at the centre, fx = fy, as most cameras have them)"
        return f"the views do not fix {'; nor '.join(problems)}: {remedy}"


def _coverage(image_points: list[np.ndarray], size: tuple[int, int]) -> float:
    """The share of the frame inside at least one board's outline (the convex hull of its corners)."""
    import cv2

    w, h = size
    scale = 400.0 / max(w, h)  # a mask of 400 px on its long side: a share to the percent
    mask = np.zeros((max(1, round(h * scale)), max(1, round(w * scale))), np.uint8)
    for points in image_points:
        hull = cv2.convexHull((points.reshape(-1, 2) * scale).astype(np.int32))
        cv2.fillConvexPoly(mask, hull, 1)
    return float(mask.mean())


def calibrate_lens(
    paths: list[Path],
    inner_corners: tuple[int, int],
    square_mm: float,
    fix_principal_point: bool = False,
    fix_aspect_ratio: bool = False,
) -> LensCalibration:
    """Calibrate the camera from photographs of a board (``cv2.calibrateCameraExtended``) in every view where it is
    found, with the standard deviations of the intrinsics and the share of the frame the boards covered.

    A view in which the board is not found (cut off by the picture's edge, out of focus, at a glancing angle) is
    skipped and named with its reason; the calibration needs :data:`MIN_VIEWS` views that remain.
    ``fix_principal_point`` holds the principal point at the frame's centre (``cv2.CALIB_FIX_PRINCIPAL_POINT``) and
    ``fix_aspect_ratio`` holds fx = fy (``cv2.CALIB_FIX_ASPECT_RATIO``): the remedy when the views cannot fix them
    (:meth:`LensCalibration.poorly_fixed`).

    Raises
    ------
    DataError
        Naming a photograph of another size than the first, or, when fewer than :data:`MIN_VIEWS` views remain,
        the views skipped.
    """
    import cv2

    from dak.vision.images import read_image

    cols, rows = inner_corners
    j, i = np.mgrid[0:rows, 0:cols]
    board = np.column_stack([i.ravel(), j.ravel(), np.zeros(i.size)]).astype(np.float32) * square_mm
    object_points, image_points, size, used, skipped = [], [], None, [], []
    for path in paths:
        image = read_image(path)
        h, w = image.shape[:2]
        if size is None:
            size = (w, h)
        elif (w, h) != size:
            raise DataError(
                f"this photograph is {w} x {h}, the first was {size[0]} x {size[1]}: one camera, one size", path
            )
        corners = find_board(image, inner_corners)
        del image
        if corners is None:
            skipped.append((Path(path).name, f"no {cols} x {rows} board found"))
            continue
        if corners.shape[:2] != (rows, cols):
            corners = np.transpose(corners, (1, 0, 2))
        object_points.append(board)
        image_points.append(corners.reshape(-1, 1, 2).astype(np.float32))
        used.append(Path(path).name)
    if len(image_points) < MIN_VIEWS:
        n = len(image_points)
        why = "; ".join(f"{name}: {reason}" for name, reason in skipped)
        raise DataError(
            f"the board was found in {n} of {len(paths)} photographs: a calibration needs {MIN_VIEWS} or more "
            f"(10 or so is good), counted as --inner-corners counts inner corners ({cols} x {rows})"
            + (f"; skipped {why}" if why else ""),
            paths[0] if n == 0 and len(paths) == 1 else None,
        )
    flags, fixed = 0, []
    guess = np.eye(3)  # fx / fy = 1 when the aspect ratio is held; the principal point at the centre when it is
    guess[0, 2], guess[1, 2] = (size[0] - 1) / 2, (size[1] - 1) / 2
    if fix_principal_point:
        flags |= cv2.CALIB_FIX_PRINCIPAL_POINT
        fixed.append("principal point")
    if fix_aspect_ratio:
        flags |= cv2.CALIB_FIX_ASPECT_RATIO
        fixed.append("aspect ratio")
    rms, K, D, rvecs, tvecs, std_in, _, _ = cv2.calibrateCameraExtended(
        object_points, image_points, size, guess, None, flags=flags
    )
    per_view = []
    for obj, img, rv, tv in zip(object_points, image_points, rvecs, tvecs):
        proj, _ = cv2.projectPoints(obj, rv, tv, K, D)
        per_view.append(float(np.sqrt(np.mean(np.sum((proj - img).reshape(-1, 2) ** 2, axis=1)))))
    names = ("fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3")
    std = {name: float(v) for name, v in zip(names, np.asarray(std_in, dtype=float).ravel())}
    return LensCalibration(
        Lens(size, K, D.ravel()[:5], float(rms)),
        list(zip(used, per_view)),
        skipped,
        std,
        _coverage(image_points, size),
        tuple(fixed),
    )
