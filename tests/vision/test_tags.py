"""Printed tags (``dak detect --appearance aruco``): drawn by :mod:`dak.examples.tags` at a known centre, size and
rotation, found by :mod:`dak.vision.tags` (``cv2.aruco``), written by the command line."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from cli_run import run
from PIL import Image

from dak.examples.tags import DrawnTag, draw_tags
from dak.vision.tags import detect_tags, parse_tags, relative_angle_deg
from dak.vision.video import write_video


def _picture(tags, dictionary="4X4_50", seed=0, shape=(480, 640)):
    rng = np.random.default_rng(seed)
    image = draw_tags(np.full((*shape, 3), 0.22, np.float32), tags, dictionary)
    return np.clip(image + rng.normal(0, 0.01, image.shape), 0, 1)


@pytest.mark.parametrize("dictionary", ["4X4_50", "6X6_250", "APRILTAG_36H11", "ARUCO_ORIGINAL"])
def test_tags_are_found_with_their_id_centre_and_rotation_whatever_the_dictionary(dictionary):
    truth = [DrawnTag(1, 180.3, 140.7, 56.0, 12.5), DrawnTag(3, 430.6, 310.2, 44.0, -101.0)]
    found = detect_tags(_picture(truth, dictionary))  # "auto": the dictionary is not named
    assert [t.id for t in found] == [1, 3]
    assert {t.dictionary for t in found} <= {dictionary, dictionary.replace("_250", "_1000")}
    for t, drawn in zip(found, truth):
        assert np.hypot(t.u_px - drawn.u_px, t.v_px - drawn.v_px) <= 0.1
        assert abs(relative_angle_deg(drawn.angle_deg, t.angle_deg)) <= 0.25
        assert t.side_px == pytest.approx(drawn.side_px, abs=0.5)
    turned = relative_angle_deg(found[0].angle_deg, found[1].angle_deg)
    assert turned == pytest.approx(relative_angle_deg(12.5, -101.0), abs=0.4)


@pytest.mark.parametrize("angle_deg", [0.0, 37.0, 90.0, 179.0, -150.0])
def test_a_tags_rotation_is_counter_clockwise_as_seen_all_the_way_round(angle_deg):
    (t,) = detect_tags(_picture([DrawnTag(7, 320.0, 240.0, 60.0, angle_deg)], seed=1))
    assert abs(relative_angle_deg(angle_deg, t.angle_deg)) <= 0.25


def test_a_dictionary_cv2_aruco_does_not_have_is_refused_in_one_line():
    assert parse_tags("aruco") == "auto" and parse_tags("ARUCO:4x4_50") == "4X4_50" and parse_tags("dark") is None
    result = run("detect", "x.png", "--appearance", "aruco:9X9_50", "-o", "out.csv")
    assert result.returncode != 0
    assert "--appearance" in result.stderr and "9X9_50" in result.stderr and "Traceback" not in result.stderr


def test_dak_detect_writes_each_tags_id_and_angle_and_says_where_there_is_none(tmp_path):
    truth = [DrawnTag(0, 200.0, 150.0, 50.0, 30.0), DrawnTag(1, 420.0, 330.0, 50.0, -45.0)]
    for name, tags in (("two.png", truth), ("none.png", [])):
        Image.fromarray(np.round(_picture(tags) * 255).astype(np.uint8)).save(tmp_path / name)
    out = tmp_path / "tags.csv"
    result = run(
        "detect", tmp_path / "two.png", tmp_path / "none.png", "--appearance", "aruco", "-o", out,
        "--overlay", tmp_path / "overlays",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "none.png: no tag found" in result.stderr and "tags found: 2, 0" in result.stderr
    table = pd.read_csv(out)
    assert list(table.columns) == ["image", "id", "u_px", "v_px", "angle_deg", "side_px", "dictionary"]
    assert table["id"].tolist() == [0, 1] and table["angle_deg"].round(0).tolist() == [30.0, -45.0]
    assert sorted(p.name for p in (tmp_path / "overlays").iterdir()) == ["none_tags.png", "two_tags.png"]


def test_dak_detect_follows_tags_through_a_video_frame_by_frame(tmp_path):
    angles = [0.0, 10.0, 20.0, 30.0]
    frames = [
        np.round(_picture([DrawnTag(1, 160.0, 240.0, 50.0), DrawnTag(0, 440.0, 240.0, 50.0, a)], seed=k) * 255)
        for k, a in enumerate(angles)
    ]
    video = write_video(tmp_path / "tags.mp4", [f.astype(np.uint8) for f in frames], 30.0)
    out = tmp_path / "tags.csv"
    result = run("detect", video, "--appearance", "aruco", "-o", out)
    assert result.returncode == 0, result.stderr
    table = pd.read_csv(out)
    assert list(table.columns[:3]) == ["frame", "time_s", "id"]
    tip = table[table["id"] == 0].set_index("frame")["angle_deg"]
    base = table[table["id"] == 1].set_index("frame")["angle_deg"]
    turned = [relative_angle_deg(b, t) for b, t in zip(base, tip)]
    np.testing.assert_allclose(turned, angles, atol=0.5)
