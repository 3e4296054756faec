"""Preview pictures written into every bundle's previews/: north-up maps (shaded
heightmap, splat composite with a legend, placements overlay), an isometric render
of the compiled scene with the input's camera, and a contact sheet that puts the
input beside the result. Reads only the bundle model (and the input pictures given)."""
from __future__ import annotations

import numpy as np

from ...bundle.codecs import png_bytes
from ...bundle.model import Bundle
from ...defaults import PREVIEW_PNG_LEVEL, PREVIEW_PX
from ...geometry.camera import OrthoCamera
from .maps import heightmap_preview, placements_preview, splat_preview
from .render import render_bundle
from .sheet import contact_sheet


def previews(bundle: Bundle, inputs: dict[str, np.ndarray] | None = None, size_px: int = PREVIEW_PX,
             camera: OrthoCamera | None = None) -> dict[str, bytes]:
    """The preview pictures of a bundle, as PNG files.

    Parameters
    ----------
    bundle : Bundle
    inputs : dict of str to (H, W, 3) uint8, optional
        Captioned sRGB pictures the bundle was built from (sketch, concept image),
        shown first on the contact sheet.
    size_px : int
        The side of the maps and the render's width, pixels.
    camera : OrthoCamera, optional
        The view of the render; None: the scene camera in the build report (no render
        without one).

    Returns
    -------
    dict of str to bytes
        Bundle path ("previews/heightmap.png", ..., "previews/contact-sheet.png") ->
        PNG bytes (RGB).
    """
    pictures = {"heightmap": heightmap_preview(bundle, size_px), "splat": splat_preview(bundle, size_px),
                "placements": placements_preview(bundle, size_px)}
    rendered = render_bundle(bundle, size_px, camera)
    if rendered is not None:
        pictures["render"] = rendered
    sheet = contact_sheet({**(inputs or {}), **({"compiled scene, same camera": rendered} if rendered is not None else {}),
                           "splat": pictures["splat"], "placements": pictures["placements"]})
    out = {f"previews/{name}.png": png_bytes(img, "RGB", PREVIEW_PNG_LEVEL) for name, img in pictures.items()}
    out["previews/contact-sheet.png"] = png_bytes(sheet, "RGB", PREVIEW_PNG_LEVEL)
    return out
