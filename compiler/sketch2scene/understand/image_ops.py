"""Classical image operations of `understand`: the page background, terrain labels
from basemap colors, the empty basemap by inpainting (OpenCV), masks as COCO RLE."""
from __future__ import annotations

import numpy as np
from scipy import ndimage

from ..defaults import TERRAIN_COLOR_PROTOTYPES, UnderstandOptions


def background_mask(rgb: np.ndarray, opts: UnderstandOptions) -> np.ndarray:
    """Near-white pixels connected to the image border (the page around an isometric diorama): no terrain there.

    Parameters
    ----------
    rgb : (H, W, 3) uint8
        sRGB.
    opts : UnderstandOptions
        background_min_value: every channel at least this (0..255) is near-white.

    Returns
    -------
    (H, W) bool
    """
    light = (rgb >= opts.background_min_value).all(axis=-1)
    lab, _ = ndimage.label(light)
    border = np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))
    return np.isin(lab, border[border > 0])


def inpaint_basemap(rgb: np.ndarray, foreground: np.ndarray, opts: UnderstandOptions) -> np.ndarray:
    """The image with the foreground objects removed: masks grown a little (object edges and
    shadows), filled by Telea's method.

    Parameters
    ----------
    rgb : (H, W, 3) uint8
        sRGB.
    foreground : (H, W) bool
        Object pixels.
    opts : UnderstandOptions
        inpaint_dilate_px and inpaint_radius_px.

    Returns
    -------
    (H, W, 3) uint8
        sRGB; a copy of rgb when there is no foreground.
    """
    import cv2

    if not foreground.any():
        return rgb.copy()
    grown = ndimage.binary_dilation(foreground, iterations=opts.inpaint_dilate_px)
    bgr = np.ascontiguousarray(rgb[..., ::-1])
    out = cv2.inpaint(bgr, grown.astype(np.uint8) * 255, opts.inpaint_radius_px, cv2.INPAINT_TELEA)
    return np.ascontiguousarray(out[..., ::-1])


def terrain_labels(basemap: np.ndarray, background: np.ndarray, opts: UnderstandOptions) -> tuple[np.ndarray, list[str]]:
    """Terrain classes of a basemap: each pixel takes the nearest color prototype in CIELAB
    (lightness weighted by label_lightness_weight), then each SLIC superpixel takes its majority class.

    Parameters
    ----------
    basemap : (H, W, 3) uint8
        sRGB.
    background : (H, W) bool
        No-terrain pixels.
    opts : UnderstandOptions
        label_superpixel_px: pixels per superpixel; label_min_superpixels,
        label_slic_compactness, label_lightness_weight.

    Returns
    -------
    labels : (H, W) uint8
        Class index, 255 = no terrain.
    classes : list of str
        The class names (TERRAIN_COLOR_PROTOTYPES' order).
    """
    from skimage.color import rgb2lab
    from skimage.segmentation import slic

    classes = list(TERRAIN_COLOR_PROTOTYPES)
    protos, proto_class = [], []
    for k, name in enumerate(classes):
        protos += TERRAIN_COLOR_PROTOTYPES[name]
        proto_class += [k] * len(TERRAIN_COLOR_PROTOTYPES[name])
    lab = rgb2lab(basemap.astype(np.float64) / 255.0)
    plab = rgb2lab(np.asarray(protos, dtype=np.float64)[None])[0]
    w = np.array([opts.label_lightness_weight, 1.0, 1.0])
    d = np.linalg.norm((lab[..., None, :] - plab[None, None]) * w, axis=-1)
    pixel_class = np.asarray(proto_class, np.uint8)[np.argmin(d, axis=-1)]
    n_segments = max(opts.label_min_superpixels, basemap.shape[0] * basemap.shape[1] // opts.label_superpixel_px)
    segments = slic(basemap, n_segments=n_segments, compactness=opts.label_slic_compactness, start_label=0, mask=~background)
    labels = np.full(basemap.shape[:2], 255, np.uint8)
    inside = segments >= 0
    if inside.any():
        seg = segments[inside]
        votes = np.zeros((seg.max() + 1, len(classes)), np.int64)
        np.add.at(votes, (seg, pixel_class[inside]), 1)
        labels[inside] = np.argmax(votes, axis=1)[seg].astype(np.uint8)
    labels[background] = 255
    return labels, classes


def rle(mask: np.ndarray) -> dict:
    """A mask as COCO compressed RLE (pycocotools: column-major).

    Parameters
    ----------
    mask : (H, W) bool

    Returns
    -------
    dict
        {"size": [H, W], "counts": str}.
    """
    from pycocotools import mask as coco

    enc = coco.encode(np.asfortranarray(mask.astype(np.uint8)))
    return {"size": [int(v) for v in enc["size"]], "counts": enc["counts"].decode("ascii")}


def nms(boxes: np.ndarray, scores: np.ndarray, iou_max: float) -> list[int]:
    """Greedy non-maximum suppression, best score first.

    Parameters
    ----------
    boxes : (N, 4) float
        x0, y0, x1, y1 in pixels.
    scores : (N,) float
    iou_max : float
        A box overlapping a kept one by more IoU than this is dropped.

    Returns
    -------
    list of int
        Indices of the kept boxes, best score first.
    """
    order = list(np.argsort(-scores, kind="stable"))
    keep: list[int] = []
    for i in order:
        ok = True
        for j in keep:
            x0, y0 = max(boxes[i, 0], boxes[j, 0]), max(boxes[i, 1], boxes[j, 1])
            x1, y1 = min(boxes[i, 2], boxes[j, 2]), min(boxes[i, 3], boxes[j, 3])
            inter = max(0.0, x1 - x0) * max(0.0, y1 - y0)
            area = lambda b: (b[2] - b[0]) * (b[3] - b[1])  # noqa: E731
            if inter / max(area(boxes[i]) + area(boxes[j]) - inter, 1e-9) > iou_max:
                ok = False
                break
        if ok:
            keep.append(int(i))
    return keep
