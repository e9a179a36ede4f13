"""Writing report tables: atomically (temporary file, then rename) and byte-for-byte reproducibly."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pandas as pd

from dak.paths import output_dirs


def write_table(frame: pd.DataFrame, name: str, reports_dir: str | Path | None = None) -> Path:
    """Write ``frame`` to ``<reports_dir>/tables/<name>.csv`` and return the path.

    Floats are written with 17 significant digits (``repr`` round-trips), no index,
    Unix line endings; the file appears only once it is complete.
    """
    folder = output_dirs(reports_dir)["tables"]
    target = folder / f"{name}.csv"
    handle, tmp = tempfile.mkstemp(dir=folder, prefix=f".{name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="") as stream:
            frame.to_csv(stream, index=False, lineterminator="\n")
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target
