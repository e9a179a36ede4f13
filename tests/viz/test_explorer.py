"""The explorer and the bending animation."""

from __future__ import annotations

import hashlib

import matplotlib
import numpy as np
import pytest
from PIL import Image

from dak.baselines import fit_constant_curvature
from dak.gripper import Gripper
from dak.viz.explorer import Explorer, bending_animation, readout_frame

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def explorer(model_m2, validation, angles, geometry):
    return Explorer(model_m2, validation, fit_constant_curvature(angles, geometry), Gripper(model_m2))


@pytest.mark.parametrize("p", [0.0, 0.37, 0.6, 1.2])
def test_update_draws_the_model_shape(explorer, model_m2, p):
    info = explorer.update(p, show_baseline=True, show_markers=True, show_band=True)
    (line,) = [ln for ln in explorer.ax.lines if ln.get_gid() == "dak-shape"]
    np.testing.assert_array_equal(np.c_[line.get_xdata(), line.get_ydata()], model_m2.shape(p))
    np.testing.assert_array_equal(info["phi_deg"], model_m2.angles(p))
    np.testing.assert_array_equal(info["q_deg"], model_m2.relative_angles(p))
    assert info["tip_gap_mm"] == pytest.approx(float(Gripper(model_m2).opening(p).tip_gap_mm))
    assert len(readout_frame(info)) == 7
    (text,) = explorer.ax.texts
    assert text.get_text() == (
        f"P = {p:.2f} bar\ntip angle {model_m2.angles(p)[-1]:.1f}°\ngripper opening {info['tip_gap_mm']:.1f} mm"
    )


def test_a_model_with_branches_is_explored_one_branch_at_a_time():
    from dak.workflows.exploring import sweep_explorer

    explorer = sweep_explorer()
    model = explorer.model
    for branch in ("inflate", "deflate"):
        info = explorer.update(0.5, branch=branch)
        (line,) = [ln for ln in explorer.ax.lines if ln.get_gid() == "dak-shape"]
        np.testing.assert_array_equal(np.c_[line.get_xdata(), line.get_ydata()], model.shape(0.5, branch=branch))
        (other,) = [ln for ln in explorer.ax.lines if ln.get_gid() == "dak-other"]
        assert other.get_label() == ("deflate" if branch == "inflate" else "inflate") + " branch"
        np.testing.assert_array_equal(info["phi_deg"], model.angles(0.5, branch=branch))
        assert f"({branch})" in explorer.ax.texts[0].get_text()
    answer = explorer.target_pressure(40.0, "deflate")
    assert (
        f"{explorer.gripper.pressure_for_opening(40.0, branch='deflate'):.4f}" in answer and "deflate branch" in answer
    )
    low, high = explorer.pressure_range_bar
    assert low >= max(model.branch_model(b).pressure_range_bar[0] for b in model.branches)


def test_overlays_can_be_switched_off(explorer):
    explorer.update(0.6)
    assert len(explorer.ax.lines) == 1 and not explorer.ax.patches


def test_update_refuses_pressures_outside_the_calibrated_range(explorer):
    with pytest.raises(ValueError, match="outside"):
        explorer.update(1.5)


def _parts(box):
    """The widget's parts by their CSS class."""
    found, todo = {}, [box]
    while todo:
        widget = todo.pop()
        for name in getattr(widget, "_dom_classes", ()):
            found[name] = widget
        todo.extend(getattr(widget, "children", ()))
    return found


def test_widget_redraws_the_figure_and_the_readout_and_answers_the_target(explorer, model_m2):
    box = explorer.widget()
    parts = _parts(box)
    slider, image, readout = parts["dak-pressure"], parts["dak-figure"], parts["dak-readout"]
    assert (slider.min, slider.max) == (0.0, 1.2)
    before = image.value
    slider.value = 0.9  # the observer redraws
    (line,) = [ln for ln in explorer.ax.lines if ln.get_gid() == "dak-shape"]
    assert line.get_ydata()[-1] == pytest.approx(explorer.model.shape(0.9)[-1, 1])
    assert image.value != before and image.value[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"{model_m2.angles(0.9)[-1]:.2f}" in readout.value
    assert f"{float(Gripper(model_m2).opening(0.9).tip_gap_mm):.2f}" in readout.value
    parts["dak-target"].value = 40.0
    expected = Gripper(model_m2).pressure_for_opening(40.0)
    assert f"{expected:.4f}" in parts["dak-target-answer"].value
    parts["dak-target"].value = 900.0  # out of reach: the gripper's own message, no exception
    assert "dak-error" in parts["dak-target-answer"].value and "mm" in parts["dak-target-answer"].value


def test_the_explorer_figure_is_not_pyplots(explorer):
    """The inline backend shows every pyplot figure at the end of a cell: the explorer's must not be one."""
    import matplotlib.pyplot as plt

    assert explorer.fig not in [plt.figure(n) for n in plt.get_fignums()]


@pytest.mark.slow
def test_gif_has_one_frame_per_pressure_step_and_is_identical_across_builds(model_m2, tmp_path):
    first = bending_animation(model_m2, tmp_path / "a", step_bar=0.05)
    second = bending_animation(model_m2, tmp_path / "b", step_bar=0.05)
    assert hashlib.sha256(first.read_bytes()).digest() == hashlib.sha256(second.read_bytes()).digest()
    with Image.open(first) as gif:
        assert gif.format == "GIF" and gif.n_frames == 25  # 0, 0.05, ..., 1.2 bar
