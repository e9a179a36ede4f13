"""Video sweeps: reading, following the markers, the pressure log, and ``dak measure`` / ``dak detect`` on a video.

The fast tests use the first seconds of the committed example sweep (re-encoded in a temporary folder),
so that they measure frames drawn as hard as the example's; the whole sweep is measured in the slow test.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from cli_run import run

from dak.io.config import DATA_DIR
from dak.vision.video import read_frames, video_info, write_video

SWEEP = DATA_DIR / "examples" / "sweep"
GEOMETRY = DATA_DIR / "examples" / "geometry.json"
#: frames of the short clip: the first cycle's hold, its inflation and the start of its deflation
CLIP_FRAMES = 90


def _cut(folder: Path, n: int, paint=None) -> Path:
    """The example's first ``n`` frames as a new video; ``paint(k, image)`` may change frame k first."""
    frames = []
    for k, image in enumerate(read_frames(SWEEP / "sweep.mp4")):
        if k >= n:
            break
        image = image.copy()
        if paint is not None:
            paint(k, image)
        frames.append(image)
    folder.mkdir(parents=True, exist_ok=True)
    for name in ("LOG.csv", "FRAME.json"):
        shutil.copy(SWEEP / name, folder / name)
    return write_video(folder / "clip.mp4", frames, 30.0)


@pytest.fixture(scope="module")
def clip(tmp_path_factory) -> Path:
    return _cut(tmp_path_factory.mktemp("clip"), CLIP_FRAMES)


def _measure(video: Path, out: Path, *extra: str, geometry: Path = GEOMETRY):
    return run(
        "measure", video, "--pressure-log", video.parent / "LOG.csv", "--offset-s", "0.5", "--geometry", geometry,
        "--frame", video.parent / "FRAME.json", "-o", out / "markers.csv", "--angles-out", out / "angles.csv",
        "--quality", out / "quality.csv", *extra,
    )  # fmt: skip


def test_the_example_sweep_is_small_and_labelled_synthetic():
    assert (SWEEP / "sweep.mp4").stat().st_size < 2_000_000
    assert "SYNTHETIC" in (SWEEP / "truth.json").read_text()
    assert "synthetic" in (DATA_DIR / "examples" / "README.md").read_text().lower()
    info = video_info(SWEEP / "sweep.mp4")
    assert (info.fps, info.width_px, info.height_px) == (30.0, 736, 720)


def test_measure_a_video_writes_every_frame_with_its_branch_within_0_3_deg(clip, tmp_path):
    result = _measure(clip, tmp_path)
    assert result.returncode == 0, result.stderr
    angles = pd.read_csv(tmp_path / "angles.csv")
    assert list(angles.columns) == ["frame", "time_s", "pressure_bar", "branch", "trial", "chamber", "phi_deg"]
    assert sorted(angles["frame"].unique()) == list(range(CLIP_FRAMES))
    truth = pd.read_csv(SWEEP / "truth_angles.csv").set_index("frame").loc[range(CLIP_FRAMES)]
    measured = angles.pivot(index="frame", columns="chamber", values="phi_deg").to_numpy()
    assert np.abs(measured - truth[[f"phi{j}_deg" for j in range(1, 6)]].to_numpy()).max() < 0.3
    # every frame the log calls inflate or deflate is on that branch in truth (the log says hold where it is slow)
    branch = angles.drop_duplicates("frame").set_index("frame")["branch"]
    moving = branch != "hold"
    assert (branch[moving] == truth.loc[moving[moving].index, "branch"]).all()
    assert set(branch) == {"hold", "inflate", "deflate"}
    np.testing.assert_allclose(angles["time_s"].drop_duplicates(), 0.5 + np.arange(CLIP_FRAMES) / 30, atol=1e-12)
    markers = pd.read_csv(tmp_path / "markers.csv")
    assert {"time_s", "pressure_bar", "branch", "trial", "joint", "x_mm", "y_mm"} <= set(markers.columns)
    assert (pd.read_csv(tmp_path / "quality.csv")["status"] == "measured").all()


def test_the_angles_of_a_video_load_and_fit_with_both_branches(clip, tmp_path):
    assert _measure(clip, tmp_path).returncode == 0
    fitted = run("fit", tmp_path / "angles.csv", "--geometry", GEOMETRY, "-o", tmp_path / "model.json")
    assert fitted.returncode == 0, fitted.stderr
    assert "inflate" in fitted.stderr and "deflate" in fitted.stderr
    shape = run("shape", tmp_path / "model.json", "--pressure", "0.9", "--branch", "deflate")  # its range: 0.59-1 bar
    assert shape.returncode == 0, shape.stderr
    assert shape.stdout.splitlines()[0].startswith("pressure_bar,branch,joint")


def test_every_bar_keeps_one_frame_per_step_and_branch(clip, tmp_path):
    assert _measure(clip, tmp_path, "--every-bar", "0.1").returncode == 0
    angles = pd.read_csv(tmp_path / "angles.csv")
    frames = angles.drop_duplicates("frame")
    assert "hold" not in set(frames["branch"])
    steps = np.round(frames["pressure_bar"] / 0.1)
    assert not pd.DataFrame({"s": steps, "b": frames["branch"], "t": frames["trial"]}).duplicated().any()
    assert len(frames) < CLIP_FRAMES / 2


@pytest.mark.slow  # over 4 s of CPU: make test stays within its two minutes; CI runs it
def test_a_hidden_marker_skips_its_frame_and_too_many_fail_the_command(tmp_path):
    # a smear of finger colour over the tip's bead in frames 40-42: those frames are skipped and counted
    from dak.examples.photographs import example_model
    from dak.examples.sweep import camera, true_angles, true_pressure

    model = example_model()
    t = np.arange(CLIP_FRAMES) / 30
    p, branch, cycle = true_pressure(t)
    phi = true_angles(p, branch, cycle, np.zeros((4, 5)))

    def paint(k, image):
        if 40 <= k <= 42:
            r = np.radians(phi[k])
            tip = np.cumsum(np.column_stack([model.geometry.lengths_array() * np.cos(r),
                                             model.geometry.lengths_array() * np.sin(r)]), 0)[-1]  # fmt: skip
            u, v = camera().to_pixels(tip)
            image[int(v) - 14 : int(v) + 15, int(u) - 14 : int(u) + 15] = (117, 77, 158)

    video = _cut(tmp_path / "in", CLIP_FRAMES, paint)
    out = tmp_path / "out"
    out.mkdir()
    result = _measure(video, out)
    assert result.returncode == 0, result.stderr
    assert "3 skipped" in result.stderr
    quality = pd.read_csv(out / "quality.csv")
    assert list(quality.loc[quality["status"] == "skipped", "frame"]) == [40, 41, 42]
    assert set(pd.read_csv(out / "angles.csv")["frame"]) == set(range(CLIP_FRAMES)) - {40, 41, 42}
    strict = tmp_path / "strict"
    strict.mkdir()
    failed = _measure(video, strict, "--max-skipped", "1%")
    assert failed.returncode == 2
    assert len(failed.stderr.strip().splitlines()) == 1
    assert "3 of 90 frames" in failed.stderr and "--max-skipped 1%" in failed.stderr
    assert list(strict.iterdir()) == []


@pytest.mark.slow  # over 4 s of CPU: make test stays within its two minutes; CI runs it
def test_a_mark_that_also_fits_the_chain_does_not_take_a_markers_name_once_the_sweep_is_named(tmp_path):
    # the last link measured 0.3 mm long (12.3 mm for 12), and a second tip bead (a disc of the tip's colour
    # and size) 60 deg off the finger: 15 % farther from A4 than 12.3 mm in frame 0, exactly 12.3 mm from
    # frame 10 on. Each of those frames alone fits the decoy better than the tip; the names given in frame 0
    # follow the marks
    from dak.examples.photographs import example_model
    from dak.examples.sweep import MARKER_DIAMETER_MM, SCALE_PX_PER_MM, camera, true_angles, true_pressure

    model = example_model()
    lengths = model.geometry.lengths_array()
    t = np.arange(CLIP_FRAMES) / 30
    p, branch, cycle = true_pressure(t)
    phi = true_angles(p, branch, cycle, np.zeros((4, 5)))
    rad = MARKER_DIAMETER_MM / 2 * SCALE_PX_PER_MM
    yy, xx = np.mgrid[0:720, 0:736]

    def paint(k, image):
        r = np.radians(phi[k])
        joints = np.cumsum(np.column_stack([lengths * np.cos(r), lengths * np.sin(r)]), 0)
        decoy = joints[-2] + (1 + 0.015 * max(10 - k, 0)) * (lengths[-1] + 0.3) * np.array(
            [np.cos(r[-1] + np.pi / 3), np.sin(r[-1] + np.pi / 3)]
        )
        cam = camera()
        (u, v), (du, dv) = cam.to_pixels(joints[-1]), cam.to_pixels(decoy)
        colour = image[int(round(v)), int(round(u))].astype(float)
        cover = np.clip(rad - np.hypot(xx - du, yy - dv) + 0.5, 0, 1)[..., None]
        image[:] = np.rint(image * (1 - cover) + colour * cover).astype(image.dtype)

    video = _cut(tmp_path / "in", CLIP_FRAMES, paint)
    assert run("detect", video, "--appearance", "220,40,40", "-o", tmp_path / "d.csv").returncode == 0
    assert (pd.read_csv(tmp_path / "d.csv").groupby("frame").size() == 7).all()  # the decoy is seen
    geometry = json.loads(GEOMETRY.read_text())
    geometry["lengths_mm"][-1] += 0.3
    (tmp_path / "geometry.json").write_text(json.dumps(geometry))
    out = tmp_path / "out"
    out.mkdir()
    result = _measure(video, out, geometry=tmp_path / "geometry.json")
    assert result.returncode == 0, result.stderr
    angles = pd.read_csv(out / "angles.csv").pivot(index="frame", columns="chamber", values="phi_deg")
    truth = pd.read_csv(SWEEP / "truth_angles.csv").set_index("frame").loc[range(CLIP_FRAMES)]
    assert np.abs(angles.to_numpy() - truth[[f"phi{j}_deg" for j in range(1, 6)]].to_numpy()).max() < 0.3


def test_follow_names_pairs_each_marker_with_its_nearest_mark_or_gives_up():
    from dak.vision.detection import Detection
    from dak.vision.sweep import follow_names

    def marks(*uv):
        return [Detection(u, v, 5.0, 1.0) for u, v in uv]

    named = marks((0, 0), (100, 0), (200, 0))
    found = marks((203, 4), (50, 90), (2, 1), (98, -3))
    assert [(d.u_px, d.v_px) for d in follow_names(named, found)] == [(2, 1), (98, -3), (203, 4)]
    assert follow_names(named, marks((2, 1), (98, -3), (180, 70))) is None  # the tip moved too far: named afresh
    assert follow_names(named, marks((2, 1), (98, -3))) is None  # one is hidden


def test_a_variable_frame_rate_video_puts_each_frame_at_its_own_time(tmp_path):
    # a phone's video: frames 28-38 ms apart, not 1 / fps
    times = np.round(np.cumsum(np.r_[0.0, np.random.default_rng(4).uniform(0.028, 0.038, 29)]), 3)
    frames = [f for _, f in zip(range(30), read_frames(SWEEP / "sweep.mp4"))]
    video = write_video(tmp_path / "vfr.mp4", frames, 30.0, times_s=times)
    shutil.copy(SWEEP / "LOG.csv", tmp_path / "LOG.csv")
    shutil.copy(SWEEP / "FRAME.json", tmp_path / "FRAME.json")
    detected = run("detect", video, "--appearance", "220,40,40", "-o", tmp_path / "d.csv")
    assert detected.returncode == 0, detected.stderr
    np.testing.assert_allclose(pd.read_csv(tmp_path / "d.csv").drop_duplicates("frame")["time_s"], times, atol=1e-9)
    assert _measure(video, tmp_path).returncode == 0
    angles = pd.read_csv(tmp_path / "angles.csv").drop_duplicates("frame")
    np.testing.assert_allclose(angles["time_s"], times + 0.5, atol=1e-9)


def test_detect_a_video_writes_the_markers_of_every_frame(clip, tmp_path):
    result = run("detect", clip, "--appearance", "220,40,40", "-o", tmp_path / "d.csv", "--overlay", tmp_path / "ov")
    assert result.returncode == 0, result.stderr
    # one picture: the last frame with every frame's marks along their paths
    from dak.vision.images import read_image

    (picture,) = (tmp_path / "ov").iterdir()
    assert picture.name == "clip_tracks.png"
    drawn = read_image(picture)
    assert drawn.shape[0] > 400 and drawn.shape[1] > 400
    table = pd.read_csv(tmp_path / "d.csv")
    assert list(table.columns) == ["frame", "time_s", "u_px", "v_px", "radius_px", "score"]
    assert (table.groupby("frame").size() == 6).all() and table["frame"].nunique() == CLIP_FRAMES
    np.testing.assert_allclose(table.drop_duplicates("frame")["time_s"], np.arange(CLIP_FRAMES) / 30)


def _log(folder: Path, text: str) -> Path:
    (folder / "LOG.csv").write_text(text)
    return folder / "LOG.csv"


@pytest.mark.parametrize(
    "log, fragment",
    [
        ("time_s,pressure_bar\n0,0\n1,0.1\n2,0.2\n", "the log covers 0.00-2.00 s but the video runs 0.50-3.47 s"),
        (
            "time_s,pressure_bar\n0,0\n2,0.1\n1,0.2\n9,0.3\n",
            "row 3 (line 4), column 'time_s': time 1 s does not increase",
        ),
        ("time_s,pressure_torr\n0,0\n9,100\n", "column 'pressure_torr': a pressure in a unit dak does not know"),
        ("time_s,pressure_bar\n0,0\n4,x\n9,0.1\n", "row 2 (line 3), column 'pressure_bar': 'x' is not a finite number"),
    ],
)
def test_a_bad_log_is_one_line_naming_it_and_nothing_is_written(clip, tmp_path, log, fragment):
    folder = tmp_path / "in"
    folder.mkdir()
    shutil.copy(clip, folder / "clip.mp4")
    shutil.copy(clip.parent / "FRAME.json", folder / "FRAME.json")
    _log(folder, log)
    out = tmp_path / "out"
    out.mkdir()
    result = _measure(folder / "clip.mp4", out)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
    assert "LOG.csv" in result.stderr and fragment in result.stderr, result.stderr
    assert list(out.iterdir()) == []


def test_an_undecodable_video_is_one_line_and_nothing_is_written(clip, tmp_path):
    bad = tmp_path / "broken.mp4"
    bad.write_bytes(b"this is not a video\n" * 50)
    shutil.copy(clip.parent / "LOG.csv", tmp_path / "LOG.csv")
    shutil.copy(clip.parent / "FRAME.json", tmp_path / "FRAME.json")
    out = tmp_path / "out"
    out.mkdir()
    for result in (_measure(bad, out), run("detect", bad, "--appearance", "dark", "-o", out / "d.csv")):
        assert result.returncode == 2
        assert len(result.stderr.strip().splitlines()) == 1
        assert "broken.mp4" in result.stderr and "cannot decode the video" in result.stderr
    assert list(out.iterdir()) == []


def test_options_that_belong_to_the_other_input_are_refused(clip, tmp_path):
    no_log = run(
        "measure", clip, "--geometry", GEOMETRY, "--frame", clip.parent / "FRAME.json", "-o", tmp_path / "m.csv"
    )
    assert no_log.returncode == 2 and "--pressure-log" in no_log.stderr
    images = DATA_DIR / "examples" / "photos" / "IMAGES.csv"
    frame = DATA_DIR / "examples" / "photos" / "FRAME_checkerboard.json"
    mixed = run(
        "measure", images, "--geometry", GEOMETRY, "--frame", frame, "-o", tmp_path / "m.csv", "--every-bar", "0.1"
    )
    assert mixed.returncode == 2 and "--every-bar applies to a video sweep" in mixed.stderr
    share = _measure(clip, tmp_path, "--max-skipped", "lots")
    assert share.returncode == 2 and "--max-skipped must be a share" in share.stderr
    assert not (tmp_path / "m.csv").exists()


def test_the_example_sweep_is_what_its_renderer_draws(tmp_path):
    from dak.examples.sweep import make_sweep_example

    make_sweep_example(tmp_path, seconds=2 / 30)  # two frames, each the mean of its exposure's instants
    from by_meaning import assert_same_files, json_differences

    assert_same_files(tmp_path, SWEEP, ["LOG.csv", "FRAME.json"])  # the log's numbers within 1e-6, on any CPU
    assert json_differences(*(json.loads((f / "truth.json").read_text()) for f in (tmp_path, SWEEP))) == []
    drawn = pd.read_csv(tmp_path / "truth_angles.csv")
    committed = pd.read_csv(SWEEP / "truth_angles.csv").iloc[: len(drawn)]
    pd.testing.assert_frame_equal(drawn, committed, check_exact=False, rtol=0, atol=1.5e-6)  # written to 1e-6 deg
    fresh = list(read_frames(tmp_path / "sweep.mp4"))
    committed = [f for _, f in zip(range(len(fresh)), read_frames(SWEEP / "sweep.mp4"))]
    from dak.vision.detection import detect

    for a, b in zip(fresh, committed):  # the same pictures, through an encoder that saw a shorter video and coded
        # them a little otherwise: the same markers, where they were
        assert np.abs(a.astype(int) - b.astype(int)).mean() < 2.0
        found = [np.array([[d.u_px, d.v_px] for d in detect(f, "220,40,40")]) for f in (a, b)]
        assert found[0].shape == found[1].shape == (6, 2)
        assert np.abs(found[0] - found[1]).max() < 0.2  # about the coding noise of a centre
    # the encoder is deterministic: the same frames give the same file, byte for byte
    write_video(tmp_path / "a.mp4", fresh, 30.0)
    write_video(tmp_path / "b.mp4", fresh, 30.0)
    assert (tmp_path / "a.mp4").read_bytes() == (tmp_path / "b.mp4").read_bytes()


@pytest.mark.slow
def test_the_whole_example_sweep_every_frame_within_0_3_deg_and_the_tips_within_0_5_mm(tmp_path):
    import dak
    from dak.examples.sweep import branch_coefficients

    result = _measure(SWEEP / "sweep.mp4", tmp_path)
    assert result.returncode == 0, result.stderr
    angles = pd.read_csv(tmp_path / "angles.csv")
    truth = pd.read_csv(SWEEP / "truth_angles.csv").set_index("frame")
    wide = angles.pivot(index="frame", columns="chamber", values="phi_deg")
    assert len(wide) == len(truth)  # no frame skipped
    error = wide.to_numpy() - truth.loc[wide.index, [f"phi{j}_deg" for j in range(1, 6)]].to_numpy()
    assert np.abs(error).max() < 0.3
    branch = angles.drop_duplicates("frame").set_index("frame")["branch"]
    moving = branch[branch != "hold"]
    assert (moving == truth.loc[moving.index, "branch"]).all()
    assert sorted(angles["trial"].astype(str).unique()) == ["1", "2", "3", "4"]
    # the angles format page's example rows are this command's (issue 31: they were written by hand), within what
    # a measurement from pixels carries from one CPU to another
    import io

    from dak.io.config import ROOT
    from dak.report.record import MEASURED, table_differences

    page = (ROOT / "docs" / "formats" / "angles.md").read_text()
    shown = pd.read_csv(io.StringIO(page.split("```text\n", 1)[1].split("```", 1)[0]))
    written = angles.merge(shown[["frame", "chamber"]], on=["frame", "chamber"])
    assert len(written) == len(shown) == 2
    assert table_differences(written.reset_index(drop=True), shown, "sweep_angles", MEASURED) == []
    assert (
        run(
            "fit", tmp_path / "angles.csv", "--geometry", GEOMETRY, "--order", "auto", "-o", tmp_path / "m.json"
        ).returncode
        == 0
    )
    model = dak.load_model(tmp_path / "m.json")
    geometry = dak.load_geometry(GEOMETRY)
    for name, coef in branch_coefficients().items():
        drawn = dak.DAKModel(coef, geometry, (0.0, 1.0))
        for p in (0.3, 0.6, 0.9):
            assert np.linalg.norm(model.shape(p, branch=name)[-1] - drawn.shape(p)[-1]) < 0.5, (name, p)


@pytest.mark.slow
def test_a_report_on_a_sweeps_angles_analyses_them_in_notebook_11(tmp_path):
    from dak.examples.sweep import HYSTERESIS_DEG_PER_BAR, sweep_angles
    from dak.io.config import NOTEBOOKS_DIR
    from dak.workflows.reporting import build

    angles = tmp_path / "my_sweep_angles.csv"
    sweep_angles(5, seed=8, offsets_seed=9).to_csv(angles, index=False)
    parameters = {"angles_path": str(angles), "geometry_path": str(GEOMETRY)}
    build(tmp_path / "report", parameters, [NOTEBOOKS_DIR / "11-video-sweeps.ipynb"], log=lambda line: None)
    tables = tmp_path / "report" / "tables"
    assert not (tables / "sweep_accuracy.csv").exists()  # no truth for your video
    hysteresis = pd.read_csv(tables / "hysteresis.csv").set_index("quantity")
    assert "drawn_max_gap" not in hysteresis.columns
    for j, c in enumerate(HYSTERESIS_DEG_PER_BAR, start=1):
        row = hysteresis.loc[f"phi{j}"]
        assert row.ci_lower <= c / 4 <= row.ci_upper
    loto = pd.read_csv(tables / "sweep_leave_one_trial_out.csv")
    assert sorted(loto["trial"].astype(str).unique()) == ["1", "2", "3", "4", "5"]


def test_frames_decoded_ahead_in_a_thread_are_the_same_frames_in_order(clip):
    plain = list(read_frames(clip))
    ahead = list(read_frames(clip, ahead=3))
    assert len(ahead) == len(plain) == CLIP_FRAMES
    assert all(np.array_equal(a, b) for a, b in zip(ahead, plain))


def test_a_thread_decoding_ahead_stops_when_the_reader_does_and_hands_on_its_error(tmp_path):
    import threading

    from dak.core.exceptions import DataError
    from dak.vision.video import _in_a_thread

    def failing():
        yield 1
        yield 2
        raise DataError("cannot decode the video at frame 2 (broken)", tmp_path / "v.mp4")

    got = []
    with pytest.raises(DataError, match="frame 2"):
        for item in _in_a_thread(failing(), 1):
            got.append(item)
    assert got == [1, 2]
    frames = read_frames(SWEEP / "sweep.mp4", ahead=2)
    next(frames)
    frames.close()  # the decoding thread ends with the reader
    assert not any(t.name == "dak-decode" for t in threading.enumerate())
