"""Reading input pictures (sketches, concept images) with size limits checked from
the header before decoding."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .defaults import MAX_SKETCH_PIXELS
from .errors import fail


def read_rgba(path: Path, *, code: str, min_side_px: int) -> np.ndarray:
    """A picture's pixels as RGBA; unreadable, corrupt or out-of-range pictures raise `code` naming the file.

    Parameters
    ----------
    path : Path
        Any format Pillow reads; at most MAX_SKETCH_PIXELS pixels, checked before decoding.
    code : str
        The error code (S2S-Ennn) of every failure.
    min_side_px : int
        The shortest side allowed, pixels.

    Returns
    -------
    (H, W, 4) uint8
        sRGB and alpha as stored (Pillow's RGBA conversion), row 0 = top.
    """
    from PIL import Image

    file = str(path)
    try:
        image = Image.open(path)
    except Image.DecompressionBombError:
        raise fail(code, "image too large (refused before decoding)", file=file, expected=f"<= {MAX_SKETCH_PIXELS} pixels") from None
    except Exception as exc:
        raise fail(code, f"not a readable image: {exc}", file=file) from None
    w, h = image.size
    if w * h > MAX_SKETCH_PIXELS or min(w, h) < min_side_px:
        raise fail(code, "image size out of range", file=file, actual=[w, h],
                   expected=f"{min_side_px} px a side at least, {MAX_SKETCH_PIXELS} pixels at most")
    try:
        return np.asarray(image.convert("RGBA"))
    except Exception as exc:
        raise fail(code, f"image data is corrupt: {exc}", file=file) from None
