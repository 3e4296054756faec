"""Terrain classes for ground the camera could not see.

Visible vertices take the label of their source pixel. A hidden vertex (the far
side of a hill) starts from its nearest visible vertex, and is relabelled when that
label is unlikely for its terrain shape: materials follow height and slope, so a
per-scene histogram P(class | height, slope) learnt from the visible vertices gives
the most likely class there instead (e.g. rock on a steep hidden back slope)."""
from __future__ import annotations

import numpy as np

from ..defaults import (LABEL_HIST_BINS as HIST_BINS, LABEL_MIN_VISIBLE, LABEL_PRIOR_COUNT, LABEL_RELABEL_BELOW,
                        LABEL_SAMPLE_M, LABEL_SLOPE_SMOOTH_M)
from . import kernels
from .filters import smooth


def labels_from_sources(visible: np.ndarray, source_px: np.ndarray, labels_px: np.ndarray,
                        basemap: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The class and color of each vertex: those of the source pixel of its nearest visible vertex
    (itself where visible), so hidden ground takes its neighbour's, not a sample across the
    occlusion gap.

    The nearest visible vertex comes from OpenCV's Voronoi labels of a 5 x 5-mask
    Euclidean distance transform: within 3% of the exact nearest distance, at a
    fifteenth of the cost of an exact feature transform.

    Parameters
    ----------
    visible : (R, R) bool
        Vertices the image sees.
    source_px : (R, R) int64
        Flat pixel index (row * W + col) of each visible vertex's source pixel.
    labels_px : (H, W) uint8
        The image's terrain classes.
    basemap : (H, W, 3) uint8
        The image's ground colors, sRGB.

    Returns
    -------
    class_idx : (R, R) uint8
        Class indices, row 0 = south.
    colors : (R, R, 3) uint8
        sRGB.
    """
    import cv2

    visible = np.ascontiguousarray(visible, dtype=bool)
    if visible.all():
        voronoi = np.arange(1, visible.size + 1, dtype=np.int32).reshape(visible.shape)
    else:
        _, voronoi = cv2.distanceTransformWithLabels((~visible).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_5,
                                                     labelType=cv2.DIST_LABEL_PIXEL)
    class_idx = np.empty(visible.shape, dtype=np.uint8)
    colors = np.empty(visible.shape + (3,), dtype=np.uint8)
    kernels.gather_sources(voronoi, np.flatnonzero(visible), np.ascontiguousarray(source_px, dtype=np.int64),
                           np.ascontiguousarray(labels_px, dtype=np.uint8).reshape(-1),
                           np.ascontiguousarray(basemap, dtype=np.uint8).reshape(-1, 3), class_idx, colors)
    return class_idx, colors


def infer_hidden_labels(class_idx: np.ndarray, visible: np.ndarray, heights_m: np.ndarray, cell_m: float,
                        n_classes: int, keep: np.ndarray | None = None) -> np.ndarray:
    """Hidden vertices relabelled where their nearest visible label is unlikely for their height and
    slope (P(class | height, slope) learnt from the visible vertices).

    Parameters
    ----------
    class_idx : (R, R) uint8
        Class indices per vertex.
    visible : (R, R) bool
        Vertices the image sees (fewer than LABEL_MIN_VISIBLE: nothing is relabelled).
    heights_m : (R, R) float
        Heights in meters.
    cell_m : float
        Vertex spacing, meters.
    n_classes : int
        Classes 0 .. n_classes - 1.
    keep : (R, R) bool, optional
        Vertices never to relabel (e.g. water and roads, whose extent is drawn).

    Returns
    -------
    (R, R) uint8
        A copy with the relabelled vertices (class_idx itself when none can change).
    """
    hidden = ~visible if keep is None else ~visible & ~keep
    if not hidden.any() or visible.sum() < LABEL_MIN_VISIBLE:
        return class_idx
    # Height and slope statistics are scene-wide and the slope is smoothed over
    # LABEL_SLOPE_SMOOTH_M, so vertices every ~LABEL_SAMPLE_M carry the same information as all of them.
    k = max(1, int(LABEL_SAMPLE_M / cell_m))
    h32 = heights_m.astype(np.float32)
    coarse = h32[::k, ::k]
    gz, gx = np.gradient(coarse, np.float32(cell_m * k))
    slope = smooth(np.hypot(gx, gz), max(2.0, LABEL_SLOPE_SMOOTH_M / (cell_m * k)))  # the same meters at any resolution
    del gz, gx
    lo, span = float(h32.min()), max(float(np.ptp(h32)), 1e-9)

    def height_bin(h: np.ndarray) -> np.ndarray:
        return np.clip(((h - lo) * (HIST_BINS / span)).astype(np.int32), 0, HIST_BINS - 1)

    slope_bin = np.clip((np.arctan(slope) * (HIST_BINS / (np.pi / 2))).astype(np.int32), 0, HIST_BINS - 1)
    seen = visible[::k, ::k]
    bins = height_bin(coarse[seen]) * HIST_BINS + slope_bin[seen]
    n_bins = HIST_BINS * HIST_BINS
    hist = np.bincount(bins * n_classes + class_idx[::k, ::k][seen].astype(np.int32), minlength=n_bins * n_classes)
    hist = hist.reshape(n_bins, n_classes).astype(np.float64)
    prob = (hist + LABEL_PRIOR_COUNT) / (hist.sum(axis=1, keepdims=True) + LABEL_PRIOR_COUNT * n_classes)
    rows, cols = np.nonzero(hidden)
    b = height_bin(h32[rows, cols]) * HIST_BINS + slope_bin[rows // k, cols // k]
    c = class_idx[rows, cols]
    likely = prob[b, c] >= LABEL_RELABEL_BELOW
    out = class_idx.copy()
    out[rows, cols] = np.where(likely, c, np.argmax(prob[b], axis=1))
    return out
