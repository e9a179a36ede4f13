"""Speed of the control-loop paths (``make bench``; never part of ``make test``).

The targets live in ``benchmarks/targets.py`` (``SPEED_TARGETS_S`` by benchmark name, and the ratio of
``shape`` of 10^6 pressures to numpy's ``sin`` + ``cos`` of 7 x 10^6 angles); ``benchmarks/summary.py``
prints each median beside its target.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import dak
from dak.core.kinematics import joint_positions
from dak.io.config import ROOT


@pytest.fixture(scope="module")
def model():
    return dak.fit(dak.paper.angles(), dak.paper.geometry())


@pytest.fixture(scope="module")
def gripper(model):
    return dak.Gripper(model)


def test_shape_one_float(benchmark, model):
    result = benchmark(model.shape, 0.55)
    assert result.shape == (8, 2)


def test_shape_one_float_plain_numpy(benchmark, model):
    """Reference: the straightforward numpy composition, angles then Eq. 6."""
    lengths, base = model.geometry.lengths_array(), model.geometry.base_mm
    benchmark(lambda: joint_positions(model.angles(0.55), lengths, base))


def test_shape_million_pressures(benchmark, model):
    p = np.random.default_rng(0).uniform(0.0, 1.2, 1_000_000)
    result = benchmark.pedantic(model.shape, args=(p,), rounds=7, iterations=1, warmup_rounds=1)
    assert result.shape == (1_000_000, 8, 2)


def test_sin_cos_seven_million_angles(benchmark):
    """Reference for the vectorised shape: the trigonometry it cannot avoid."""
    a = np.random.default_rng(1).uniform(0.0, 2.0, 7_000_000)
    benchmark.pedantic(lambda: (np.sin(a), np.cos(a)), rounds=7, iterations=1, warmup_rounds=1)


def test_pressure_for_opening_one_float(benchmark, gripper):
    p = benchmark(gripper.pressure_for_opening, 42.0)
    assert abs(float(gripper.opening(p).tip_gap_mm) - 42.0) < 1e-9


def test_pressure_for_opening_100k(benchmark, gripper):
    lo, hi = gripper.reachable_range_mm()
    w = np.random.default_rng(2).uniform(lo, hi, 100_000)
    p = benchmark.pedantic(gripper.pressure_for_opening, args=(w,), rounds=7, iterations=1, warmup_rounds=1)
    assert p.shape == (100_000,)


@pytest.fixture(scope="module")
def photograph(model):
    """A synthetic 1600 x 1200 photograph of the paper's finger at 0.9 bar (about 16 px/mm)."""
    from dak.examples.render import EXAMPLE_FRAME, camera_for, render

    joints = model.shape(0.9)
    extent = np.vstack(
        [joints, joints + 12.0, joints - 12.0, EXAMPLE_FRAME["reference_mm"], joints[0] + [-30.0, -12.0]]
    )
    camera = camera_for(extent, (1200, 1600), 16.0, 10.0)
    return render(joints, EXAMPLE_FRAME["reference_mm"], camera, (1200, 1600), seed=1)


def test_measure_one_photograph_1600x1200(benchmark, model, photograph):
    from dak.vision.measure import Frame, measure_image

    frame = Frame((-9.25, 4.0), 3.0)
    result = benchmark.pedantic(
        measure_image, args=(photograph, model.geometry, frame), rounds=7, iterations=1, warmup_rounds=1
    )
    assert np.abs(result.joints_mm - model.shape(0.9)).max() < 0.05


@pytest.fixture(scope="module")
def phone_photograph(tmp_path_factory):
    """A 4000 x 3000 phone JPEG at 25 px/mm: red beads, a board, wood, a hand, a date stamp, 15 deg out of square."""
    from dak.examples.photographs import BOARD, DOTS_MM, REFERENCE_MM, example_model
    from dak.examples.scene import Scene, photograph, save_jpeg, tilted_camera
    from dak.vision.images import read_image

    camera = tilted_camera((20.0, -16.0), 25.0, (3000, 4000), tilt_deg=15.0, tilt_axis_deg=40.0, roll_deg=5.0)
    scene = Scene(background="wood", board=BOARD, dots_mm=DOTS_MM, reference_mm=REFERENCE_MM, hand=True,
                  date_stamp="2026 03 02", hidden=(2,))  # fmt: skip
    path = tmp_path_factory.mktemp("phone") / "phone.jpg"
    save_jpeg(photograph(example_model().shape(0.4), camera, scene, seed=5), path, quality=90)
    return read_image(path)


def test_detect_one_photograph_4000x3000(benchmark, phone_photograph):
    """The real-photographs issue's target: one 12 MP photograph's markers found in 0.5 s or less (read not included)."""
    from dak.vision.detection import detect

    found = benchmark.pedantic(detect, args=(phone_photograph, "220,40,40"), rounds=5, iterations=1, warmup_rounds=1)
    assert len(found) == 7  # R and A0..A5


@pytest.fixture(scope="module")
def video_720p(tmp_path_factory):
    """The example sweep's first 120 frames widened to 1280 x 720 (its edge columns repeated), as H.264: a phone's 720p."""
    import cv2
    from targets import VIDEO_BENCH_FRAMES

    from dak.vision.video import read_frames, write_video

    source = ROOT / "data" / "examples" / "sweep"
    frames = []
    for k, image in enumerate(read_frames(source / "sweep.mp4")):
        if k == VIDEO_BENCH_FRAMES:
            break
        left = (1280 - image.shape[1]) // 2
        frames.append(cv2.copyMakeBorder(image, 0, 0, left, 1280 - image.shape[1] - left, cv2.BORDER_REPLICATE))
    folder = tmp_path_factory.mktemp("video")
    return write_video(folder / "sweep_720p.mp4", frames, 30.0), source


def test_measure_720p_video_120_frames(benchmark, video_720p):
    """The video issue's target: a sweep measured at 30 frames per second or more, start-up (the board) included."""
    import pandas as pd
    from targets import VIDEO_BENCH_FRAMES

    from dak.io.inputs import load_geometry
    from dak.vision.frame import load_frame
    from dak.vision.sweep import measure_video

    path, source = video_720p
    geometry = load_geometry(ROOT / "data" / "examples" / "geometry.json")
    frame = load_frame(source / "FRAME.json")
    table = pd.DataFrame(
        {"time_s": np.arange(VIDEO_BENCH_FRAMES) / 30, "pressure_bar": 0.5, "branch": "inflate", "trial": "1"}
    )
    result = benchmark.pedantic(measure_video, args=(path, geometry, frame, table), rounds=3, iterations=1)
    assert result.n_frames == VIDEO_BENCH_FRAMES and not result.skipped


def test_detect_720p_video_120_frames(benchmark, video_720p):
    """``dak detect`` on the same video: every frame's markers, followed."""
    from targets import VIDEO_BENCH_FRAMES

    from dak.workflows.measuring import detect_video

    table = benchmark.pedantic(detect_video, args=(video_720p[0], "220,40,40"), rounds=3, iterations=1)
    assert table["frame"].nunique() == VIDEO_BENCH_FRAMES


@pytest.fixture(scope="module")
def tape_video(tmp_path_factory):
    """A phone video of the development video's kind, drawn: 720 x 736 at 30 fps, a finger bending under a translucent
    skin with three red tape marks as the development video has (a saturated band at the clamp, two pale glittering
    ones along it), lined paper behind."""
    from targets import TAPE_VIDEO_FRAMES

    from dak.examples.photographs import example_model
    from dak.examples.scene import Scene, photograph, tilted_camera
    from dak.vision.video import write_video

    model = example_model()
    camera = tilted_camera((22.0, 14.0), 12.0, (736, 720))
    vivid, pale = (0.80, 0.08, 0.10), (0.85, 0.45, 0.48)
    scene = Scene(
        background="lined", marker="band", marker_rgbs=(vivid, pale, pale), marker_scales=(1.3, 0.8, 0.8),
        marker_texture="glitter", skin_over_marks=(0.92, 0.92, 0.90, 0.35), marker_diameter_mm=3.0,
        body_rgb=(0.88, 0.88, 0.86), body_thickness_mm=6.0,
    )  # fmt: skip
    pressures = 0.4 + 0.3 * np.sin(np.linspace(0, np.pi, TAPE_VIDEO_FRAMES)) ** 2
    frames = [
        np.round(np.clip(photograph(model.shape(p)[[0, 3, 5]], camera, scene, seed=4), 0, 1) * 255).astype(np.uint8)
        for p in pressures
    ]
    return write_video(tmp_path_factory.mktemp("tape") / "tape.mp4", frames, 30.0)


def test_dak_detect_tape_video_start_up_included(benchmark, tape_video):
    """Issue 38's target: ``dak detect VIDEO --shape any`` at 60 frames per second or more, the process's start-up
    (imports, the first frame's look) included, as ``../shared/real/score.py`` times the development video."""
    import subprocess
    import sys
    import tempfile

    from targets import TAPE_VIDEO_FRAMES

    out = Path(tempfile.mkdtemp()) / "detections.csv"
    command = [sys.executable, "-m", "dak", "detect", str(tape_video), "--appearance", "220,40,40"]
    command += ["--diameter-px", "36", "--shape", "any", "-o", str(out)]
    result = benchmark.pedantic(
        subprocess.run, args=(command,), kwargs={"capture_output": True}, rounds=3, iterations=1
    )
    assert result.returncode == 0, result.stderr
    import pandas as pd

    assert pd.read_csv(out)["frame"].nunique() == TAPE_VIDEO_FRAMES


def test_centreline_one_photograph_1280x960(benchmark):
    """Issue 39's target: a bright finger on black, a tube beside its base and a tag at its tip, drawn at 1280 x 960:
    its centreline in 0.2 s or less (printed tags found and masked included; read not included)."""
    from dak.examples.photographs import example_model
    from dak.examples.scene import Scene, body_midline, photograph, tilted_camera
    from dak.vision.centreline import centreline

    joints = example_model().shape(0.5)
    camera = tilted_camera(tuple(joints.mean(axis=0)), 10.0, (960, 1280))
    scene = Scene(
        background="black", marker="none", body_rgb=(0.92, 0.92, 0.90), body_thickness_mm=8.0,
        ribs=(4.0, 0.8, (0.85, 0.80, 0.45)), tube=(2.5, (0.85, 0.85, 0.85)), tip_tag=(0, 6.0),
    )  # fmt: skip
    image = np.round(photograph(joints, camera, scene, seed=3) * 255).astype(np.uint8)
    base = tuple(camera.to_pixels(body_midline(joints, 8.0)[:1])[0])
    line = benchmark.pedantic(centreline, args=(image, "bright", base), rounds=5, iterations=1, warmup_rounds=1)
    assert line.length_px > 400
