"""Contact sheet: captioned pictures side by side, scaled to one height."""
from __future__ import annotations

import numpy as np

from ...defaults import SHEET_CAPTION_PX as CAPTION_PX, SHEET_ROW_PX


def contact_sheet(pictures: dict[str, np.ndarray], row_px: int = SHEET_ROW_PX) -> np.ndarray:
    """Captioned pictures side by side, each scaled to row_px high (Lanczos), its caption above it,
    in the given order.

    Parameters
    ----------
    pictures : dict of str to (H, W, 3) or (H, W, 4) uint8
        Caption -> sRGB picture (alpha ignored); at least one.
    row_px : int
        The pictures' height, pixels.

    Returns
    -------
    (row_px + 28, W, 3) uint8
        sRGB on white; W is the sum of the scaled widths plus 8 pixels each.
    """
    from PIL import Image, ImageDraw

    tiles = []
    for caption, img in pictures.items():
        im = Image.fromarray(np.ascontiguousarray(img[..., :3]))
        w = max(1, round(im.width * row_px / im.height))
        tile = Image.new("RGB", (w + 8, row_px + CAPTION_PX + 8), (255, 255, 255))
        tile.paste(im.resize((w, row_px), Image.Resampling.LANCZOS), (4, CAPTION_PX + 4))
        ImageDraw.Draw(tile).text((6, 4), caption, fill=(0, 0, 0))
        tiles.append(np.asarray(tile))
    return np.concatenate(tiles, axis=1)
