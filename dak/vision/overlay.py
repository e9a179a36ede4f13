"""Pictures of a measurement: the photograph with what was found and named drawn on it (PNG bytes)."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np

from dak.vision.measurement import Measurement


def _photo_axes(image: np.ndarray, max_side_px: int):
    """A figure showing the photograph at most ``max_side_px`` across, its axes, and the factor it was reduced by."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h, w = image.shape[:2]
    k = max(1.0, max(h, w) / max_side_px)
    shown = image
    if k > 1:
        import cv2

        shown = cv2.resize(np.asarray(image, np.float32), (round(w / k), round(h / k)), interpolation=cv2.INTER_AREA)
    # resampling can leave a colour a rounding past 1 (or below 0), which imshow clipped with a warning per photograph
    shown = np.clip(shown, 0.0, 1.0)
    fig, ax = plt.subplots(figsize=(shown.shape[1] / 150, shown.shape[0] / 150), dpi=150)
    ax.imshow(shown, cmap="gray" if shown.ndim == 2 else None, vmin=0, vmax=1, interpolation="nearest")
    return fig, ax, k


def _png(fig, ax, title: str) -> bytes:
    import matplotlib.pyplot as plt

    ax.set_title(title, fontsize=8)
    ax.set_axis_off()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata={"Software": None})
    plt.close(fig)
    return buffer.getvalue()


def detection_overlay_png(image: np.ndarray, detections: list, title: str = "", max_side_px: int = 1600) -> bytes:
    """The photograph with every detection circled and numbered in the order of the detections table (``dak detect``)."""
    from matplotlib.patches import Circle

    fig, ax, k = _photo_axes(image, max_side_px)
    for n, d in enumerate(detections, start=1):
        centre = ((d.u_px + 0.5) / k - 0.5, (d.v_px + 0.5) / k - 0.5)
        ax.add_patch(Circle(centre, d.radius_px * 1.5 / k, fill=False, color="#e69f00", lw=1.0))
        ax.annotate(str(n), centre, xytext=(7, 7), textcoords="offset points", color="#e69f00", fontsize=6)
    return _png(fig, ax, title)


def tags_overlay_png(image: np.ndarray, tags: list, title: str = "", max_side_px: int = 1600) -> bytes:
    """The picture with each printed tag (:class:`dak.vision.tags.Tag`) outlined, its top edge thicker, and its id and
    rotation written beside it (``dak detect --appearance aruco --overlay``)."""
    from matplotlib.patches import Polygon

    fig, ax, k = _photo_axes(image, max_side_px)
    for t in tags:
        quad = (t.corners_px + 0.5) / k - 0.5
        ax.add_patch(Polygon(quad, closed=True, fill=False, color="#e69f00", lw=1.0))
        ax.plot(quad[:2, 0], quad[:2, 1], color="#d55e00", lw=2.0)
        ax.annotate(f"{t.id}: {t.angle_deg:.1f} deg", tuple(quad.max(axis=0)), xytext=(3, 3),
                    textcoords="offset points", color="#e69f00", fontsize=6)  # fmt: skip
    return _png(fig, ax, title)


def centreline_overlay_png(image: np.ndarray, line, base_px, title: str = "", max_side_px: int = 1600) -> bytes:
    """The picture with the finger's region outlined, its centreline (:class:`dak.vision.centreline.Centreline`)
    drawn from the base (a cross) to the tip, and the tip's tangent as an arrow (``dak outline --overlay``)."""
    fig, ax, k = _photo_axes(image, max_side_px)
    ax.contour((np.arange(line.region.shape[1]) + 0.5) / k - 0.5, (np.arange(line.region.shape[0]) + 0.5) / k - 0.5,
               line.region.astype(np.float32), levels=[0.5], colors="#56b4e9", linewidths=0.8)  # fmt: skip
    ax.plot((line.u_px + 0.5) / k - 0.5, (line.v_px + 0.5) / k - 0.5, color="#d55e00", lw=1.2)
    u0, v0 = base_px
    ax.plot([(u0 + 0.5) / k - 0.5], [(v0 + 0.5) / k - 0.5], marker="+", color="#e69f00", ms=9, mew=1.5)
    if len(line.s_px):
        a = math.radians(float(line.tangent_deg[-1]))
        reach = 0.5 * float(np.median(line.width_px)) / k
        tip = ((line.u_px[-1] + 0.5) / k - 0.5, (line.v_px[-1] + 0.5) / k - 0.5)
        ax.annotate("", (tip[0] + reach * math.cos(a), tip[1] - reach * math.sin(a)), tip,
                    arrowprops={"arrowstyle": "->", "color": "#d55e00", "lw": 1.2})  # fmt: skip
    return _png(fig, ax, title)


def tracks_overlay_png(image: np.ndarray, table, title: str = "", max_side_px: int = 1600) -> bytes:
    """A video's detections in one picture (``dak detect VIDEO --overlay``): its last frame, every frame's marks as
    dots coloured by time (dark early, light late), and the last frame's marks circled and numbered.

    ``table`` is ``dak detect``'s table of a video (``frame, time_s, u_px, v_px, radius_px, ...``). A mark that
    jumps, a spot of the colour followed by mistake or a frame where a mark was lost shows as a gap or a stray
    dot along the paths.
    """
    from matplotlib.patches import Circle

    fig, ax, k = _photo_axes(image, max_side_px)
    if len(table):
        ax.scatter(
            (table["u_px"].to_numpy() + 0.5) / k - 0.5, (table["v_px"].to_numpy() + 0.5) / k - 0.5,
            c=table["time_s"].to_numpy(), cmap="viridis", s=2, linewidths=0,
        )  # fmt: skip
        last = table[table["frame"] == table["frame"].max()]
        for n, row in enumerate(last.itertuples(), start=1):
            centre = ((row.u_px + 0.5) / k - 0.5, (row.v_px + 0.5) / k - 0.5)
            ax.add_patch(Circle(centre, row.radius_px * 1.5 / k, fill=False, color="#e69f00", lw=1.0))
            ax.annotate(str(n), centre, xytext=(7, 7), textcoords="offset points", color="#e69f00", fontsize=6)
    return _png(fig, ax, title)


def overlay_png(image: np.ndarray, result: Measurement, title: str = "", max_side_px: int = 1600) -> bytes:
    """Figure 9b-d in one picture, as PNG bytes: the photograph, each marker circled and named, the chain and the axes."""
    from matplotlib.patches import Circle

    fig, ax, k = _photo_axes(image, max_side_px)

    def at(u, v):
        return ((u + 0.5) / k - 0.5, (v + 0.5) / k - 0.5)

    markers = ([result.reference_px] if result.reference_px is not None else []) + list(result.chain_px)
    names = (["R"] if result.reference_px is not None else []) + [f"A{i}" for i in range(len(result.chain_px))]
    for name, d in zip(names, markers):
        r = d.radius_px if math.isfinite(d.radius_px) else 6.0
        ax.add_patch(Circle(at(d.u_px, d.v_px), r * 1.6 / k, fill=False, color="#e69f00", lw=1.0))
        ax.annotate(name, at(d.u_px, d.v_px), xytext=(8, 8), textcoords="offset points", color="#e69f00", fontsize=7)
    chain = np.array([at(d.u_px, d.v_px) for d in result.chain_px])
    ax.plot(chain[:, 0], chain[:, 1], "-", color="#56b4e9", lw=1.0)
    origin, x_axis, y_axis = (at(*p) for p in result.to_pixels(np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])))
    for tip, label in ((x_axis, "x, 10 mm"), (y_axis, "y, 10 mm")):
        ax.annotate("", xy=tip, xytext=origin, arrowprops={"arrowstyle": "->", "color": "#009e73", "lw": 1.2})
        ax.annotate(label, tip, xytext=(4, 4), textcoords="offset points", color="#009e73", fontsize=7)
    return _png(fig, ax, title or f"f = {result.scale_px_per_mm:.3f} px/mm")


def marks_png(
    image: np.ndarray,
    centres_px,
    names: list[str] | None = None,
    colour: tuple[int, int, int] = (230, 159, 0),
    max_width_px: int = 960,
) -> tuple[bytes, float]:
    """The photograph itself, at most ``max_width_px`` wide, each mark circled (and named, with ``names``), as PNG;
    and the scale it was shrunk by. Unlike :func:`overlay_png`'s figure, its pixels are the photograph's (divided by
    the scale), so that a click on it names a pixel of the photograph: the app's page 3 draws its photographs so.
    """
    from PIL import Image, ImageDraw

    rgb = np.clip(np.asarray(image, dtype=np.float32), 0, 1)
    if rgb.ndim == 2:
        rgb = np.repeat(rgb[..., None], 3, axis=2)
    picture = Image.fromarray((rgb * 255 + 0.5).astype(np.uint8))
    scale = max(1.0, picture.width / max_width_px)
    if scale > 1:
        picture = picture.resize(
            (round(picture.width / scale), round(picture.height / scale)), Image.Resampling.LANCZOS
        )
    pen = ImageDraw.Draw(picture)
    radius = 7 if names is not None else 6
    for k, (u, v) in enumerate(centres_px):
        x, y = (u + 0.5) / scale - 0.5, (v + 0.5) / scale - 0.5
        pen.ellipse((x - radius, y - radius, x + radius, y + radius), outline=colour, width=2)
        if names is not None:
            pen.text((x + 9, y - 16), names[k], fill=colour)
    buffer = io.BytesIO()
    picture.save(buffer, format="PNG")
    return buffer.getvalue(), scale


def overlay(image: np.ndarray, result: Measurement, path: str | Path, title: str = "", max_side_px: int = 1600) -> Path:
    """Write :func:`overlay_png` to ``path`` (atomically), the photograph shown at most ``max_side_px`` across."""
    from dak.core._files import atomic_write

    path = Path(path)
    with atomic_write(path, "wb") as stream:
        stream.write(overlay_png(image, result, title, max_side_px))
    return path
