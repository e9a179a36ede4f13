"""Comparing generated files with their committed twins by what they mean, not by their bytes.

Across machines the last digits of a computed float differ (OpenBLAS picks its kernels by CPU, numpy its SIMD
paths), so a test that regenerates an example and compares bytes tests the CPU. These helpers compare:

- pictures (JPEG, PNG) by their decoded pixels, within one grey level;
- tables (CSV) numerically, within :data:`dak.report.record.COMPUTED` (1e-6 mm or deg, 1e-6 relative), text and
  integers exactly;
- JSON numerically (1e-9 absolute and relative), everything else in it exactly;
- any other file by its bytes.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd

from dak.report.record import COMPUTED, table_differences

PICTURES = (".jpg", ".jpeg", ".png")


def picture_difference(a: Path, b: Path) -> int:
    """The largest difference (grey levels) between two pictures' decoded pixels."""
    from PIL import Image

    with Image.open(a) as x, Image.open(b) as y:
        u, v = np.asarray(x).astype(int), np.asarray(y).astype(int)
    assert u.shape == v.shape, (a.name, u.shape, v.shape)
    return int(np.abs(u - v).max()) if u.size else 0


def json_differences(a, b, where: str = "") -> list[str]:
    """Where two JSON documents differ: numbers beyond 1e-9 (absolute and relative), anything else at all."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            return [f"{where}: keys {sorted(a)} != {sorted(b)}"]
        return [line for key in a for line in json_differences(a[key], b[key], f"{where}/{key}")]
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{where}: {len(a)} items != {len(b)}"]
        return [line for i, (x, y) in enumerate(zip(a, b)) for line in json_differences(x, y, f"{where}[{i}]")]
    numbers = (int, float)
    if isinstance(a, numbers) and isinstance(b, numbers) and not isinstance(a, bool) and not isinstance(b, bool):
        return [] if math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9) else [f"{where}: {a!r} != {b!r}"]
    return [] if a == b else [f"{where}: {a!r} != {b!r}"]


def assert_same_files(fresh: Path, committed: Path, names: Iterable[str] | None = None) -> None:
    """Each file of ``fresh`` (or each of ``names``) is its twin in ``committed`` by what it means."""
    names = sorted(p.name for p in Path(fresh).iterdir() if p.is_file()) if names is None else list(names)
    assert names, f"nothing to compare in {fresh}"
    for name in names:
        a, b = Path(fresh) / name, Path(committed) / name
        suffix = a.suffix.lower()
        if suffix in PICTURES:
            assert picture_difference(a, b) <= 1, name
        elif suffix == ".csv":
            differences = table_differences(pd.read_csv(a), pd.read_csv(b), a.stem, COMPUTED)
            assert differences == [], f"{name}: {differences}"
        elif suffix == ".json":
            differences = json_differences(json.loads(a.read_text()), json.loads(b.read_text()))
            assert differences == [], f"{name}: {differences}"
        else:
            assert a.read_bytes() == b.read_bytes(), name
