"""Writing outputs: the report folders, tables and text, each written atomically and reproducibly, and the shape table."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from dak.core._files import atomic_write
from dak.core.model import DAKModel
from dak.io.config import REPORTS_DIR

if TYPE_CHECKING:
    import pandas as pd


#: inside a report's ``html/``: the renderings without code, and the gallery's thumbnails
SUPPLEMENT_DIR = "supplement"
THUMBS_DIR = "thumbs"


def make_report_dirs(reports_dir: str | Path | None = None) -> dict[str, Path]:
    """Make the ``tables``, ``figures`` and ``html`` folders of a report (where missing), and return them.

    Parameters
    ----------
    reports_dir
        Root of the report; when ``None``, ``dak.io.config.REPORTS_DIR``: the checkout's ``reports/``, or in
        an installed package the ``reports/`` of the current folder, as ``dak report`` writes without ``--out``.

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


def write_table(frame: pd.DataFrame, name: str, reports_dir: str | Path | None = None) -> Path:
    """Write ``frame`` to ``<reports_dir>/tables/<name>.csv`` and return the path.

    Floats are written at the precision of their quantity (:mod:`dak.io.precision`), no index,
    Unix line endings; the file appears only once it is complete.
    """
    return write_csv(frame, make_report_dirs(reports_dir)["tables"] / f"{name}.csv")


def csv_text(frame: pd.DataFrame) -> str:
    """``frame`` as the CSV text every writer of dak writes: no index, Unix line endings, each float column at its
    quantity's precision (:func:`dak.io.precision.written_precision`)."""
    from dak.io.precision import written_precision

    return written_precision(frame).to_csv(index=False, lineterminator="\n")


def write_csv(frame: pd.DataFrame, path: str | Path) -> Path:
    """Write ``frame`` as CSV to ``path`` (:func:`csv_text`), atomically."""
    with atomic_write(path) as stream:
        stream.write(csv_text(frame))
    return Path(path)


def write_text(destination: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``destination``, creating its folder; the file appears only once complete."""
    destination = Path(destination)
    destination.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(destination) as stream:
        stream.write(text)
    return destination


def shape_table(model: DAKModel, pressure_bar: ArrayLike, extrapolate: bool = False) -> pd.DataFrame:
    """The joints and angles of a model at each pressure, one row per joint (what ``dak shape`` prints).

    Parameters
    ----------
    model
        A fitted or loaded :class:`~dak.core.model.DAKModel`.
    pressure_bar
        Pressures in bar, in the order wanted.
    extrapolate
        Allow pressures outside the calibrated range (with an :class:`~dak.core.exceptions.ExtrapolationWarning`).

    Returns
    -------
    pandas.DataFrame
        ``pressure_bar, joint, x_mm, y_mm, phi_deg, q_deg``: joint 0 is A0 (Eq. 6), which has no link
        angle (NaN); joint i carries link i's absolute angle phi_i and relative angle q_i (Eq. 7).
    """
    import pandas as pd

    pressures = np.asarray(pressure_bar, dtype=float).ravel()
    phi = model.angles(pressures, extrapolate=extrapolate)
    joints = model.shape(pressures, extrapolate=extrapolate)
    q = model.relative_angles(pressures, extrapolate=extrapolate)
    n = model.n_chambers + 1
    no_angle = np.full((len(pressures), 1), np.nan)
    return pd.DataFrame(
        {
            "pressure_bar": np.repeat(pressures, n),
            "joint": np.tile(np.arange(n), len(pressures)),
            "x_mm": joints[..., 0].ravel(),
            "y_mm": joints[..., 1].ravel(),
            "phi_deg": np.hstack([no_angle, phi]).ravel(),
            "q_deg": np.hstack([no_angle, q]).ravel(),
        }
    )


def write_pictures(folder: Path | None, pictures: list[tuple[str, bytes]]) -> None:
    """Write each ``(file name, bytes)`` into ``folder`` (made if missing), each file atomically; nothing for ``None``."""
    if folder is None:
        return
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in pictures:
        with atomic_write(folder / name, "wb") as stream:
            stream.write(data)
