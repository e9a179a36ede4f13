"""Distances between gripping surfaces: the narrowest gap between two fingers' polylines."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, NamedTuple, Protocol

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from dak.core.model import DAKModel

#: which opening: the fingertips' gap, or the narrowest gap between the gripping surfaces
Kind = Literal["tip", "narrowest"]


@dataclass(frozen=True)
class Opening:
    """Opening level of a gripper: fingertip gap and narrowest gap between gripping surfaces (mm)."""

    tip_gap_mm: np.ndarray
    narrowest_gap_mm: np.ndarray


class OpeningBand(NamedTuple):
    """An opening (mm) with its band: what :meth:`dak.gripper.Gripper.opening_band` returns (it unpacks as
    ``width, lower, upper``, as :class:`~dak.gripper.ObjectSize` does as ``size, lower, upper``)."""

    width_mm: np.ndarray
    lower_mm: np.ndarray
    upper_mm: np.ndarray


class GripperLike(Protocol):
    """What the gripper's tables and uncertainty (:mod:`dak.gripper.planning`, :mod:`dak.gripper.uncertainty`) read
    of a gripper. :class:`dak.gripper.Gripper` is one; the Protocol lets those modules take it without importing
    :mod:`dak.gripper.gripper` back (which imports them)."""

    model: DAKModel
    pad_thickness_mm: float

    @property
    def gap_constants(self) -> tuple[tuple[float, float, float, float], tuple[float, float]]: ...
    def gap_vector(self, u: ArrayLike, v: ArrayLike) -> tuple[ArrayLike, ArrayLike]: ...
    def width_from_angles(self, phi_deg: np.ndarray, kind: Kind) -> float: ...
    def opening(self, pressure_bar: ArrayLike, branch: str | None = None) -> Opening: ...
    def opening_band(self, pressure_bar: ArrayLike, kind: Kind = "tip", confidence: float = 0.95) -> OpeningBand: ...
    def object_size_at_contact(self, pressure_bar: ArrayLike, confidence: float = 0.95) -> Any: ...
    def pressure_for_opening(self, width_mm: ArrayLike, *args: Any, **kwargs: Any) -> Any: ...
    def pressure_for_safe_opening(
        self, width_mm: ArrayLike, kind: Kind = "tip", confidence: float = 0.95, branch: str | None = None
    ) -> Any: ...


def _point_segment_distance(p, a, b):
    ab = b - a
    denom = np.sum(ab * ab, axis=-1)
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.where(denom > 0, denom, 1.0), 0.0, 1.0)
    closest = a + t[..., None] * ab
    return np.linalg.norm(p - closest, axis=-1)


def _segments_intersect(a, b, c, d):
    def cross(o, p, q):
        return (p[..., 0] - o[..., 0]) * (q[..., 1] - o[..., 1]) - (p[..., 1] - o[..., 1]) * (q[..., 0] - o[..., 0])

    d1, d2 = cross(c, d, a), cross(c, d, b)
    d3, d4 = cross(a, b, c), cross(a, b, d)
    return (d1 * d2 < 0) & (d3 * d4 < 0)


def polyline_distance(sa: np.ndarray, sb: np.ndarray) -> np.ndarray:
    """Smallest distance between two sets of segments ``(..., N, 2, 2)``; 0 where they cross."""
    a, b = sa[..., :, None, 0, :], sa[..., :, None, 1, :]
    c, d = sb[..., None, :, 0, :], sb[..., None, :, 1, :]
    dist = np.minimum(
        np.minimum(_point_segment_distance(a, c, d), _point_segment_distance(b, c, d)),
        np.minimum(_point_segment_distance(c, a, b), _point_segment_distance(d, a, b)),
    )
    dist = np.where(_segments_intersect(a, b, c, d), 0.0, dist)
    return dist.min(axis=(-1, -2))


def narrowest_gap(surfaces: np.ndarray) -> np.ndarray:
    """The smallest distance between the gripping surfaces ``(..., F, N, 2, 2)`` of any two of the F fingers."""
    n_fingers = surfaces.shape[-4]
    gaps = [
        polyline_distance(surfaces[..., a, :, :, :], surfaces[..., b, :, :, :])
        for a in range(n_fingers)
        for b in range(a + 1, n_fingers)
    ]
    return np.minimum.reduce(gaps) if len(gaps) > 1 else gaps[0]
