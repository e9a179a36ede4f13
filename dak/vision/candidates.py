"""Where marks may be: step 2 of :func:`dak.vision.detection.detect`, on a reduced copy of the photograph.

A candidate is a compact region of pixels more mark-like than not (:func:`dak.vision.colour.marker_score`
above a half), its holes filled (a bead's highlight, tape's glint). A region too large or not compact, such as
a bead touching a finger of its hue, is split at levels between its median and its most mark-like pixels:
a mark touching something as mark-like stands apart at one of them, and marks touching each other are the
discs of the region's distance transform. Nothing here decides what is a mark; the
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
#: touching discs: the discs at a region's distance-transform maxima, each this many of the larger radius from
#: the others, cover this share of it (a hand or a strip is not a chain of discs)
SEPARATION = 1.2
UNION_SHARE = 0.85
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
    """The mask with every hole filled (a highlight inside a bead), as ``scipy.ndimage.binary_fill_holes`` fills
    them (the background 4-connected), by one labelling (``cv2.connectedComponents``) instead of its repeated
    dilations: a hole is a part of the background that does not reach the border."""
    import cv2

    mask = np.asarray(mask, dtype=bool)
    if mask.size == 0:
        return mask.copy()
    n, labels = cv2.connectedComponents((~mask).astype(np.uint8), connectivity=4)
    reaches_border = np.zeros(n, bool)  # label 0 is the mask itself
    reaches_border[np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])] = True
    reaches_border[0] = True
    return mask | ~reaches_border[labels]


def compact(w: int, h: int, area: int, min_area: float, max_area: float) -> bool:
    """Whether a region of bounding box ``w x h`` and ``area`` pixels is of a mark's size and about as long as wide."""
    return min_area <= area <= max_area and max(w, h) <= 2.2 * min(w, h) + 2 and area >= 0.35 * w * h


def candidates(
    score: np.ndarray, grading: np.ndarray, min_area: float, max_area: float, *, touching: bool = True
) -> list[tuple[float, float, float, float]]:
    """``(row, col, radius, strength)`` of every compact region above half the score, holes filled, in ``score``'s pixels.

    A region too large or not compact is split at :data:`SPLIT_LEVELS` of its own ``grading`` (how mark-like each
    pixel is, not clipped), between its median and its most mark-like pixels, as a second look; and, with
    ``touching``, into the discs of its distance transform when it is a chain of them (beads touching each other
    along a strip, whose seams are shading, not colour). The strongest (area times score) come first.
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
        if touching:
            found += _touching_discs(inside, y, x, min_area, max_area)
        out += found
    out.sort(key=lambda c: -c[3])
    return out[:MAX_CANDIDATES]


def _touching_discs(
    inside: np.ndarray, top: int, left: int, min_area: float, max_area: float
) -> list[tuple[float, float, float, float]]:
    """Discs touching each other in one region (``inside``, a mask whose top left is ``(top, left)``).

    The classic split of touching round objects, whatever their colour or shading: the maxima of the region's
    distance transform (``cv2.distanceTransform``, ``skimage.feature.peak_local_max``), the deepest first, each
    at least :data:`SEPARATION` times the larger radius from those kept, are the discs' centres, each with its
    depth as its radius. They count only when their discs cover :data:`UNION_SHARE` of the region: a hand, a
    strip or a finger is not a chain of discs.
    """
    import cv2
    from skimage.feature import peak_local_max

    r_min, r_max = math.sqrt(min_area / math.pi), math.sqrt(max_area / math.pi)
    depth = cv2.distanceTransform(inside.astype(np.uint8), cv2.DIST_L2, 5)
    peaks = peak_local_max(depth, min_distance=max(1, int(r_min)), threshold_abs=max(r_min, 1.0), exclude_border=False)
    kept: list[tuple[int, int, float]] = []
    for row, col in sorted(peaks.tolist(), key=lambda p: (-depth[p[0], p[1]], p[0], p[1])):
        r = float(depth[row, col])
        if all(math.hypot(row - a, col - b) >= SEPARATION * max(r, c) for a, b, c in kept):
            kept.append((row, col, r))
    union = np.zeros(inside.shape, np.uint8)
    for row, col, r in kept:
        cv2.circle(union, (int(col), int(row)), int(round(r)), 1, -1)
    if (union.astype(bool) & inside).sum() < UNION_SHARE * inside.sum():
        return []
    return [(float(row + top), float(col + left), r, math.pi * r * r) for row, col, r in kept if r <= r_max]
