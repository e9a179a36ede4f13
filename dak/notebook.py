"""The one call that opens every notebook: load and check the inputs, fit M1 and M2 once, set the style.

Each numbered notebook starts with::

    from dak.notebook import setup

    study = setup(angles_path, geometry_path, validation_path, reports_dir, model_path)

where the five names come from the notebook's cell tagged ``parameters`` (papermill's
convention; ``None`` means the paper's data and the project's ``reports/``, and, for ``model_path``, the
paper's M2 fitted on the angles).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from dak.core.geometry import Geometry
from dak.core.model import DAKModel
from dak.io.outputs import output_dirs, write_table
from dak.stats.regression import fit_models
from dak.viz.style import savefig, set_pressure_unit, use_style
from dak.workflows.inputs import load_inputs, load_report_model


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
        ``{"M1": ..., "M2": ...}`` fitted on ``angles`` (:func:`dak.fit_models`): the paper's comparison.
    reports_dir
        Where tables and figures go (``None``: the project's ``reports/``).
    chosen
        The user's own fitted model (``dak report --model``), used in place of M2 wherever the report uses one
        model; None for M2.
    model_file
        The file ``chosen`` came from.
    pressure_unit
        The unit the angles came in (``"bar"``, ``"kpa"`` or ``"psi"``): figures show pressures in it
        (:func:`dak.viz.style.set_pressure_unit`), and every table saved with a ``pressure_bar`` column gets the same
        pressures in it beside (``pressure_kpa``, say). Models and fits stay in bar.
    """

    geometry: Geometry
    angles: pd.DataFrame
    validation: pd.DataFrame | None
    is_paper_data: bool
    models: dict[str, DAKModel]
    reports_dir: str | Path | None
    chosen: DAKModel | None = None
    model_file: str | None = None
    pressure_unit: str = "bar"

    @property
    def model(self) -> DAKModel:
        """The model the report uses: the user's own (``dak report --model``), or the paper's choice, M2 (Eq. 5)."""
        return self.chosen if self.chosen is not None else self.models["M2"]

    @property
    def model_label(self) -> str:
        """Which model :attr:`model` is, in words: its file and orders, or M2."""
        if self.chosen is None:
            return "M2 (Eq. 5), fitted on these angles"
        orders = [int(o) for o in self.chosen.orders]
        branches = f", branches {', '.join(self.chosen.branches)}" if self.chosen.branches else ""
        return f"your model {self.model_file} (orders {orders}{branches})"

    @property
    def has_validation(self) -> bool:
        """Whether marker positions were given."""
        return self.validation is not None

    def save_table(self, frame: pd.DataFrame, name: str) -> Path:
        """Write ``frame`` to ``<reports_dir>/tables/<name>.csv`` (:func:`dak.io.outputs.write_table`), with a column of
        its pressures in the data's own unit beside ``pressure_bar`` when that is not bar."""
        if self.pressure_unit != "bar" and "pressure_bar" in frame.columns:
            from dak.io.inputs import bar_per_unit

            at = list(frame.columns).index("pressure_bar") + 1
            frame = frame.copy()
            frame.insert(at, f"pressure_{self.pressure_unit}", frame["pressure_bar"] / bar_per_unit(self.pressure_unit))
        return write_table(frame, name, self.reports_dir)

    def save_figure(self, fig, name: str) -> list[Path]:
        """Write ``fig`` as PDF and PNG to ``<reports_dir>/figures/`` (:func:`dak.viz.style.savefig`)."""
        return savefig(fig, name, self.reports_dir)


def setup(
    angles_path: str | Path | None = None,
    geometry_path: str | Path | None = None,
    validation_path: str | Path | None = None,
    reports_dir: str | Path | None = None,
    model_path: str | Path | None = None,
) -> Study:
    """Load and check every input, fit M1 and M2, create the report folders and apply the figure style.

    ``model_path``, a model file ``dak fit`` wrote on these angles, is the model the report uses in place of M2
    (:func:`dak.workflows.inputs.load_report_model`).

    Raises
    ------
    DataError
        Naming the file, row and column of the first bad input.
    """
    inputs = load_inputs(angles_path, geometry_path, validation_path)
    chosen = load_report_model(model_path, inputs, angles_path) if model_path is not None else None
    output_dirs(reports_dir)
    pd.set_option("display.precision", 4)
    use_style()
    unit = str(inputs.angles.attrs.get("pressure_unit", "bar")).lower()
    set_pressure_unit(unit)
    models = fit_models(inputs.angles, inputs.geometry)
    return Study(
        inputs.geometry, inputs.angles, inputs.validation, inputs.is_paper_data, models, reports_dir, chosen,
        Path(model_path).name if model_path is not None else None, unit,
    )  # fmt: skip
