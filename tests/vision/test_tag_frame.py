"""A printed tag of known side as the reference frame (FRAME.json "kind": "tag"), and dak measure --markers tags:
the tip tag's position and angle in the actuator frame, on drawn fingers whose tags are known."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from cli_run import run
from PIL import Image

from dak.examples.photographs import example_model
from dak.examples.scene import Scene, photograph, tilted_camera
from dak.examples.tags import DrawnTag, draw_tags
from dak.vision.frame import frame_from_dict

BASE_TAG = {"kind": "tag", "id": 1, "side_mm": 6.0, "centre_mm": [-8.0, 10.0]}
TIP_SIDE_MM = 6.0
SCENE = Scene(
    background="black", marker="none", body_rgb=(0.92, 0.92, 0.90), body_thickness_mm=8.0, tip_tag=(0, TIP_SIDE_MM)
)


def _with_base_tag(image, camera, angle_deg: float = 0.0):
    """The reference tag drawn on the plane: its centre at centre_mm, its top edge along angle_deg."""
    centre = np.asarray(BASE_TAG["centre_mm"])
    along = np.array([math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))])
    c_px = camera.to_pixels(np.array([centre, centre + along]))
    step = c_px[1] - c_px[0]
    seen = math.degrees(math.atan2(-step[1], step[0]))
    tag = DrawnTag(1, float(c_px[0][0]), float(c_px[0][1]), BASE_TAG["side_mm"] * float(np.hypot(*step)), seen)
    return draw_tags(image, [tag])


def _tip_tag_truth(joints: np.ndarray) -> tuple[np.ndarray, float]:
    """Where dak.examples.scene draws the tip tag (its centre, mm) and the direction of its top edge (deg)."""
    d = joints[-1] - joints[-2]
    along = d / np.linalg.norm(d)
    normal = np.array([along[1], -along[0]])  # the body's side of the joints (scene._body_outline)
    mid = joints[-1] + 0.5 * (SCENE.body_thickness_mm - 0.6) * normal
    centre = mid + (2.0 + 0.5 * TIP_SIDE_MM + TIP_SIDE_MM / 6) * along
    return centre, math.degrees(math.atan2(along[1], along[0])) - 90.0


def test_a_tag_frame_is_checked_key_by_key():
    frame = frame_from_dict({"reference": BASE_TAG})
    assert frame.reference.kind == "tag" and frame.reference.side_mm == 6.0 and not frame.has_markers
    from dak.core.exceptions import DataError

    for bad, key in (({"side_mm": -1}, "side_mm"), ({"id": 1.5}, "id"), ({"dictionary": "9X9"}, "dictionary")):
        with pytest.raises(DataError, match=f"reference.{key}"):
            frame_from_dict({"reference": {**BASE_TAG, **bad}})


def test_the_tip_tag_is_measured_in_the_base_tags_frame(tmp_path):
    """Two drawn fingers, at 0.2 and 0.7 bar: the tip tag's centre within 0.05 mm and its angle within 0.1 deg of
    where the renderer put it, through the base tag's similarity alone (measured: 0.001 mm and 0.017 deg)."""
    model = example_model()
    camera = tilted_camera((22.0, 10.0), 9.0, (720, 960))
    rows = []
    for k, pressure_bar in enumerate((0.2, 0.7)):
        image = _with_base_tag(photograph(model.shape(pressure_bar), camera, SCENE, seed=k), camera)
        Image.fromarray((np.clip(image, 0, 1) * 255).round().astype(np.uint8)).save(tmp_path / f"f{k}.png")
        rows.append(f"f{k}.png,{pressure_bar}")
    (tmp_path / "IMAGES.csv").write_text("image,pressure_bar\n" + "\n".join(rows) + "\n")
    (tmp_path / "FRAME.json").write_text(json.dumps({"reference": BASE_TAG}))
    (tmp_path / "geometry.json").write_text(json.dumps(model.geometry.to_dict()))
    out = tmp_path / "TAGS.csv"
    result = run(
        "measure", tmp_path / "IMAGES.csv", "--geometry", tmp_path / "geometry.json", "--frame",
        tmp_path / "FRAME.json", "--markers", "tags", "-o", out,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    table = pd.read_csv(out)
    assert list(table.columns) == ["pressure_bar", "image", "id", "x_mm", "y_mm", "angle_deg"]
    assert table["id"].tolist() == [0, 0]
    for row in table.itertuples():
        centre, angle = _tip_tag_truth(model.shape(row.pressure_bar))
        assert math.hypot(row.x_mm - centre[0], row.y_mm - centre[1]) <= 0.05, (row, centre)
        assert abs((row.angle_deg - angle + 180) % 360 - 180) <= 0.1, (row.angle_deg, angle)


def test_a_photograph_without_its_reference_tag_is_refused_naming_it(tmp_path):
    model = example_model()
    camera = tilted_camera((22.0, 10.0), 9.0, (720, 960))
    image = photograph(model.shape(0.3), camera, SCENE, seed=0)  # the tip tag alone
    Image.fromarray((image * 255).round().astype(np.uint8)).save(tmp_path / "f.png")
    (tmp_path / "IMAGES.csv").write_text("image,pressure_bar\nf.png,0.3\n")
    (tmp_path / "FRAME.json").write_text(json.dumps({"reference": BASE_TAG}))
    (tmp_path / "geometry.json").write_text(json.dumps(model.geometry.to_dict()))
    result = run(
        "measure", tmp_path / "IMAGES.csv", "--geometry", tmp_path / "geometry.json", "--frame",
        tmp_path / "FRAME.json", "--markers", "tags", "-o", tmp_path / "TAGS.csv",
    )  # fmt: skip
    assert result.returncode == 2
    assert "f.png" in result.stderr and "no reference tag of id 1" in result.stderr and "ids seen: 0" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and not (tmp_path / "TAGS.csv").exists()
