"""One photograph measured: the markers A0..AN in the actuator frame, and what the measurement saw.

Its own module so that what draws a measurement (:mod:`dak.vision.overlay`) and what makes one
(:mod:`dak.vision.measure`) both take it from below, and neither imports the other back.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dak.vision.detection import Detection
from dak.vision.plane import PlaneMap


@dataclass(frozen=True)
class Measurement:
    """One photograph measured: the markers in the actuator frame, and what the measurement saw.

    Attributes
    ----------
    joints_mm
        A0..AN, ``(N + 1, 2)``.
    chain_px
        The detections (or clicked points) taken as A0..AN, in photograph pixels.
    reference_px
        R, for a ``markers`` reference; None otherwise.
    plane
        The map from the photograph to the plane.
    link_residual_mm
        Chord A_{i-1}A_i minus l_i, ``(N,)``.
    candidates
        How many discs the detector found (or points were clicked) in the photograph.
    clicked
        Whether the centres were clicked by hand.
    """

    joints_mm: np.ndarray
    chain_px: list[Detection]
    reference_px: Detection | None
    plane: PlaneMap
    link_residual_mm: np.ndarray
    candidates: int = 0
    clicked: bool = False

    @property
    def scale_px_per_mm(self) -> float:
        """f_k: pixels per millimetre at A0 (across a tilted view it varies; the homography carries that)."""
        return self.plane.scale_px_per_mm(self.joints_mm[0])

    def to_pixels(self, points_mm: np.ndarray) -> np.ndarray:
        """Actuator-frame points ``(..., 2)`` back to photograph ``(u, v)``: the inverse of the measurement's map."""
        return self.plane.to_pixels(points_mm)

    @property
    def angles_deg(self) -> np.ndarray:
        """phi_i: the direction of A_{i-1} -> A_i (deg), continuous past +-180 deg."""
        d = np.diff(self.joints_mm, axis=0)
        return np.rad2deg(np.unwrap(np.arctan2(d[:, 1], d[:, 0])))
