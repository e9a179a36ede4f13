"""Every folder of the project, derived once from this file's location, and the one headless switch.

Notebooks and modules import these names instead of writing relative paths,
so nothing depends on the current working directory (cookiecutter-data-science's
``config.py``).
"""

from __future__ import annotations

import os
from pathlib import Path

ROOT: Path = Path(__file__).resolve().parent.parent.parent
DATA_DIR: Path = ROOT / "data"
PAPER_REPORTED_DIR: Path = DATA_DIR / "paper_reported"
CHECKSUMS: Path = DATA_DIR / "SHA256SUMS"
NOTEBOOKS_DIR: Path = ROOT / "notebooks"
REPORTS_DIR: Path = ROOT / "reports"

ANGLES_CSV: Path = DATA_DIR / "table2_angles.csv"
GEOMETRY_JSON: Path = DATA_DIR / "geometry.json"
VALIDATION_CSV: Path = DATA_DIR / "validation_markers.csv"

#: set to "1" by ``make report`` / ``dak report`` for the kernels they start: no live widgets then
HEADLESS_ENV = "DAK_HEADLESS"


def is_headless() -> bool:
    """True when the notebook runs inside ``make report`` / ``dak report`` (no live widgets then)."""
    return os.environ.get(HEADLESS_ENV, "") == "1"
