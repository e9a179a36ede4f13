"""One line per notebook, drawn from its own tables: the finding a notebook declares in its metadata."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import pandas as pd

from dak.io.units import PRESSURE_COLUMNS, UNIT_NAMES

# --- findings: one line per notebook, from its tables -------------------------------------------


Tables = Callable[[str], "pd.DataFrame | None"]
"""Reads a report's table by name (``"table3"``), or gives None when the report did not write it."""


def table_reader(files: Iterable[Path]) -> Tables:
    """A :data:`Tables` reader over the CSV files ``files`` (those one build wrote)."""
    paths = {Path(p).stem: Path(p) for p in files if Path(p).suffix == ".csv"}

    def read(name: str) -> pd.DataFrame | None:
        return pd.read_csv(paths[name]) if name in paths else None

    return read


def _range(values: Iterable[float]) -> str:
    values = list(values)
    return f"{min(values):g}-{max(values):g}"


#: a table's pressures in the data's own unit, when :meth:`dak.notebook.Study.save_table` wrote them beside bar
_UNIT_COLUMNS = {column: UNIT_NAMES[key] for column, key in PRESSURE_COLUMNS.items() if key != "bar"}


def _pressure(table: pd.DataFrame) -> tuple[str, str]:
    """The column a line quotes pressures from, and its unit: the data's own when the table has it, else bar."""
    for column, unit in _UNIT_COLUMNS.items():
        if column in table.columns:
            return column, unit
    return "pressure_bar", "bar"


#: finding name (declared by a notebook in its metadata, ``{"dak": {"finding": NAME}}``) to the function
#: that writes its line, and the tables that function reads
FINDINGS: dict[str, tuple[tuple[str, ...], Callable[..., str | None]]] = {}


#: finding name to the table of the checks its page makes (:meth:`dak.notebook.Study.save_checks`)
CHECKS: dict[str, str] = {}


def _finding(name: str, *table_names: str, checks: str | None = None) -> Callable:
    """Register a finding: it is called with the named tables, and not at all when one of them is missing. ``checks``
    names the page's checks table: when one of its checks failed, the card says that instead (:func:`failed_checks`)."""

    def register(function: Callable[..., str | None]) -> Callable[..., str | None]:
        FINDINGS[name] = (table_names, function)
        if checks is not None:
            CHECKS[name] = checks
        return function

    return register


def failed_checks(name: str | None, tables: Tables) -> str | None:
    """What the card of the page whose finding is ``name`` says when a check of its page failed, or None.

    The checks are the page's own (its table :data:`CHECKS`), so that a card never says all is well when its page
    found otherwise. A page that declares checks and wrote none has failed to check: that is said too.
    """
    if name not in CHECKS:
        return None
    checks = tables(CHECKS[name])
    if checks is None:
        return "Its checks were not written: this page's results are unchecked."
    failed = checks[~checks["passed"].astype(bool)]
    if failed.empty:
        return None
    parts = [
        f"{r['check']}: {r['value']:.3f} {r['unit']}, over the {r['limit']:g} {r['unit']} allowed"
        for _, r in failed.iterrows()
    ]
    return "Check failed. " + "; ".join(parts) + "."


@_finding("claims", "claims")
def _claims(claims: pd.DataFrame) -> str:
    parts = [f"{n} {verdict}" for verdict, n in claims["verdict"].value_counts().items()]
    return f"Of the paper's {len(claims)} checked claims: {', '.join(parts)} (ledger below)."


@_finding("data", "table3", "prediction_intervals")
def _data(t3: pd.DataFrame, intervals: pd.DataFrame) -> str:
    column, unit = _pressure(intervals)
    return f"{t3['angle'].nunique()} link angles, calibrated over {_range(intervals[column])} {unit}."


@_finding("regression", "table3")
def _regression(t3: pd.DataFrame) -> str | None:
    if not {"M1", "M2"} <= set(t3["model"]):
        return None
    m1, m2 = (t3[t3["model"] == m].set_index("angle") for m in ("M1", "M2"))
    ratio = m1["S"] / m2["S"]
    return (
        f"M2: adjusted R² {m2['adj_r2'].min():.3f} or more, S {m2['S'].min():.2f}-{m2['S'].max():.2f} deg; "
        f"M1's S is {ratio.min():.2f}-{ratio.max():.2f} times M2's."
    )


@_finding("kinematics", "shapes")
def _kinematics(shapes: pd.DataFrame) -> str:
    top = shapes[shapes["pressure_bar"] == shapes["pressure_bar"].max()]
    tip = top[top["joint"] == top["joint"].max()].iloc[0]
    where = f"({tip['x_mm']:.1f}, {tip['y_mm']:.1f}) mm"
    column, unit = _pressure(shapes)
    return f"At {tip[column]:g} {unit} the tip reaches {where} at φ = {tip['phi_deg']:.1f}°."


@_finding("validation", "validation_summary")
def _validation(summary: pd.DataFrame) -> str:
    worst = summary.loc[(summary["MAE_x"] + summary["MAE_y"]).idxmax()]
    largest = summary[["MAE_x", "MAE_y"]].to_numpy().max()
    column, unit = _pressure(summary)
    return (
        f"Mean absolute marker error at most {largest:.2f} mm over {len(summary)} pressures "
        f"(largest at {worst[column]:g} {unit})."
    )


@_finding("uncertainty", "shape_coverage")
def _uncertainty(coverage: pd.DataFrame) -> str | None:
    held = coverage[(coverage["evaluation"] == "leave-one-pressure-out") & (coverage["nominal"] == 0.95)]
    rows = {r["method"]: r for _, r in held.iterrows()}
    if not {"calibrated", "angle_fit"} <= set(rows):
        return None
    cal, fit = rows["calibrated"], rows["angle_fit"]
    return (
        f"Leave-one-pressure-out, the calibrated 95% regions hold {cal['covered']} of {cal['n']} markers; "
        f"the angle fits alone hold {fit['covered']}."
    )


@_finding("baselines", "baselines")
def _baselines(baselines: pd.DataFrame) -> str:
    from dak.baselines import MODEL_LABELS

    mean = baselines.groupby("model")["mean_euclid_mm"].mean().sort_values()
    best, worst = mean.index[0], mean.index[-1]
    named = {model: MODEL_LABELS.get(model, model) for model in (best, worst)}
    return f"Mean marker error from {mean[best]:.2f} mm ({named[best]}) to {mean[worst]:.2f} mm ({named[worst]})."


@_finding("gripper", "gripper_opening")
def _gripper(opening: pd.DataFrame) -> str:
    gap = opening["tip_gap_mm"]
    column, unit = _pressure(opening)
    return f"The fingertip gap closes from {gap.max():.1f} to {gap.min():.1f} mm over {_range(opening[column])} {unit}."


@_finding("explorer", "gripper_opening")
def _explorer(opening: pd.DataFrame) -> str:
    column, unit = _pressure(opening)
    shown = f"{_range(opening[column])} {unit}"
    live = f"{_range(opening['pressure_bar'])} bar"  # the live slider reads bar, whatever the data's unit
    where = shown if unit == "bar" else f"{shown} ({live} on the slider, which reads bar)"
    return f"A static view here, and a live slider over {where} when the notebook runs in JupyterLab."


@_finding("images", "image_accuracy", checks="image_checks")
def _images(accuracy: pd.DataFrame) -> str:
    photographs = accuracy["pressure_bar"].nunique()
    scales = accuracy["scale"].nunique() if "scale" in accuracy else 1
    methods = f", each with {scales} ways of fixing the scale" if scales > 1 else ""
    worst = accuracy["max_error_mm"].max()
    return f"Markers measured in {photographs} synthetic photographs{methods}, within {worst:.3f} mm of the truth."


@_finding("photographs", "photo_accuracy")
def _photographs(accuracy: pd.DataFrame) -> str:
    whole = accuracy[(accuracy["bead"] == "whole") & (accuracy["centres"] == "detected")]
    references = ", ".join(sorted(whole["reference"].unique()))
    worst = whole["max_error_mm"].max()
    # the photographs show the README example's actuator whatever the report's data: the card says so, as the page does
    return (
        f"The example actuator (synthetic, not this report's): beads on phone photographs, camera out of square, "
        f"measured within {worst:.3f} mm with a {references} reference."
    )


@_finding("sweeps", "hysteresis", "sweep_source")
def _sweeps(hysteresis: pd.DataFrame, source: pd.DataFrame) -> str:
    tip = hysteresis.set_index("quantity").loc["tip"]
    angles = hysteresis[hysteresis["unit"] == "deg"]
    widest = angles.loc[angles["max_gap"].abs().idxmax()]
    # a report on angles without a branch column shows the example sweep: the card says so, so that a user's
    # index does not read the example's numbers as the user's actuator's
    whose = "Your sweep" if source["sweep"].iloc[0] == "yours" else "The example sweep (synthetic, not this actuator)"
    return (
        f"{whose}, two branches: on the way down the tips are up to {tip.max_gap:.2f} mm from the way up's, at "
        f"{tip.at_pressure_bar:.2f} bar; {widest.quantity} differs by up to {widest.max_gap:.2f} deg."
    )


def declared_finding(nb: Any) -> str | None:
    """The finding a notebook declares in its metadata (``nb.metadata["dak"]["finding"]``), or None."""
    return (nb.get("metadata", {}).get("dak") or {}).get("finding")


def finding(name: str | None, tables: Tables) -> str | None:
    """The one-line finding ``name`` (as a notebook declares it, :func:`declared_finding`) from the report's ``tables``.

    None when the name is None or unknown, when a table it reads was not written, or when the tables
    do not hold what it describes.
    """
    if name not in FINDINGS:
        return None
    names, function = FINDINGS[name]
    frames = [tables(t) for t in names]
    return None if any(f is None for f in frames) else function(*frames)
