"""dak measure --markers outline: a finger without marks measured at every joint, on drawn fingers whose links are
known (dak.examples.scene), and the command's refusals."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from cli_run import run

from dak.core.exceptions import DataError
from dak.examples.photographs import example_model
from dak.examples.scene import Board, Scene, body_midline, photograph, tilted_camera
from dak.vision.frame import frame_from_dict
from dak.vision.measure import links_along, measure_outline

BOARD = Board((9, 6), 4.0, (0.0, -48.0))
BRIGHT = Scene(
    background="black", marker="none", body_rgb=(0.92, 0.92, 0.90), body_thickness_mm=8.0,
    ribs=(4.0, 0.8, (0.85, 0.80, 0.45)), board=BOARD,
)  # fmt: skip
FRAME = {"reference": BOARD.frame_reference()}


def _link_angles(joints: np.ndarray) -> np.ndarray:
    d = np.diff(joints, axis=0)
    return np.degrees(np.unwrap(np.arctan2(d[:, 1], d[:, 0])))


def test_a_chain_laid_along_a_circle_has_chords_of_the_links_lengths():
    """On an arc of radius r, a link of length L turns by 2 asin(L / 2r): the chain's joints are found to that."""
    r, lengths = 40.0, np.array([10.0, 10.0, 12.0])
    t = np.linspace(0.0, 2.0, 4001)
    arc = np.column_stack([r * np.sin(t), r * (1 - np.cos(t))])
    joints = links_along(arc, lengths, 1.0)
    assert np.allclose(np.hypot(*np.diff(joints, axis=0).T), lengths, atol=1e-6)
    turn = 2 * np.degrees(np.arcsin(lengths / (2 * r)))
    assert np.allclose(_link_angles(joints), np.cumsum(turn) - turn / 2, atol=1e-3)


def test_a_chain_longer_than_the_line_is_refused_naming_the_joint():
    line = np.column_stack([np.linspace(0, 20, 201), np.zeros(201)])
    with pytest.raises(DataError, match="A3"):
        links_along(line, np.array([10.0, 8.0, 10.0]), 1.0, "f.png")


@pytest.mark.parametrize(("tilt_deg", "tolerance_deg"), [(0.0, 0.7), (25.0, 1.3)])
def test_a_drawn_finger_without_marks_is_measured_at_every_joint(tilt_deg, tolerance_deg):
    """Every link's angle within ``tolerance_deg`` of the drawn one at 0.4 and 0.8 bar, square-on and out of square
    (measured at 0.2-0.8 bar: 0.63 deg and 1.25 deg; the base clicked where each finger leaves it, on its drawn
    midline)."""
    model = example_model()
    camera = tilted_camera((25.0, -5.0), 9.0, (960, 1280), tilt_deg=tilt_deg, tilt_axis_deg=30.0)
    frame = frame_from_dict(FRAME)
    for pressure_bar in (0.4, 0.8):
        joints = model.shape(pressure_bar)
        image = (photograph(joints, camera, BRIGHT, seed=2) * 255).round().astype(np.uint8)
        base = tuple(camera.to_pixels(body_midline(joints, 8.0)[:1])[0])
        measured = measure_outline(image, model.geometry, frame, base, "bright")
        error = np.abs(measured.angles_deg - _link_angles(joints))
        assert error.max() <= tolerance_deg, (pressure_bar, error)


def test_the_example_photographs_go_through_dak_measure_and_dak_fit(tmp_path):
    """The guide's two commands, as printed: nine photographs without marks, one --base, angles within 1.5 deg of
    those drawn (measured: 1.27 deg), and a fit of every angle."""
    from dak.io.config import DATA_DIR

    folder = DATA_DIR / "examples" / "outline"
    geometry = DATA_DIR / "examples" / "geometry.json"
    angles = tmp_path / "outline_angles.csv"
    result = run(
        "measure", folder / "IMAGES.csv", "--geometry", geometry, "--frame", folder / "FRAME.json",
        "--markers", "outline", "--base", "138,293", "--appearance", "bright",
        "-o", tmp_path / "outline_markers.csv", "--angles-out", angles,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    table = pd.read_csv(angles)
    model = example_model()
    for pressure_bar, rows in table.groupby("pressure_bar"):
        truth = _link_angles(model.shape(pressure_bar))
        error = np.abs(rows.sort_values("chamber")["phi_deg"].to_numpy() - truth)
        assert error.max() <= 1.5, (pressure_bar, error)
    fitted = run("fit", angles, "--geometry", geometry, "-o", tmp_path / "model.json")
    assert fitted.returncode == 0, fitted.stderr
    assert len(json.loads((tmp_path / "model.json").read_text())["angles"]) == 5


@pytest.fixture(scope="module")
def small_photo(tmp_path_factory):
    """One small photograph of the drawn finger at 0.4 bar, its geometry, and its base as --base takes it."""
    from PIL import Image

    folder = tmp_path_factory.mktemp("small")
    model = example_model()
    camera = tilted_camera((25.0, -5.0), 4.5, (480, 640))
    image = photograph(model.shape(0.4), camera, BRIGHT, seed=1)
    Image.fromarray((image * 255).round().astype(np.uint8)).save(folder / "f.png")
    (folder / "geometry.json").write_text(json.dumps(model.geometry.to_dict()))
    base = camera.to_pixels(body_midline(model.shape(0.4), 8.0)[:1])[0]
    return folder, f"{base[0]:.1f},{base[1]:.1f}"


def _photos(tmp_path, frame: dict, small_photo) -> tuple:
    folder, base = small_photo
    (tmp_path / "IMAGES.csv").write_text(f"image,pressure_bar\n{(folder / 'f.png').as_posix()},0.4\n")
    (tmp_path / "FRAME.json").write_text(json.dumps(frame))
    return (
        "measure", tmp_path / "IMAGES.csv", "--geometry", folder / "geometry.json", "--frame", tmp_path / "FRAME.json",
        "-o", tmp_path / "markers.csv",
    ), base  # fmt: skip


@pytest.mark.parametrize(
    ("frame", "extra", "message"),
    [
        (FRAME, ["--markers", "outline", "--appearance", "bright"], "--markers outline needs --base U,V"),
        (FRAME, ["--base", "BASE"], "--base applies to --markers outline only"),
        (FRAME, ["--markers", "outline", "--base", "BASE"], "needs --appearance"),
        (FRAME, [], "no 'marker' object"),
        (
            {"reference": {"kind": "markers", "reference_mm": [0, -10]}, "marker": {"diameter_mm": 2}},
            ["--markers", "outline", "--base", "BASE", "--appearance", "bright"],
            "needs a checkerboard, reference dots or a tag",
        ),
        (FRAME, ["--markers", "outline", "--base", "5,5", "--appearance", "bright"], "no region of that look"),
    ],
)
def test_what_a_finger_without_marks_cannot_be_measured_with_is_refused_in_one_line(
    tmp_path, frame, extra, message, small_photo
):
    command, base = _photos(tmp_path, frame, small_photo)
    result = run(*command, *[base if e == "BASE" else e for e in extra])
    assert result.returncode != 0
    assert message in result.stderr and "Traceback" not in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert not (tmp_path / "markers.csv").exists()
