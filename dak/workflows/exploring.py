"""The explorers the web app's page 1 shows: the paper's finger, and the example sweep's finger with two branches.

Each returns a :class:`dak.viz.explorer.Explorer` ready to draw; the app lays them out and nothing more.
"""

from __future__ import annotations

from typing import Any


def paper_explorer() -> Any:
    """The explorer of notebook 08 on the paper's data: M2 (order 2) fitted on Table 2, calibrated on Tables 4-7
    (:func:`dak.stats.calibration.with_shape_error`), with the constant-curvature baseline and a two-finger gripper."""
    from dak import paper
    from dak.baselines import fit_constant_curvature
    from dak.gripper import Gripper
    from dak.stats.calibration import with_shape_error
    from dak.stats.regression import fit_curves
    from dak.viz.explorer import Explorer

    geometry, angles, validation = paper.geometry(), paper.angles(), paper.validation()
    model = with_shape_error(fit_curves(angles, order=2, geometry=geometry), validation)
    return Explorer(model, validation, fit_constant_curvature(angles, geometry), Gripper(model))


def sweep_explorer() -> Any:
    """The explorer of the example sweep's finger: both branches fitted on its angles (order 2), with a gripper.

    The angles are the example sweep's drawn without its frames (:func:`dak.examples.sweep.sweep_angles`),
    so that the page opens in a second; notebook 11 measures the video itself.
    """
    from dak.examples.sweep import sweep_angles
    from dak.gripper import Gripper
    from dak.io.config import DATA_DIR
    from dak.io.inputs import load_geometry
    from dak.stats.hysteresis import fit_branches
    from dak.viz.explorer import Explorer

    geometry = load_geometry(DATA_DIR / "examples" / "geometry.json")
    model = fit_branches(sweep_angles(), geometry, 2)
    return Explorer(model, gripper=Gripper(model, base_gap_mm=80.0))
