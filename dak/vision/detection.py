"""Finding the markers in a photograph: every disc of the markers' look and size, with its centre (Figure 9b-c).

Real photographs are hard in ways a flat disc on a flat colour is not: spherical beads with a white
highlight off centre and a darker rim, beads partly hidden by the strip's edge, a checkerboard, wood or
lined paper behind them, a hand whose skin is close in hue to red beads, a date stamp, uneven light.
:func:`detect` holds on these in four steps:

1. **How marker-like each pixel is** (:func:`marker_score`), on a reduced copy of the photograph. A
   colour is compared perceptually, in CIELAB hue and saturation, both taken from the photograph itself
   (:func:`photo_colour`): the hue of its most saturated patch near the colour typed, and a saturation
   relative to that patch's, so that a washed-out bead counts, and skin or wood of about the same hue, which
   is paler, does not. ``"dark"`` and ``"bright"`` are read as contrast relative to the local background (a
   morphological closing or opening wider than a marker), so that a photograph darkened to a third, or a
   shadow, changes nothing.
2. **Candidates**: the connected regions above half the score, with their holes (a highlight) filled; a
   region too large or not compact (a bead touching a finger of its hue) is split at several levels.
3. **Refinement at full resolution**: rays cast from the candidate's centre (``cv2.remap``) find the
   outline, the strong fall of the score nearest the candidate's size, and its centre is the centre of a
   circle fitted to that outline, robustly: points inside the circle (the part the strip's edge hides, the
   dent of a highlight) are dropped, while a point well outside rejects the candidate. A square, a digit or
   two merged blobs stick out of any circle; a partly hidden disc does not. A brightness centroid would be
   pulled towards the highlight; the outline is not. A coloured marker's score there leaves lightness out
   when its surroundings are lighter on one side and darker on another (a bead on a dark strip lying on a
   white card), so that the strip does not look like the bead.
4. **The common size**: the markers share one diameter. Without ``diameter_px`` it is the most
   common diameter of the discs found; with it (a rough guess, +-30 %) the discs of that size.

The photograph is never copied at full resolution in float64: the reduced copy is float32, and the
refinement reads small windows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dak.core.exceptions import UsageError

#: the reduced copy's long side, in pixels (a 4000 x 3000 photograph is detected at 1333 x 1000)
WORKING_SIDE_PX = 1333
#: a marker must be at least this many pixels across in the reduced copy; smaller ones need ``diameter_px``
MIN_REDUCED_DIAMETER_PX = 4.0
#: the smallest marker the refinement will accept, in full-resolution pixels
MIN_DIAMETER_PX = 6.0
#: hue tolerance of a coloured marker (deg, the width of a Gaussian in CIELAB hue angle)
HUE_SIGMA_DEG = 10.0
#: a pixel of the right hue counts fully when its CIELAB chroma reaches half its lightness plus this (greys: 0)
CHROMA_FLOOR = 6.0
#: relative contrast a dark or bright marker needs against its local background
MIN_CONTRAST = 0.3
#: a circle fit's outline points within this fraction of the radius (plus half a pixel) are on the circle
INLIER_FRACTION_OF_RADIUS = 0.06
#: no outline point may lie farther outside the fitted circle than this fraction of its radius (plus 0.7 px)
MAX_OUTSIDE_FRACTION = 0.15
#: the share of rays allowed to end outside that (a ray that caught an edge beyond the marker)
MAX_OUTSIDE_SHARE = 0.1
#: at least this share of the outline must lie on the circle (a disc up to about a third hidden passes)
MIN_ON_CIRCLE = 0.6
#: and the points on the circle must cover this much of its circumference (deg)
MIN_ARC_DEG = 200.0
#: a disc whose diameter is off the common one by more than this factor is not a marker
SIZE_FACTOR = 1.5
#: a rough ``diameter_px`` may be off by this factor (30 %, and the size changing across a tilted view)
GUESS_FACTOR = 1.6
#: a disc with less than this share of the typical marker's contrast is a speck of texture
MIN_RELATIVE_CONTRAST = 0.35
#: a region too large or not compact is split at these levels between its median and its most marker-like
#: pixels (a share of the way up): a bead touching a finger of its hue stands apart at one of them
SPLIT_LEVELS = (0.5, 0.65, 0.8)
#: at most this many candidates are refined, the largest and most marker-like first
MAX_CANDIDATES = 80


@dataclass(frozen=True)
class Detection:
    """A marker found in the photograph: centre ``(u, v)`` and radius in pixels, and how disc-like it is.

    ``u`` runs right and ``v`` down, with the centre of the top-left pixel at (0, 0). ``score`` is the
    share of the marker's outline that lies on its fitted circle (1 for a whole disc, about 0.7 for one
    a third hidden).
    """

    u_px: float
    v_px: float
    radius_px: float
    score: float = 1.0
    contrast: float = field(default=1.0, compare=False, repr=False)  # the height of the outline's step


def parse_appearance(text: Any) -> str | tuple[float, float, float]:
    """``"dark"``, ``"bright"``, ``"R,G,B"`` (0-255 or 0-1) or a sequence of three numbers, as the detector takes it.

    Raises
    ------
    ValueError
        For anything else, with the forms allowed.
    """
    if isinstance(text, str):
        word = text.strip().lower()
        if word in ("dark", "bright"):
            return word
        parts = [p.strip() for p in word.split(",")]
        try:
            values = [float(p) for p in parts]
        except ValueError:
            values = []
    else:
        try:
            values = [float(v) for v in text]
        except (TypeError, ValueError):
            values = []
    if len(values) != 3 or not all(math.isfinite(v) and 0 <= v <= 255 for v in values):
        raise UsageError(f'the appearance must be "dark", "bright" or a colour R,G,B (0-255), not {text!r}')
    scale = 255.0 if max(values) > 1 else 1.0
    return tuple(v / scale for v in values)  # type: ignore[return-value]


def _as_float32(image: np.ndarray) -> np.ndarray:
    """An image as float32 in 0..1 (:func:`skimage.util.img_as_float32`; float32 is returned as it is)."""
    from skimage.util import img_as_float32

    return img_as_float32(image)


def _lab(rgb: np.ndarray) -> np.ndarray:
    """CIELAB (D65) of float32 sRGB in 0..1: OpenCV's conversion, which agrees with ``skimage.color.rgb2lab``
    to about half a unit and is twenty times faster."""
    import cv2

    return cv2.cvtColor(np.ascontiguousarray(rgb, dtype=np.float32), cv2.COLOR_RGB2Lab)


def _target_hue(colour: tuple[float, float, float]) -> tuple[float, float]:
    from skimage.color import rgb2lab

    lab = rgb2lab(np.asarray(colour, dtype=float).reshape(1, 1, 3))[0, 0]
    return float(math.atan2(lab[2], lab[1])), float(math.hypot(lab[1], lab[2]))


def _grey(image: np.ndarray) -> np.ndarray:
    """Luma (ITU-R BT.601: 0.299 R + 0.587 G + 0.114 B) of a float RGB image, by :func:`cv2.cvtColor`."""
    if image.ndim == 2:
        return image
    import cv2

    return cv2.cvtColor(np.ascontiguousarray(image, dtype=np.float32), cv2.COLOR_RGB2GRAY)


def _background(grey: np.ndarray, appearance: str, size_px: int) -> np.ndarray:
    """The level around each pixel without the markers: a closing (dark markers) or an opening (bright ones)."""
    import cv2

    size = max(3, int(size_px) | 1)
    kernel = cv2.getStructuringElement(cv2.MORPH_RECT, (size, size))
    op = cv2.MORPH_CLOSE if appearance == "dark" else cv2.MORPH_OPEN
    return cv2.morphologyEx(grey, op, kernel, borderType=cv2.BORDER_REFLECT)


def _contrast(grey: np.ndarray, background: np.ndarray, appearance: str) -> np.ndarray:
    if appearance == "dark":
        return (background - grey) / np.maximum(background, 1e-3)
    return (grey - background) / np.maximum(grey, 1e-3)


def _hue_and_saturation(lab: np.ndarray, hue: float) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel's closeness to the marker's CIELAB hue (a von Mises weight, 1 on the hue) and its saturation
    (chroma over lightness, which a photograph's exposure leaves about alone: both scale with its cube root)."""
    a, b = lab[..., 1], lab[..., 2]
    chroma = np.sqrt(a * a + b * b)
    cos_delta = (a * math.cos(hue) + b * math.sin(hue)) / np.maximum(chroma, 1e-6)
    # a von Mises weight: exp(-delta^2 / 2 sigma^2) for small hue differences delta, and 0 half a turn away
    weight = np.exp((cos_delta - 1) / math.radians(HUE_SIGMA_DEG) ** 2)
    return weight, chroma / (0.5 * lab[..., 0] + CHROMA_FLOOR)


#: the saturation a marker's pixel needs, as a share of the photograph's most saturated marker-sized patch of the
#: hue: 0 at the first, full at the second. Real beads, dyed through, are the most saturated thing of their hue in
#: the picture; skin and wood of about the same hue reach half to two thirds of their saturation (seen on phone
#: photographs of red beads held in a hand), and a washed-out bead keeps its share because the share is relative
SATURATION_RAMP = (0.5, 0.8)
#: below this saturation nothing is coloured enough to set the scale (greys: 0; a pale skin tone: about 1)
MIN_TOP_SATURATION = 1.0
#: the photograph's own hue of the markers may be this far from the colour typed (deg)
MAX_HUE_SHIFT_DEG = 15.0


@dataclass(frozen=True)
class PhotoColour:
    """The markers' colour as one photograph shows it: its CIELAB hue (rad) and the saturation that counts fully.

    A colour typed by a user (``220,40,40``) is rough: real red beads were seen 4-8 deg of hue off it, which the
    hue tolerance alone turns into a loss of a quarter of their score, while skin of a similar hue kept its own.
    The photograph's most saturated patch of about the typed hue is taken as the markers' (:func:`photo_colour`).
    """

    hue: float
    top: float


def photo_colour(lab: np.ndarray, colour: tuple[float, float, float]) -> PhotoColour:
    """The markers' hue and saturation scale in a picture (CIELAB ``lab``), starting from the typed ``colour``.

    The most saturated patch of about the typed hue is the 5 x 5 opening's maximum of hue closeness times
    saturation (a speck or a line of colour fringe does not set it); its pixels' mean hue, within
    :data:`MAX_HUE_SHIFT_DEG` of the typed one, is the markers' hue, and its saturation the scale, at least
    :data:`MIN_TOP_SATURATION`.
    """
    import cv2

    typed, _ = _target_hue(colour)
    weight, saturation = _hue_and_saturation(lab, typed)
    opened = cv2.morphologyEx((weight * saturation).astype(np.float32), cv2.MORPH_OPEN, np.ones((5, 5), np.uint8))
    peak = float(opened.max()) if opened.size else 0.0
    if peak < MIN_TOP_SATURATION:
        return PhotoColour(typed, MIN_TOP_SATURATION)
    patch = opened >= 0.9 * peak
    a, b = float(lab[..., 1][patch].mean()), float(lab[..., 2][patch].mean())
    shift = (math.atan2(b, a) - typed + math.pi) % (2 * math.pi) - math.pi
    limit = math.radians(MAX_HUE_SHIFT_DEG)
    hue = typed + min(max(shift, -limit), limit)
    _, own = _hue_and_saturation(lab[patch][None], hue)
    return PhotoColour(hue, max(float(np.median(own)), MIN_TOP_SATURATION))


def _hue_score(lab: np.ndarray, colour: PhotoColour) -> np.ndarray:
    """How much a pixel looks like the marker: closeness to its hue times a saturation ramp relative to the
    photograph's scale (:class:`PhotoColour`, :data:`SATURATION_RAMP`), so that a washed-out or underexposed bead
    counts, skin or wood a hue or two away does not, and neither does skin of the same hue, which is paler."""
    weight, saturation = _hue_and_saturation(lab, colour.hue)
    low, high = SATURATION_RAMP
    ramp = np.clip((saturation / colour.top - low) / (high - low), 0.0, 1.0)
    return (ramp * weight).astype(np.float32)


def marker_score(
    image: np.ndarray, appearance: Any = "dark", background_px: int = 61, colour: PhotoColour | None = None
) -> np.ndarray:
    """How marker-like each pixel is, in 0..1 (step 1 of :func:`detect`), for a picture or a reduced copy.

    Parameters
    ----------
    image
        ``(H, W)`` grey or ``(H, W, 3)`` RGB, float in 0..1 or 8/16-bit integers.
    appearance
        ``"dark"``, ``"bright"`` or an RGB colour (see :func:`parse_appearance`).
    background_px
        Width of the neighbourhood whose level is the background of a dark or bright marker; wider
        than a marker.
    colour
        For a coloured marker: its colour as the photograph shows it (:func:`photo_colour`); by default this
        picture's own.
    """
    look = parse_appearance(appearance)
    image = _as_float32(image)
    if isinstance(look, str):
        grey = _grey(image)
        contrast = _contrast(grey, _background(grey, look, background_px), look)
        return np.clip(contrast / (2 * MIN_CONTRAST), 0.0, 1.0).astype(np.float32)
    if image.ndim != 3:
        raise UsageError("a coloured marker needs a colour photograph (this one is grey)")
    lab = _lab(image)
    return _hue_score(lab, photo_colour(lab, look) if colour is None else colour)


def _level(image: np.ndarray, look) -> np.ndarray:
    """How marker-like each pixel is before any background is taken off: darkness or brightness."""
    grey = _grey(image)
    return 1.0 - grey if look == "dark" else grey


def _reduced(image: np.ndarray, factor: int) -> np.ndarray:
    import cv2

    image = _as_float32(image) if factor == 1 else image
    if factor == 1:
        return image
    h, w = image.shape[:2]
    small = cv2.resize(image, (max(1, w // factor), max(1, h // factor)), interpolation=cv2.INTER_AREA)
    return _as_float32(small)


def _factor(shape: tuple[int, ...], diameter_px: float | None) -> int:
    factor = max(1, round(max(shape[:2]) / WORKING_SIDE_PX))
    if diameter_px is not None:
        factor = max(1, min(factor, int(diameter_px / (MIN_REDUCED_DIAMETER_PX * 1.5))))
    return factor


def _fill_holes(mask: np.ndarray) -> np.ndarray:
    """The mask with every hole filled (a highlight inside a bead): ``scipy.ndimage.binary_fill_holes``."""
    from scipy import ndimage

    return ndimage.binary_fill_holes(mask)


def _compact(w: int, h: int, area: int, min_area: float, max_area: float) -> bool:
    return min_area <= area <= max_area and max(w, h) <= 2.2 * min(w, h) + 2 and area >= 0.35 * w * h


def _candidates(
    score: np.ndarray, level: np.ndarray, min_area: float, max_area: float
) -> list[tuple[float, float, float, float]]:
    """``(row, col, radius, strength)`` of every compact region above half the score, holes filled, in ``score``'s pixels.

    A region too large or not compact (a marker on a part that also stands out, such as the finger's
    body against a light card) is split at its own middle ``level``, between its median and its most
    marker-like pixels, as a second look.
    """
    import cv2

    # an opening first: the one-pixel lines where two colours blend at an edge (purple on wood gives red), and
    # the speckle of skin, would otherwise join a marker to its surroundings or flood the candidates
    kernel = np.ones((3, 3), np.uint8)
    mask = cv2.morphologyEx((score > 0.5).astype(np.uint8), cv2.MORPH_OPEN, kernel)
    mask = _fill_holes(mask.astype(bool))
    n, labels, stats, centroids = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    out = []
    for k in range(1, n):
        x, y, w, h, area = stats[k]
        if _compact(w, h, area, min_area, max_area):
            r = 0.5 * math.sqrt(4 * area / math.pi)
            strength = float(score[y : y + h, x : x + w].max())
            out.append((float(centroids[k][1]), float(centroids[k][0]), r, strength * area))
            continue
        if area < min_area:
            continue
        box = (slice(y, y + h), slice(x, x + w))
        inside = labels[box] == k
        values = level[box][inside]
        median, high = float(np.median(values)), float(np.percentile(values, 99.5))
        found: list[tuple[float, float, float, float]] = []
        for share in SPLIT_LEVELS:  # a marker touching something as marker-like stands apart at one level or another
            sub = inside & (level[box] > median + share * (high - median))
            sub = _fill_holes(cv2.morphologyEx(sub.astype(np.uint8), cv2.MORPH_OPEN, kernel).astype(bool))
            m, sub_labels, sub_stats, sub_centroids = cv2.connectedComponentsWithStats(
                sub.astype(np.uint8), connectivity=8
            )
            for j in range(1, m):
                sx, sy, sw, sh, sarea = sub_stats[j]
                if not _compact(sw, sh, sarea, min_area, max_area):
                    continue
                r = 0.5 * math.sqrt(4 * sarea / math.pi)
                row, col = float(sub_centroids[j][1] + y), float(sub_centroids[j][0] + x)
                if all(math.hypot(row - f[0], col - f[1]) > max(r, f[2]) for f in found):  # once per marker
                    found.append((row, col, r, float(sarea)))
        out += found
    out.sort(key=lambda c: -c[3])
    return out[:MAX_CANDIDATES]


def fit_circle(points: np.ndarray) -> tuple[float, float, float]:
    """The circle ``(x, y, r)`` through ``(n, 2)`` points in the least-squares sense of Kasa (an algebraic fit)."""
    x, y = points[:, 0], points[:, 1]
    mx, my = x.mean(), y.mean()
    u, v = x - mx, y - my
    uu, vv, uv = u @ u, v @ v, u @ v
    w = u * u + v * v
    rhs = np.array([u @ w, v @ w]) / 2
    det = uu * vv - uv * uv
    if abs(det) < 1e-12:
        return float(mx), float(my), 0.0
    cx = (rhs[0] * vv - rhs[1] * uv) / det
    cy = (rhs[1] * uu - rhs[0] * uv) / det
    r = math.sqrt(cx * cx + cy * cy + w.mean())
    return float(cx + mx), float(cy + my), float(r)


def _on_arc(points: np.ndarray, span: int = 3) -> np.ndarray:
    """The outline points that lie on its common arc: their local radius of curvature is the typical one.

    ``points`` are in the order of their rays. Each point's local radius is that of the circle through it
    and the points ``span`` rays either side; the straight edge of whatever hides part of a disc, and the
    dent of a highlight, have other radii (a straight edge an infinite one), so the arc is found before
    any circle is fitted, whatever the point the rays were cast from.
    """
    n = len(points)
    if n < 2 * span + 3:
        return np.ones(n, bool)
    a, b, c = np.roll(points, span, axis=0), points, np.roll(points, -span, axis=0)
    ab, bc, ca = np.linalg.norm(a - b, axis=1), np.linalg.norm(b - c, axis=1), np.linalg.norm(c - a, axis=1)
    cross = np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    local = ab * bc * ca / np.maximum(2 * cross, 1e-9)
    typical = float(np.median(local))
    keep = np.abs(local / typical - 1) < 0.35
    return keep if keep.sum() >= 8 else np.ones(n, bool)


def robust_circle(points: np.ndarray) -> tuple[float, float, float, np.ndarray] | None:
    """A circle fitted to an outline that may be partly hidden: points well inside it are left out, step by step.

    Whatever hides part of a disc (the strip's edge, a highlight reaching the rim) puts outline points
    inside the circle, never outside; so the points more than a tolerance inside are dropped and the
    circle refitted, the tolerance shrinking from 30 % of the radius to :data:`INLIER_FRACTION_OF_RADIUS`
    (plus half a pixel). Returns ``(x, y, r, on_circle)``, where
    ``on_circle`` marks the points within the final tolerance, or None when fewer than 8 remain.
    """
    keep = _on_arc(points)
    for fraction in (None, 0.3, 0.15, 0.1, INLIER_FRACTION_OF_RADIUS, INLIER_FRACTION_OF_RADIUS):
        if keep.sum() < 8:
            return None
        cx, cy, r = fit_circle(points[keep])
        if fraction is None:
            continue
        d = np.hypot(points[:, 0] - cx, points[:, 1] - cy) - r
        new = d >= -(fraction * r + 0.5)  # only points inside are suspect: what hides a disc lies inside it
        if fraction == INLIER_FRACTION_OF_RADIUS and np.array_equal(new, keep):
            break
        keep = new
    if keep.sum() < 8:
        return None
    d = np.hypot(points[:, 0] - cx, points[:, 1] - cy) - r
    return cx, cy, r, np.abs(d) <= INLIER_FRACTION_OF_RADIUS * r + 0.5


def circle_of_radius(points: np.ndarray, radius: float, start: tuple[float, float]) -> tuple[float, float, np.ndarray]:
    """The centre of a circle of known ``radius`` through an outline partly hidden (Gauss-Newton, inside points dropped).

    A disc a third hidden leaves an arc and a chord, and a smaller circle can fit the two about as well as
    the disc's own; with the radius known (its neighbours' own), only the disc's centre fits the arc.
    Returns ``(x, y, on_circle)``.
    """
    cx, cy = start
    keep = np.ones(len(points), bool)
    for fraction in (0.3, 0.15, 0.1, INLIER_FRACTION_OF_RADIUS, INLIER_FRACTION_OF_RADIUS):
        for _ in range(5):
            dx, dy = points[keep, 0] - cx, points[keep, 1] - cy
            dist = np.maximum(np.hypot(dx, dy), 1e-9)
            jac = -np.column_stack([dx / dist, dy / dist])
            step, *_ = np.linalg.lstsq(jac, -(dist - radius), rcond=None)
            cx, cy = cx + float(step[0]), cy + float(step[1])
        d = np.hypot(points[:, 0] - cx, points[:, 1] - cy) - radius
        keep = d >= -(fraction * radius + 0.5)
        if keep.sum() < 8:
            break
    d = np.hypot(points[:, 0] - cx, points[:, 1] - cy) - radius
    return cx, cy, np.abs(d) <= INLIER_FRACTION_OF_RADIUS * radius + 0.5


#: a disc found smaller than this share of its two neighbours' radius is taken as partly hidden, and refitted
NEIGHBOUR_RADIUS_SHARE = 0.93
#: a projected disc (an ellipse) may be this much longer than wide: a camera up to about 50 deg out of square
MAX_ELLIPSE_RATIO = 1.7
#: the share of the rays an ellipse must put on the outline beyond the circle's to be preferred
ELLIPSE_GAIN = 0.15


def _ellipse_distance(points: np.ndarray, ellipse) -> np.ndarray:
    """Signed distance (px, positive outside) of points from an ellipse ``((cx, cy), (w, h), angle_deg)``, to first order."""
    (cx, cy), (w, h), angle = ellipse
    a, b = w / 2, h / 2
    t = math.radians(angle)
    dx, dy = points[:, 0] - cx, points[:, 1] - cy
    x = dx * math.cos(t) + dy * math.sin(t)
    y = -dx * math.sin(t) + dy * math.cos(t)
    rho = np.sqrt((x / a) ** 2 + (y / b) ** 2)
    # the distance along the ray from the centre: (rho - 1) times the ellipse's radius in that direction
    return (rho - 1) * np.hypot(x, y) / np.maximum(rho, 1e-9)


def robust_outline(points: np.ndarray) -> tuple[float, float, float, np.ndarray, np.ndarray] | None:
    """A disc's outline as the photograph shows it: a circle, or the ellipse a camera out of square makes of it.

    The circle comes first (:func:`robust_circle`); an ellipse (``cv2.fitEllipseDirect``, the direct
    least-squares fit of Fitzgibbon et al.) is fitted to the points the circle keeps and, like the
    circle, refitted without the points well inside it. The ellipse is taken when it puts more of the
    outline on itself (by :data:`ELLIPSE_GAIN` of the rays) and is no longer than :data:`MAX_ELLIPSE_RATIO`
    times its width.

    Returns ``(x, y, r, on_outline, signed_distance)`` with ``r`` the radius of the circle of the same
    area, or None.
    """
    import cv2

    fitted = robust_circle(points)
    if fitted is None:
        return None
    cx, cy, r, on = fitted
    d_circle = np.hypot(points[:, 0] - cx, points[:, 1] - cy) - r
    best = (cx, cy, r, on, d_circle)
    keep = d_circle >= -(0.15 * r + 0.5)
    for fraction in (0.15, 0.08, INLIER_FRACTION_OF_RADIUS):
        if keep.sum() < 10:
            return best
        ellipse = cv2.fitEllipseDirect(points[keep].astype(np.float32))
        (ex, ey), (w, h), _ = ellipse
        if not (w > 0 and h > 0) or max(w, h) / min(w, h) > MAX_ELLIPSE_RATIO:
            return best
        re = math.sqrt(w * h) / 2
        d = _ellipse_distance(points, ellipse)
        keep = d >= -(fraction * re + 0.5)
    on_e = np.abs(d) <= INLIER_FRACTION_OF_RADIUS * re + 0.5
    # an ellipse has two more parameters than a circle, and on a partly hidden disc it bends to the part hidden:
    # it is taken only when it puts clearly more of the outline on itself
    if on_e.sum() >= on.sum() + ELLIPSE_GAIN * len(points):
        return float(ex), float(ey), float(re), on_e, d
    return best


_GREY = np.full(3, 1 / math.sqrt(3), np.float32)
#: the ring around a candidate is looked at in this many sectors
RING_SECTORS = 8


def _lighter_or_darker_all_round(inner: np.ndarray, ring: np.ndarray, angle: np.ndarray) -> bool:
    """Whether every sector of the ring is lighter than the marker, or every one darker.

    Only then does lightness tell the marker from its surroundings. A bead pinned to a dark strip and lying on a
    white card is lighter than the strip and darker than the card: a score with lightness in it would rate the
    strip as marker-like as the bead and put the outline on the strip's far edge, so the score keeps the colour
    alone (the strip and the card are both grey).
    """
    level = float(inner.mean(axis=0) @ _GREY)
    sector = ((angle + np.pi) / (2 * np.pi) * RING_SECTORS).astype(int) % RING_SECTORS
    grey = ring @ _GREY
    diffs = [level - float(grey[sector == k].mean()) for k in range(RING_SECTORS) if (sector == k).any()]
    return all(x > 0 for x in diffs) or all(x < 0 for x in diffs)


class _Photo:
    """The photograph as the refinement reads it: full-resolution windows, scored linearly in the marker's coverage.

    Linear, so that the steepest fall of the score across the outline is the outline itself: darkness
    (or brightness) for ``"dark"`` (``"bright"``), and for a colour the projection of the pixel on the
    colour's own chromatic direction (the colour minus its grey: ``R - (G + B) / 2`` for a pure red).
    Greys, black and white score 0, skin and wood a little, the bead's lit side and its darker rim alike
    more than the background; a bead's highlight scores 0 and is passed over (:func:`_edge_points`).
    """

    def __init__(self, image: np.ndarray, look) -> None:
        self.image, self.look = image, look
        if not isinstance(look, str):
            t = np.asarray(look, dtype=np.float32)
            self.direction = (t - t.mean()) / max(float(np.linalg.norm(t - t.mean())), 1e-6)
        else:
            self.direction = None

    def window(self, row: float, col: float, half: int) -> tuple[np.ndarray, int, int]:
        h, w = self.image.shape[:2]
        top, left = max(int(row) - half, 0), max(int(col) - half, 0)
        bottom, right = min(int(row) + half + 1, h), min(int(col) + half + 1, w)
        patch = _as_float32(self.image[top:bottom, left:right])
        if self.direction is not None:
            # the marker's colour against its surroundings' in this window, chroma and lightness both (JPEG
            # keeps lightness at full resolution, colour at half): the projection on marker minus background
            rr, cc = np.mgrid[top:bottom, left:right]
            dist = np.hypot(rr - row, cc - col)
            r = (half - 4) / 2.0
            inner = patch[(dist < 0.7 * r)]
            in_ring = (dist > 1.3 * r) & (dist < 1.9 * r)
            ring = patch[in_ring]
            redness = patch @ self.direction
            if len(inner) and len(ring):
                d = inner.mean(axis=0) - ring.mean(axis=0)
                if not _lighter_or_darker_all_round(inner, ring, np.arctan2(rr - row, cc - col)[in_ring]):
                    d = d - float(d @ _GREY) * _GREY  # the colour alone: see _lighter_or_darker_all_round
                d = d / max(float(np.linalg.norm(d)), 1e-6)
                if float(d @ self.direction) > 0.3:  # still the marker's colour, not just brighter or darker
                    return patch @ d, top, left
            return redness, top, left
        grey = _grey(patch)
        return (1.0 - grey if self.look == "dark" else grey), top, left


#: the share of the ring around a marker that may be as marker-like as the marker itself
MAX_RING_LIKE_MARKER = 0.2
#: a marker's outline must step by this many times the window's noise
MIN_STEP_OVER_NOISE = 5.0
#: rays cast from a candidate's centre to find its outline
RAYS = 72
#: an edge whose fall stays above half its peak over more samples than this is blurred: its middle is the edge
BLUR_RUN_SAMPLES = 6
#: the share of them that must find an edge: what hides part of a marker has an edge too, an open side has none
MIN_RAYS_WITH_EDGE = 0.8


def _edge_points(score: np.ndarray, row: float, col: float, radius: float) -> tuple[np.ndarray, float]:
    """Where each ray from ``(row, col)`` (window pixels) crosses the marker's outline, and the step's median height.

    Along each ray the outline is one of the places where the score falls at least half as steeply as
    its steepest fall: the one nearest ``radius`` (the candidate's size, then the fitted circle's), within 1.9
    radii, which passes over a bead's highlight and the shading of its rim inside, over the edge of the finger's
    body, a hand or a line of the paper beyond it, and reaches the far side of a disc partly hidden. A step's
    steepest point is the step, whatever the levels either side, so a background that differs from side to side,
    or a rim darker than the centre, does not move it.
    """
    import cv2
    from scipy import ndimage

    step = min(max(0.25, radius / 40), 0.5)  # a quarter pixel, coarser on large markers (their edge is wide)
    radii = np.arange(0.45 * radius, 1.9 * radius, step)
    theta = np.linspace(0, 2 * np.pi, RAYS, endpoint=False)
    rr = (row + np.sin(theta)[:, None] * radii).astype(np.float32)
    cc = (col + np.cos(theta)[:, None] * radii).astype(np.float32)
    profile = cv2.remap(
        np.ascontiguousarray(score, dtype=np.float32), cc, rr, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE
    ).astype(np.float64)
    profile = ndimage.gaussian_filter1d(profile, 0.375 / step, axis=1)
    fall = -np.gradient(profile, step, axis=1)
    n = fall.shape[1]
    strongest = fall.max(axis=1, keepdims=True)
    peak = np.zeros_like(fall, dtype=bool)
    peak[:, 1:-1] = (fall[:, 1:-1] >= fall[:, :-2]) & (fall[:, 1:-1] >= fall[:, 2:])
    peak &= (fall >= 0.5 * strongest) & (strongest > 0)
    has = peak.any(axis=1)
    if not has.any():
        return np.empty((0, 2)), 0.0
    # of each ray's strong falls, the one nearest the radius expected: a bead's shading and its highlight lie
    # further in, the edge of the finger's body or a line of the paper further out
    i = np.argmin(np.where(peak, np.abs(radii - radius), np.inf), axis=1)
    rows = np.arange(RAYS)
    inner = np.clip(i, 1, n - 2)
    y0, y1, y2 = fall[rows, inner - 1], fall[rows, inner], fall[rows, inner + 1]
    denom = y0 - 2 * y1 + y2
    offset = np.where(denom != 0, 0.5 * (y0 - y2) / np.where(denom != 0, denom, 1), 0.0)
    rho = radii[i] + step * np.clip(offset, -1, 1)
    # a blurred edge (a marker moving while the shutter is open) falls evenly over the blur's width, so its
    # steepest point is anywhere on that plateau: where the fall stays above half its peak on both sides of
    # the peak is wider than the parabola's three samples, the edge is the fall's centroid over that run
    peak_fall = fall[rows, i][:, None]
    above = fall >= 0.5 * peak_fall
    index = np.arange(n)[None, :]
    # the run of samples above half the peak that holds the peak: bounded by the nearest sample below on each side
    below_left = np.where(~above & (index < i[:, None]), index, -1).max(axis=1)
    below_right = np.where(~above & (index > i[:, None]), index, n).min(axis=1)
    run = (index > below_left[:, None]) & (index < below_right[:, None])
    weight = np.where(run, fall - 0.5 * peak_fall, 0.0)
    wide = run.sum(axis=1) > BLUR_RUN_SAMPLES
    centroid = (weight * radii[None, :]).sum(axis=1) / np.maximum(weight.sum(axis=1), 1e-12)
    rho = np.where(wide, centroid, rho)
    points = np.column_stack([col + np.cos(theta) * rho, row + np.sin(theta) * rho])[has]
    # the step's height on each ray: the most marker-like level inside the edge less the least one outside
    inside = np.where(np.arange(n)[None, :] <= i[:, None], profile, -np.inf).max(axis=1)
    outside = np.where(np.arange(n)[None, :] >= i[:, None], profile, np.inf).min(axis=1)
    return points, float(np.median((inside - outside)[has]))


def _refine(photo: _Photo, row: float, col: float, radius: float) -> Detection | None:
    """The marker's centre from its outline at full resolution, or None when the candidate is not a disc.

    Rays from the candidate's centre find the outline (:func:`_edge_points`); a circle is fitted to it
    robustly (:func:`robust_circle`), and the rays are cast again from that circle's centre.
    """
    half = int(math.ceil(2.3 * radius)) + 4
    score, top, left = photo.window(row, col, half)
    if min(score.shape) < 5:
        return None
    # the sensor noise of this window (the median absolute difference of neighbouring pixels): a disc must stand
    # out of it by far, or the rays' steepest falls are noise and any circle fits them
    noise = 1.4826 * float(np.median(np.abs(np.diff(score, axis=1)))) / math.sqrt(2)
    r0, c0, rad = row - top, col - left, radius
    best = None
    for _ in range(3):
        # the strong fall nearest the candidate's size from the first look on: on a bead out of focus in a hand
        # or against a finger's edge, the outermost fall is often the skin's or the strip's, not the bead's
        outline, contrast = _edge_points(score, r0, c0, rad)
        if len(outline) < MIN_RAYS_WITH_EDGE * RAYS:  # an outline open on one side is not a disc
            break
        fitted = robust_outline(outline)
        if fitted is None:
            break
        cx, cy, r, on, d = fitted
        if not (0.5 * radius < r < 1.7 * radius) or math.hypot(cx - c0, cy - r0) > 0.6 * radius:
            break
        quality = float(on.sum()) / RAYS
        if best is not None and quality < best[0]:
            if best[0] >= MIN_ON_CIRCLE:
                break  # cast again from the fitted centre only while that puts as much of the outline on it
            # unless the best so far would be refused: on a bead out of focus the second cast can put less on its
            # circle than the first, and the third more than either
        else:
            best = (quality, cx, cy, r, on, d, contrast, outline)
        r0, c0, rad = cy, cx, r
    if best is None:
        return None
    _, cx, cy, r, on, d, contrast, outline = best
    share = float(on.sum()) / RAYS
    if r < MIN_DIAMETER_PX / 2 or not contrast > MIN_STEP_OVER_NOISE * noise:
        return None
    # a dark (bright) marker stands out from all around it: a ring outside it partly as dark as its inside (the
    # corner where two dark squares of a checkerboard meet) is not a marker's surroundings. A colour's hue
    # already tells a checkerboard's black and white from a marker.
    rr, cc = np.mgrid[0 : score.shape[0], 0 : score.shape[1]]
    dist = np.hypot(rr - cy, cc - cx)
    inner, ring = score[dist < 0.6 * r], score[(dist > 1.4 * r) & (dist < 1.9 * r)]
    if isinstance(photo.look, str) and inner.size and ring.size:
        level, low = float(np.median(inner)), float(np.percentile(ring, 10))
        if float(np.mean(ring > level - 0.3 * (level - low))) > MAX_RING_LIKE_MARKER:
            return None
    if np.mean(d > MAX_OUTSIDE_FRACTION * r + 0.7) > MAX_OUTSIDE_SHARE:  # it sticks out of the circle: not a disc
        return None
    arc = np.unique((np.degrees(np.arctan2(outline[on, 1] - cy, outline[on, 0] - cx)) // 10).astype(int)).size * 10
    if share < MIN_ON_CIRCLE or arc < MIN_ARC_DEG:
        return None
    return Detection(float(cx + left), float(cy + top), float(r), round(share, 4), contrast)


def _common_size(found: list[Detection], diameter_px: float | None) -> list[Detection]:
    if not found:
        return []
    radii = np.array([d.radius_px for d in found])
    if diameter_px is not None:
        guess = diameter_px / 2
        return [d for d in found if 1 / GUESS_FACTOR <= d.radius_px / guess <= GUESS_FACTOR]
    logs = np.log(radii)
    width = math.log(SIZE_FACTOR)
    weight = np.array([d.score * d.contrast for d in found])
    support = np.array([np.sum((np.abs(logs - x) <= width) * weight) for x in logs])
    best = float(np.median(logs[support >= support.max() - 1e-9]))
    centre = float(np.median(logs[np.abs(logs - best) <= width]))
    return [d for d in found if abs(math.log(d.radius_px) - centre) <= width]


def _distinct(found: list[Detection]) -> list[Detection]:
    """The markers stand out alike: a disc of less than a third of the typical contrast is a texture's speck."""
    if not found:
        return []
    typical = float(np.median([d.contrast for d in found]))
    return [d for d in found if d.contrast >= MIN_RELATIVE_CONTRAST * typical]


def reduced_score(image: np.ndarray, appearance: Any, diameter_px: float | None):
    """Step 1 of :func:`detect` (and of :func:`dak.vision.regions.detect_regions`), its inputs checked.

    Returns ``(look, factor, small, short, background_px, colour, score)``: the parsed appearance, the reduction
    factor and the reduced copy, its short side, the background's width in its pixels, the photograph's own
    colour of the markers (:func:`photo_colour`, None for dark or bright) and :func:`marker_score` on the copy.

    Raises
    ------
    ValueError
        For an appearance that is not one of the forms allowed, a colour on a grey photograph, or a diameter
        that is not a positive number.
    """
    look = parse_appearance(appearance)
    if not isinstance(look, str) and image.ndim != 3:
        raise UsageError("a coloured marker needs a colour photograph (this one is grey)")
    if diameter_px is not None and not (math.isfinite(diameter_px) and diameter_px > 0):
        raise UsageError(f"diameter_px must be a positive number, not {diameter_px!r}")
    factor = _factor(image.shape, diameter_px)
    small = _reduced(image, factor)
    short = min(small.shape[:2])
    background_px = int(2.5 * diameter_px / factor) if diameter_px is not None else short // 12
    colour = None if isinstance(look, str) else photo_colour(_lab(small), look)
    return look, factor, small, short, background_px, colour, marker_score(small, look, background_px, colour)


def detect(image: np.ndarray, appearance: Any = "dark", diameter_px: float | None = None) -> list[Detection]:
    """Every marker in a photograph, with its sub-pixel centre, not yet named (Figure 9b-c).

    Parameters
    ----------
    image
        ``(H, W)`` grey or ``(H, W, 3)`` RGB: float in 0..1 or 8/16-bit integers (as
        :func:`dak.vision.images.read_image` gives it). It is not copied at full resolution.
    appearance
        ``"dark"`` or ``"bright"`` (than the markers' surroundings), or their colour as ``"R,G,B"``
        (0-255) or three numbers; a rough colour such as ``"220,40,40"`` for red is enough.
    diameter_px
        A rough guess of the markers' diameter in pixels (+-30 %); without it, the most common size of
        the discs found.

    Returns
    -------
    list of Detection
        Sorted top to bottom, then left to right (rounded to a pixel), so that the order does not depend
        on how the candidates were found.

    Raises
    ------
    ValueError
        For an appearance that is not one of the forms above, or a colour on a grey photograph.
    """
    look, factor, small, short, _, _, score = reduced_score(image, appearance, diameter_px)
    if diameter_px is not None:
        r_small = diameter_px / 2 / factor
        min_area, max_area = (
            math.pi * (r_small / GUESS_FACTOR) ** 2 * 0.4,
            math.pi * (r_small * GUESS_FACTOR) ** 2 * 1.3,
        )
    else:
        min_area, max_area = math.pi * (MIN_REDUCED_DIAMETER_PX / 2) ** 2 * 0.6, (short / 8) ** 2
    photo = _Photo(image, look)
    found: list[Detection] = []
    level = score if not isinstance(look, str) else _level(small, look)
    for row, col, r, _ in _candidates(score, level, min_area, max_area):
        r_full = r * factor
        if diameter_px is not None:
            r_full = max(r_full, diameter_px / 2 / GUESS_FACTOR)
        if len(found) >= 3:  # the strongest candidates come first: once three markers agree on a size, skip
            typical = float(np.median([d.radius_px for d in found]))  # blobs of another size (specks of texture)
            if not 0.4 * typical <= r_full <= 2.0 * typical:
                continue
        detection = _refine(photo, (row + 0.5) * factor - 0.5, (col + 0.5) * factor - 0.5, r_full)
        if detection is not None:
            found.append(detection)
    found = _dedupe(found)
    found = _distinct(_common_size(found, diameter_px))
    found = [_with_neighbours_radius(photo, d, found) for d in found]
    return sorted(found, key=lambda d: (round(d.v_px), round(d.u_px)))


def _with_neighbours_radius(photo: _Photo, d: Detection, found: list[Detection]) -> Detection:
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
    half = int(math.ceil(2.3 * radius)) + 4
    score, top, left = photo.window(d.v_px, d.u_px, half)
    outline, contrast = _edge_points(score, d.v_px - top, d.u_px - left, radius)
    if len(outline) < MIN_RAYS_WITH_EDGE * RAYS:
        return d
    cx, cy, on = circle_of_radius(outline, radius, (d.u_px - left, d.v_px - top))
    share = float(on.sum()) / RAYS
    if share < MIN_ON_CIRCLE or math.hypot(cx + left - d.u_px, cy + top - d.v_px) > 0.5 * radius:
        return d
    return Detection(float(cx + left), float(cy + top), radius, round(share, 4), contrast)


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
    photo = _Photo(image, parse_appearance(appearance))
    half = int(math.ceil(2.3 * d.radius_px)) + 4
    score, top, left = photo.window(d.v_px, d.u_px, half)
    outline, _ = _edge_points(score, d.v_px - top, d.u_px - left, d.radius_px)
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


def _dedupe(found: list[Detection]) -> list[Detection]:
    """One detection per marker: a disc found twice (two candidates, say its two halves) is kept once."""
    kept: list[Detection] = []
    for d in sorted(found, key=lambda d: -d.score):
        if all(math.hypot(d.u_px - k.u_px, d.v_px - k.v_px) > 0.8 * max(d.radius_px, k.radius_px) for k in kept):
            kept.append(d)
    return kept
