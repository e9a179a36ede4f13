"""A finger without marks measured by its outline (``dak outline``, :mod:`dak.vision.centreline`), on fingers drawn
by :mod:`dak.examples.scene` with ``marker="none"``: their drawn midline (:func:`~dak.examples.scene.body_midline`)
is the truth. The line is compared in the bending plane (mm), through the camera that drew it."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from cli_run import run
from PIL import Image

from dak.core.exceptions import UsageError
from dak.examples.photographs import example_model
from dak.examples.scene import Scene, body_midline, photograph, tilted_camera
from dak.vision.accuracy import centreline_errors
from dak.vision.centreline import centreline
from dak.vision.video import write_video

THICKNESS_MM = 8.0
BRIGHT_ON_BLACK = Scene(
    background="black", marker="none", body_rgb=(0.92, 0.92, 0.90), body_thickness_mm=THICKNESS_MM,
    ribs=(4.0, 0.8, (0.85, 0.80, 0.45)), tube=(2.5, (0.85, 0.85, 0.85)), tip_tag=(0, 6.0),
)  # fmt: skip


@pytest.fixture(scope="module")
def model():
    return example_model()


def _toward(camera, midline_mm) -> float:
    step = np.diff(camera.to_pixels(midline_mm[:2]), axis=0)[0]
    return math.degrees(math.atan2(-step[1], step[0]))


@pytest.mark.parametrize("tilt_deg", [0.0, 25.0])
@pytest.mark.parametrize("pressure_bar", [0.3, 0.6])
def test_a_bright_finger_with_a_tube_beside_its_base_and_a_tag_at_its_tip(model, pressure_bar, tilt_deg):
    """The tube leaves the base beside the finger and the tag hangs on a dark cap beyond its tip: the line follows
    neither. Its joints between the ends lie within 0.5 mm of the drawn midline, square-on and under a camera 25 deg
    out of square; it ends within 2 mm of the tip (the opening rounds the end face, which is left out), and its tip
    tangent is within 1 deg of the midline's last segment (measured 0.2-0.8 deg; 0.8-5.7 deg with the interior's
    window at the tip too)."""
    joints = model.shape(pressure_bar)
    midline = body_midline(joints, THICKNESS_MM)
    camera = tilted_camera(tuple(joints.mean(axis=0)), 10.0, (960, 1280), tilt_deg=tilt_deg, tilt_axis_deg=30.0)
    image = photograph(joints, camera, BRIGHT_ON_BLACK, seed=3)
    line = centreline(image, "bright", tuple(camera.to_pixels(midline[:1])[0]))  # the direction found by itself
    length, truth, errors, tip_deg = centreline_errors(line, camera, midline)
    assert truth - 2.0 <= length <= truth + 0.5, (length, truth)
    assert errors[1:-1].max() <= 0.5, errors
    assert abs(tip_deg) <= 1.0


@pytest.mark.parametrize(
    "glare", [None, (20.0, 9.0, 0.35), (30.0, 12.0, 0.35), (30.0, 12.0, 0.5, 0.1), (25.0, 15.0, 0.6, 0.1)]
)
def test_a_translucent_finger_on_lined_paper_clamped_at_its_middle_is_measured_half_by_half(model, glare):
    """A two-sided finger seen through its translucent skin, the paper's lines showing, a clamp band across its
    middle: each call measures one half, ``toward_deg`` telling them apart, and neither crosses into the other.
    With a tape's glare over a third of the lower half's width for one to two widths of its length (the finger's
    look is not there), the line goes on from the edge that is seen, half a width in from it. The tip's tangent is
    within 1 deg of the drawn midline's last segment without a glare. A glare within the
    body, a tenth of its width in from the inside of the bend, is a hole in its look, and the strip beside it is
    thinner than the opening: without its holes filled the line ended at the glare, 31-38 mm short."""
    half = model.shape(0.5)
    rel = half - half[0]
    upper = half[0] + np.column_stack([rel[:, 1], rel[:, 0]])  # up, bending right
    lower = half[0] + np.column_stack([rel[:, 1], -rel[:, 0]])  # down, bending right: a C
    joints = np.vstack([lower[::-1], upper[1:]])
    middle = len(half) - 1
    scene = Scene(
        background="lined", marker="none", body_rgb=(0.55, 0.62, 0.75), body_opacity=0.8, body_thickness_mm=6.0,
        clamp_at=middle, glare=glare,
    )  # fmt: skip
    camera = tilted_camera(tuple(joints.mean(axis=0)), 6.0, (736, 720))
    image = photograph(joints, camera, scene, seed=5)
    midline = body_midline(joints, 6.0)
    for half_mm in (midline[middle:], midline[middle::-1]):
        line = centreline(image, "dark", tuple(camera.to_pixels(half_mm[:1])[0]), _toward(camera, half_mm))
        length, truth, errors, tip_deg = centreline_errors(line, camera, half_mm)
        assert truth - 3.0 <= length <= truth + 0.5, (length, truth)
        assert errors[:-1].max() <= 0.5, errors
        # (a glare near one half changes where the walk ends there, and on lined paper the last profiles cross the
        # paper's lines: measured 0.04-0.19 deg without a glare, 1.96-3.19 deg with one)
        assert abs(tip_deg) <= (1.0 if glare is None else 3.5)


@pytest.mark.parametrize(("extra_px", "taper_px"), [(12, 10), (14, 14), (10, 6)])
def test_a_finger_wider_near_its_base_goes_on_past_where_it_narrows(extra_px, taper_px):
    """Tape of the finger's look beside it near the base widens its region by a quarter to a third over three widths;
    where the tape ends, the width falls as fast as at the end face. The finger's look goes on ahead, so the walk
    does too, to the tip 300 px beyond (without that check it ended where the tape does, at 130 px of 431)."""
    image = np.full((200, 500), 0.1, np.float32)
    image[80:120, 20:460] = 0.9  # the finger, 40 px wide, from its base at u = 20 to its end face at u = 460
    for u in range(20, 150 + taper_px):  # the tape along its upper edge, to u = 150, its end tapering back
        extra = extra_px if u < 150 else extra_px * (1 - (u - 150) / taper_px)
        image[int(round(80 - extra)) : 80, u] = 0.9
    line = centreline(image, "bright", (20.0, 100.0), 0.0)
    assert 425.0 <= line.length_px <= 440.0, line.length_px
    assert abs(line.v_px[-50:] - 99.5).max() <= 0.5


def test_no_finger_of_that_look_at_the_base_is_refused_in_one_line(model, tmp_path):
    joints = model.shape(0.4)
    camera = tilted_camera(tuple(joints.mean(axis=0)), 10.0, (480, 640))
    image = photograph(joints, camera, BRIGHT_ON_BLACK, seed=1)
    with pytest.raises(UsageError, match="no region of that look touches the base"):
        centreline(image, "bright", (5.0, 5.0))
    path = tmp_path / "finger.png"
    Image.fromarray(np.round(image * 255).astype(np.uint8)).save(path)
    out = tmp_path / "centreline.csv"
    result = run("outline", path, "--appearance", "bright", "--base", "5,5", "-o", out)
    assert result.returncode != 0 and not out.exists()
    assert result.stderr.count("\n") == 1 and "finger.png" in result.stderr and "Traceback" not in result.stderr
    result = run("outline", path, "--appearance", "bright", "--base", "five,5", "-o", out)
    assert result.returncode != 0 and "--base" in result.stderr and not out.exists()


def test_dak_outline_writes_a_centreline_per_photograph_and_per_frame(model, tmp_path):
    frames, paths = [], []
    for k, p in enumerate([0.3, 0.5]):
        joints = model.shape(p)
        camera = tilted_camera(tuple(model.shape(0.4).mean(axis=0)), 8.0, (480, 640))
        image = np.round(photograph(joints, camera, BRIGHT_ON_BLACK, seed=2) * 255).astype(np.uint8)
        frames.append(image)
        paths.append(tmp_path / f"p{k}.png")
        Image.fromarray(image).save(paths[-1])
    base = camera.to_pixels(body_midline(model.shape(0.3), THICKNESS_MM)[:1])[0]
    out = tmp_path / "centreline.csv"
    result = run(
        "outline", *paths, "--appearance", "bright", "--base", f"{base[0]:.1f},{base[1]:.1f}", "-o", out,
        "--overlay", tmp_path / "overlays",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    table = pd.read_csv(out)
    assert list(table.columns) == ["image", "s_px", "u_px", "v_px", "tangent_deg", "width_px"]
    assert table.groupby("image")["s_px"].apply(lambda s: bool((np.diff(s) == 1.0).all())).all()  # every pixel of arc
    assert sorted(p.name for p in (tmp_path / "overlays").iterdir()) == ["p0_centreline.png", "p1_centreline.png"]
    video = write_video(tmp_path / "finger.mp4", frames, 30.0)
    result = run("outline", video, "--appearance", "bright", "--base", f"{base[0]:.1f},{base[1]:.1f}", "-o", out)
    assert result.returncode == 0, result.stderr
    table = pd.read_csv(out)
    assert list(table.columns[:2]) == ["frame", "time_s"] and sorted(table["frame"].unique()) == [0, 1]
    tips = table.groupby("frame")["tangent_deg"].last()
    assert tips[1] > tips[0]  # the finger bent further, counter-clockwise as seen


def test_the_committed_outline_examples_are_drawn_again_and_each_is_measured_whole(tmp_path):
    """data/examples/outline/ is what make_outline_examples draws, byte for byte, and each photograph's line runs
    from the base the docs give to the tip (at 80 kPa the first zone near the base caught only a corner, and the
    finger's width was taken as 6 px: the line stopped after one pixel)."""
    from dak.examples.photographs import OUTLINE_KPA, make_outline_examples, outline_base_px
    from dak.io.config import DATA_DIR

    make_outline_examples(tmp_path)
    for name in [f"finger_{kpa}kPa.jpg" for kpa in OUTLINE_KPA] + ["IMAGES.csv", "FRAME.json"]:
        assert (tmp_path / name).read_bytes() == (DATA_DIR / "examples" / "outline" / name).read_bytes()
    u, v = outline_base_px()
    assert (round(u), round(v)) == (138, 293)  # as the docs print it
    out = tmp_path / "centreline.csv"
    photos = sorted((DATA_DIR / "examples" / "outline").glob("*.jpg"))
    result = run("outline", *photos, "--appearance", "bright", "--base", "138,293", "-o", out)
    assert result.returncode == 0, result.stderr
    lengths = pd.read_csv(out).groupby("image")["s_px"].max()
    assert (lengths > 0.9 * 52.0 * 7.0).all(), lengths  # the links, 52 mm at 7 px/mm, less the end face
