"""Real photographs: beads with highlights, textures, skin and stamps; boards, dots, lenses; clicked points; bad input.

The renderings come from :mod:`dak.examples.scene`, drawn as hard as the photographs of the real-photographs
issue; the committed examples under data/examples/photos and data/examples/lens come from the same code.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from cli_run import run

import dak
from dak.core.exceptions import DataError
from dak.examples.photographs import BOARD, REFERENCE_MM, example_model
from dak.examples.scene import Board, Scene, board_view, photograph, save_jpeg, tilted_camera
from dak.io.config import DATA_DIR
from dak.vision.detection import detect
from dak.vision.frame import frame_from_dict
from dak.vision.measure import measure_image

EXAMPLES = DATA_DIR / "examples"
PHOTOS, LENS = EXAMPLES / "photos", EXAMPLES / "lens"
GEOMETRY = EXAMPLES / "geometry.json"
RED = "220,40,40"


@pytest.fixture(scope="module")
def model():
    return example_model()


def _nearest(found, truth_px):
    f = np.array([[d.u_px, d.v_px] for d in found])
    return np.array([np.min(np.hypot(*(f - t).T)) for t in truth_px])


SMALL = (800, 1000)  # a quarter of the examples' pixels keeps the suite fast; 10 px/mm as they are

HARD = {  # what made the real photographs hard, one scene each (the finger at 0.5 bar)
    "wood, a hand, a date stamp": Scene(
        background="wood", hand=True, date_stamp="2026 03 02", reference_mm=REFERENCE_MM
    ),
    "lined paper, two beads partly hidden": Scene(background="lined", hidden=(1, 3), reference_mm=REFERENCE_MM),
    "styrofoam, a board beside": Scene(background="styrofoam", board=Board((9, 6), 6.0, (6.0, -40.0))),
    "washed-out salmon beads": Scene(background="plain", marker_rgb=(0.94, 0.60, 0.55), hand=True),
    "printed dark discs, the photograph darkened to 35 %": Scene(
        background="styrofoam", light=0.35, reference_mm=REFERENCE_MM, marker="disc", marker_rgb=(0.1, 0.1, 0.1)
    ),
}


@pytest.mark.parametrize("name", list(HARD))
def test_every_bead_found_none_extra_each_centre_within_a_twentieth_of_its_diameter(model, name):
    scene = HARD[name]
    joints = model.shape(0.5)
    camera = tilted_camera((15.0, -5.0), 10.0, SIZE_PX := SMALL, tilt_deg=8.0, tilt_axis_deg=40.0)
    image = photograph(joints, camera, scene, seed=4)
    truth = np.vstack(([scene.reference_mm] if scene.reference_mm else []) + [joints])
    found = detect(image, "dark" if scene.marker == "disc" else RED)
    assert len(found) == len(truth), (name, len(found), SIZE_PX)
    error_px = _nearest(found, camera.to_pixels(truth))
    diameter_px = scene.marker_diameter_mm * 10.0
    hidden = np.array([k + (scene.reference_mm is not None) for k in scene.hidden], dtype=int)
    whole = np.setdiff1d(np.arange(len(truth)), hidden)
    assert error_px[whole].max() <= 0.05 * diameter_px, (name, error_px)
    if len(hidden):  # a third of the bead hidden: found, its centre from the arc that shows and its neighbours' radius
        assert error_px[hidden].max() <= 0.05 * diameter_px, (name, error_px)


OUT_OF_FOCUS = {  # the real photographs' failures, drawn (issue 30): large beads, out of focus, touching things
    # a bead pinned to a dark strip on white styrofoam: lighter than the strip, darker than the card, so lightness
    # no longer tells it from its ring (the outline went to the strip's far edge)
    "beads on a dark strip, styrofoam": (
        Scene(background="styrofoam", body_rgb=(0.22, 0.22, 0.24), marker_diameter_mm=3.0, body_thickness_mm=4.0),
        20.0,
        6.0,
    ),
    # a hand lit warm, close to the beads' hue: skin scored as a bead, and a bead touching it was one region
    "beads in a warm-lit hand": (
        Scene(background="wood", hand=True, skin_rgb=(0.85, 0.50, 0.40), marker_diameter_mm=3.0),
        20.0,
        4.0,
    ),
    # beads as wide as the links, touching each other along the strip
    "beads touching each other": (
        Scene(background="plain", marker_diameter_mm=9.8, body_rgb=(0.22, 0.22, 0.24)),
        10.0,
        4.0,
    ),
}


@pytest.mark.parametrize("name", list(OUT_OF_FOCUS))
def test_beads_touching_a_strip_a_hand_or_each_other_out_of_focus(model, name):
    """Every bead found, nothing extra, each centre within a twentieth of its diameter (before issue 30: two of six
    beads lost in the hand, four of six touching each other, and 4 px off on the strip)."""
    scene, scale, blur = OUT_OF_FOCUS[name]
    joints = model.shape(0.5)
    size = (900, 1200) if scale > 10 else (700, 900)
    camera = tilted_camera(tuple(joints.mean(axis=0)), scale, size, tilt_deg=8.0, tilt_axis_deg=40.0)
    found = detect(photograph(joints, camera, scene, seed=4, blur_px=blur), RED)
    assert len(found) == len(joints), (name, len(found))
    error_px = _nearest(found, camera.to_pixels(joints))
    assert error_px.max() <= 0.05 * scene.marker_diameter_mm * scale, (name, error_px)


def test_the_detector_finds_no_marker_in_a_blurred_checkerboard_band():
    """A blurred band of squares once gave 25-123 "markers": squares stick out of every circle."""
    camera = tilted_camera((30.0, -45.0), 10.0, SMALL, tilt_deg=10.0)
    image = photograph(np.array([[200.0, 200.0], [210.0, 200.0]]), camera, Scene(board=BOARD), blur_px=2.5, seed=1)
    assert detect(image, "dark") == []
    assert detect(image, "bright") == []


def test_a_rough_diameter_guess_finds_the_same_markers(model):
    joints = model.shape(0.3)
    camera = tilted_camera((15.0, -5.0), 10.0, SMALL, tilt_deg=12.0)
    image = photograph(joints, camera, Scene(background="lined", reference_mm=REFERENCE_MM), seed=2)
    free = detect(image, RED)
    for guess in (14.0, 20.0, 26.0):  # 2 mm at 10 px/mm, +-30 %
        guessed = detect(image, RED, diameter_px=guess)
        assert len(guessed) == len(free) == 7
        np.testing.assert_allclose([d.u_px for d in guessed], [d.u_px for d in free], atol=0.05)


@pytest.mark.parametrize("axis", [0.0, 135.0, 250.0])
def test_checkerboard_reference_with_the_camera_twenty_degrees_out_of_square(model, axis):
    """Printed discs, a board beside the finger, a 20 deg tilt: markers within 0.05 mm, link angles within 0.3 deg."""
    joints = model.shape(0.6)
    scene = Scene(background="plain", board=BOARD, marker="disc", marker_rgb=(0.08, 0.08, 0.09), marker_diameter_mm=3.0)
    camera = tilted_camera((19.0, -17.0), 10.0, (1200, 1600), tilt_deg=20.0, tilt_axis_deg=axis, roll_deg=7.0)
    image = photograph(joints, camera, scene, seed=9)
    frame = frame_from_dict(
        {"reference": BOARD.frame_reference(), "marker": {"diameter_mm": 3.0, "appearance": "dark"}}
    )
    result = measure_image(image, model.geometry, frame, "tilted.jpg", link_tolerance_mm=1.0)
    error = np.linalg.norm(result.joints_mm - joints, axis=1)
    assert error.max() <= 0.05, error
    assert np.abs(result.angles_deg - model.angles(0.6)).max() <= 0.3
    assert result.plane.residual_px < 0.2


def test_a_large_bead_out_of_focus_against_dark_skin_is_found_by_a_third_cast(model):
    """Beads 5 mm across at 20 px/mm, blurred 12 px, a hand of dark skin beside them: the second ray cast from one
    bead's fitted centre put less of its outline on its circle than the first, and the bead was lost. A third cast,
    made while the best so far would be refused, finds it (the 24th bead of the real photographs was such a one)."""
    scene = Scene(
        background="plain", hand=True, skin_rgb=(0.55, 0.32, 0.25), marker_diameter_mm=5.0, body_thickness_mm=3.0
    )
    joints = model.shape(0.3)
    camera = tilted_camera(tuple(joints.mean(axis=0)), 20.0, (1100, 1500), tilt_deg=8.0, tilt_axis_deg=40.0)
    found = detect(photograph(joints, camera, scene, seed=1, blur_px=12.0), RED)
    assert len(found) == len(joints)
    assert _nearest(found, camera.to_pixels(joints)).max() <= 0.05 * 5.0 * 20.0


#: beads partly hidden under a camera 10-18 deg out of square: tilt, tilt axis, roll (deg), pressure (kPa), background,
#: hidden beads, a hand, seed. Each had a bead 0.08-0.2 mm off before its centre was fitted in the plane (issue 30)
HIDDEN_TILTED = [
    (14.6, 164.1, 2.6, 48, "plain", (3, 5), False, 119),  # the tip
    (16.8, 244.7, 10.5, 16, "styrofoam", (3,), False, 105),
    (10.0, 178.3, -11.2, 80, "lined", (3, 4), False, 116),  # two in a row
    (17.2, 84.1, -12.6, 32, "wood", (1, 4), False, 111),
    (8.5, 17.6, 15.0, 16, "styrofoam", (1, 2), False, 101),  # two in a row, next to A0
    (12.9, 215.3, 6.9, 64, "styrofoam", (3, 4), False, 126),
]


@pytest.mark.parametrize(("tilt", "axis", "roll", "kpa", "background", "hidden", "hand", "seed"), HIDDEN_TILTED)
def test_beads_partly_hidden_under_a_tilted_camera_within_0_05_mm(
    model, tmp_path, tilt, axis, roll, kpa, background, hidden, hand, seed
):
    """A disc seen at a tilt is an ellipse; a circle fitted to the arc a hidden bead leaves is pulled off its centre.
    Fitted in the plane, with the ends of the arc left out, every marker is within 0.05 mm (a fortieth of a bead)."""
    from dak.examples.photographs import DOTS_MM, SIZE_PX, VIEW_CENTRE_MM, _frames
    from dak.vision.images import read_image

    joints = model.shape(kpa / 100)
    camera = tilted_camera(VIEW_CENTRE_MM, 10.0, SIZE_PX, tilt_deg=tilt, tilt_axis_deg=axis, roll_deg=roll)
    scene = Scene(
        background=background, board=BOARD, dots_mm=DOTS_MM, dot_diameter_mm=4.0, reference_mm=REFERENCE_MM,
        hidden=hidden, hand=hand,
    )  # fmt: skip
    save_jpeg(photograph(joints, camera, scene, seed=seed), tmp_path / "tilted.jpg", quality=88)
    frame = frame_from_dict(_frames()["FRAME_checkerboard.json"])
    result = measure_image(
        read_image(tmp_path / "tilted.jpg"), model.geometry, frame, "tilted.jpg", link_tolerance_mm=1
    )
    error = np.linalg.norm(result.joints_mm - joints, axis=1)
    assert error.max() <= 0.05, error.round(3)


def _measure(tmp_path, images, frame, *extra):
    out = tmp_path / "markers.csv"
    result = run("measure", images, "--geometry", GEOMETRY, "--frame", frame, "-o", out, *extra)
    return result, out


def _errors(markers_path, truth_path) -> pd.Series:
    measured, truth = pd.read_csv(markers_path), pd.read_csv(truth_path)
    both = measured.merge(truth, on=["pressure_bar", "joint"], suffixes=("", "_true"), validate="1:1")
    return np.hypot(both["x_mm"] - both["x_mm_true"], both["y_mm"] - both["y_mm_true"])


def _hidden_rows(truth_path) -> np.ndarray:
    """The rows of truth.csv whose bead the strip's edge partly hides in the committed photographs."""
    from dak.examples.photographs import PHOTOS as SHOTS

    truth = pd.read_csv(truth_path)
    hidden = {(kpa / 100.0, j) for kpa, *_, hide in SHOTS for j in hide if j > 0}
    return np.array([(p, j) in hidden for p, j in zip(truth["pressure_bar"], truth["joint"])])


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["checkerboard", "points"])
def test_the_committed_photographs_with_a_board_or_dots(tmp_path, kind):
    quality = tmp_path / "quality.csv"
    result, out = _measure(
        tmp_path, PHOTOS / "IMAGES.csv", PHOTOS / f"FRAME_{kind}.json", "--quality", quality,
        "--angles-out", tmp_path / "angles.csv", "--overlay", tmp_path / "overlays",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    error, hidden = _errors(out, PHOTOS / "truth.csv"), _hidden_rows(PHOTOS / "truth.csv")
    assert error[~hidden].max() <= 0.05, error.round(3).tolist()
    assert error[hidden].max() <= 0.05, error.round(3).tolist()  # beads partly hidden: their centres in the plane
    table = pd.read_csv(quality)
    assert list(table["reference"]) == [kind] * 4 and (table["markers_used"] == 6).all()
    assert (table["lens"] == "not corrected").all() and (table["reference_residual_px"] < 0.5).all()
    assert len(list((tmp_path / "overlays").glob("*_overlay.png"))) == 4
    fitted = run("fit", tmp_path / "angles.csv", "--geometry", GEOMETRY, "-o", tmp_path / "model.json")
    assert fitted.returncode == 0, fitted.stderr


def test_r_and_a0_alone_on_tilted_photographs_are_refused_with_the_link_that_shows_it(tmp_path):
    """Without a perspective map, a 20 deg tilt stretches the links by millimetres: the residual check says so."""
    result, out = _measure(tmp_path, PHOTOS / "IMAGES.csv", PHOTOS / "FRAME_markers.json")
    assert result.returncode == 2 and "link" in result.stderr and "tolerance 1 mm" in result.stderr
    assert not out.exists()


def test_clicked_points_in_fiji_results_replace_detection(tmp_path):
    result, out = _measure(
        tmp_path, PHOTOS / "IMAGES.csv", PHOTOS / "FRAME_checkerboard.json", "--points", PHOTOS / "clicked_Results.csv"
    )
    assert result.returncode == 0, result.stderr
    assert _errors(out, PHOTOS / "truth.csv").max() <= 0.1  # clicks within about 0.3 px


def test_clicked_points_as_image_u_v_and_as_fiji_slices(tmp_path, model):
    fiji = pd.read_csv(PHOTOS / "clicked_Results.csv")
    names = list(pd.read_csv(PHOTOS / "IMAGES.csv")["image"])
    plain = pd.DataFrame({"image": fiji["Label"], "u_px": fiji["X"] - 0.5, "v_px": fiji["Y"] - 0.5})
    plain.to_csv(tmp_path / "clicked.csv", index=False)
    slices = pd.DataFrame(
        {" ": fiji[" "], "X": fiji["X"], "Y": fiji["Y"], "Slice": [names.index(n) + 1 for n in fiji["Label"]]}
    )
    slices.to_csv(tmp_path / "Results.csv", index=False)
    outs = []
    for clicked in ("clicked.csv", "Results.csv"):
        (tmp_path / clicked[:-4]).mkdir()
        result, out = _measure(
            tmp_path / clicked[:-4], PHOTOS / "IMAGES.csv", PHOTOS / "FRAME_points.json", "--points", tmp_path / clicked
        )
        assert result.returncode == 0, result.stderr
        outs.append(pd.read_csv(out))
    pd.testing.assert_frame_equal(outs[0], outs[1], atol=1e-9)


@pytest.mark.slow
def test_lens_calibrated_from_ten_board_views_then_corrected(tmp_path):
    camera = tmp_path / "CAMERA.json"
    boards = sorted(LENS.glob("board_*.jpg"))
    result = run("calibrate-camera", *boards, "--inner-corners", "9x6", "--square-mm", "6", "-o", camera)
    assert result.returncode == 0, result.stderr
    assert "RMS reprojection error" in result.stderr
    lens = json.loads(camera.read_text())
    assert lens["image_size_px"] == [1600, 1200] and abs(lens["dist_coeffs"][0] - -0.1) < 0.02
    committed = json.loads((LENS / "CAMERA.json").read_text())
    np.testing.assert_allclose(lens["camera_matrix"], committed["camera_matrix"], rtol=1e-6)
    np.testing.assert_allclose(lens["dist_coeffs"], committed["dist_coeffs"], rtol=1e-5, atol=1e-7)
    with_lens, out = _measure(
        tmp_path, LENS / "IMAGES.csv", LENS / "FRAME.json", "--camera", camera, "--quality", tmp_path / "q.csv"
    )
    assert with_lens.returncode == 0, with_lens.stderr
    assert _errors(out, LENS / "truth.csv").max() <= 0.1
    assert pd.read_csv(tmp_path / "q.csv")["lens"].str.startswith("corrected").all()
    (tmp_path / "plain").mkdir()
    without, out = _measure(tmp_path / "plain", LENS / "IMAGES.csv", LENS / "FRAME.json", "--link-tolerance-mm", "5")
    assert without.returncode == 0, without.stderr
    assert _errors(out, LENS / "truth.csv").max() > 0.3  # the distortion the camera file removes


@pytest.mark.slow
def test_dak_detect_on_the_committed_photographs(tmp_path):
    out = tmp_path / "detections.csv"
    photos = sorted(PHOTOS.glob("*.jpg"))
    result = run("detect", *photos, "--appearance", RED, "-o", out, "--overlay", tmp_path / "overlays")
    assert result.returncode == 0, result.stderr
    table = pd.read_csv(out)
    assert list(table.columns) == ["image", "u_px", "v_px", "radius_px", "score"]
    assert table.groupby("image").size().to_dict() == {p.name: 7 for p in photos}  # R and A0..A5, nothing else
    assert len(list((tmp_path / "overlays").glob("*_detections.png"))) == 4
    python = dak.vision.detect(dak.vision.images.read_image(photos[0]), RED)
    assert len(python) == 7


def _bad(tmp_path, *args):
    result = run(*args)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1, result.stderr
    return result.stderr


def test_bad_photographs_references_and_files_each_get_their_line(tmp_path):
    out = tmp_path / "m.csv"
    # a board that is not in the picture
    frame = json.loads((PHOTOS / "FRAME_checkerboard.json").read_text())
    frame["marker"] = {"diameter_mm": 3.0, "appearance": "dark"}
    (tmp_path / "FB.json").write_text(json.dumps(frame))
    message = _bad(tmp_path, "measure", EXAMPLES / "images" / "IMAGES.csv", "--geometry", DATA_DIR / "geometry.json",
                   "--frame", tmp_path / "FB.json", "-o", out)  # fmt: skip
    assert "no 9 x 6 checkerboard found" in message and "synthetic_0.3bar.jpg" in message
    # fewer than four reference points
    frame = json.loads((PHOTOS / "FRAME_points.json").read_text())
    frame["reference"]["points_mm"] = frame["reference"]["points_mm"][:3]
    (tmp_path / "F3.json").write_text(json.dumps(frame))
    message = _bad(
        tmp_path, "measure", PHOTOS / "IMAGES.csv", "--geometry", GEOMETRY, "--frame", tmp_path / "F3.json", "-o", out
    )
    assert "F3.json" in message and "has 3 points; a homography needs 4" in message
    # clicked points naming no photograph
    (tmp_path / "clicked.csv").write_text(" ,X,Y,Label\n1,10,10,holiday.jpg\n")
    message = _bad(tmp_path, "measure", PHOTOS / "IMAGES.csv", "--geometry", GEOMETRY, "--frame",
                   PHOTOS / "FRAME_checkerboard.json", "-o", out, "--points", tmp_path / "clicked.csv")  # fmt: skip
    assert "clicked.csv" in message and "'holiday.jpg'" in message and "match no photograph" in message
    # a camera file for another image size
    camera = json.loads((LENS / "CAMERA.json").read_text())
    camera["image_size_px"] = [4032, 3024]
    (tmp_path / "CAMERA.json").write_text(json.dumps(camera))
    message = _bad(tmp_path, "measure", PHOTOS / "IMAGES.csv", "--geometry", GEOMETRY, "--frame",
                   PHOTOS / "FRAME_checkerboard.json", "-o", out, "--camera", tmp_path / "CAMERA.json")  # fmt: skip
    assert "for 4032 x 3024 photographs, this one is 1600 x 1200" in message
    # a board photograph without the board
    message = _bad(tmp_path, "calibrate-camera", PHOTOS / "synthetic_16kPa.jpg", EXAMPLES / "images" / "synthetic_0.3bar.jpg",
                   "--inner-corners", "9x6", "--square-mm", "6", "-o", tmp_path / "C.json")  # fmt: skip
    assert "synthetic_0.3bar.jpg" in message and not (tmp_path / "C.json").exists()
    assert "--inner-corners" in _bad(tmp_path, "calibrate-camera", PHOTOS / "synthetic_16kPa.jpg", "--inner-corners", "nine",
                                     "--square-mm", "6", "-o", tmp_path / "C.json")  # fmt: skip
    assert not out.exists()


def test_a_cmyk_jpeg_is_named_as_such(tmp_path):
    from PIL import Image

    Image.open(PHOTOS / "synthetic_16kPa.jpg").convert("CMYK").save(tmp_path / "print.jpg")
    message = _bad(tmp_path, "detect", tmp_path / "print.jpg", "--appearance", RED, "-o", tmp_path / "d.csv")
    assert "print.jpg" in message and "CMYK" in message and not (tmp_path / "d.csv").exists()


def test_photographs_seen_from_the_other_side_are_flagged_not_written(tmp_path, model_m2):
    from dak.examples.render import EXAMPLE_FRAME, finger_camera, render

    truth = model_m2.shape(0.9)
    camera, size = finger_camera(truth, tuple(EXAMPLE_FRAME["reference_mm"]), 10.0, 15.0, mirror=True)
    save_jpeg(render(truth, tuple(EXAMPLE_FRAME["reference_mm"]), camera, size), tmp_path / "mirrored.jpg")
    (tmp_path / "IMAGES.csv").write_text("image,pressure_bar\nmirrored.jpg,0.9\n")
    (tmp_path / "FRAME.json").write_text(json.dumps(EXAMPLE_FRAME))  # "mirror": false
    message = _bad(tmp_path, "measure", tmp_path / "IMAGES.csv", "--geometry", DATA_DIR / "geometry.json", "--frame",
                   tmp_path / "FRAME.json", "-o", tmp_path / "m.csv", "--angles-out", tmp_path / "a.csv")  # fmt: skip
    assert "mirrored.jpg" in message and 'set "mirror": true' in message
    assert not (tmp_path / "m.csv").exists() and not (tmp_path / "a.csv").exists()


@pytest.mark.slow
def test_the_committed_examples_are_what_the_code_draws(tmp_path):
    """One photograph and one board view drawn again, with every table: by what they mean, on any CPU."""
    from by_meaning import assert_same_files

    from dak.examples.photographs import make_lens_examples, make_photo_examples

    make_photo_examples(tmp_path / "photos", only=("synthetic_32kPa.jpg",))
    make_lens_examples(tmp_path / "lens", only=("board_03.jpg",))
    for folder in ("photos", "lens"):
        assert_same_files(tmp_path / folder, EXAMPLES / folder)
    assert {p.name for p in (tmp_path / "photos").iterdir()} >= {"IMAGES.csv", "truth.csv", "clicked_Results.csv"}


def test_frame_files_are_checked_key_by_key(tmp_path):
    good = json.loads((PHOTOS / "FRAME_checkerboard.json").read_text())
    cases = [
        ({**good, "reference": {**good["reference"], "kind": "ruler"}}, "must be one of markers, checkerboard, points"),
        ({**good, "reference": {**good["reference"], "inner_corners": [9]}}, "inner_corners"),
        ({**good, "reference_mm": [0, 0]}, "not both"),
        ({**good, "colour": "red"}, "unknown key 'colour'"),
        ({**good, "marker": {"diameter_mm": 2, "appearance": "reddish"}}, "marker.appearance"),
    ]
    for raw, expected in cases:
        with pytest.raises(DataError, match=expected):
            frame_from_dict(raw, "FRAME.json")
    dots = json.loads((PHOTOS / "FRAME_points.json").read_text())
    dots["reference"]["appearance"], dots["reference"]["diameter_mm"] = RED, 2.5
    with pytest.raises(DataError, match="reference dots look like the markers"):
        frame_from_dict(dots, "FRAME.json")


def _cut_off_board(path):
    """A board view with a third of the board outside the picture: OpenCV finds no board there."""
    from dak.examples.photographs import lens_camera

    centre = np.array(BOARD.corner_mm) + BOARD.square_mm * (np.array(BOARD.inner_corners) - 1) / 2
    camera = lens_camera(10.0, 30.0, 4.0, tuple(centre + (32.0, 0.0)), 16.0)
    save_jpeg(board_view(camera, BOARD, seed=5), path, quality=85)


@pytest.mark.slow  # over 4 s of CPU: make test stays within its two minutes; CI runs it
def test_calibrate_camera_skips_a_view_without_the_board_names_it_and_lists_the_views_it_used(tmp_path):
    _cut_off_board(tmp_path / "cut_off.jpg")
    boards = [LENS / f"board_{k:02d}.jpg" for k in range(1, 6)]
    camera = tmp_path / "CAMERA.json"
    result = run("calibrate-camera", *boards, tmp_path / "cut_off.jpg", "--inner-corners", "9x6", "--square-mm", "6",
                 "-o", camera)  # fmt: skip
    assert result.returncode == 0, result.stderr
    lines = result.stderr.strip().splitlines()
    assert lines[0] == "dak calibrate-camera: skipped 1 of 6 views: cut_off.jpg (no 9 x 6 board found)"
    assert lines[1].startswith("dak calibrate-camera: 5 views, RMS reprojection error")
    views = json.loads(camera.read_text())["views"]
    assert [v["image"] for v in views] == [p.name for p in boards] and all(v["rms_px"] < 0.2 for v in views)
    # fewer than five views with a board: refused, naming what was skipped, nothing written
    message = _bad(tmp_path, "calibrate-camera", *boards[:4], tmp_path / "cut_off.jpg", "--inner-corners", "9x6",
                   "--square-mm", "6", "-o", tmp_path / "C.json")  # fmt: skip
    assert "found in 4 of 5 photographs: a calibration needs 5 or more" in message and "cut_off.jpg" in message
    assert not (tmp_path / "C.json").exists()


def test_a_board_the_sector_based_finder_misses_is_found_by_the_classic_one(monkeypatch):
    """OpenCV's classic finder, with an adaptive threshold, found boards in webcam views where the sector-based one
    did not (another lab's 14 views); here the sector-based finder is made to miss, and the classic one finds the
    same corners after the same sub-pixel refinement."""
    import cv2

    from dak.vision.images import read_image
    from dak.vision.plane import find_board

    image = read_image(LENS / "board_01.jpg")
    both = find_board(image, (9, 6))
    monkeypatch.setattr(cv2, "findChessboardCornersSB", lambda *a, **k: (False, None))
    classic = find_board(image, (9, 6))
    assert both is not None and classic is not None
    # the same corners, perhaps from the other end of the grid (the board's orientations are resolved later)
    same = [np.abs(classic - flipped).max() for flipped in (both, both[::-1, ::-1], both[::-1], both[:, ::-1])]
    assert min(same) <= 0.05, same
    monkeypatch.setattr(cv2, "findChessboardCorners", lambda *a, **k: (False, None))
    assert find_board(image, (9, 6)) is None


def test_a_calibration_says_what_its_views_cannot_fix():
    """Issue 40: another lab's small board held near the frame's centre gave a principal point 300 px below it and
    fx, fy 5 % apart, at RMS 0.48 px, without a word. The rule, on calibrations of known standard deviations."""
    from dak.vision.frame import Lens
    from dak.vision.plane import LensCalibration

    K = np.array([[1500.0, 0, 461.0], [0, 1575.0, 784.0], [0, 0, 1]])
    lens = Lens((1440, 960), K, np.zeros(5), 0.48)
    std = {"fx": 90.0, "fy": 95.0, "cx": 40.0, "cy": 60.0, "k1": 0.1, "k2": 1.0, "p1": 0.0, "p2": 0.0, "k3": 1.0}
    loose = LensCalibration(lens, [("a", 0.4)], [], std, 0.08).poorly_fixed()
    assert "the principal point (461, 784) px" in loose and "against the frame's centre (720, 480)" in loose
    assert "fx 1500 +- 90 and fy 1575 +- 95 px (4.8% apart)" in loose and "the 8% of the frame" in loose
    assert "--fix-principal-point --fix-aspect-ratio" in loose
    K_good = np.array([[1500.0, 0, 721.0], [0, 1500.5, 479.0], [0, 0, 1]])
    tight = {k: v / 100 for k, v in std.items()}
    assert LensCalibration(Lens((1440, 960), K_good, np.zeros(5), 0.2), [], [], tight, 0.45).poorly_fixed() is None
    held = LensCalibration(lens, [], [], std, 0.08, ("principal point", "aspect ratio")).poorly_fixed()
    assert "principal point (" not in held and "--fix" not in held and "toward the corners" in held


@pytest.mark.slow
def test_calibrate_camera_on_a_small_board_near_the_centre_warns_and_writes_the_standard_deviations(tmp_path):
    from dak.examples.photographs import BOARD, lens_camera
    from dak.examples.render import save_jpeg
    from dak.examples.scene import board_view

    centre = np.array(BOARD.corner_mm) + BOARD.square_mm * (np.array(BOARD.inner_corners) - 1) / 2
    views = [(5.0, 0.0, 0.0), (8.0, 90.0, 3.0), (6.0, 180.0, -4.0), (7.0, 270.0, 6.0), (4.0, 45.0, -2.0)]
    boards = []
    for k, (tilt, axis, roll) in enumerate(views, start=1):
        boards.append(tmp_path / f"small_{k}.jpg")
        save_jpeg(board_view(lens_camera(tilt, axis, roll, tuple(centre), 4.0), BOARD, seed=k), boards[-1], quality=90)
    camera = tmp_path / "CAMERA.json"
    result = run("calibrate-camera", *boards, "--inner-corners", "9x6", "--square-mm", "6", "-o", camera)
    assert result.returncode == 0, result.stderr
    assert "warning: the views do not fix the distortion beyond the 1% of the frame" in result.stderr
    written = json.loads(camera.read_text())
    assert set(written["std"]) >= {"fx", "fy", "cx", "cy", "k1"} and written["board_coverage"] < 0.05
    held = run("calibrate-camera", *boards, "--inner-corners", "9x6", "--square-mm", "6", "-o", camera,
               "--fix-principal-point", "--fix-aspect-ratio")  # fmt: skip
    K = json.loads(camera.read_text())["camera_matrix"]
    assert held.returncode == 0 and K[0][0] == K[1][1] and (K[0][2], K[1][2]) == (799.5, 599.5)
    assert json.loads(camera.read_text())["fixed"] == ["principal point", "aspect ratio"]
