"""Accuracy of a compiled bundle against the ground truth of a synthetic scene.

Used by the accuracy tests and the benchmarks. Heights are compared on land (the
compiler carves its own lake bed under the water, which no camera can see).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from scipy import ndimage

from ..bundle.model import Bundle
from ..defaults import CLASS_TO_CATEGORY
from ..terrain.grid import TerrainGrid
from ..terrain.water import rasterize_outline


def load_truth(scene_dir: Path) -> dict:
    gt = Path(scene_dir) / "ground_truth"
    truth = json.loads((gt / "truth.json").read_text())
    truth["heights"] = np.load(gt / "heightmap.npy")
    truth["labels"] = np.load(gt / "labels.npy")
    return truth


def _gt_sampler(truth: dict):
    x0, z0, size = truth["extent_m"]
    g = truth["heights"].shape[0] - 1

    def coords(x, z):
        return np.clip((np.asarray(z) - z0) / size * g, 0, g), np.clip((np.asarray(x) - x0) / size * g, 0, g)

    def height(x, z):
        r, c = coords(x, z)
        return ndimage.map_coordinates(truth["heights"], [r.ravel(), c.ravel()], order=1, mode="nearest").reshape(np.shape(r))

    def label(x, z):
        r, c = coords(x, z)
        return truth["labels"][np.rint(r).astype(int), np.rint(c).astype(int)]

    return height, label


def evaluate_terrain(bundle: Bundle, truth: dict, visible: np.ndarray | None = None) -> dict:
    """Heightmap RMSE (land, overall and visible) relative to the true height range,
    water IoU, and the share of texels whose dominant layer has the true category."""
    t = bundle.terrain
    grid = TerrainGrid(t.position_m[0], t.position_m[2], t.size_m[0], t.size_m[2], t.heightmap_resolution)
    height, label = _gt_sampler(truth)
    xs, zs = grid.vertex_xz()
    gt_h = height(xs, zs)
    gt_lab = label(xs, zs)
    classes = truth["classes"]
    water_id = classes.index("water")
    land = gt_lab != water_id
    err = t.heights_m() - gt_h
    h_range = float(np.ptp(truth["heights"]))
    out = {
        "height_range_m": h_range,
        "rmse_m": float(np.sqrt(np.mean(err[land] ** 2))),
    }
    out["rmse_rel"] = out["rmse_m"] / h_range
    if visible is not None:
        sel = land & visible
        out["rmse_visible_m"] = float(np.sqrt(np.mean(err[sel] ** 2)))
        out["rmse_visible_rel"] = out["rmse_visible_m"] / h_range
        out["visible_fraction"] = float(visible.mean())
    bundle_water = np.zeros_like(land)
    for w in bundle.water:
        bundle_water |= rasterize_outline(w.outline_m, grid)
    gt_water = ~land
    union = (bundle_water | gt_water).sum()
    out["water_iou"] = float((bundle_water & gt_water).sum() / union) if union else 1.0
    a = t.alphamap_resolution
    c = (np.arange(a) + 0.5) / a
    tx = t.position_m[0] + c[None, :] * t.size_m[0]
    tz = t.position_m[2] + c[:, None] * t.size_m[2]
    gt_cat = np.array([CLASS_TO_CATEGORY[n] for n in classes])[label(np.broadcast_to(tx, (a, a)), np.broadcast_to(tz, (a, a)))]
    dominant = np.array([layer.category for layer in t.layers])[np.argmax(t.splat, axis=2)]
    out["splat_accuracy"] = float((dominant == gt_cat).mean())
    return out
