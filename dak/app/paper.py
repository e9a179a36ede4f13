"""Page 1 of the app: the paper's finger, the explorer of notebook 08, and a finger with two branches."""

from __future__ import annotations


def paper_page():
    """Page 1: the explorer of notebook 08 on the paper's data (M2, calibrated on Tables 4-7), and in a second tab
    the example sweep's finger (synthetic), whose model has two branches and a branch toggle."""
    import ipywidgets as w

    from dak.baselines import fit_constant_curvature
    from dak.gripper import Gripper
    from dak.io.inputs import load_angles, load_geometry, load_validation
    from dak.stats.calibration import calibrate
    from dak.stats.regression import fit_curves
    from dak.viz.explorer import Explorer
    from dak.viz.style import use_style

    use_style()
    geometry = load_geometry()
    angles = load_angles(n_chambers=geometry.n_chambers)
    validation = load_validation(n_chambers=geometry.n_chambers)
    model = calibrate(fit_curves(angles, order=2, geometry=geometry), validation)
    explorer = Explorer(model, validation, fit_constant_curvature(angles, geometry), Gripper(model))
    intro = w.HTML(
        "<h2>The paper's finger</h2><p>Drag the pressure (or type it into the box beside the slider): the finger is "
        "redrawn from the DAK model M2 and the table reads out the absolute angles φ, the relative angles q and the "
        "opening of a two-finger gripper. Enter a target opening to get the pressure to apply. The paper photographed "
        "its finger once at each pressure, so its model has one curve per angle; the second tab shows a finger "
        "filmed through whole cycles, whose model has an inflation and a deflation branch.</p>"
    )
    tabs = w.Tab(
        [explorer.widget().add_class("dak-finger-paper"), sweep_explorer().widget().add_class("dak-finger-sweep")]
    )
    tabs.set_title(0, "the paper's finger (M2)")
    tabs.set_title(1, "a filmed sweep: two branches (synthetic)")
    return w.VBox([intro, tabs])


def sweep_explorer():
    """The explorer of the example sweep's finger: both branches fitted on its angles (order 2), with a gripper.

    The angles are the example sweep's drawn without its frames (:func:`dak.vision.sweep_example.sweep_angles`),
    so that the page opens in a second; notebook 11 measures the video itself.
    """
    from dak.gripper import Gripper
    from dak.io.config import DATA_DIR
    from dak.io.inputs import load_geometry
    from dak.stats.hysteresis import fit_branches
    from dak.vision.sweep_example import sweep_angles
    from dak.viz.explorer import Explorer

    geometry = load_geometry(DATA_DIR / "examples" / "geometry.json")
    model = fit_branches(sweep_angles(), geometry, 2)
    return Explorer(model, gripper=Gripper(model, base_gap_mm=80.0))
