"""A mark's outline and centre at full resolution: step 3 of :func:`dak.vision.detection.detect`.

Rays cast from a candidate's centre (``cv2.remap``) find the outline: on each ray, the strong fall of the
score nearest the candidate's size (:func:`edge_points`). A circle is fitted to it (``skimage.measure.CircleModel``,
:func:`fit_circle`) robustly, on one principle: **what hides part of a disc lies inside it**, so points inside the circle (the part
the strip's edge hides, the dent of a highlight) are dropped step by step, while points well outside reject the
candidate (a square, a digit or two merged blobs stick out of any circle). A camera out of square makes an
ellipse of a disc (``cv2.fitEllipseDirect``), taken when it puts clearly more of the outline on itself. A
brightness centroid would be pulled towards a highlight; the outline is not.

The score along the rays is linear in the mark's coverage (:class:`ScoredPhoto`), so that the steepest fall
is the outline itself, whatever the levels on either side. A coloured mark whose ring holds a colour near its
own on one side is scored, at a second look, along the colour direction that separates it from every side of
its ring by the widest margin (:func:`separating_direction`): no single "mark minus background" direction does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dak.vision.colour import Look, as_float32, grey

#: the smallest marker the refinement will accept, in full-resolution pixels
MIN_DIAMETER_PX = 6.0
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


def fit_circle(points: np.ndarray) -> tuple[float, float, float]:
    """The circle ``(x, y, r)`` through ``(n, 2)`` points: ``skimage.measure.CircleModel``'s least-squares fit.

    CircleModel solves the algebraic (Kasa) system on centred, scaled points and takes the radius as the root
    mean square distance to the centre. Points on one line, or fewer than three, give a radius of 0.
    """
    from skimage.measure import CircleModel

    points = np.asarray(points, np.float64)
    if len(points) < 3:
        return float(points[:, 0].mean()), float(points[:, 1].mean()), 0.0
    model = CircleModel.from_estimate(points)
    if not model:
        return float(points[:, 0].mean()), float(points[:, 1].mean()), 0.0
    (cx, cy), r = model.center, model.radius
    return float(cx), float(cy), float(r)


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
    """The centre of a circle of known ``radius`` through an outline partly hidden (inside points dropped).

    A disc a third hidden leaves an arc and a chord, and a smaller circle can fit the two about as well as
    the disc's own; with the radius known (its neighbours' own), only the disc's centre fits the arc. Each
    step is ``scipy.optimize.least_squares`` on the distances to the circle; between steps, the points more
    than a shrinking tolerance inside it are left out (what hides a disc lies inside it: a symmetric robust
    loss would not know which side to doubt). Returns ``(x, y, on_circle)``.
    """
    from scipy.optimize import least_squares

    centre = np.asarray(start, np.float64)
    keep = np.ones(len(points), bool)

    def residuals(c: np.ndarray, pts: np.ndarray) -> np.ndarray:
        return np.hypot(pts[:, 0] - c[0], pts[:, 1] - c[1]) - radius

    for fraction in (0.3, 0.15, 0.1, INLIER_FRACTION_OF_RADIUS, INLIER_FRACTION_OF_RADIUS):
        centre = least_squares(residuals, centre, args=(points[keep],), method="lm", max_nfev=50).x
        d = residuals(centre, points)
        keep = d >= -(fraction * radius + 0.5)
        if keep.sum() < 8:
            break
    d = residuals(centre, points)
    return float(centre[0]), float(centre[1]), np.abs(d) <= INLIER_FRACTION_OF_RADIUS * radius + 0.5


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
    ring_grey = ring @ _GREY
    diffs = [level - float(ring_grey[sector == k].mean()) for k in range(RING_SECTORS) if (sector == k).any()]
    return all(x > 0 for x in diffs) or all(x < 0 for x in diffs)


def _ring_sides(ring: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """The median colour of each of the ring's :data:`RING_SECTORS` sectors that holds pixels, ``(k, 3)``."""
    sector = ((angle + np.pi) / (2 * np.pi) * RING_SECTORS).astype(int) % RING_SECTORS
    return np.array([np.median(ring[sector == k], axis=0) for k in range(RING_SECTORS) if (sector == k).any()])


def separating_direction(mark_rgb: np.ndarray, sides_rgb: np.ndarray) -> np.ndarray | None:
    """The colour direction that tells a mark from every side of its surroundings by the widest margin.

    The maximum-margin direction between one colour (the mark's) and a few (its ring's sectors) is the
    shortest vector of the convex hull of their differences ``mark - side`` (the hard-margin support vector
    machine of one point against a set): found as the non-negative least squares ``min |P^T l|``, ``sum l = 1``
    (``scipy.optimize.nnls`` with the sum as a heavily weighted row). None when the mark's colour lies within its
    surroundings' hull: no line through colour space tells them apart.
    """
    from scipy.optimize import nnls

    diffs = (np.asarray(mark_rgb, np.float64) - np.asarray(sides_rgb, np.float64)).reshape(-1, 3)
    weight = 1e3
    system = np.vstack([diffs.T, weight * np.ones((1, len(diffs)))])
    shares, _ = nnls(system, np.r_[0.0, 0.0, 0.0, weight])
    w = diffs.T @ shares
    norm = float(np.linalg.norm(w))
    if norm < MIN_MARGIN:
        return None
    return (w / norm).astype(np.float32)


#: a separating direction shorter than this (sRGB, 0..1) leaves the mark inside its surroundings' colours
MIN_MARGIN = 1e-3
#: the separating direction must stay this close (cosine) to the marks' own colour direction
MIN_ALIGNMENT = 0.3


class ScoredPhoto:
    """The photograph as the refinement reads it: full-resolution windows, scored linearly in the marker's coverage.

    Linear, so that the steepest fall of the score across the outline is the outline itself: darkness
    (or brightness) for ``"dark"`` (``"bright"``), and for a colour the projection of the pixel on the
    colour's own chromatic direction (the colour minus its grey: ``R - (G + B) / 2`` for a pure red).
    Greys, black and white score 0, skin and wood a little, the bead's lit side and its darker rim alike
    more than the background; a bead's highlight scores 0 and is passed over (:func:`edge_points`).
    """

    def __init__(self, image: np.ndarray, look: str | Look | tuple[float, float, float]) -> None:
        self.image, self.look = image, look
        if not isinstance(look, str):
            t = np.asarray(look.rgb if isinstance(look, Look) else look, dtype=np.float32)
            self.direction = (t - t.mean()) / max(float(np.linalg.norm(t - t.mean())), 1e-6)
        else:
            self.direction = None

    def window(self, row: float, col: float, half: int, separate: bool | str = False) -> tuple[np.ndarray, int, int]:
        """The score of the window ``half`` pixels either side of ``(row, col)``, and the window's top and left.

        ``separate``: a coloured mark is scored along the direction that separates its inside from every sector of
        the ring around it by the widest margin (:func:`separating_direction`), when there is one close to the
        marks' colour; otherwise along its inside minus the ring's mean, as without it.
        """
        h, w = self.image.shape[:2]
        top, left = max(int(row) - half, 0), max(int(col) - half, 0)
        bottom, right = min(int(row) + half + 1, h), min(int(col) + half + 1, w)
        patch = as_float32(self.image[top:bottom, left:right])
        if self.direction is not None:
            # the marker's colour against its surroundings' in this window, chroma and lightness both (JPEG
            # keeps lightness at full resolution, colour at half): the projection on marker minus background
            dy, dx = np.arange(top, bottom) - row, np.arange(left, right) - col  # broadcast, not a full grid
            dist = np.hypot(dy[:, None], dx[None, :])
            r = (half - 4) / 2.0
            inner = patch[(dist < 0.7 * r)]
            ring_rows, ring_cols = np.nonzero((dist > 1.3 * r) & (dist < 1.9 * r))
            ring = patch[ring_rows, ring_cols]
            angle = np.arctan2(dy[ring_rows], dx[ring_cols])  # of each ring pixel about the centre
            if separate is True and len(inner) and len(ring):
                sides = _ring_sides(ring, angle)
                d = separating_direction(inner.mean(axis=0), sides)
                if d is not None and float(d @ self.direction) > MIN_ALIGNMENT:
                    return patch @ d, top, left
            if len(inner) and len(ring):
                d = inner.mean(axis=0) - ring.mean(axis=0)
                if separate == "colour" or not _lighter_or_darker_all_round(inner, ring, angle):
                    d = d - float(d @ _GREY) * _GREY  # the colour alone: see _lighter_or_darker_all_round
                d = d / max(float(np.linalg.norm(d)), 1e-6)
                if float(d @ self.direction) > 0.3:  # still the marker's colour, not just brighter or darker
                    return patch @ d, top, left
            return patch @ self.direction, top, left
        level = grey(patch)
        return (1.0 - level if self.look == "dark" else level), top, left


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


def edge_points(score: np.ndarray, row: float, col: float, radius: float) -> tuple[np.ndarray, float]:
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


#: a coloured mark's outline with less than this share on its circle is looked at a second time (:func:`refine`)
CLEAN_OUTLINE = 0.9
#: casts of the rays from the last fit's centre, at most, before the outline is taken
CASTS = 4
#: a cast whose circle moved less than this share of its radius from the last one's has settled
SETTLED_SHARE = 0.01


def refine(photo: ScoredPhoto, row: float, col: float, radius: float) -> Detection | None:
    """The mark's centre from its outline at full resolution, or None when the candidate is not a disc.

    Rays from the candidate's centre find the outline (:func:`edge_points`) and a circle or ellipse is fitted to
    it (:func:`robust_outline`). Then the window is scored again around that circle, and the rays cast again from
    its centre, until the circle settles (:data:`SETTLED_SHARE`, at most :data:`CASTS` casts): what the window's
    score compares a mark with (its inside against the ring around it) and where the rays start both follow the
    mark, not the candidate, so the outline does not depend on where the candidate was found. Of the casts, the
    one that puts most of the outline on its circle is taken.

    A coloured mark that the projection on its colour against its ring's mean does not show as a clean disc
    (:data:`CLEAN_OUTLINE`: a neighbour of a near colour, a pink strip beside salmon beads, scores as high as the
    mark on one side) is looked at a second time, scored along the direction that separates it from every side
    of its ring (:func:`separating_direction`); the look that puts more of the outline on its circle is taken.
    """
    found = _refine(photo, row, col, radius, separate=False)
    if isinstance(photo.look, Look) and (found is None or found.score < CLEAN_OUTLINE):
        second = _refine(photo, row, col, radius, separate=True)  # see ScoredPhoto.window's ``separate``
        if second is not None and (found is None or second.score > found.score):
            return second
    return found


def refine_by_colour(photo: ScoredPhoto, row: float, col: float, radius: float) -> Detection | None:
    """:func:`refine` scored by the colour alone (the window's colour direction less its grey): the outline where the
    mark's colour ends, not where its light does. A bead lit from one side on a dark strip, out of focus, has a lit
    core whose edge is a cleaner circle than its darker rim's; the detector takes this third look at a candidate of
    the marks' size that the first two refused (:func:`dak.vision.detection.detect`). Lightness, which JPEG keeps at
    full resolution and colour at half, centres the marks the first looks find more precisely."""
    return _refine(photo, row, col, radius, separate="colour")


def _arc_deg(points: np.ndarray, cx: float, cy: float) -> int:
    """How much of a circle about ``cx, cy`` the ``points`` cover, in degrees (10-degree sectors with a point)."""
    return int(np.unique((np.degrees(np.arctan2(points[:, 1] - cy, points[:, 0] - cx)) // 10).astype(int)).size * 10)


def _noise(score: np.ndarray) -> float:
    """The sensor noise of a window: the median absolute difference of neighbouring pixels, as a standard deviation.
    A disc must stand out of it by far, or the rays' steepest falls are noise and any circle fits them."""
    return 1.4826 * float(np.median(np.abs(np.diff(score, axis=1)))) / math.sqrt(2)


def half_hidden(photo: ScoredPhoto, row: float, col: float, radius: float) -> Detection | None:
    """A disc of its neighbours' ``radius`` half hidden by something of its look (a bead on a strip of its hue, over a
    white square), or None.

    Its outline shows where it stands against what is not its look: a circle of the known radius is fitted to that
    arc (:func:`circle_of_radius`, the rays ending inside it left out, since what hides a disc lies inside it). It
    is a disc when the arc on the circle covers half of it or more, more of the other rays end inside the circle
    than outside it (hidden, not something larger), and its centre is within half a radius of the candidate's.
    """
    fitted = fit_of_radius(photo, row, col, radius)
    if fitted is None:
        return None
    cx, cy, on, outline, contrast, noise = fitted
    d = np.hypot(outline[:, 0] - cx, outline[:, 1] - cy) - radius
    inside = int(np.count_nonzero(d < -(INLIER_FRACTION_OF_RADIUS * radius + 0.5)))
    outside = int(np.count_nonzero(d > MAX_OUTSIDE_FRACTION * radius + 0.7))
    if _arc_deg(outline[on], cx, cy) < 180 or inside <= outside or math.hypot(cx - col, cy - row) > 0.5 * radius:
        return None
    if not contrast > MIN_STEP_OVER_NOISE * noise:
        return None
    return Detection(float(cx), float(cy), float(radius), round(float(on.sum()) / RAYS, 4), contrast)


def fit_of_radius(photo: ScoredPhoto, row: float, col: float, radius: float):
    """A circle of known ``radius`` fitted to the outline around ``row, col`` (:func:`edge_points` from there,
    :func:`circle_of_radius`): ``(x, y, on_circle, outline, contrast, noise)`` in the photograph's pixels, or None
    when the window is too small or the rays find an edge on fewer than :data:`MIN_RAYS_WITH_EDGE` of them."""
    half = int(math.ceil(2.3 * radius)) + 4
    score, top, left = photo.window(row, col, half)
    if min(score.shape) < 5:
        return None
    outline, contrast = edge_points(score, row - top, col - left, radius)
    if len(outline) < MIN_RAYS_WITH_EDGE * RAYS:
        return None
    cx, cy, on = circle_of_radius(outline, radius, (col - left, row - top))
    return cx + left, cy + top, on, outline + [left, top], contrast, _noise(score)


def _refine(photo: ScoredPhoto, row: float, col: float, radius: float, *, separate: bool | str) -> Detection | None:
    """:func:`refine`'s casts, with the window scored as ``separate`` says (:meth:`ScoredPhoto.window`)."""
    r0, c0, rad = row, col, radius
    best = None
    for _ in range(CASTS):
        half = int(math.ceil(2.3 * rad)) + 4
        score, top, left = photo.window(r0, c0, half, separate)
        if min(score.shape) < 5:
            break
        # the strong fall nearest the candidate's size from the first look on: on a bead out of focus in a hand
        # or against a finger's edge, the outermost fall is often the skin's or the strip's, not the bead's
        outline, contrast = edge_points(score, r0 - top, c0 - left, rad)
        if len(outline) < MIN_RAYS_WITH_EDGE * RAYS:  # an outline open on one side is not a disc
            break
        fitted = robust_outline(outline)
        if fitted is None:
            break
        cx, cy, r, on, d = fitted
        cx, cy = cx + left, cy + top
        if not (0.5 * radius < r < 1.7 * radius) or math.hypot(cx - col, cy - row) > 0.6 * radius:
            break
        quality = float(on.sum()) / RAYS
        if best is None or quality >= best[0]:
            best = (quality, cx, cy, r, on, d, contrast, outline + [left, top], score, top, left)
        settled = math.hypot(cx - c0, cy - r0) + abs(r - rad) <= SETTLED_SHARE * r
        r0, c0, rad = cy, cx, r
        if settled:
            break
    if best is None:
        return None
    _, cx, cy, r, on, d, contrast, outline, score, top, left = best
    share = float(on.sum()) / RAYS  # and the disc stands out of the window's noise by far (:func:`_noise`)
    if r < MIN_DIAMETER_PX / 2 or not contrast > MIN_STEP_OVER_NOISE * _noise(score):
        return None
    # a dark (bright) mark stands out from all around it: a ring outside it partly as dark as its inside (the
    # corner where two dark squares of a checkerboard meet) is not a mark's surroundings. A colour's hue
    # already tells a checkerboard's black and white from a mark.
    rr, cc = np.mgrid[top : top + score.shape[0], left : left + score.shape[1]]
    dist = np.hypot(rr - cy, cc - cx)
    inner, ring = score[dist < 0.6 * r], score[(dist > 1.4 * r) & (dist < 1.9 * r)]
    if isinstance(photo.look, str) and inner.size and ring.size:
        level, low = float(np.median(inner)), float(np.percentile(ring, 10))
        if float(np.mean(ring > level - 0.3 * (level - low))) > MAX_RING_LIKE_MARKER:
            return None
    if np.mean(d > MAX_OUTSIDE_FRACTION * r + 0.7) > MAX_OUTSIDE_SHARE:  # it sticks out of the circle: not a disc
        return None
    if share < MIN_ON_CIRCLE or _arc_deg(outline[on], cx, cy) < MIN_ARC_DEG:
        return None
    return Detection(float(cx), float(cy), float(r), round(share, 4), contrast)
