"""The marks' look, learned from the photograph itself: step 1 of :func:`dak.vision.detection.detect`.

A user says what the marks look like in one of four ways (:func:`parse_appearance`): ``"dark"`` or
``"bright"`` (than their surroundings), a rough colour ``"R,G,B"`` (0-255), or ``"pick:U,V"``, a pixel on one
mark, as Fiji's Color Threshold and MATLAB's Color Thresholder let a user pick a colour from the image.

A typed colour or a picked pixel is only where the colour model starts. The model itself (:class:`Look`) is
learned from the photograph (:func:`learn_look`), on three principles:

1. **Hue is what a mark's colour keeps.** Shadow scales a mark's colour, glare and a translucent white skin
   over it mix it with a grey: both leave its hue in the opponent plane ``(2R - G - B, sqrt(3) (G - B))``
   (:func:`opponent_hue`) alone, where CIELAB's turns by 10-15 deg for a red seen through a white skin. So the
   marks are first looked for by that hue, widely (:data:`SEED_HUE_SIGMA_DEG`) around the colour given, among
   pixels coloured enough to have a hue.
2. **The marks are the compact regions of the hue nearest the colour given.** From the region nearest in hue,
   a mean shift over the regions' hues finds the marks' own (``_marks_hue``; a pick sets it); every compact
   region of a mark's size within :data:`CLUSTER_HUE_DEG` of it is a mark of that colour, however pale, dark or
   saturated. Their pixels give
   the model its hue, its hue spread and the saturation that counts fully: that of the palest of them. No
   single most saturated patch sets the scale, so a pale mark beside a vivid one still counts.
3. **Lightness is relative.** ``"dark"`` and ``"bright"`` are contrasts against the local background (a
   morphological closing or opening wider than a mark), so that exposure and shadows change nothing.

A video learns its look once, on its first frame, and keeps it (:class:`dak.vision.tracking.Tracker`): a
window around one mark holds too little of the picture to learn from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dak.core.exceptions import UsageError

#: a pixel of lightness L counts its chroma against ``0.5 L`` plus this, so that near-black pixels have no hue
CHROMA_FLOOR = 6.0
#: pixels whose saturation (chroma over half the lightness plus :data:`CHROMA_FLOOR`) is below this have no hue
#: worth the name: greys, white paper, a translucent skin (a pale mark under one: about 0.35)
MIN_SATURATION = 0.25
#: the first look for the marks: this wide in hue (the sigma of a von Mises weight) around the colour given
SEED_HUE_SIGMA_DEG = 20.0
#: a typed colour is rough: a rival look for the marks is sought this far from it (deg; beads over-exposed to
#: salmon are 20-35 deg off a typed red), in bands this far apart, each this wide either side of its centre (so
#: that each hue lies in one band or two: the marks of one colour, within 6 deg of each other, fall in one)
HUE_WINDOW_DEG = 45.0
BAND_STEP_DEG = 10.0
BAND_HALF_WIDTH_DEG = 10.0
#: between bands alike, the one nearer the colour given is taken: a von Mises prior this wide (deg)
BAND_PRIOR_SIGMA_DEG = 30.0
#: compact regions within this hue of the marks' hue are marks of one colour (real red beads and tape under one
#: light: within 6 deg of each other in opponent hue, pale or vivid; skin: 10-20 deg off them)
CLUSTER_HUE_DEG = 8.0
#: the learned hue tolerance is twice the marks' hue spread, kept within these bounds (deg): below, a bead's rim
#: and its blur into the background fall out; above, another colour comes in
HUE_SIGMA_BOUNDS_DEG = (8.0, 14.0)
#: a pixel counts fully as a mark from this share of the palest mark's median saturation, and from half of it at all
FLOOR_SHARE = 0.8
#: a region's colour is read within this share of its radius of its centre, away from the blend at its edge
CORE_SHARE = 0.7
#: a picked pixel's mark: the pixels connected to it within this CIELAB distance of its colour
PICK_DELTA_E = 18.0
#: without a compact region of the hue: the colour given, this wide in hue, full from twice MIN_SATURATION
DEFAULT_HUE_SIGMA_DEG = 10.0


@dataclass(frozen=True)
class Pick:
    """A pixel ``(u_px, v_px)`` on one mark (``"pick:U,V"``): the marks look like that mark."""

    u_px: float
    v_px: float


@dataclass(frozen=True)
class Look:
    """The marks' colour as one photograph shows it, learned by :func:`learn_look`.

    Attributes
    ----------
    rgb
        The marks' mean colour (sRGB, 0..1): the direction :class:`dak.vision.outline.ScoredPhoto` scores along.
    hue
        Their hue angle in the opponent plane (:func:`opponent_hue`), in radians.
    hue_sigma
        The hue tolerance (radians), the width of the von Mises weight of :func:`colour_score`.
    low, high
        A pixel's saturation counts from ``low``, fully from ``high`` (the palest mark's, :data:`FLOOR_SHARE`).
    marks
        How many compact regions the model was learned from (0: the colour given, unlearned).
    """

    rgb: tuple[float, float, float]
    hue: float
    hue_sigma: float
    low: float
    high: float
    marks: int = 0


def parse_appearance(text: Any) -> str | tuple[float, float, float] | Pick | Look:
    """``"dark"``, ``"bright"``, ``"R,G,B"`` (0-255), ``"pick:U,V"`` or a sequence of three numbers (0..1).

    A :class:`Look` (already learned) or a :class:`Pick` is returned as it is.

    Raises
    ------
    UsageError
        For anything else, with the forms allowed.
    """
    if isinstance(text, (Look, Pick)):
        return text
    forms = '"dark", "bright", a colour R,G,B (0-255) or pick:U,V (a pixel on one mark)'
    if isinstance(text, str):
        word = text.strip().lower()
        if word in ("dark", "bright"):
            return word
        if word.startswith("pick:"):
            try:
                u, v = (float(p) for p in word[5:].split(","))
            except ValueError:
                raise UsageError(f"the appearance must be {forms}, not {text!r}") from None
            if not (math.isfinite(u) and math.isfinite(v) and u >= 0 and v >= 0):
                raise UsageError(f"pick:U,V must be a pixel of the photograph (u, v >= 0), not {text!r}")
            return Pick(u, v)
        try:
            values = [float(p) for p in word.split(",")]
        except ValueError:
            values = []
        scale = 255.0
    else:
        try:
            values = [float(v) for v in text]
        except (TypeError, ValueError):
            values = []
        scale = 1.0
    if len(values) != 3 or not all(math.isfinite(v) and 0 <= v <= scale for v in values):
        raise UsageError(f"the appearance must be {forms}, not {text!r}")
    return tuple(v / scale for v in values)  # type: ignore[return-value]


def is_colour(look: Any) -> bool:
    """Whether a parsed appearance is a colour (typed, picked or learned), not ``"dark"`` or ``"bright"``."""
    return not isinstance(look, str)


def as_float32(image: np.ndarray) -> np.ndarray:
    """An image as float32 in 0..1 (``skimage.util.img_as_float32``; float32 is returned as it is)."""
    from skimage.util import img_as_float32

    return img_as_float32(image)


def lab(rgb: np.ndarray) -> np.ndarray:
    """CIELAB (D65) of float32 sRGB in 0..1: OpenCV's conversion, which agrees with ``skimage.color.rgb2lab``
    to about half a unit and is twenty times faster."""
    import cv2

    return cv2.cvtColor(np.ascontiguousarray(rgb, dtype=np.float32), cv2.COLOR_RGB2Lab)


def grey(image: np.ndarray) -> np.ndarray:
    """Luma (ITU-R BT.601: 0.299 R + 0.587 G + 0.114 B) of a float RGB image, by :func:`cv2.cvtColor`."""
    if image.ndim == 2:
        return image
    import cv2

    return cv2.cvtColor(np.ascontiguousarray(image, dtype=np.float32), cv2.COLOR_RGB2GRAY)


def background(grey_image: np.ndarray, appearance: str, size_px: int) -> np.ndarray:
    """The level around each pixel without the marks: a closing (dark marks) or an opening (bright ones)."""
    import cv2

    size = max(3, int(size_px) | 1)
    kernel = cv2.getStructuringElement(cv2.MORPH_RECT, (size, size))
    op = cv2.MORPH_CLOSE if appearance == "dark" else cv2.MORPH_OPEN
    return cv2.morphologyEx(grey_image, op, kernel, borderType=cv2.BORDER_REFLECT)


def contrast(grey_image: np.ndarray, ground: np.ndarray, appearance: str) -> np.ndarray:
    """Relative contrast of each pixel against its background ``ground``: positive where it looks like a mark."""
    if appearance == "dark":
        return (ground - grey_image) / np.maximum(ground, 1e-3)
    return (grey_image - ground) / np.maximum(grey_image, 1e-3)


#: relative contrast a dark or bright mark needs against its local background
MIN_CONTRAST = 0.3


def opponent_hue(rgb: np.ndarray) -> np.ndarray:
    """The hue angle (rad) of sRGB colours in the opponent plane ``(2R - G - B, sqrt(3) (G - B))``: 0 for red.

    A colour mixed with a grey (``a c + b (1, 1, 1)``: shading, over-exposure, a translucent white skin over a
    mark, the blur of its edge into white paper) keeps this hue exactly, where CIELAB's turns by 10-15 deg for a
    red mixed half with white.
    """
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return np.arctan2(math.sqrt(3) * (g - b), 2 * r - g - b)


def hue_and_saturation(rgb: np.ndarray, lab_image: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel's hue (:func:`opponent_hue`, rad) and its saturation: CIELAB chroma over lightness, which
    exposure leaves about alone (both scale with its cube root). ``lab_image``: ``lab(rgb)``, when made already."""
    lab_image = lab(rgb) if lab_image is None else lab_image
    a, b = lab_image[..., 1], lab_image[..., 2]
    return opponent_hue(rgb), np.hypot(a, b) / (0.5 * lab_image[..., 0] + CHROMA_FLOOR)


def _von_mises(hue: np.ndarray, centre: float, sigma: float) -> np.ndarray:
    """exp(-delta^2 / 2 sigma^2) for small hue differences delta, and 0 half a turn away."""
    return np.exp((np.cos(hue - centre) - 1) / sigma**2)


def _typed_hue(rgb: tuple[float, float, float]) -> float:
    return float(opponent_hue(np.asarray(rgb, dtype=float)))


def _circular_mean(angles: np.ndarray, weights: np.ndarray | None = None) -> float:
    w = np.ones_like(angles) if weights is None else weights
    return float(math.atan2(float((w * np.sin(angles)).sum()), float((w * np.cos(angles)).sum())))


def _wrap(angle):
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


def _picked_pixels(lab_image: np.ndarray, pick: Pick, factor: int) -> np.ndarray:
    """The mark under a picked pixel: the pixels connected to it within :data:`PICK_DELTA_E` of its colour
    (``skimage.segmentation.flood``), in the reduced copy ``lab_image``."""
    from skimage.segmentation import flood

    h, w = lab_image.shape[:2]
    row, col = int(round((pick.v_px + 0.5) / factor - 0.5)), int(round((pick.u_px + 0.5) / factor - 0.5))
    if not (0 <= row < h and 0 <= col < w):
        raise UsageError(
            f"pick:{pick.u_px:g},{pick.v_px:g} lies outside the photograph ({w * factor} x {h * factor} px)"
        )
    centre = np.median(lab_image[max(row - 1, 0) : row + 2, max(col - 1, 0) : col + 2].reshape(-1, 3), axis=0)
    distance = np.linalg.norm(lab_image - centre, axis=-1)
    distance[row, col] = 0.0
    return flood(distance, (row, col), tolerance=PICK_DELTA_E)


def picked_colour(image: np.ndarray, u_px: float, v_px: float) -> tuple[float, float, float]:
    """The mean colour (sRGB, 0..1) of the mark under a picked pixel: what ``pick:U,V`` starts from, as a colour
    that can be typed (``"R,G,B"``) and so used on other photographs of the same marks.

    Raises
    ------
    UsageError
        A grey picture, or a pixel outside it.
    """
    from dak.vision.candidates import reduced, reduction

    if image.ndim != 3:
        raise UsageError("a colour is picked on a colour photograph (this one is grey)")
    factor = reduction(image.shape, None)
    small = reduced(image, factor)
    pixels = _picked_pixels(lab(small), Pick(float(u_px), float(v_px)), factor)
    return tuple(float(c) for c in small[pixels].mean(axis=0))  # type: ignore[return-value]


def _cores(
    hue: np.ndarray, saturation: np.ndarray, seed: float, min_area: float, max_area: float
) -> list[tuple[np.ndarray, np.ndarray]]:
    """The cores of the compact regions of about the seed's hue (:func:`dak.vision.candidates.candidates`, split
    where a mark touches something of its hue but paler, such as skin): the ``(rows, cols)`` of their pixels
    within :data:`CORE_SHARE` of each region's radius of its centre."""
    from dak.vision.candidates import candidates

    weight = _von_mises(hue, seed, math.radians(SEED_HUE_SIGMA_DEG))
    score = (weight * np.clip(saturation / MIN_SATURATION - 1.0, 0.0, 1.0)).astype(np.float32)
    height, width = hue.shape
    cores = []
    for row, col, r, _ in candidates(
        score, (weight * saturation).astype(np.float32), min_area, max_area, touching=False
    ):
        reach = CORE_SHARE * r
        top, left = max(int(row - reach), 0), max(int(col - reach), 0)
        bottom, right = min(int(row + reach) + 2, height), min(int(col + reach) + 2, width)
        rows, cols = np.mgrid[top:bottom, left:right]
        inside = ((rows - row) ** 2 + (cols - col) ** 2 <= reach**2) & (score[top:bottom, left:right] > 0.5)
        if inside.any():
            cores.append((rows[inside], cols[inside]))
    return cores


def _marks_hue(hues: np.ndarray, areas: np.ndarray, seed: float) -> float:
    """The marks' hue: from the compact region nearest the colour given in hue, a mean shift (the area-weighted
    circular mean of the regions within :data:`CLUSTER_HUE_DEG` of it, five times), so that the marks, not the
    one region that happened to be nearest, set it and a region of another colour at the cluster's edge falls out."""
    centre = float(hues[int(np.argmin(np.abs(_wrap(hues - seed))))])
    weights = areas * _von_mises(hues, seed, math.radians(SEED_HUE_SIGMA_DEG))
    limit = math.radians(CLUSTER_HUE_DEG)
    for _ in range(5):
        near = np.abs(_wrap(hues - centre)) <= limit
        centre = _circular_mean(hues[near], weights[near])
    return centre


def _ring(shape: tuple[int, ...], row: float, col: float, r: float) -> tuple[tuple[int, int, int, int], np.ndarray]:
    """The ring 1.3-2 radii ``r`` out from ``row, col`` (what is around a mark): its box ``(top, bottom, left,
    right)`` in a picture of ``shape`` and the ring's mask within it."""
    height, width = shape[:2]
    top, left = max(int(row - 2 * r) - 1, 0), max(int(col - 2 * r) - 1, 0)
    bottom, right = min(int(row + 2 * r) + 2, height), min(int(col + 2 * r) + 2, width)
    rr, cc = np.mgrid[top:bottom, left:right]
    distance = np.hypot(rr - row, cc - col)
    return (top, bottom, left, right), (distance >= 1.3 * r) & (distance <= 2 * r)


def _regions_of_band(
    hue: np.ndarray, saturation: np.ndarray, centre: float, min_area: float, max_area: float, offset=None
) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """The compact regions of one hue band, each as ``(likeness, rows, cols)``.

    The band: pixels within :data:`BAND_HALF_WIDTH_DEG` of ``centre`` and coloured enough to have a hue
    (:data:`MIN_SATURATION`), opened by a pixel and their holes filled (a highlight). A region's likeness to a mark
    is its roundness (its area over its smallest enclosing circle's: a disc 1, a square 0.64, a bar three times as
    long as wide 0.3) times its isolation (the share of the ring around it, 1.3-2 radii out, that is not of its
    look: a mark stands out from what is around it, the grain of wood or a patch of skin does not). Its pixels
    are those within :data:`CORE_SHARE` of its radius of its centre, away from the blend at its edge.
    """
    import cv2

    from dak.vision.candidates import compact, fill_holes

    half = math.radians(BAND_HALF_WIDTH_DEG)
    if offset is None:  # each pixel's hue less the band's centre; or less a seed, and ``centre`` relative to it
        offset, centre = _wrap(hue - centre).astype(np.float32), 0.0
    band = (np.abs(offset - np.float32(centre)) <= half) & (saturation >= MIN_SATURATION)
    band = fill_holes(cv2.morphologyEx(band.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8)).astype(bool))
    n, labels, stats, centroids = cv2.connectedComponentsWithStats(band.astype(np.uint8), connectivity=8)
    out = []
    for k in range(1, n):
        x, y, w, h, area = stats[k]
        if not compact(w, h, area, min_area, max_area):
            continue
        rows, cols = np.nonzero(labels[y : y + h, x : x + w] == k)
        (_, _), enclosing = cv2.minEnclosingCircle(np.column_stack([cols, rows]).astype(np.float32))
        roundness = min(float(area) / (math.pi * max(enclosing, 0.5) ** 2), 1.0)
        row, col, r = centroids[k][1], centroids[k][0], math.sqrt(area / math.pi)
        (top, bottom, left, right), ring = _ring(hue.shape, row, col, r)
        own_hue = _circular_mean(hue[rows + y, cols + x])
        own_saturation = float(np.median(saturation[rows + y, cols + x]))
        alike = (np.abs(_wrap(hue[top:bottom, left:right] - own_hue)) <= 2 * half) & (
            saturation[top:bottom, left:right] >= 0.5 * own_saturation
        )
        isolation = 1.0 - float(alike[ring].mean()) if ring.any() else 0.0
        core = (rows - (row - y)) ** 2 + (cols - (col - x)) ** 2 <= (CORE_SHARE * r) ** 2
        if core.any():
            out.append((roundness * isolation, rows[core] + y, cols[core] + x))
    return out


def _marks_band(
    hue: np.ndarray, saturation: np.ndarray, seed: float, min_area: float, max_area: float
) -> tuple[float, list[tuple[np.ndarray, np.ndarray]]]:
    """The hue band of the marks, and their pixels: of the bands every :data:`BAND_STEP_DEG` within
    :data:`HUE_WINDOW_DEG` of the colour given, the one whose compact regions are the most mark-like.

    A typed colour is rough (``220,40,40`` for beads over-exposed to salmon, 20-30 deg off it in hue), and
    what is nearest to it in hue may be something else (a pink strip, skin): the marks are told by what they
    are, compact regions that stand out, not by being nearest. A band's weight is the sum of its regions' squared
    likeness to a mark (:func:`_regions_of_band`; squared, so that a few marks outweigh a hundred specks of grain,
    and tape bands, compact but not round, still outweigh nothing), times a prior that falls off slowly away from
    the colour given (:data:`BAND_PRIOR_SIGMA_DEG`), for ties.
    """
    best: tuple[float, float, list] = (0.0, seed, [])
    steps = int(HUE_WINDOW_DEG // BAND_STEP_DEG)
    offset = _wrap(hue - seed).astype(np.float32)  # once: hue less the seed's, in (-pi, pi]
    chromatic_offset = offset[saturation >= MIN_SATURATION]
    for k in range(-steps, steps + 1):
        step = math.radians(k * BAND_STEP_DEG)
        if np.count_nonzero(np.abs(chromatic_offset - step) <= math.radians(BAND_HALF_WIDTH_DEG)) < min_area:
            continue
        centre = seed + step
        regions = _regions_of_band(hue, saturation, step, min_area, max_area, offset)
        prior = math.exp((math.cos(centre - seed) - 1) / math.radians(BAND_PRIOR_SIGMA_DEG) ** 2)
        weight = prior * sum(likeness**2 for likeness, _, _ in regions)  # a few marks outweigh many specks
        if weight > best[0]:
            top = max(likeness for likeness, _, _ in regions)  # the marks are alike: those as mark-like as the best
            best = (weight, centre, [(rows, cols) for likeness, rows, cols in regions if likeness >= 0.5 * top])
    return best[1], best[2]


def learn_look(
    rgb: np.ndarray, appearance: Any, min_area: float = 3.0, max_area: float = np.inf, *, factor: int = 1
) -> str | Look:
    """The marks' look in this picture, from the appearance given (see the module for the principles).

    Parameters
    ----------
    rgb
        The picture (a reduced copy), float RGB in 0..1; grey for ``"dark"`` and ``"bright"``.
    appearance
        As :func:`parse_appearance` takes it. ``"dark"``, ``"bright"`` and a :class:`Look` are returned as they are.
    min_area, max_area
        A mark's area in ``rgb``'s pixels: compact regions outside these are not marks.
    factor
        How many full-resolution pixels one of ``rgb``'s is across (a :class:`Pick` is in full-resolution pixels).

    Raises
    ------
    UsageError
        A colour on a grey picture, or a pick outside it.
    """
    look = parse_appearance(appearance)
    if isinstance(look, (str, Look)):
        return look
    if rgb.ndim != 3:
        raise UsageError("a coloured mark needs a colour photograph (this one is grey)")
    lab_image = lab(rgb)
    hue, saturation = hue_and_saturation(rgb, lab_image)
    picked = _picked_pixels(lab_image, look, factor) if isinstance(look, Pick) else None
    if picked is not None:
        seed = _circular_mean(hue[picked], saturation[picked])
        seed_rgb = tuple(float(c) for c in rgb[picked].mean(axis=0))
    else:
        seed, seed_rgb = _typed_hue(look), tuple(look)
    unlearned = Look(seed_rgb, seed, math.radians(DEFAULT_HUE_SIGMA_DEG), MIN_SATURATION, 2 * MIN_SATURATION)  # type: ignore[arg-type]
    cores = _cores(hue, saturation, seed, min_area, max_area)
    hues = [_circular_mean(hue[c], saturation[c]) for c in cores]  # c: (rows, cols) of a core's pixels
    if picked is not None:
        centre_hue = seed
    elif cores:
        centre_hue = _marks_hue(np.array(hues), np.array([float(len(c[0])) for c in cores]), seed)
    else:
        return unlearned
    limit = math.radians(CLUSTER_HUE_DEG)
    marks = [c for c, h in zip(cores, hues) if abs(float(_wrap(h - centre_hue))) <= limit]
    if picked is not None:
        marks = [np.nonzero(picked & (saturation >= MIN_SATURATION))] + [c for c in marks if not picked[c].any()]
        marks = [m for m in marks if len(m[0])]
    return _look_of(rgb, hue, saturation, marks) if marks else unlearned


def _look_of(
    rgb: np.ndarray, hue: np.ndarray, saturation: np.ndarray, marks: list[tuple[np.ndarray, np.ndarray]]
) -> Look:
    """The colour model of the marks whose pixels are ``marks`` (``(rows, cols)`` each): their hue, twice their
    hue spread (within :data:`HUE_SIGMA_BOUNDS_DEG`; the spread of their pixels, or of the marks' own hues, each
    mark counted once, when that is wider), and the saturation of the palest of them."""
    pixels = np.zeros(hue.shape, bool)
    for m in marks:
        pixels[m] = True
    centre = _circular_mean(hue[pixels], saturation[pixels])
    spread = 1.4826 * float(np.median(np.abs(_wrap(hue[pixels] - centre))))  # the median absolute deviation
    # and at least the marks' own spread, each mark counted once: a clamp band ten times an end mark's area holds
    # most of the pixels, and the same tape under more skin turns 10-15 deg in hue
    own = np.array([_circular_mean(hue[m], saturation[m]) for m in marks])
    spread = max(spread, 1.4826 * float(np.median(np.abs(_wrap(own - centre)))))
    low, high = (math.radians(b) for b in HUE_SIGMA_BOUNDS_DEG)
    floor = max(FLOOR_SHARE * min(float(np.median(saturation[m])) for m in marks), MIN_SATURATION)
    mean_rgb = tuple(float(c) for c in rgb[pixels].mean(axis=0))
    return Look(mean_rgb, centre, min(max(2 * spread, low), high), 0.5 * floor, floor, len(marks))  # type: ignore[arg-type]


def rival_look(rgb: np.ndarray, look: Look, appearance: Any, min_area: float, max_area: float) -> Look | None:
    """A second colour model for a typed colour, when the photograph offers one: the marks' look if they are not
    what is nearest the colour typed (the band search of ``_marks_band``), or None when that is ``look`` itself.

    A typed colour is rough, and the compact regions nearest it in hue may be something else: the segments of
    a pink strip between its ribs beside beads over-exposed to salmon, 20-30 deg off a typed red. The band of
    the most mark-like compact regions within :data:`HUE_WINDOW_DEG` is the rival; the detector keeps the look
    under which more of the photograph is marks (:func:`dak.vision.detection.better_look`).
    """
    if isinstance(parse_appearance(appearance), (str, Look, Pick)) or rgb.ndim != 3:
        return None
    hue, saturation = hue_and_saturation(rgb)
    _, marks = _marks_band(hue, saturation, _typed_hue(parse_appearance(appearance)), min_area, max_area)
    if not marks:
        return None
    # a rival the first look already sees is none: each of its marks scores half or more under the first look (of the
    # first look's hue, pale tape under a skin is a rival where the first look learned from a saturated band alone),
    # and stands out under it (the ring around it scores less: beads nearly a pink strip's hue are seen with it)
    if all(_seen_as_mark(rgb, look, rows, cols) for rows, cols in marks):
        return None
    return _look_of(rgb, hue, saturation, marks)


def _seen_as_mark(rgb: np.ndarray, look: Look, rows: np.ndarray, cols: np.ndarray) -> bool:
    """Whether a mark whose core pixels are ``rows, cols`` is a mark under ``look``: its core scores half or more,
    and the ring around it (1.3-2 of its radius out, the radius its core's over :data:`CORE_SHARE`) less than half."""
    core = colour_score(rgb[rows, cols][None], look)
    if float(np.median(core)) < 0.5:
        return False
    r = math.sqrt(len(rows) / math.pi) / CORE_SHARE
    (top, bottom, left, right), ring = _ring(rgb.shape[:2], float(rows.mean()), float(cols.mean()), r)
    return not ring.any() or float(np.mean(colour_score(rgb[top:bottom, left:right][ring][None], look) >= 0.5)) < 0.25


def colour_score(rgb: np.ndarray, look: Look, *, graded: bool = False) -> np.ndarray:
    """How much each pixel looks like the marks, in 0..1: closeness to their hue (a von Mises weight of the
    learned tolerance) times a ramp of saturation from ``look.low`` to ``look.high``.

    ``graded``: the hue weight times the saturation over ``look.high``, not clipped, so that a mark more
    saturated than what it touches (a bead in a hand of its hue) stands above it where the clipped score is 1 on
    both (:func:`dak.vision.candidates.candidates` splits a region at levels of this).
    """
    hue, saturation = hue_and_saturation(rgb)
    weight = _von_mises(hue, look.hue, look.hue_sigma)
    if graded:
        return (weight * saturation / look.high).astype(np.float32)
    ramp = np.clip((saturation - look.low) / (look.high - look.low), 0.0, 1.0)
    return (ramp * weight).astype(np.float32)


def marker_score(image: np.ndarray, look: str | Look, background_px: int = 61) -> np.ndarray:
    """How mark-like each pixel is, in 0..1, for a picture or a reduced copy.

    Parameters
    ----------
    image
        ``(H, W)`` grey or ``(H, W, 3)`` RGB, float in 0..1 or 8/16-bit integers.
    look
        ``"dark"``, ``"bright"`` or a learned :class:`Look` (:func:`learn_look`).
    background_px
        Width of the neighbourhood whose level is the background of a dark or bright mark; wider than a mark.
    """
    image = as_float32(image)
    if isinstance(look, str):
        g = grey(image)
        return np.clip(contrast(g, background(g, look, background_px), look) / (2 * MIN_CONTRAST), 0.0, 1.0).astype(
            np.float32
        )
    if image.ndim != 3:
        raise UsageError("a coloured mark needs a colour photograph (this one is grey)")
    return colour_score(image, look)
