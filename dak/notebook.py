"""The one call that opens every notebook: load and check the inputs, fit M1 and M2 once, set the style.

Each numbered notebook starts with::

    from dak.notebook import setup

    study = setup(angles_path, geometry_path, validation_path, reports_dir)

where the four names come from the notebook's cell tagged ``parameters`` (papermill's
convention; ``None`` means the paper's data and the project's ``reports/``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from dak.core.geometry import Geometry
from dak.core.model import DAKModel
from dak.io.outputs import output_dirs, write_table
from dak.stats.regression import fit_models
from dak.viz.style import savefig, use_style
from dak.workflows.inputs import load_inputs


@dataclass(frozen=True)
class Study:
    """The inputs of one analysis and the paper's two models fitted on them, once.

    Attributes
    ----------
    geometry, angles, validation
        The validated inputs (``validation`` is None when no markers were given).
    is_paper_data
        True when every input is the paper's own file (by checksum): comparisons with the
        paper's printed numbers apply.
    models
        ``{"M1": ..., "M2": ...}`` fitted on ``angles`` (:func:`dak.fit_models`).
    reports_dir
        Where tables and figures go (``None``: the project's ``reports/``).
    """

    geometry: Geometry
    angles: pd.DataFrame
    validation: pd.DataFrame | None
    is_paper_data: bool
    models: dict[str, DAKModel]
    reports_dir: str | Path | None

    @property
    def model(self) -> DAKModel:
        """The paper's chosen model, M2 (Eq. 5)."""
        return self.models["M2"]

    @property
    def has_validation(self) -> bool:
        """Whether marker positions were given."""
        return self.validation is not None

    def save_table(self, frame: pd.DataFrame, name: str) -> Path:
        """Write ``frame`` to ``<reports_dir>/tables/<name>.csv`` (:func:`dak.io.outputs.write_table`)."""
        return write_table(frame, name, self.reports_dir)

    def save_figure(self, fig, name: str) -> list[Path]:
        """Write ``fig`` as PDF and PNG to ``<reports_dir>/figures/`` (:func:`dak.viz.style.savefig`)."""
        return savefig(fig, name, self.reports_dir)


def setup(
    angles_path: str | Path | None = None,
    geometry_path: str | Path | None = None,
    validation_path: str | Path | None = None,
    reports_dir: str | Path | None = None,
) -> Study:
    """Load and check every input, fit M1 and M2, create the report folders and apply the figure style.

    Raises
    ------
    DataError
        Naming the file, row and column of the first bad input.
    """
    inputs = load_inputs(angles_path, geometry_path, validation_path)
    output_dirs(reports_dir)
    pd.set_option("display.precision", 4)
    use_style()
    models = fit_models(inputs.angles, inputs.geometry)
    return Study(inputs.geometry, inputs.angles, inputs.validation, inputs.is_paper_data, models, reports_dir)
