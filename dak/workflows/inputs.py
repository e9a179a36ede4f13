"""The three inputs of a DAK analysis (geometry, angles, markers), checked together, and whether they are the paper's."""

from __future__ import annotations

from typing import NamedTuple

import pandas as pd

from dak.core._files import FileLike, as_file
from dak.core.geometry import Geometry
from dak.io.config import ANGLES_CSV, GEOMETRY_JSON, VALIDATION_CSV
from dak.io.inputs import angles_for_geometry, load_geometry, load_validation
from dak.paper.files import is_paper_finger, is_paper_markers


class Inputs(NamedTuple):
    """The three inputs of a DAK analysis, validated together."""

    geometry: Geometry
    angles: pd.DataFrame
    validation: pd.DataFrame | None
    is_paper_data: bool


def load_inputs(
    angles_path: FileLike | None = None,
    geometry_path: FileLike | None = None,
    validation_path: FileLike | None = None,
) -> Inputs:
    """Load geometry, angles and (optionally) markers, checking that their chamber counts agree.

    ``None`` for the angles or the geometry means the paper's file. The paper's markers are
    used when no validation file is given and the angles and geometry are the paper's; a
    user's actuator without a validation file has ``validation = None``. ``is_paper_data``
    is True when all three files are the paper's, recognised by their checksums
    (:mod:`dak.paper.files`), so that ``dak report --angles data/table2_angles.csv ...``
    compares with the paper too.

    Raises
    ------
    DataError
        For the first problem in any of the files, naming it (and its row and column).
    """
    angles_path = as_file(angles_path) if angles_path is not None else ANGLES_CSV
    geometry_path = as_file(geometry_path) if geometry_path is not None else GEOMETRY_JSON
    geometry = load_geometry(geometry_path)
    angles = angles_for_geometry(angles_path, geometry, geometry_path)
    paper_model = is_paper_finger(angles_path, geometry_path)
    if validation_path is None and paper_model:
        validation_path = VALIDATION_CSV
    validation = None if validation_path is None else load_validation(validation_path, n_chambers=geometry.n_chambers)
    return Inputs(geometry, angles, validation, paper_model and is_paper_markers(validation_path))


def load_report_model(model_path: FileLike, inputs: Inputs, angles_path: FileLike | None = None):
    """The user's fitted model (``dak report --model``), checked against the inputs the report analyses.

    The model must have the geometry's links (their number and lengths) and, when its file records the angles it
    was fitted on (``source.angles_sha256``, as ``dak fit`` writes it), have been fitted on this report's angles
    file: a report whose tables come from one file and whose model from another would describe neither.

    Raises
    ------
    DataError
        Naming the model file: unreadable, other links than the geometry's, or fitted on another angles file.
    """
    from pathlib import Path

    import numpy as np

    from dak.core._files import file_sha256, read_json
    from dak.core.exceptions import DataError
    from dak.core.modelfile import model_from_dict

    path = as_file(model_path)
    doc = read_json(path, "model")  # read once: the model and the record of what it was fitted on
    model = model_from_dict(doc, path)
    mine, theirs = inputs.geometry.lengths_array(), model.geometry.lengths_array()
    if len(mine) != len(theirs) or not np.allclose(mine, theirs, rtol=0, atol=1e-9):
        raise DataError(
            f"the model's links are {[float(v) for v in theirs]} mm, the geometry's {[float(v) for v in mine]} mm: "
            "fit the model with this geometry (dak fit ... --geometry)",
            path,
        )
    source = doc.get("source") or {}
    recorded = source.get("angles_sha256")
    given = as_file(angles_path) if angles_path is not None else ANGLES_CSV
    if recorded and recorded != file_sha256(given):
        raise DataError(
            f"the model was fitted on {source.get('angles_file', 'another file')}, not on {Path(given).name} (their "
            "checksums differ): give the angles it was fitted on, or fit it again on these",
            path,
        )
    refitted = _refit_like(model, inputs)
    if refitted is None:
        raise DataError(
            f"its coefficients are not what its orders {[int(o) for o in model.orders]} give on "
            f"{Path(given).name}: was it fitted on these angles?",
            path,
        )
    return refitted


def _same_curves(a, b) -> bool:
    import numpy as np

    if a.branches != b.branches:
        return False
    for x, y in [(a, b)] + [(a.branch_model(n), b.branch_model(n)) for n in a.branches]:
        cx, cy = x.coefficient_array, y.coefficient_array
        if cx.shape != cy.shape or not np.allclose(cx, cy, rtol=1e-9, atol=1e-9):
            return False
    return True


def _refit_like(model, inputs: Inputs):
    """The model fitted again on the inputs with its own orders (and branches), so that it carries its statsmodels
    fits (a model file holds coefficients only); None when no such refit gives the file's coefficients."""
    from dak.stats.regression import fit_curves

    if "branch" in inputs.angles.columns and model.branches:
        from dak.stats.hysteresis import fit_branches

        orders = sorted({int(o) for o in model.orders})
        for order in (None, *orders):
            candidate = fit_branches(inputs.angles, inputs.geometry, order)
            if _same_curves(model, candidate):
                return candidate
        return None
    if model.branches:
        return None
    candidate = fit_curves(inputs.angles, inputs.geometry, order=[int(o) for o in model.orders])
    return candidate if _same_curves(model, candidate) else None
