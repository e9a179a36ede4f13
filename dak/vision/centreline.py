"""A finger without marks measured by its outline: the centreline from its clamp to its tip (``dak outline``).

Labs put few marks on a finger, or none. The DAK model needs an angle at every joint, so the finger itself is
measured: its region in the picture, and the line midway between its two edges. The method is three principles:

1. **The finger is the region of its look that leaves the clamp at the base.** The look is ``bright`` or ``dark``
   (split from the background by Otsu's threshold of the picture's lightness, ``skimage.filters.threshold_otsu``),
   a colour ``R,G,B`` (:func:`dak.vision.colour.colour_score`) or a picked pixel ``pick:U,V`` (its colour, or its
   lightness when it has no hue: a white finger); printed tags (:mod:`dak.vision.tags`) are not the finger, however
   bright. Lines across the finger (chamber walls, ribs of another colour)
   are closed, a hole smaller than a square of the finger's width is filled (a finger's silhouette has none: a
   glare within a translucent skin), and what is thinner than the finger (an air tube beside the base, the lines of
   the paper) is opened away, all at a size taken from the finger's own width where it leaves the base (its
   distance transform).
2. **The centreline is midway between the two edges, across the finger.** From the base, a step of one pixel
   along the current direction, then a profile across it (perpendicular, ``cv2.remap``): the two edges are where
   the region's smoothed mask crosses one half, to a fraction of a pixel, and the next point is midway between them.
   On a finger that bends, the profile perpendicular to its direction is radial, and its middle is the centreline.
   The walk ends where the profile finds no finger any more (the tip), where the finger's width jumps to more
   than :data:`MAX_WIDTH_GROWTH` times its median (a block or a clamp of the same look) or narrows to less than
   :data:`MIN_WIDTH_SHARE` of it (the tip, where a cap or a tag may hang on), or where it falls as fast as on the
   end face and the finger's look does not go on for half a width ahead (a finger that only narrows, where tape of
   its look beside it ends, goes on). Where something hides one side of
   the finger (a tape's glare on a translucent skin), the other edge is still where the last profile had it, and
   the middle is half the finger's width in from that edge; the walk goes on so for up to :data:`MAX_HIDDEN_SHARE`
   widths, and if the finger is not whole again beyond, it goes back to where it was and on as if nothing were
   hidden (an end face, seen askew, also narrows one side first).
3. **Smoothed once, then resampled.** The points are smoothed along their arc length by a Savitzky-Golay filter
   (``scipy.signal.savgol_filter``, quadratic, a window of half the finger's width, fitted at the ends rather than
   padded, so the tip's tangent is not bent) and resampled every pixel of arc. At the tip the fit is one-sided and
   its tangent an extrapolation, so the last stretch takes a wider window (:data:`TIP_SMOOTH_SHARE`), where the last
   profiles, running onto the end face, weigh less. The tangent is the filter's derivative, in degrees
   counter-clockwise from +u as seen, with v up.

What this costs against beads: an angle at a joint comes from the centreline's direction there, a tangent over
about half a finger's width of arc, where two beads give a chord between two points; the centreline is as exact
as the finger's two edges are sharp against the background, and a finger whose outline is hidden (by a hand, a
clamp of its own look) is measured only up to there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dak.core.exceptions import UsageError

#: the walk stops where the finger grows wider than this times its median width so far (a cap, a tag, a clamp)
MAX_WIDTH_GROWTH = 1.6
#: and where it narrows to less than this share of it, after its first width of length (its tip: a cap or a tag
#: may hang beyond it, narrower)
MIN_WIDTH_SHARE = 0.6
#: and the walk goes back to where the width was still this share of the finger's just before
FULL_WIDTH_SHARE = 0.95
#: the end face: over this share of the width of arc, the width falls by more than this share of that arc
END_FACE_SHARE = 0.25
END_FACE_SLOPE = 0.5
#: near the base, before the walk has the finger's width, a profile wider than this times the width the base gives
#: is not across the finger alone
START_WIDTH_SHARE = 1.3
#: beyond a stretch that narrowed the finger, it goes on whole where a profile is within this share of its width
#: either way (the finger's width changes by a tenth or so along it: ribs, a seam, the light)
WHOLE_SHARE = 0.8
#: and wider again than the narrowest profile on the way by this share of it
REGROWTH_SHARE = 0.05
#: a stretch where no profile is across the finger (a tape's glare, a clamp, a band of another look) shorter than
#: this share of its width is crossed, straight
MAX_GAP_SHARE = 1.0
#: something over one side of the finger (a tape's glare, a clamp's jaw) hides that edge: the other edge, where the
#: last profile had it within this share of the width, and the width give the middle
HIDDEN_EDGE_SHARE = 0.1
#: for up to this many widths of arc, if the finger is whole again beyond (each edge where it was)
MAX_HIDDEN_SHARE = 2.0
#: a hole in the finger's look smaller than this share of a square of its width is filled (a glare, a mark)
MAX_HOLE_SHARE = 1.0
#: lines across the finger narrower than this share of its width are closed (chamber walls, ribs)
CLOSE_SHARE = 0.12
#: what is thinner than this share of the finger's width is opened away (an air tube, the paper's lines)
OPEN_SHARE = 0.45
#: the line's first stretch, this share of the finger's width from where the finger is first whole, is not
#: measured but carried straight back to the base
BASE_SHARE = 0.5
#: the Savitzky-Golay window, as a share of the finger's width
SMOOTH_SHARE = 0.5
#: and over the line's last stretch, where the fit is one-sided, a window of this share of the width
TIP_SMOOTH_SHARE = 1.5
#: a point measured again moves by the walk's lag on a bend, a few hundredths of the width; a profile that would
#: move it farther runs onto something else (the end face, a corner) and is not taken
MAX_SHIFT_SHARE = 0.03
#: the points are measured again across the smoothed line this many times
REFINE_PASSES = 2
#: the base may lie this far (px, and this share of the picture's short side) from the region of the finger's look
BASE_REACH_PX = 6.0


@dataclass(frozen=True)
class Centreline:
    """A finger's centreline in a picture, from the base to the tip, every pixel of arc.

    ``s_px`` is the arc length from the base, ``u_px, v_px`` the points (the centre of the top-left pixel at 0, 0, as
    ``dak detect`` writes them), ``tangent_deg`` the direction counter-clockwise from +u as seen (v up), and
    ``width_px`` the finger's width across there. ``region`` is the finger's region (for the overlay).
    """

    s_px: np.ndarray
    u_px: np.ndarray
    v_px: np.ndarray
    tangent_deg: np.ndarray
    width_px: np.ndarray
    region: np.ndarray = field(repr=False, compare=False)

    @property
    def length_px(self) -> float:
        """The centreline's arc length, base to tip."""
        return float(self.s_px[-1]) if len(self.s_px) else 0.0

    def at(self, s_px: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(u_px, v_px, tangent_deg)`` at arc length(s) ``s_px``, interpolated (the tangent along the unit circle).

        Raises
        ------
        UsageError
            For an arc length beyond the centreline (it is never extrapolated).
        """
        s = np.atleast_1d(np.asarray(s_px, dtype=float))
        if np.any(s < -1e-9) or np.any(s > self.length_px + 1e-9):
            raise UsageError(
                f"arc length {float(s.max()):.1f} px is beyond the centreline, which is {self.length_px:.1f} px long"
            )
        a = np.radians(self.tangent_deg)
        c, d = np.interp(s, self.s_px, np.cos(a)), np.interp(s, self.s_px, np.sin(a))
        return np.interp(s, self.s_px, self.u_px), np.interp(s, self.s_px, self.v_px), np.degrees(np.arctan2(d, c))

    def edge_px(self, side: int) -> np.ndarray:
        """``(n, 2)``: the finger's edge on its left as seen (``side=1``, counter-clockwise from the tangent) or its
        right (``side=-1``), half the width across from the centreline at each point."""
        a = np.radians(self.tangent_deg)
        left = np.column_stack([-np.sin(a), -np.cos(a)])  # the tangent turned by +90 deg as seen, in v-down pixels
        return np.column_stack([self.u_px, self.v_px]) + side * 0.5 * self.width_px[:, None] * left

    def table(self) -> Any:
        """The rows of ``CENTRELINE.csv`` for this picture: ``s_px, u_px, v_px, tangent_deg, width_px``."""
        import pandas as pd

        return pd.DataFrame(
            {"s_px": self.s_px, "u_px": self.u_px, "v_px": self.v_px, "tangent_deg": self.tangent_deg,
             "width_px": self.width_px}
        )  # fmt: skip


def _lightness(rgb: np.ndarray) -> np.ndarray:
    from dak.vision.colour import grey

    return grey(rgb) if rgb.ndim == 3 else rgb


def look_mask(image: np.ndarray, appearance: Any) -> np.ndarray:
    """The pixels of the finger's look (principle 1), before any cleaning.

    Raises
    ------
    UsageError
        For an appearance that is not ``bright``, ``dark``, ``R,G,B`` or ``pick:U,V``, or a colour on a grey
        picture.
    """
    from skimage.filters import threshold_otsu

    from dak.vision.colour import (
        DEFAULT_HUE_SIGMA_DEG,
        MIN_SATURATION,
        Look,
        Pick,
        as_float32,
        colour_score,
        hue_and_saturation,
        opponent_hue,
        parse_appearance,
    )

    look = parse_appearance(appearance)
    image = as_float32(image)
    light = _lightness(image)
    if isinstance(look, Pick):
        h, w = light.shape
        row, col = int(round(look.v_px)), int(round(look.u_px))
        if not (0 <= row < h and 0 <= col < w):
            raise UsageError(f"pick:{look.u_px:g},{look.v_px:g} is outside the picture ({w} x {h} px)")
        patch = image[max(row - 2, 0) : row + 3, max(col - 2, 0) : col + 3].reshape(-1, *image.shape[2:])
        if image.ndim == 3:
            _, saturation = hue_and_saturation(patch.reshape(1, -1, 3))
            coloured = float(np.median(saturation)) >= 2 * MIN_SATURATION
        else:
            coloured = False
        if coloured:
            look = tuple(float(c) for c in patch.mean(axis=0))
        else:
            threshold = threshold_otsu(light)
            look = (
                "bright"
                if float(np.median(patch if patch.ndim == 1 else _lightness(patch[None])[0])) > threshold
                else "dark"
            )
    if isinstance(look, str):
        threshold = threshold_otsu(light)
        return light > threshold if look == "bright" else light < threshold
    if image.ndim != 3:
        raise UsageError("a coloured finger needs a colour photograph (this one is grey)")
    rgb = np.asarray(look.rgb if isinstance(look, Look) else look, dtype=np.float32)
    model = Look(tuple(rgb), float(opponent_hue(rgb)), math.radians(2 * DEFAULT_HUE_SIGMA_DEG), MIN_SATURATION,
                 2 * MIN_SATURATION)  # fmt: skip
    return colour_score(image, model) > 0.5


def tags_mask(image: np.ndarray) -> np.ndarray:
    """The printed tags in the picture (:func:`dak.vision.tags.detect_tags`) with their white border (a cell and a
    half round each): a tag on the tip's cap, or on the base block, is not the finger, however bright."""
    import cv2

    from dak.vision.tags import detect_tags

    image = np.asarray(image)
    out = np.zeros(image.shape[:2], np.uint8)
    # a mask needs no sub-pixel corners: a picture over 1000 px across is searched at half its size
    factor = 2 if max(image.shape[:2]) > 1000 else 1
    small = (
        image
        if factor == 1
        else cv2.resize(image, (image.shape[1] // 2, image.shape[0] // 2), interpolation=cv2.INTER_AREA)
    )
    for tag in detect_tags(small):
        corners = (tag.corners_px + 0.5) * factor - 0.5
        centre = corners.mean(axis=0)
        grow = 1 + 2 * 1.5 / 6  # a 4x4 tag is 6 cells across its black border; other families are larger
        quad = centre + (corners - centre) * grow
        cv2.fillConvexPoly(out, np.round(quad).astype(np.int32), 1)
    return out.astype(bool)


def _disc(radius: float) -> np.ndarray:
    import cv2

    r = max(1, int(round(radius)))
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))


def _holes_filled(mask: np.ndarray, width: float) -> np.ndarray:
    """``mask`` with its holes smaller than :data:`MAX_HOLE_SHARE` of a square of the finger's ``width`` filled: a
    finger's silhouette has no hole, and one within it is a glare or a mark on its skin. A hole is a region outside
    the mask that does not reach the picture's edge: a tag cut off by the edge is not a hole in the finger."""
    import cv2

    n, labels, stats, _ = cv2.connectedComponentsWithStats((mask == 0).astype(np.uint8), connectivity=4)
    x, y, w, h, area = (stats[:, k] for k in range(5))
    inside = (x > 0) & (y > 0) & (x + w < mask.shape[1]) & (y + h < mask.shape[0])
    small = np.flatnonzero(inside & (area <= MAX_HOLE_SHARE * width * width))
    return ((mask > 0) | np.isin(labels, small)).astype(np.uint8)


def _unit(deg: float) -> np.ndarray:
    """A direction counter-clockwise from +u as seen (v up), as a step in picture coordinates (v down)."""
    return np.array([math.cos(math.radians(deg)), -math.sin(math.radians(deg))])


def _deg(step: np.ndarray) -> float:
    return math.degrees(math.atan2(-float(step[1]), float(step[0])))


def finger_region(
    image: np.ndarray, appearance: Any, base_px: tuple[float, float], toward_deg: float | None = None
) -> tuple[np.ndarray, np.ndarray, float, float]:
    """The finger's region (principle 1), every region of its look once cleaned, its half-width where it leaves the
    base (px) and the direction it leaves in.

    Raises
    ------
    UsageError
        When no region of that look touches the base, or the base is outside the picture.
    """
    import cv2

    tags = tags_mask(image)
    mask = look_mask(image, appearance) & ~tags
    h, w = mask.shape
    u0, v0 = base_px
    if not (0 <= u0 <= w - 1 and 0 <= v0 <= h - 1):
        raise UsageError(f"--base {u0:g},{v0:g} is outside the picture ({w} x {h} px)")
    small = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, _disc(2))
    inside = cv2.distanceTransform(small, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    reach = BASE_REACH_PX + 0.01 * min(h, w)
    rows, cols = np.mgrid[0:h, 0:w]
    around = np.hypot(cols - u0, rows - v0)
    near = (around <= reach) & (small > 0)
    if not near.any():
        raise UsageError(
            f"no region of that look touches the base {u0:g},{v0:g} (within {reach:.0f} px): check --base and "
            "--appearance (bright, dark, R,G,B or pick:U,V on the finger)"
        )
    # the half-width where the finger leaves the base: the widest inscribed disc just ahead of it
    ahead_of = _unit(toward_deg) if toward_deg is not None else None
    along = ((cols - u0) * ahead_of[0] + (rows - v0) * ahead_of[1]) if ahead_of is not None else None
    # (grown until the disc sits well inside the zone looked in: near the base, only the finger's edge is)
    half_width, radius = 1.0, reach
    while radius <= max(h, w):
        zone = (around <= radius) & (small > 0)
        if ahead_of is not None:
            zone &= along >= 0
        if zone.any():
            grown = max(float(inside[zone].max()), 1.0)
            # the disc sits well inside the zone, and a zone half as large again finds it no wider: the finger's,
            # not a corner's or the tube's the first zone caught
            if grown < 0.5 * radius and grown < 1.05 * half_width:
                half_width = grown
                break
            half_width = grown
        radius *= 1.5
    width = 2 * half_width
    small = _holes_filled(small, width) & ~tags  # (a tag is not the finger, though it is a hole in it)
    cleaned = cv2.morphologyEx(small, cv2.MORPH_CLOSE, _disc(CLOSE_SHARE * width))
    cleaned = cv2.morphologyEx(cleaned, cv2.MORPH_OPEN, _disc(OPEN_SHARE * half_width))
    n, labels = cv2.connectedComponents(cleaned, connectivity=8)
    touching = labels[(around <= reach + half_width) & (cleaned > 0)]
    if not touching.size:
        raise UsageError(f"no region of that look as wide as the finger touches the base {u0:g},{v0:g}")
    if ahead_of is not None:
        ahead = (around <= reach + 2 * half_width) & (along > 0)
        touching_ahead = labels[ahead & (cleaned > 0)]
        if touching_ahead.size:
            touching = touching_ahead
    label = int(np.bincount(touching).argmax())
    region = labels == label
    if toward_deg is None:
        close = region & (around <= 3 * width)
        rr, cc = np.nonzero(close)
        toward_deg = _deg(np.array([cc.mean() - u0, rr.mean() - v0]))
    return region, cleaned > 0, half_width, float(toward_deg)


def _across(
    soft: np.ndarray, point: np.ndarray, direction: np.ndarray, steps: np.ndarray
) -> tuple[float, float] | None:
    """The finger's two edges on the profile through ``point`` across ``direction`` (offsets along the normal), or
    None where the profile is not across a finger (none at ``point``, or one wider than the profile)."""
    return _crossing(_profile(soft, point, direction, steps), steps, len(steps) // 2)


def _profile(soft: np.ndarray, point: np.ndarray, direction: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """The smoothed mask sampled across ``direction`` through ``point``, at the offsets ``steps`` along the normal."""
    import cv2

    normal = np.array([-direction[1], direction[0]])
    xy = point[None, :] + steps[:, None] * normal[None, :]
    return cv2.remap(soft, xy[:, 0].astype(np.float32)[None], xy[:, 1].astype(np.float32)[None], cv2.INTER_LINEAR,
                     borderMode=cv2.BORDER_CONSTANT, borderValue=0.0)[0]  # fmt: skip


def _runs(profile: np.ndarray, steps: np.ndarray) -> list[tuple[float, float]]:
    """Each stretch of ``profile`` at or above one half, as the offsets where it crosses one half (to a fraction of
    a sample); a stretch reaching the profile's end is left out (it is not across anything)."""
    above = np.concatenate(([False], profile >= 0.5, [False]))
    starts = np.flatnonzero(~above[:-1] & above[1:])  # the first sample above, in the profile's indices
    ends = np.flatnonzero(above[:-1] & ~above[1:]) - 1  # the last sample above

    def at(i: int, j: int) -> float:  # between samples i (below) and j (above)
        t = (0.5 - profile[i]) / (profile[j] - profile[i])
        return float(steps[i] + t * (steps[j] - steps[i]))

    return [(at(a - 1, a), at(b + 1, b)) for a, b in zip(starts, ends) if a > 0 and b < len(profile) - 1]


def _one_side(
    soft: np.ndarray, point: np.ndarray, direction: np.ndarray, steps: np.ndarray, width: float, side: int = 0
) -> tuple[tuple[float, float], int] | None:
    """``(edges, side)``: the finger's edges on the profile through ``point`` (the walk's next point, where its
    line goes on) when something hides one side of it (principle 2), and the side seen (-1 the edge at negative
    offsets, +1 the other, 0 both).

    Each edge seen gives a middle, half the ``width`` in from it; an edge whose middle is within
    :data:`HIDDEN_EDGE_SHARE` of the width of the walk's line is where it was. When one side's edge is where it
    was and the other's is not (or ``side`` is that side, already known), the hidden edge is a width across from
    the seen one; when both are, on two stretches of the finger's look with something between, the two. None when
    neither is, or both are on one stretch and no side is known (the finger is whole there: narrower, perhaps, as
    a taper or a tilt narrows it)."""
    half, tol = 0.5 * width, HIDDEN_EDGE_SHARE * width
    runs = [(lo, hi) for lo, hi in _runs(_profile(soft, point, direction, steps), steps)
            if lo >= -half - tol and hi <= half + tol]  # fmt: skip
    if not runs:
        return None
    left = min(range(len(runs)), key=lambda k: abs(runs[k][0] + half))
    right = min(range(len(runs)), key=lambda k: abs(runs[k][1] - half))
    lo, hi = runs[left][0], runs[right][1]
    left_seen, right_seen = abs(lo + half) <= tol, abs(hi - half) <= tol
    if left_seen and right_seen and left != right:
        return (lo, hi), 0
    if left_seen and (side == -1 or not right_seen):
        return (lo, lo + width), -1
    if right_seen and (side == 1 or not left_seen):
        return (hi - width, hi), 1
    return None


def _median(values: list, default: float) -> float:
    """The median of the finite ``values`` (``default`` when there is none); ``statistics.median`` on the walk's
    few dozen widths a step, which ``np.median`` takes ten times as long over."""
    import statistics

    finite = [float(x) for x in values if math.isfinite(x)]
    return statistics.median(finite) if finite else default


def _whole_again(soft, point, direction, steps, level: float, reach: int, narrowest: float):
    """``(gap, point, edges)`` of the first profile within ``reach`` px ahead of ``point`` across a finger of about
    the width ``level`` (within :data:`WHOLE_SHARE` of it either way) that is wider again than the narrowest
    profile on the way (from ``narrowest``; a gap counts as none) by :data:`REGROWTH_SHARE` of ``level``, or None.

    A glare or a band across the finger narrows it and it widens again beyond; its end face only narrows it."""
    for gap in range(1, reach + 1):
        ahead = point + gap * direction
        edges = _across(soft, ahead, direction, steps)
        if edges is None:
            narrowest = 0.0
            continue
        width = edges[1] - edges[0]
        if WHOLE_SHARE * level <= width <= level / WHOLE_SHARE and width >= narrowest + REGROWTH_SHARE * level:
            # and it stays whole for a quarter of its width: a tag's white border beyond the tip is as wide as the
            # finger for a cell, and its pattern breaks it after
            if all(_is_whole(_across(soft, ahead + k * direction, direction, steps), level)
                   for k in range(1, int(END_FACE_SHARE * level) + 1)):  # fmt: skip
                return gap, ahead, edges
        narrowest = min(narrowest, width)
    return None


def _goes_on(soft: np.ndarray, point: np.ndarray, direction: np.ndarray, length: float) -> bool:
    """Whether the finger's look goes on from ``point`` along ``direction`` for ``length`` px: a profile running
    onto the end face has the tip less than half a width ahead, and a finger that only narrows goes on."""
    along = np.array([direction[1], -direction[0]])  # whose normal, as :func:`_profile` takes it, is ``direction``
    return bool(np.all(_profile(soft, point, along, np.arange(1.0, length + 1.0)) >= 0.5))


def _spans(soft, point, direction, steps, edges: tuple[float, float] | None, width: float) -> bool:
    """Whether the finger is whole again at ``point`` after a stretch with one side hidden: each edge where it was
    (half the ``width`` either side, within :data:`HIDDEN_EDGE_SHARE` of it), here and for a quarter of its width
    ahead (:data:`END_FACE_SHARE`: not a tape or a mark that widens or narrows one profile)."""
    tol = HIDDEN_EDGE_SHARE * width
    for k in range(int(END_FACE_SHARE * width) + 1):
        if k:
            edges = _across(soft, point + k * direction, direction, steps)
        if edges is None or abs(edges[0] + width / 2) > tol or abs(edges[1] - width / 2) > tol:
            return False
    return True


def _side_seen(whole: tuple, centre: np.ndarray, direction: np.ndarray, edges, seen) -> int:
    """Which side of the profile through ``centre`` is seen (-1 the edge at negative offsets, +1 the other): the one
    whose edge is nearer where it was at the last point of full width (``whole``: its point, the middle, and its
    width), across that point's direction. ``edges`` is the profile's own run, ``seen`` what :func:`_one_side`
    made of it."""
    _, at, was, _, _, _, width = whole
    normal, normal_was = np.array([-direction[1], direction[0]]), np.array([-was[1], was[0]])
    lo, hi = edges if edges is not None else seen
    off_lo = float((centre + lo * normal - at) @ normal_was) + 0.5 * width
    off_hi = float((centre + hi * normal - at) @ normal_was) - 0.5 * width
    return -1 if abs(off_lo) <= abs(off_hi) else 1


def _back_to(whole: tuple, points: list, widths: list, one_sided: list) -> tuple:
    """The walk's state where the finger was last its full width (``whole``), its points after there dropped:
    ``(point, direction, measured, typical, whole_width)``."""
    kept, point, direction, measured, typical, whole_width, _ = whole
    del points[kept:], widths[kept - 1 :], one_sided[kept - 1 :]
    return point.copy(), direction.copy(), measured, typical, whole_width


def _is_whole(edges: tuple[float, float] | None, level: float) -> bool:
    return edges is not None and WHOLE_SHARE * level <= edges[1] - edges[0] <= level / WHOLE_SHARE


def _turned_at_most(direction: np.ndarray, wanted: np.ndarray, max_rad: float) -> np.ndarray:
    """``wanted``, or ``direction`` turned towards it by ``max_rad`` when it is farther: a finger's centreline turns
    no faster than one radian per half-width of arc (a tighter bend would fold the finger on itself), so that a
    profile pulled aside by something beside the finger (a tape, a clamp) does not turn the walk round."""
    turn = math.atan2(direction[0] * wanted[1] - direction[1] * wanted[0], float(direction @ wanted))
    if abs(turn) <= max_rad:
        return wanted
    a = math.copysign(max_rad, turn)
    c, s = math.cos(a), math.sin(a)
    return np.array([c * direction[0] - s * direction[1], s * direction[0] + c * direction[1]])


def _walked(look: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The regions of the look the walk went through (for the overlay)."""
    import cv2

    n, labels = cv2.connectedComponents(look.astype(np.uint8), connectivity=8)
    h, w = look.shape
    rows = np.clip(np.round(points[:, 1]).astype(int), 0, h - 1)
    cols = np.clip(np.round(points[:, 0]).astype(int), 0, w - 1)
    keep = np.unique(labels[rows, cols])
    return np.isin(labels, keep[keep > 0])


def _crossing(profile: np.ndarray, steps: np.ndarray, centre: int) -> tuple[float, float] | None:
    """The offsets where ``profile`` falls through one half either side of index ``centre`` (which is above it)."""
    c = steps[centre]
    return next(((lo, hi) for lo, hi in _runs(profile, steps) if lo <= c <= hi), None)


def centreline(
    image: np.ndarray, appearance: Any, base_px: tuple[float, float], toward_deg: float | None = None
) -> Centreline:
    """The centreline of the finger that leaves its clamp at ``base_px`` (see the module).

    Parameters
    ----------
    image
        ``(H, W)`` grey or ``(H, W, 3)`` RGB, float in 0..1 or 8-bit.
    appearance
        ``"bright"`` or ``"dark"`` (than the background), the finger's colour ``"R,G,B"`` (0-255), or
        ``"pick:U,V"``, a pixel on the finger.
    base_px
        ``(u, v)``: where the finger leaves its clamp, the point a user would click (the centre of the top-left
        pixel is 0, 0).
    toward_deg
        The direction the finger leaves in, counter-clockwise from +u as seen (v up); without it, the direction
        from the base to the region's nearby pixels. A two-sided actuator clamped at its middle is measured as two
        halves, one call each, with ``toward_deg`` telling them apart.

    Raises
    ------
    UsageError
        When no region of that look touches the base, or the finger found is shorter than its own width.
    """
    from scipy.ndimage import gaussian_filter

    region, look, half_width, toward = finger_region(image, appearance, base_px, toward_deg)
    # the walk reads every region of the look, not the base's alone: a stretch of another look across the finger (a
    # tape's glare, a clamp, a band) parts the region, and is crossed (:data:`MAX_GAP_SHARE`)
    soft = gaussian_filter(look.astype(np.float32), 1.0)
    h, w = region.shape
    direction = _unit(toward)
    point = np.asarray(base_px, dtype=float)
    reach = 2.5 * half_width + 4
    steps = np.arange(-reach, reach + 1e-9, 0.5, dtype=np.float64)
    points, widths = [point.copy()], []  # a width of NaN: a point stepped over a gap, or placed from one edge
    one_sided: list[bool] = []  # for each width: its point was placed from one edge (:func:`_one_side`)
    measured = 0
    back = max(2, int(round(0.5 * half_width)))
    typical = 2 * half_width
    # where one side is hidden (:func:`_one_side`), the walk goes on from the other edge; if the finger is not whole
    # again within :data:`MAX_HIDDEN_SHARE` widths, the walk goes back to where it was last whole (``whole``: the
    # walk's state there) and on as if no side were hidden, to its end (an end face, a cap)
    whole_width, hidden, whole, look_for_hidden, steady, side = typical, 0, None, True, 0, 0
    for _ in range(4 * (h + w)):
        found = seen = None
        edges = _across(soft, point + direction, direction, steps)
        wider = START_WIDTH_SHARE if measured <= back else MAX_WIDTH_GROWTH
        narrower = edges is None or edges[1] - edges[0] < FULL_WIDTH_SHARE * whole_width
        # (once the finger has been its width for a quarter of it: that width is the finger's, not its and a clamp's)
        if look_for_hidden and whole is not None and steady >= END_FACE_SHARE * whole_width and narrower:
            one = _one_side(soft, point + direction, direction, steps, whole_width, side)
            if one is not None:
                seen, seen_side = one
                if not hidden and not side and seen_side:
                    # a side is hidden from here: the walk goes back to where the finger was last its full width,
                    # and on from the seen edge from there (the hidden edge may have come in over a few profiles,
                    # each profile's middle following it halfway: the seen edge is the one that stayed put there)
                    side = _side_seen(whole, point + direction, direction, edges, seen)
                    point, direction, measured, typical, whole_width = _back_to(whole, points, widths, one_sided)
                    continue
        if seen is not None:
            found = (1, point + direction, seen)
        elif edges is not None and edges[1] - edges[0] <= wider * typical:
            found = (1, point + direction, edges)
        elif measured <= back:
            # until the walk has the finger's own width, a profile across more than it (the clamp, a tape beside the
            # base) is not across the finger alone, and is stepped over
            for gap in range(2, int(2 * typical) + 2):
                edges = _across(soft, point + gap * direction, direction, steps)
                if edges is not None and edges[1] - edges[0] <= START_WIDTH_SHARE * typical:
                    found = (gap, point + gap * direction, edges)
                    break
        else:  # nothing across the finger here: a stretch of another look across it, if it goes on whole beyond
            found = _whole_again(soft, point, direction, steps, typical, int(MAX_GAP_SHARE * typical) + 1, 0.0)
        whole_again = hidden and seen is None and _spans(soft, point + direction, direction, steps, edges, whole_width)
        lost = found is None or (seen is None and not whole_again) or hidden >= MAX_HIDDEN_SHARE * whole_width
        if hidden and lost:  # not whole again beyond the hidden stretch: back to where it was last whole
            point, direction, measured, typical, whole_width = _back_to(whole, points, widths, one_sided)
            hidden, look_for_hidden, side = 0, False, 0
            continue
        if found is None:
            break
        gap, ahead, edges = found
        width = edges[1] - edges[0]
        if seen is not None:
            hidden += 1
        elif measured > back:
            hidden = side = 0  # whole again
            if measured % 8 == 0 or measured == back + 1:  # the finger's width changes slowly along it
                typical = float(np.nanmedian(widths))
            look_back = max(2, int(END_FACE_SHARE * typical))
            recent = _median(widths[-5:], width)  # a groove between two ribs narrows one profile, not five
            if measured > max(look_back + 5, 2 * half_width):
                level = _median(widths[-look_back - 5 : -look_back], typical)
                # the finger's sides are about parallel: a width falling this fast is the profile running onto the
                # end face, and a width well below the finger's is a cap or a tag beyond its tip; either way, the
                # middle of the profile is no longer the centreline, and the walk ends where the finger was whole
                # (unless the look goes on ahead: a finger that narrows where tape of its look beside it ends)
                end_face = level - recent > END_FACE_SLOPE * look_back
                end_face = end_face and not _goes_on(soft, ahead, direction, 0.5 * typical)
                if end_face or width < MIN_WIDTH_SHARE * typical:
                    # unless the finger widens again, whole, within a width: then it was a glare or a band across it
                    resumed = _whole_again(soft, ahead, direction, steps, level, int(MAX_GAP_SHARE * level) + 1, width)
                    if resumed is None:
                        while widths and widths[-1] < FULL_WIDTH_SHARE * level:
                            widths.pop()
                            points.pop()
                            one_sided.pop()
                        break
                    step_over, ahead, edges = resumed
                    gap += step_over
                    width = edges[1] - edges[0]
        new = ahead + 0.5 * (edges[0] + edges[1]) * np.array([-direction[1], direction[0]])
        for t in range(1, gap):  # across a gap, straight
            points.append(point + t / gap * (new - point))
            widths.append(math.nan)
            one_sided.append(False)
        point = new
        points.append(point.copy())
        widths.append(math.nan if seen is not None else width)
        one_sided.append(seen is not None)
        measured += 1
        if len(points) > back:
            chord = points[-1] - points[-1 - back]
            norm = float(np.hypot(*chord))
            if norm > 0:
                direction = _turned_at_most(direction, chord / norm, gap / max(half_width, 1.0))
        if seen is None:
            hidden = 0
            steady = steady + 1 if gap == 1 and _is_whole(edges, whole_width) else 0
            if measured > back and width >= FULL_WIDTH_SHARE * whole_width:
                whole = (len(points), point.copy(), direction.copy(), measured, typical, whole_width, width)
            # the width both edges give, over the last width of arc: a finger's width changes along it slowly
            # (a taper, the camera's tilt), and a side being hidden narrows it within a width
            whole_width = _median(widths[-max(int(whole_width), 1) :], width)
        if not (0 <= point[0] <= w - 1 and 0 <= point[1] <= h - 1):
            if not hidden:
                break
            point, direction, measured, typical, whole_width = _back_to(whole, points, widths, one_sided)
            hidden, look_for_hidden, side = 0, False, 0
    pts = np.array(points)
    if len(pts) < 4 or len(pts) < half_width:
        raise UsageError(
            f"the finger found at the base {base_px[0]:g},{base_px[1]:g} is only {len(pts)} px long: check --base, "
            "--toward and --appearance"
        )
    widths_all = np.r_[math.nan, widths]
    seen_both = ~np.r_[False, one_sided]  # a point placed from one edge is placed again from one edge, not a middle
    known = np.isfinite(widths_all)
    if not known.any():
        widths_all[:] = 2 * half_width
    else:  # the points stepped over a gap, and the base, take the widths measured either side
        widths_all = np.interp(np.arange(len(widths_all)), np.flatnonzero(known), widths_all[known])
    level = float(np.median(widths_all))
    # before the finger is first its own width, the profiles are not across it alone (a clamp, an end face seen at
    # an angle, a base clicked a few pixels off); within half a width beyond, a profile at all askew runs onto the clamp (or the base's face) on one side,
    # and its middle leaves the centreline: the first half width is carried straight back from the line beyond it
    cut = int(round(BASE_SHARE * level))
    near = float(np.median(widths_all[: int(3 * level)]))  # its width near the base (a tilted camera changes it)
    first = int(np.argmax(np.abs(widths_all - near) <= (1 - FULL_WIDTH_SHARE) * near)) + cut
    if len(pts) - first >= max(4, half_width) + cut:
        pts, widths_all, seen_both = pts[first:], widths_all[first:], seen_both[first:]
    window = max(5, int(SMOOTH_SHARE * 2 * half_width) | 1)
    tip_window = max(5, int(TIP_SMOOTH_SHARE * 2 * half_width) | 1)
    u, v, a = _smoothed(pts, window, tip_window)
    # the walk's profiles were across its own direction, which lags a bend by part of its chord: each point is
    # measured again across the smoothed line's direction there, twice, and smoothed again
    for _ in range(REFINE_PASSES):
        pts, widths_all = _remeasured(soft, u, v, a, steps, level, widths_all, seen_both)
        u, v, a = _smoothed(pts, window, tip_window)
    u, v, a, widths_all = _straight_from_base(u, v, a, widths_all, base_px)
    arc = np.r_[0.0, np.cumsum(np.hypot(*np.diff(np.column_stack([u, v]), axis=0).T))]
    s = np.arange(0.0, arc[-1] + 1e-9, 1.0)
    tangent = np.degrees(np.arctan2(np.interp(s, arc, np.sin(a)), np.interp(s, arc, np.cos(a))))
    u_r, v_r, wd = np.interp(s, arc, u), np.interp(s, arc, v), np.interp(s, arc, widths_all)
    return Centreline(s, u_r, v_r, tangent, wd, _walked(look, pts) | region)


def _smoothed(pts: np.ndarray, window: int, tip_window: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(u, v, tangent_rad)`` of points about a pixel apart, smoothed by a quadratic Savitzky-Golay filter of
    ``window`` points (fitted at the ends, not padded); the tangent counter-clockwise from +u as seen, v up.

    With ``tip_window``, the last half of that many points is the quadratic fitted to the last ``tip_window``
    points, blended in linearly from the short window's line: at an end the fit is one-sided, and the tangent
    there an extrapolation, so it takes a wider window than a point with neighbours on both sides (a boundary
    bandwidth), where the last profiles, running onto the end face, weigh less."""
    from scipy.signal import savgol_filter

    def fitted(n: int) -> np.ndarray:
        n = min(n, len(pts) if len(pts) % 2 else len(pts) - 1)
        return np.array([savgol_filter(pts[:, k], n, 2, deriv=d, mode="interp") for d in (0, 1) for k in (0, 1)])

    u, v, du, dv = fitted(window)
    if tip_window is not None and tip_window > window:
        long = fitted(tip_window)
        half = min(tip_window, len(pts)) // 2
        share = np.r_[np.zeros(len(pts) - half), np.linspace(0.0, 1.0, half)]
        u, v, du, dv = (1 - share) * np.array([u, v, du, dv]) + share * long
    return u, v, np.arctan2(-dv, du)


def _straight_from_base(u, v, a, widths: np.ndarray, base_px):
    """The line carried straight from the base to its first point, one pixel of arc at a time; its tangent there
    is the chord's (the finger leaves its clamp straight: over the few pixels before the line's first point, its
    curvature turns it by a fraction of a degree)."""
    base = np.asarray(base_px, dtype=float)
    chord = np.array([u[0], v[0]]) - base
    length = float(np.hypot(*chord))
    if length < 0.5:
        return u, v, a, widths
    x = np.arange(0.0, length, 1.0)[:, None] * chord / length
    along = math.atan2(-chord[1], chord[0])
    return (
        np.r_[base[0] + x[:, 0], u],
        np.r_[base[1] + x[:, 1], v],
        np.r_[np.full(len(x), along), a],
        np.r_[np.full(len(x), widths[0]), widths],
    )


def _remeasured(
    soft, u, v, a, steps, level: float, widths: np.ndarray, seen_both: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Each point moved to the middle of the profile across the direction ``a`` there; a point whose profile is
    not across a whole finger (a gap, a glare) is kept where it is, with its width. A point placed from one edge
    (``seen_both`` False) is placed again from that edge (:func:`_one_side`), its width kept."""
    out = np.column_stack([u, v]).astype(float)
    new_widths = np.array(widths, dtype=float)
    for k in range(len(out)):
        direction = np.array([math.cos(a[k]), -math.sin(a[k])])
        if seen_both[k]:
            edges = _across(soft, out[k], direction, steps)
            if edges is None or not (MIN_WIDTH_SHARE * level <= edges[1] - edges[0] <= MAX_WIDTH_GROWTH * level):
                continue
        else:
            one = _one_side(soft, out[k], direction, steps, new_widths[k])
            if one is None:
                continue
            edges = one[0]
        shift = 0.5 * (edges[0] + edges[1])
        if abs(shift) > MAX_SHIFT_SHARE * level:  # more than the walk's lag: the profile ran onto the end face
            continue
        out[k] += shift * np.array([-direction[1], direction[0]])
        new_widths[k] = edges[1] - edges[0]
    return out, new_widths
