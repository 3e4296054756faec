"""The only `understand` module that touches files: read the input image, write the
scene folder (format sketch2scene.scene/1) whole or not at all."""
from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ..defaults import UNDERSTAND_MIN_IMAGE_PX
from ..errors import fail
from ..pictures import read_rgba

SCENE_FORMAT = "sketch2scene.scene/1"


def load_image(path: Path) -> np.ndarray:
    """The input image, transparency composited on white.

    Parameters
    ----------
    path : Path
        A picture Pillow reads, at least UNDERSTAND_MIN_IMAGE_PX (32) pixels a side
        (S2S-E132 otherwise).

    Returns
    -------
    (H, W, 3) uint8
        sRGB, row 0 = top.
    """
    if not Path(path).is_file():
        raise fail("S2S-E132", "image file does not exist", file=str(path))
    rgba = read_rgba(path, code="S2S-E132", min_side_px=UNDERSTAND_MIN_IMAGE_PX).astype(np.float64)
    a = rgba[..., 3:4] / 255.0
    return np.rint(rgba[..., :3] * a + 255.0 * (1 - a)).astype(np.uint8)


def write_scene(out_dir: Path, scene_doc: dict, reference: np.ndarray, basemap: np.ndarray, depth: np.ndarray,
                labels: np.ndarray, instances: list[dict]) -> None:
    """Write a scene folder (scene.json, image.png, basemap.png, depth.npy, terrain_labels.png,
    objects.json) in a temporary sibling folder and rename it into place; an existing non-empty
    out_dir is refused (S2S-E902) and left as it was.

    Parameters
    ----------
    out_dir : Path
        The scene folder to create.
    scene_doc : dict
        scene.json's document.
    reference : (H, W, 3) uint8
        The image, sRGB.
    basemap : (H, W, 3) uint8
        The ground without objects, sRGB.
    depth : (H, W) float
        The depth scene_doc names (stored as float32), NaN where no terrain.
    labels : (H, W) uint8
        Class index per pixel, 255 = no terrain.
    instances : list of dict
        objects.json's instances.
    """
    from PIL import Image

    out_dir = Path(out_dir)
    if out_dir.exists() and (not out_dir.is_dir() or any(out_dir.iterdir())):
        raise fail("S2S-E902", "output folder exists and is not empty; nothing was overwritten", file=str(out_dir))
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        Image.fromarray(reference).save(tmp / "image.png")
        Image.fromarray(basemap).save(tmp / "basemap.png")
        np.save(tmp / "depth.npy", depth.astype(np.float32), allow_pickle=False)
        Image.fromarray(labels, mode="L").save(tmp / "terrain_labels.png")
        (tmp / "objects.json").write_text(json.dumps({"instances": instances}, indent=1, sort_keys=True) + "\n")
        (tmp / "scene.json").write_text(json.dumps(scene_doc, indent=2, sort_keys=True) + "\n")
        if out_dir.exists():
            out_dir.rmdir()  # empty, checked above
        os.rename(tmp, out_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
