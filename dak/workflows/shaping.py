"""The finger's shape at given pressures from a model file: what ``dak shape`` does before it prints."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from dak.core.exceptions import UsageError
from dak.io.units import PRESSURE_UNITS

#: the option that gives pressures in each unit (``--pressure-mbar``, ``--pressure-inh2o``, ...)
PRESSURE_OPTIONS = {key: "--pressure" if key == "bar" else f"--pressure-{key}" for key in PRESSURE_UNITS}


@dataclass(frozen=True)
class Shaped:
    """The shape table, and the first pressure outside the calibrated range when it was extrapolated."""

    table: pd.DataFrame
    extrapolated: str | None = None
    branch: str | None = None
    branches: tuple[str, ...] = ()

    @property
    def csv(self) -> str:
        """The table as ``dak shape`` prints it (:func:`dak.io.outputs.csv_text`: each quantity at its precision)."""
        from dak.io.outputs import csv_text

        return csv_text(self.table)


def pressure_number(option: str, text: str) -> float:
    """One pressure typed on the command line: a finite number, or a :class:`UsageError` naming the option."""
    try:
        value = float(text)
    except ValueError:
        raise UsageError(f"{option}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise UsageError(f"{option}: {text} is not a pressure")
    return value


def shape_from_file(
    model_path: Path,
    texts: list[str],
    unit: str = "bar",
    extrapolate: bool = False,
    branch: str | None = None,
    output: Path | None = None,
) -> Shaped:
    """Joint positions (Eq. 6) at each pressure, given as decimal text in ``unit`` (``bar``, ``kpa``, ``psi``).

    ``branch`` picks a branch of a model with two (``inflate``, ``deflate``); without it the model file's
    default branch (the inflation's) is used, and :attr:`Shaped.branch` says which. With ``output`` the table
    is also written there (``dak shape -o``): its folder is checked first, and nothing is written when the
    command refuses.

    Returns
    -------
    Shaped
        ``pressure_<unit>, joint, x_mm, y_mm, phi_deg, q_deg``, the pressures as given, in the column
        named for their unit (with a ``branch`` column after it for a model with branches); ``extrapolated`` names the first pressure outside the calibrated range
        when ``extrapolate`` let it through.

    Raises
    ------
    DataError
        For a missing or malformed model file.
    UsageError
        For a pressure that is not a number, or outside the calibrated range without ``extrapolate``;
        the message says which unit the model's data came in when the option's unit differs.
    """
    from dak.core._files import read_json
    from dak.core.modelfile import model_from_dict
    from dak.io.inputs import pressures_to_bar
    from dak.io.outputs import shape_table
    from dak.io.units import UNIT_NAMES

    option = PRESSURE_OPTIONS[unit]
    if output is not None:
        from dak.core._files import writable_folder

        writable_folder(output)
    model_path = Path(model_path)
    doc = read_json(model_path, "model")
    model = model_from_dict(doc, model_path)
    if branch is not None:
        try:
            model = model.branch_model(branch)
        except UsageError as exc:
            raise UsageError(f"--branch {branch}: {exc}") from None
    data_unit = (doc.get("source") or {}).get("angles_pressure_unit", "bar")
    given = np.asarray([pressure_number(option, text) for text in texts], dtype=float)
    pressures = pressures_to_bar(texts, unit)
    low, high = model.pressure_range_bar
    outside = np.flatnonzero((pressures < low) | (pressures > high))
    if outside.size and not extrapolate:
        k = int(outside[0])
        per_bar = float(pressures_to_bar(["1"], unit)[0])  # bar in one of the given unit
        lo, hi = low / per_bar, high / per_bar
        hint = ""
        if data_unit != unit:
            advice = (
                f"use {PRESSURE_OPTIONS[data_unit]} if {texts[k]} is in {UNIT_NAMES[data_unit]}"
                if data_unit != "bar"
                else "use --pressure"
            )
            hint = (
                f"; {option} takes {UNIT_NAMES[unit]}, and this model's data came in {UNIT_NAMES[data_unit]}: {advice}"
            )
        else:  # a number typed in another unit (200, meant as mbar): the units in which it is inside the range
            inside = [
                other
                for other in PRESSURE_UNITS
                if other != unit and low <= float(pressures_to_bar([texts[k]], other)[0]) <= high
            ]
            if inside:
                options = " or ".join(f"use {PRESSURE_OPTIONS[o]} if it is in {UNIT_NAMES[o]}" for o in inside[:2])
                hint = f"; {options}"
        raise UsageError(
            f"{option} {texts[k]} {UNIT_NAMES[unit]} is outside the calibrated range {lo:g}-{hi:g} {UNIT_NAMES[unit]}"
            f"{hint} (use --extrapolate to evaluate it anyway)"
        )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # said once, by the caller, from Shaped.extrapolated
        table = shape_table(model, pressures, extrapolate=True)
    if unit != "bar":  # the pressures as given, in the column named for their unit
        table = table.drop(columns="pressure_bar")
        table.insert(0, f"pressure_{unit}", np.repeat(given, model.n_chambers + 1))
    if model.branches:
        table.insert(1, "branch", model.branch)
    extrapolated = f"{texts[int(outside[0])]} {UNIT_NAMES[unit]}" if outside.size else None
    shaped = Shaped(table, extrapolated, model.branch, model.branches)
    if output is not None:
        from dak.io.outputs import write_text

        write_text(output, shaped.csv)
    return shaped
