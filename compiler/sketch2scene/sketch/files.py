"""The only sketch module that touches files: read a sketch (PNG with a legend, or
the paper's N-channel one-hot .npy with its category list) and write the one-hot form."""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import jsonio
from ..defaults import MAX_SKETCH_PIXELS, SketchOptions
from ..errors import fail
from ..pictures import read_rgba
from .legend import Legend, category_role, default_legend

ONEHOT_FORMAT = "sketch2scene.onehot/1"


@dataclass
class Sketch:
    """A decoded sketch. masks: bool (C, H, W), row 0 = top of the picture; channels
    may overlap (the one-hot form allows it, a PNG never does)."""

    path: str
    categories: list[str]
    masks: np.ndarray
    sha256: str
    unmatched_px: int = 0
    reading: dict | None = None  # what the picture reader saw (read.Reading.summary), None for one-hot input
    warnings: list = field(default_factory=list)  # Problems of the reading, each saying how to fix it

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W) of the picture, pixels."""
        return self.masks.shape[1], self.masks.shape[2]

    def mask(self, category: str) -> np.ndarray:
        """One category's mask.

        Parameters
        ----------
        category : str
            A name in `categories` (ValueError if the sketch has none).

        Returns
        -------
        (H, W) bool
            The category's pixels, row 0 = top of the picture; a view into `masks`.
        """
        return self.masks[self.categories.index(category)]


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _read_picture(path: Path, legend: Legend, opts: SketchOptions):
    """A sketch picture (PNG, JPEG, ...) read by sketch/read.py: (masks (C, H, W), Reading)."""
    from .read import read_picture

    rgba = read_rgba(path, code="S2S-E120", min_side_px=16)
    extra = []
    if opts.deskew:
        from ..errors import Problem
        from .paper import deskew

        page, quad = deskew(np.ascontiguousarray(rgba[..., :3]))
        if quad is None:
            extra.append(Problem("S2S-W128", "--deskew found no page (a bright quadrilateral on a darker ground); "
                                 "the picture was read as it is: crop it to the page, or photograph the page "
                                 "against a darker surface", file=str(path)))
        else:
            rgba = np.concatenate([page, np.full(page.shape[:2] + (1,), 255, np.uint8)], axis=-1)
    reading = read_picture(rgba, legend, file=str(path))
    reading.warnings = extra + reading.warnings
    masks = np.stack([reading.cat == k for k in range(len(legend.categories))])
    return masks, reading


def _channels_doc(path: Path) -> list[str]:
    doc = jsonio.read_json_file(path, code="S2S-E122", what="one-hot category list")
    cats = doc.get("categories") if isinstance(doc, dict) else None
    if not isinstance(cats, list) or not cats or not all(isinstance(c, str) for c in cats):
        raise fail("S2S-E122", "needs a non-empty list of category names", file=str(path), pointer="/categories", actual=cats)
    for k, c in enumerate(cats):
        if category_role(c) is None:
            raise fail("S2S-E122", "unknown sketch category", file=str(path), pointer=f"/categories/{k}", actual=c)
    if len(set(cats)) != len(cats):
        raise fail("S2S-E122", "a category is listed twice", file=str(path), pointer="/categories", actual=cats)
    return cats


def _read_onehot(path: Path, channels_path: Path | None) -> tuple[np.ndarray, list[str]]:
    file = str(path)
    channels_path = channels_path or path.with_suffix(".json")
    if not channels_path.is_file():
        raise fail("S2S-E122", "a one-hot sketch needs its category list (NAME.json beside it, or --channels)",
                   file=str(channels_path))
    cats = _channels_doc(channels_path)
    try:
        with open(path, "rb") as fh:
            version = np.lib.format.read_magic(fh)
            reader = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
            shape, _, dtype = reader(fh)
    except Exception as exc:
        raise fail("S2S-E120", f"not a .npy array: {exc}", file=file) from None
    if len(shape) != 3 or dtype.kind not in "biuf":
        raise fail("S2S-E122", "one-hot sketch must be a (C, H, W) numeric array", file=file, actual=[list(shape), str(dtype)])
    if shape[0] != len(cats):
        raise fail("S2S-E122", "channel count differs from the category list", file=file, actual=shape[0],
                   expected=f"{len(cats)} ({', '.join(cats)}) from {channels_path.name}")
    if shape[1] * shape[2] > MAX_SKETCH_PIXELS or min(shape[1:]) < 16:
        raise fail("S2S-E120", "sketch size out of range", file=file, actual=list(shape[1:]))
    try:
        data = np.load(path, allow_pickle=False)
    except Exception as exc:
        raise fail("S2S-E120", f"array data is corrupt: {exc}", file=file) from None
    if not np.isfinite(data).all():
        raise fail("S2S-E122", "one-hot sketch has NaN or infinite values", file=file)
    return data > 0.5, cats


def load_sketch(path: Path, opts: SketchOptions | None = None, legend_path: Path | None = None,
                channels_path: Path | None = None) -> Sketch:
    """A sketch picture (PNG or JPEG: colors per the legend, on paper of any color;
    transparent = blank) or a one-hot .npy (C, H, W) with its category list."""
    opts = opts or SketchOptions()
    path = Path(path)
    if not path.is_file():
        raise fail("S2S-E120", "sketch file does not exist", file=str(path))
    if path.suffix.lower() == ".npy":
        masks, cats = _read_onehot(path, channels_path)
        return Sketch(str(path), cats, masks, _sha256(path))
    legend = load_legend_or_default(legend_path)
    masks, reading = _read_picture(path, legend, opts)
    return Sketch(str(path), list(legend.categories), masks, _sha256(path), reading.unmatched_px, reading.summary(),
                  list(reading.warnings))


def load_legend_or_default(legend_path: Path | None) -> Legend:
    """The user's legend file (schemas/legend.schema.json), or the paper's colors without one."""
    from .legend import load_legend

    return load_legend(Path(legend_path)) if legend_path else default_legend()


def write_onehot(sketch: Sketch, out_path: Path) -> Path:
    """Write (C, H, W) uint8 0/1 as .npy plus NAME.json listing the channel order;
    both land whole or not at all. Returns the category-list path."""
    out_path = Path(out_path)
    if out_path.suffix.lower() != ".npy":
        raise fail("S2S-E901", "one-hot output must end in .npy", actual=str(out_path))
    side = out_path.with_suffix(".json")
    doc = {"format": ONEHOT_FORMAT, "categories": sketch.categories, "layout": "CHW, uint8 0/1, row 0 = top",
           "source": {"path": Path(sketch.path).name, "sha256": sketch.sha256}}
    out_path.parent.mkdir(parents=True, exist_ok=True)
    for target, write in ((out_path, lambda fh: np.save(fh, sketch.masks.astype(np.uint8), allow_pickle=False)),
                          (side, lambda fh: fh.write((json.dumps(doc, indent=2) + "\n").encode()))):
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                write(fh)
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    return side
