"""The :class:`Gripper`: fingers on one DAK model, their opening at a pressure, and the pressure for an opening."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from dak.core import kernel
from dak.core.exceptions import OpeningError, UsageError
from dak.core.model import DAKModel
from dak.gripper import planning, uncertainty
from dak.gripper.inverse import InverseTable, check_widths, monotone_order
from dak.gripper.mount import DEFAULT_BASE_GAP_MM, Finger, opposed_pair, pad_segments, pad_tip
from dak.gripper.surfaces import Kind, Opening, OpeningBand, narrowest_gap

if TYPE_CHECKING:
    import pandas as pd

#: pressures on which the opening is tabulated over the calibrated range before it is inverted
TABLE_SIZE = 2049


class ObjectSize(NamedTuple):
    """Size (mm) of the object at contact, with its interval (``None`` when the model carries no fits)."""

    size_mm: np.ndarray
    lower_mm: np.ndarray | None
    upper_mm: np.ndarray | None


class Gripper:
    """A gripper of identical fingers, each following one :class:`~dak.core.model.DAKModel`.

    Parameters
    ----------
    model
        The finger's DAK model (``dak.fit(...)`` or ``dak.load_model(...)``).
    fingers
        Mounts of the fingers; two opposed fingers :func:`opposed_pair` ``(base_gap_mm)`` by default.
    base_gap_mm
        Spacing of the default opposed pair (:data:`~dak.gripper.mount.DEFAULT_BASE_GAP_MM` when not given);
        refused with ``fingers``, whose mounts set the spacing.
    pad_thickness_mm
        Thickness of the gripping pads on the bending side (offset of the gripping surface).
    tip_pair
        The two fingers whose fingertip distance is the **fingertip gap** (the first two by default).
        The **narrowest gap** is always over every pair of fingers.

    Examples
    --------
    >>> import dak
    >>> gripper = dak.Gripper(dak.fit(dak.paper.angles(), dak.paper.geometry()))
    >>> round(gripper.opening(0.6).tip_gap_mm.item(), 1)
    24.4
    """

    def __init__(
        self,
        model: DAKModel,
        fingers: Sequence[Finger] | None = None,
        base_gap_mm: float | None = None,
        pad_thickness_mm: float = 0.0,
        tip_pair: tuple[int, int] = (0, 1),
    ) -> None:
        self.model = model
        if fingers is not None and base_gap_mm is not None:
            raise UsageError(
                "base_gap_mm spaces the default opposed pair; with fingers given, their mounts (Finger.base_mm) set "
                "the spacing: give one or the other"
            )
        gap = DEFAULT_BASE_GAP_MM if base_gap_mm is None else base_gap_mm
        self.base_gap_mm = None if fingers is not None else float(gap)  # an opposed pair's, else None
        self.fingers = tuple(fingers) if fingers is not None else opposed_pair(gap)
        if len(self.fingers) < 2:
            raise UsageError("a gripper needs at least two fingers")
        if pad_thickness_mm < 0:
            raise UsageError(f"pad_thickness_mm must be >= 0, not {pad_thickness_mm:g}")
        a, b = (int(i) for i in tip_pair)
        if a == b or not (0 <= a < len(self.fingers) and 0 <= b < len(self.fingers)):
            raise UsageError(f"tip_pair must name two different fingers of {len(self.fingers)}, not {tip_pair}")
        self.tip_pair = (a, b)
        self.pad_thickness_mm = float(pad_thickness_mm)
        self._R = np.stack([f.rotation() for f in self.fingers])  # (F, 2, 2)
        self._B = np.array([f.base_mm for f in self.fingers], dtype=float)  # (F, 2)
        self._a0 = np.asarray(model.geometry.base_mm, dtype=float)
        self._inverses: dict[str, InverseTable] = {}
        self._safe: dict[tuple[str, float], uncertainty.SafeOpening] = {}
        # plain-Python constants of the gap vector between the tip pair, for the scalar inverse
        self._dR = tuple(float(v) for v in (self._R[a] - self._R[b]).ravel())
        dB = self._B[a] - self._B[b]
        self._dB = (float(dB[0]), float(dB[1]))
        self._tip_scalar = model.kernel.tip_scalar
        self._branch_grippers: dict[str, Gripper] = {}

    def for_branch(self, branch: str | None) -> Gripper:
        """This gripper on one branch of a model with two (``"inflate"``, ``"deflate"``); ``None``: this one.

        The same fingers and pads; the fingers follow that branch's curves.

        Raises
        ------
        DataError
            For a branch the model does not hold.
        """
        model = self.model.branch_model(branch)
        if model is self.model:
            return self
        if branch not in self._branch_grippers:
            gripper = Gripper(model, self.fingers, pad_thickness_mm=self.pad_thickness_mm, tip_pair=self.tip_pair)
            self._branch_grippers[branch] = gripper
        return self._branch_grippers[branch]

    # -- geometry ----------------------------------------------------------------------------
    def finger_surfaces(self, pressure_bar: ArrayLike) -> np.ndarray:
        """Gripping-surface segments of every finger, in the gripper frame.

        Returns
        -------
        numpy.ndarray
            Shape ``(..., F, N, 2, 2)``: finger, link, segment start/end, xy (mm).
        """
        pressure_bar = np.asarray(pressure_bar, dtype=float)
        joints = self.model.shape(pressure_bar) - self._a0  # (..., N+1, 2) in (u, v)
        seg = np.stack([joints[..., :-1, :], joints[..., 1:, :]], axis=-2)  # (..., N, 2, 2)
        if self.pad_thickness_mm:
            seg = pad_segments(seg, np.deg2rad(self.model.angles(pressure_bar)), self.pad_thickness_mm)
        return self._place(seg)

    def _place(self, seg: np.ndarray) -> np.ndarray:
        """Finger-frame segments ``(..., N, 2, 2)`` placed at every mount: ``(..., F, N, 2, 2)``."""
        return np.einsum("fab,...nsb->...fnsa", self._R, seg) + self._B[:, None, None, :]

    def fingertips(self, pressure_bar: ArrayLike) -> np.ndarray:
        """Tip of each finger's gripping surface, shape ``(..., F, 2)`` (mm)."""
        return self.finger_surfaces(pressure_bar)[..., -1, 1, :]

    def gap_vector(self, u: ArrayLike, v: ArrayLike) -> tuple[ArrayLike, ArrayLike]:
        """The gap vector between the tip pair, ``dB + dR (u, v)``, for fingertips at ``(u, v)`` from A0 (finger frame)."""
        r00, r01, r10, r11 = self._dR
        return self._dB[0] + r00 * u + r01 * v, self._dB[1] + r10 * u + r11 * v

    @property
    def gap_constants(self) -> tuple[tuple[float, float, float, float], tuple[float, float]]:
        """``(dR, dB)``: the gap vector between the tip pair is ``dB + dR (u, v)`` (dR row-major)."""
        return self._dR, self._dB

    # -- openings -----------------------------------------------------------------------------
    def opening(self, pressure_bar: ArrayLike, branch: str | None = None) -> Opening:
        """Opening level at ``pressure_bar``: fingertip gap and narrowest gap, in mm.

        Vectorised: ``pressure_bar`` of any shape gives arrays of that shape. Pressures outside the
        calibrated range warn (or raise, as :meth:`DAKModel.shape` does). ``branch`` picks a branch
        of a model with two (the default branch, the inflation's, without it).
        """
        if branch is not None:
            return self.for_branch(branch).opening(pressure_bar)
        surfaces = self.finger_surfaces(pressure_bar)
        a, b = self.tip_pair
        tip_gap = np.linalg.norm(surfaces[..., a, -1, 1, :] - surfaces[..., b, -1, 1, :], axis=-1)
        return Opening(tip_gap, narrowest_gap(surfaces))

    def width_from_angles(self, phi_deg: np.ndarray, kind: Kind) -> float:
        """The opening for one set of absolute angles ``phi_deg`` (deg), as :meth:`opening` gives it for a pressure."""
        phi = np.deg2rad(phi_deg)
        joints = kernel.chain(phi, self.model.kernel.lengths, (0.0, 0.0))
        seg = pad_segments(np.stack([joints[:-1], joints[1:]], axis=-2), phi, self.pad_thickness_mm)
        world = self._place(seg)
        if kind == "tip":
            a, b = self.tip_pair
            return float(np.linalg.norm(world[a, -1, 1] - world[b, -1, 1]))
        return float(narrowest_gap(world))

    def object_size_at_contact(self, pressure_bar: ArrayLike, confidence: float = 0.95) -> ObjectSize:
        """Size (mm) of the object the fingers touch at contact pressure ``pressure_bar``: the narrowest gap then.

        Size recognition: the finger bends freely until it meets the object, so at the moment
        of contact the object's width across the fingers equals the free-bending narrowest gap.
        The ``confidence`` interval (:meth:`opening_band`) comes with it when the model carries its fits
        (a calibrated model's interval covers the measurements); else its bounds are ``None``.
        """
        if self.model.fits is None:
            return ObjectSize(self.opening(pressure_bar).narrowest_gap_mm, None, None)
        return ObjectSize(*self.opening_band(pressure_bar, kind="narrowest", confidence=confidence))

    # -- inverse --------------------------------------------------------------------------------
    def _inverse(self, kind: Kind, advise: bool = True) -> InverseTable:
        if kind not in ("tip", "narrowest"):
            raise UsageError(f"kind must be 'tip' or 'narrowest', not {kind!r}")
        if kind not in self._inverses:
            low, high = self.model.pressure_range_bar
            grid = np.linspace(low, high, TABLE_SIZE)
            op = self.opening(grid)
            width = op.tip_gap_mm if kind == "tip" else op.narrowest_gap_mm
            if kind == "narrowest":
                # a finger that first bends a fraction of a degree outward (a fitted b0 just below zero) leaves the
                # narrowest gap at the bases' distance for the first pressures: that plateau at rest is not a
                # turn; the table starts at its last pressure, which the plateau's width inverts to
                flat = np.abs(np.diff(width)) <= 1e-9
                start = int(np.argmin(flat)) if flat[0] and not flat.all() else 0
                grid, width = grid[start:], width[start:]
            try:
                order = monotone_order(width, grid, f"the {kind} opening")
            except OpeningError as exc:
                raise OpeningError(str(exc) + (self._mount_advice() if advise else "")) from None
            slope = self._tip_gap_and_slope_array(grid)[1] if kind == "tip" else np.gradient(width, grid, edge_order=2)
            self._inverses[kind] = InverseTable(width[order], grid[order], 1.0 / slope[order])
        return self._inverses[kind]

    def _mount_advice(self) -> str:
        """For an opposed pair whose opening turns: which base gaps keep both openings monotone."""
        if self.base_gap_mm is None:
            return ""
        smallest = smallest_base_gap_mm(self.model, self.pad_thickness_mm)
        if smallest is None:
            return (
                f"; no base gap helps (this one is {self.base_gap_mm:g} mm): even fingers too far apart to meet "
                "open and close again, because a finger's reach towards the other does not grow over the whole range"
            )
        return (
            f"; at a {self.base_gap_mm:g} mm base gap the fingers meet or cross: a base gap of "
            f"{math.ceil(smallest):g} mm or more keeps the opening monotone"
        )

    def is_monotone(self) -> bool:
        """Whether both openings (fingertip and narrowest gap) change one way over the calibrated range."""
        try:
            self._inverse("tip", advise=False), self._inverse("narrowest", advise=False)
        except OpeningError:
            return False
        return True

    def reachable_range_mm(self, kind: Kind = "tip") -> tuple[float, float]:
        """Smallest and largest opening over the calibrated pressure range."""
        table = self._inverse(kind)
        return table.low_mm, table.high_mm

    def inverse_table(self, kind: Kind = "tip") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The inverse opening on the calibrated range: widths (increasing), pressures, d pressure / d width."""
        table = self._inverse(kind)
        return table.widths_mm, table.pressures_bar, table.dp_dw

    def _tip_gap_and_slope(self, p: float) -> tuple[float, float]:
        """Fingertip gap and its derivative d gap / d p, in plain Python (the control-loop path)."""
        u, v, du, dv, phi_r, dphi_r = self._tip_scalar(p)
        u, v, du, dv = pad_tip(u, v, du, dv, math.cos(phi_r), math.sin(phi_r), dphi_r, self.pad_thickness_mm)
        r00, r01, r10, r11 = self._dR
        gx, gy = self.gap_vector(u, v)
        gap = math.hypot(gx, gy)
        return gap, (gx * (r00 * du + r01 * dv) + gy * (r10 * du + r11 * dv)) / gap

    def _tip_gap_and_slope_array(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u, v, du, dv, c_last, s_last, dphi_last = self.model.kernel.tip_array(p)
        u, v, du, dv = pad_tip(u, v, du, dv, c_last, s_last, dphi_last, self.pad_thickness_mm)
        r00, r01, r10, r11 = self._dR
        gx, gy = self.gap_vector(u, v)
        gap = np.hypot(gx, gy)
        return gap, (gx * (r00 * du + r01 * dv) + gy * (r10 * du + r11 * dv)) / gap

    def pressure_for_opening(
        self, width_mm: ArrayLike, kind: Kind = "tip", confidence: float | None = None, branch: str | None = None
    ) -> np.ndarray | float:
        """The pressure (bar) that brings the opening to ``width_mm``: a ``float`` for one width, else an array.

        Inverts the opening over the calibrated range: a cubic Hermite spline of the inverse
        (:class:`scipy.interpolate.CubicHermiteSpline`) on a dense table, then one Newton step on
        the exact opening (tip gap) or two secant steps (narrowest gap). Accurate to about 1e-12
        bar for the tip gap. A width within :data:`~dak.gripper.inverse.EDGE_MM` (1e-9 mm) of an end of the
        reachable range is that end, so that the opening at any calibrated pressure, the ends included, inverts
        whichever arithmetic path (and CPU kernel) computed it. One width (a Python or numpy scalar, or a 0-d array) takes a plain-Python
        path for control loops and gives a ``float``; an array of widths gives an array of its shape.

        With ``confidence`` (e.g. 0.95) it returns instead the pressure at which the opening is at
        least ``width_mm`` with that confidence (:meth:`pressure_for_safe_opening`), with the same types.

        With ``branch`` (``"inflate"`` or ``"deflate"``) it inverts that branch of a model fitted on a video
        sweep: a controller that deflates to an opening uses ``branch="deflate"``. Without it, the model's
        default branch (the inflation's).

        Raises
        ------
        OpeningError
            If the opening is not monotone over the calibrated range, or a target is NaN,
            negative, or outside the reachable range (the message gives the range).
        """
        if branch is not None:
            return self.for_branch(branch).pressure_for_opening(width_mm, kind, confidence)
        if confidence is not None:
            return self.pressure_for_safe_opening(width_mm, kind, confidence)
        table = self._inverse(kind)
        low, high = self.model.pressure_range_bar
        if np.ndim(width_mm) == 0:
            w = float(width_mm)
            if not table.low_mm <= w <= table.high_mm:  # also catches NaN
                w = float(table.at_edges(w))  # a reached end, computed on another path, is still reached
                check_widths(np.array([w]), table.low_mm, table.high_mm, f"{kind} opening", (low, high))
            p = table.scalar(w)
            if kind == "tip":
                gap, slope = self._tip_gap_and_slope(p)
                p -= (gap - w) / slope
            else:
                p = float(self._polish(np.array([p]), np.array([w]), kind)[0])
            return low if p < low else (high if p > high else p)
        targets = table.at_edges(np.asarray(width_mm, dtype=float))
        check_widths(targets, table.low_mm, table.high_mm, f"{kind} opening", (low, high))
        flat = targets.ravel()
        p = self._polish(table(flat), flat, kind)
        return np.clip(p, low, high).reshape(targets.shape)

    def _polish(self, p: np.ndarray, w: np.ndarray, kind: Kind) -> np.ndarray:
        low, high = self.model.pressure_range_bar
        if kind == "tip":
            gap, slope = self._tip_gap_and_slope_array(np.clip(p, low, high))
            return p - (gap - w) / slope
        h = 1e-7 * max(high - low, 1.0)
        for _ in range(2):  # narrowest gap: two secant steps on the vectorised opening
            q = np.clip(p, low + h, high - h)
            f = self.opening(q).narrowest_gap_mm - w
            df = (self.opening(q + h).narrowest_gap_mm - self.opening(q - h).narrowest_gap_mm) / (2 * h)
            with np.errstate(divide="ignore", invalid="ignore"):  # on the plateau at rest the gap does not move
                p = np.where(df != 0, q - f / np.where(df != 0, df, 1.0), q)
        return p

    # -- uncertainty ---------------------------------------------------------------------------
    def opening_sd(self, pressure_bar: ArrayLike, kind: Kind = "tip") -> tuple[np.ndarray, np.ndarray]:
        """Opening (mm) and its predictive standard deviation (mm) at ``pressure_bar``.

        The angle fits' prediction uncertainty (independent angles, :func:`dak.stats.uncertainty.angle_prediction_sd`)
        carried to the opening to first order; for a calibrated model (:class:`dak.stats.calibration.ShapeErrorModel`)
        plus its shape error term at the fingertip. Both fingers follow the same model, so a model error moves them
        alike: the error term is taken as fully correlated between the fingers (mirrored), the cautious choice.

        First order: where the narrowest gap is a minimum over several joints (the paper's finger at rest), it
        is not smooth in the angles, and Monte Carlo on the full angle errors spreads about 9% wider than this sd
        (``tests/test_gripper.py``); once the fingers curl the narrowest gap is the tip gap and first order holds.
        """
        return uncertainty.opening_sd(self, pressure_bar, kind)

    def opening_band(self, pressure_bar: ArrayLike, kind: Kind = "tip", confidence: float = 0.95) -> OpeningBand:
        """Opening with a ``confidence`` band: ``width, width - z sd, width + z sd`` of :meth:`opening_sd`, as an
        :class:`~dak.gripper.surfaces.OpeningBand`.

        With a calibrated model (``dak.with_shape_error(model, markers)``) the band includes the shape error term
        estimated from measured markers and so covers the measurements; with a plain fitted model it covers
        the angle-fit uncertainty only, which notebook 05 shows to be far too narrow.
        """
        return uncertainty.opening_band(self, pressure_bar, kind, confidence)

    def pressure_for_safe_opening(
        self, width_mm: ArrayLike, kind: Kind = "tip", confidence: float = 0.95, branch: str | None = None
    ) -> np.ndarray | float:
        """The pressure at which the opening is at least ``width_mm`` with probability ``confidence``.

        The arguments are :meth:`pressure_for_opening`'s, in its order; ``branch`` picks a branch of a model
        with two, as there.

        Where the point estimate (:meth:`pressure_for_opening`) puts the opening at ``width_mm`` exactly, this
        leaves room for the model's error: the one-sided lower bound ``width - z_c sd`` (:meth:`opening_sd`,
        ``z_c`` the normal quantile) equals ``width_mm``. For a fragile object it is the approach pressure that
        does not touch it, with that confidence. Higher confidence leaves more room. A ``float`` for one width.

        Raises
        ------
        OpeningError
            If the lower bound is not monotone over the calibrated range, or never reaches ``width_mm`` there.
        """
        if branch is not None:
            return self.for_branch(branch).pressure_for_safe_opening(width_mm, kind, confidence)
        key = (kind, float(confidence))
        if key not in self._safe:
            self._safe[key] = uncertainty.SafeOpening(self, confidence, kind)
        return self._safe[key](width_mm)

    # -- tables --------------------------------------------------------------------------------
    def opening_table(self, pressure_bar: ArrayLike) -> pd.DataFrame:
        """Fingertip and narrowest gap at each pressure, with the tip gap's 95 % band when the model has fits.

        Returns
        -------
        pandas.DataFrame
            ``pressure_bar, tip_gap_mm, narrowest_gap_mm[, tip_gap_lower_mm, tip_gap_upper_mm]``.
        """
        return planning.opening_table(self, pressure_bar)

    def size_recognition(self, contact_pressures_bar: ArrayLike) -> pd.DataFrame:
        """Object size read off the contact pressure (:meth:`object_size_at_contact`), with its 95 % band.

        Returns
        -------
        pandas.DataFrame
            ``contact_pressure_bar, object_size_mm[, size_lower_mm, size_upper_mm]``.
        """
        return planning.size_recognition(self, contact_pressures_bar)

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
        confidence
            The confidence of ``safe_pressure_bar``.

        Returns
        -------
        pandas.DataFrame
            ``object, size_mm, approach_pressure_bar, contact_pressure_bar[, contact_pressure_low_bar,
            contact_pressure_high_bar, safe_pressure_bar]``, one row per reachable object;
            ``safe_pressure_bar`` is the highest pressure at which the opening is still at least the size
            with probability ``confidence`` (:meth:`pressure_for_safe_opening`; NaN where there is none).
            Objects the gripper cannot hold are left out and listed, with the reason, in
            ``plan.attrs["unreachable"]``.
        """
        return planning.grasp_plan(self, objects, clearance_mm, n_grid, confidence)


def smallest_base_gap_mm(model: DAKModel, pad_thickness_mm: float = 0.0, tolerance_mm: float = 0.01) -> float | None:
    """The smallest base gap (mm) of two opposed fingers (:func:`dak.gripper.mount.opposed_pair`) for which both
    openings, the fingertip gap and the narrowest gap, change one way over the calibrated range, or ``None``.

    Two fingers too close meet, or cross, as they bend, and their opening then falls and rises again, so an opening
    no longer fixes one pressure. Farther apart they never meet, and the opening is monotone as long as each
    fingertip moves one way towards the middle; when it turns back (a finger curling past its tip's furthest
    reach), no gap helps, and this returns ``None``. Found by bisection, to ``tolerance_mm``, between a gap of
    0 and twice the finger's length plus its pads (at which the fingers cannot meet).
    """
    reach = 2 * (float(np.sum(model.kernel.lengths)) + pad_thickness_mm + float(np.hypot(*model.geometry.base_mm)))
    high = reach + 1.0

    def works(gap: float) -> bool:
        return Gripper(model, base_gap_mm=gap, pad_thickness_mm=pad_thickness_mm).is_monotone()

    if not works(high):
        return None
    low = 0.0
    while high - low > tolerance_mm:
        middle = 0.5 * (low + high)
        low, high = (low, middle) if works(middle) else (middle, high)
    return high


@dataclass(frozen=True)
class ReportGripper:
    """The gripper a report shows for one finger's model, decided once (:func:`report_gripper`), with why."""

    gripper: Gripper | None  #: None: the report shows no gripper
    lines: tuple[str, ...]  #: what the report says about the choice, one sentence a line

    def summary(self) -> list[str]:
        """:attr:`lines`, then the gripper's base gap and the fingertip and narrowest gaps it reaches (mm)."""
        if self.gripper is None:
            return list(self.lines)
        g = self.gripper
        return [
            *self.lines,
            f"base gap: {g.base_gap_mm} mm",
            f"fingertip gap reachable: {[round(v, 2) for v in g.reachable_range_mm('tip')]} mm",
            f"narrowest gap reachable: {[round(v, 2) for v in g.reachable_range_mm('narrowest')]} mm",
        ]


def report_gripper(model: DAKModel, base_gap_mm: float | None = None) -> ReportGripper:
    """The two-finger gripper every page of a report shows, or none, and the sentences that say why.

    ``base_gap_mm`` given (``dak report --gripper-base-gap-mm``) is taken as it is. Without it, the fingers are mounted
    :data:`~dak.gripper.mount.DEFAULT_BASE_GAP_MM` apart; where they would meet or cross there, at the smallest 5 mm
    step that keeps the opening monotone (:func:`smallest_base_gap_mm`); where no gap does (a finger curls back over
    its range), there is no gripper. Notebooks 07 and 08 both call this, so that they never disagree.
    """
    if base_gap_mm is not None:
        return ReportGripper(Gripper(model, base_gap_mm=base_gap_mm), ())
    gripper = Gripper(model, base_gap_mm=DEFAULT_BASE_GAP_MM)
    if gripper.is_monotone():
        return ReportGripper(gripper, ())
    smallest = smallest_base_gap_mm(model)
    if smallest is None:
        reason = "a finger's opening turns back over the calibrated range, so an opening does not fix one pressure"
        try:
            gripper.reachable_range_mm("tip"), gripper.reachable_range_mm("narrowest")
        except OpeningError as exc:
            reason = str(exc)
        return ReportGripper(None, (f"No gripper in this report: {reason}.",))
    gap = 5 * math.ceil(smallest / 5)
    return ReportGripper(
        Gripper(model, base_gap_mm=gap),
        (
            f"At {DEFAULT_BASE_GAP_MM:g} mm the fingers meet or cross; this report mounts them {gap:g} mm apart, the",
            f"smallest 5 mm step at or above {smallest:.1f} mm that keeps the opening monotone.",
        ),
    )
