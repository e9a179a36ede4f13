"""Finding the markers in a photograph and mapping them to the actuator frame (Figure 9b-d).

Three steps, each on scikit-image:

1. **Detect** (:func:`detect`): the markers are the discs that differ most from their surroundings in
   the stated appearance (darker, brighter, or a colour). A local threshold (``threshold_local``)
   finds candidate blobs whatever the illumination gradient; ``regionprops`` keeps the round, solid
   ones of one size; each centre is the intensity-weighted centroid of its disc against the level of
   a ring around it, to a small fraction of a pixel.
2. **Identify** (:func:`identify`): which disc is R, A0, A1, ..., AN follows from the geometry alone,
   not from where the discs lie in the image: the chain R-A0-A1-...-AN whose consecutive distances are,
   up to one scale, ``|R - A0|`` and the link lengths ``l1..lN``. Every start (R, A0) is tried and the
   chain followed greedily; the best match wins. This holds in any orientation and past 90 deg of curl.
3. **Transform** (:func:`to_frame`): one similarity per image (the paper's scale factor f_k, a rotation
   and a translation), fixed by R and A0, whose coordinates are known. The alternative, a least-squares
   scale from the link lengths, would make the measurement assume the rigid-link model it is meant to
   test; the chain's link-length residuals (measured chord minus l_i) are reported instead, and a
   misplaced marker or a wrong geometry shows there. Notebook 09 gives the error of both choices.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dak.core.exceptions import DataError
from dak.core.geometry import Geometry

#: round and solid enough to be a printed disc seen square-on
MIN_SOLIDITY = 0.9
MAX_ECCENTRICITY = 0.6
#: a blob whose diameter is off the median candidate's by more than this fraction is not a marker
SIZE_TOLERANCE = 0.35
#: the stated marker diameter must match the detected one within this fraction, once the scale is known
DIAMETER_TOLERANCE = 0.3


@dataclass(frozen=True)
class Frame:
    """How a photograph relates to the actuator frame (``FRAME.json``).

    Attributes
    ----------
    reference_mm
        R, the marker on the fixed base, in the actuator frame.
    diameter_mm
        The markers' diameter.
    appearance
        ``"dark"``, ``"bright"`` or an RGB colour (0..1 or 0..255).
    mirror
        True when the camera sees the bending plane from the other side.
    """

    reference_mm: tuple[float, float]
    diameter_mm: float
    appearance: str | tuple[float, float, float] = "dark"
    mirror: bool = False


def frame_from_dict(raw: Any, source: str | Path | None = None) -> Frame:
    """Validate a ``FRAME.json`` document."""
    if not isinstance(raw, dict):
        raise DataError("the frame must be a JSON object with 'reference_mm' and 'marker'", source)
    ref = raw.get("reference_mm")
    if not (isinstance(ref, list) and len(ref) == 2 and all(_number(v) for v in ref)):
        raise DataError("'reference_mm' must be a list of two finite numbers [x, y]", source)
    marker = raw.get("marker")
    if not isinstance(marker, dict):
        raise DataError("missing object 'marker' with 'diameter_mm' and 'appearance'", source)
    d = marker.get("diameter_mm")
    if not _number(d) or d <= 0:
        raise DataError(f"'marker.diameter_mm' must be a positive number, not {d!r}", source)
    look = marker.get("appearance", "dark")
    if isinstance(look, list):
        if len(look) != 3 or not all(_number(v) and v >= 0 for v in look):
            raise DataError(f"'marker.appearance' colour must be three numbers [r, g, b], not {look!r}", source)
        scale = 255.0 if max(look) > 1 else 1.0
        look = tuple(float(v) / scale for v in look)
    elif look not in ("dark", "bright"):
        raise DataError(f'\'marker.appearance\' must be "dark", "bright" or [r, g, b], not {look!r}', source)
    mirror = raw.get("mirror", False)
    if not isinstance(mirror, bool):
        raise DataError(f"'mirror' must be true or false, not {mirror!r}", source)
    return Frame((float(ref[0]), float(ref[1])), float(d), look, mirror)


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def read_image(path: str | Path) -> np.ndarray:
    """A PNG, JPEG or TIFF (8 or 16 bit, grey or colour) as floats in 0..1; a clear error if unreadable."""
    from skimage import io, util

    path = Path(path)
    if not path.exists():
        raise DataError("image not found", path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # imageio's plugin probing on a file it cannot read
            image = io.imread(path)
    except Exception as exc:  # noqa: BLE001 - every decoder's own exception becomes one clear line
        raise DataError(
            f"cannot read the image ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})", path
        ) from None
    if image.ndim == 3 and image.shape[-1] == 4:
        image = image[..., :3]
    if image.ndim not in (2, 3) or min(image.shape[:2]) < 16:
        raise DataError(f"not a photograph (array of shape {image.shape})", path)
    return util.img_as_float(image)


def _score(image: np.ndarray, appearance) -> np.ndarray:
    """How much each pixel looks like a marker: 1 for a perfect marker pixel, lower elsewhere."""
    grey = image.mean(axis=-1) if image.ndim == 3 else image
    if appearance == "dark":
        return 1.0 - grey
    if appearance == "bright":
        return grey
    if image.ndim != 3:
        raise ValueError("a coloured marker needs a colour photograph")
    return 1.0 - np.linalg.norm(image - np.asarray(appearance), axis=-1) / np.sqrt(3)


@dataclass(frozen=True)
class Detection:
    """A disc found in the photograph: centre ``(u, v)`` and radius, in pixels."""

    u_px: float
    v_px: float
    radius_px: float


def detect(image: np.ndarray, appearance="dark") -> list[Detection]:
    """Every round, solid disc of the common marker size, with its sub-pixel centre (Figure 9b-c)."""
    from skimage import filters, measure

    score = _score(image, appearance)
    block = max(51, (max(score.shape) // 8) | 1)  # wider than any marker, narrower than the lighting gradient
    candidates = score > filters.threshold_local(score, block, method="mean", offset=-0.12)
    discs = []
    for region in measure.regionprops(measure.label(candidates)):
        if region.area < 20:
            continue
        if _is_disc(region):
            discs.append(region)
            continue
        # a marker on a mid-grey part (the clamp) can merge with it: split the blob at its own mid level
        top, left = region.bbox[:2]
        inside = score[region.slice][region.image]
        level = (np.percentile(inside, 99) + np.median(inside)) / 2
        for sub in measure.regionprops(measure.label(region.image & (score[region.slice] > level))):
            if sub.area >= 20 and _is_disc(sub):
                discs.append(_Shifted(sub, top, left))
    if not discs:
        return []
    diameters = np.array([r.equivalent_diameter_area for r in discs])
    typical = np.median(diameters)
    found = []
    for region, diameter in zip(discs, diameters):
        if abs(diameter / typical - 1) > SIZE_TOLERANCE:
            continue
        found.append(_refine(score, region.centroid, diameter / 2))
    return found


def _is_disc(region) -> bool:
    return region.solidity >= MIN_SOLIDITY and region.eccentricity <= MAX_ECCENTRICITY


class _Shifted:
    """A region found inside another's bounding box, with its centroid in the whole image's coordinates."""

    def __init__(self, region, top: int, left: int) -> None:
        self.equivalent_diameter_area = region.equivalent_diameter_area
        self.centroid = (region.centroid[0] + top, region.centroid[1] + left)


def _refine(score: np.ndarray, centroid_rc, radius: float, iterations: int = 3) -> Detection:
    """The disc's centre as the centroid of its coverage, with the background measured direction by direction.

    A marker on the strain-limiting layer has the finger's body on one side and the backdrop (or the
    clamp) on the other. Each pixel's coverage is its level between the background in its own
    direction (a ring at 1.5-1.9 radii, in angular sectors) and the disc's plateau, so the sides'
    different backgrounds do not pull the centroid; the blurred edge still carries the sub-pixel position.
    """
    r0, c0 = centroid_rc
    half = int(math.ceil(2.2 * radius)) + 2
    top, left = max(int(r0) - half, 0), max(int(c0) - half, 0)
    window = score[top : int(r0) + half + 1, left : int(c0) + half + 1]
    rr, cc = np.mgrid[top : top + window.shape[0], left : left + window.shape[1]]
    sectors = 16
    alpha = np.zeros_like(window)
    for _ in range(iterations):
        dist = np.hypot(rr - r0, cc - c0)
        sector = ((np.arctan2(rr - r0, cc - c0) + np.pi) / (2 * np.pi) * sectors).astype(int) % sectors
        inner = dist < 0.5 * radius
        peak = float(np.median(window[inner])) if inner.any() else float(window.max())
        ring = (dist > 1.5 * radius) & (dist < 1.9 * radius)
        overall = float(np.median(window[ring])) if ring.any() else float(window.min())
        background = np.array(
            [
                np.median(window[ring & (sector == k)]) if np.any(ring & (sector == k)) else overall
                for k in range(sectors)
            ]
        )
        bg = background[sector]
        alpha = np.clip((window - bg) / np.maximum(peak - bg, 1e-6), 0.0, 1.0) * (dist < 1.35 * radius)
        total = float(alpha.sum())
        if not total > 0:  # nothing above the background (a flat window): keep the region's own centroid
            break
        r0, c0 = float((alpha * rr).sum() / total), float((alpha * cc).sum() / total)
    return Detection(c0, r0, float(math.sqrt(max(float(alpha.sum()), 0.0) / math.pi)))


def identify(detections: list[Detection], geometry: Geometry, frame: Frame, source=None) -> list[Detection]:
    """Order the discs as R, A0, A1..AN from the geometry (orientation- and curl-independent).

    Raises
    ------
    DataError
        If there are not exactly N + 2 discs (one hidden, or an extra one).
    """
    n = geometry.n_chambers
    if len(detections) != n + 2:
        raise DataError(
            f"found {len(detections)} markers, expected {n + 2} (R, A0..A{n}){_count_reason(len(detections), n + 2)}",
            source,
        )
    pts = np.array([[d.u_px, d.v_px] for d in detections])
    dist = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    lengths = np.r_[np.hypot(*(np.subtract(frame.reference_mm, geometry.base_mm))), geometry.lengths_array()]
    best, best_cost = None, np.inf
    for r in range(len(pts)):
        for a0 in range(len(pts)):
            if a0 == r:
                continue
            scale = dist[r, a0] / lengths[0]
            chain, used, cost = [r, a0], {r, a0}, 0.0
            for length in lengths[1:]:
                rest = [k for k in range(len(pts)) if k not in used]
                k = min(rest, key=lambda k: abs(dist[chain[-1], k] - scale * length))
                cost += ((dist[chain[-1], k] - scale * length) / (scale * length)) ** 2
                chain.append(k)
                used.add(k)
            if cost < best_cost:
                best, best_cost = chain, cost
    return [detections[k] for k in best]


def _count_reason(found: int, expected: int) -> str:
    """What a wrong marker count means, with the count: ``": 4 are extra"``, ``": 1 is hidden or out of the picture"``."""
    if found > expected:
        extra = found - expected
        return f": {extra} {'is' if extra == 1 else 'are'} extra (spots of the markers' size and colour)"
    missing = expected - found
    return f": {missing} {'is' if missing == 1 else 'are'} hidden, out of the picture or not distinct enough"


@dataclass(frozen=True)
class Measurement:
    """One photograph measured: the markers in the actuator frame, and what the measurement saw."""

    joints_mm: np.ndarray  # A0..AN, (N + 1, 2)
    reference_px: Detection
    chain_px: list[Detection]  # A0..AN
    scale_px_per_mm: float
    link_residual_mm: np.ndarray  # chord A_{i-1}A_i minus l_i, (N,)
    similarity: tuple[complex, complex, bool]  # a, b, mirror of  u - i v = a m(x + i y) + b

    def to_pixels(self, points_mm: np.ndarray) -> np.ndarray:
        """Actuator-frame points ``(..., 2)`` back to image ``(u, v)``: the inverse of the measurement's map."""
        a, b, mirror = self.similarity
        p = np.asarray(points_mm, dtype=float)
        z = p[..., 0] + 1j * p[..., 1]
        z = a * (-np.conj(z) if mirror else z) + b
        return np.stack([z.real, -z.imag], axis=-1)

    @property
    def angles_deg(self) -> np.ndarray:
        """phi_i: the direction of A_{i-1} -> A_i (deg), continuous past +-180 deg."""
        d = np.diff(self.joints_mm, axis=0)
        return np.rad2deg(np.unwrap(np.arctan2(d[:, 1], d[:, 0])))


def to_frame(chain: list[Detection], geometry: Geometry, frame: Frame, scale: str = "reference") -> Measurement:
    """The similarity that puts R and A0 at their known coordinates, applied to every marker (Figure 9d).

    Parameters
    ----------
    chain
        R, A0..AN as :func:`identify` orders them.
    scale
        ``"reference"`` (the default): f_k from R and A0 alone; ``"links"``: f_k by least squares from the
        chord lengths against l_1..l_N (the rotation and A0 still from R and A0).
    """
    z = np.array([d.u_px - 1j * d.v_px for d in chain])  # image with y up
    mirror = (lambda p: -np.conj(p)) if frame.mirror else (lambda p: p)
    R, A0 = complex(*frame.reference_mm), complex(*geometry.base_mm)
    a = (z[0] - z[1]) / (mirror(R) - mirror(A0))
    if scale == "links":
        chords = np.abs(np.diff(z[1:]))
        lengths = geometry.lengths_array()
        a = a / abs(a) * float(chords @ lengths / (lengths @ lengths))
    elif scale != "reference":
        raise ValueError(f"scale must be 'reference' or 'links', not {scale!r}")
    b = z[1] - a * mirror(A0)
    p = mirror((z[1:] - b) / a)
    joints = np.stack([p.real, p.imag], axis=-1)
    residual = np.linalg.norm(np.diff(joints, axis=0), axis=1) - geometry.lengths_array()
    return Measurement(joints, chain[0], chain[1:], float(abs(a)), residual, (complex(a), complex(b), frame.mirror))


def measure_image(
    image: np.ndarray,
    geometry: Geometry,
    frame: Frame,
    source=None,
    scale: str = "reference",
    link_tolerance_mm: float | None = None,
) -> Measurement:
    """Detect, identify and transform: one photograph to its markers A0..AN in the actuator frame.

    Raises
    ------
    DataError
        Naming ``source``: a wrong number of markers, discs not of the stated size, or a link whose
        measured length is off ``l_i`` by more than ``link_tolerance_mm``.
    """
    try:
        found = detect(image, frame.appearance)
    except ValueError as exc:
        raise DataError(str(exc), source) from None
    if len(found) != geometry.n_chambers + 2 and frame.appearance in ("dark", "bright"):
        other = "bright" if frame.appearance == "dark" else "dark"
        if len(detect(image, other)) == geometry.n_chambers + 2:
            expected = geometry.n_chambers + 2
            raise DataError(
                f'found {len(found)} markers with "appearance": "{frame.appearance}", expected {expected}; '
                f'"appearance": "{other}" finds {expected}: are the markers {other}er than their surroundings?',
                source,
            )
    chain = identify(found, geometry, frame, source)
    result = to_frame(chain, geometry, frame, scale)
    diameter_mm = 2 * np.median([d.radius_px for d in chain]) / result.scale_px_per_mm
    if abs(diameter_mm / frame.diameter_mm - 1) > DIAMETER_TOLERANCE:
        raise DataError(
            f"the markers measure {diameter_mm:.2f} mm across, not the stated {frame.diameter_mm:g} mm", source
        )
    if link_tolerance_mm is not None:
        worst = int(np.argmax(np.abs(result.link_residual_mm)))
        if abs(result.link_residual_mm[worst]) > link_tolerance_mm:
            raise DataError(
                f"link {worst + 1} measures {geometry.lengths_mm[worst] + result.link_residual_mm[worst]:.2f} mm, "
                f"not {geometry.lengths_mm[worst]:g} mm (tolerance {link_tolerance_mm:g} mm): a misplaced "
                "marker or a wrong geometry",
                source,
            )
    return result


def overlay(image: np.ndarray, result: Measurement, path: str | Path, title: str = "") -> Path:
    """Figure 9b-d in one picture: the photograph, each marker circled and named, the chain, the frame's axes."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    from dak.core._files import atomic_path

    h, w = image.shape[:2]
    fig, ax = plt.subplots(figsize=(w / 150, h / 150), dpi=150)
    ax.imshow(image, cmap="gray" if image.ndim == 2 else None, vmin=0, vmax=1, interpolation="nearest")
    markers = [result.reference_px, *result.chain_px]
    for name, d in zip(["R"] + [f"A{i}" for i in range(len(result.chain_px))], markers):
        ax.add_patch(Circle((d.u_px, d.v_px), d.radius_px * 1.6, fill=False, color="#e69f00", lw=1.0))
        ax.annotate(name, (d.u_px, d.v_px), xytext=(8, 8), textcoords="offset points", color="#e69f00", fontsize=7)
    chain = np.array([[d.u_px, d.v_px] for d in result.chain_px])
    ax.plot(chain[:, 0], chain[:, 1], "-", color="#56b4e9", lw=1.0)
    origin, x_axis, y_axis = result.to_pixels(np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]]))
    for tip, label in ((x_axis, "x, 10 mm"), (y_axis, "y, 10 mm")):
        ax.annotate("", xy=tip, xytext=origin, arrowprops={"arrowstyle": "->", "color": "#009e73", "lw": 1.2})
        ax.annotate(label, tip, xytext=(4, 4), textcoords="offset points", color="#009e73", fontsize=7)
    ax.set_title(title or f"f = {result.scale_px_per_mm:.3f} px/mm", fontsize=8)
    ax.set_axis_off()
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", metadata={"Software": None})
    plt.close(fig)
    return path


@dataclass(frozen=True)
class MeasuredPhotographs:
    """Every photograph of an ``IMAGES.csv`` measured: the tables ``dak measure`` writes, and the shots."""

    markers: Any  # pandas.DataFrame: pressure_bar, joint, x_mm, y_mm, trial
    angles: Any  # pandas.DataFrame: pressure_bar, chamber, phi_deg, trial
    detections: Any  # pandas.DataFrame: image, marker, u_px, v_px, radius_px, scale_mm_per_px, link_residual_mm
    shots: list  # (image array, Measurement, row of the images table)


def measure_images(
    images: Any, geometry: Geometry, frame: Frame, scale: str = "reference", link_tolerance_mm: float | None = 1.0
) -> MeasuredPhotographs:
    """Measure every photograph of a :func:`dak.io.inputs.load_images_table` table.

    Raises
    ------
    DataError
        Naming the first photograph that cannot be read or measured; nothing is returned for any.
    """
    import pandas as pd

    markers, angles, detections, shots = [], [], [], []
    names = ["R"] + [f"A{i}" for i in range(geometry.n_chambers + 1)]
    for row in images.itertuples(index=False):
        image = read_image(row.image)
        result = measure_image(image, geometry, frame, row.image, scale, link_tolerance_mm)
        shots.append((image, result, row))
        for j, (x, y) in enumerate(result.joints_mm[1:], start=1):
            markers.append({"pressure_bar": row.pressure_bar, "joint": j, "x_mm": x, "y_mm": y, "trial": row.trial})
        for j, phi in enumerate(result.angles_deg, start=1):
            angles.append({"pressure_bar": row.pressure_bar, "chamber": j, "phi_deg": phi, "trial": row.trial})
        residuals = [float("nan"), float("nan"), *result.link_residual_mm]
        for name, d, res in zip(names, [result.reference_px, *result.chain_px], residuals):
            detections.append(
                {
                    "image": Path(row.image).name,
                    "marker": name,
                    "u_px": d.u_px,
                    "v_px": d.v_px,
                    "radius_px": d.radius_px,
                    "scale_mm_per_px": 1 / result.scale_px_per_mm,
                    "link_residual_mm": res,
                }
            )
    markers_frame = pd.DataFrame(markers).sort_values(["pressure_bar", "trial", "joint"], kind="stable")
    return MeasuredPhotographs(
        markers_frame.reset_index(drop=True), pd.DataFrame(angles), pd.DataFrame(detections), shots
    )


def marker_errors(measured: Any, truth: Any) -> Any:
    """Per pressure: mean and largest distance (mm) of measured markers from the truth they were drawn from."""
    import pandas as pd

    both = measured.merge(truth, on=["pressure_bar", "joint"], suffixes=("", "_true"), validate="1:1")
    both["error_mm"] = np.hypot(both["x_mm"] - both["x_mm_true"], both["y_mm"] - both["y_mm_true"])
    return pd.DataFrame(
        both.groupby("pressure_bar")["error_mm"].agg(mean_error_mm="mean", max_error_mm="max")
    ).reset_index()


def error_budget(
    geometry: Geometry, frame: Frame, scale_px_per_mm: float, centre_error_px: float, bound_mm: float = 1.5
) -> Any:
    """How a centre error in pixels becomes millimetres and degrees, and what is left uncorrected.

    ``centre_error_px`` is the standard error of one marker centre; errors of different markers are
    taken as independent. Lens distortion and a camera not square to the bending plane are not
    corrected by :func:`to_frame`; their rows give the error they would add for the stated example.

    Returns
    -------
    pandas.DataFrame
        ``source, value, unit, note``.
    """
    import pandas as pd

    f, s = scale_px_per_mm, centre_error_px
    ra0 = float(np.hypot(*np.subtract(frame.reference_mm, geometry.base_mm)))
    reach = geometry.total_length_mm
    shortest = float(min(geometry.lengths_mm))
    position = s / f
    angle = np.rad2deg(np.sqrt(2) * s / (f * shortest))
    scale_rel = np.sqrt(2) * s / (f * ra0)
    rotation_tip = np.sqrt(2) * s / (f * ra0) * reach  # R-A0 also fixes the rotation: its error swings the tip
    tip = float(np.sqrt(position**2 + (scale_rel * reach) ** 2 + rotation_tip**2))
    needed = tip * f / bound_mm  # the tip error scales as 1/f: the f at which it equals the bound
    tilt_deg, distortion = 2.0, 0.005
    rows = [
        ("one marker's position", position, "mm", f"{s:g} px / f at f = {f:g} px/mm"),
        ("link angle, shortest link", angle, "deg", f"sqrt(2) x centre error over l = {shortest:g} mm"),
        (
            "scale factor f_k from R and A0",
            scale_rel * 100,
            "%",
            f"sqrt(2) x centre error over |R - A0| = {ra0:.1f} mm",
        ),
        (
            "tip position, all of the above",
            tip,
            "mm",
            f"scale and rotation from R-A0 carried {reach:.1f} mm to the tip",
        ),
        (
            f"resolution for the paper's {bound_mm:g} mm bound",
            needed,
            "px/mm",
            "the f at which the tip error reaches it",
        ),
        (
            "uncorrected: lens distortion",
            distortion * reach,
            "mm",
            f"{distortion:.1%} radial distortion across the finger",
        ),
        (
            "uncorrected: camera tilted",
            (1 - np.cos(np.deg2rad(tilt_deg))) * reach,
            "mm",
            f"{tilt_deg:g} deg out of square: the finger's extent foreshortened by 1 - cos",
        ),
    ]
    return pd.DataFrame(rows, columns=["source", "value", "unit", "note"])
