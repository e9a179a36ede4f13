"""Following markers from frame to frame, and a moving bead's centre under motion blur."""

from __future__ import annotations

import numpy as np
import pytest

from dak.examples.scene import Scene, photograph, tilted_camera
from dak.vision.detection import detect
from dak.vision.tracking import Tracker

CAMERA = tilted_camera((10.0, 0.0), 6.0, (120, 200), tilt_deg=5.0)
SCENE = Scene(background="lined", marker_diameter_mm=3.0)


def _beads(centres_mm, exposure_mm=None, seed=0):
    """Three beads (a 3-link finger's joints) at ``centres_mm``; with ``exposure_mm`` each moves by that much
    (mm, over 9 instants) while the shutter is open, as a moving finger does, and the sensor's noise is added once."""
    centres = np.asarray(centres_mm, dtype=float)
    if exposure_mm is None:
        return photograph(centres, CAMERA, SCENE, seed=seed, noise=0.003)
    shifts = np.linspace(-0.5, 0.5, 9)[:, None, None] * np.asarray(exposure_mm)[None, None, :]
    image = np.mean([photograph(centres + d, CAMERA, SCENE, seed=seed, noise=0.0) for d in shifts], axis=0)
    image = image + np.random.default_rng(seed + 1).normal(0.0, 0.004, image.shape)
    return np.clip(image, 0.0, 1.0).astype(np.float32)


@pytest.mark.parametrize("tip_y_mm", [-1.5, 0.0, 1.5])
def test_a_blurred_bead_is_found_at_the_middle_of_its_motion(tip_y_mm):
    # the tip bead moves 4.6 px while the shutter is open: its outline's fall is a plateau, whose middle is the
    # edge. At -1.5 mm its edge runs along a line of the paper, where the steepest point of that plateau put the
    # centre 0.58 px off (the estimator before the blur's run was taken into account).
    centres = np.array([[0.0, 0.0], [10.0, 0.0], [20.0, tip_y_mm]])
    image = _beads(centres, (0.15, 0.75))
    truth = CAMERA.to_pixels(centres)
    found = detect(image, "220,40,40")
    assert len(found) == 3
    for d in found:
        assert np.min(np.hypot(truth[:, 0] - d.u_px, truth[:, 1] - d.v_px)) < 0.3


def test_the_tracker_follows_the_markers_and_searches_whole_when_one_is_lost():
    tracker = Tracker("220,40,40", expected=3)
    path = [np.array([[0.0, 0.0], [10.0, 0.0], [20.0, 0.4 * k]]) for k in range(6)]
    for k, centres in enumerate(path):
        found = tracker.update(_beads(centres, seed=k))
        truth = CAMERA.to_pixels(centres)
        assert len(found) == 3
        for d in found:
            assert np.min(np.hypot(truth[:, 0] - d.u_px, truth[:, 1] - d.v_px)) < 0.2
    assert tracker.full_searches == 1  # the first frame only
    # the tip bead jumps far between two frames: lost near its prediction, so that frame is searched whole
    far = np.array([[0.0, 0.0], [10.0, 0.0], [18.0, -6.0]])
    found = tracker.update(_beads(far, seed=9))
    assert tracker.full_searches == 2 and len(found) == 3


def test_a_mark_found_by_a_whole_frame_search_keeps_its_motion():
    """Mutual nearest neighbours (:func:`dak.vision.tracking.same_marks`): each mark found is the last frame's mark
    whose nearest it is, and a mark with none (a new one, or two that swapped their nearest) has no motion."""
    from dak.vision.detection import Detection
    from dak.vision.tracking import same_marks

    def at(u, v):
        return Detection(u, v, 5.0, 1.0, 1.0)

    before = [at(0, 0), at(40, 0), at(80, 0)]
    now = [at(6, 3), at(47, 2), at(130, 0)]  # the third moved farther than half the spacing: nobody's nearest
    assert same_marks(now, before) == [before[0], before[1], now[2]]
    assert same_marks(now, []) is None


def test_a_mark_faster_than_its_window_is_followed_after_one_whole_frame_search():
    """The tip bead moves 18 px a frame, twice its radius: the first step has no motion to predict
    it, and that frame is searched whole; from there on the motion is kept, and it is followed. Before, a whole-frame
    search forgot the motion, and every frame was searched whole."""
    tracker = Tracker("220,40,40", expected=3)
    for k in range(6):
        centres = np.array([[0.0, 0.0], [10.0, 0.0], [20.0, -7.5 + 3.0 * k]])  # 3 mm = 18 px a frame
        found = tracker.update(_beads(centres, seed=k))
        truth = CAMERA.to_pixels(centres)
        assert len(found) == 3
        for d in found:
            assert np.min(np.hypot(truth[:, 0] - d.u_px, truth[:, 1] - d.v_px)) < 0.3
    assert tracker.full_searches == 2  # the first frame, and the second (no motion known yet)
