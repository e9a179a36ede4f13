"""Every folder of the project, derived once from this file's location, and the one headless switch.

Notebooks and modules import these names instead of writing relative paths,
so nothing depends on the current working directory (cookiecutter-data-science's
``config.py``).

In a git checkout the paper's files are read from ``data/``. An installed wheel has no checkout:
the wheel carries ``data/`` as the package ``dak._data`` (see ``pyproject.toml``), found with
:mod:`importlib.resources`, so ``dak.paper.angles()`` works wherever ``dak`` is installed. What only a
checkout has, the notebook sequence and the app's pages, is asked for by :func:`missing_checkout`.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

ROOT: Path = Path(__file__).resolve().parent.parent.parent
#: True when this ``dak`` runs from a checkout of the repository (``pip install -e .``), not from a wheel
IN_CHECKOUT: bool = (ROOT / "pyproject.toml").is_file() and (ROOT / "notebooks").is_dir() and (ROOT / "data").is_dir()
DATA_DIR: Path = ROOT / "data" if IN_CHECKOUT else Path(str(resources.files("dak") / "_data"))
PAPER_REPORTED_DIR: Path = DATA_DIR / "paper_reported"
CHECKSUMS: Path = DATA_DIR / "SHA256SUMS"
NOTEBOOKS_DIR: Path = ROOT / "notebooks"
REPORTS_DIR: Path = ROOT / "reports" if IN_CHECKOUT else Path("reports")

ANGLES_CSV: Path = DATA_DIR / "table2_angles.csv"
GEOMETRY_JSON: Path = DATA_DIR / "geometry.json"
VALIDATION_CSV: Path = DATA_DIR / "validation_markers.csv"

#: set to "1" by ``make report`` / ``dak report`` for the kernels they start: no live widgets then
HEADLESS_ENV = "DAK_HEADLESS"

CHECKOUT_HINT = "git clone the dak repository and run it there (make report, make app)"


def missing_checkout(what: str) -> str | None:
    """The one line to print when ``what`` needs the repository's notebooks and this dak has none; else None.

    ``dak report``, ``make app`` and the classroom handout run notebooks that a wheel does not carry.
    """
    if NOTEBOOKS_DIR.is_dir():
        return None
    return (
        f"{what} needs the notebooks of a checkout of the repository, which this installed dak has not: {CHECKOUT_HINT}"
    )


def is_headless() -> bool:
    """True when the notebook runs inside ``make report`` / ``dak report`` (no live widgets then)."""
    return os.environ.get(HEADLESS_ENV, "") == "1"
