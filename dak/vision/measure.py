"""Measuring the markers in photographs: step (d) of the method, and the tables behind Tables 4-7 (Figure 9).

One photograph goes through four steps, each in its own module:

1. **detect** the markers (:func:`dak.vision.detection.detect`), or take the points a user clicked;
2. **map** the photograph to the bending plane (:mod:`dak.vision.plane`): the lens undone when a
   camera file is given, then the reference's map, a similarity from R and A0 or a homography from a
   checkerboard or reference dots;
3. **identify** which disc is R, A0..AN from the geometry alone (:mod:`dak.vision.identify`), out of
   however many candidates were found;
4. **check** what a user can trust: the photograph seen from the wrong side, the markers' size, each
   link's length against l_i (the link-length residuals).

The paper's f_k is fixed by R and A0 for a ``markers`` reference. The alternative, a least-squares scale
from the link lengths (``scale="links"``), would make the measurement assume the rigid-link model it
is meant to test; the residuals are reported instead, and notebook 09 gives the error of both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dak.core._files import file_name
from dak.core.exceptions import DataError, UsageError
from dak.core.geometry import Geometry
from dak.vision.colour import Pick
from dak.vision.detection import WHOLE_SCORE, Detection, centre_in_plane, detect
from dak.vision.frame import Frame, Lens, frame_from_dict, load_frame, load_lens  # noqa: F401 - the module's API
from dak.vision.identify import chain_in_pixels, chain_in_plane
from dak.vision.images import read_image  # noqa: F401 - the module's API
from dak.vision.measurement import Measurement
from dak.vision.overlay import overlay_png
from dak.vision.plane import PlaneMap, board_maps, dot_maps, find_board, similarity
from dak.vision.regions import detect_marks, learned_look, shape_hint

#: the stated marker diameter must match the measured one within this fraction
DIAMETER_TOLERANCE = 0.3
#: a finger whose last link points more than this far clockwise is seen from the other side
MIRROR_TOLERANCE_DEG = 5.0
#: reference dots: a homography's RMS misfit on them may be this share of a dot's radius
DOT_RESIDUAL_OF_RADIUS = 0.5


def _count_reason(found: int, expected: int) -> str:
    """What a marker count short of the expected means: ``": 2 are hidden, ..."``."""
    missing = expected - found
    return f": {missing} {'is' if missing == 1 else 'are'} hidden, out of the picture or not distinct enough"


def _names(geometry: Geometry, with_r: bool) -> str:
    return f"({'R, ' if with_r else ''}A0..A{geometry.n_chambers})"


def identify(detections: list[Detection], geometry: Geometry, frame: Frame, source=None) -> list[Detection]:
    """R, A0..AN out of the detections, from the geometry alone (a ``markers`` reference), in pixels.

    Extra detections are passed over; fewer than N + 2 is an error.

    Raises
    ------
    DataError
        Too few detections, or none of their chains fits the geometry.
    """
    n = geometry.n_chambers
    if len(detections) < n + 2:
        raise DataError(
            f"found {len(detections)} markers, expected {n + 2} {_names(geometry, True)}"
            f"{_count_reason(len(detections), n + 2)}",
            source,
        )
    pts = np.array([[d.u_px, d.v_px] for d in detections])
    found = chain_in_pixels(pts, geometry, frame.reference_mm)
    if found is None:
        raise DataError(
            f"no {n + 2} of the {len(detections)} markers found form the chain R, A0..A{n} of the geometry's "
            "link lengths: a marker is hidden, or the geometry or reference_mm is not this finger's",
            source,
        )
    return [detections[k] for k in found[1]]


def to_frame(
    chain: list[Detection], geometry: Geometry, frame: Frame, scale: str = "reference", lens: Lens | None = None
) -> Measurement:
    """The similarity that puts R and A0 at their known coordinates, applied to every marker (Figure 9d).

    Parameters
    ----------
    chain
        R, A0..AN as :func:`identify` orders them.
    scale
        ``"reference"`` (the default): f_k from R and A0 alone; ``"links"``: f_k by least squares from the
        chord lengths against l_1..l_N (the rotation and A0 still from R and A0).
    """
    if scale not in ("reference", "links"):
        raise UsageError(f"scale must be 'reference' or 'links', not {scale!r}")
    px = np.array([[d.u_px, d.v_px] for d in chain])
    plane = similarity(px[0], px[1], frame.reference_mm, geometry.base_mm, frame.mirror, lens)
    joints = plane.to_mm(px[1:])
    if scale == "links":
        lengths = geometry.lengths_array()
        chords = np.linalg.norm(np.diff(joints, axis=0), axis=1)
        factor = float(chords @ lengths / (lengths @ lengths))
        a0 = np.asarray(geometry.base_mm, dtype=float)
        about = np.eye(3)
        about[:2, :2] /= factor
        about[:2, 2] = a0 - a0 / factor
        plane = PlaneMap(about @ plane.homography, lens, "similarity", float("nan"), plane.right_handed)
        joints = plane.to_mm(px[1:])
    residual = np.linalg.norm(np.diff(joints, axis=0), axis=1) - geometry.lengths_array()
    return Measurement(joints, list(chain[1:]), chain[0], plane, residual, len(chain))


def _mirror_line(frame: Frame) -> str:
    now, other = ("false", "true") if not frame.mirror else ("true", "false")
    return (
        f'the finger bends clockwise in the actuator frame with "mirror": {now}: the photograph sees the bending '
        f'plane from the other side; set "mirror": {other} in FRAME.json'
    )


def _homography_chain(found, geometry: Geometry, frame: Frame, maps: list[PlaneMap], source):
    """The map and the chain A0..AN that fit best; a map of the wrong handedness only to say "mirror"."""
    pts = np.array([[d.u_px, d.v_px] for d in found])
    fits = {True: None, False: None}
    for plane in maps:
        chain = chain_in_plane(plane.to_mm(pts), geometry)
        if chain is None:
            continue
        ok = plane.right_handed != frame.mirror
        if fits[ok] is None or chain[0] < fits[ok][0]:
            fits[ok] = (chain[0], chain[1], plane)
    if fits[True] is not None:
        return fits[True][2], fits[True][1]
    if fits[False] is not None:
        raise DataError(_mirror_line(frame), source)
    n = geometry.n_chambers
    what = "board" if frame.reference.kind == "checkerboard" else "reference dots"
    raise DataError(
        f"no {n + 1} of the {len(found)} markers found form the chain A0..A{n} with A0 at base_mm "
        f"{list(geometry.base_mm)} in the {what}' frame: check corner_mm (or points_mm), base_mm and the link lengths",
        source,
    )


def measure_image(
    image: np.ndarray,
    geometry: Geometry,
    frame: Frame,
    source=None,
    scale: str = "reference",
    link_tolerance_mm: float | None = None,
    lens: Lens | None = None,
    points_px: np.ndarray | None = None,
    detections: list[Detection] | None = None,
    maps: list[PlaneMap] | None = None,
) -> Measurement:
    """Detect (or take clicked points), map, identify and check: one photograph to its markers A0..AN.

    Parameters
    ----------
    image
        The photograph, as :func:`dak.vision.images.read_image` gives it.
    geometry, frame
        The finger and the set-up (``FRAME.json``).
    source
        What error messages name (the file).
    scale
        For a ``markers`` reference: ``"reference"`` (f_k from R and A0) or ``"links"``.
    link_tolerance_mm
        Refuse a photograph whose measured link differs from l_i by more.
    lens
        A calibrated camera (``CAMERA.json``): its distortion is removed before the map to the plane.
    points_px
        ``(n, 2)`` marker centres clicked by hand, in place of detection (any order; extras allowed).
    detections
        Markers already found (a video's tracker), in place of detection; checked as detected ones.
    maps
        The plane maps of a checkerboard or reference dots already found (a video's first frame: the
        camera does not move), in place of searching this picture for them.

    Raises
    ------
    DataError
        Naming ``source``: markers missing, a board or reference dots not found, the photograph seen
        from the other side, markers not of the stated size, or a link off its length.
    """
    if lens is not None:
        lens.check_size(image.shape, source)
    clicked = points_px is not None
    found, look = _marks(image, geometry, frame, source, points_px, detections)
    if frame.reference.kind == "markers":
        chain = identify(found, geometry, frame, source)
        result = to_frame(chain, geometry, frame, scale, lens)
        result = Measurement(
            result.joints_mm, result.chain_px, result.reference_px, result.plane, result.link_residual_mm,
            len(found), clicked,
        )  # fmt: skip
    else:
        if scale != "reference":
            raise UsageError("scale='links' applies to a markers reference only; a homography fixes the scale")
        if maps is None:
            maps = reference_maps(image, frame, lens, found, source, geometry)
        result = _in_plane(image, geometry, frame, found, maps, look, clicked, source)
    _check(result, geometry, frame, link_tolerance_mm, clicked, source)
    return result


def _marks(image, geometry: Geometry, frame: Frame, source, points_px, detections) -> tuple[list[Detection], Any]:
    """The marks a photograph is measured from, and the look they were found by: the points clicked, the marks a
    video's tracker followed, or the marks detected (refused, with a hint where one helps, when too few)."""
    expected = geometry.n_chambers + (2 if frame.uses_r else 1)
    names = _names(geometry, frame.uses_r)
    if points_px is not None:
        pts = np.asarray(points_px, dtype=float).reshape(-1, 2)
        found = [Detection(float(u), float(v), float("nan"), 1.0) for u, v in pts]
        if len(found) < expected:
            raise DataError(f"{len(found)} points clicked, expected {expected} {names}", source)
        return found, frame.appearance
    if detections is not None:
        if len(detections) < expected:
            raise DataError(f"{len(detections)} markers followed, expected {expected} {names}", source)
        return list(detections), frame.appearance
    try:
        look, found = learned_look(image, frame.appearance, shape=frame.shape)  # learned once, for refits too
        if len(found) < expected:  # a second look that knows how many marks the finger has
            found = max(found, detect_marks(image, look, shape=frame.shape, count=expected), key=len)
    except UsageError as exc:
        raise DataError(str(exc), source) from None
    if len(found) < expected:
        hint = _appearance_hint(image, frame, expected)
        if not hint and frame.shape == "round":
            hint = shape_hint(image, frame.appearance, len(found), expected)
        raise DataError(
            f'found {len(found)} markers with "appearance": "{_look(frame.appearance)}", expected {expected} '
            f"{names}" + (hint or _count_reason(len(found), expected)),
            source,
        )
    return found, look


def _appearance_hint(image, frame: Frame, expected: int) -> str:
    """For too few marks found as ``dark`` (``bright``): a hint when the other finds them all."""
    if frame.appearance not in ("dark", "bright"):
        return ""
    other = "bright" if frame.appearance == "dark" else "dark"
    if len(detect(image, other)) < expected:
        return ""
    return f'; "appearance": "{other}" finds {expected}: are the markers {other}er than their surroundings?'


def _in_plane(image, geometry: Geometry, frame: Frame, found, maps, look, clicked: bool, source) -> Measurement:
    """The chain A0..AN through a board's or dots' map; a partly hidden bead's centre taken where it is round."""
    plane, idx = _homography_chain(found, geometry, frame, maps, source)
    chain = [found[k] for k in idx]
    joints = plane.to_mm(np.array([[d.u_px, d.v_px] for d in chain]))
    if not clicked and frame.shape == "round":
        refitted = [
            centre_in_plane(image, look, d, plane.px_per_mm(xy)) if d.score < WHOLE_SCORE else d
            for d, xy in zip(chain, joints)
        ]  # the map's Jacobian only where a bead is partly hidden, the joints again only where one moved
        if any(new is not old for new, old in zip(refitted, chain)):
            chain = refitted
            joints = plane.to_mm(np.array([[d.u_px, d.v_px] for d in chain]))
    residual = np.linalg.norm(np.diff(joints, axis=0), axis=1) - geometry.lengths_array()
    return Measurement(joints, chain, None, plane, residual, len(found), clicked)


def _check(result: Measurement, geometry: Geometry, frame: Frame, link_tolerance_mm, clicked: bool, source) -> None:
    """Refuse a measurement seen from the other side, of marks not of the stated size, or with a link off its
    length by more than ``link_tolerance_mm``."""
    if result.angles_deg[-1] < -MIRROR_TOLERANCE_DEG:
        raise DataError(_mirror_line(frame), source)
    if not clicked and frame.shape == "round":  # a mark of any outline has no diameter to check, only an area
        diameter_mm = 2 * float(np.median([d.radius_px for d in result.chain_px])) / result.scale_px_per_mm
        if abs(diameter_mm / frame.diameter_mm - 1) > DIAMETER_TOLERANCE:
            raise DataError(
                f"the markers measure {diameter_mm:.2f} mm across, not the stated {frame.diameter_mm:g} mm", source
            )
    if link_tolerance_mm is None:
        return
    worst = int(np.argmax(np.abs(result.link_residual_mm)))
    if abs(result.link_residual_mm[worst]) > link_tolerance_mm:
        why = ", or a camera out of square, which R and A0 cannot correct (a checkerboard can)" if frame.uses_r else ""
        raise DataError(
            f"link {worst + 1} measures {geometry.lengths_mm[worst] + result.link_residual_mm[worst]:.2f} mm, "
            f"not {geometry.lengths_mm[worst]:g} mm (tolerance {link_tolerance_mm:g} mm): a misplaced "
            "marker or a wrong geometry" + why,
            source,
        )


#: the centreline may be extended along its tip's tangent by at most this share of the finger's width to reach the
#: last joint (the stretch before the end face, which the profiles cannot measure)
TIP_REACH_SHARE = 0.5


def measure_outline(
    image: np.ndarray,
    geometry: Geometry,
    frame: Frame,
    base_px: tuple[float, float],
    appearance: Any,
    toward_deg: float | None = None,
    source=None,
    lens: Lens | None = None,
) -> Measurement:
    """A finger without marks measured by its outline (:func:`dak.vision.centreline.centreline`): its joints A0..AN
    lie on its edge on the inside of the bend (the strain-limiting layer, which keeps its length and on which beads
    would sit), A0 at the base and each next joint the first point of the edge a link's length (a chord) beyond the
    one before (:func:`links_along`), in the bending plane; its angles are then read from them as from markers
    (the chord A_{i-1} -> A_i).

    The plane map is the checkerboard's, the reference dots' or the reference tag's (``FRAME.json``); a ``markers``
    reference needs the beads R and A0, which a finger without marks has not. The chords are measured in the
    plane, so a camera out of square costs nothing but the map's own error. The edge's last half width, where the
    profiles run onto the end face, is not used: the last joint may lie up to :data:`TIP_REACH_SHARE` of the
    finger's width (and that half width) beyond it, straight on; farther, the photograph is refused.

    Raises
    ------
    DataError
        Naming ``source``: no finger at the base, a ``markers`` reference, no board, dots or tag, or an edge
        shorter than the links.
    """
    from dak.vision.centreline import centreline

    if frame.reference.kind == "markers":
        raise DataError(
            'a finger measured by its outline needs a checkerboard, reference dots or a tag ("kind": "checkerboard", '
            '"points" or "tag" in FRAME.json): R and A0 are beads, which it has not',
            source,
        )
    if lens is not None:
        lens.check_size(image.shape, source)
    try:
        line = centreline(image, appearance, base_px, toward_deg)
    except UsageError as exc:
        raise DataError(str(exc), source) from None
    maps = reference_maps(image, frame, lens, [], source, geometry)
    # a PneuNet bends towards its strain-limiting layer, which keeps its length and carries the beads: the joints
    # lie on the edge on the inside of the bend (the left as seen, counter-clockwise; the right when mirrored)
    edge = line.edge_px(-1 if frame.mirror else 1)
    base = edge[:1]
    plane = min(maps, key=lambda m: float(np.hypot(*(m.to_mm(base)[0] - np.asarray(geometry.base_mm, dtype=float)))))
    # the edge's last half width, where the profiles run onto the end face, is not used: the chain goes on straight
    width_px = float(np.median(line.width_px))
    short = int(round(0.5 * width_px))
    if len(edge) - short >= 4:
        edge = edge[: len(edge) - short]
    points = plane.to_mm(edge)
    width_mm = width_px / plane.scale_px_per_mm(points[0])
    joints = links_along(points, geometry.lengths_array(), (TIP_REACH_SHARE + 0.5) * width_mm, source)
    chain_px = [Detection(float(u), float(v), float("nan"), 1.0) for u, v in plane.to_pixels(joints)]
    residual = np.linalg.norm(np.diff(joints, axis=0), axis=1) - geometry.lengths_array()
    result = Measurement(joints, chain_px, None, plane, residual, 0, False)
    if result.angles_deg[-1] < -MIRROR_TOLERANCE_DEG:
        raise DataError(_mirror_line(frame), source)
    return result


def links_along(points_mm: np.ndarray, lengths_mm: np.ndarray, reach_mm: float, source=None) -> np.ndarray:
    """The joints A0..AN of a chain of rigid links laid along a curve: A0 is the curve's first point and each A_i the
    first point of the curve beyond A_{i-1} at the chord length L_i from it (the links are straight, so their
    joints sit on the curve with chords of the links' lengths, whatever the curve's arc length between them).

    Parameters
    ----------
    points_mm
        ``(n, 2)``, the curve from the base to the tip, in steps shorter than any link.
    lengths_mm
        The links' lengths L_1..L_N.
    reach_mm
        How far beyond the curve's end, along its last direction, the last joint may lie.

    Raises
    ------
    DataError
        Naming ``source`` when the chain is longer than the curve by more than ``reach_mm``.
    """
    points = np.asarray(points_mm, dtype=float)
    joints = [points[0]]
    k = 0  # the curve's segment the last joint lies on
    for i, length in enumerate(np.asarray(lengths_mm, dtype=float)):
        start = joints[-1]
        far = np.hypot(*(points[k + 1 :] - start).T) >= length
        if far.any():
            j = (
                k + 1 + int(np.argmax(far))
            )  # the first point at least a link away; the joint lies on the segment before it
            a, b = points[j - 1], points[j]
            d = b - a
            # |a + t d - start| = length, the root in [0, 1]
            qa, qb, qc = float(d @ d), 2.0 * float(d @ (a - start)), float((a - start) @ (a - start)) - length**2
            t = (-qb + np.sqrt(max(qb * qb - 4 * qa * qc, 0.0))) / (2 * qa) if qa > 0 else 0.0
            joints.append(a + min(max(t, 0.0), 1.0) * d)
            k = j - 1
            continue
        end = points[-1] - points[max(len(points) - 6, 0)]
        direction = end / max(float(np.hypot(*end)), 1e-9)
        # along the tip's direction from the curve's end: |e + x u - start| = length
        e = points[-1] - start
        x = -float(e @ direction) + np.sqrt(max(float(e @ direction) ** 2 - float(e @ e) + length**2, 0.0))
        if x > reach_mm or i < len(lengths_mm) - 1:
            short = float(sum(lengths_mm[i:])) - float(np.hypot(*e))
            raise DataError(
                f"the finger's line ends {short:.1f} mm short of joint A{len(lengths_mm)} (links of "
                f"{float(np.sum(lengths_mm)):g} mm): check --base, --toward and the finger's look, or the geometry",
                source,
            )
        joints.append(points[-1] + x * direction)
    return np.array(joints)


def _look(appearance) -> str:
    if isinstance(appearance, str):
        return appearance
    if isinstance(appearance, Pick):
        return f"pick:{appearance.u_px:g},{appearance.v_px:g}"
    return ",".join(str(round(v * 255)) for v in appearance)


def _tag_plane(image, frame: Frame, lens: Lens | None, source) -> PlaneMap:
    """The map a reference tag gives (:func:`dak.vision.plane.tag_map`).

    Raises
    ------
    DataError
        Naming ``source`` when the tag is not found, or is found twice.
    """
    from dak.vision.plane import tag_map
    from dak.vision.tags import detect_tags

    ref = frame.reference
    tags = detect_tags(image, ref.dictionary)
    same = [t for t in tags if t.id == ref.tag_id]
    if len(same) != 1:
        seen = ", ".join(str(t.id) for t in tags) or "none"
        raise DataError(
            f"{'no' if not same else len(same)} reference tag{'s' if len(same) > 1 else ''} of id {ref.tag_id} "
            f"found ({ref.dictionary}; ids seen: {seen}): the reference tag must be in the picture once, whole",
            source,
        )
    return tag_map(same[0].corners_px, ref.side_mm, ref.centre_mm, ref.angle_deg, frame.mirror, lens)


def reference_maps(
    image, frame: Frame, lens: Lens | None, markers: list[Detection], source, geometry: Geometry
) -> list[PlaneMap]:
    """The candidate maps from the picture to the bending plane given by a checkerboard, reference dots or a tag.

    Raises
    ------
    DataError
        Naming ``source`` when the board, the dots or the tag are not found, or no homography fits the dots.
    """
    ref = frame.reference
    if ref.kind == "tag":
        return [_tag_plane(image, frame, lens, source)]
    if ref.kind == "checkerboard":
        corners = find_board(image, ref.inner_corners)
        if corners is None:
            cols, rows = ref.inner_corners
            raise DataError(
                f"no {cols} x {rows} checkerboard found (inner corners): the whole board must be in the picture, "
                "flat and in focus",
                source,
            )
        return board_maps(corners, ref, lens)
    # reference dots: their size in pixels from the markers' (both lie in the plane), or, for clicked points,
    # from the distance between neighbouring markers, which is about a link's length
    radii = [d.radius_px for d in markers if math.isfinite(d.radius_px)]
    if radii:
        guess = 2 * float(np.median(radii)) * ref.diameter_mm / frame.diameter_mm
    else:
        pts = np.array([[d.u_px, d.v_px] for d in markers])
        gaps = np.linalg.norm(pts[:, None] - pts[None], axis=-1) + np.diag(np.full(len(pts), np.inf))
        guess = float(np.median(gaps.min(axis=1))) / float(np.median(geometry.lengths_mm)) * ref.diameter_mm
    try:
        dots = detect(image, ref.appearance, diameter_px=guess)
    except ValueError as exc:
        raise DataError(str(exc), source) from None
    k = len(ref.points_mm)
    if len(dots) < k:
        raise DataError(
            f"found {len(dots)} reference dots, expected {k} (points_mm): a homography needs 4 or more in the picture",
            source,
        )
    radius = float(np.median([d.radius_px for d in dots]))
    maps = dot_maps(np.array([[d.u_px, d.v_px] for d in dots]), ref, lens, max(1.0, DOT_RESIDUAL_OF_RADIUS * radius))
    if not maps:
        raise DataError(
            f"the {len(dots)} reference dots found do not lie as points_mm says (no homography fits them)", source
        )
    return maps


@dataclass(frozen=True)
class MeasuredPhotographs:
    """Every photograph of an ``IMAGES.csv`` measured: the tables ``dak measure`` writes.

    Attributes
    ----------
    markers
        ``pressure_bar, joint, x_mm, y_mm, trial``: what ``dak report --validation`` reads.
    angles
        ``pressure_bar, chamber, phi_deg, trial``: what ``dak fit`` reads.
    detections
        ``image, marker, u_px, v_px, radius_px, scale_mm_per_px, link_residual_mm``.
    quality
        One row per photograph (see :func:`quality_row`).
    shots
        ``(Measurement, row of the images table)`` per photograph (the images themselves are not kept).
    overlays
        ``(file name, PNG bytes)`` per photograph, when asked for.
    """

    markers: Any
    angles: Any
    detections: Any
    quality: Any
    shots: list
    overlays: list = field(default_factory=list)


def quality_row(name: str, row: Any, result: Measurement, frame: Frame, geometry: Geometry) -> dict:
    """A photograph's line in the quality table: what was found, how well the links and the reference fit."""
    res = result.link_residual_mm
    lens = result.plane.lens
    return {
        "image": name,
        "pressure_bar": row.pressure_bar,
        "trial": row.trial,
        "reference": frame.reference.kind,
        "centres": "clicked" if result.clicked else "detected",
        "candidates": result.candidates,
        "markers_used": len(result.chain_px) + (result.reference_px is not None),
        "scale_px_per_mm": result.scale_px_per_mm,
        "link_residual_max_mm": float(np.max(np.abs(res))),
        "link_residual_rms_mm": float(np.sqrt(np.mean(res**2))),
        "reference_residual_px": result.plane.residual_px,
        "lens": "not corrected" if lens is None else f"corrected (calibration RMS {lens.rms_px:.3f} px)",
    }


def measure_images(
    images: Any,
    geometry: Geometry,
    frame: Frame,
    scale: str = "reference",
    link_tolerance_mm: float | None = 1.0,
    lens: Lens | None = None,
    points: dict | None = None,
    overlays: bool = False,
    outline: tuple | None = None,
) -> MeasuredPhotographs:
    """Measure every photograph of a :func:`dak.io.inputs.load_images_table` table, one at a time.

    Parameters
    ----------
    points
        Clicked centres by photograph path (from :func:`dak.vision.clicked.load_clicked_points`), in place
        of detection; a photograph missing from it is detected.
    outline
        ``(base_px, appearance, toward_deg)``: a finger without marks, measured by its centreline
        (:func:`measure_outline`), in place of markers.
    overlays
        Also draw each photograph's overlay (kept as PNG bytes, so that nothing is written before every
        photograph is measured).

    Raises
    ------
    DataError
        Naming the first photograph that cannot be read or measured; nothing is returned for any.
    """
    shots, pictures = [], []
    for row in images.itertuples(index=False):
        image = read_image(row.image)
        clicked = None if points is None else points.get(str(row.image))
        if outline is not None:
            base, look, toward = outline
            result = measure_outline(image, geometry, frame, base, look, toward, row.image, lens)
        else:
            result = measure_image(image, geometry, frame, row.image, scale, link_tolerance_mm, lens, clicked)
        shots.append((result, row))
        if overlays:
            title = f"{Path(row.image).name}: {row.pressure_bar:g} bar, f = {result.scale_px_per_mm:.3f} px/mm"
            pictures.append((f"{Path(row.image).stem}_overlay.png", overlay_png(image, result, title)))
        del image
    return photograph_tables(shots, geometry, frame, pictures)


#: the columns of ``dak measure --markers tags``'s table, after the photograph's ``pressure_bar`` and ``trial``
TAG_TABLE_COLUMNS = ["id", "x_mm", "y_mm", "angle_deg"]


def measure_tags(image: np.ndarray, frame: Frame, lens: Lens | None = None, source=None) -> list[dict]:
    """Every printed tag but the reference, in the actuator frame: a tag on the tip gives the tip's position and its
    angle (the other tags' too: a pin on each half of a two-sided actuator).

    The plane is the reference tag's (``FRAME.json``'s ``"kind": "tag"``, :func:`dak.vision.plane.tag_map`). Each
    other tag's row holds its ``id``, its centre ``x_mm, y_mm`` and ``angle_deg``, the direction of its top edge (left
    to right as printed) counter-clockwise from the actuator's x axis. The angle the tip turned is its ``angle_deg``
    less the same at rest, where the tag was stuck on at whatever angle.

    Raises
    ------
    DataError
        Naming ``source``: a reference other than a tag, the reference tag missing or found twice.
    """
    from dak.vision.tags import detect_tags

    if frame.reference.kind != "tag":
        raise DataError(
            'dak measure --markers tags needs a reference tag ("kind": "tag" in FRAME.json): the tags\' angles are '
            "measured against it",
            source,
        )
    if lens is not None:
        lens.check_size(image.shape, source)
    plane = _tag_plane(image, frame, lens, source)
    ref = frame.reference
    rows = []
    for tag in detect_tags(image, ref.dictionary):
        if tag.id == ref.tag_id:
            continue
        c = tag.corners_px
        along = 0.5 * ((c[1] - c[0]) + (c[2] - c[3]))
        centre, ahead = plane.to_mm(np.array([[tag.u_px, tag.v_px], [tag.u_px + along[0], tag.v_px + along[1]]]))
        step = ahead - centre
        rows.append(
            {
                "id": tag.id,
                "x_mm": float(centre[0]),
                "y_mm": float(centre[1]),
                "angle_deg": float(np.degrees(np.arctan2(step[1], step[0]))),
            }
        )
    return rows


def named_markers(result: Measurement) -> list[dict]:
    """One row per named marker of a measurement (R when used, then A0..AN): ``marker, u_px, v_px, radius_px,
    scale_mm_per_px, link_residual_mm`` (the residual of the link that ends at the marker; NaN for R and A0)."""
    named = ([("R", result.reference_px)] if result.reference_px is not None else []) + [
        (f"A{i}", d) for i, d in enumerate(result.chain_px)
    ]
    residuals = [float("nan")] * (len(named) - len(result.link_residual_mm)) + list(result.link_residual_mm)
    return [
        {"marker": marker, "u_px": d.u_px, "v_px": d.v_px, "radius_px": d.radius_px,
         "scale_mm_per_px": 1 / result.scale_px_per_mm, "link_residual_mm": res}
        for (marker, d), res in zip(named, residuals)
    ]  # fmt: skip


def photograph_tables(
    shots: list[tuple[Measurement, Any]], geometry: Geometry, frame: Frame, pictures: list | None = None
) -> MeasuredPhotographs:
    """The tables of measured photographs: ``(Measurement, images-table row)`` each, in the table's order.

    What :func:`measure_images` returns once every photograph is measured; the app's page 3, which measures
    them one at a time, makes its tables here too.
    """
    import pandas as pd

    markers, angles, detections, quality = [], [], [], []
    for result, row in shots:
        name = file_name(row.image)
        quality.append(quality_row(name, row, result, frame, geometry))
        for j, (x, y) in enumerate(result.joints_mm[1:], start=1):
            markers.append({"pressure_bar": row.pressure_bar, "joint": j, "x_mm": x, "y_mm": y, "trial": row.trial})
        for j, phi in enumerate(result.angles_deg, start=1):
            angles.append({"pressure_bar": row.pressure_bar, "chamber": j, "phi_deg": phi, "trial": row.trial})
        detections += [{"image": name} | row for row in named_markers(result)]
    markers_frame = pd.DataFrame(markers).sort_values(["pressure_bar", "trial", "joint"], kind="stable")
    return MeasuredPhotographs(
        markers_frame.reset_index(drop=True),
        pd.DataFrame(angles),
        pd.DataFrame(detections),
        pd.DataFrame(quality),
        list(shots),
        list(pictures or []),
    )
