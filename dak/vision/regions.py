"""Marks of any outline (``--shape any``): regions of the markers' look, each taken at its centroid.

Labs mark actuators with what they have: tape bands, painted dots, stickers under clear tape, beads seen at an
angle or edge-on. :func:`dak.vision.detection.detect` takes only discs and ellipses, whose centre it fits to
the outline; :func:`detect_regions` takes any region of the look within the size:

1. the score of :func:`dak.vision.detection.marker_score` on the reduced copy, above half, opened and with
   holes filled (a highlight, the glint of tape);
2. parts of one mark within 0.6 of its size of each other are one mark (a tape band that a clamp
   crosses, or that splits as the finger bends);
3. at full resolution, in a window around each region, the score again, and the mark's centre is the
   centroid of its pixels weighted by a ramp of the score from a quarter to three quarters: symmetric about
   half, so that a blurred edge adds as much outside as it takes inside, and the centroid does not depend
   on the blur.

What a centroid costs. It is the centre of the visible area, so it moves with whatever hides part of the mark
(a third of a disc hidden moves it by about a fifth of the radius, where the circle fit of ``round`` does not
move), and a mark whose colour fades on one side (a highlight on a curved band) pulls it the other way. A
tape band wraps the finger: its centroid is the middle of the band as seen, which is the finger's centre line
rather than its strain-limiting layer. Use ``round`` for discs and beads, ``any`` for what is not round.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dak.core.exceptions import UsageError
from dak.vision.candidates import GUESS_FACTOR, MIN_REDUCED_DIAMETER_PX, fill_holes
from dak.vision.colour import Look, as_float32, colour_score, is_colour, marker_score, parse_appearance
from dak.vision.detection import Detection, Reduced, _common_size, better_look, detect_and_look, reduced_score

#: the marks' shapes a user can name: discs (circle or ellipse fitted to the outline) or any region
SHAPES = ("round", "any")
#: parts of a mark this close (a share of its equal-area diameter) are one mark: a tape band split by a clamp or
#: parted as the finger bends; marks a link apart (two or three diameters) stay apart
MERGE_SHARE = 0.6
#: a region's pixels count from this score, fully from the second (symmetric about half)
WEIGHT_RAMP = (0.25, 0.75)


def detect_marks(
    image: np.ndarray,
    appearance: Any = "dark",
    diameter_px: float | None = None,
    shape: str = "round",
    *,
    count: int | None = None,
) -> list[Detection]:
    """The markers in a picture: discs (:func:`dak.vision.detection.detect`) or any region (:func:`detect_regions`).

    Raises
    ------
    UsageError
        For a shape other than ``"round"`` or ``"any"``, and as the detector does.
    """
    return learned_look(image, appearance, diameter_px, shape, count=count)[1]


def learned_look(
    image: np.ndarray,
    appearance: Any = "dark",
    diameter_px: float | None = None,
    shape: str = "round",
    *,
    count: int | None = None,
) -> tuple[str | Look, list[Detection]]:
    """The marks' look in this picture, and the marks found under it (:func:`dak.vision.detection.better_look`):
    what a tracker learns once, on the first frame, and keeps.

    Raises
    ------
    UsageError
        For a shape other than ``"round"`` or ``"any"``, and as the detector does.
    """
    if shape not in SHAPES:
        raise UsageError(f"the shape must be round or any, not {shape!r}")
    if shape == "round":
        return detect_and_look(image, appearance, diameter_px, count=count)
    return regions_and_look(image, appearance, diameter_px, count=count)


def _full_score(patch: np.ndarray, look, background_px: int) -> np.ndarray:
    patch = as_float32(patch)
    if is_colour(look):
        return colour_score(patch, look)
    return marker_score(patch, look, background_px)


def detect_regions(
    image: np.ndarray,
    appearance: Any = "dark",
    diameter_px: float | None = None,
    *,
    area_share: tuple[float, float] | None = None,
    count: int | None = None,
) -> list[Detection]:
    """Every mark of the look whatever its outline, at its centroid (see the module for what that costs).

    Parameters
    ----------
    image, appearance, diameter_px
        As :func:`dak.vision.detection.detect` takes them. ``diameter_px`` is the marks' equal-area diameter
        (the diameter of a disc of the same area); without it, the most common size of the regions found.
    area_share
        With ``diameter_px``: the smallest and largest area a mark may have, as shares of the area of that
        diameter. By default the guess (off by up to :data:`~dak.vision.candidates.GUESS_FACTOR` either way) finds
        the marks and the marks found set their size, within :data:`~dak.vision.detection.COUNT_SIZE_FACTOR` of
        theirs. A tracker that knows a mark's last size gives its own: a mark turning edge-on shrinks to a sliver.
    count
        How many marks there are: the ``count`` largest regions of the look whose areas are within
        :data:`~dak.vision.detection.COUNT_SIZE_FACTOR` squared of each other are kept (marks of one colour may
        differ in size: a clamp band twice an end mark), fewer when fewer stand out.

    Returns
    -------
    list of Detection
        ``radius_px`` the equal-area radius, ``score`` the region's solidity (its area over its convex hull's:
        1 for a disc or a band, less for a mark split in parts); top to bottom, then left to right.
    """
    return regions_and_look(image, appearance, diameter_px, area_share=area_share, count=count)[1]


def regions_and_look(
    image: np.ndarray,
    appearance: Any = "dark",
    diameter_px: float | None = None,
    *,
    area_share: tuple[float, float] | None = None,
    count: int | None = None,
) -> tuple[str | Look, list[Detection]]:
    """:func:`detect_regions`'s marks and the look they were found under
    (:func:`dak.vision.detection.better_look`)."""
    red = reduced_score(image, appearance, diameter_px)
    return better_look(appearance, red, lambda under: _regions(image, under, diameter_px, area_share, count))


def _regions(
    image: np.ndarray,
    red: Reduced,
    diameter_px: float | None,
    area_share: tuple[float, float] | None,
    count: int | None,
) -> list[Detection]:
    """:func:`detect_regions` under one look."""
    import cv2

    from dak.vision.detection import COUNT_SIZE_FACTOR

    # marks of any outline differ in size within one view, with or without a count: a tape band at the clamp twice
    # an end mark, a band turning edge-on a sliver of itself
    sizes = COUNT_SIZE_FACTOR
    look, factor, small, short, background_px, score, *_ = red
    kernel = np.ones((3, 3), np.uint8)
    mask = fill_holes(cv2.morphologyEx((score > 0.5).astype(np.uint8), cv2.MORPH_OPEN, kernel).astype(bool))
    if diameter_px is not None:
        r_small = diameter_px / 2 / factor
        # without a tracker's share, the guess (off by up to GUESS_FACTOR) finds the marks and the marks found then set
        # their own size (``_common_size``, below): a region may differ from the guess by both factors at once
        low, high = area_share or ((sizes * GUESS_FACTOR) ** -2, (sizes * GUESS_FACTOR) ** 2)
        min_area, max_area = math.pi * r_small**2 * low, math.pi * r_small**2 * high
        reach = MERGE_SHARE * 2 * r_small
    else:
        min_area, max_area = math.pi * (MIN_REDUCED_DIAMETER_PX / 2) ** 2, (short / 8) ** 2
        areas = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)[2][1:, 4]
        typical = float(np.median(areas[areas >= min_area])) if np.any(areas >= min_area) else min_area
        reach = MERGE_SHARE * 2 * math.sqrt(typical / math.pi)
    # parts of a mark close together are one mark: label the mask grown by the reach (every pixel within the reach of
    # the mask, by its distance transform: a dilation by a disc, at a cost that does not grow with the reach), and
    # count the mask's own pixels. The mask before its opening: a thin line of the look (the red margin of lined
    # paper, cut into pieces by the blue lines and by the opening) stays one region, too long to be a mark, and a band
    # seen edge-on, two or three pixels thick, keeps its pixels
    whole = mask | (score > 0.5)
    away = cv2.distanceTransform((~whole).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    grown = (away <= max(1, int(round(reach)))).astype(np.uint8)
    n, labels = cv2.connectedComponents(grown, connectivity=8)
    labels = np.where(whole, labels, 0)
    # a region the picture's edge cuts is part of something the picture does not hold whole (a mark's centroid would
    # not be its centre; the margin line of lined paper leaves the picture), as skimage.segmentation.clear_border
    cut = set(np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])).tolist())
    found: list[Detection] = []
    h, w = image.shape[:2]
    for k in range(1, n):
        if k in cut:
            continue
        rows, cols = np.nonzero(labels == k)
        area = rows.size
        if not (min_area <= area <= max_area):
            continue
        # the window at full resolution: the region's box and a margin of half its size
        margin = 0.5 * math.sqrt(area) + 2
        top = max(int((rows.min() - margin) * factor), 0)
        left = max(int((cols.min() - margin) * factor), 0)
        bottom = min(int((rows.max() + 1 + margin) * factor), h)
        right = min(int((cols.max() + 1 + margin) * factor), w)
        if factor == 1 and is_colour(look):  # a colour's score is the pixel's own: the reduced copy's is the same
            full = score[top:bottom, left:right]
        else:
            full = _full_score(image[top:bottom, left:right], look, max(3, background_px * factor))
        region = np.zeros((bottom - top, right - left), np.uint8)
        region[((rows * factor - top).clip(0, bottom - top - 1), (cols * factor - left).clip(0, right - left - 1))] = 1
        near = cv2.dilate(region, np.ones((2 * factor + 3, 2 * factor + 3), np.uint8)).astype(bool)
        low, high = WEIGHT_RAMP
        weight = np.where(near, np.clip((full - low) / (high - low), 0.0, 1.0), 0.0)
        total = float(weight.sum())
        if total <= 0:
            continue
        rr, cc = np.mgrid[top:bottom, left:right]
        u, v = float((weight * cc).sum() / total), float((weight * rr).sum() / total)
        inside = (weight > 0.5).astype(np.uint8)
        hull = cv2.convexHull(cv2.findNonZero(inside)) if inside.any() else None
        solidity = float(inside.sum()) / max(float(cv2.contourArea(hull)), 1.0) if hull is not None else 0.0
        found.append(
            Detection(u, v, math.sqrt(total / math.pi), round(min(solidity, 1.0), 4), float(full[inside > 0].mean()))
        )
    if count is not None:
        found = _common_size(found, None, COUNT_SIZE_FACTOR)
        found = sorted(found, key=lambda d: -d.radius_px * d.contrast)[:count]
    elif area_share is None:
        found = _common_size(found, diameter_px, COUNT_SIZE_FACTOR)
    return sorted(found, key=lambda d: (round(d.v_px), round(d.u_px)))


def shape_hint(image: np.ndarray, appearance: Any, found: int, wanted: int | None = None) -> str:
    """When discs are too few (fewer than ``wanted``, or than the regions there): what ``--shape any`` would find.

    Returns ``""`` when the regions of the look are no more than the discs found (the marks are hidden or
    out of the picture, not of another shape), else ``"; 3 regions of the colour are there: ..."``.
    """
    try:
        regions = len(detect_regions(image, appearance))
    except UsageError:
        return ""
    if regions <= found or (wanted is not None and regions < wanted):
        return ""
    look = "the colour" if is_colour(parse_appearance(appearance)) else f"the look ({appearance})"
    return (
        f"; {regions} regions of {look} are there: if the marks are not round (tape, paint, stickers), try "
        '--shape any (or "shape": "any" in the frame file\'s marker)'
    )
