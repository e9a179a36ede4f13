"""Forward kinematics of the equivalent serial mechanism (Eq. 6 and Eq. 7).

Numpy only. All functions broadcast over leading axes: angles of shape
``(..., N)`` give joints of shape ``(..., N + 1, 2)``.

A note on Eq. 6's index. As printed, Eq. 6 reads
``A_i = A_{i-1} + l_i (cos phi_{i-1}, sin phi_{i-1})`` with ``phi_0 = 0``. That
would keep link 1 horizontal at every pressure and leave phi_7 unused. The
estimated positions of Tables 4-7 were computed with ``phi_i`` instead: the
link ``A_{i-1} A_i`` has length ``l_i`` and orientation ``phi_i`` (the gripping
pad GP_i carries the angle phi_i, Figure 4). ``convention="tables"`` (the
default) implements that; ``convention="printed"`` implements the equation as
printed, so the difference can be shown.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from dak.core import kernel
from dak.core.exceptions import UsageError

Convention = Literal["tables", "printed"]


def relative_angles(phi_deg: ArrayLike) -> np.ndarray:
    """Eq. 7: relative angles ``q_i = phi_i - phi_{i-1}`` with ``phi_0 = 0``.

    Parameters
    ----------
    phi_deg
        Absolute angles, shape ``(..., N)``, in degrees.

    Returns
    -------
    numpy.ndarray
        Relative angles ``q_1 .. q_N`` in degrees, same shape.
    """
    return kernel.relative(np.asarray(phi_deg, dtype=float))


def joint_positions(
    phi_deg: ArrayLike,
    lengths_mm: ArrayLike,
    base_mm: ArrayLike = (0.0, 0.0),
    convention: Convention = "tables",
) -> np.ndarray:
    """Eq. 6: Cartesian positions of the joints A0 .. AN.

    Parameters
    ----------
    phi_deg
        Absolute link orientations phi_1 .. phi_N in degrees, shape ``(..., N)``.
    lengths_mm
        Link lengths l_1 .. l_N in mm, shape ``(N,)``.
    base_mm
        Position of A0 in mm.
    convention
        ``"tables"``: link i is oriented at phi_i (what Tables 4-7 used);
        ``"printed"``: link i at phi_{i-1}, phi_0 = 0 (Eq. 6 as printed).

    Returns
    -------
    numpy.ndarray
        Shape ``(..., N + 1, 2)``: ``[..., i, 0]`` is A_xi and ``[..., i, 1]`` A_yi, in mm.
    """
    phi = np.deg2rad(np.asarray(phi_deg, dtype=float))
    lengths = np.asarray(lengths_mm, dtype=float)
    if phi.shape[-1] != lengths.shape[-1]:
        raise UsageError(f"{phi.shape[-1]} angles but {lengths.shape[-1]} link lengths")
    if convention == "printed":
        phi = np.concatenate([np.zeros(phi.shape[:-1] + (1,)), phi[..., :-1]], axis=-1)
    elif convention != "tables":
        raise UsageError(f"convention must be 'tables' or 'printed', not {convention!r}")
    return kernel.chain(phi, lengths, base_mm)


def base_from_joints(
    joints_mm: ArrayLike, phi_deg: ArrayLike, lengths_mm: ArrayLike, convention: Convention = "tables"
) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares base point A0 that best places the chain on given joints A1..AN.

    With the angles and lengths fixed, Eq. 6 makes every joint ``A0 + c_i`` for a
    chain ``c_i`` computed from the origin, so the least-squares A0 is the mean of
    ``A_i - c_i`` over all joints (and all pressures given).

    Parameters
    ----------
    joints_mm
        Joints A1..AN, shape ``(..., N, 2)``.
    phi_deg
        Angles at the same pressures, shape ``(..., N)``.
    lengths_mm
        Link lengths, shape ``(N,)``.

    Returns
    -------
    base_mm, residual_sd_mm
        The estimated A0 ``(x, y)`` and the standard deviation of the residual offsets per axis.
    """
    chain = joint_positions(phi_deg, lengths_mm, (0.0, 0.0), convention)[..., 1:, :]
    offsets = (np.asarray(joints_mm, dtype=float) - chain).reshape(-1, 2)
    return offsets.mean(axis=0), offsets.std(axis=0, ddof=1)


def joint_jacobian(phi_deg: ArrayLike, lengths_mm: ArrayLike) -> np.ndarray:
    """Jacobian of Eq. 6, ``d A_i / d phi_k`` in mm/deg, shape ``(..., N, 2, N)`` for joints A1..AN.

    Parameters
    ----------
    phi_deg
        Angles phi_1..phi_N: ``(N,)`` at one pressure, or ``(..., N)`` at many.
    lengths_mm
        Link lengths, shape ``(N,)``.
    """
    return kernel.chain_jacobian(np.asarray(phi_deg, dtype=float), np.asarray(lengths_mm, dtype=float))
