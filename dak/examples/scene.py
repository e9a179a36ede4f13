"""Synthetic photographs as hard as the ones labs take: a tilted camera, a lens, beads, textures, a hand.

:mod:`dak.examples.render` draws flat discs seen square-on. This renderer draws what made real
photographs hard for the marker detector (the real-photographs issue), in the bending plane's own
coordinates, so that a camera out of square and a lens follow from one pinhole model:

- **the camera** (:class:`PhotoCamera`): a pinhole tilted up to tens of degrees out of square, with
  OpenCV's radial distortion ``k1, k2``;
- **the markers**: flat printed discs, or spherical beads shaded by a light from the upper left, with a
  white highlight off centre and a darker rim; some partly hidden by the strip's edge;
- **behind them**: plain card, lined paper, wood grain or white styrofoam; a checkerboard and reference
  dots in the bending plane; the clamp with R;
- **distractors**: a skin-coloured hand near the base, an orange date stamp, uneven light, blur, noise
  and JPEG compression.

Each pixel is mapped back to the plane (through the lens, then the inverse homography) and the scene is
evaluated there, with edges anti-aliased over the pixel's footprint. A bead is drawn as its outline
seen along the optical axis, on the plane: the parallax of a real bead's centre, which sits a radius
above the plane, is left out (it is ``r sin(tilt)``, 0.34 mm for a 2 mm bead at 20 deg; see the error
budget of notebook 10). Every photograph from here is synthetic and labelled so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from dak.core.exceptions import UsageError
from dak.examples.render import save_jpeg  # noqa: F401 - one JPEG writer for both renderers


@dataclass(frozen=True)
class PhotoCamera:
    """A pinhole camera seeing the bending plane: plane (mm) to image pixels, through a lens.

    Attributes
    ----------
    size_px
        ``(height, width)``.
    homography
        ``3 x 3``: plane ``(x, y, 1)`` in mm to undistorted pixel ``(u, v, 1)``.
    camera_matrix
        OpenCV's ``K``: focal length and principal point in pixels.
    dist_coeffs
        OpenCV's ``(k1, k2, p1, p2, k3)``; only the radial ``k1, k2`` are drawn.
    """

    size_px: tuple[int, int]
    homography: np.ndarray
    camera_matrix: np.ndarray
    dist_coeffs: np.ndarray = field(default_factory=lambda: np.zeros(5))

    def _radial(self, n: np.ndarray) -> np.ndarray:
        """OpenCV's radial factor ``1 + k1 r^2 + k2 r^4`` at normalised image points ``n``."""
        k1, k2 = float(self.dist_coeffs[0]), float(self.dist_coeffs[1])
        r2 = (n**2).sum(axis=-1, keepdims=True)
        return 1 + k1 * r2 + k2 * r2**2

    def _lens(self, uv: np.ndarray, inverse: bool) -> np.ndarray:
        if float(self.dist_coeffs[0]) == 0 and float(self.dist_coeffs[1]) == 0:
            return uv
        f, c = np.diag(self.camera_matrix)[:2], self.camera_matrix[:2, 2]
        d = (uv - c) / f
        if not inverse:
            return d * self._radial(d) * f + c
        n = d.copy()
        for _ in range(12):  # fixed point of n = d / (1 + k1 r^2 + k2 r^4)
            n = d / self._radial(n)
        return n * f + c

    def _distort(self, uv: np.ndarray) -> np.ndarray:
        return self._lens(uv, inverse=False)

    def _undistort(self, uv: np.ndarray) -> np.ndarray:
        return self._lens(uv, inverse=True)

    def to_pixels(self, points_mm: np.ndarray) -> np.ndarray:
        """Plane points ``(..., 2)`` in mm to image ``(u, v)`` in pixels (lens included)."""
        p = np.asarray(points_mm, dtype=float)
        h = p @ self.homography[:, :2].T + self.homography[:, 2]
        return self._distort(h[..., :2] / h[..., 2:])

    def to_plane(self, pixels: np.ndarray) -> np.ndarray:
        """Image ``(u, v)`` back to the plane, in mm."""
        uv = self._undistort(np.asarray(pixels, dtype=float))
        inv = np.linalg.inv(self.homography)
        h = uv @ inv[:, :2].T + inv[:, 2]
        return h[..., :2] / h[..., 2:]


def tilted_camera(
    centre_mm: tuple[float, float],
    scale_px_per_mm: float,
    size_px: tuple[int, int] = (1200, 1600),
    *,
    tilt_deg: float = 0.0,
    tilt_axis_deg: float = 0.0,
    roll_deg: float = 0.0,
    mirror: bool = False,
    k1: float = 0.0,
    k2: float = 0.0,
    focal_factor: float = 1.0,
) -> PhotoCamera:
    """A camera that sees ``centre_mm`` at the image centre with ``scale_px_per_mm`` there.

    Parameters
    ----------
    tilt_deg
        How far the optical axis is out of square to the plane.
    tilt_axis_deg
        The direction, in the image, of the axis the camera is tilted about (0: about the image's rows).
    roll_deg
        Rotation of the image about the optical axis (counter-clockwise as seen in the image).
    mirror
        The plane seen from its other side.
    k1, k2
        Radial distortion, in OpenCV's model (``k1 = -0.1`` is a moderate barrel).
    focal_factor
        The focal length in units of the image's width (1.0 is a phone's main camera, about 26 mm
        equivalent).
    """
    H, W = size_px
    f = focal_factor * W
    K = np.array([[f, 0.0, (W - 1) / 2], [0.0, f, (H - 1) / 2], [0.0, 0.0, 1.0]])
    # world (plane x, y; z towards the camera) to camera axes (x right, y down, z forward)
    base = np.diag([-1.0, -1.0, 1.0]) if mirror else np.diag([1.0, -1.0, -1.0])

    def rot(axis: np.ndarray, deg: float) -> np.ndarray:
        axis = axis / np.linalg.norm(axis)
        a = math.radians(deg)
        kx = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        return np.eye(3) + math.sin(a) * kx + (1 - math.cos(a)) * kx @ kx

    t_axis = np.array([math.cos(math.radians(tilt_axis_deg)), math.sin(math.radians(tilt_axis_deg)), 0.0])
    R = rot(np.array([0.0, 0.0, 1.0]), -roll_deg) @ rot(t_axis, tilt_deg) @ base
    distance = f / scale_px_per_mm
    target = np.array([centre_mm[0], centre_mm[1], 0.0])
    centre = target - distance * R[2]  # the camera looks along its z axis at the target
    t = -R @ centre
    Hm = K @ np.column_stack([R[:, 0], R[:, 1], t])
    return PhotoCamera((H, W), Hm / Hm[2, 2], K, np.array([k1, k2, 0.0, 0.0, 0.0]))


@dataclass(frozen=True)
class Board:
    """A checkerboard in the bending plane: inner corner ``(i, j)`` at ``corner_mm + square_mm * (i, j)``."""

    inner_corners: tuple[int, int] = (9, 6)
    square_mm: float = 10.0
    corner_mm: tuple[float, float] = (0.0, 0.0)

    def frame_reference(self) -> dict:
        """The board as ``FRAME.json``'s ``reference`` describes it (``"kind": "checkerboard"``)."""
        return {
            "kind": "checkerboard",
            "inner_corners": list(self.inner_corners),
            "square_mm": self.square_mm,
            "corner_mm": list(self.corner_mm),
        }


@dataclass(frozen=True)
class Scene:
    """What is in the bending plane, besides the finger."""

    background: str = "plain"  # plain, lined, wood, styrofoam
    board: Board | None = None
    dots_mm: tuple[tuple[float, float], ...] = ()
    dot_diameter_mm: float = 5.0
    reference_mm: tuple[float, float] | None = None  # R on a clamp at the base
    hand: bool = False
    skin_rgb: tuple[float, float, float] = (0.86, 0.62, 0.50)  # a hand lit warm is close to red beads in hue
    date_stamp: str | None = None
    marker: str = "bead"  # bead, disc, or marks that are not round: band, split-band, edge-on (MARKS_NOT_ROUND)
    edge_on: tuple[int, ...] = ()  # markers (0 = A0) drawn edge-on whatever ``marker`` is: a sliver, a quarter wide
    marker_rgb: tuple[float, float, float] = (0.80, 0.10, 0.12)
    marker_diameter_mm: float = 2.0
    body_rgb: tuple[float, float, float] = (0.46, 0.30, 0.62)
    body_thickness_mm: float = 8.0
    hidden: tuple[int, ...] = ()  # markers (0 = A0) that the strip's edge partly hides
    light: float = 1.0  # overall exposure
    # marks that differ within one view (the kept-back failures of issue 38): each marker's own colour and
    # diameter factor (A0 first; the reference R keeps ``marker_rgb``), a texture on the marks (``"glitter"``: tape's
    # sparkle, a speckle of +-35 % at the pixel scale), and a translucent skin over the body and its marks
    marker_rgbs: tuple[tuple[float, float, float], ...] | None = None
    marker_scales: tuple[float, ...] | None = None
    # each mark's share of its width along the strip that the camera sees (1 face-on; cos t for a band turned by t
    # about its own length, across the strip, as the finger's end bends out of the plane): a band keeps its length and
    # narrows to a sliver over the frames it takes to turn. Bands and split bands only
    marker_turns: tuple[float, ...] | None = None
    marker_texture: str | None = None
    skin_over_marks: tuple[float, float, float, float] | None = None  # (r, g, b, opacity)
    # ribs across the body: (every_mm, width_mm, (r, g, b)), the chambers' walls of another colour
    ribs: tuple[float, float, tuple[float, float, float]] | None = None
    # a finger without marks (``marker="none"``), as labs photograph one: how much of the background shows through
    # the body (a translucent skin), an air tube leaving beside the base ``(width_mm, (r, g, b))``, a printed tag on
    # a cap at the tip ``(id, side_mm)`` (4x4 ArUco), and a clamp band across the body at a joint (0 = A0)
    body_opacity: float = 1.0
    tube: tuple[float, tuple[float, float, float]] | None = None
    tip_tag: tuple[int, float] | None = None
    clamp_at: int | None = None
    # a glare over part of the body's width, as clear tape over a translucent skin shows it: ``(s_mm, length_mm,
    # share)``, from ``s_mm`` of arc from A0, ``length_mm`` along the body, and at most ``share`` of its thickness
    # from the strain-limiting side (the inside of the bend, where tape holding a finger down catches the light);
    # a fourth value ``inset`` starts it that share of the thickness in from that side: a glare within the body,
    # a hole in its look
    glare: tuple[float, ...] | None = None


def _grid(camera: PhotoCamera):
    """Each pixel's plane point (mm) and footprint (mm per pixel, from the homography's Jacobian), in float32."""
    H, W = camera.size_px
    v, u = np.mgrid[0:H, 0:W].astype(np.float64)
    plane = camera.to_plane(np.stack([u, v], axis=-1))
    x, y = plane[..., 0].astype(np.float32), plane[..., 1].astype(np.float32)
    # |det d(plane)/d(pixel)| of a homography at a plane point: det(H^-1) / w^3, w the plane point's weight
    inv = np.linalg.inv(camera.homography)
    undist = camera._undistort(np.stack([u, v], axis=-1))
    w = undist[..., 0] * inv[2, 0] + undist[..., 1] * inv[2, 1] + inv[2, 2]
    pixel_mm = np.sqrt(np.abs(np.linalg.det(inv) / w**3)).astype(np.float32)
    return v.astype(np.float32), u.astype(np.float32), x, y, pixel_mm


def _smooth_noise(shape: tuple[int, int], sigma: float, rng: np.random.Generator) -> np.ndarray:
    n = ndimage.gaussian_filter(rng.standard_normal(shape), sigma, mode="wrap")
    return n / (n.std() + 1e-12)


def _coverage(signed_mm: np.ndarray, pixel_mm: np.ndarray) -> np.ndarray:
    """Anti-aliased coverage of a shape from its signed distance (positive inside) over each pixel's footprint."""
    return np.clip(0.5 + signed_mm / pixel_mm, 0.0, 1.0)


def _paint(image: np.ndarray, alpha: np.ndarray, rgb) -> None:
    a = alpha[..., None]
    image *= 1 - a
    image += a * np.asarray(rgb, dtype=np.float32)


def _texture(kind: str, x: np.ndarray, y: np.ndarray, pixel_mm: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    H, W = x.shape
    out = np.empty((H, W, 3), np.float32)
    if kind == "plain":
        out[:] = (0.80, 0.79, 0.76)
    elif kind == "styrofoam":
        out[:] = (0.93, 0.93, 0.92)
        out += (0.03 * rng.standard_normal((H, W)))[..., None].astype(np.float32)
    elif kind == "lined":
        out[:] = (0.95, 0.95, 0.93)
        line = np.abs(((y + 3.5) % 7.0) - 3.5)  # distance to the nearest line: one every 7 mm, 0.25 mm wide
        _paint(out, _coverage(0.125 - line, pixel_mm) * 0.8, (0.45, 0.60, 0.85))
        _paint(out, _coverage(0.2 - np.abs(x + 40.0), pixel_mm), (0.85, 0.35, 0.35))
    elif kind == "black":  # matte black cloth
        out[:] = (0.06, 0.06, 0.07)
        out += (0.01 * rng.standard_normal((H, W)))[..., None].astype(np.float32)
    elif kind == "wood":
        warp = 4.0 * ndimage.zoom(_smooth_noise((64, 64), 6, rng), (H / 64, W / 64), order=1)[:H, :W]
        grain = 0.5 + 0.5 * np.sin((y + warp) * 2 * np.pi / 2.3)
        out[:] = (0.55, 0.38, 0.22)
        out *= (0.85 + 0.25 * grain)[..., None].astype(np.float32)
    else:
        raise UsageError(f"background must be plain, lined, black, wood or styrofoam, not {kind!r}")
    return out


def _board(image, x, y, pixel_mm, board: Board) -> None:
    cols, rows = board.inner_corners
    s = board.square_mm
    bx, by = (x - board.corner_mm[0]) / s, (y - board.corner_mm[1]) / s
    margin = 0.6
    inside = _coverage(
        np.minimum.reduce([bx + 1 + margin, cols + margin - bx, by + 1 + margin, rows + margin - by]) * s, pixel_mm
    )
    _paint(image, inside, (0.94, 0.94, 0.93))
    # the squares' rectangle, anti-aliased against the white margin
    region = _coverage(np.minimum.reduce([bx + 1, cols - bx, by + 1, rows - by]) * s, pixel_mm)
    # each axis: +-1 by the square's parity, ramping to 0 over half a pixel either side of an inner edge
    # (the rectangle's own border is not an edge between two squares, so it does not ramp)
    ramps = []
    for b, count in ((bx, cols), (by, rows)):
        parity = np.where(np.clip(np.floor(b), -1, count - 1) % 2 == 0, 1.0, -1.0)  # outside: the border square's
        inner = np.abs(b - np.clip(np.round(b), 0, count - 1))
        ramps.append(parity * np.clip(inner * s / (0.5 * pixel_mm), 0.0, 1.0))
    black = (0.5 + 0.5 * ramps[0] * ramps[1]) * region
    _paint(image, black.astype(np.float32), (0.06, 0.06, 0.07))


def _polygon_mask(camera: PhotoCamera, poly_mm: np.ndarray) -> np.ndarray:
    """A polygon of the plane as the photograph shows it (its edges densified, so the lens may bend them)."""
    from skimage.draw import polygon

    closed = np.vstack([poly_mm, poly_mm[:1]])
    dense = np.vstack([np.linspace(a, b, 12, endpoint=False) for a, b in zip(closed[:-1], closed[1:])])
    px = camera.to_pixels(dense)
    mask = np.zeros(camera.size_px, np.float32)
    rr, cc = polygon(px[:, 1], px[:, 0], camera.size_px)
    mask[rr, cc] = 1.0
    return mask


def _body_outline(joints: np.ndarray, thickness: float) -> np.ndarray:
    d = np.diff(joints, axis=0)
    normal = np.stack([d[:, 1], -d[:, 0]], axis=-1) / np.linalg.norm(d, axis=1)[:, None]
    vn = np.vstack([normal[:1], (normal[:-1] + normal[1:]) / 2, normal[-1:]])
    vn /= np.linalg.norm(vn, axis=1)[:, None]
    return np.vstack([joints - 0.6 * vn, (joints + thickness * vn)[::-1]]), vn


def _box(camera: PhotoCamera, centre, reach_mm: float):
    ring = np.asarray(centre) + reach_mm * np.column_stack(
        [np.cos(np.arange(16) / 8 * np.pi), np.sin(np.arange(16) / 8 * np.pi)]
    )
    px = camera.to_pixels(ring)
    H, W = camera.size_px
    top, bottom = max(int(px[:, 1].min()) - 3, 0), min(int(px[:, 1].max()) + 4, H)
    left, right = max(int(px[:, 0].min()) - 3, 0), min(int(px[:, 0].max()) + 4, W)
    if top >= bottom or left >= right:
        return None
    return slice(top, bottom), slice(left, right)


#: the marks that are not round, as labs make them, each centred on its joint and oriented by the strip's normal:
#: a tape band across the strip (1.2 r along it, 3.2 r across), the same band split in two by a gap of 0.6 r
#: across its middle (a clamp, or tape that parted), and a flat dot seen edge-on (2 r across, 0.5 r along)
MARKS_NOT_ROUND = ("band", "split-band", "edge-on")


def _mark_not_round(kind: str, dx, dy, radius: float, normal, seen: float = 1.0) -> np.ndarray:
    """The signed distance (mm, positive inside) of a mark that is not round, in the strip's own axes; a band turned
    about its length shows ``seen`` of its width along the strip."""
    n = np.asarray(normal, float)
    along, across = dx * -n[1] + dy * n[0], dx * n[0] + dy * n[1]
    if kind == "edge-on":
        a, b = radius, 0.25 * radius  # across, along
        rho = np.sqrt((across / a) ** 2 + (along / b) ** 2)
        return (1 - rho) * b  # to first order near the outline's narrow side, exact enough for the coverage
    inside = np.minimum(0.6 * radius * seen - np.abs(along), 1.6 * radius - np.abs(across))
    if kind == "split-band":
        inside = np.minimum(inside, np.abs(across) - 0.3 * radius)
    return inside


def _mark_box(camera: PhotoCamera, centre, radius: float, kind: str):
    """The box :func:`_marker` paints a mark of ``kind`` in (None off the picture)."""
    return _box(camera, centre, radius * (1.8 if kind in MARKS_NOT_ROUND else 1.2))


def _marker(
    image,
    x,
    y,
    pixel_mm,
    centre,
    radius,
    scene: Scene,
    kind: str,
    rgb,
    camera: PhotoCamera,
    normal=(0.0, 1.0),
    seen: float = 1.0,
):
    """Paint one mark; returns the box it was painted in and its coverage there (None off the picture)."""
    sl = _mark_box(camera, centre, radius, kind)
    if sl is None:
        return None
    dx, dy = x[sl] - centre[0], y[sl] - centre[1]
    d = np.hypot(dx, dy)
    pm = pixel_mm[sl]
    if kind in MARKS_NOT_ROUND:
        alpha = _coverage(_mark_not_round(kind, dx, dy, radius, normal, seen), pm)
        _paint(image[sl], alpha, rgb)
        return sl, alpha
    alpha = _coverage(radius - d, pm)
    if kind == "disc":
        _paint(image[sl], alpha, rgb)
        return sl, alpha
    rho = np.clip(d / radius, 0, 1)
    nz = np.sqrt(1 - rho**2)
    light = np.array([-0.45, 0.55, 0.70])
    light /= np.linalg.norm(light)
    shade = 0.35 + 0.65 * np.clip((dx * light[0] + dy * light[1]) / radius + nz * light[2], 0, 1)
    shade *= 1 - 0.35 * rho**6  # the darker rim
    half = (light + [0, 0, 1]) / np.linalg.norm(light + [0, 0, 1])
    spot = np.exp(-((dx / radius - half[0]) ** 2 + (dy / radius - half[1]) ** 2) / (2 * 0.11**2))
    colour = np.asarray(rgb, np.float32) * shade[..., None]
    colour = colour * (1 - spot[..., None]) + 0.98 * spot[..., None]
    a = alpha[..., None]
    image[sl] = image[sl] * (1 - a) + a * colour
    return sl, alpha


def body_midline(joints_mm: np.ndarray, thickness_mm: float) -> np.ndarray:
    """The line midway across the body :func:`photograph` draws on ``joints_mm`` (from 0.6 mm below the strip to
    ``thickness_mm`` above it, along each joint's mean normal): what ``dak outline`` should find, ``(N + 1, 2)`` mm."""
    _, normals = _body_outline(np.asarray(joints_mm, float), thickness_mm)
    return np.asarray(joints_mm, float) + 0.5 * (thickness_mm - 0.6) * normals


def _tube(image: np.ndarray, camera: PhotoCamera, joints: np.ndarray, normals: np.ndarray, scene: Scene) -> None:
    """An air tube leaving beside the base: from just past the body's top edge at A0, 40 deg away from the first
    link, 60 mm long."""
    width, rgb = scene.tube  # type: ignore[misc]
    start = joints[0] + (scene.body_thickness_mm + 0.3 * width) * normals[0]
    along = (joints[1] - joints[0]) / np.linalg.norm(joints[1] - joints[0])
    direction = math.cos(math.radians(40.0)) * along + math.sin(math.radians(40.0)) * normals[0]  # away from the body
    side = np.array([-direction[1], direction[0]]) * width / 2
    end = start + 60.0 * direction
    _paint(image, _polygon_mask(camera, np.array([start - side, end - side, end + side, start + side])), rgb)


def _clamp_band(image: np.ndarray, camera: PhotoCamera, joints: np.ndarray, normals: np.ndarray, scene: Scene) -> None:
    """A dark clamp band across the body at joint ``scene.clamp_at``: 5 mm along it, 6 mm past either edge."""
    k = int(scene.clamp_at)  # type: ignore[arg-type]
    n = normals[k]
    t = np.array([-n[1], n[0]])
    low, high = joints[k] - 6.6 * n, joints[k] + (scene.body_thickness_mm + 6.0) * n
    poly = np.array([low - 2.5 * t, low + 2.5 * t, high + 2.5 * t, high - 2.5 * t])
    _paint(image, _polygon_mask(camera, poly), (0.18, 0.18, 0.20))


def _tip_tag(
    image: np.ndarray, camera: PhotoCamera, joints: np.ndarray, normals: np.ndarray, scene: Scene
) -> np.ndarray:
    """A dark cap on the tip (half the body's thickness wide, 2 mm long) and a 4x4 ArUco tag beyond it."""
    from dak.examples.tags import DrawnTag, draw_tags

    tag_id, side = scene.tip_tag  # type: ignore[misc]
    mid = joints[-1] + 0.5 * (scene.body_thickness_mm - 0.6) * normals[-1]
    along = (joints[-1] - joints[-2]) / np.linalg.norm(joints[-1] - joints[-2])
    across = np.array([-along[1], along[0]]) * 0.25 * scene.body_thickness_mm
    cap = np.array([mid - across, mid + 2.0 * along - across, mid + 2.0 * along + across, mid + across])
    _paint(image, _polygon_mask(camera, cap), (0.20, 0.35, 0.22))
    centre = mid + (2.0 + 0.5 * side + side / 6) * along  # past the cap: half the tag and its white border (a cell)
    c_px = camera.to_pixels(np.array([centre, centre + along]))
    step = c_px[1] - c_px[0]
    angle = math.degrees(math.atan2(-step[1], step[0])) - 90.0  # the tag's top edge across the finger
    scale = float(np.hypot(*step))
    return draw_tags(image, [DrawnTag(int(tag_id), float(c_px[0][0]), float(c_px[0][1]), side * scale, angle)])


def _ribs(image: np.ndarray, camera: PhotoCamera, joints: np.ndarray, normals: np.ndarray, scene: Scene) -> None:
    """Ribs across the body every ``every_mm`` of its length, ``width_mm`` wide, from the strip to the body's top."""
    every, width, rgb = scene.ribs  # type: ignore[misc]
    lengths = np.linalg.norm(np.diff(joints, axis=0), axis=1)
    s_joint = np.r_[0.0, np.cumsum(lengths)]
    for s in np.arange(every / 2, s_joint[-1], every):
        k = min(int(np.searchsorted(s_joint, s, side="right")) - 1, len(lengths) - 1)
        t = (joints[k + 1] - joints[k]) / lengths[k]
        n = normals[k]
        at = joints[k] + (s - s_joint[k]) * t
        half = 0.5 * width * t
        poly = np.array([at - half + 0.2 * n, at + half + 0.2 * n, at + half + scene.body_thickness_mm * n,
                         at - half + scene.body_thickness_mm * n])  # fmt: skip
        _paint(image, _polygon_mask(camera, poly), rgb)


def _glare(image: np.ndarray, camera: PhotoCamera, joints: np.ndarray, normals: np.ndarray, scene: Scene) -> None:
    """A glare over part of the body's width (``scene.glare``): near white, half an ellipse on the strain-limiting
    side, ``length_mm`` along the body and ``share`` of its thickness deep at its middle, from ``inset`` of the
    thickness in from that side (0: from the side itself)."""
    start, length, share, *rest = scene.glare  # type: ignore[misc]
    inset = (rest[0] * scene.body_thickness_mm) if rest else -0.6
    lengths = np.linalg.norm(np.diff(joints, axis=0), axis=1)
    s_joint = np.r_[0.0, np.cumsum(lengths)]
    t = np.linspace(-1.0, 1.0, 33)
    s = np.clip(start + 0.5 * length * (1 + t), 0.0, s_joint[-1])
    k = np.clip(np.searchsorted(s_joint, s, side="right") - 1, 0, len(lengths) - 1)
    f = ((s - s_joint[k]) / lengths[k])[:, None]
    at = joints[k] + f * (joints[k + 1] - joints[k])
    n = normals[k] + f * (normals[k + 1] - normals[k])
    n /= np.linalg.norm(n, axis=1)[:, None]
    depth = share * (scene.body_thickness_mm - inset) * np.sqrt(1 - t**2)
    poly = np.vstack([at + inset * n, (at + (depth + inset)[:, None] * n)[::-1]])
    _paint(image, _polygon_mask(camera, poly) * np.float32(0.9), (0.97, 0.97, 0.96))


def _glitter(image: np.ndarray, before: np.ndarray, rng: np.random.Generator) -> None:
    """Tape's sparkle on what a mark just changed: a speckle of +-35 % at the pixel scale, where it was painted."""
    changed = np.abs(image - before).max(axis=-1) > 1e-4
    if changed.any():
        speckle = 1 + 0.35 * rng.standard_normal(int(changed.sum())).astype(np.float32)
        image[changed] = np.clip(image[changed] * speckle[:, None], 0.0, 1.0)


def _date_stamp(image: np.ndarray, text: str) -> None:
    from PIL import Image, ImageDraw, ImageFont

    H, W = image.shape[:2]
    size = max(12, H // 28)
    layer = Image.new("L", (W, H), 0)
    draw = ImageDraw.Draw(layer)
    font = ImageFont.load_default(size=size)
    box = draw.textbbox((0, 0), text, font=font)
    draw.text((W - (box[2] - box[0]) - size, H - (box[3] - box[1]) - size), text, fill=255, font=font)
    alpha = np.asarray(layer, np.float32) / 255
    _paint(image, alpha, (1.0, 0.55, 0.10))


def photograph(
    joints_mm: np.ndarray,
    camera: PhotoCamera,
    scene: Scene = Scene(),
    *,
    blur_px: float = 0.7,
    noise: float = 0.01,
    seed: int = 0,
    noise_seed: int | None = None,
) -> np.ndarray:
    """A synthetic photograph of a finger with markers at ``joints_mm`` (A0..AN), as float32 RGB in 0..1.

    Parameters
    ----------
    joints_mm
        ``(N + 1, 2)``: the markers on the strain-limiting layer, in the actuator frame.
    camera
        From :func:`tilted_camera`.
    scene
        The background, the reference objects, the markers' look and the distractors.
    seed
        The textures' and the noise's randomness.
    noise_seed
        The sensor noise's own seed, when it differs from frame to frame of a video whose background
        (drawn from ``seed``) does not.
    """
    rng = np.random.default_rng(seed)
    H, W = camera.size_px
    v, u, x, y, pixel_mm = _grid(camera)
    image = _texture(scene.background, x, y, pixel_mm, rng)
    if scene.board is not None:
        _board(image, x, y, pixel_mm, scene.board)
    for dot in scene.dots_mm:
        sl = _box(camera, dot, scene.dot_diameter_mm * 0.7)
        if sl is not None:
            disc = _coverage(scene.dot_diameter_mm / 2 - np.hypot(x[sl] - dot[0], y[sl] - dot[1]), pixel_mm[sl])
            _paint(image[sl], disc, (0.05, 0.05, 0.05))
    joints = np.asarray(joints_mm, dtype=float)
    base = joints[0]
    if scene.hand:  # a hand holding the base: palm and two fingers, below and behind the clamp
        palm = (((x - base[0] + 34) / 22) ** 2 + ((y - base[1] + 24) / 15) ** 2) < 1
        fingers = (np.abs(y - base[1] + 8) < 3.2) & (x < base[0] - 6) & (x > base[0] - 40)
        fingers |= (np.abs(y - base[1] + 15) < 3.4) & (x < base[0] - 4) & (x > base[0] - 40)
        skin = (palm | fingers).astype(np.float32)
        skin = ndimage.gaussian_filter(skin, 1.0)
        tone = 1 + 0.08 * ndimage.zoom(_smooth_noise((32, 32), 3, rng), (H / 32, W / 32), order=1)[:H, :W]
        _paint(image, skin, scene.skin_rgb)
        image *= np.where(skin[..., None] > 0, tone[..., None], 1).astype(np.float32)
    if scene.reference_mm is not None:
        clamp = np.array(
            [
                [base[0] - 30, base[1] - 12],
                [base[0] - 4, base[1] - 12],
                [base[0] - 4, base[1] + 2],
                [base[0] - 30, base[1] + 2],
            ]
        )
        _paint(image, _polygon_mask(camera, clamp), (0.35, 0.36, 0.38))
    outline, normals = _body_outline(joints, scene.body_thickness_mm)
    if scene.tube is not None:
        _tube(image, camera, joints, normals, scene)
    body = _polygon_mask(camera, outline)
    _paint(image, body * np.float32(scene.body_opacity), scene.body_rgb)
    if scene.ribs is not None:
        _ribs(image, camera, joints, normals, scene)
    if scene.glare is not None:
        _glare(image, camera, joints, normals, scene)
    r = scene.marker_diameter_mm / 2
    if scene.reference_mm is not None:
        _marker(image, x, y, pixel_mm, scene.reference_mm, r, scene, scene.marker, scene.marker_rgb, camera)
    if scene.clamp_at is not None:
        _clamp_band(image, camera, joints, normals, scene)
    covered = np.zeros(image.shape[:2], np.float32)  # the marks' coverage
    for k, centre in enumerate(joints):
        if scene.marker == "none":
            break
        kind = "edge-on" if k in scene.edge_on else scene.marker
        rgb = scene.marker_rgbs[k] if scene.marker_rgbs is not None else scene.marker_rgb
        rk = r * (scene.marker_scales[k] if scene.marker_scales is not None else 1.0)
        seen = scene.marker_turns[k] if scene.marker_turns is not None else 1.0
        if seen != 1.0 and kind not in ("band", "split-band"):
            raise UsageError(f"marker_turns turns bands and split bands, not a {kind}")
        box = _mark_box(camera, centre, rk, kind) if scene.marker_texture else None
        before = image[box].copy() if box is not None else None  # a mark is painted within its box alone
        painted = _marker(image, x, y, pixel_mm, centre, rk, scene, kind, rgb, camera, normals[k], seen)
        if painted is not None:
            covered[painted[0]] = np.maximum(covered[painted[0]], painted[1])
        if before is not None:
            _glitter(image[box], before, rng)
        if k in scene.hidden:  # the strip's edge in front of a third of the bead
            n = -normals[k]
            t = np.array([-n[1], n[0]])
            sl = _box(camera, centre, 3.5 * r)
            if sl is not None:
                px, py = x[sl] - centre[0], y[sl] - centre[1]
                along, across = px * n[0] + py * n[1], px * t[0] + py * t[1]
                tab = np.minimum.reduce([along - 0.35 * r, 2.5 * r - along, 2.2 * r - np.abs(across)])
                _paint(image[sl], _coverage(tab, pixel_mm[sl]), scene.body_rgb)
    if scene.skin_over_marks is not None:  # over the body and over every mark under it, wherever the mark reaches
        *skin, opacity = scene.skin_over_marks
        _paint(image, np.maximum(body, covered) * np.float32(opacity), skin)
    if scene.tip_tag is not None:
        image = _tip_tag(image, camera, joints, normals, scene)
    # uneven light: a gradient and a vignette
    vv, uu = v / H - 0.5, u / W - 0.5
    light = scene.light * (1.0 + 0.18 * uu - 0.12 * vv) * (1 - 0.35 * (uu**2 + vv**2))
    image *= light[..., None].astype(np.float32)
    if scene.date_stamp:
        _date_stamp(image, scene.date_stamp)
    image = ndimage.gaussian_filter(image, (blur_px, blur_px, 0))
    noise_rng = rng if noise_seed is None else np.random.default_rng(noise_seed)
    image += noise_rng.normal(0.0, noise, image.shape).astype(np.float32)
    return np.clip(image, 0.0, 1.0).astype(np.float32)


def board_view(camera: PhotoCamera, board: Board, *, seed: int = 0, noise: float = 0.005) -> np.ndarray:
    """A photograph of a checkerboard alone (for ``dak calibrate-camera``), grey float32 in 0..1."""
    rng = np.random.default_rng(seed)
    H, W = camera.size_px
    v, u, x, y, pixel_mm = _grid(camera)
    image = _texture("plain", x, y, pixel_mm, rng)
    _board(image, x, y, pixel_mm, board)
    grey = image.mean(axis=-1) * (1.0 + 0.1 * (u / W - 0.5))
    grey = ndimage.gaussian_filter(grey, 0.7) + rng.normal(0.0, noise, grey.shape)
    return np.clip(grey, 0, 1).astype(np.float32)
