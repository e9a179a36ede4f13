"""Synthetic actuators with known coefficients, for tests, examples and teaching.

A synthetic actuator has N chambers whose absolute angles follow known polynomials
``phi_j(P) = sum_k b_kj P^k`` plus seeded Gaussian noise; its geometry is a row of
equal links. Fitting it must recover the coefficients within their confidence
intervals, which makes it a check of the whole pipeline.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from dak.core.geometry import Geometry


def default_coefficients(n_chambers: int) -> np.ndarray:
    """Coefficients ``(N, 3)`` of a plausible actuator: angles that grow with the chamber index and saturate."""
    j = np.arange(1, n_chambers + 1) / n_chambers
    b0 = np.zeros(n_chambers)
    b1 = 20 + 100 * j
    b2 = -(5 + 30 * j)
    return np.column_stack([b0, b1, b2])


def make_angles(
    coefficients: np.ndarray,
    pressure_bar: np.ndarray | None = None,
    noise_sd_deg: float = 0.5,
    trials: int = 1,
    seed: int = 0,
) -> pd.DataFrame:
    """Long-form angle table ``pressure_bar, chamber, phi_deg, trial`` from known polynomials plus noise.

    Parameters
    ----------
    coefficients
        ``(N, K + 1)`` in increasing powers of P (deg, bar).
    pressure_bar
        Pressures of each trial; 0 to 1.2 bar in 0.1 bar steps by default.
    noise_sd_deg
        Standard deviation of the Gaussian measurement noise.
    trials
        Repeated runs over the same pressures.
    seed
        Seed of :func:`numpy.random.default_rng`.
    """
    coef = np.asarray(coefficients, dtype=float)
    p = np.round(np.arange(0, 1.2 + 1e-9, 0.1), 10) if pressure_bar is None else np.asarray(pressure_bar, float)
    rng = np.random.default_rng(seed)
    rows = []
    for trial in range(1, trials + 1):
        for j, c in enumerate(coef, start=1):
            phi = np.polynomial.polynomial.polyval(p, c) + rng.normal(0.0, noise_sd_deg, size=len(p))
            rows.append(pd.DataFrame({"pressure_bar": p, "chamber": j, "phi_deg": phi, "trial": trial}))
    return pd.concat(rows, ignore_index=True)


def make_geometry(n_chambers: int, link_mm: float = 8.5, base_mm: tuple[float, float] = (0.0, 0.0)) -> Geometry:
    """A row of ``n_chambers`` equal links starting at ``base_mm``."""
    return Geometry(
        base_mm=(float(base_mm[0]), float(base_mm[1])),
        lengths_mm=(float(link_mm),) * n_chambers,
        name=f"synthetic {n_chambers}-chamber actuator",
    )
