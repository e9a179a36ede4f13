"""Following markers from frame to frame in a video: search near where they were, not the whole picture.

The marks' look is learned once, on the first frame (:func:`dak.vision.colour.learn_look`), and kept: a window
around one mark holds too little of the picture to learn from (a picked pixel is one of the first frame's). The
first frame (and any frame after one in which a
marker was lost) is searched whole with
:func:`dak.vision.detection.detect`. After that each marker is looked for where its last two
positions put it (constant velocity): its outline is refined from there at full resolution, as the
detector refines a candidate, and kept when it has about the last frame's radius; if that fails, a window
around the prediction is searched with the detector. A mark of any outline is, near its prediction, what of its
look stands out there (:func:`extent_near`): a band turning edge-on thins and fades below what makes a region.
When a marker is found in neither, the frame is searched whole again, and what that finds is
followed from there: each mark found that is the last frame's (mutual nearest neighbours, :func:`same_marks`) keeps its
motion, so that a mark faster than its window is predicted again from the next frame, not searched for whole in every
frame.
"""

from __future__ import annotations

import math

import numpy as np

from dak.core.exceptions import UsageError
from dak.vision.colour import Look, parse_appearance
from dak.vision.detection import Detection
from dak.vision.outline import ScoredPhoto, refine
from dak.vision.regions import MERGE_SHARE, SHAPES, detect_marks, detect_regions, learned_look

#: a marker's window, in marker radii plus its predicted motion, when refining from the prediction fails
WINDOW_RADII = 5.0
#: a refined marker must lie within this many radii of its prediction to be the same marker
MAX_JUMP_RADII = 1.5
#: and keep its radius within this share of the last frame's: a marker's size changes slowly, while a fit that
#: took in an edge beside it (a line of the paper, the finger's body) grows or shrinks at once
RADIUS_TOLERANCE = 0.06
#: a mark of any outline (``shape="any"``) may keep from this share of its last area to this many times it: near its
#: prediction it may shrink to whatever is left of it (a band turning edge-on narrows to a line a pixel or two wide,
#: a tape splitting leaves a part of it: what of its look lies within a radius and a half of where it was is its own)
AREA_SHARE_ANY = (0.0, 3.0)
#: near its prediction, a mark of any outline may fade to this score (half the look's threshold) and still be seen
FADED_SCORE = 0.25


class Tracker:
    """Markers followed across the frames of one video.

    Parameters
    ----------
    appearance
        As :func:`dak.vision.detection.detect` takes it.
    diameter_px
        A rough guess of the markers' diameter in pixels, for the first full search (found by itself
        without it).
    expected
        How many markers a frame must hold; a frame with fewer is searched whole next time. ``None``:
        whatever the first full search found.
    shape
        ``"round"`` (discs, refined from their outline) or ``"any"`` (regions at their centroid,
        :mod:`dak.vision.regions`), which follows a mark through frames where it turns edge-on or its tape
        splits by allowing its area to change by :data:`AREA_SHARE_ANY`.
    count
        How many marks there are, for the full searches (:func:`dak.vision.detection.detect`'s ``count``).
    """

    def __init__(
        self,
        appearance,
        diameter_px: float | None = None,
        expected: int | None = None,
        shape: str = "round",
        *,
        count: int | None = None,
    ) -> None:
        if shape not in SHAPES:
            raise UsageError(f"the shape must be round or any, not {shape!r}")
        self.look = parse_appearance(appearance)
        self.diameter_px = diameter_px
        self.expected = expected
        self.count = count
        self.shape = shape
        self._last: list[Detection] = []
        self._before: list[Detection] | None = None
        self.full_searches = 0

    def reset(self) -> None:
        """Forget the markers: the next frame is searched whole."""
        self._last, self._before = [], None

    def update(self, image: np.ndarray) -> list[Detection]:
        """The markers in this frame, in the order of the last frame's (a full search: top to bottom)."""
        if not self._last:
            return self._full(image)
        photo = ScoredPhoto(image, self.look)
        found: list[Detection] = []
        for i, last in enumerate(self._last):
            u, v = last.u_px, last.v_px
            if self._before is not None and i < len(self._before):
                u, v = 2 * u - self._before[i].u_px, 2 * v - self._before[i].v_px
            d = self._near(photo, image, last, u, v)
            if d is None:  # a marker lost (hidden, or faster than predicted): this frame is searched whole
                return self._full(image, previous=self._last)
            found.append(d)
        self._before, self._last = self._last, found
        return found

    def _full(self, image: np.ndarray, previous: list[Detection] | None = None) -> list[Detection]:
        """The frame searched whole; each mark found that is the last frame's (:func:`same_marks`) keeps its motion,
        so that a mark faster than a radius and a half a frame is predicted from the next frame on."""
        self.full_searches += 1
        if not isinstance(self.look, (str, Look)):  # learned once, on the first frame, and kept
            self.look, found = learned_look(image, self.look, self.diameter_px, self.shape, count=self.count)
        else:
            found = detect_marks(image, self.look, self.diameter_px, self.shape, count=self.count)
        if self.expected is not None and len(found) < self.expected:
            self.reset()
        else:
            self._last, self._before = found, same_marks(found, previous or [])
        return found

    def _near(self, photo: ScoredPhoto, image: np.ndarray, last: Detection, u: float, v: float) -> Detection | None:
        r = last.radius_px
        if self.shape == "any":
            return self._near_region(image, last, u, v)

        def same_size(k: Detection) -> bool:
            return abs(k.radius_px / r - 1) <= RADIUS_TOLERANCE

        d = refine(photo, v, u, r)
        if d is not None and math.hypot(d.u_px - u, d.v_px - v) <= MAX_JUMP_RADII * r and same_size(d):
            return d
        return _search_near(image, last, u, v, 4.0, lambda crop: detect_marks(crop, self.look, 2 * r), same_size)

    def _near_region(self, image: np.ndarray, last: Detection, u: float, v: float) -> Detection | None:
        """A mark of any outline near its prediction: what of its look stands out there (:func:`extent_near`), or else
        the nearest region of its look in a window around it, of a size it can grow to."""
        found = extent_near(image, self.look, last, u, v)
        if found is not None:
            return found
        r = last.radius_px
        return _search_near(
            image, last, u, v, 2.0, lambda crop: detect_regions(crop, self.look, 2 * r, area_share=AREA_SHARE_ANY)
        )


def extent_near(image: np.ndarray, look: str | Look, last: Detection, u: float, v: float) -> Detection | None:
    """A mark of any outline near its prediction ``(u, v)``: the middle of what of its look stands out there, or None.

    A band turning edge-on thins to a line two or three pixels wide. JPEG keeps colour at half resolution, so the
    line's score falls below the half that makes a region; under a translucent skin, it fades more at one end
    than at the other; a glitter texture breaks it into pieces. Where the mark is expected, though, nothing else
    of its look is. So the mark is what stands out of its look near the prediction:

    - the score's peak within :data:`MAX_JUMP_RADII` radii of the prediction, plus the motion, at least
      :data:`FADED_SCORE`;
    - the pixels of a quarter of that peak or more, joined to the peak's as :func:`dak.vision.regions.detect_regions`
      joins a mark's parts (within :data:`dak.vision.regions.MERGE_SHARE` of its diameter);
    - their area within :data:`AREA_SHARE_ANY` of the last one.

    Its centre is the middle of that extent, its pixels unweighted: weighted by the score, a band fading along its
    length would be centred towards its brighter end. None when the peak is fainter, or the extent larger.
    """
    import cv2

    from dak.vision.colour import as_float32, colour_score, is_colour, marker_score

    r = last.radius_px
    reach = MAX_JUMP_RADII * r + math.hypot(u - last.u_px, v - last.v_px)
    half = int(reach + 2 * r) + 2
    h, w = image.shape[:2]
    top, left = max(int(v) - half, 0), max(int(u) - half, 0)
    patch = as_float32(image[top : min(int(v) + half + 1, h), left : min(int(u) + half + 1, w)])
    if min(patch.shape[:2]) < 3:
        return None
    score = colour_score(patch, look) if is_colour(look) else marker_score(patch, look, max(3, int(4 * r)))
    rows, cols = np.mgrid[top : top + score.shape[0], left : left + score.shape[1]]
    near = np.where(np.hypot(cols - u, rows - v) <= reach, score, -1.0)
    at = np.unravel_index(int(np.argmax(near)), score.shape)
    peak = float(near[at])
    if peak < FADED_SCORE:
        return None
    seen = score >= 0.25 * peak
    away = cv2.distanceTransform((~seen).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    _, labels = cv2.connectedComponents((away <= max(1, round(MERGE_SHARE * 2 * r))).astype(np.uint8), connectivity=8)
    part = (labels == labels[at]) & seen
    area = int(part.sum())
    if area > AREA_SHARE_ANY[1] * math.pi * r**2:
        return None
    hull = cv2.convexHull(cv2.findNonZero(part.astype(np.uint8)))
    solidity = min(area / max(float(cv2.contourArea(hull)), 1.0), 1.0)
    return Detection(float(cols[part].mean()), float(rows[part].mean()), math.sqrt(area / math.pi), round(solidity, 4),
                     float(score[part].mean()))  # fmt: skip


def same_marks(found: list[Detection], previous: list[Detection]) -> list[Detection] | None:
    """For each mark ``found``, where it was in the previous frame: the previous mark that is its nearest and whose
    nearest it is (mutual nearest neighbours, ``scipy.spatial.cKDTree``: unambiguous while the marks move less than
    half their spacing a frame), or the mark itself when it has none (no motion known); None without a previous
    frame."""
    if not previous or not found:
        return None
    from scipy.spatial import cKDTree

    new = np.array([[d.u_px, d.v_px] for d in found])
    old = np.array([[d.u_px, d.v_px] for d in previous])
    _, to_old = cKDTree(old).query(new)
    _, to_new = cKDTree(new).query(old)
    return [previous[j] if to_new[j] == i else found[i] for i, j in enumerate(np.atleast_1d(to_old))]


def _search_near(image, last: Detection, u: float, v: float, min_side_radii: float, search, accept=None):
    """The detection of ``search`` (run on a window around the prediction ``(u, v)``) nearest the prediction,
    within :data:`MAX_JUMP_RADII` radii plus the predicted motion and passing ``accept``; None without one, or
    when the window at the picture's edge is narrower than ``min_side_radii`` radii."""
    r = last.radius_px
    motion = math.hypot(u - last.u_px, v - last.v_px)
    half = int(WINDOW_RADII * r + 2 * motion) + 4
    h, w = image.shape[:2]
    top, left = max(int(v) - half, 0), max(int(u) - half, 0)
    crop = image[top : min(int(v) + half + 1, h), left : min(int(u) + half + 1, w)]
    if min(crop.shape[:2]) < min_side_radii * r:
        return None
    near = [Detection(k.u_px + left, k.v_px + top, k.radius_px, k.score, k.contrast) for k in search(crop)]
    near = [
        k
        for k in near
        if math.hypot(k.u_px - u, k.v_px - v) <= MAX_JUMP_RADII * r + motion and (accept is None or accept(k))
    ]
    return min(near, key=lambda k: math.hypot(k.u_px - u, k.v_px - v)) if near else None
