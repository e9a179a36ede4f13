"""Fitting a model from files or in-memory files: what ``dak fit`` and the web app's page 2 do."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from dak.core._files import FileLike, as_file, file_sha256, writable_folder
from dak.core.exceptions import DataError, UsageError
from dak.core.geometry import Geometry
from dak.core.model import DAKModel

#: the highest polynomial order ``--order`` accepts
MAX_ORDER = 6
#: how ``--order auto`` chooses, as the model file records it
AUTO_ORDER = "auto (nested F-tests, orders 1-3, alpha 0.05)"


@dataclass(frozen=True)
class Fitted:
    """What :func:`fit_files` read and fitted."""

    model: DAKModel
    source: dict[str, Any]
    angles: pd.DataFrame
    geometry: Geometry
    warnings: tuple[str, ...] = ()  # likely-wrong inputs that still fit: one line each, naming the file


def parse_order(order: str | int) -> int | None:
    """``--order``: a whole number 1-6, or ``"auto"`` (``None``: chosen by nested F-tests).

    Raises
    ------
    UsageError
        For anything else, naming the option.
    """
    if order == "auto":
        return None
    try:
        k = int(order)
    except ValueError:
        raise UsageError(f"--order must be a whole number or 'auto', not {order!r}") from None
    if not 1 <= k <= MAX_ORDER:
        why = " (order 0 is a constant angle, not a model of bending)" if k == 0 else ""
        raise UsageError(f"--order must be between 1 and {MAX_ORDER}, not {k}{why}")
    return k


def fit_files(angles_path: FileLike, geometry_path: FileLike, order: str | int = "2") -> Fitted:
    """Load and check both files, fit, and describe the source: ``dak fit`` before it writes.

    Parameters
    ----------
    angles_path, geometry_path
        The angles CSV (long or wide form) and the geometry JSON: paths, or
        :class:`~dak.core.NamedBytes` for files held in memory (the app's uploads), which
        are read, checked and named in errors exactly as files on disk.
    order
        A whole number 1-6 (the order of every angle) or ``"auto"`` (nested F-tests, orders 1-3).

    Angles with a ``branch`` column (a video sweep's, from ``dak measure``) are fitted branch by branch
    (:func:`dak.stats.hysteresis.fit_branches`): the model keeps both, the inflation's as its default.

    Returns
    -------
    Fitted
        The fitted model, the ``source`` record of its model file (file names, SHA-256 of both
        files, pressure unit, number of observations, how the order was chosen), and the angles
        and geometry read. The app's download is therefore ``dak fit``'s file byte for byte.

    Raises
    ------
    DataError
        For a malformed file (naming the file, row and column).
    UsageError
        For an order that is neither a whole number 1-6 nor ``"auto"``.
    """
    from dak.io.inputs import angles_for_geometry, load_geometry
    from dak.stats.fitting import AUTO, fit

    k = parse_order(order)
    angles_path, geometry_path = as_file(angles_path), as_file(geometry_path)
    geometry = load_geometry(geometry_path)
    angles = angles_for_geometry(angles_path, geometry, geometry_path)
    selection = AUTO_ORDER if k is None else str(k)
    extra: dict[str, Any] = {}
    try:
        model = fit(angles, geometry, AUTO if k is None else k)  # dak.fit: the same function, the same model
    except DataError as exc:  # a sweep with no row on a branch, say: named with the file
        raise DataError(exc.reason, angles_path) from None
    if "branch" in angles.columns:
        from dak.stats.trials import MIN_TRIALS, MIXED_ORDER, n_trials

        trials = n_trials(angles)
        if k is None and trials >= MIN_TRIALS:
            selection = MIXED_ORDER
        extra = {
            "branches": list(model.branches),
            "hold_rows_left_out": int((angles["branch"] == "hold").sum()),
            "n_trials": trials,
        }
    source = {
        "angles_file": angles_path.name,
        "angles_sha256": file_sha256(angles_path),
        "angles_pressure_unit": angles.attrs["pressure_unit"],
        "geometry_file": geometry_path.name,
        "geometry_sha256": file_sha256(geometry_path),
        "n_observations": int(len(angles)),
        "order_selection": selection,
        **extra,
    }
    from dak.stats.checks import relative_angles_hint, repeated_rows_hint

    hints = [h for h in (relative_angles_hint(angles), repeated_rows_hint(angles)) if h]
    return Fitted(model, source, angles, geometry, tuple(f"{Path(angles_path).name}: {h}" for h in hints))


def fit_to_file(angles_path: FileLike, geometry_path: FileLike, order: str | int, output: Path) -> Fitted:
    """``dak fit``: :func:`fit_files`, then the model file written atomically (its folder checked first)."""
    from dak.core.modelfile import save_model

    writable_folder(output)  # before any work: a missing folder is a bad argument, said at once
    fitted = fit_files(angles_path, geometry_path, order)
    save_model(fitted.model, output, fitted.source)
    return fitted
