"""Each report's key figure (the cell tagged ``key-figure``, else its first PNG) and its thumbnail."""

from __future__ import annotations

import base64
import io
from pathlib import Path
from typing import Any

THUMBNAIL_WIDTH_PX = 360
KEY_FIGURE_TAG = "key-figure"


def key_figure(nb: Any) -> bytes | None:
    """The PNG bytes of a notebook's key figure (cell tagged ``key-figure``, else its first PNG), or None."""
    cells = [c for c in nb.cells if c.cell_type == "code"]
    tagged = [c for c in cells if KEY_FIGURE_TAG in c.get("metadata", {}).get("tags", [])]
    for cell in tagged + cells:
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            if "image/png" in data:
                return base64.b64decode(data["image/png"])
    return None


def write_thumbnail(png: bytes, destination: Path, width_px: int = THUMBNAIL_WIDTH_PX) -> Path:
    """Write ``png`` scaled to ``width_px`` wide (never enlarged) as a PNG; deterministic bytes."""
    from PIL import Image

    from dak.core._files import atomic_path

    with Image.open(io.BytesIO(png)) as image:
        image = image.convert("RGB")
        if image.width > width_px:
            image = image.resize((width_px, round(image.height * width_px / image.width)), Image.Resampling.LANCZOS)
        destination.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(destination) as tmp:
            image.save(tmp, format="PNG", optimize=True)
    return destination
