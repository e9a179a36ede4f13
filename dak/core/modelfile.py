"""Saving and loading a fitted model as versioned, self-describing JSON.

Loading needs only the standard library and numpy (no pandas, statsmodels or
matplotlib), so a model can run inside a robot's control loop. JSON floats are
written with ``repr`` and read back exactly, so a loaded model gives the same
shapes as the fitted one to the last bit. Never pickle.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from dak import __version__
from dak.core._files import atomic_write, is_json_number, read_json
from dak.core.exceptions import DataError
from dak.core.geometry import geometry_from_dict
from dak.core.model import DAKModel

SCHEMA = "dak-model"
SCHEMA_VERSION = 2
#: the versions this dak reads: 1 (one curve per angle) and 2 (which may add a deflation branch)
READABLE_VERSIONS = (1, 2)
#: the units of every number in a model file; a file that says otherwise is refused, never reinterpreted
UNITS = {"pressure": "bar", "angle": "deg", "length": "mm"}


def _angle_entries(model: DAKModel) -> list[dict[str, Any]]:
    """The ``angles`` list of one curve set: each angle's name, order, coefficients and statistics."""
    angles = []
    for j in range(model.n_chambers):
        order = model.orders[j]
        entry: dict[str, Any] = {
            "name": f"phi{j + 1}",
            "order": order,
            "coefficients": [float(v) for v in model.coefficient_array[j, : order + 1]],
        }
        if model.statistics is not None:
            entry["statistics"] = {
                k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in model.statistics[j].items()
            }
        angles.append(entry)
    return angles


def model_to_dict(model: DAKModel, source: dict[str, Any] | None = None) -> dict[str, Any]:
    """The JSON document of a model (schema ``dak-model``, version 2).

    The top-level ``angles`` and ``pressure_range_bar`` are the curves used when no branch is asked for.
    A model with two branches names them ``default_branch`` (the inflation's) and keeps every other
    branch in ``branches``, each with its own range and angles.
    """
    doc: dict[str, Any] = {
        "schema": SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "created_by": f"dak {__version__}",
        "description": "DAK model: phi_j(P) = sum_k coefficients[k] * P**k (deg, bar); joints by Eq. 6 with link j at phi_j",
        "units": dict(UNITS),
        "pressure_range_bar": list(model.pressure_range_bar),
        "geometry": model.geometry.to_dict(),
        "angles": _angle_entries(model),
    }
    if model.branches:
        doc["default_branch"] = model.branch
        doc["branches_note"] = (
            f"the top-level angles are the {model.branch} branch, used when no branch is asked for; "
            "branches holds the others (hysteresis: each branch fitted on its own frames)"
        )
        doc["branches"] = [
            {
                "name": name,
                "pressure_range_bar": list(model.branch_model(name).pressure_range_bar),
                "angles": _angle_entries(model.branch_model(name)),
            }
            for name in model.branches
            if name != model.branch
        ]
    doc["source"] = source or {}
    return doc


def model_json(model: DAKModel, source: dict[str, Any] | None = None) -> str:
    """The text of the model file :func:`save_model` writes (``dak fit``'s output, byte for byte)."""
    return json.dumps(model_to_dict(model, source), indent=2, allow_nan=False) + "\n"


def save_model(model: DAKModel, path: str | Path, source: dict[str, Any] | None = None) -> Path:
    """Write a model to ``path`` atomically (temporary file, then rename).

    Parameters
    ----------
    source
        Provenance, e.g. ``{"angles_file": ..., "angles_sha256": ...}``.
    """
    path = Path(path)
    text = model_json(model, source)
    with atomic_write(path) as stream:
        stream.write(text)
    return path


def _curves(doc: dict, geometry, source, where: str = "") -> tuple[np.ndarray, tuple[float, float], list, Any]:
    """One curve set of a model document: coefficients, range, orders and statistics (``where`` prefixes errors)."""
    bounds = doc["pressure_range_bar"]
    if not isinstance(bounds, list) or len(bounds) != 2 or not all(is_json_number(v) for v in bounds):
        raise DataError(f"{where}'pressure_range_bar' must be two numbers [low, high], not {bounds!r}", source)
    low, high = (float(v) for v in bounds)
    if not (math.isfinite(low) and math.isfinite(high)) or low > high:
        raise DataError(
            f"{where}'pressure_range_bar' [{low:g}, {high:g}] is not a finite range from low to high", source
        )
    entries = doc["angles"]
    if not isinstance(entries, list) or not entries:
        raise DataError(f"{where}'angles' must be a non-empty list, one entry per angle", source)
    orders = []
    for j, entry in enumerate(entries):
        order = entry["order"]
        if isinstance(order, bool) or not isinstance(order, int) or order < 1:
            raise DataError(f"{where}angle {j + 1}: 'order' is {order!r}, not a whole number of at least 1", source)
        orders.append(order)
    coef = np.zeros((len(entries), max(orders) + 1))
    for j, entry in enumerate(entries):
        raw = entry["coefficients"]
        if not isinstance(raw, list):
            raise DataError(f"{where}angle {j + 1}: 'coefficients' must be a list of numbers, not {raw!r}", source)
        for k, v in enumerate(raw):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise DataError(f"{where}angle {j + 1}: coefficient b{k} is {v!r}, not a number", source)
        values = [float(v) for v in raw]
        bad = [k for k, v in enumerate(values) if not math.isfinite(v)]
        if bad:
            raise DataError(
                f"{where}angle {j + 1}: coefficient b{bad[0]} is {values[bad[0]]!r}, not a finite number", source
            )
        if len(values) != orders[j] + 1:
            raise DataError(
                f"{where}angle {j + 1}: {len(values)} coefficients for order {orders[j]}, which has "
                f"{orders[j] + 1} (b0..b{orders[j]})",
                source,
            )
        coef[j, : len(values)] = values
    statistics = [e["statistics"] for e in entries] if all("statistics" in e for e in entries) else None
    if len(entries) != geometry.n_chambers:
        raise DataError(f"{where}{len(entries)} angles but {geometry.n_chambers} links in the geometry", source)
    return coef, (low, high), orders, statistics


def model_from_dict(doc: Any, source: str | Path | None = None) -> DAKModel:
    """Validate a model document (schema version 1 or 2) and build the :class:`DAKModel`."""
    if not isinstance(doc, dict) or doc.get("schema") != SCHEMA:
        raise DataError(f'not a dak model file (expected "schema": "{SCHEMA}")', source)
    version = doc.get("schema_version")
    if version not in READABLE_VERSIONS:
        raise DataError(
            f"unknown model schema version {version!r} (this dak reads versions "
            f"{', '.join(str(v) for v in READABLE_VERSIONS)})",
            source,
        )
    units = doc.get("units", UNITS)
    if not isinstance(units, dict):
        raise DataError(f"'units' must be {json.dumps(UNITS)}", source)
    for key in sorted(set(units) | set(UNITS)):
        if units.get(key) != UNITS.get(key):
            raise DataError(
                f"'units' '{key}' is {units.get(key)!r}, not {UNITS.get(key)!r}: a model file is always in "
                "bar, deg and mm (the unit the data came in is recorded in source.angles_pressure_unit)",
                source,
            )
    try:
        geometry = geometry_from_dict(doc["geometry"], source)
        coef, bounds, orders, statistics = _curves(doc, geometry, source)
        default = doc.get("default_branch") if version >= 2 else None
        others = doc.get("branches", []) if version >= 2 else []
        if default is None:
            if others:
                raise DataError("'branches' given without a 'default_branch'", source)
            return DAKModel(coef, geometry, bounds, orders, statistics)
        if not isinstance(default, str) or not isinstance(others, list):
            raise DataError("'default_branch' must be a name and 'branches' a list", source)
        models = {default: DAKModel(coef, geometry, bounds, orders, statistics)}
        for i, entry in enumerate(others, start=1):
            name = entry["name"]
            if not isinstance(name, str) or name in models:
                raise DataError(f"branch {i}: 'name' {name!r} is not a new branch name", source)
            c, b, o, st = _curves(entry, geometry, source, f"branch {name!r}: ")
            models[name] = DAKModel(c, geometry, b, o, st)
        return DAKModel.with_branches(models, default)
    except DataError:
        raise
    except (KeyError, TypeError, ValueError) as exc:  # a UsageError of DAKModel too: the file's content is wrong
        raise DataError(f"malformed model file ({type(exc).__name__}: {exc})", source) from None


def load_model(path: str | Path) -> DAKModel:
    """Load a model saved by :func:`save_model` (numpy only).

    Raises
    ------
    DataError
        On a missing or malformed file, or an unknown schema version.
    """
    path = Path(path)
    return model_from_dict(read_json(path, "model"), path)
