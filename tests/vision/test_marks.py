"""Marks that are not round (``--shape any``): tape bands, bands split in two, dots edge-on (issue 30).

Each is drawn by :mod:`dak.examples.scene` as the labs' videos showed them: the round detector finds none of them
where they are, ``--shape any`` finds each at its centre, and the tracker follows a mark that turns edge-on.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_run import run

from dak.examples.photographs import BOARD, example_model
from dak.examples.scene import MARKS_NOT_ROUND, Scene, photograph, save_jpeg, tilted_camera
from dak.vision.detection import detect
from dak.vision.frame import frame_from_dict
from dak.vision.measure import measure_image
from dak.vision.regions import detect_marks, detect_regions
from dak.vision.tracking import Tracker

RED = "220,40,40"
SCALE = 12.0  # px/mm: 3 mm marks are 36 px


@pytest.fixture(scope="module")
def model():
    return example_model()


def _picture(model, kind: str, pressure_bar: float = 0.5, **scene):
    joints = model.shape(pressure_bar)
    camera = tilted_camera((22.0, 10.0), SCALE, (700, 900), tilt_deg=8.0, tilt_axis_deg=40.0)
    drawn = Scene(background="lined", marker=kind, marker_diameter_mm=3.0, body_thickness_mm=6.0, **scene)
    return photograph(joints, camera, drawn, seed=4, blur_px=1.5), camera.to_pixels(joints)


def _errors(found, truth_px) -> np.ndarray:
    got = np.array([[d.u_px, d.v_px] for d in found]).reshape(-1, 2)
    return np.array([np.min(np.hypot(*(got - t).T)) if len(got) else np.inf for t in truth_px])


@pytest.mark.parametrize("kind", MARKS_NOT_ROUND)
def test_shape_any_finds_each_mark_at_its_centre_where_round_finds_none(model, kind):
    image, truth = _picture(model, kind)
    found = detect_marks(image, RED, shape="any")
    assert len(found) == len(truth)
    assert _errors(found, truth).max() <= 0.05 * 3.0 * SCALE  # a twentieth of the mark's size
    assert np.sum(_errors(detect(image, RED), truth) <= 0.05 * 3.0 * SCALE) == 0  # no disc where a mark is


def test_a_mark_turning_edge_on_is_followed_and_found_by_a_search_of_the_frame(model):
    frames = [_picture(model, "band", p, edge_on=(5,) if k >= 2 else ())[0] for k, p in enumerate([0.45, 0.5, 0.55])]
    tracker = Tracker(RED, shape="any")
    followed = [tracker.update(image) for image in frames]
    assert [len(f) for f in followed] == [6, 6, 6] and tracker.full_searches == 1
    _, truth = _picture(model, "band", 0.55)
    assert _errors(followed[-1], truth).max() <= 0.05 * 3.0 * SCALE
    # alone, the last frame's sliver is a fifth of the bands' area: marks of any outline differ in size (a clamp band
    # twice an end mark, a band edge-on), so a search of the whole frame keeps it too (it dropped it before)
    assert len(detect_regions(frames[-1], RED)) == 6


def test_dak_detect_and_measure_take_shape_any_and_round_says_when_to_use_it(model, tmp_path):
    joints = model.shape(0.5)
    camera = tilted_camera((19.0, -17.0), 10.0, (1200, 1600), tilt_deg=12.0, tilt_axis_deg=30.0)
    scene = Scene(background="plain", board=BOARD, marker="band", marker_diameter_mm=3.0, body_thickness_mm=6.0)
    save_jpeg(photograph(joints, camera, scene, seed=3), tmp_path / "bands.jpg")
    any_shape = run("detect", tmp_path / "bands.jpg", "--appearance", RED, "--shape", "any", "-o", tmp_path / "a.csv")
    assert any_shape.returncode == 0 and "markers found: 6" in any_shape.stderr
    round_shape = run("detect", tmp_path / "bands.jpg", "--appearance", RED, "-o", tmp_path / "r.csv")
    assert round_shape.returncode == 0 and "6 regions of the colour are there" in round_shape.stderr
    assert "try --shape any" in round_shape.stderr
    frame = {"reference": BOARD.frame_reference(), "marker": {"diameter_mm": 3.0, "appearance": RED}}
    (tmp_path / "FRAME.json").write_text(json.dumps(frame))
    (tmp_path / "IMAGES.csv").write_text("image,pressure_bar\nbands.jpg,0.5\n")
    (tmp_path / "geometry.json").write_text(json.dumps(model.geometry.to_dict()))
    args = ["measure", tmp_path / "IMAGES.csv", "--geometry", tmp_path / "geometry.json", "--frame"]
    refused = run(*args, tmp_path / "FRAME.json", "-o", tmp_path / "m.csv")
    assert refused.returncode == 2 and "try --shape any" in refused.stderr and not (tmp_path / "m.csv").exists()
    outputs = ["-o", tmp_path / "m.csv", "--angles-out", tmp_path / "a.csv", "--quality", tmp_path / "q.csv"]
    measured = run(*args, tmp_path / "FRAME.json", *outputs, "--shape", "any")
    assert measured.returncode == 0, measured.stderr
    # every file it wrote is named (issue 31: only markers.csv was)
    assert f"wrote {tmp_path / 'm.csv'}, {tmp_path / 'a.csv'}, {tmp_path / 'q.csv'}" in measured.stderr
    frame["marker"]["shape"] = "any"  # the same, from the frame file
    (tmp_path / "FRAME_any.json").write_text(json.dumps(frame))
    assert run(*args, tmp_path / "FRAME_any.json", "-o", tmp_path / "m2.csv").returncode == 0
    assert (tmp_path / "m.csv").read_text() == (tmp_path / "m2.csv").read_text()


def test_a_band_measured_at_its_centroid_within_a_tenth_of_a_millimetre(model):
    joints = model.shape(0.5)
    camera = tilted_camera((19.0, -17.0), 10.0, (1200, 1600), tilt_deg=12.0, tilt_axis_deg=30.0)
    scene = Scene(background="plain", board=BOARD, marker="band", marker_diameter_mm=3.0, body_thickness_mm=6.0)
    image = photograph(joints, camera, scene, seed=3)
    frame = frame_from_dict(
        {"reference": BOARD.frame_reference(), "marker": {"diameter_mm": 3.0, "appearance": RED, "shape": "any"}}
    )
    result = measure_image(image, model.geometry, frame, "bands.jpg", link_tolerance_mm=1.0)
    assert np.linalg.norm(result.joints_mm - joints, axis=1).max() <= 0.1


def test_a_shape_other_than_round_or_any_is_refused(tmp_path, model):
    image, _ = _picture(model, "band")
    with pytest.raises(ValueError, match="round or any"):
        detect_marks(image, RED, shape="square")
    bad = run("detect", tmp_path / "x.jpg", "--appearance", RED, "--shape", "square", "-o", tmp_path / "d.csv")
    assert bad.returncode == 2 and "invalid choice: 'square'" in bad.stderr
    with pytest.raises(Exception, match="marker.shape"):
        frame_from_dict({"reference_mm": [0, 0], "marker": {"diameter_mm": 2, "appearance": RED, "shape": "oval"}})
