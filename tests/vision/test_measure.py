"""Measuring markers in photographs: accuracy on rendered photographs, identification, bad input, the round trip."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from cli_run import run

import dak
from dak.core.exceptions import DataError
from dak.examples.render import EXAMPLE_FRAME, finger_camera, render, save_jpeg
from dak.io.config import DATA_DIR
from dak.synthetic import default_coefficients, make_geometry
from dak.vision.detection import detect
from dak.vision.images import read_image
from dak.vision.measure import Frame, identify, measure_image

REFERENCE = tuple(EXAMPLE_FRAME["reference_mm"])


def _photo(joints, scale=10.0, rotation=0.0, mirror=False, appearance="dark", seed=0, jpeg_path=None):
    camera, size = finger_camera(joints, REFERENCE, scale, rotation, mirror)
    image = render(joints, REFERENCE, camera, size, appearance=appearance, seed=seed)
    if jpeg_path is not None:
        save_jpeg(image, jpeg_path)
        image = read_image(jpeg_path)
    return image, camera


CASES = [  # pressure, scale (px/mm), rotation, mirror, appearance
    (0.3, 10.0, 0.0, False, "dark"),
    (0.6, 12.0, 35.0, False, "dark"),
    (0.9, 10.0, -60.0, True, "dark"),
    (1.1, 11.0, 120.0, False, "bright"),
    (1.2, 10.0, 200.0, True, (0.85, 0.15, 0.1)),
    (0.0, 10.0, 180.0, False, "dark"),  # R, near the clamp's corner, first merges with the clamp: split again
]


@pytest.mark.parametrize(("p", "scale", "rotation", "mirror", "appearance"), CASES)
def test_accuracy_on_rendered_photographs(tmp_path, model_m2, p, scale, rotation, mirror, appearance):
    truth = model_m2.shape(p)
    image, _ = _photo(truth, scale, rotation, mirror, appearance, seed=3, jpeg_path=tmp_path / "shot.jpg")
    result = measure_image(image, model_m2.geometry, Frame(REFERENCE, 3.0, appearance, mirror))
    error = np.linalg.norm(result.joints_mm - truth, axis=1)
    # a coloured marker's outline is mostly colour, which JPEG keeps at half resolution (4:2:0): 0.06 mm at most
    assert error.mean() <= (0.04 if isinstance(appearance, tuple) else 0.02), error
    assert error.max() <= (0.065 if isinstance(appearance, tuple) else 0.05), error
    assert np.abs(result.angles_deg - model_m2.angles(p)).max() <= 0.3
    assert result.scale_px_per_mm == pytest.approx(scale, rel=2e-3)
    assert np.abs(result.link_residual_mm).max() < 0.1


def test_identification_survives_a_spurious_blob_a_curled_finger_and_r_on_the_right(model_m2):
    # a finger curled past 180 deg at 1.2 bar: the tip points back towards the base
    coef = default_coefficients(7) * 2.2
    curled = dak.DAKModel(coef, model_m2.geometry, (0.0, 1.2))
    truth = curled.shape(1.2)
    assert curled.angles(1.2)[-1] > 180
    image, camera = _photo(truth, 10.0, 180.0, False)  # rotated half a turn: R is right of the base
    u = camera.to_pixels(np.vstack([REFERENCE, truth]))[:, 0]
    assert u[0] > u.min() + 100  # R is far from being the leftmost disc
    # a dark, elongated blob of marker colour (a cable, say): not a disc, so not a marker
    h, w = image.shape
    image = image.copy()
    image[30:36, 40 : min(w - 10, 200)] = 0.05
    result = measure_image(image, curled.geometry, Frame(REFERENCE, 3.0))
    assert np.linalg.norm(result.joints_mm - truth, axis=1).max() <= 0.05
    np.testing.assert_allclose(result.angles_deg, curled.angles(1.2), atol=0.3)  # continuous past 180 deg


def test_a_hidden_marker_is_named_and_extra_ones_are_passed_over(model_m2):
    truth = model_m2.shape(0.6)
    image, camera = _photo(truth)
    found = detect(image)
    frame = Frame(REFERENCE, 3.0)
    with pytest.raises(DataError, match=r"found 8 markers, expected 9 \(R, A0..A7\): 1 is hidden"):
        identify(found[:-1], model_m2.geometry, frame, "shot.png")
    with pytest.raises(DataError, match=r"found 7 markers, expected 9 \(R, A0..A7\): 2 are hidden"):
        identify(found[:7], model_m2.geometry, frame, "shot.png")
    # two spots of the markers' size and colour (a cable's end, a speck): the chain is still the geometry's
    spots = [dak.vision.detection.Detection(40.0, 40.0, 15.0), dak.vision.detection.Detection(900.0, 60.0, 15.0)]
    chain = identify(spots + found, model_m2.geometry, frame, "shot.png")
    pixels = camera.to_pixels(np.vstack([REFERENCE, truth]))
    assert np.abs(np.array([[d.u_px, d.v_px] for d in chain]) - pixels).max() < 0.5


def test_bright_markers_measured_as_dark_suggest_the_other_appearance(model_m2):
    image, _ = _photo(model_m2.shape(0.6), appearance="bright")
    with pytest.raises(
        DataError, match='"appearance": "bright" finds 9: are the markers brighter than their surroundings'
    ):
        measure_image(image, model_m2.geometry, Frame(REFERENCE, 3.0, "dark"), "shot.png")
    dark, _ = _photo(model_m2.shape(0.6), appearance="dark")
    with pytest.raises(DataError, match='"appearance": "dark" finds 9: are the markers darker'):
        measure_image(dark, model_m2.geometry, Frame(REFERENCE, 3.0, "bright"), "shot.png")


def test_a_flat_picture_has_no_markers_and_no_nan():
    """Nothing stands out of a flat patch with noise: no detection, rather than a NaN centre."""
    rng = np.random.default_rng(0)
    flat = np.clip(0.4 + rng.normal(0, 0.01, (200, 240)), 0, 1).astype(np.float32)
    assert detect(flat, "dark") == [] and detect(flat, "bright") == []


def test_markers_of_another_size_than_stated_are_refused(model_m2):
    image, _ = _photo(model_m2.shape(0.6))
    with pytest.raises(DataError, match="not the stated 5 mm"):
        measure_image(image, model_m2.geometry, Frame(REFERENCE, 5.0))


# -- the command line ---------------------------------------------------------------------------------
EXAMPLES = DATA_DIR / "examples" / "images"
GEOMETRY = DATA_DIR / "geometry.json"


def test_measure_the_committed_examples_then_fit_and_validate(tmp_path):
    markers, angles, detections = tmp_path / "markers.csv", tmp_path / "angles.csv", tmp_path / "detections.csv"
    result = run(
        "measure",
        EXAMPLES / "IMAGES.csv",
        "--geometry",
        GEOMETRY,
        "--frame",
        EXAMPLES / "FRAME.json",
        "-o",
        markers,
        "--angles-out",
        angles,
        "--detections",
        detections,
        "--overlay",
        tmp_path / "overlay",
    )
    assert result.returncode == 0, result.stderr
    measured = dak.load_validation(markers, n_chambers=7)  # the format dak report --validation reads
    truth = pd.read_csv(EXAMPLES / "truth.csv")
    error = np.hypot(measured["x_mm"] - truth["x_mm"], measured["y_mm"] - truth["y_mm"])
    assert error.mean() <= 0.02 and error.max() <= 0.05
    assert list(dak.load_angles(angles).columns) == ["pressure_bar", "chamber", "phi_deg", "trial"]
    table = pd.read_csv(detections)
    assert list(table.columns) == [
        "image",
        "marker",
        "u_px",
        "v_px",
        "radius_px",
        "scale_mm_per_px",
        "link_residual_mm",
    ]
    assert list(table["marker"].iloc[:9]) == ["R"] + [f"A{i}" for i in range(8)]
    assert len(list((tmp_path / "overlay").glob("*_overlay.png"))) == 4


def _case(tmp_path, rows, frame=None, images=None):
    for name, image in (images or {}).items():
        save_jpeg(image, tmp_path / name)
    (tmp_path / "IMAGES.csv").write_text("\n".join(rows) + "\n")
    (tmp_path / "FRAME.json").write_text(frame if frame is not None else json.dumps(EXAMPLE_FRAME))
    out = tmp_path / "markers.csv"
    result = run(
        "measure",
        tmp_path / "IMAGES.csv",
        "--geometry",
        GEOMETRY,
        "--frame",
        tmp_path / "FRAME.json",
        "-o",
        out,
        "--angles-out",
        tmp_path / "angles.csv",
    )
    assert result.returncode == 2 and "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not out.exists() and not (tmp_path / "angles.csv").exists()
    return result.stderr


def test_bad_input_through_the_command_line(tmp_path, model_m2):
    good, _ = _photo(model_m2.shape(0.6))
    missing = _case(tmp_path / "a", ["image,pressure_bar", "nope.jpg,0.6"]) if (tmp_path / "a").mkdir() is None else ""
    assert "nope.jpg" in missing and "image not found" in missing
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "broken.png").write_text("not a picture")
    assert "broken.png" in _case(tmp_path / "b", ["image,pressure_bar", "broken.png,0.6"])
    (tmp_path / "c").mkdir()
    hidden = good.copy()
    truth_px = finger_camera(model_m2.shape(0.6), REFERENCE, 10.0)[0].to_pixels(model_m2.shape(0.6))
    u, v = np.round(truth_px[4]).astype(int)
    hidden[v - 25 : v + 26, u - 25 : u + 26] = hidden[v - 25, u - 25]  # a marker covered up
    message = _case(tmp_path / "c", ["image,pressure_bar", "hidden.jpg,0.6"], images={"hidden.jpg": hidden})
    assert "hidden.jpg" in message and "found 8 markers" in message
    (tmp_path / "d").mkdir()
    stretched = model_m2.shape(0.6).copy()
    stretched[5:] += [2.0, 0.0]  # link 5 two millimetres too long: a misplaced marker
    wrong, _ = _photo(stretched)
    message = _case(tmp_path / "d", ["image,pressure_bar", "wrong.jpg,0.6"], images={"wrong.jpg": wrong})
    assert "wrong.jpg" in message and "link 5" in message and "tolerance 1 mm" in message
    (tmp_path / "e").mkdir()
    message = _case(
        tmp_path / "e", ["image,pressure_bar", "a.jpg,0.6", "b.jpg,0.6"], images={"a.jpg": good, "b.jpg": good}
    )
    assert "duplicate pressure 0.6 bar" in message and "row 2" in message
    (tmp_path / "f").mkdir()
    message = _case(
        tmp_path / "f",
        ["image,pressure_bar", "a.jpg,0.6"],
        frame='{"reference_mm": [1, 2], "marker": {}}',
        images={"a.jpg": good},
    )
    assert "FRAME.json" in message and "diameter_mm" in message


def test_photographs_to_a_fit_recover_the_truth_within_its_confidence_intervals(tmp_path):
    """13 photographs of a 3-chamber finger whose angles scatter (0.5 deg) about known polynomials."""
    coef = default_coefficients(3)
    geometry = make_geometry(3, 12.0, (16.75, 10.0))
    truth_model = dak.DAKModel(coef, geometry, (0.0, 1.2))
    rng = np.random.default_rng(11)
    rows = ["image,pressure_bar"]
    for k, p in enumerate(np.round(np.arange(0, 1.21, 0.1), 2)):
        phi = truth_model.angles(p) + rng.normal(0, 0.5, 3)
        joints = dak.joint_positions(phi, geometry.lengths_array(), geometry.base_mm)
        image, _ = _photo(joints, 10.0, 20.0 * k, seed=k)
        save_jpeg(image, tmp_path / f"p{k:02d}.jpg")
        rows.append(f"p{k:02d}.jpg,{p}")
    (tmp_path / "IMAGES.csv").write_text("\n".join(rows) + "\n")
    (tmp_path / "FRAME.json").write_text(json.dumps(EXAMPLE_FRAME))
    (tmp_path / "geometry.json").write_text(json.dumps(geometry.to_dict()))
    result = run(
        "measure",
        tmp_path / "IMAGES.csv",
        "--geometry",
        tmp_path / "geometry.json",
        "--frame",
        tmp_path / "FRAME.json",
        "-o",
        tmp_path / "markers.csv",
        "--angles-out",
        tmp_path / "angles.csv",
    )
    assert result.returncode == 0, result.stderr
    assert (
        run(
            "fit", tmp_path / "angles.csv", "--geometry", tmp_path / "geometry.json", "-o", tmp_path / "m.json"
        ).returncode
        == 0
    )
    fitted = dak.fit(dak.load_angles(tmp_path / "angles.csv"), geometry=geometry)
    for j, res in enumerate(fitted.fits):
        ci = res.conf_int(0.01).to_numpy()
        assert np.all((ci[:, 0] <= coef[j]) & (coef[j] <= ci[:, 1])), (j, ci, coef[j])


def test_the_committed_example_photographs_are_what_the_renderer_draws(tmp_path, model_m2):
    """Drawn again: the pictures within one grey level, the truth within 1e-6 mm (any CPU), every file there."""
    from by_meaning import assert_same_files

    from dak.examples.render import make_examples

    make_examples(model_m2, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in EXAMPLES.iterdir())
    assert_same_files(tmp_path, EXAMPLES)


@pytest.mark.parametrize("kind", ["png16_grey", "tiff16_grey", "png8_colour", "tiff8_colour"])
def test_png_and_tiff_of_8_and_16_bits_grey_or_colour(tmp_path, model_m2, kind):
    from skimage import io

    truth = model_m2.shape(0.9)
    image, _ = _photo(truth, seed=5)
    if kind.endswith("colour"):
        image = np.repeat(image[..., None], 3, axis=-1)
    bits = np.uint16 if "16" in kind else np.uint8
    data = np.round(image * np.iinfo(bits).max).astype(bits)
    path = tmp_path / ("shot.png" if kind.startswith("png") else "shot.tif")
    io.imsave(path, data, check_contrast=False)
    result = measure_image(read_image(path), model_m2.geometry, Frame(REFERENCE, 3.0))
    assert np.linalg.norm(result.joints_mm - truth, axis=1).max() <= 0.05


def test_a_photograph_over_the_pixel_limit_is_refused_before_it_is_decoded(tmp_path, monkeypatch):
    from PIL import Image

    from dak.vision import images

    path = tmp_path / "big.png"
    Image.new("RGB", (60, 50)).save(path)
    monkeypatch.setattr(images, "MAX_PIXELS", 60 * 50 - 1)
    decoded = []
    monkeypatch.setattr("skimage.io.imread", lambda *a, **k: decoded.append(a) or np.zeros((50, 60, 3), np.uint8))
    with pytest.raises(DataError, match=r"big.png: 60x50 pixels, more than the 0.002999 megapixels dak reads"):
        images.read_image(path)
    assert decoded == []
    monkeypatch.setattr(images, "MAX_PIXELS", 60 * 50)
    images.read_image(path)  # at the limit: read
    assert len(decoded) == 1
