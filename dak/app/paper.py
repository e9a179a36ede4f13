"""Page 1 of the app: the paper's finger, the explorer of notebook 08."""

from __future__ import annotations


def paper_page():
    """Page 1: the explorer of notebook 08 on the paper's data (M2, calibrated on Tables 4-7)."""
    import ipywidgets as w

    from dak.baselines import fit_constant_curvature
    from dak.gripper import Gripper
    from dak.io.inputs import load_angles, load_geometry, load_validation
    from dak.stats.calibration import calibrate
    from dak.stats.regression import fit
    from dak.viz.explorer import Explorer
    from dak.viz.style import use_style

    use_style()
    geometry = load_geometry()
    angles = load_angles(n_chambers=geometry.n_chambers)
    validation = load_validation(n_chambers=geometry.n_chambers)
    model = calibrate(fit(angles, order=2, geometry=geometry), validation)
    explorer = Explorer(model, validation, fit_constant_curvature(angles, geometry), Gripper(model))
    intro = w.HTML(
        "<h2>The paper's finger</h2><p>Drag the pressure (or type it into the box beside the slider): the finger is "
        "redrawn from the DAK model M2 and the table reads out the absolute angles φ, the relative angles q and the "
        "opening of a two-finger gripper. Enter a target opening to get the pressure to apply.</p>"
    )
    return w.VBox([intro, explorer.widget()])
