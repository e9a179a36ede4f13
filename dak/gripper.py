"""A gripper of identical DAK fingers: opening level, the pressure for an opening, object size.

The paper's purpose (Sections 1 and 5) is a sensorless soft gripper that knows its opening
from the pressure it applies. All fingers share one DAK model and one pressure, so one
finger shape is computed per pressure and placed at each finger's mount.

Frames. The gripper frame has x across the gripper and y along its axis (up, away from the
object). A finger's own frame is the DAK model's frame shifted to A0: u along the unbent
finger, v towards the side it bends to. A finger is mounted at ``base_mm`` (where its A0 sits),
its u axis pointing at ``axis_deg`` from the gripper's x axis, and it bends to the left of
that axis (``bend=+1``, counter-clockwise) or to the right (``bend=-1``).

Gripping surface. The mechanism's links run along the strain-limiting layer, which carries the
gripping pads (Section 4.2, Figure 4). ``pad_thickness_mm`` offsets the surface from the links
towards the bending side, for pads that stand proud of that layer (0 by default: the paper
gives no pad thickness).

Openings. The **fingertip gap** is the distance between the tips of fingers 0 and 1 (the ends
of their last links, on the gripping surface). The **narrowest gap** is the smallest distance
between the gripping surfaces of any two fingers (0 where they touch or cross). The DAK model
describes free bending, so both hold up to the moment of contact (Section 5).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike

from dak.core import _kernel
from dak.core.exceptions import OpeningError
from dak.core.model import DAKModel

if TYPE_CHECKING:
    import pandas as pd

Kind = Literal["tip", "narrowest"]

#: default spacing of the two finger bases (mm): at 1.2 bar the paper's finger reaches 48.3 mm
#: towards the centre line, so 100 mm closes the fingertips to 3.4 mm (objects down to the
#: paper's 5 mm) and opens them to 99.7 mm at rest. The paper's upper 120 mm needs a wider
#: mount: one finger's reach (~48 mm a side) cannot span 5-120 mm from a single spacing.
DEFAULT_BASE_GAP_MM = 100.0
_TABLE_SIZE = 2049

__all__ = ["DEFAULT_BASE_GAP_MM", "Finger", "Gripper", "Opening", "OpeningError", "opposed_pair"]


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


class Gripper:
    """A gripper of identical fingers, each following one :class:`~dak.core.model.DAKModel`.

    Parameters
    ----------
    model
        The finger's DAK model (``dak.fit(...)`` or ``dak.load_model(...)``).
    fingers
        Mounts of the fingers; two opposed fingers :func:`opposed_pair` ``(base_gap_mm)`` by default.
    base_gap_mm
        Spacing of the default opposed pair (ignored when ``fingers`` is given).
    pad_thickness_mm
        Thickness of the gripping pads on the bending side (offset of the gripping surface).

    Examples
    --------
    >>> import dak
    >>> gripper = dak.Gripper(dak.fit(dak.load_angles()))
    >>> round(float(gripper.opening(0.6).tip_gap_mm), 1)
    24.4
    """

    def __init__(
        self,
        model: DAKModel,
        fingers: Sequence[Finger] | None = None,
        base_gap_mm: float = DEFAULT_BASE_GAP_MM,
        pad_thickness_mm: float = 0.0,
    ) -> None:
        self.model = model
        self.fingers = tuple(fingers) if fingers is not None else opposed_pair(base_gap_mm)
        if len(self.fingers) < 2:
            raise ValueError("a gripper needs at least two fingers")
        if pad_thickness_mm < 0:
            raise ValueError(f"pad_thickness_mm must be >= 0, not {pad_thickness_mm}")
        self.pad_thickness_mm = float(pad_thickness_mm)
        self._R = np.stack([f.rotation() for f in self.fingers])  # (F, 2, 2)
        self._B = np.array([f.base_mm for f in self.fingers], dtype=float)  # (F, 2)
        self._a0 = np.asarray(model.geometry.base_mm, dtype=float)
        self._tables: dict[str, tuple] = {}
        self._safe_tables: dict[tuple[str, float], tuple] = {}
        # plain-Python constants for the scalar inverse
        dR = self._R[0] - self._R[1]
        self._dR = tuple(float(v) for v in dR.ravel())
        dB = self._B[0] - self._B[1]
        self._dB = (float(dB[0]), float(dB[1]))
        self._tip_scalar = model.kernel.tip_scalar

    # -- geometry ----------------------------------------------------------------------------
    def finger_surfaces(self, p: ArrayLike) -> np.ndarray:
        """Gripping-surface segments of every finger, in the gripper frame.

        Returns
        -------
        numpy.ndarray
            Shape ``(..., F, N, 2, 2)``: finger, link, segment start/end, xy (mm).
        """
        joints = self.model.shape(np.asarray(p, dtype=float)) - self._a0  # (..., N+1, 2) in (u, v)
        seg = np.stack([joints[..., :-1, :], joints[..., 1:, :]], axis=-2)  # (..., N, 2, 2)
        if self.pad_thickness_mm:
            phi = np.deg2rad(self.model.angles(np.asarray(p, dtype=float)))
            normal = np.stack([-np.sin(phi), np.cos(phi)], axis=-1)  # towards the bending side
            seg = seg + self.pad_thickness_mm * normal[..., None, :]
        world = np.einsum("fab,...nsb->...fnsa", self._R, seg) + self._B[:, None, None, :]
        return world

    def fingertips(self, p: ArrayLike) -> np.ndarray:
        """Tip of each finger's gripping surface, shape ``(..., F, 2)`` (mm)."""
        return self.finger_surfaces(p)[..., -1, 1, :]

    # -- openings -----------------------------------------------------------------------------
    def opening(self, p: ArrayLike) -> Opening:
        """Opening level at pressure(s) ``p``: fingertip gap and narrowest gap, in mm.

        Vectorised: ``p`` of any shape gives arrays of that shape. Pressures outside the
        calibrated range warn (or raise, as :meth:`DAKModel.shape` does).
        """
        surfaces = self.finger_surfaces(p)
        tips = surfaces[..., -1, 1, :]
        tip_gap = np.linalg.norm(tips[..., 0, :] - tips[..., 1, :], axis=-1)
        narrow = np.full(tip_gap.shape, np.inf)
        F = len(self.fingers)
        for a in range(F):
            for b in range(a + 1, F):
                narrow = np.minimum(narrow, _polyline_distance(surfaces[..., a, :, :, :], surfaces[..., b, :, :, :]))
        return Opening(tip_gap, narrow)

    def object_size_at_contact(self, p: ArrayLike, level: float | None = None):
        """Size (mm) of the object the fingers touch at contact pressure ``p``: the narrowest gap then.

        Size recognition: the finger bends freely until it meets the object, so at the moment
        of contact the object's width across the fingers equals the free-bending narrowest gap.
        With ``level`` (e.g. 0.95) it returns ``(size, lower, upper)``: the size with its ``level``
        interval (:meth:`opening_band`; a calibrated model's interval covers the measurements).
        """
        if level is None:
            return self.opening(p).narrowest_gap_mm
        return self.opening_band(p, kind="narrowest", alpha=1 - level)

    # -- inverse --------------------------------------------------------------------------------
    def _table(self, kind: Kind):
        if kind not in ("tip", "narrowest"):
            raise ValueError(f"kind must be 'tip' or 'narrowest', not {kind!r}")
        if kind not in self._tables:
            low, high = self.model.pressure_range_bar
            grid = np.linspace(low, high, _TABLE_SIZE)
            op = self.opening(grid)
            width = op.tip_gap_mm if kind == "tip" else op.narrowest_gap_mm
            diffs = np.diff(width)
            if not (np.all(diffs < 0) or np.all(diffs > 0)):
                bad = grid[1:][np.sign(diffs) != np.sign(diffs[0])]
                raise OpeningError(
                    f"the {kind} opening is not monotone over the calibrated range {low:g}-{high:g} bar "
                    f"(it turns near {bad[0]:.3f} bar), so a width does not fix one pressure"
                )
            if kind == "tip":  # exact slopes
                slope = self._tip_gap_and_slope_array(grid)[1]
            else:
                slope = np.gradient(width, grid, edge_order=2)
            increasing = bool(diffs[0] > 0)
            order = slice(None) if increasing else slice(None, None, -1)
            w_sorted = width[order]
            p_sorted = grid[order]
            dpdw = 1.0 / slope[order]
            self._tables[kind] = (w_sorted, p_sorted, dpdw, list(w_sorted), list(p_sorted), list(dpdw))
        return self._tables[kind]

    def reachable_range_mm(self, kind: Kind = "tip") -> tuple[float, float]:
        """Smallest and largest opening over the calibrated pressure range."""
        w = self._table(kind)[0]
        return float(w[0]), float(w[-1])

    def _tip_gap_and_slope(self, p: float) -> tuple[float, float]:
        """Fingertip gap and its derivative d gap / d p, in plain Python (the control-loop path)."""
        u, v, du, dv, phi_r, dphi_r = self._tip_scalar(p)
        t = self.pad_thickness_mm
        if t:
            c_, s_ = math.cos(phi_r), math.sin(phi_r)
            u -= t * s_
            v += t * c_
            du -= t * c_ * dphi_r
            dv -= t * s_ * dphi_r
        # (u, v) is the tip relative to A0, in the finger frame; the gap vector is tip_0 - tip_1
        r00, r01, r10, r11 = self._dR
        gx = self._dB[0] + r00 * u + r01 * v
        gy = self._dB[1] + r10 * u + r11 * v
        dgx = r00 * du + r01 * dv
        dgy = r10 * du + r11 * dv
        gap = math.hypot(gx, gy)
        return gap, (gx * dgx + gy * dgy) / gap

    def pressure_for_opening(
        self, width_mm: ArrayLike, kind: Kind = "tip", confidence: float | None = None
    ) -> np.ndarray | float:
        """The pressure (bar) that brings the opening to ``width_mm``; a float or an array.

        Inverts the opening over the calibrated range: a cubic Hermite interpolant of the
        inverse on a dense table, then one Newton step on the exact opening (tip gap) or a
        secant refinement (narrowest gap). Accurate to about 1e-12 bar for the tip gap.

        With ``confidence`` (e.g. 0.95) it returns instead the pressure at which the opening is at
        least ``width_mm`` with that confidence (:meth:`pressure_for_safe_opening`).

        Raises
        ------
        OpeningError
            If the opening is not monotone over the calibrated range, or a target is NaN,
            negative, or outside the reachable range (the message gives the range).
        """
        if confidence is not None:
            return self.pressure_for_safe_opening(width_mm, confidence, kind)
        w_sorted, p_sorted, dpdw, w_list, p_list, d_list = self._table(kind)
        if isinstance(width_mm, float):
            return self._invert_scalar(width_mm, w_list, p_list, d_list, kind)
        targets = np.asarray(width_mm, dtype=float)
        self._check_targets(targets, w_sorted, kind)
        flat = targets.ravel()
        i = np.clip(np.searchsorted(w_sorted, flat) - 1, 0, len(w_sorted) - 2)
        p = _hermite(flat, w_sorted[i], w_sorted[i + 1], p_sorted[i], p_sorted[i + 1], dpdw[i], dpdw[i + 1])
        p = self._polish(p, flat, kind)
        low, high = self.model.pressure_range_bar
        return np.clip(p, low, high).reshape(targets.shape)

    def _invert_scalar(self, w: float, w_list, p_list, d_list, kind: Kind) -> float:
        lo_w, hi_w = w_list[0], w_list[-1]
        if not lo_w <= w <= hi_w:  # also catches NaN
            self._check_targets(np.array([w]), np.array([lo_w, hi_w]), kind)
        i = bisect.bisect_left(w_list, w) - 1
        i = 0 if i < 0 else (len(w_list) - 2 if i > len(w_list) - 2 else i)
        w0, w1 = w_list[i], w_list[i + 1]
        p = _hermite_scalar(w, w0, w1, p_list[i], p_list[i + 1], d_list[i], d_list[i + 1])
        if kind == "tip":
            gap, slope = self._tip_gap_and_slope(p)
            p -= (gap - w) / slope
        else:
            p = float(self._polish(np.array([p]), np.array([w]), kind)[0])
        low, high = self.model.pressure_range_bar
        return low if p < low else (high if p > high else p)

    def _polish(self, p: np.ndarray, w: np.ndarray, kind: Kind) -> np.ndarray:
        low, high = self.model.pressure_range_bar
        if kind == "tip":
            gap, slope = self._tip_gap_and_slope_array(np.clip(p, low, high))
            return p - (gap - w) / slope
        # narrowest gap: two secant steps on the vectorised opening
        h = 1e-7 * max(high - low, 1.0)
        for _ in range(2):
            q = np.clip(p, low + h, high - h)
            f = self.opening(q).narrowest_gap_mm - w
            df = (self.opening(q + h).narrowest_gap_mm - self.opening(q - h).narrowest_gap_mm) / (2 * h)
            p = q - f / df
        return p

    def _tip_gap_and_slope_array(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u, v, du, dv, c_last, s_last, dphi_last = self.model.kernel.tip_array(p)
        t = self.pad_thickness_mm
        if t:
            u = u - t * s_last
            v = v + t * c_last
            du = du - t * c_last * dphi_last
            dv = dv - t * s_last * dphi_last
        r00, r01, r10, r11 = self._dR
        gx, gy = self._gap_vector(u, v)
        gap = np.hypot(gx, gy)
        return gap, (gx * (r00 * du + r01 * dv) + gy * (r10 * du + r11 * dv)) / gap

    def _gap_vector(self, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The gap vector tip_0 - tip_1 = dB + dR (u, v), for fingertips at (u, v) from A0 in the finger frame."""
        r00, r01, r10, r11 = self._dR
        return self._dB[0] + r00 * u + r01 * v, self._dB[1] + r10 * u + r11 * v

    @property
    def gap_constants(self) -> tuple[tuple[float, float, float, float], tuple[float, float]]:
        """``(dR, dB)``: the gap vector between fingers 0 and 1 is ``dB + dR (u, v)`` (dR row-major)."""
        return self._dR, self._dB

    def inverse_table(self, kind: Kind = "tip") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The inverse opening on the calibrated range: widths (increasing), pressures, d pressure / d width."""
        return self._table(kind)[:3]

    def _check_targets(self, targets: np.ndarray, w_sorted: np.ndarray, kind: Kind) -> None:
        lo, hi = float(w_sorted[0]), float(w_sorted[-1])
        flat = targets.ravel()
        bad = np.flatnonzero(~((flat >= lo) & (flat <= hi)))
        if bad.size == 0:
            return
        i = int(bad[0])
        value = flat[i]
        where = f" (target {i})" if flat.size > 1 else ""
        plo, phi_ = self.model.pressure_range_bar
        if np.isnan(value):
            raise OpeningError(f"target width{where} is NaN")
        if value < 0:
            raise OpeningError(f"target width{where} {value:g} mm is negative")
        raise OpeningError(
            f"target width{where} {value:g} mm is outside the reachable {kind} opening "
            f"{lo:.3f}-{hi:.3f} mm (pressures {plo:g}-{phi_:g} bar)"
        )

    # -- uncertainty ---------------------------------------------------------------------------
    def opening_sd(self, p: ArrayLike, kind: Kind = "tip") -> tuple[np.ndarray, np.ndarray]:
        """Opening (mm) and its predictive standard deviation (mm) at pressure(s) ``p``.

        The angle fits' prediction uncertainty (independent angles, :func:`dak.stats.uncertainty.angle_prediction_sd`)
        carried to the opening to first order; for a calibrated model (:class:`dak.stats.calibration.CalibratedModel`)
        plus its shape error term at the fingertip. Both fingers follow the same model, so a model error moves them
        alike: the error term is taken as fully correlated between the fingers (mirrored), the cautious choice.

        First order: where the narrowest gap is a minimum over several joints (the paper's finger at rest), it
        is not smooth in the angles, and Monte Carlo on the full angle errors spreads about 9% wider than this sd
        (``tests/test_gripper.py``); once the fingers curl the narrowest gap is the tip gap and first order holds.
        """
        from dak.stats.uncertainty import angle_prediction_sd

        pressures = np.atleast_1d(np.asarray(p, dtype=float)).ravel()
        sds = angle_prediction_sd(self.model, pressures)  # (M, N)
        phi = self.model.angles(pressures)
        if kind == "tip":
            width, grad, direction = self._tip_gap_angle_gradient(pressures)
        else:
            eps = 1e-6
            width = np.array([self._width_from_angles(a, kind) for a in phi])
            eye = np.eye(phi.shape[1])
            grad = np.array(
                [
                    [(self._width_from_angles(a + eps * eye[k], kind) - w) / eps for k in range(len(a))]
                    for a, w in zip(phi, width)
                ]
            )
            direction = self._tip_gap_angle_gradient(pressures)[2]  # the error term, projected as at the tip
        var = np.sum((grad * sds) ** 2, axis=-1)
        error = getattr(self.model, "shape_error", None)
        if error is not None:
            s_tip = np.ones(len(pressures))
            E = error.covariance(s_tip, np.deg2rad(phi[:, -1]))  # (M, 2, 2) at the tip, finger frame
            var = var + np.einsum("ma,mab,mb->m", direction, E, direction)
        shape = np.shape(p)
        return width.reshape(shape), np.sqrt(var).reshape(shape)

    def opening_band(
        self, p: ArrayLike, kind: Kind = "tip", alpha: float = 0.05
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Opening with a (1 - alpha) band: ``width -+ z sd`` of :meth:`opening_sd`.

        With a calibrated model (``dak.calibrate(model, markers)``) the band includes the shape error term
        estimated from measured markers and so covers the measurements; with a plain fitted model it covers
        the angle-fit uncertainty only, which notebook 05 shows to be far too narrow.

        Returns
        -------
        width, lower, upper : numpy.ndarray
        """
        from scipy import stats

        width, sd = self.opening_sd(p, kind)
        z = stats.norm.ppf(1 - alpha / 2)
        return width, width - z * sd, width + z * sd

    def _tip_gap_angle_gradient(self, pressures: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Fingertip gap ``(M,)``, its exact gradient in the angles ``(M, N)`` (mm/deg), and the finger-frame
        direction ``(M, 2)`` along which a mirrored tip displacement changes the gap (``dR^T g / |g|``)."""
        phi = np.deg2rad(self.model.angles(pressures))
        L = self.model.kernel.lengths
        c, s = np.cos(phi), np.sin(phi)
        du, dv = -L * s * _kernel.DEG, L * c * _kernel.DEG  # d(u, v) / d phi_k, per degree
        u, v = (L * c).sum(axis=1), (L * s).sum(axis=1)
        t = self.pad_thickness_mm
        if t:
            u, v = u - t * s[:, -1], v + t * c[:, -1]
            du[:, -1] -= t * c[:, -1] * _kernel.DEG
            dv[:, -1] -= t * s[:, -1] * _kernel.DEG
        r00, r01, r10, r11 = self._dR
        gx, gy = self._gap_vector(u, v)
        gap = np.hypot(gx, gy)
        ex, ey = gx / gap, gy / gap
        direction = np.stack([ex * r00 + ey * r10, ex * r01 + ey * r11], axis=-1)
        grad = direction[:, :1] * du + direction[:, 1:] * dv
        return gap, grad, direction

    def pressure_for_safe_opening(
        self, width_mm: ArrayLike, confidence: float, kind: Kind = "tip"
    ) -> np.ndarray | float:
        """The pressure at which the opening is at least ``width_mm`` with probability ``confidence``.

        Where the point estimate (:meth:`pressure_for_opening`) puts the opening at ``width_mm`` exactly, this
        leaves room for the model's error: the one-sided lower bound ``width - z_c sd`` (:meth:`opening_sd`,
        ``z_c`` the normal quantile) equals ``width_mm``. For a fragile object it is the approach pressure that
        does not touch it, with that confidence. Higher confidence leaves more room.

        Raises
        ------
        OpeningError
            If the lower bound is not monotone over the calibrated range, or never reaches ``width_mm`` there.
        """
        from scipy import stats

        if not 0 < confidence < 1:
            raise ValueError(f"confidence must lie strictly between 0 and 1, not {confidence}")
        low, high = self.model.pressure_range_bar
        key = (kind, float(confidence))
        if key not in self._safe_tables:
            grid = np.linspace(low, high, _TABLE_SIZE)
            width, sd = self.opening_sd(grid, kind)
            safe = width - stats.norm.ppf(confidence) * sd
            diffs = np.diff(safe)
            if not (np.all(diffs < 0) or np.all(diffs > 0)):
                raise OpeningError(
                    f"the {confidence:.0%} lower bound of the {kind} opening is not monotone over "
                    f"{low:g}-{high:g} bar, so a width does not fix one pressure"
                )
            order = slice(None) if diffs[0] > 0 else slice(None, None, -1)
            self._safe_tables[key] = (safe[order], grid[order])
        safe_w, safe_p = self._safe_tables[key]
        targets = np.asarray(width_mm, dtype=float)
        flat = targets.ravel()
        bad = np.flatnonzero(~((flat >= safe_w[0]) & (flat <= safe_w[-1])))
        if bad.size:
            raise OpeningError(
                f"target width {flat[bad[0]]:g} mm: the opening is at least that with {confidence:.0%} confidence "
                f"nowhere in {low:g}-{high:g} bar (that bound spans {safe_w[0]:.3f}-{safe_w[-1]:.3f} mm)"
            )
        p = np.interp(flat, safe_w, safe_p)
        z, h = stats.norm.ppf(confidence), 1e-7 * max(high - low, 1.0)
        for _ in range(2):  # secant steps on the bound itself, beyond the table's interpolation
            q = np.clip(p, low, high - h)
            width, sd = self.opening_sd(q, kind)
            width_h, sd_h = self.opening_sd(q + h, kind)
            f, f_h = width - z * sd - flat, width_h - z * sd_h - flat
            p = q - f * h / (f_h - f)
        p = np.clip(p, low, high).reshape(targets.shape)
        return float(p) if np.ndim(width_mm) == 0 else p

    def _width_from_angles(self, phi_deg: np.ndarray, kind: Kind) -> float:
        joints = _kernel.chain(np.deg2rad(phi_deg), self.model.kernel.lengths, (0.0, 0.0))
        seg = np.stack([joints[:-1], joints[1:]], axis=-2)
        if self.pad_thickness_mm:
            r = np.deg2rad(phi_deg)
            seg = seg + self.pad_thickness_mm * np.stack([-np.sin(r), np.cos(r)], axis=-1)[:, None, :]
        world = np.einsum("fab,nsb->fnsa", self._R, seg) + self._B[:, None, None, :]
        if kind == "tip":
            return float(np.linalg.norm(world[0, -1, 1] - world[1, -1, 1]))
        F = len(self.fingers)
        return float(min(_polyline_distance(world[a], world[b]) for a in range(F) for b in range(a + 1, F)))

    # -- tables --------------------------------------------------------------------------------
    def opening_table(self, pressures_bar: ArrayLike) -> pd.DataFrame:
        """Fingertip and narrowest gap at each pressure, with the tip gap's 95 % band when the model has fits.

        Returns
        -------
        pandas.DataFrame
            ``pressure_bar, tip_gap_mm, narrowest_gap_mm[, tip_gap_lower_mm, tip_gap_upper_mm]``.
        """
        import pandas as pd

        grid = np.asarray(pressures_bar, dtype=float)
        opening = self.opening(grid)
        table = pd.DataFrame(
            {"pressure_bar": grid, "tip_gap_mm": opening.tip_gap_mm, "narrowest_gap_mm": opening.narrowest_gap_mm}
        )
        if self.model.fits is not None:
            _, table["tip_gap_lower_mm"], table["tip_gap_upper_mm"] = self.opening_band(grid)
        return table

    def size_recognition(self, contact_pressures_bar: ArrayLike) -> pd.DataFrame:
        """Object size read off the contact pressure (:meth:`object_size_at_contact`), with its 95 % band.

        Returns
        -------
        pandas.DataFrame
            ``contact_pressure_bar, object_size_mm[, size_lower_mm, size_upper_mm]``.
        """
        import pandas as pd

        pressures = np.asarray(contact_pressures_bar, dtype=float)
        table = pd.DataFrame(
            {"contact_pressure_bar": pressures, "object_size_mm": self.object_size_at_contact(pressures)}
        )
        if self.model.fits is not None:
            _, table["size_lower_mm"], table["size_upper_mm"] = self.object_size_at_contact(pressures, level=0.95)
        return table

    def grasp_plan(
        self, objects: Mapping[str, float], clearance_mm: float = 10.0, n_grid: int = 2001, confidence: float = 0.95
    ) -> pd.DataFrame:
        """Approach and contact pressures for objects of known size, with the contact pressure's 95 % range.

        The plan pre-shapes the gripper to the object's size plus ``clearance_mm`` while approaching
        (approach pressure), then raises the pressure until the free fingertip gap equals the size
        (contact pressure). The range of the contact pressure is where the edges of the opening's
        95 % band (:meth:`opening_band`) cross the size; it works whether the opening falls or rises
        with pressure, and is NaN where a band edge never reaches the size in the calibrated range.

        Parameters
        ----------
        objects
            Object name to size (mm) across the fingers.
        clearance_mm
            Extra opening while approaching.
        n_grid
            Pressures on which the band is evaluated.

        Returns
        -------
        pandas.DataFrame
            ``object, size_mm, approach_pressure_bar, contact_pressure_bar[, contact_pressure_low_bar,
            contact_pressure_high_bar, safe_pressure_bar]``, one row per reachable object;
            ``safe_pressure_bar`` is the highest pressure at which the opening is still at least the size
            with probability ``confidence`` (:meth:`pressure_for_safe_opening`; NaN where there is none). Objects the gripper cannot hold
            are left out and listed, with the reason, in ``plan.attrs["unreachable"]``.
        """
        import pandas as pd

        low, high = self.model.pressure_range_bar
        edges = None
        if self.model.fits is not None:
            p_band = np.linspace(low, high, n_grid)
            _, w_lo, w_hi = self.opening_band(p_band)
            edges = [_monotone_inverse(w, p_band) for w in (w_lo, w_hi)]
        rows, unreachable = [], {}
        for name, size in objects.items():
            try:
                approach = self.pressure_for_opening(float(size) + clearance_mm)
                contact = self.pressure_for_opening(float(size))
            except OpeningError as exc:
                unreachable[name] = str(exc)
                continue
            row = {"object": name, "size_mm": size, "approach_pressure_bar": approach, "contact_pressure_bar": contact}
            if edges is not None:
                crossing = [edge(float(size)) for edge in edges]
                row["contact_pressure_low_bar"] = float(np.min(crossing))
                row["contact_pressure_high_bar"] = float(np.max(crossing))
                try:
                    row["safe_pressure_bar"] = self.pressure_for_opening(float(size), confidence=confidence)
                except OpeningError:
                    row["safe_pressure_bar"] = float("nan")
            rows.append(row)
        plan = pd.DataFrame(rows)
        plan.attrs["unreachable"] = unreachable
        return plan


def _monotone_inverse(width: np.ndarray, pressure: np.ndarray):
    """The inverse of a strictly monotone opening curve, by linear interpolation; NaN outside its range."""
    diffs = np.diff(width)
    if not (np.all(diffs < 0) or np.all(diffs > 0)):
        raise OpeningError(
            "the opening band is not monotone over the calibrated range, so a width does not fix one pressure"
        )
    order = slice(None) if diffs[0] > 0 else slice(None, None, -1)
    w, p = width[order], pressure[order]

    def invert(target: float) -> float:
        if not w[0] <= target <= w[-1]:
            return float("nan")
        return float(np.interp(target, w, p))

    return invert


@dataclass(frozen=True)
class Opening:
    """Opening level of a gripper: fingertip gap and narrowest gap between gripping surfaces (mm)."""

    tip_gap_mm: np.ndarray
    narrowest_gap_mm: np.ndarray


def _hermite(x, x0, x1, y0, y1, d0, d1):
    h = x1 - x0
    t = (x - x0) / h
    t2, t3 = t * t, t * t * t
    return (2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * h * d0 + (-2 * t3 + 3 * t2) * y1 + (t3 - t2) * h * d1


def _hermite_scalar(x: float, x0: float, x1: float, y0: float, y1: float, d0: float, d1: float) -> float:
    h = x1 - x0
    t = (x - x0) / h
    t2 = t * t
    t3 = t2 * t
    return (2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * h * d0 + (-2 * t3 + 3 * t2) * y1 + (t3 - t2) * h * d1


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


def _polyline_distance(sa: np.ndarray, sb: np.ndarray) -> np.ndarray:
    """Smallest distance between two sets of segments ``(..., N, 2, 2)``; 0 where they cross."""
    a, b = sa[..., :, None, 0, :], sa[..., :, None, 1, :]
    c, d = sb[..., None, :, 0, :], sb[..., None, :, 1, :]
    dist = np.minimum(
        np.minimum(_point_segment_distance(a, c, d), _point_segment_distance(b, c, d)),
        np.minimum(_point_segment_distance(c, a, b), _point_segment_distance(d, a, b)),
    )
    dist = np.where(_segments_intersect(a, b, c, d), 0.0, dist)
    return dist.min(axis=(-1, -2))
