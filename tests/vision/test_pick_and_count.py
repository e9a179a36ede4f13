"""The marks' look picked from the photograph (``pick:U,V``), and the count of marks a finger has (``--count``).

Each photograph is drawn by :mod:`dak.examples.scene`; the truth is where the beads were drawn.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from cli_run import run

from dak.core.exceptions import UsageError
from dak.examples.photographs import example_model
from dak.examples.scene import Scene, photograph, save_jpeg, tilted_camera
from dak.vision.colour import Pick, parse_appearance
from dak.vision.detection import detect

RED = "220,40,40"
SIZE = (800, 1000)


@pytest.fixture(scope="module")
def scene_and_truth():
    """Washed-out salmon beads beside a hand of a near hue: the typed red is 10-20 deg of hue off the beads."""
    joints = example_model().shape(0.5)
    camera = tilted_camera((15.0, -5.0), 10.0, SIZE, tilt_deg=8.0, tilt_axis_deg=40.0)
    image = photograph(joints, camera, Scene(background="plain", marker_rgb=(0.94, 0.60, 0.55), hand=True), seed=4)
    return image, camera.to_pixels(joints)


def _errors_px(found, truth_px):
    f = np.array([[d.u_px, d.v_px] for d in found]).reshape(-1, 2)
    return np.array([np.min(np.hypot(*(f - t).T)) for t in truth_px])


def test_pick_reads_one_pixel_on_a_mark_as_the_marks_colour(scene_and_truth):
    image, truth = scene_and_truth
    u, v = truth[3]
    found = detect(image, f"pick:{u:.0f},{v:.0f}")
    assert len(found) == len(truth)
    assert _errors_px(found, truth).max() <= 0.05 * 20  # a twentieth of the 2 mm (20 px) bead
    # the same beads as the colour typed, each within a hundredth of a pixel
    typed = detect(image, RED)
    np.testing.assert_allclose([d.u_px for d in found], [d.u_px for d in typed], atol=0.01)


def test_a_pick_outside_the_photograph_or_malformed_is_refused_with_the_forms_allowed(scene_and_truth):
    image, _ = scene_and_truth
    with pytest.raises(UsageError, match="outside the photograph"):
        detect(image, "pick:5000,10")
    with pytest.raises(UsageError, match=r"pick:U,V \(a pixel on one mark\)"):
        parse_appearance("pick:12")
    assert parse_appearance("pick:12.5, 40") == Pick(12.5, 40.0)


def test_a_typed_colour_is_always_0_to_255():
    """A typed 1,1,1 is near black, as 2,2,2 is: the scale is not guessed from the largest value."""
    assert parse_appearance("1,1,1") == pytest.approx((1 / 255,) * 3)
    assert parse_appearance((1.0, 1.0, 1.0)) == (1.0, 1.0, 1.0)  # a sequence is 0..1, as read_image gives
    with pytest.raises(UsageError):
        parse_appearance("300,0,0")


def test_count_keeps_the_most_mark_like_and_returns_fewer_when_fewer_stand_out(scene_and_truth):
    image, truth = scene_and_truth
    every = detect(image, RED, count=len(truth))
    assert len(every) == len(truth) and _errors_px(every, truth).max() <= 1.0
    three = detect(image, RED, count=3)
    assert len(three) == 3
    kept = {(round(d.u_px, 3), round(d.v_px, 3)) for d in every}
    assert {(round(d.u_px, 3), round(d.v_px, 3)) for d in three} <= kept
    assert len(detect(image, RED, count=len(truth) + 4)) == len(truth)  # no mark made up to reach the count
    for bad in (0, -2, 2.5, True):
        with pytest.raises(UsageError, match="count must be a whole number"):
            detect(image, RED, count=bad)


def test_dak_detect_takes_pick_and_count_and_says_when_fewer_marks_stand_out(scene_and_truth, tmp_path):
    image, truth = scene_and_truth
    save_jpeg(image, tmp_path / "salmon.jpg", quality=90)
    out = tmp_path / "detections.csv"
    u, v = truth[2]
    result = run("detect", tmp_path / "salmon.jpg", "--appearance", f"pick:{u:.0f},{v:.0f}", "--count", 9, "-o", out)
    assert result.returncode == 0, result.stderr
    assert f"only {len(truth)} marks stand out, fewer than --count 9" in result.stderr
    assert len(pd.read_csv(out)) == len(truth)
    bad = run("detect", tmp_path / "salmon.jpg", "--appearance", "pick:9999,1", "-o", tmp_path / "none.csv")
    assert bad.returncode == 2 and "outside the photograph" in bad.stderr and "Traceback" not in bad.stderr
    assert not (tmp_path / "none.csv").exists()
