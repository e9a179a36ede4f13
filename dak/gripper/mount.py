"""How fingers are mounted on a gripper, and where their gripping surface lies (the pad offset)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

#: default spacing of the two finger bases (mm): at 1.2 bar the paper's finger reaches 48.3 mm
#: towards the centre line, so 100 mm closes the fingertips to 3.4 mm (objects down to the
#: paper's 5 mm) and opens them to 99.7 mm at rest. The paper's upper 120 mm needs a wider
#: mount: one finger's reach (~48 mm a side) cannot span 5-120 mm from a single spacing.
DEFAULT_BASE_GAP_MM = 100.0


@dataclass(frozen=True)
class Finger:
    """Where and how one finger is mounted.

    Attributes
    ----------
    base_mm
        Position of the finger's A0 in the gripper frame.
    axis_deg
        Direction of the unbent finger (its u axis) from the gripper's x axis.
    bend
        +1 if the finger bends counter-clockwise from its axis, -1 if clockwise.
    """

    base_mm: tuple[float, float]
    axis_deg: float = -90.0
    bend: int = 1

    def rotation(self) -> np.ndarray:
        """2x2 matrix taking finger (u, v) to gripper (x, y)."""
        a = math.radians(self.axis_deg)
        u = np.array([math.cos(a), math.sin(a)])
        v = self.bend * np.array([-u[1], u[0]])
        return np.column_stack([u, v])


def opposed_pair(base_gap_mm: float = DEFAULT_BASE_GAP_MM) -> tuple[Finger, Finger]:
    """Two fingers hanging down (axis -90 deg) at x = -+base_gap/2, bending towards each other."""
    half = base_gap_mm / 2
    return (Finger((-half, 0.0), -90.0, +1), Finger((half, 0.0), -90.0, -1))


def pad_segments(segments: np.ndarray, phi_rad: np.ndarray, thickness_mm: float) -> np.ndarray:
    """Link segments ``(..., N, 2, 2)`` moved by the pad thickness along each link's normal, towards the bending side."""
    if not thickness_mm:
        return segments
    normal = np.stack([-np.sin(phi_rad), np.cos(phi_rad)], axis=-1)
    return segments + thickness_mm * normal[..., None, :]


def pad_tip(u: Any, v: Any, du: Any, dv: Any, cos_last: Any, sin_last: Any, dphi_last: Any, thickness_mm: float):
    """The fingertip ``(u, v)`` and its derivative ``(du, dv)`` moved by the pad thickness (floats or arrays).

    The last link's normal is ``(-sin, cos)`` of its angle; ``dphi_last`` is that angle's derivative in the
    same variable as ``du`` and ``dv`` (bar for a pressure derivative, or one degree for an angle's).
    """
    t = thickness_mm
    if not t:
        return u, v, du, dv
    return u - t * sin_last, v + t * cos_last, du - t * cos_last * dphi_last, dv - t * sin_last * dphi_last
