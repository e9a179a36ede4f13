"""Printed square tags drawn into a picture at a known centre, size and rotation: what ``dak detect --appearance
aruco`` is tested on (:mod:`dak.vision.tags`). Each tag is ``cv2.aruco.generateImageMarker``'s pattern with its white
quiet zone, mapped by the exact affine map of a square turned by ``angle_deg`` (counter-clockwise as seen, v up)
and area-sampled, so its corners lie where they are said to, to a small fraction of a pixel."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DrawnTag:
    """A tag to draw: its ``id``, the centre of its black square ``(u_px, v_px)``, that square's side ``side_px`` and
    its rotation ``angle_deg`` (counter-clockwise from +u as seen, v up)."""

    id: int
    u_px: float
    v_px: float
    side_px: float
    angle_deg: float = 0.0


def draw_tags(image: np.ndarray, tags: list[DrawnTag], dictionary: str = "4X4_50", supersample: int = 4) -> np.ndarray:
    """A copy of ``image`` (float RGB or grey in 0..1) with each tag drawn: its black square and a white border of
    one cell around it. ``supersample``: each pixel is the mean of this many samples across, as a camera's pixel is."""
    import cv2

    out = np.array(image, dtype=np.float32, copy=True)
    aruco = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, f"DICT_{dictionary.upper()}"))
    cells = aruco.markerSize + 2  # the pattern and its black border
    for t in tags:
        unit = 64
        pattern = cv2.aruco.generateImageMarker(aruco, t.id, cells * unit, borderBits=1).astype(np.float32) / 255
        framed = np.pad(pattern, unit, constant_values=1.0)  # the quiet zone: one cell of white
        half_src = framed.shape[0] / 2
        scale = t.side_px / (cells * unit)  # picture pixels per pattern pixel
        a = math.radians(t.angle_deg)
        # pattern (x right, y down) -> picture: turned counter-clockwise as seen, so v's rotation has the other sign
        rot = np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]]) * scale
        # sample the picture at supersample^2 points per pixel within the tag's bounding box
        reach = int(math.ceil(framed.shape[0] * scale * 0.75)) + 2
        top, left = int(t.v_px) - reach, int(t.u_px) - reach
        n = 2 * reach
        s = supersample
        samples = (np.arange(n * s) + 0.5) / s - 0.5  # sample k of pixel k // s, about the pixel's centre
        vv, uu = np.meshgrid(top + samples, left + samples, indexing="ij")
        inv = np.linalg.inv(rot)
        du, dv = uu - t.u_px, vv - t.v_px
        x = inv[0, 0] * du + inv[0, 1] * dv + half_src - 0.5
        y = inv[1, 0] * du + inv[1, 1] * dv + half_src - 0.5
        inside = (x >= -0.5) & (y >= -0.5) & (x < framed.shape[1] - 0.5) & (y < framed.shape[0] - 0.5)
        row = np.clip(np.round(y), 0, framed.shape[0] - 1).astype(int)
        col = np.clip(np.round(x), 0, framed.shape[1] - 1).astype(int)
        values = framed[row, col]
        inside, values = inside.reshape(n, s, n, s), values.reshape(n, s, n, s)
        cover = inside.mean(axis=(1, 3))
        level = np.where(inside, values, 0.0).sum(axis=(1, 3)) / np.maximum(inside.sum(axis=(1, 3)), 1)
        rows, cols = slice(max(top, 0), min(top + n, out.shape[0])), slice(max(left, 0), min(left + n, out.shape[1]))
        r0, c0 = rows.start - top, cols.start - left
        cover = cover[r0 : r0 + rows.stop - rows.start, c0 : c0 + cols.stop - cols.start]
        level = level[r0 : r0 + rows.stop - rows.start, c0 : c0 + cols.stop - cols.start]
        region = out[rows, cols]
        if region.ndim == 3:
            cover, level = cover[..., None], level[..., None]
        out[rows, cols] = region * (1 - cover) + level * cover
    return out
