"""objects.json of a scene folder: COCO-style instances -> boolean masks.

`{"instances": [{"id", "category", "segmentation", "bbox": [x, y, w, h], "score"}]}`,
pixels of the reference image. `segmentation` is COCO RLE (uncompressed `counts`
list or compressed string, column-major), a COCO polygon list, or
`{"png": "masks/12.png"}`. Bad instances are reported by id, never raised as a
traceback: the caller decides (skip with a warning, or fail with --strict).
"""
from __future__ import annotations

import math

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from .. import jsonio
from ..errors import Problem, fail

MAX_INSTANCES = 10_000
MAX_POLYGON_POINTS = 100_000  # per instance, all its polygons together
MAX_POLYGON_PERIMETER_PER_PX = 512  # outline length (L-infinity steps) per pixel of h + w


@dataclass
class Instance:
    """One object instance. The mask is kept cropped to its bounding box, so a few
    hundred instances of a 4096-pixel image cost megabytes, not gigabytes."""

    id: str
    category: str
    crop: np.ndarray  # bool (h, w): the mask inside its bounding box
    origin: tuple[int, int]  # (row, column) of crop[0, 0] in the image
    image_shape: tuple[int, int]  # (H, W) of the reference image
    score: float
    bbox: tuple[float, float, float, float] | None

    @property
    def mask(self) -> np.ndarray:
        """The full-image mask, built on demand.

        Returns
        -------
        (H, W) bool
            H x W = image_shape, row 0 = top.
        """
        full = np.zeros(self.image_shape, bool)
        r0, c0 = self.origin
        full[r0 : r0 + self.crop.shape[0], c0 : c0 + self.crop.shape[1]] = self.crop
        return full

    def window(self, margin_px: int) -> tuple[np.ndarray, tuple[int, int]]:
        """The mask over its bounding box widened by margin_px on each side (clipped to the image):
        per-instance work reads this window, not the whole image.

        Parameters
        ----------
        margin_px : int
            Pixels added on each side.

        Returns
        -------
        mask : (h, w) bool
            The window, row 0 = its top.
        origin : (int, int)
            The image pixel (row, column) of mask[0, 0].
        """
        r0, c0 = self.origin
        h, w = self.crop.shape
        wr0, wc0 = max(r0 - margin_px, 0), max(c0 - margin_px, 0)
        wr1, wc1 = min(r0 + h + margin_px, self.image_shape[0]), min(c0 + w + margin_px, self.image_shape[1])
        out = np.zeros((wr1 - wr0, wc1 - wc0), bool)
        out[r0 - wr0 : r0 - wr0 + h, c0 - wc0 : c0 - wc0 + w] = self.crop
        return out, (wr0, wc0)

    @property
    def area_px(self) -> int:
        """Pixels in the mask."""
        return int(self.crop.sum())

    @classmethod
    def from_mask(cls, iid: str, category: str, mask: np.ndarray, score: float, bbox) -> "Instance":
        """An instance from a full-image mask with at least one pixel, kept cropped to its bounding box.

        Parameters
        ----------
        iid : str
            The instance's id.
        category : str
        mask : (H, W) bool
            Row 0 = top.
        score : float
            The detector's confidence, 0..1.
        bbox : (x, y, w, h) of float or None
            objects.json's box, pixels.

        Returns
        -------
        Instance
        """
        crop, origin = _crop(mask)
        return cls(iid, category, crop, origin, tuple(mask.shape), score, bbox)


def _crop(mask: np.ndarray) -> tuple[np.ndarray, tuple[int, int]]:
    """(the mask inside its bounding box, (row, column) of its first pixel); an
    empty (0, 0) crop for a mask without pixels."""
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    if rows.size == 0:
        return np.zeros((0, 0), bool), (0, 0)
    r0, r1, c0, c1 = int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1
    return mask[r0:r1, c0:c1].astype(bool), (r0, c0)  # a copy: the full mask is not kept alive


def _crop_rle(rle) -> tuple[np.ndarray, tuple[int, int]]:
    """_crop of a COCO RLE mask: the bounding box from the runs (pycocotools.toBbox,
    exact), so of the full-image decode only the box is read and converted."""
    import pycocotools.mask as cocomask

    if int(cocomask.area(rle)) == 0:
        return np.zeros((0, 0), bool), (0, 0)
    c0, r0, w, h = (int(v) for v in cocomask.toBbox(rle))
    return cocomask.decode(rle)[r0 : r0 + h, c0 : c0 + w].astype(bool), (r0, c0)


def _is_box(bbox: Any) -> bool:
    """[x, y, w, h] of finite numbers; anything else is ignored (the mask decides)."""
    return (isinstance(bbox, list) and len(bbox) == 4
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in bbox))


def _bad(iid: str, k: int, message: str, actual: Any = None) -> Problem:
    return Problem("S2S-E113", f"instance {iid}: {message}", file="objects.json", pointer=f"/instances/{k}", actual=actual)


def _decode(seg: Any, shape: tuple[int, int], root: Path, iid: str, k: int) -> tuple[np.ndarray, tuple[int, int]] | Problem:
    """(crop, origin) of the mask (see _crop), or the problem with it."""
    import pycocotools.mask as cocomask

    h, w = shape
    if isinstance(seg, dict) and "counts" in seg:
        size = seg.get("size")
        if not (isinstance(size, list) and len(size) == 2 and all(isinstance(v, int) for v in size)):
            return _bad(iid, k, "RLE size must be [height, width]", size)
        if tuple(size) != (h, w):
            return _bad(iid, k, f"mask size differs from the image ({h} x {w})", size)
        counts = seg["counts"]
        if isinstance(counts, list):
            if not all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c <= h * w for c in counts):
                return _bad(iid, k, "RLE counts must be non-negative integers")
            if sum(counts) != h * w:
                return _bad(iid, k, "RLE counts do not sum to height * width", [sum(counts), h * w])
            rle = cocomask.frPyObjects({"size": size, "counts": counts}, h, w)
        elif isinstance(counts, str):
            rle = {"size": size, "counts": counts.encode("ascii", "replace")}
        else:
            return _bad(iid, k, "RLE counts must be a list or a string", type(counts).__name__)
        try:
            if isinstance(counts, str) and int(cocomask.area(rle)) > h * w:
                return _bad(iid, k, "compressed RLE covers more than the image")
            return _crop_rle(rle)
        except Exception as exc:
            return _bad(iid, k, f"RLE does not decode: {exc}")
    if isinstance(seg, list):
        if not seg or not all(isinstance(p, list) and len(p) >= 6 and len(p) % 2 == 0 for p in seg):
            return _bad(iid, k, "polygons must be lists of at least 3 x, y pairs")
        flat = [v for p in seg for v in p]
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in flat):
            return _bad(iid, k, "polygon coordinates must be finite numbers")
        # pycocotools rasterizes in 32-bit integers at 5x and walks every edge: bounded
        # coordinates, point count and perimeter keep it inside its arrays and memory.
        side = max(h, w)
        if len(flat) > 2 * MAX_POLYGON_POINTS:
            return _bad(iid, k, f"polygons have more than {MAX_POLYGON_POINTS} points in all", len(flat) // 2)
        if not all(-side <= v <= 2 * side for v in flat):
            return _bad(iid, k, f"polygon coordinates must lie in -{side}..{2 * side} (one image size around the image)",
                        [min(flat), max(flat)])
        perimeter = sum(float(np.abs(np.diff(np.asarray(p + p[:2], float).reshape(-1, 2), axis=0)).max(axis=1).sum()) for p in seg)
        if perimeter > MAX_POLYGON_PERIMETER_PER_PX * (h + w):
            return _bad(iid, k, "polygon outlines are too long for the image", round(perimeter))
        rles = cocomask.frPyObjects([[float(v) for v in p] for p in seg], h, w)
        return _crop_rle(cocomask.merge(rles))
    if isinstance(seg, dict) and "png" in seg:
        rel = seg["png"]
        if not isinstance(rel, str) or rel.startswith("/") or ".." in Path(rel).parts or "\\" in rel:
            return _bad(iid, k, "mask path leaves the scene folder", rel)
        try:
            path = (root / rel).resolve()
            ok = path.is_relative_to(root.resolve()) and path.is_file()
        except OSError:
            ok = False
        if not ok:
            return _bad(iid, k, "mask file is missing or outside the scene folder", rel[:200])
        try:
            with Image.open(path) as im:
                if im.size != (w, h):
                    return _bad(iid, k, f"mask size differs from the image ({w} x {h})", list(im.size))
                return _crop(np.asarray(im.convert("L")) > 127)
        except Exception as exc:
            return _bad(iid, k, f"mask PNG does not decode: {exc}", rel)
    return _bad(iid, k, "unknown segmentation encoding (expected RLE, polygons or png)")


def load_instances(path: Path, root: Path, shape: tuple[int, int]) -> tuple[list[Instance], list[Problem]]:
    """Decoded instances and one problem per bad instance (empty, mis-sized, unknown
    encoding, duplicate id). The document itself being malformed raises S2S-E103."""
    try:
        data = jsonio.read_regular(Path(path), limit=jsonio.MAX_JSON_BYTES, what="objects.json", too_large_code="S2S-E110")
    except OSError as exc:
        raise fail("S2S-E105", f"cannot read objects.json: {exc.strerror or exc}", file="objects.json") from None
    doc = jsonio.parse_json(data, file="objects.json", code="S2S-E102")
    if not isinstance(doc, dict) or not isinstance(doc.get("instances"), list):
        raise fail("S2S-E103", "objects.json must be an object with an instances list", file="objects.json", pointer="/instances")
    items = doc["instances"]
    if len(items) > MAX_INSTANCES:
        raise fail("S2S-E110", "too many instances", file="objects.json", pointer="/instances", actual=len(items),
                   expected=f"<= {MAX_INSTANCES}")
    instances, problems, seen = [], [], set()
    for k, item in enumerate(items):
        if not isinstance(item, dict):
            problems.append(_bad(str(k), k, "instance is not an object"))
            continue
        iid = item.get("id", k)
        iid = str(iid) if isinstance(iid, (str, int)) and not isinstance(iid, bool) else str(k)
        category = item.get("category")
        if not isinstance(category, str) or not category:
            problems.append(_bad(iid, k, "category must be a non-empty string", category))
            continue
        if iid in seen:
            problems.append(_bad(iid, k, "duplicate instance id"))
            continue
        seen.add(iid)
        decoded = _decode(item.get("segmentation"), shape, Path(root), iid, k)
        if isinstance(decoded, Problem):
            problems.append(decoded)
            continue
        crop, origin = decoded
        if crop.size == 0:
            problems.append(_bad(iid, k, "mask is empty"))
            continue
        score = item.get("score", 1.0)
        bbox = item.get("bbox")
        instances.append(Instance(iid, category, crop, origin, tuple(shape),
                                  float(score) if isinstance(score, (int, float)) and not isinstance(score, bool) else 1.0,
                                  tuple(float(v) for v in bbox) if _is_box(bbox) else None))
    return instances, problems
