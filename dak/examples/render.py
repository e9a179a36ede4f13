"""Synthetic photographs of a finger whose shape is known, for testing the marker measurement.

Not photographs of the paper's finger (the paper publishes none): renderings of a DAK shape, with
what makes a real photograph hard: an illumination gradient, the clamp with the reference marker R,
the finger's body on the convex side of the strain-limiting layer, a camera whose rotation, scale and
offset change from shot to shot, blur, sensor noise and JPEG compression. Every example that comes
from here is labelled synthetic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage


@dataclass(frozen=True)
class Camera:
    """Where the camera sees the actuator frame: ``pixel = offset + scale * rotate(theta) * mirror(point_mm)``.

    Attributes
    ----------
    scale_px_per_mm
        f_k of the paper, pixels per millimetre.
    rotation_deg
        Rotation of the image about the optical axis (counter-clockwise as seen in the image).
    offset_px
        ``(u, v)`` of the actuator frame's origin in the image.
    mirror
        True when the bending plane is seen from its other side.
    """

    scale_px_per_mm: float = 10.0
    rotation_deg: float = 0.0
    offset_px: tuple[float, float] = (150.0, 700.0)
    mirror: bool = False

    def to_pixels(self, points_mm: np.ndarray) -> np.ndarray:
        """Actuator-frame points ``(..., 2)`` in mm to image ``(u, v)`` in pixels (v points down)."""
        p = np.asarray(points_mm, dtype=float)
        x = -p[..., 0] if self.mirror else p[..., 0]
        z = (x + 1j * p[..., 1]) * self.scale_px_per_mm * np.exp(1j * np.deg2rad(self.rotation_deg))
        return np.stack([self.offset_px[0] + z.real, self.offset_px[1] - z.imag], axis=-1)


def camera_for(
    points_mm: np.ndarray,
    size_px: tuple[int, int],
    scale_px_per_mm: float = 10.0,
    rotation_deg: float = 0.0,
    mirror: bool = False,
) -> Camera:
    """The camera of that scale, rotation and mirror that centres ``points_mm`` in an image of ``size_px``."""
    probe = Camera(scale_px_per_mm, rotation_deg, (0.0, 0.0), mirror).to_pixels(np.asarray(points_mm, dtype=float))
    centre = (probe.min(axis=0) + probe.max(axis=0)) / 2
    H, W = size_px
    return Camera(scale_px_per_mm, rotation_deg, (W / 2 - centre[0], H / 2 - centre[1]), mirror)


def _draw_disc(coverage: np.ndarray, centre: np.ndarray, radius: float) -> None:
    """Add an anti-aliased disc (coverage 0..1, symmetric about its centre) to ``coverage``, in its bounding box only."""
    h, w = coverage.shape
    top, bottom = max(int(centre[1] - radius) - 2, 0), min(int(centre[1] + radius) + 3, h)
    left, right = max(int(centre[0] - radius) - 2, 0), min(int(centre[0] + radius) + 3, w)
    if top >= bottom or left >= right:
        return
    v, u = np.mgrid[top:bottom, left:right]
    disc = np.clip(radius - np.hypot(u - centre[0], v - centre[1]) + 0.5, 0.0, 1.0)
    np.maximum(coverage[top:bottom, left:right], disc, out=coverage[top:bottom, left:right])


def _polygon(shape: tuple[int, int], corners: np.ndarray) -> np.ndarray:
    from skimage.draw import polygon

    mask = np.zeros(shape)
    rr, cc = polygon(corners[:, 1], corners[:, 0], shape)
    mask[rr, cc] = 1.0
    return mask


def render(
    joints_mm: np.ndarray,
    reference_mm: tuple[float, float],
    camera: Camera,
    size_px: tuple[int, int] = (800, 1000),
    *,
    marker_diameter_mm: float = 3.0,
    appearance: str | tuple[float, float, float] = "dark",
    body_thickness_mm: float = 11.0,
    blur_px: float = 0.8,
    noise: float = 0.01,
    seed: int = 0,
) -> np.ndarray:
    """A photograph of the finger with joints ``A0..AN`` (mm, actuator frame), as a float image in 0..1.

    Drawn back to front: the lit backdrop, the clamp, the body, the markers; then blurred and noisy.

    Parameters
    ----------
    joints_mm
        ``(N + 1, 2)``: the markers A0..AN on the strain-limiting layer (e.g. ``model.shape(pressure_bar)``).
    reference_mm
        The reference marker R on the clamp.
    camera
        The shot's camera.
    size_px
        ``(height, width)``.
    appearance
        ``"dark"`` markers on a light finger, ``"bright"`` on a dark one, or an RGB colour (0..1):
        the image is then in colour.
    seed
        Seed of the sensor noise.

    Returns
    -------
    numpy.ndarray
        ``(H, W)`` grey, or ``(H, W, 3)`` for a colour marker.
    """
    H, W = size_px
    rng = np.random.default_rng(seed)
    v, u = np.mgrid[0:H, 0:W] / np.array([H, W]).reshape(2, 1, 1)
    dark = appearance == "dark"
    background = (0.62 + 0.18 * u - 0.10 * v) if dark else (0.30 + 0.12 * u - 0.08 * v)
    joints = np.asarray(joints_mm, dtype=float)
    base = joints[0]
    # the clamp: a block beside the finger's base, ending short of A0, carrying R
    clamp = np.array(
        [
            [base[0] - 30.0, base[1] - 12.0],
            [base[0] - 4.0, base[1] - 12.0],
            [base[0] - 4.0, base[1] + 2.0],
            [base[0] - 30.0, base[1] + 2.0],
        ]
    )
    # the body: on the convex side of the layer (to the right of the chain as it bends to the left)
    d = np.diff(joints, axis=0)
    normal = np.stack([d[:, 1], -d[:, 0]], axis=-1) / np.linalg.norm(d, axis=1)[:, None]
    vertex_normal = np.vstack([normal[:1], (normal[:-1] + normal[1:]) / 2, normal[-1:]])
    vertex_normal /= np.linalg.norm(vertex_normal, axis=1)[:, None]
    outline = np.vstack([joints + 0.3 * vertex_normal * -1, (joints + body_thickness_mm * vertex_normal)[::-1]])
    image = background.copy()
    clamp_level, body_level, marker_level = (0.42, 0.86, 0.07) if dark else (0.55, 0.18, 0.95)
    for mask_mm, level in ((clamp, clamp_level), (outline, body_level)):
        mask = _polygon((H, W), camera.to_pixels(mask_mm))
        image = image * (1 - mask) + level * mask
    radius = marker_diameter_mm / 2 * camera.scale_px_per_mm
    markers = np.zeros((H, W))
    for centre in camera.to_pixels(np.vstack([reference_mm, joints])):
        _draw_disc(markers, centre, radius)
    if isinstance(appearance, str):
        image = image * (1 - markers) + marker_level * markers
    else:
        colour = np.asarray(appearance, dtype=float)
        image = image[..., None] * (1 - markers[..., None]) + colour * markers[..., None]
    sigma = (blur_px, blur_px) if image.ndim == 2 else (blur_px, blur_px, 0)
    image = ndimage.gaussian_filter(image, sigma) + rng.normal(0.0, noise, image.shape)
    return np.clip(image, 0.0, 1.0)


def save_jpeg(image: np.ndarray, path, quality: int = 92) -> None:
    """Write a rendering (grey or RGB, floats in 0..1) as an 8-bit JPEG; the compression is part of the test."""
    from PIL import Image

    Image.fromarray(np.round(np.clip(image, 0, 1) * 255).astype(np.uint8)).save(path, quality=quality)


#: the example rig: R on the clamp, 26 mm behind and 6 mm below the paper's A0 = (16.75, 10.0) mm
EXAMPLE_FRAME = {"reference_mm": [-9.25, 4.0], "marker": {"diameter_mm": 3.0, "appearance": "dark"}, "mirror": False}
#: per example shot: pressure (bar), scale (px/mm), camera rotation (deg)
EXAMPLE_SHOTS = ((0.3, 10.0, 0.0), (0.6, 10.5, 12.0), (0.9, 11.0, -18.0), (1.1, 10.0, 30.0))


def finger_camera(
    joints_mm: np.ndarray,
    reference_mm,
    scale_px_per_mm: float,
    rotation_deg: float = 0.0,
    mirror: bool = False,
    margin_px: int = 60,
) -> tuple[Camera, tuple[int, int]]:
    """A camera and an image size that frame the finger, its body and the clamp with a margin."""
    joints = np.asarray(joints_mm, dtype=float)
    extent = np.vstack([joints, joints + 12.0, joints - 12.0, reference_mm, joints[0] + [-30.0, -12.0]])
    probe = Camera(scale_px_per_mm, rotation_deg, (0.0, 0.0), mirror).to_pixels(extent)
    size = tuple(int(v) + 2 * margin_px for v in np.ceil(probe.max(axis=0) - probe.min(axis=0))[::-1])
    return camera_for(extent, size, scale_px_per_mm, rotation_deg, mirror), size


def photograph_names(pressure_bar) -> list[str]:
    """A name for each photograph, unique: ``synthetic_0.3bar.jpg``, with as many decimals as the pressures need to
    differ (``synthetic_0.35bar.jpg`` beside ``synthetic_0.30bar.jpg``), and the shot's number where a pressure
    repeats. Two photographs once shared a name at steps under 0.1 bar, and the second overwrote the first."""
    pressures = [float(p) for p in pressure_bar]
    for decimals in range(1, 7):
        names = [f"synthetic_{p:.{decimals}f}bar.jpg" for p in pressures]
        if len(set(names)) == len(set(round(p, 6) for p in pressures)):
            break
    if len(set(names)) < len(names):
        names = [name.replace("synthetic_", f"synthetic_{k:03d}_") for k, name in enumerate(names)]
    return names


def make_examples(model, folder, shots=EXAMPLE_SHOTS, frame=EXAMPLE_FRAME, seed: int = 2022) -> None:
    """Write synthetic photographs of ``model``'s finger, with ``IMAGES.csv``, ``FRAME.json`` and ``truth.csv``."""
    import json
    from pathlib import Path

    import pandas as pd

    from dak.io.outputs import write_csv

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    images, truth = [], []
    names = photograph_names([p for p, _, _ in shots])
    for k, (p, scale, rotation) in enumerate(shots):
        joints = model.shape(float(p))
        camera, size = finger_camera(joints, frame["reference_mm"], scale, rotation, frame["mirror"])
        name = names[k]
        marker = frame["marker"]
        image = render(
            joints,
            frame["reference_mm"],
            camera,
            size,
            marker_diameter_mm=marker["diameter_mm"],
            appearance=marker["appearance"],
            seed=seed + k,
        )
        save_jpeg(image, folder / name, quality=90)
        images.append({"image": name, "pressure_bar": p})
        truth += [{"pressure_bar": p, "joint": j, "x_mm": x, "y_mm": y} for j, (x, y) in enumerate(joints[1:], start=1)]
    write_csv(pd.DataFrame(images), folder / "IMAGES.csv")
    write_csv(pd.DataFrame(truth), folder / "truth.csv")  # at 1e-9 mm (dak.io.precision)
    (folder / "FRAME.json").write_text(json.dumps(frame, indent=2) + "\n")
