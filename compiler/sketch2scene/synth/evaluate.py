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


def _polygon_iou(a, b, res_m: float = 0.05) -> float:
    from skimage.draw import polygon

    pts = np.array(list(a) + list(b), float)
    lo = pts.min(axis=0) - 1
    n = np.ceil((pts.max(axis=0) + 1 - lo) / res_m).astype(int)

    def raster(p):
        p = (np.asarray(p, float) - lo) / res_m
        m = np.zeros((n[1], n[0]), bool)
        rr, cc = polygon(p[:, 1], p[:, 0], m.shape)
        m[rr, cc] = True
        return m

    ma, mb = raster(a), raster(b)
    return float((ma & mb).sum() / max((ma | mb).sum(), 1))


def evaluate_objects(bundle: Bundle, truth: dict, min_building_px: int = 50, min_tree_px: int = 20,
                     tree_radius_m: float = 2.0) -> dict:
    """Footprint IoU, position, height and yaw errors of buildings (matched by the
    prefab's `source` instance id), and tree recall (a placed tree within 2 m)."""
    assets = {a.id: a for a in bundle.assets}
    by_source = {}
    for p in bundle.prefabs:
        by_source.setdefault(p.source, []).append(p)
    ious, pos, height, yaw, missing, duplicated = [], [], [], [], 0, 0
    for o in truth["objects"]:
        if o["category"] != "building" or o["visible_px"] < min_building_px:
            continue
        found = by_source.get(str(o["id"]), [])
        if not found:
            missing += 1
            continue
        duplicated += len(found) > 1
        p = found[0]
        ious.append(_polygon_iou(p.footprint_m, o["footprint_m"]))
        center = np.mean(np.asarray(p.footprint_m), axis=0)
        pos.append(float(np.hypot(*(center - np.mean(np.asarray(o["footprint_m"]), axis=0)))))
        a = assets[p.asset]
        h = (a.bounds_max_m[1] - a.bounds_min_m[1]) * p.scale[1]
        height.append(abs(h - o["height_m"]) / o["height_m"])
        qy, qw = p.rotation_xyzw[1], p.rotation_xyzw[3]
        est = 2 * np.arctan2(qy, qw)
        yaw.append(float(np.degrees(abs((est - o["yaw_rad"] + np.pi / 4) % (np.pi / 2) - np.pi / 4))))
    trees = np.array([t.position_m for t in bundle.trees]).reshape(-1, 3)
    found_trees = visible_trees = 0
    for o in truth["objects"]:
        if o["category"] != "tree" or o["visible_px"] < min_tree_px:
            continue
        visible_trees += 1
        if len(trees) and np.min(np.hypot(trees[:, 0] - o["position_m"][0], trees[:, 2] - o["position_m"][2])) <= tree_radius_m:
            found_trees += 1
    med = lambda v: float(np.median(v)) if v else float("nan")
    return {"buildings": len(ious), "buildings_missing": missing, "buildings_duplicated": duplicated,
            "footprint_iou_median": med(ious), "position_error_m_median": med(pos),
            "height_error_rel_median": med(height), "yaw_error_deg_median": med(yaw),
            "tree_recall": found_trees / visible_trees if visible_trees else 1.0, "trees_visible": visible_trees}
