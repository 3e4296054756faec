"""Terrain classes for ground the camera could not see.

Visible vertices take the label of their source pixel. A hidden vertex (the far
side of a hill) starts from its nearest visible vertex, and is relabelled when that
label is unlikely for its terrain shape: materials follow height and slope, so a
per-scene histogram P(class | height, slope) learnt from the visible vertices gives
the most likely class there instead (e.g. rock on a steep hidden back slope)."""
from __future__ import annotations

import numpy as np

from .filters import smooth

HIST_BINS = 16
RELABEL_BELOW = 0.3  # relabel when the nearest label's probability is under this


def infer_hidden_labels(class_idx: np.ndarray, visible: np.ndarray, heights_m: np.ndarray, cell_m: float,
                        n_classes: int, keep: np.ndarray | None = None) -> np.ndarray:
    """class_idx (R, R) with hidden vertices possibly relabelled; `keep` marks
    vertices never to relabel (e.g. water and roads, whose extent is drawn)."""
    hidden = ~visible if keep is None else ~visible & ~keep
    if not hidden.any() or visible.sum() < 64:
        return class_idx
    h32 = heights_m.astype(np.float32)
    gz, gx = np.gradient(h32, np.float32(cell_m))
    slope = smooth(np.hypot(gx, gz), 2.0 * max(1.0, 0.4 / cell_m))  # ~0.8 m, at any resolution
    del gz, gx
    lo, span = float(h32.min()), max(float(np.ptp(h32)), 1e-9)
    hb = np.clip(((h32 - lo) * (HIST_BINS / span)).astype(np.int32), 0, HIST_BINS - 1)
    sb = np.clip((np.arctan(slope) * (HIST_BINS / (np.pi / 2))).astype(np.int32), 0, HIST_BINS - 1)
    bins = hb * HIST_BINS + sb
    del hb, sb, slope
    n_bins = HIST_BINS * HIST_BINS
    hist = np.bincount(bins[visible] * n_classes + class_idx[visible].astype(np.int32), minlength=n_bins * n_classes)
    hist = hist.reshape(n_bins, n_classes).astype(np.float64)
    prob = (hist + 0.5) / (hist.sum(axis=1, keepdims=True) + 0.5 * n_classes)
    out = class_idx.copy()
    b, c = bins[hidden], class_idx[hidden]
    likely = prob[b, c] >= RELABEL_BELOW
    out[hidden] = np.where(likely, c, np.argmax(prob[b], axis=1))
    return out
