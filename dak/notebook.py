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
from dak.io.outputs import make_report_dirs, write_table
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
    def per_bar(self) -> float:
        """How many of :attr:`pressure_unit` make a bar (100 for kPa): a pressure grid rounded in the unit shown,
        ``model.pressure_grid(n, decimals, unit_per_bar=study.per_bar)``."""
        from dak.io.units import bar_per_unit

        return 1 / bar_per_unit(self.pressure_unit)

    @property
    def has_validation(self) -> bool:
        """Whether marker positions were given."""
        return self.validation is not None

    def save_table(self, frame: pd.DataFrame, name: str) -> Path:
        """Write ``frame`` to ``<reports_dir>/tables/<name>.csv`` (:func:`dak.io.outputs.write_table`), with a column of
        its pressures in the data's own unit beside ``pressure_bar`` when that is not bar."""
        if self.pressure_unit != "bar" and "pressure_bar" in frame.columns:
            from dak.io.units import bar_per_unit

            at = list(frame.columns).index("pressure_bar") + 1
            frame = frame.copy()
            frame.insert(at, f"pressure_{self.pressure_unit}", frame["pressure_bar"] / bar_per_unit(self.pressure_unit))
        return write_table(frame, name, self.reports_dir)

    def save_checks(self, checks: list[dict], name: str) -> bool:
        """Write a page's checks (each a :func:`check`) to the table ``name``, print one line each, and say whether
        all passed. The page's card on the index is computed from this table (:func:`dak.gallery.failed_checks`):
        a check that fails is what the card says, first on the index."""
        frame = pd.DataFrame(checks, columns=["check", "value", "limit", "unit", "passed"])
        write_table(frame, name, self.reports_dir)
        for row in checks:
            verdict = "passed" if row["passed"] else "FAILED"
            print(
                f"check {verdict}: {row['check']}: {row['value']:.3f} {row['unit']} (at most {row['limit']:g} allowed)"
            )
        return bool(frame["passed"].all())

    def save_figure(self, fig, name: str) -> list[Path]:
        """Write ``fig`` as PDF and PNG to ``<reports_dir>/figures/`` (:func:`dak.viz.style.savefig`)."""
        return savefig(fig, name, self.reports_dir)


def in_unit(frame: pd.DataFrame, unit: str) -> pd.DataFrame:
    """``frame`` with its pressures in ``unit``: every column named for a pressure in bar (``pressure_bar``,
    ``contact_pressure_bar``, ``contact_pressure_low_bar``) becomes ``..._<unit>``, and an index or a column axis of
    pressures (named ``pressure_bar``, as a pivot leaves it) too, each value converted and rounded to 10 significant
    digits (30 kPa, not 30.000000000004)."""
    import re

    from dak.io.units import from_bar

    if unit == "bar":
        return frame
    in_bar = re.compile(r"^(.*pressure.*)_bar$")

    def convert(values):
        return [from_bar(v, unit) if isinstance(v, (int, float)) else v for v in values]

    def renamed(name):
        match = in_bar.match(name) if isinstance(name, str) else None
        return f"{match.group(1)}_{unit}" if match else name

    out = frame.copy()
    for column in [c for c in out.columns if isinstance(c, str) and in_bar.match(c)]:
        out[column] = convert(out[column])
    out = out.rename(columns=renamed)

    def axis(index: pd.Index) -> pd.Index:
        if isinstance(index, pd.MultiIndex):
            for level, name in enumerate(index.names):
                if renamed(name) != name:
                    index = index.set_levels(convert(index.levels[level]), level=level).rename(
                        renamed(name), level=level
                    )
            return index
        if renamed(index.name) != index.name:
            return pd.Index(convert(index), name=renamed(index.name))
        return index

    out.index, out.columns = axis(out.index), axis(out.columns)
    return out


def show_tables_in(unit: str) -> None:
    """Every table a notebook displays from now on shows its pressures in ``unit`` (:func:`in_unit`), as its figures
    and sentences do; the data, the models and the tables written to disk stay in bar (with the unit's column beside,
    :meth:`Study.save_table`). Outside IPython, nothing is done."""
    import sys

    ipython = sys.modules.get("IPython")  # loaded in a kernel; never imported here, so that dak needs no IPython
    shell = ipython.get_ipython() if ipython is not None else None
    if shell is None:
        return
    formatter = shell.display_formatter.formatters["text/html"]
    if unit == "bar":
        formatter.type_printers.pop(pd.DataFrame, None)
        return
    formatter.for_type(pd.DataFrame, lambda frame: in_unit(frame, unit)._repr_html_())


def check(what: str, value: float, limit: float, unit: str) -> dict:
    """One check of a page: ``value`` (a largest error, say) against the most it may be, ``limit``, both in ``unit``;
    the row :meth:`Study.save_checks` writes. A NaN value fails."""
    value = float(value)
    return {"check": what, "value": value, "limit": float(limit), "unit": unit, "passed": bool(value <= limit)}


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
    make_report_dirs(reports_dir)
    pd.set_option("display.precision", 4)
    use_style()
    unit = str(inputs.angles.attrs.get("pressure_unit", "bar")).lower()
    set_pressure_unit(unit)
    show_tables_in(unit)
    models = fit_models(inputs.angles, inputs.geometry)
    return Study(
        inputs.geometry, inputs.angles, inputs.validation, inputs.is_paper_data, models, reports_dir, chosen,
        Path(model_path).name if model_path is not None else None, unit,
    )  # fmt: skip
