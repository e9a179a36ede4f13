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

    @property
    def model_text(self) -> str:
        """The model file ``dak fit -o MODEL.json`` writes for these inputs (:func:`dak.core.modelfile.model_json`)."""
        from dak.core.modelfile import model_json

        return model_json(self.model, self.source)

    def coefficient_tables(self) -> dict[str | None, pd.DataFrame]:
        """Table 3 of the model (:func:`dak.stats.regression.coefficient_table`): one for each branch of a
        model with branches (keyed by the branch), else one keyed by ``None``."""
        from dak.stats.regression import coefficient_table

        if not self.model.branches:
            return {None: coefficient_table({"your finger": self.model})}
        return {b: coefficient_table({"your finger": self.model.branch_model(b)}) for b in self.model.branches}

    def gaps(self) -> pd.DataFrame | None:
        """The gap between a sweep's two branches at each pressure (:func:`dak.stats.hysteresis.gap_curves`), or
        ``None`` for a model without two branches."""
        from dak.stats.hysteresis import gap_curves

        return gap_curves(self.angles, self.model) if len(self.model.branches) == 2 else None

    def fitted_angles(self) -> pd.DataFrame:
        """The angles the model's curves were fitted on: the default branch's rows for a model with one branch."""
        if len(self.model.branches) == 1:
            return self.angles[self.angles["branch"] == self.model.branch]
        return self.angles


@dataclass(frozen=True)
class Checked:
    """A model checked against measured marker positions (what ``dak report --validation`` does in notebook 04)."""

    validation: pd.DataFrame  # the markers read (Tables 4-7's form)
    #: one row per marker: measured, predicted, error (:func:`dak.stats.metrics.validation_table`); None with branches
    table: pd.DataFrame | None
    summary: pd.DataFrame | None  # the errors per joint (:func:`dak.stats.metrics.validation_summary`)
    calibrated: DAKModel | None  # the model with its shape regions calibrated on the markers; None with branches


def check_markers(model: DAKModel, markers_path: FileLike) -> Checked:
    """Read measured markers (``markers.csv``, a path or :class:`~dak.core.NamedBytes`) and check ``model`` on them.

    A model without branches is compared with them and calibrated on them
    (:func:`dak.stats.calibration.with_shape_error`), so that its shape regions cover the markers, as in notebook
    08. A model with branches is not: which branch a photograph was on is not in a markers file, so
    only ``validation`` is given (the rest is ``None``).

    Raises
    ------
    DataError
        For a malformed markers file, naming it (and the row and column).
    """
    from dak.io.inputs import load_validation
    from dak.stats.calibration import with_shape_error
    from dak.stats.metrics import validation_summary, validation_table

    validation = load_validation(as_file(markers_path), n_chambers=model.n_chambers)
    if model.branches:
        return Checked(validation, None, None, None)
    table = validation_table(model, validation)
    return Checked(validation, table, validation_summary(table), with_shape_error(model, validation))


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

    Angles with a ``branch`` column (a video sweep's, from ``dak measure``) are fitted branch by branch
    (:func:`dak.stats.hysteresis.fit_branches`): the model keeps both, the inflation's as its default.

    Parameters
    ----------
    angles_path, geometry_path
        The angles CSV (long or wide form) and the geometry JSON: paths, or
        :class:`~dak.core.NamedBytes` for files held in memory (the app's uploads), which
        are read, checked and named in errors exactly as files on disk.
    order
        A whole number 1-6 (the order of every angle) or ``"auto"`` (nested F-tests, orders 1-3).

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
    from dak.stats.checks import angle_hints

    orders = None if model.branches else {j + 1: int(k) for j, k in enumerate(model.orders)}
    hints = angle_hints(angles, orders)
    return Fitted(model, source, angles, geometry, tuple(f"{Path(angles_path).name}: {h}" for h in hints))


def fit_to_file(angles_path: FileLike, geometry_path: FileLike, order: str | int, output: Path) -> Fitted:
    """``dak fit``: :func:`fit_files`, then the model file written atomically (its folder checked first)."""
    from dak.core.modelfile import save_model

    writable_folder(output)  # before any work: a missing folder is a bad argument, said at once
    fitted = fit_files(angles_path, geometry_path, order)
    save_model(fitted.model, output, fitted.source)
    return fitted


def fit_summary(model: DAKModel) -> str:
    """What ``dak fit`` prints: per angle (and branch), its order, n, adjusted R² and S (deg), as statsmodels' OLS
    summary gives them (the statistics the model file keeps)."""
    parts = [(b, model.branch_model(b)) for b in model.branches] if model.branches else [(None, model)]
    lines = []
    for branch, one in parts:
        table = one.coefficients
        if branch is not None:
            lines.append(f"{branch} branch:")
        lines.append(f"{'angle':<8}{'order':>6}{'n':>6}{'adj. R2':>10}{'S (deg)':>10}")
        for row in table.itertuples():
            n = int(row.n_obs) if row.n_obs == row.n_obs else 0
            lines.append(f"{row.angle:<8}{int(row.order):>6}{n:>6}{row.adj_r2:>10.4f}{row.S:>10.3f}")
    return "\n".join(lines)
