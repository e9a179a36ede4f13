"""Finding the marks in a photograph: every mark of the marks' look and size, with its centre (Figure 9b-c).

Real photographs are hard in ways a flat disc on a flat colour is not: beads with a highlight and a darker
rim, over-exposed or in shadow, partly hidden by the strip's edge; tape under a translucent skin; a
checkerboard, wood or lined paper behind; a hand close in hue; a date stamp; uneven light. :func:`detect`
holds on these by four principles, one module each:

1. **The marks' look is learned from the photograph** (:mod:`dak.vision.colour`): the colour typed or the
   pixel picked is a starting point; the model is the hue (in the opponent plane, which shading, glare and a
   translucent skin leave alone), hue spread and palest saturation of the compact regions of the marks' hue,
   so that marks of one colour that differ in lightness or saturation are all marks.
2. **A mark is compact** (:mod:`dak.vision.candidates`): regions of the look, holes filled, split where a mark
   touches something of its look, and into discs where marks touch each other.
3. **A round mark's centre is its outline's** (:mod:`dak.vision.outline`): a circle or an ellipse fitted to the
   outline at full resolution, robustly, on the principle that what hides part of a disc lies inside it. The
   outline is sought from the region's size and from the size guessed (a region blurred into its
   surroundings is larger than its mark, one split from them smaller), and the fit with more of the outline
   on its circle is kept.
4. **The marks are alike, and there are as many as the finger has.** Without a count, they share one size
   (the most common, or the ``diameter_px`` guessed) and stand out about alike. With ``count`` (a geometry
   says how many markers a finger has), the ``count`` most mark-like are kept, whatever their sizes within
   :data:`COUNT_SIZE_FACTOR` of each other (a clamp band can be twice an end mark), and fewer are returned
   when fewer stand out.

The photograph is never copied at full resolution in float64: the reduced copy is float32, and the
refinement reads small windows.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from dak.core.exceptions import UsageError
from dak.vision.candidates import GUESS_FACTOR, candidates, mark_areas, reduced, reduction
from dak.vision.colour import (
    Look,
    Pick,
    colour_score,
    grey,
    is_colour,
    learn_look,
    marker_score,
    parse_appearance,
    rival_look,
)
from dak.vision.outline import (
    MIN_ON_CIRCLE,
    MIN_RAYS_WITH_EDGE,
    RAYS,
    Detection,
    ScoredPhoto,
    edge_points,
    fit_circle,
    fit_of_radius,
    half_hidden,
    refine,
    refine_by_colour,
    robust_circle,
)

__all__ = [
    "Detection",
    "Look",
    "Pick",
    "Reduced",
    "centre_in_plane",
    "detect",
    "marker_score",
    "parse_appearance",
    "reduced_score",
]

#: a disc whose diameter is off the common one by more than this factor is not a mark (without a count)
SIZE_FACTOR = 1.5
#: with a count, marks may differ in diameter by this factor (a clamp band twice an end mark)
COUNT_SIZE_FACTOR = 2.5
#: a disc with less than this share of the typical mark's contrast is a speck of texture
MIN_RELATIVE_CONTRAST = 0.35
#: a disc found smaller than this share of its two neighbours' radius is taken as partly hidden, and refitted
NEIGHBOUR_RADIUS_SHARE = 0.93


class Reduced(NamedTuple):
    """Step 1 of :func:`detect` on a reduced copy: what :func:`reduced_score` returns."""

    look: str | Look  #: ``"dark"``, ``"bright"`` or the colour learned from this picture
    factor: int  #: full-resolution pixels per reduced pixel, across
    small: np.ndarray  #: the reduced copy, float32
    short_px: int  #: its short side
    background_px: int  #: the width of a dark or bright mark's background, in its pixels
    score: np.ndarray  #: :func:`~dak.vision.colour.marker_score` on it
    min_area: float  #: the smallest area of a mark in it (px)
    max_area: float  #: the largest


def reduced_score(
    image: np.ndarray, appearance: Any, diameter_px: float | None, *, size_factor: float = GUESS_FACTOR
) -> Reduced:
    """Step 1 of :func:`detect` (and of :func:`dak.vision.regions.detect_regions`), its inputs checked.

    The look is learned on the reduced copy (:func:`dak.vision.colour.learn_look`) unless ``appearance`` is a
    :class:`~dak.vision.colour.Look` already (a video's, learned on its first frame).

    Raises
    ------
    UsageError
        For an appearance that is not one of the forms allowed, a colour on a grey photograph, a pick outside
        it, or a diameter that is not a positive number.
    """
    look = parse_appearance(appearance)
    if is_colour(look) and image.ndim != 3:
        raise UsageError("a coloured mark needs a colour photograph (this one is grey)")
    if diameter_px is not None and not (math.isfinite(diameter_px) and diameter_px > 0):
        raise UsageError(f"diameter_px must be a positive number, not {diameter_px!r}")
    factor = reduction(image.shape, diameter_px)
    small = reduced(image, factor)
    short = min(small.shape[:2])
    min_area, max_area = mark_areas(diameter_px, factor, short)
    if diameter_px is not None and size_factor != GUESS_FACTOR:
        widen = (size_factor / GUESS_FACTOR) ** 2
        min_area, max_area = min_area / widen, max_area * widen
    background_px = int(2.5 * diameter_px / factor) if diameter_px is not None else short // 12
    learned = learn_look(small, look, min_area, max_area, factor=factor)
    return Reduced(
        learned, factor, small, short, background_px, marker_score(small, learned, background_px), min_area, max_area
    )


def _level(image: np.ndarray, look: str) -> np.ndarray:
    """How mark-like each pixel is before any background is taken off: darkness or brightness."""
    g = grey(image)
    return 1.0 - g if look == "dark" else g


def detect(
    image: np.ndarray, appearance: Any = "dark", diameter_px: float | None = None, *, count: int | None = None
) -> list[Detection]:
    """Every mark in a photograph, with its sub-pixel centre, not yet named (Figure 9b-c).

    Parameters
    ----------
    image
        ``(H, W)`` grey or ``(H, W, 3)`` RGB: float in 0..1 or 8/16-bit integers (as
        :func:`dak.vision.images.read_image` gives it). It is not copied at full resolution.
    appearance
        ``"dark"`` or ``"bright"`` (than the marks' surroundings), their colour as ``"R,G,B"`` (0-255) or three
        numbers in 0..1 (a rough colour such as ``"220,40,40"`` for red is enough), ``"pick:U,V"`` (a pixel on
        one mark), or a :class:`~dak.vision.colour.Look` learned already.
    diameter_px
        A rough guess of the marks' diameter in pixels (+-30 %); without it, the most common size of
        the discs found.
    count
        How many marks there are (the geometry's markers): the ``count`` most mark-like are kept, of sizes
        within :data:`COUNT_SIZE_FACTOR` of each other. Fewer are returned when fewer stand out.

    Returns
    -------
    list of Detection
        Sorted top to bottom, then left to right (rounded to a pixel), so that the order does not depend
        on how the candidates were found.

    Raises
    ------
    UsageError
        For an appearance that is not one of the forms above, a colour on a grey photograph, or a count
        that is not a positive whole number.
    """
    return detect_and_look(image, appearance, diameter_px, count=count)[1]


def detect_and_look(
    image: np.ndarray, appearance: Any = "dark", diameter_px: float | None = None, *, count: int | None = None
) -> tuple[str | Look, list[Detection]]:
    """:func:`detect`'s marks and the look they were found under (:func:`better_look`), which a tracker keeps."""
    if count is not None and (isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1):
        raise UsageError(f"count must be a whole number of 1 or more, not {count!r}")
    sizes = SIZE_FACTOR if count is None else COUNT_SIZE_FACTOR
    red = reduced_score(image, appearance, diameter_px, size_factor=GUESS_FACTOR if count is None else sizes)
    return better_look(appearance, red, lambda under: _discs(image, under, diameter_px, count))


def better_look(
    appearance: Any, red: Reduced, run: Callable[[Reduced], list[Detection]]
) -> tuple[str | Look, list[Detection]]:
    """The marks found under the look learned (``red``), or under its rival when more of the photograph is marks there.

    A typed colour is rough, and what is nearest it in hue may be something else (a pink strip beside beads
    over-exposed to salmon). When the photograph offers a rival look (:func:`dak.vision.colour.rival_look`) whose
    band holds more mark-like regions than the marks found under the first score (fewer could not outscore them),
    the marks are found under both (``run``), and the rival is kept when more marks are found under it
    (those scoring half or more; a tie keeps the first look): the marks are told by what they are.
    """
    found = run(red)
    if not isinstance(red.look, Look):
        return red.look, found
    rival = rival_look(red.small, red.look, appearance, red.min_area, red.max_area)
    # a rival is looked under only when its band holds more mark-like regions than the marks found score: fewer
    # could not outscore them, even were each a perfect disc
    if rival is not None and rival.marks > sum(d.score for d in found):
        under = red._replace(look=rival, score=marker_score(red.small, rival, red.background_px))
        other = run(under)
        if _marks_found(other) > _marks_found(found):
            return rival, other
    return red.look, found


def _marks_found(found: list[Detection]) -> int:
    """How many marks were found: the discs and regions whose score is half or more (a disc's share of its outline on
    its circle, a region's solidity). A region half its hull, or less, is a blob, not a mark."""
    return sum(d.score >= 0.5 for d in found)


def _discs(image: np.ndarray, red: Reduced, diameter_px: float | None, count: int | None) -> list[Detection]:
    """:func:`detect` under one look: the candidates refined at full resolution, then the marks' common size."""
    sizes = SIZE_FACTOR if count is None else COUNT_SIZE_FACTOR
    photo = ScoredPhoto(image, red.look)
    found: list[Detection] = []
    looked: list[tuple[float, float, list[float], Detection | None]] = []  # each candidate and its best fit
    level = (
        colour_score(red.small, red.look, graded=True) if isinstance(red.look, Look) else _level(red.small, red.look)
    )
    span = sizes / SIZE_FACTOR  # 1 without a count
    for row, col, r, _ in candidates(red.score, level, red.min_area, red.max_area):
        # a region's size is a mark's only when whole: split from what it touched it is smaller, blurred into its
        # surroundings larger, and the user's guess (+-30 %) is rough too; the outline is looked for from both
        starts = [r * red.factor] if diameter_px is None else [r * red.factor, diameter_px / 2]
        if len(found) >= 3:  # the strongest candidates come first: once three marks agree on a size, skip
            typical = float(np.median([d.radius_px for d in found]))  # blobs of another size (specks of texture)
            if not any(0.4 / span * typical <= start <= 2.0 * span * typical for start in starts):
                continue
        row_full, col_full = (row + 0.5) * red.factor - 0.5, (col + 0.5) * red.factor - 0.5
        fits = [refine(photo, row_full, col_full, start) for start in starts]
        fits = [f for f in fits if f is not None]
        best = max(fits, key=lambda f: f.score) if fits else None
        found += [best] if best is not None else []
        looked.append((row_full, col_full, starts, best))
    if found and isinstance(red.look, Look):
        found = _by_colour_among(photo, found, looked, diameter_px, sizes)
    found = _dedupe(found)
    found = (
        _distinct(_common_size(found, diameter_px, sizes))
        if count is None
        else _most_mark_like(found, count, diameter_px)
    )
    found = [_with_neighbours_radius(photo, d, found) for d in found]
    return sorted(found, key=lambda d: (round(d.v_px), round(d.u_px)))


def _by_colour_among(
    photo: ScoredPhoto,
    found: list[Detection],
    looked: list[tuple[float, float, list[float], Detection | None]],
    diameter_px: float | None,
    factor: float,
) -> list[Detection]:
    """A candidate refused, or found of another size than the marks (:func:`_common_size`), among marks found: looked
    at again by its colour alone (:func:`dak.vision.outline.refine_by_colour`), from the starts of about the marks'
    size. Its colour's circle replaces what the first looks found when it is of the marks' size and stands out as
    they do (:data:`MIN_RELATIVE_CONTRAST` of the contrast of their strongest half)."""
    kept = _common_size(found, diameter_px, factor)
    if not kept:
        return found
    typical = float(np.median([d.radius_px for d in kept]))
    # a mark taken again stands out where it shows as the marks do (a third of their strongest half's contrast): a hand
    # lit warm is of the beads' look, and its pads and creases show arcs of a circle too, at a tenth of their contrast
    contrasts = np.sort([d.contrast for d in kept])
    stands_out = MIN_RELATIVE_CONTRAST * float(np.median(contrasts[len(contrasts) // 2 :]))
    out = list(found)
    for row_full, col_full, starts, best in looked:
        if best is not None and any(best is k for k in kept):
            continue
        near = [s for s in starts if 1 / GUESS_FACTOR <= s / typical <= GUESS_FACTOR]
        fits = [f for f in (refine_by_colour(photo, row_full, col_full, s) for s in near) if f is not None]
        fits = [f for f in fits if 1 / factor <= f.radius_px / typical <= factor and f.contrast >= stands_out]
        if not fits and near:  # half of it hidden by something of its look: a circle of the marks' radius on the rest
            fits = [
                f
                for f in [half_hidden(photo, row_full, col_full, typical)]
                if f is not None and f.contrast >= stands_out
            ]
        if fits:
            out = [d for d in out if d is not best] + [max(fits, key=lambda f: f.score)]
    return out


def _common_size(found: list[Detection], diameter_px: float | None, factor: float = SIZE_FACTOR) -> list[Detection]:
    """The discs of the marks' size: about the guessed diameter or within ``factor`` of the median of those, or
    without a guess the size most discs share (weighted)."""
    if not found:
        return []
    radii = np.array([d.radius_px for d in found])
    if diameter_px is not None:
        # the guess (+-30 %) finds the marks; the marks found then set their own size, as without a guess, so that a
        # disc partly hidden (its arc fits a smaller circle) is judged against its neighbours, not the rough guess
        guess = diameter_px / 2
        near_guess = [1 / GUESS_FACTOR <= r / guess <= GUESS_FACTOR for r in radii]
        if not any(near_guess):
            return []
        typical = float(np.median(radii[near_guess]))
        return [d for d, near in zip(found, near_guess) if near or 1 / factor <= d.radius_px / typical <= factor]
    logs = np.log(radii)
    width = math.log(factor)
    weight = np.array([d.score * d.contrast for d in found])
    support = np.array([np.sum((np.abs(logs - x) <= width) * weight) for x in logs])
    best = float(np.median(logs[support >= support.max() - 1e-9]))
    centre = float(np.median(logs[np.abs(logs - best) <= width]))
    return [d for d in found if abs(math.log(d.radius_px) - centre) <= width]


def _distinct(found: list[Detection]) -> list[Detection]:
    """The marks stand out alike: a disc of less than a third of the typical contrast is a texture's speck."""
    if not found:
        return []
    typical = float(np.median([d.contrast for d in found]))
    return [d for d in found if d.contrast >= MIN_RELATIVE_CONTRAST * typical]


def mark_likeness(found: list[Detection]) -> np.ndarray:
    """How mark-like each disc is among those found: the share of its outline on its circle, times its
    contrast against the strongest half's (at most 1), times its closeness in size to the typical one."""
    if not found:
        return np.empty(0)
    share = np.array([d.score for d in found])
    step = np.array([d.contrast for d in found])
    top = float(np.median(np.sort(step)[len(step) // 2 :]))
    logs = np.log([d.radius_px for d in found])
    size = np.exp(-0.5 * ((logs - np.median(logs)) / math.log(COUNT_SIZE_FACTOR)) ** 2)
    return share * np.minimum(step / max(top, 1e-9), 1.0) * size


def _most_mark_like(found: list[Detection], count: int, diameter_px: float | None = None) -> list[Detection]:
    """The ``count`` most mark-like discs (:func:`mark_likeness`), of sizes within :data:`COUNT_SIZE_FACTOR` of the
    marks found near the guessed diameter, or without a guess of the size most discs share."""
    if not found:
        return []
    found = _common_size(found, diameter_px, COUNT_SIZE_FACTOR)
    order = np.argsort(-mark_likeness(found), kind="stable")
    return [found[k] for k in order[:count]]


def _dedupe(found: list[Detection]) -> list[Detection]:
    """One detection per mark: a disc found twice (two candidates, say its two halves) is kept once, the one with
    more of its outline on its circle (neighbours by ``scipy.spatial.cKDTree.query_pairs``)."""
    if len(found) < 2:
        return list(found)
    from scipy.spatial import cKDTree

    order = sorted(found, key=lambda d: -d.score)
    centres = np.array([[d.u_px, d.v_px] for d in order])
    radii = np.array([d.radius_px for d in order])
    dropped = np.zeros(len(order), bool)
    pairs = sorted(cKDTree(centres).query_pairs(0.8 * float(radii.max())))
    for i, j in pairs:  # i < j: i has the larger score
        if not dropped[i] and np.hypot(*(centres[i] - centres[j])) <= 0.8 * max(radii[i], radii[j]):
            dropped[j] = True
    return [d for d, gone in zip(order, dropped) if not gone]


def _with_neighbours_radius(photo: ScoredPhoto, d: Detection, found: list[Detection]) -> Detection:
    """A disc partly hidden, found smaller than its neighbours, fitted again with their radius.

    The neighbours (the two nearest discs) are at about the same distance from the camera, so their
    radius is this disc's within the view's perspective. The fit is kept when it puts as much of the
    outline on the circle as the :data:`MIN_ON_CIRCLE` a disc needs.
    """
    others = [k for k in found if k is not d]
    if len(others) < 2:
        return d
    near = sorted(others, key=lambda k: math.hypot(k.u_px - d.u_px, k.v_px - d.v_px))[:2]
    radius = float(np.median([k.radius_px for k in near]))
    if d.radius_px >= NEIGHBOUR_RADIUS_SHARE * radius:
        return d
    fitted = fit_of_radius(photo, d.v_px, d.u_px, radius)
    if fitted is None:
        return d
    cx, cy, on, _, contrast, _ = fitted
    share = float(on.sum()) / RAYS
    if share < MIN_ON_CIRCLE or math.hypot(cx - d.u_px, cy - d.v_px) > 0.5 * radius:
        return d
    return Detection(float(cx), float(cy), radius, round(share, 4), contrast)


#: a disc with less of its outline on its circle than this is partly hidden: its centre is refitted in the plane
WHOLE_SCORE = 0.9
#: rays left out at each end of a partly hidden disc's visible arc, where its outline meets what hides it
ARC_END_RAYS = 2


def _visible_arc(on: np.ndarray, trim: int) -> np.ndarray:
    """The rays of the longest run of ``on`` (around the circle), less ``trim`` rays at each end; ``on`` itself
    when every ray is on the circle, or when the run, trimmed, would keep fewer than 8."""
    n = len(on)
    if on.all() or not on.any():
        return on
    start = int(np.flatnonzero(~on)[0])
    rolled = np.roll(on, -start)  # begins off the circle, so no run wraps around
    edges = np.flatnonzero(np.diff(np.r_[0, rolled.astype(np.int8), 0]))
    runs = edges.reshape(-1, 2)
    a, b = runs[int(np.argmax(runs[:, 1] - runs[:, 0]))]
    if b - a - 2 * trim < 8:
        return on
    keep = np.zeros(n, bool)
    keep[a + trim : b - trim] = True
    return np.roll(keep, start)


def centre_in_plane(image: np.ndarray, appearance: Any, d: Detection, px_per_mm: np.ndarray) -> Detection:
    """A partly hidden disc's centre fitted where the disc is round: in the bending plane, not in the picture.

    A camera out of square shows a disc as an ellipse (at 18 deg, 5 % longer one way). Fitted whole, an ellipse's
    circle has the ellipse's centre; fitted to the arc a hidden disc leaves, it is pulled towards the arc's long
    side. So the outline is mapped through ``px_per_mm`` (the map's Jacobian at the disc, ``d(u, v) / d(x, y)``)
    to a view square to the plane, at the photograph's scale, the rays at each end of the visible arc are left out
    (:data:`ARC_END_RAYS`: where the outline meets the edge that hides it, it curves inwards), and a circle is
    fitted to the rest (:func:`robust_circle`, then Kasa's fit). A disc with :data:`WHOLE_SCORE` or more of its
    outline on its circle, or whose outline does not give a circle again, is returned as it is.

    Parameters
    ----------
    image, appearance
        The photograph and the markers' look, as :func:`detect` takes them.
    d
        The disc as detected.
    px_per_mm
        ``(2, 2)``: pixels per millimetre of the plane at the disc, column j the image of the plane's axis j.
    """
    if d.score >= WHOLE_SCORE or not math.isfinite(d.radius_px):
        return d
    j = np.asarray(px_per_mm, dtype=float)
    det = float(np.linalg.det(j))
    if not math.isfinite(det) or abs(det) < 1e-12:
        return d
    to_square = np.linalg.inv(j) * math.sqrt(abs(det))  # picture offsets -> a square view, same pixels per mm
    look = parse_appearance(appearance)
    if isinstance(look, Pick):  # a picked pixel is a colour only once learned
        look = reduced_score(image, look, 2 * d.radius_px).look
    photo = ScoredPhoto(image, look)
    half = int(math.ceil(2.3 * d.radius_px)) + 4
    score, top, left = photo.window(d.v_px, d.u_px, half)
    outline, _ = edge_points(score, d.v_px - top, d.u_px - left, d.radius_px)
    if len(outline) < MIN_RAYS_WITH_EDGE * RAYS:
        return d
    centre = np.array([d.u_px - left, d.v_px - top])
    square = (outline - centre) @ to_square.T
    fitted = robust_circle(square)
    if fitted is None:
        return d
    keep = _visible_arc(fitted[3], ARC_END_RAYS)
    if keep.sum() < 8:
        return d
    cx, cy, _ = fit_circle(square[keep])
    u, v = centre + np.linalg.solve(to_square, [cx, cy])
    if math.hypot(u - centre[0], v - centre[1]) > 0.5 * d.radius_px:
        return d
    return Detection(float(u + left), float(v + top), d.radius_px, d.score, d.contrast)
