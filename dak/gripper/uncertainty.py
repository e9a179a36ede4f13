"""The opening's uncertainty: its predictive sd, its band, and the pressure that keeps an opening with a confidence."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from dak.core import kernel
from dak.core.exceptions import OpeningError, UsageError
from dak.gripper.inverse import monotone_order
from dak.gripper.mount import pad_tip
from dak.gripper.surfaces import GripperLike, Kind, OpeningBand
from dak.stats.levels import alpha_of

#: the angle step (deg) of the narrowest gap's forward differences
NARROWEST_STEP_DEG = 1e-6
#: pressures on which the lower bound of the opening is tabulated before it is inverted
TABLE_SIZE = 2049


def tip_gap_angle_gradient(gripper: GripperLike, pressure_bar: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fingertip gap ``(M,)``, its exact gradient in the angles ``(M, N)`` (mm/deg), and the finger-frame
    direction ``(M, 2)`` along which a mirrored tip displacement changes the gap (``dR^T g / |g|``)."""
    from dak.core.kinematics import joint_jacobian

    phi_deg = gripper.model.angles(pressure_bar)
    phi = np.deg2rad(phi_deg)
    c, s = np.cos(phi), np.sin(phi)
    tip = joint_jacobian(phi_deg, gripper.model.kernel.lengths)[:, -1]  # (M, 2, N): d(u, v) / d phi_k, per degree
    du, dv = tip[:, 0], tip[:, 1]
    joints = gripper.model.shape(pressure_bar)
    u, v = (joints[:, -1] - joints[:, 0]).T  # the tip from A0, in the finger frame (Eq. 6)
    u, v, du[:, -1], dv[:, -1] = pad_tip(
        u, v, du[:, -1], dv[:, -1], c[:, -1], s[:, -1], kernel.DEG, gripper.pad_thickness_mm
    )
    r00, r01, r10, r11 = gripper.gap_constants[0]
    gx, gy = gripper.gap_vector(u, v)
    gap = np.hypot(gx, gy)
    ex, ey = gx / gap, gy / gap
    direction = np.stack([ex * r00 + ey * r10, ex * r01 + ey * r11], axis=-1)
    grad = direction[:, :1] * du + direction[:, 1:] * dv
    return gap, grad, direction


def opening_sd(gripper: GripperLike, pressure_bar: ArrayLike, kind: Kind = "tip") -> tuple[np.ndarray, np.ndarray]:
    """Opening (mm) and its predictive standard deviation (mm) at ``pressure_bar`` (:meth:`Gripper.opening_sd`)."""
    from dak.stats.uncertainty import angle_prediction_sd

    pressures = np.atleast_1d(np.asarray(pressure_bar, dtype=float)).ravel()
    sds = angle_prediction_sd(gripper.model, pressures)  # (M, N)
    phi = gripper.model.angles(pressures)
    if kind == "tip":
        width, grad, direction = tip_gap_angle_gradient(gripper, pressures)
    else:  # the narrowest gap is a minimum over pairs of segments: its gradient by forward differences
        from scipy.optimize import approx_fprime

        width = np.array([gripper.width_from_angles(a, kind) for a in phi])
        grad = np.array([approx_fprime(a, gripper.width_from_angles, NARROWEST_STEP_DEG, kind) for a in phi])
        direction = tip_gap_angle_gradient(gripper, pressures)[2]  # the error term, projected as at the tip
    var = np.sum((grad * sds) ** 2, axis=-1)
    error = getattr(gripper.model, "shape_error", None)
    if error is not None:
        s_tip = np.ones(len(pressures))
        E = error.covariance(s_tip, np.deg2rad(phi[:, -1]))  # (M, 2, 2) at the tip, finger frame
        var = var + np.einsum("ma,mab,mb->m", direction, E, direction)
    shape = np.shape(pressure_bar)
    return width.reshape(shape), np.sqrt(var).reshape(shape)


def opening_band(
    gripper: GripperLike, pressure_bar: ArrayLike, kind: Kind = "tip", confidence: float = 0.95
) -> OpeningBand:
    """Opening with a ``confidence`` band, ``width -+ z sd`` (:meth:`Gripper.opening_band`)."""
    alpha = alpha_of(confidence)
    from scipy import stats

    width, sd = opening_sd(gripper, pressure_bar, kind)
    z = stats.norm.ppf(1 - alpha / 2)
    return OpeningBand(width, width - z * sd, width + z * sd)


class SafeOpening:
    """The pressure at which the opening is at least a width with a confidence (:meth:`Gripper.pressure_for_safe_opening`).

    The one-sided lower bound ``width - z_c sd`` is tabulated over the calibrated range once, inverted
    by interpolation, then refined by two secant steps on the bound itself.
    """

    def __init__(self, gripper: GripperLike, confidence: float, kind: Kind = "tip") -> None:
        from scipy import stats

        if not 0 < confidence < 1:
            raise UsageError(f"confidence must lie strictly between 0 and 1, not {confidence}")
        self.gripper, self.confidence, self.kind = gripper, float(confidence), kind
        self.z = float(stats.norm.ppf(confidence))
        low, high = gripper.model.pressure_range_bar
        grid = np.linspace(low, high, TABLE_SIZE)
        width, sd = opening_sd(gripper, grid, kind)
        safe = width - self.z * sd
        order = monotone_order(safe, grid, f"the {confidence:.0%} lower bound of the {kind} opening")
        self.widths_mm, self.pressures_bar = safe[order], grid[order]

    def __call__(self, width_mm: ArrayLike) -> np.ndarray | float:
        low, high = self.gripper.model.pressure_range_bar
        targets = np.asarray(width_mm, dtype=float)
        flat = targets.ravel()
        w = self.widths_mm
        bad = np.flatnonzero(~((flat >= w[0]) & (flat <= w[-1])))
        if bad.size:
            raise OpeningError(
                f"target width {flat[bad[0]]:g} mm: the opening is at least that with {self.confidence:.0%} "
                f"confidence nowhere in {low:g}-{high:g} bar (that bound spans {w[0]:.3f}-{w[-1]:.3f} mm)"
            )
        p = np.interp(flat, w, self.pressures_bar)
        h = 1e-7 * max(high - low, 1.0)
        for _ in range(2):  # secant steps on the bound itself, beyond the table's interpolation
            q = np.clip(p, low, high - h)
            width, sd = opening_sd(self.gripper, q, self.kind)
            width_h, sd_h = opening_sd(self.gripper, q + h, self.kind)
            f, f_h = width - self.z * sd - flat, width_h - self.z * sd_h - flat
            p = q - f * h / (f_h - f)
        p = np.clip(p, low, high).reshape(targets.shape)
        return float(p) if np.ndim(width_mm) == 0 else p
