"""The marks' look in one photograph: step 1 of :func:`dak.vision.detection.detect`.

A user says what the marks look like in one of four ways (:func:`parse_appearance`): ``"dark"`` or
``"bright"`` (than their surroundings), a rough colour ``"R,G,B"`` (0-255), or ``"pick:U,V"``, a pixel on one
mark, as Fiji's Color Threshold and MATLAB's Color Thresholder let a user pick a colour from the image: the
colour of the pixels connected to it within :data:`PICK_DELTA_E` (CIELAB) becomes the colour given.

A colour given is rough (real red beads were seen 4-8 deg of hue off ``220,40,40``), so the photograph's own
colour of the marks is taken (:func:`learn_look`): the hue of its most saturated patch of about the colour given,
and a saturation relative to that patch's, so that a washed-out mark counts, and skin or wood of about the same
hue, which is paler, does not. ``"dark"`` and ``"bright"`` are contrasts against the local background (a
morphological closing or opening wider than a mark), so that exposure and shadows change nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dak.core.exceptions import UsageError

#: a pixel of lightness L counts its chroma against ``0.5 L`` plus this, so that near-black pixels have no hue
CHROMA_FLOOR = 6.0
#: hue tolerance of a coloured mark (deg, the sigma of a von Mises weight in CIELAB hue angle)
HUE_SIGMA_DEG = 10.0
#: the saturation a mark's pixel needs, as a share of the photograph's most saturated mark-sized patch of the
#: hue: 0 at the first, full at the second. Real beads, dyed through, are the most saturated thing of their hue in
#: the picture; skin and wood of about the same hue reach half to two thirds of their saturation (seen on phone
#: photographs of red beads held in a hand), and a washed-out bead keeps its share because the share is relative
SATURATION_RAMP = (0.5, 0.8)
#: below this saturation nothing is coloured enough to set the scale (greys: 0; a pale skin tone: about 1)
MIN_TOP_SATURATION = 1.0
#: the photograph's own hue of the marks may be this far from the colour given (deg)
MAX_HUE_SHIFT_DEG = 15.0
#: a picked pixel's mark: the pixels connected to it within this CIELAB distance of its colour
PICK_DELTA_E = 18.0


@dataclass(frozen=True)
class Pick:
    """A pixel ``(u_px, v_px)`` on one mark (``"pick:U,V"``): the marks look like that mark."""

    u_px: float
    v_px: float


@dataclass(frozen=True)
class Look:
    """The marks' colour as one photograph shows it (:func:`learn_look`).

    Attributes
    ----------
    rgb
        The colour given (typed, or the picked mark's mean; sRGB, 0..1): the direction
        :class:`dak.vision.outline.ScoredPhoto` scores along.
    hue
        The marks' CIELAB hue angle in this photograph, in radians.
    hue_sigma
        The hue tolerance (radians), the width of the von Mises weight of :func:`colour_score`.
    low, high
        A pixel's saturation counts from ``low``, fully from ``high`` (:data:`SATURATION_RAMP` of the photograph's
        most saturated patch of the hue).
    """

    rgb: tuple[float, float, float]
    hue: float
    hue_sigma: float
    low: float
    high: float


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
    """An image as float32 in 0..1 (:func:`skimage.util.img_as_float32`; float32 is returned as it is)."""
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


def hue_and_saturation(lab_image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel's CIELAB hue angle (rad) and its saturation: chroma over lightness, which exposure leaves
    about alone (both scale with its cube root)."""
    a, b = lab_image[..., 1], lab_image[..., 2]
    return np.arctan2(b, a), np.hypot(a, b) / (0.5 * lab_image[..., 0] + CHROMA_FLOOR)


def _von_mises(hue: np.ndarray, centre: float, sigma: float) -> np.ndarray:
    """exp(-delta^2 / 2 sigma^2) for small hue differences delta, and 0 half a turn away."""
    return np.exp((np.cos(hue - centre) - 1) / sigma**2)


def _typed_hue(rgb: tuple[float, float, float]) -> float:
    from skimage.color import rgb2lab

    v = rgb2lab(np.asarray(rgb, dtype=float).reshape(1, 1, 3))[0, 0]
    return float(math.atan2(v[2], v[1]))


def _picked_pixels(lab_image: np.ndarray, pick: Pick, factor: int) -> np.ndarray:
    """The mark under a picked pixel: the pixels connected to it within :data:`PICK_DELTA_E` of its colour."""
    from skimage.segmentation import flood

    h, w = lab_image.shape[:2]
    row, col = int(round((pick.v_px + 0.5) / factor - 0.5)), int(round((pick.u_px + 0.5) / factor - 0.5))
    if not (0 <= row < h and 0 <= col < w):
        raise UsageError(
            f"pick:{pick.u_px:g},{pick.v_px:g} lies outside the photograph ({w * factor} x {h * factor} px)"
        )
    top, left = max(row - 1, 0), max(col - 1, 0)
    centre = np.median(lab_image[top : row + 2, left : col + 2].reshape(-1, 3), axis=0)
    distance = np.linalg.norm(lab_image - centre, axis=-1)
    seeded = distance.copy()
    seeded[row, col] = 0.0
    return flood(seeded, (row, col), tolerance=PICK_DELTA_E)


def learn_look(rgb: np.ndarray, appearance: Any, *, factor: int = 1) -> str | Look:
    """The marks' look in this picture, from the appearance given (see the module).

    The most saturated patch of about the hue given is the 5 x 5 opening's maximum of hue closeness times
    saturation (a speck or a line of colour fringe does not set it); its pixels' mean hue, within
    :data:`MAX_HUE_SHIFT_DEG` of the hue given, is the marks' hue, and its saturation the scale, at least
    :data:`MIN_TOP_SATURATION`.

    Parameters
    ----------
    rgb
        The picture (a reduced copy), float RGB in 0..1; grey for ``"dark"`` and ``"bright"``.
    appearance
        As :func:`parse_appearance` takes it. ``"dark"``, ``"bright"`` and a :class:`Look` are returned as they are.
    factor
        How many full-resolution pixels one of ``rgb``'s is across (a :class:`Pick` is in full-resolution pixels).

    Raises
    ------
    UsageError
        A colour on a grey picture, or a pick outside it.
    """
    import cv2

    look = parse_appearance(appearance)
    if isinstance(look, (str, Look)):
        return look
    if rgb.ndim != 3:
        raise UsageError("a coloured mark needs a colour photograph (this one is grey)")
    lab_image = lab(rgb)
    if isinstance(look, Pick):
        look = tuple(float(c) for c in rgb[_picked_pixels(lab_image, look, factor)].mean(axis=0))
    typed = _typed_hue(look)
    sigma = math.radians(HUE_SIGMA_DEG)
    hue, saturation = hue_and_saturation(lab_image)
    weight = _von_mises(hue, typed, sigma)
    opened = cv2.morphologyEx((weight * saturation).astype(np.float32), cv2.MORPH_OPEN, np.ones((5, 5), np.uint8))
    peak = float(opened.max()) if opened.size else 0.0
    low, high = SATURATION_RAMP
    if peak < MIN_TOP_SATURATION:
        return Look(look, typed, sigma, low * MIN_TOP_SATURATION, high * MIN_TOP_SATURATION)
    patch = opened >= 0.9 * peak
    a, b = float(lab_image[..., 1][patch].mean()), float(lab_image[..., 2][patch].mean())
    shift = (math.atan2(b, a) - typed + math.pi) % (2 * math.pi) - math.pi
    limit = math.radians(MAX_HUE_SHIFT_DEG)
    centre = typed + min(max(shift, -limit), limit)
    top = max(float(np.median(saturation[patch])), MIN_TOP_SATURATION)
    return Look(look, centre, sigma, low * top, high * top)


def colour_score(lab_image: np.ndarray, look: Look) -> np.ndarray:
    """How much each pixel looks like the marks, in 0..1: closeness to their hue (a von Mises weight) times a
    ramp of saturation from ``look.low`` to ``look.high``, so that a washed-out or underexposed mark counts, skin
    or wood a hue or two away does not, and neither does skin of the same hue, which is paler."""
    hue, saturation = hue_and_saturation(lab_image)
    ramp = np.clip((saturation - look.low) / (look.high - look.low), 0.0, 1.0)
    return (ramp * _von_mises(hue, look.hue, look.hue_sigma)).astype(np.float32)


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
    return colour_score(lab(image), look)
