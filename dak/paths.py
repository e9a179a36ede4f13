"""Every folder of the project, derived once from this file's location.

Notebooks and modules import these names instead of writing relative paths,
so nothing depends on the current working directory.
"""

from __future__ import annotations

from pathlib import Path

ROOT: Path = Path(__file__).resolve().parent.parent
DATA_DIR: Path = ROOT / "data"
PAPER_REPORTED_DIR: Path = DATA_DIR / "paper_reported"
NOTEBOOKS_DIR: Path = ROOT / "notebooks"
REPORTS_DIR: Path = ROOT / "reports"

ANGLES_CSV: Path = DATA_DIR / "table2_angles.csv"
GEOMETRY_JSON: Path = DATA_DIR / "geometry.json"
VALIDATION_CSV: Path = DATA_DIR / "validation_markers.csv"


def output_dirs(reports_dir: str | Path | None = None) -> dict[str, Path]:
    """Return (and create) the ``tables``, ``figures`` and ``html`` folders of a report.

    Parameters
    ----------
    reports_dir
        Root of the report; the project's ``reports/`` when ``None``.

    Returns
    -------
    dict
        ``{"root": ..., "tables": ..., "figures": ..., "html": ...}``.
    """
    root = Path(reports_dir) if reports_dir is not None else REPORTS_DIR
    dirs = {"root": root}
    for name in ("tables", "figures", "html"):
        dirs[name] = root / name
        dirs[name].mkdir(parents=True, exist_ok=True)
    return dirs
