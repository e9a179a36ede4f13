"""The equivalent serial mechanism's geometry (Section 3.2, Figure 4).

Needs only the standard library and numpy, so a saved model can be loaded in a
control loop without pandas.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dak.errors import DataError
from dak.paths import GEOMETRY_JSON


@dataclass(frozen=True)
class Geometry:
    """Link lengths and base point of the equivalent mechanism.

    Attributes
    ----------
    base_mm
        Coordinates ``(x, y)`` of the base joint A0 in mm.
    lengths_mm
        Link lengths ``l1 .. lN`` in mm, one per chamber.
    name
        Free text.
    extra
        Any further keys of the geometry file (kept, never interpreted).
    """

    base_mm: tuple[float, float]
    lengths_mm: tuple[float, ...]
    name: str = ""
    extra: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def n_chambers(self) -> int:
        """Number of links (= number of pneumatic chambers)."""
        return len(self.lengths_mm)

    @property
    def total_length_mm(self) -> float:
        """``l1 + ... + lN``."""
        return float(sum(self.lengths_mm))

    def lengths_array(self) -> np.ndarray:
        """Link lengths as a float array of shape ``(N,)``."""
        return np.asarray(self.lengths_mm, dtype=float)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form read by :func:`load_geometry`."""
        out: dict[str, Any] = dict(self.extra)
        out.update(
            {"name": self.name, "base_mm": list(self.base_mm), "lengths_mm": list(self.lengths_mm)}
        )
        return out


def geometry_from_dict(raw: Any, source: str | Path | None = None) -> Geometry:
    """Validate a geometry mapping (``base_mm``, ``lengths_mm``) and build a :class:`Geometry`.

    Raises
    ------
    DataError
        If a key is missing, a value is not a finite number, or a length is not positive.
    """
    if not isinstance(raw, dict):
        raise DataError("geometry must be a JSON object with 'base_mm' and 'lengths_mm'", source)
    for key in ("base_mm", "lengths_mm"):
        if key not in raw:
            raise DataError(f"missing key '{key}'", source)
    base = raw["base_mm"]
    if not isinstance(base, list) or len(base) != 2 or not all(_is_number(v) for v in base):
        raise DataError("'base_mm' must be a list of two finite numbers [x, y]", source)
    lengths = raw["lengths_mm"]
    if not isinstance(lengths, list) or len(lengths) == 0:
        raise DataError("'lengths_mm' must be a non-empty list of link lengths", source)
    for i, value in enumerate(lengths, start=1):
        if not _is_number(value):
            raise DataError(f"'lengths_mm' entry {i} ({value!r}) is not a finite number", source)
        if value <= 0:
            raise DataError(f"'lengths_mm' entry {i} ({value!r}) is not positive", source)
    extra = {k: v for k, v in raw.items() if k not in ("base_mm", "lengths_mm", "name")}
    return Geometry(
        base_mm=(float(base[0]), float(base[1])),
        lengths_mm=tuple(float(v) for v in lengths),
        name=str(raw.get("name", "")),
        extra=extra,
    )


def load_geometry(path: str | Path | None = None) -> Geometry:
    """Read a geometry JSON file; the paper's finger (``data/geometry.json``) by default.

    Parameters
    ----------
    path
        A JSON file ``{"base_mm": [x, y], "lengths_mm": [l1, ..., lN]}``.

    Returns
    -------
    Geometry

    Raises
    ------
    DataError
        On a missing file, invalid JSON, or an invalid value (see :func:`geometry_from_dict`).
    """
    path = Path(path) if path is not None else GEOMETRY_JSON
    return geometry_from_dict(read_json(path, "geometry"), path)


def read_json(path: Path, what: str) -> Any:
    """Parse a JSON file, turning a missing, empty or malformed file into one :class:`DataError`."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise DataError(f"cannot read {what} file ({exc.strerror or exc})", path) from None
    if not text.strip():
        raise DataError(f"the {what} file is empty", path)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataError(f"invalid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}", path) from None


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
