"""The equivalent serial mechanism's geometry (Section 3.2, Figure 4).

Needs only the standard library and numpy, so a saved model can be loaded in a
control loop without pandas. Reading a geometry file is :func:`dak.io.inputs.load_geometry`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dak.core._files import is_json_number
from dak.core.exceptions import DataError, UsageError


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
        The descriptive keys of the geometry file, ``notes`` and ``frame_length_mm`` (kept, never interpreted).
    """

    base_mm: tuple[float, float]
    lengths_mm: tuple[float, ...]
    name: str = ""
    extra: dict[str, Any] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        """Checked here as :func:`geometry_from_dict` checks a file, so that ``Geometry((0, 0), (-5.0,))`` is refused
        wherever it is built; the numbers are kept as floats in tuples.

        Raises
        ------
        UsageError
            For a base that is not two finite numbers, or lengths that are not one or more finite positive numbers.
        """
        try:
            base = tuple(float(v) for v in self.base_mm)
            lengths = tuple(float(v) for v in self.lengths_mm)
        except (TypeError, ValueError):
            raise UsageError(
                f"a Geometry needs base_mm (x, y) and lengths_mm (l1, ..., lN) in numbers, not {self.base_mm!r} and "
                f"{self.lengths_mm!r}"
            ) from None
        if len(base) != 2 or not all(math.isfinite(v) for v in base):
            raise UsageError(f"base_mm must be two finite numbers (x, y), not {self.base_mm!r}")
        if not lengths:
            raise UsageError("lengths_mm must hold one link length or more")
        for i, v in enumerate(lengths, start=1):
            if not (math.isfinite(v) and v > 0):
                raise UsageError(f"link length {i} ({v!r} mm) is not a finite positive number")
        object.__setattr__(self, "base_mm", base)
        object.__setattr__(self, "lengths_mm", lengths)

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
        """The JSON form read by :func:`dak.io.inputs.load_geometry`."""
        out: dict[str, Any] = dict(self.extra)
        out.update({"name": self.name, "base_mm": list(self.base_mm), "lengths_mm": list(self.lengths_mm)})
        return out


#: the keys a geometry file may have: the two the model needs, and three that describe it (kept, never used)
GEOMETRY_KEYS = ("base_mm", "lengths_mm", "name", "notes", "frame_length_mm")


def geometry_from_dict(raw: Any, source: str | Path | None = None) -> Geometry:
    """Validate a geometry mapping (``base_mm``, ``lengths_mm``) and build a :class:`Geometry`.

    Raises
    ------
    DataError
        If a key is missing or unknown (see :data:`GEOMETRY_KEYS`), a value is not a finite number,
        or a length is not positive.
    """
    if not isinstance(raw, dict):
        raise DataError("geometry must be a JSON object with 'base_mm' and 'lengths_mm'", source)
    for key in ("base_mm", "lengths_mm"):
        if key not in raw:
            raise DataError(f"missing key '{key}'", source)
    base = raw["base_mm"]
    if not isinstance(base, list) or len(base) != 2 or not all(is_json_number(v) for v in base):
        raise DataError("'base_mm' must be a list of two finite numbers [x, y]", source)
    lengths = raw["lengths_mm"]
    if not isinstance(lengths, list) or len(lengths) == 0:
        raise DataError("'lengths_mm' must be a non-empty list of link lengths", source)
    for i, value in enumerate(lengths, start=1):
        if not is_json_number(value):
            raise DataError(f"'lengths_mm' entry {i} ({value!r}) is not a finite number", source)
        if value <= 0:
            raise DataError(f"'lengths_mm' entry {i} ({value!r}) is not positive", source)
    unknown = [k for k in raw if k not in GEOMETRY_KEYS]
    if unknown:
        raise DataError(
            f"unknown key '{unknown[0]}' (a geometry has {', '.join(GEOMETRY_KEYS)}; lengths are in mm, as the names say)",
            source,
        )
    for key in ("name", "notes"):
        if key in raw and not isinstance(raw[key], str):
            raise DataError(f"'{key}' must be text, not {raw[key]!r}", source)
    if "frame_length_mm" in raw and not (is_json_number(raw["frame_length_mm"]) and raw["frame_length_mm"] > 0):
        raise DataError(f"'frame_length_mm' ({raw['frame_length_mm']!r}) is not a positive number", source)
    extra = {k: v for k, v in raw.items() if k not in ("base_mm", "lengths_mm", "name")}
    return Geometry(
        base_mm=(float(base[0]), float(base[1])),
        lengths_mm=tuple(float(v) for v in lengths),
        name=str(raw.get("name", "")),
        extra=extra,
    )
