"""Scenes drawn at random (``benchmarks/held_out.py``) that the detector failed before the marks were told by what
they are (the rival look of :func:`dak.vision.detection.better_look`), marks of any outline were let differ in size, a
candidate refused among marks found was looked at by its colour alone (:func:`dak.vision.outline.refine_by_colour`),
the marks found set their own size window, a tracker kept its marks' motion across a whole-frame search, and a
rival look was refused only when each of its marks stood out under the first, and a disc of its neighbours' radius half
hidden by something of its look was taken on the half that shows (:func:`dak.vision.outline.half_hidden`), and a
tracker took a mark of any outline near its prediction as the extent of its look there
(:func:`dak.vision.tracking.extent_near`), and a look's hue spread was at least its marks' own.

Each was one draw among thirty of its kind, failed before the change, and passes after it; ``make held-out`` prints
the whole of each kind. The detector is given what a user types: the colour 220,40,40 and a diameter 10 % off.
"""

from __future__ import annotations

import pytest
from held_out import draw, score

#: (kind, scene): what the detector found before the change
FAILED_BEFORE = [
    ("tape", 0),  # the pale bands, not the saturated band at the clamp (2.3 times their size)
    ("tape", 1),  # the same
    ("tape", 27),  # eleven extras: the red margin of lined paper, cut by the blue lines into pieces of the tape's size
    ("webcam_pale", 3),  # no bead: the look learned was the pink strip's, nearest the colour typed
    ("webcam_pale", 25),  # one bead: the same
    ("webcam", 26),  # no bead: the same, beads drawn as the kept-back photograph shows them
    ("tape_video", 10),  # eight frames: the look learned on the first was the saturated band's alone
    # drawn since the skin covers each mark wholly (the part of a band past the body's edge had been vivid) and the
    # tip band turns over five frames:
    ("tape", 9),  # the saturated band missed: 2.7 times the guess, past the guess's window before its neighbours'
    ("tape", 26),  # nothing: the pale bands' look refused as the first look's hue, though that look saw none of them
    ("tape_video", 9),  # nothing, in any frame: the same
    ("tape_video", 12),  # the tip band lost as a sliver a fifth of its width: a whole-frame search forgot the motion
    ("edge", 2),  # the bead the strip's edge hides in part, out of focus: its lit core's circle, a speck (third look)
    ("edge", 20),  # the same
    ("webcam_pale", 7),  # no bead: their band's look refused as seen by the first, though the strip around each scored
    # as high (a rival is none only when each of its marks stands out under the first look)
    ("webcam_pale", 9),  # the bead over a white square of the board, its lower half on the strip: half its outline on
    # a circle (a disc of its neighbours' radius, half hidden by something of its look, is a disc)
    ("webcam_pale", 29),  # the same
    ("tape_video", 0),  # the tip band lost in the last frame, a sliver scoring a third of its look (below half): near
    # its prediction, a mark of any outline is the extent of what of its look stands out there
    ("tape_video", 2),  # the same band found by its brighter end, 0.27 of a diameter off: that extent's middle
    ("tape_video", 26),  # nothing, in any frame: the look learned held the pale bands, but its hue tolerance was the
    # saturated band's alone (ten times their area); a look's spread is at least its marks' own, each counted once
]


def _marked(kind: str, scene: int):
    """A video's scenes (eight frames drawn and followed, a second or more each) run with ``make test-slow``, which
    keeps ``make test`` within its two minutes."""
    return pytest.param(kind, scene, marks=pytest.mark.slow) if kind == "tape_video" else (kind, scene)


@pytest.mark.parametrize(("kind", "scene"), [_marked(*k) for k in FAILED_BEFORE])
def test_a_scene_drawn_at_random_that_failed_before(kind, scene):
    result = score(draw(kind, scene))
    assert result.whole, result
    assert max(result.errors) <= 0.2, result


def test_the_held_out_score_counts_a_miss_and_an_extra():
    drawn = draw("classic", 0)
    whole = score(drawn)
    assert whole.whole and whole.marks == len(drawn.truth_px)
    moved = drawn._replace(truth_px=drawn.truth_px + [0.0, 3 * drawn.diameter_px])  # no mark where these are
    missed = score(moved)
    assert (missed.found, missed.extra) == (0, whole.marks)
