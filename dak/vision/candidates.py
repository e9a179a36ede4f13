"""Where marks may be: step 2 of :func:`dak.vision.detection.detect`, on a reduced copy of the photograph.

A candidate is a compact region of pixels more mark-like than not (:func:`dak.vision.colour.marker_score`
above a half), its holes filled (a bead's highlight, tape's glint). A region too large or not compact, such as
a bead touching a finger of its hue, is split at levels between its median and its most mark-like pixels:
a mark touching something as mark-like stands apart at one of them. Nothing here decides what is a mark; the
outline (:mod:`dak.vision.outline`) and the marks' common look (:mod:`dak.vision.detection`) do.
"""

from __future__ import annotations

import math

import numpy as np

#: the reduced copy's long side, in pixels (a 4000 x 3000 photograph is detected at 1333 x 1000)
WORKING_SIDE_PX = 1333
#: a mark must be at least this many pixels across in the reduced copy; smaller ones need ``diameter_px``
MIN_REDUCED_DIAMETER_PX = 4.0
#: a rough ``diameter_px`` may be off by this factor (30 %, and the size changing across a tilted view)
GUESS_FACTOR = 1.6
#: a region too large or not compact is split at these levels between its median and its most mark-like pixels
SPLIT_LEVELS = (0.5, 0.65, 0.8)
#: at most this many candidates are refined, the largest and most mark-like first
MAX_CANDIDATES = 80


def reduction(shape: tuple[int, ...], diameter_px: float | None) -> int:
    """How many full-resolution pixels one pixel of the reduced copy is across (an integer, 1 or more)."""
    factor = max(1, round(max(shape[:2]) / WORKING_SIDE_PX))
    if diameter_px is not None:
        factor = max(1, min(factor, int(diameter_px / (MIN_REDUCED_DIAMETER_PX * 1.5))))
    return factor


def reduced(image: np.ndarray, factor: int) -> np.ndarray:
    """The photograph reduced ``factor`` times by area averaging (``cv2.INTER_AREA``), float32 in 0..1."""
    import cv2
    from skimage.util import img_as_float32 as as_float32

    if factor == 1:
        return as_float32(image)
    h, w = image.shape[:2]
    return as_float32(cv2.resize(image, (max(1, w // factor), max(1, h // factor)), interpolation=cv2.INTER_AREA))


def mark_areas(diameter_px: float | None, factor: int, short_px: int) -> tuple[float, float]:
    """The smallest and largest area a mark may have in the reduced copy: from a guessed diameter, or the picture."""
    if diameter_px is not None:
        r = diameter_px / 2 / factor
        return math.pi * (r / GUESS_FACTOR) ** 2 * 0.4, math.pi * (r * GUESS_FACTOR) ** 2 * 1.3
    return math.pi * (MIN_REDUCED_DIAMETER_PX / 2) ** 2 * 0.6, (short_px / 8) ** 2


def fill_holes(mask: np.ndarray) -> np.ndarray:
    """The mask with every hole filled (a highlight inside a bead): ``scipy.ndimage.binary_fill_holes``."""
    from scipy import ndimage

    return ndimage.binary_fill_holes(mask)


def compact(w: int, h: int, area: int, min_area: float, max_area: float) -> bool:
    """Whether a region of bounding box ``w x h`` and ``area`` pixels is of a mark's size and about as long as wide."""
    return min_area <= area <= max_area and max(w, h) <= 2.2 * min(w, h) + 2 and area >= 0.35 * w * h


def candidates(
    score: np.ndarray, grading: np.ndarray, min_area: float, max_area: float
) -> list[tuple[float, float, float, float]]:
    """``(row, col, radius, strength)`` of every compact region above half the score, holes filled, in ``score``'s pixels.

    A region too large or not compact is split at :data:`SPLIT_LEVELS` of its own ``grading`` (how mark-like each
    pixel is, not clipped), between its median and its most mark-like pixels, as a second look. The strongest (area times score) come first.
    """
    import cv2

    # an opening first: the one-pixel lines where two colours blend at an edge (purple on wood gives red), and
    # the speckle of skin, would otherwise join a mark to its surroundings or flood the candidates
    kernel = np.ones((3, 3), np.uint8)
    mask = fill_holes(cv2.morphologyEx((score > 0.5).astype(np.uint8), cv2.MORPH_OPEN, kernel).astype(bool))
    n, labels, stats, centroids = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    out = []
    for k in range(1, n):
        x, y, w, h, area = stats[k]
        if compact(w, h, area, min_area, max_area):
            strength = float(score[y : y + h, x : x + w].max())
            out.append((float(centroids[k][1]), float(centroids[k][0]), math.sqrt(area / math.pi), strength * area))
            continue
        if area < min_area:
            continue
        box = (slice(y, y + h), slice(x, x + w))
        inside = labels[box] == k
        values = grading[box][inside]
        median, high = float(np.median(values)), float(np.percentile(values, 99.5))
        found: list[tuple[float, float, float, float]] = []
        for share in SPLIT_LEVELS:
            sub = inside & (grading[box] > median + share * (high - median))
            sub = fill_holes(cv2.morphologyEx(sub.astype(np.uint8), cv2.MORPH_OPEN, kernel).astype(bool))
            m, _, sub_stats, sub_centroids = cv2.connectedComponentsWithStats(sub.astype(np.uint8), connectivity=8)
            for j in range(1, m):
                sx, sy, sw, sh, sarea = sub_stats[j]
                if not compact(sw, sh, sarea, min_area, max_area):
                    continue
                r = math.sqrt(sarea / math.pi)
                row, col = float(sub_centroids[j][1] + y), float(sub_centroids[j][0] + x)
                if all(math.hypot(row - f[0], col - f[1]) > max(r, f[2]) for f in found):  # once per mark
                    found.append((row, col, r, float(sarea)))
        out += found
    out.sort(key=lambda c: -c[3])
    return out[:MAX_CANDIDATES]
