"""Reading photographs: PNG, JPEG or TIFF, 8 or 16 bits, grey or colour, as float32; CMYK named as such."""

from __future__ import annotations

import io as io_bytes
import warnings
from pathlib import Path

import numpy as np

from dak.core._files import NamedBytes
from dak.core.exceptions import DataError

#: the largest photograph read (pixels): 64 megapixels, 768 MB as float32 RGB. Phones write 12-50 MP; a larger
#: file is refused before it is decoded, so that one upload cannot take the memory a class shares
MAX_PIXELS = 64_000_000


def read_image(path: str | Path | NamedBytes) -> np.ndarray:
    """A photograph as float32 in 0..1, ``(H, W)`` grey or ``(H, W, 3)`` RGB; one clear error if it cannot be used.

    ``path`` may be a :class:`~dak.core.NamedBytes` (an upload held in memory), named in errors as a file is.

    A 12-megapixel colour photograph takes 144 MB this way (float64 would take twice that); measure
    photographs one at a time (:func:`dak.vision.measure.measure_images` does).

    Raises
    ------
    DataError
        Naming the file: missing, not an image, too small, larger than :data:`MAX_PIXELS` (checked
        before it is decoded), or a CMYK JPEG (printing colours, which phones and cameras do not write;
        it needs converting to RGB first).
    """
    from PIL import Image
    from skimage import io

    path = path if isinstance(path, NamedBytes) else Path(path)
    source = io_bytes.BytesIO(path.content) if isinstance(path, NamedBytes) else path
    if isinstance(path, Path) and not path.exists():
        raise DataError("image not found", path)
    size = None
    try:
        with warnings.catch_warnings(), Image.open(source) as probe:
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)  # the limit below is ours, and lower
            mode, size = probe.mode, probe.size
    except Image.DecompressionBombError:  # over PIL's own limit (179 MP), far over ours
        size = (MAX_PIXELS, 2)
        mode = None
    except Exception:  # noqa: BLE001 - PIL cannot open it: let the general reader try, and say why it failed
        mode = None
    if size is not None and size[0] * size[1] > MAX_PIXELS:
        what = f"{size[0]}x{size[1]} pixels" if size[1] > 2 else "far more pixels"
        raise DataError(
            f"{what}, more than the {MAX_PIXELS / 1e6:g} megapixels dak reads (a photograph takes 12 bytes a pixel "
            "as it is measured): scale it down first, e.g. to 4000 pixels wide",
            path,
        )
    if mode == "CMYK":
        raise DataError(
            "a CMYK image (the printer's colours): save it as RGB first, e.g. in GIMP or with "
            "`convert in.jpg -colorspace sRGB out.jpg`",
            path,
        )
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # imageio's plugin probing on a file it cannot read
            image = io.imread(io_bytes.BytesIO(path.content) if isinstance(path, NamedBytes) else path)
    except Exception as exc:  # noqa: BLE001 - every decoder's own exception becomes one clear line
        first = str(exc).splitlines()[0] if str(exc) else ""
        raise DataError(f"cannot read the image ({type(exc).__name__}: {first})", path) from None
    if image.ndim == 3 and image.shape[-1] == 4:
        image = image[..., :3]
    if image.ndim == 3 and image.shape[-1] == 1:
        image = image[..., 0]
    if image.ndim not in (2, 3) or min(image.shape[:2]) < 16 or (image.ndim == 3 and image.shape[-1] != 3):
        raise DataError(f"not a photograph (array of shape {image.shape})", path)
    from skimage.util import img_as_float32

    out = img_as_float32(image)  # 8, 16 or 32 bits to 0..1; a float image as it is
    return out if image.dtype.kind in "bu" else np.clip(out, 0, 1)  # signed or float: nothing below 0 or above 1
