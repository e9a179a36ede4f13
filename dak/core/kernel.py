"""The one kernel of the package: the angle polynomials (Eq. 4/5) and the serial chain (Eq. 6/7).

Everything that evaluates a DAK finger calls this module: :class:`~dak.core.model.DAKModel`,
the gripper, the uncertainty propagation and the baselines. Two paths sit side by side, as
statsmodels keeps its shared prediction machinery in ``regression/_prediction.py``:

* **vectorised** (numpy): :func:`polyval`, :func:`polyval_with_slope`, :func:`chain`,
  :func:`chain_jacobian`, and :meth:`Kernel.shape_array` / :meth:`Kernel.tip_array`;
* **scalar** (plain Python floats, ``math.cos``/``math.sin``, no temporary arrays), for one
  pressure in a control loop: :meth:`Kernel.shape_scalar` and :meth:`Kernel.tip_scalar`.

Both compute the same formulas; the scalar path may differ from the vectorised one in the last
bit, as ``math.cos`` and ``numpy.cos`` may. Numpy only.

Conventions: coefficients are an ``(N, K + 1)`` array in increasing powers of P (deg, bar);
link ``i`` has length ``l_i`` and orientation ``phi_i`` (the reading of Eq. 6 that Tables 4-7
used, see :mod:`dak.core.kinematics`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

DEG = math.pi / 180.0


class TipArrays(NamedTuple):
    """The tip relative to A0 and its pressure derivative at ``M`` pressures (:meth:`Kernel.tip_array`), each
    ``(M,)``; a tuple too, in this order."""

    u: np.ndarray  #: A_N - A_0 along x (mm)
    v: np.ndarray  #: and along y (mm)
    du: np.ndarray  #: d u / dP (mm/bar)
    dv: np.ndarray  #: d v / dP (mm/bar)
    cos_last: np.ndarray  #: the last link's angle: its cosine,
    sin_last: np.ndarray  #: its sine
    dphi_last: np.ndarray  #: and its pressure derivative (rad/bar)


# -- Horner's scheme, written once for floats and arrays -----------------------------------------
def horner(coefs_high_first, x, out: np.ndarray | None = None):
    """One polynomial at ``x`` (a float or an array) by Horner's scheme, coefficients highest power first.

    With ``out`` (an array of ``x``'s shape) the steps run in place there, with no temporary arrays.
    """
    if out is None:
        y = 0.0
        for c in coefs_high_first:
            y = y * x + c
        return y
    out.fill(0.0)
    for c in coefs_high_first:
        out *= x
        out += c
    return out


def horner_with_slope(coefs_high_first, x):
    """One polynomial and its derivative at ``x`` (a float or an array), by Horner's scheme."""
    y = dy = 0.0
    for c in coefs_high_first:
        dy = dy * x + y
        y = y * x + c
    return y, dy


# -- vectorised path ---------------------------------------------------------------------------
def polyval(coef: np.ndarray, pressure_bar: np.ndarray) -> np.ndarray:
    """Eq. 4/5: ``phi_j(P) = sum_k coef[j, k] P**k``, shape ``(..., N)`` for ``P`` of shape ``(...)``
    (:func:`numpy.polynomial.polynomial.polyval`, Horner's scheme as :func:`horner`'s, step for step)."""
    p = np.asarray(pressure_bar, dtype=float)
    return np.moveaxis(np.polynomial.polynomial.polyval(p, np.asarray(coef, dtype=float).T), 0, -1)


def polyval_with_slope(coef: np.ndarray, pressure_flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Angles and their pressure derivatives ``d phi_j / d P``, both ``(M, N)`` for ``M`` pressures
    (:func:`numpy.polynomial.polynomial.polyval` of the coefficients and of their :func:`~numpy.polynomial.polynomial.polyder`)."""
    c = np.asarray(coef, dtype=float).T
    p = np.asarray(pressure_flat, dtype=float)
    values = np.polynomial.polynomial.polyval(p, c).T
    slopes = np.polynomial.polynomial.polyval(p, np.polynomial.polynomial.polyder(c)).T if len(c) > 1 else 0 * values
    return values, slopes


def relative(phi_deg: np.ndarray) -> np.ndarray:
    """Eq. 7: ``q_i = phi_i - phi_{i-1}`` with ``phi_0 = 0``, along the last axis."""
    return np.diff(phi_deg, axis=-1, prepend=0.0)


def place(steps: np.ndarray, base_mm) -> np.ndarray:
    """Joints from link vectors: ``A_0 = base``, ``A_i = A_{i-1} + step_i``; ``(..., N, 2)`` to ``(..., N + 1, 2)``."""
    base = np.broadcast_to(np.asarray(base_mm, dtype=float), steps.shape[:-2] + (1, 2))
    return np.concatenate([base, base + np.cumsum(steps, axis=-2)], axis=-2)


def chain(phi_rad: np.ndarray, lengths: np.ndarray, base_mm) -> np.ndarray:
    """Eq. 6: joints A0..AN of links oriented at ``phi_rad`` (radians), shape ``(..., N + 1, 2)``."""
    steps = np.stack([lengths * np.cos(phi_rad), lengths * np.sin(phi_rad)], axis=-1)
    return place(steps, base_mm)


def chain_jacobian(phi_deg: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Jacobian of Eq. 6, ``d A_i / d phi_k`` in mm/deg, shape ``(..., N, 2, N)`` for joints A1..AN.

    ``A_i = A_0 + sum_{k <= i} l_k (cos phi_k, sin phi_k)``, so the derivative is
    ``l_k (-sin phi_k, cos phi_k) pi / 180`` for ``k <= i`` and zero otherwise. ``phi_deg`` is ``(N,)`` for
    one pressure or ``(..., N)`` for many.
    """
    phi = np.deg2rad(phi_deg)
    d = np.stack([-lengths * np.sin(phi), lengths * np.cos(phi)], axis=-2) * np.pi / 180  # (..., 2, N)
    n = len(lengths)
    mask = np.tril(np.ones((n, n)))  # joint i depends on angles k <= i
    return mask[:, None, :] * d[..., None, :, :]


class Kernel:
    """The polynomials and the chain of one finger, prepared once for both paths.

    Parameters
    ----------
    coef
        ``(N, K + 1)`` read-only coefficient array (increasing powers).
    lengths
        ``(N,)`` link lengths in mm.
    base_mm
        A0 ``(x, y)`` in mm.
    """

    __slots__ = ("coef", "lengths", "base", "rows", "base_xy")

    def __init__(self, coef: np.ndarray, lengths: np.ndarray, base_mm) -> None:
        self.coef = coef
        self.lengths = np.asarray(lengths, dtype=float)
        self.base = np.asarray(base_mm, dtype=float)
        # plain-Python copies for the scalar path: per link, coefficients highest power first, and its length
        self.rows = tuple(
            (tuple(float(c) for c in coef[j, ::-1]), float(self.lengths[j])) for j in range(coef.shape[0])
        )
        self.base_xy = (float(self.base[0]), float(self.base[1]))

    # -- vectorised --------------------------------------------------------------------------
    def angles(self, pressure_bar: np.ndarray) -> np.ndarray:
        """Eq. 4/5 at pressures of any shape: ``(..., N)`` in degrees."""
        return polyval(self.coef, pressure_bar)

    def shape_array(self, pressure_bar: np.ndarray) -> np.ndarray:
        """Eq. 6 for an array of pressures, link by link on contiguous vectors: ``(..., N + 1, 2)``."""
        flat = np.ascontiguousarray(pressure_bar, dtype=float).ravel()
        n = len(self.rows)
        out = np.empty((n + 1, 2, flat.size))
        out[0, 0] = self.base[0]
        out[0, 1] = self.base[1]
        phi = np.empty(flat.size)
        step = np.empty(flat.size)
        sx = np.zeros(flat.size)
        sy = np.zeros(flat.size)
        for j, (coefs, length) in enumerate(self.rows):
            horner(coefs, flat, out=phi)
            phi *= DEG
            np.cos(phi, out=step)
            step *= length
            sx += step
            np.add(sx, self.base[0], out=out[j + 1, 0])
            np.sin(phi, out=step)
            step *= length
            sy += step
            np.add(sy, self.base[1], out=out[j + 1, 1])
        # (N + 1, 2, M) -> (..., N + 1, 2): a view, no copy
        return np.moveaxis(out, -1, 0).reshape(np.shape(pressure_bar) + (n + 1, 2))

    def tip_array(self, pressure_flat: np.ndarray) -> TipArrays:
        """Tip relative to A0 and its pressure derivative, for ``M`` pressures (:class:`TipArrays`)."""
        phi, dphi = polyval_with_slope(self.coef, pressure_flat)
        phi *= DEG
        dphi *= DEG
        L = self.lengths
        c, s = np.cos(phi), np.sin(phi)
        u = (L * c).sum(axis=1)
        v = (L * s).sum(axis=1)
        du = -(L * s * dphi).sum(axis=1)
        dv = (L * c * dphi).sum(axis=1)
        return TipArrays(u, v, du, dv, c[:, -1], s[:, -1], dphi[:, -1])

    # -- scalar --------------------------------------------------------------------------------
    def shape_scalar(self, pressure_bar: float) -> np.ndarray:
        """Eq. 6 at one pressure in plain Python: ``(N + 1, 2)``."""
        bx, by = self.base_xy
        out = [bx, by]
        sx = sy = 0.0
        cos, sin, deg, poly = math.cos, math.sin, DEG, horner  # locals: the loop runs in a control loop
        for coefs, length in self.rows:
            r = poly(coefs, pressure_bar) * deg
            sx += length * cos(r)
            sy += length * sin(r)
            out.append(bx + sx)
            out.append(by + sy)
        return np.array(out).reshape(-1, 2)

    def tip_scalar(self, pressure_bar: float) -> tuple[float, float, float, float, float, float]:
        """Tip relative to A0 and its pressure derivative at one pressure, in plain Python.

        Returns
        -------
        tuple of float
            ``(u, v, du, dv, phi_last, dphi_last)``: as :meth:`tip_array`, with the last link's
            angle and its derivative in radians (and rad/bar).
        """
        u = v = du = dv = 0.0
        deg = DEG
        phi_r = dphi_r = 0.0
        for coefs, length in self.rows:
            phi, dphi = horner_with_slope(coefs, pressure_bar)
            phi_r = phi * deg
            dphi_r = dphi * deg
            c_, s_ = math.cos(phi_r), math.sin(phi_r)
            u += length * c_
            v += length * s_
            du -= length * s_ * dphi_r
            dv += length * c_ * dphi_r
        return u, v, du, dv, phi_r, dphi_r
