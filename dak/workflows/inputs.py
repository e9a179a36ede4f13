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
