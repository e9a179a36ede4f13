"""Marks found by what they look like in the photograph itself (issue 38's kept-back failures, drawn).

Each scene is drawn by :mod:`dak.examples.scene` as the kept-back files were described: the detector is given
what a user would type (the colour 220,40,40 and a diameter 10 % off) and must find every mark, nothing else,
each within a fifth of its diameter. The webcam and tape scenes failed before the look was learned from the
photograph (hue in the opponent plane, the marks' hue as the mode of the compact regions near the colour given)
and before the separating direction's second look; the marks of two sizes need the count (``count=``).
"""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from dak.examples.photographs import REFERENCE_MM, example_model
from dak.examples.scene import Board, Scene, photograph, tilted_camera
from dak.vision.candidates import fill_holes
from dak.vision.detection import detect
from dak.vision.regions import detect_marks
from dak.vision.tracking import Tracker

RED = "220,40,40"


@pytest.fixture(scope="module")
def model():
    return example_model()


def _jpeg(image: np.ndarray, quality: int) -> np.ndarray:
    """The picture as a camera writes it: 8-bit JPEG at ``quality`` (chroma at half resolution), read back."""
    buffer = io.BytesIO()
    Image.fromarray(np.round(np.clip(image, 0, 1) * 255).astype(np.uint8)).save(buffer, "JPEG", quality=quality)
    return np.asarray(Image.open(io.BytesIO(buffer.getvalue()))).astype(np.float32) / 255


def _matched(found, truth_px: np.ndarray, diameter_px: float) -> tuple[int, int, np.ndarray]:
    """(marks found within a fifth of a diameter, detections left over, each mark's error in diameters)."""
    got = np.array([[d.u_px, d.v_px] for d in found]).reshape(-1, 2)
    used: set[int] = set()
    errors = []
    for t in truth_px:
        if len(got) == 0:
            errors.append(np.inf)
            continue
        distance = np.hypot(*(got - t).T)
        k = int(np.argmin(distance))
        errors.append(distance[k] / diameter_px)
        if distance[k] <= 0.2 * diameter_px and k not in used:
            used.add(k)
    return len(used), len(got) - len(used), np.round(errors, 3)


def _webcam(model, seed: int):
    """A 640 x 480 webcam photograph at JPEG quality 70: beads 20 px across, over-exposed to a pale salmon
    (R at 255), on a pink strip between dark grey ribs, a checkerboard behind."""
    joints = np.vstack([REFERENCE_MM, model.shape(0.5)])
    camera = tilted_camera(tuple(joints.mean(axis=0)), 8.0, (480, 640), tilt_deg=5.0, tilt_axis_deg=30.0)
    scene = Scene(
        background="plain", board=Board((11, 8), 6.0, (-40.0, -30.0)), reference_mm=REFERENCE_MM,
        marker_rgb=(1.0, 0.70, 0.58), marker_diameter_mm=2.5, body_rgb=(0.86, 0.55, 0.62),
        ribs=(4.0, 1.6, (0.30, 0.30, 0.32)), light=1.25,
    )  # fmt: skip
    return _jpeg(photograph(joints[1:], camera, scene, seed=seed), 70), camera.to_pixels(joints)


@pytest.mark.parametrize("seed", [4, 5])
def test_over_exposed_webcam_beads_on_a_pink_ribbed_strip(model, seed):
    """The pink strip is as close to the beads' colour as a projection on "bead minus background" can tell on
    one side: the outline there is found along the direction that separates the bead from every side."""
    image, truth = _webcam(model, seed)
    found, extra, errors = _matched(detect(image, RED, 22.0), truth, 20.0)
    assert (found, extra) == (len(truth), 0), errors


def test_the_webcam_beads_from_a_picked_pixel(model):
    image, truth = _webcam(model, 4)
    u, v = truth[3]
    found, extra, errors = _matched(detect(image, f"pick:{u:.0f},{v:.0f}", 22.0), truth, 20.0)
    assert (found, extra) == (len(truth), 0), errors


#: blur (px), the board's corner (mm), the strip's grey and thickness (mm), pressure (bar), seed
OUT_OF_FOCUS_ON_A_BOARD = [
    (5.0, (-29, -27), (0.30, 0.30, 0.32), 4.0, 0.3, 5),
    (9.0, (-26, -31), (0.12, 0.12, 0.13), 2.5, 0.7, 4),
]


@pytest.mark.parametrize(
    ("blur_px", "corner_mm", "body_rgb", "thickness_mm", "pressure_bar", "seed"), OUT_OF_FOCUS_ON_A_BOARD
)
def test_vivid_beads_at_a_dark_strips_edge_over_a_checkerboard_out_of_focus(
    model, blur_px, corner_mm, body_rgb, thickness_mm, pressure_bar, seed
):
    """Beads 50 px across pinned at the edge of a dark strip, over white and black squares, out of focus. The blur
    makes the region of the bead's colour reach into the dark strip (a red darkened keeps its hue), and the
    outline sought from that region's size alone went to the strip (0.35 diameters off) or was refused; it is
    sought from the guessed size too. The detector before the learned look found these as well: this guards
    the change, and draws the kept-back photograph's failure only as closely as its description allows."""
    joints = model.shape(pressure_bar)
    camera = tilted_camera(tuple(joints.mean(axis=0)), 20.0, (1500, 2000), tilt_deg=6.0, tilt_axis_deg=30.0)
    scene = Scene(
        background="plain", board=Board((13, 9), 8.0, corner_mm), marker_diameter_mm=2.5, body_rgb=body_rgb,
        body_thickness_mm=thickness_mm, marker_rgb=(0.85, 0.05, 0.08),
    )  # fmt: skip
    image = _jpeg(photograph(joints, camera, scene, seed=seed, blur_px=blur_px), 85)
    found, extra, errors = _matched(detect(image, RED, 55.0), camera.to_pixels(joints), 50.0)
    assert (found, extra) == (len(joints), 0), errors
    assert errors.max() <= 0.1, errors


def test_a_bead_a_third_hidden_by_the_strips_edge_among_whole_ones_is_found(model):
    """Vivid beads 50 px across on a dark strip over a checkerboard, one a third hidden by the strip's edge, and a
    diameter guessed 25 % large. The hidden bead's arc fits a circle about 0.8 of its neighbours', below the guess's
    tolerance: it was dropped as a speck. The marks found near the guess now set the size it is judged by."""
    joints = model.shape(0.4)
    camera = tilted_camera(tuple(joints.mean(axis=0)), 20.0, (1500, 2000), tilt_deg=6.0, tilt_axis_deg=30.0)
    scene = Scene(
        background="plain", board=Board((13, 9), 8.0, (-33.35, -31.95)), marker_diameter_mm=2.5,
        body_rgb=(0.15, 0.15, 0.15), body_thickness_mm=2.5, marker_rgb=(0.85, 0.05, 0.08), hidden=(1,),
    )  # fmt: skip
    image = _jpeg(photograph(joints, camera, scene, seed=31, blur_px=3.0), 85)
    found, extra, errors = _matched(detect(image, RED, 55.0), camera.to_pixels(joints), 44.0)  # 44 px drawn
    assert (found, extra) == (len(joints), 0), errors  # each within a fifth of a diameter
    assert errors[1] <= 0.1, errors  # the hidden one


def _tape(model, pressure_bar: float, edge_on: tuple[int, ...] = ()):
    """Red tape bands on a finger under a translucent white skin: a saturated band at the clamp, five pale ones
    with a glitter texture (the same tape seen through more skin), lined paper behind."""
    joints = model.shape(pressure_bar)
    camera = tilted_camera((22.0, 14.0), 12.0, (768, 720))
    vivid, pale = (0.80, 0.08, 0.10), (0.85, 0.45, 0.48)
    scene = Scene(
        background="lined", marker="band", marker_rgbs=(vivid,) + (pale,) * 5, marker_scales=(1.3,) + (0.8,) * 5,
        marker_texture="glitter", skin_over_marks=(0.92, 0.92, 0.90, 0.35), edge_on=edge_on,
        marker_diameter_mm=3.0, body_rgb=(0.88, 0.88, 0.86), body_thickness_mm=6.0,
    )  # fmt: skip
    return _jpeg(photograph(joints, camera, scene, seed=4), 80), camera.to_pixels(joints)


def test_pale_glitter_tape_under_skin_beside_a_saturated_band(model):
    """Mixed with the skin's white, the pale bands keep the saturated band's opponent hue (CIELAB's turns by
    10-15 deg): one colour model holds all six."""
    image, truth = _tape(model, 0.6)
    found, extra, errors = _matched(detect_marks(image, RED, 36.0, "any"), truth, 33.0)
    assert (found, extra) == (len(truth), 0), errors


def test_pale_tape_turning_edge_on_is_followed(model):
    frames = [_tape(model, p, (5,) if k >= 2 else ()) for k, p in enumerate([0.6, 0.65, 0.7, 0.75])]
    tracker = Tracker(RED, 36.0, shape="any")
    for image, truth in frames:
        found, extra, errors = _matched(tracker.update(image), truth, 33.0)
        assert (found, extra) == (len(truth), 0), errors


def test_a_clamp_band_twice_the_end_marks_with_the_count_known(model):
    """Marks of one colour whose sizes differ by two times: the guessed size keeps one of them out, the count
    (the geometry's markers) keeps all."""
    joints = model.shape(0.5)
    camera = tilted_camera(tuple(joints.mean(axis=0)), 10.0, (800, 1000), tilt_deg=8.0, tilt_axis_deg=40.0)
    scene = Scene(background="wood", hand=True, marker_scales=(2.0, 1, 1, 1, 1, 1), marker_diameter_mm=2.5)
    image = _jpeg(photograph(joints, camera, scene, seed=4), 88)
    found, extra, errors = _matched(detect(image, RED, 27.0, count=len(joints)), camera.to_pixels(joints), 25.0)
    assert (found, extra) == (len(joints), 0), errors


def test_fill_holes_fills_as_scipy_does():
    from scipy import ndimage

    rng = np.random.default_rng(7)
    for _ in range(200):
        mask = rng.random((int(rng.integers(1, 40)), int(rng.integers(1, 40)))) < rng.uniform(0.1, 0.9)
        assert np.array_equal(fill_holes(mask), ndimage.binary_fill_holes(mask))


def _band_mask(image: np.ndarray) -> np.ndarray:
    return (image[..., 0] - image[..., 1]) > 0.15


def test_a_band_turned_about_its_length_keeps_its_length_and_narrows(model):
    """``Scene.marker_turns``: a tape band turning towards edge-on (cos 72 deg = 0.31 of its width seen) is a sliver
    as long as the band, not a dot's ellipse."""
    from skimage.measure import label, regionprops

    joints = model.shape(0.0)  # straight along +x: the band's width along x, its length across, along y
    camera = tilted_camera(tuple(joints.mean(axis=0)), 12.0, (300, 800))
    sizes = []
    for seen in (1.0, 0.31):
        scene = Scene(
            marker="band", marker_turns=(1.0,) * 5 + (seen,), body_rgb=(0.9, 0.9, 0.9), marker_rgb=(0.8, 0.1, 0.1)
        )
        mask = _band_mask(photograph(joints, camera, scene, seed=1, noise=0.0))
        tip = max(regionprops(label(mask)), key=lambda r: r.centroid[1])  # the band at the tip, rightmost
        rows, cols = tip.coords.T
        sizes.append((np.ptp(cols) + 1, np.ptp(rows) + 1))  # along the strip, across it
    (along_face, across_face), (along_turned, across_turned) = sizes
    assert abs(across_turned - across_face) <= 1
    assert abs(along_turned / along_face - 0.31) <= 0.1, sizes


def test_a_skin_over_the_marks_covers_each_mark_wholly(model):
    """A band under a translucent skin reaches past the body's edge: the skin covers it there too (it lies on the
    mark), so the mark is as pale beyond the body's edge as within it."""
    joints = model.shape(0.0)
    camera = tilted_camera(tuple(joints.mean(axis=0)), 12.0, (300, 800))
    scene = Scene(
        marker="band", body_rgb=(0.9, 0.9, 0.88), marker_rgb=(0.8, 0.1, 0.1), skin_over_marks=(0.92, 0.92, 0.9, 0.5)
    )
    image = photograph(joints, camera, scene, seed=1, noise=0.0)
    # the body runs from 0.6 mm on the strip's one side (+y here) to 8 mm on its other; the band 1.6 mm either way
    u, beyond_v = camera.to_pixels(joints[2:3] + [0.0, 1.2])[0]  # past the body's edge
    over_v = camera.to_pixels(joints[2:3] + [0.0, -1.2])[0][1]  # over the body
    beyond, over = image[int(round(beyond_v)), int(round(u))], image[int(round(over_v)), int(round(u))]
    assert np.allclose(beyond, over, atol=0.03), (beyond, over)


def test_a_hand_lit_warm_as_saturated_as_the_beads_gives_no_extra(model):
    """A hand lit warm is as saturated as red beads and of their hue (a phone photograph of a strip held between a
    hand's fingers): none of its patches, however round, is a bead, since none stands out as the beads do (without
    the marks' common contrast in :func:`dak.vision.detection._distinct`, three patches were taken)."""
    joints = model.shape(0.06)
    camera = tilted_camera(tuple(joints.mean(axis=0)), 25.6 / 2.0, (1200, 1600), tilt_deg=5.9, tilt_axis_deg=129.0,
                           roll_deg=24.0)  # fmt: skip
    scene = Scene(background="plain", hand=True, skin_rgb=(0.74, 0.19, 0.16), light=1.13)
    image = _jpeg(photograph(joints, camera, scene, seed=4, blur_px=2.8), 88)
    found, extra, errors = _matched(detect(image, RED, 23.0), camera.to_pixels(joints), 25.6)
    assert (found, extra) == (len(joints), 0), errors


def test_a_candidate_taken_again_among_marks_found_stands_out_as_they_do():
    """A hand lit warm is of the beads' look, and smooth: its pads and creases, split into regions of a bead's size,
    show arcs of a circle at a tenth of the beads' contrast. A candidate refused by the first looks, among marks found,
    is taken again by its colour alone or as half hidden only when it stands out as the marks do (a phone photograph
    of a strip twisted between a hand's fingers had eight such patches taken for beads)."""
    from scipy import ndimage

    from dak.vision.colour import Look
    from dak.vision.detection import SIZE_FACTOR, _by_colour_among
    from dak.vision.outline import ScoredPhoto, refine, refine_by_colour

    radius = 30.0
    rows, cols = np.mgrid[0:420, 0:420].astype(np.float32)
    image = np.empty((420, 420, 3), np.float32)
    image[:] = (0.93, 0.92, 0.90)
    skin = ((cols > 210) & (rows > 210)).astype(np.float32)[..., None]
    image = image * (1 - skin) + skin * np.array([0.50, 0.20, 0.14], np.float32)  # a hand lit warm
    discs = [((315, 315), (0.58, 0.232, 0.164))] + [(c, (0.85, 0.1, 0.1)) for c in ((100, 100), (100, 300), (300, 100))]
    for (u, v), rgb in discs:  # a pad on the hand, a little lighter than the skin, and three red beads
        a = np.clip(radius - np.hypot(cols - u, rows - v), 0, 1)[..., None]
        image = image * (1 - a) + a * np.array(rgb, np.float32)
    photo = ScoredPhoto(
        ndimage.gaussian_filter(image, (1.5, 1.5, 0)), Look((0.71, 0.18, 0.14), 0.075, 0.14, 0.77, 1.55, 4)
    )
    beads = [refine(photo, v, u, radius) for (u, v), _ in discs[1:]]
    pad = refine_by_colour(photo, 315.0, 315.0, radius)
    assert pad is not None and pad.contrast < 0.1 * min(b.contrast for b in beads)  # a circle, and a faint one
    found = _by_colour_among(photo, beads, [(315.0, 315.0, [radius], None)], 2 * radius, SIZE_FACTOR)
    assert [(round(d.u_px), round(d.v_px)) for d in found] == [(100, 100), (100, 300), (300, 100)]
