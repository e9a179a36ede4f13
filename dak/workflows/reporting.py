"""Building a report on any data: what ``dak report`` and ``make report`` do."""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

from dak.core._files import FileLike
from dak.core.exceptions import ReportError, UsageError


def report_files(
    angles_path: FileLike | None = None,
    geometry_path: FileLike | None = None,
    validation_path: FileLike | None = None,
    out_dir: Path | None = None,
    jobs: int = 1,
    log: Callable[[str], None] = print,
    gripper_base_gap_mm: float | None = None,
    model_path: FileLike | None = None,
) -> list[Path]:
    """Check the three inputs, then run the notebook sequence on them into ``out_dir`` (``reports/`` by default).

    ``gripper_base_gap_mm`` mounts notebook 07's two fingers that far apart; without it, 100 mm, or the smallest
    gap (in 5 mm steps) at which the fingers do not meet, and no gripper when none works (the page says which).
    ``model_path``, a model ``dak fit`` wrote on these angles (its orders, ``--order auto``'s or the user's, and
    its branches), is the model the report uses in place of M2; the M1-M2 comparison of notebooks 02 and 05 stays.

    The inputs are checked first, with the paths as given, so that an error names the file as the
    user typed it; nothing is made before. A folder this call creates is removed again if the build
    stops for anything but a failed notebook (:class:`~dak.core.exceptions.ReportError`: every report
    was written, the failed one as far as it ran, and they are kept for reading).

    Returns
    -------
    list of Path
        The notebooks' HTML files, in pipeline order (:func:`build`).

    Raises
    ------
    UsageError
        Outside a checkout of the repository (the notebooks are not in a wheel), or for ``jobs < 1``.
    DataError
        For the first problem in an input file.
    ReportError
        After everything was written, when a notebook failed.
    """
    from dak.io.config import REPORTS_DIR, missing_checkout
    from dak.workflows.inputs import load_inputs

    if missing := missing_checkout("dak report"):
        raise UsageError(missing)
    if jobs < 1:
        raise UsageError(f"--jobs must be at least 1, not {jobs}")
    if gripper_base_gap_mm is not None and not (math.isfinite(gripper_base_gap_mm) and gripper_base_gap_mm > 0):
        raise UsageError(f"--gripper-base-gap-mm must be a positive number of mm, not {gripper_base_gap_mm:g}")
    inputs = load_inputs(angles_path, geometry_path, validation_path)  # named as typed, checked once
    if model_path is not None:
        from dak.workflows.inputs import load_report_model

        load_report_model(model_path, inputs, angles_path)
    from dak.stats.checks import angle_hints

    if angles_path is not None:
        for hint in angle_hints(inputs.angles):  # the lines dak fit prints (the report's M2: order 2)
            log(f"dak report: warning: {Path(angles_path).name}: {hint}")
    params = {
        key: str(Path(value).resolve())
        for key, value in (
            ("angles_path", angles_path),
            ("geometry_path", geometry_path),
            ("validation_path", validation_path),
            ("model_path", model_path),
        )
        if value is not None
    }
    if gripper_base_gap_mm is not None:
        params["gripper_base_gap_mm"] = float(gripper_base_gap_mm)
    out = Path(out_dir if out_dir is not None else REPORTS_DIR).resolve()
    created = not out.exists()
    try:
        return _build(inputs, out, params, None, log, jobs)
    except ReportError:
        raise
    except BaseException:
        if created and out.exists():
            shutil.rmtree(out)  # nothing half-written is left behind
        raise


def build(
    out_dir: Path | None = None,
    parameters: dict[str, Any] | None = None,
    notebooks: list[Path] | None = None,
    log: Callable[[str], None] = print,
    jobs: int = 1,
) -> list[Path]:
    """Check the inputs named in ``parameters``, then build the report (:func:`dak.report.builder.build_report`).

    Every input is checked before any folder is made or kernel started, so bad input fails fast and
    leaves nothing. On the paper's own files (recognised by their checksums) the report keeps the
    readings that quote the paper; on other data the gallery is titled with the geometry's ``name``
    (or its file's).

    Parameters
    ----------
    out_dir
        Report folder (``reports/`` by default); the notebooks receive it as ``reports_dir``.
    parameters
        ``angles_path``, ``geometry_path``, ``validation_path`` (absolute: the kernels run in ``notebooks/``).
    notebooks, log, jobs
        As :func:`dak.report.builder.build_report`.
    """
    from dak.io.config import REPORTS_DIR
    from dak.workflows.inputs import load_inputs

    params = dict(parameters or {})
    inputs = load_inputs(params.get("angles_path"), params.get("geometry_path"), params.get("validation_path"))
    return _build(inputs, Path(out_dir if out_dir is not None else REPORTS_DIR), params, notebooks, log, jobs)


def _build(inputs: Any, out: Path, params: dict[str, Any], notebooks, log, jobs: int) -> list[Path]:
    """The build of checked inputs: the paper's readings kept on its own data, the gallery titled on other data."""
    from dak.report.builder import build_report

    actuator = inputs.geometry.name or Path(params.get("geometry_path", "")).stem
    return build_report(out, params, notebooks, log, jobs, paper=inputs.is_paper_data, actuator=actuator)
