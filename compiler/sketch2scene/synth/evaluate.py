"""Accuracy of a compiled bundle against the ground truth of a synthetic scene.

Used by the accuracy tests and the benchmarks. Heights are compared on land (the
compiler carves its own lake bed under the water, which no camera can see). The
oracle reads the bundle model only: its grid, point-in-polygon test and category
table are its own, not the compiler's.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from scipy import ndimage

from ..bundle.model import Bundle

# The texture category a bundle should paint for each true terrain class: what a
# player expects to see there (under water, a riverbed). The oracle's own table,
# not the compiler's.
EXPECTED_CATEGORY = {"grass": "grass", "rock": "rock", "sand": "sand", "snow": "snow", "road": "road",
                     "water": "riverbed"}


def vertex_xz(bundle: Bundle) -> tuple[np.ndarray, np.ndarray]:
    """World x, z of the bundle's heightmap vertices: the bundle format's definition, R samples
    spanning the terrain's size.

    Parameters
    ----------
    bundle : Bundle

    Returns
    -------
    xs, zs : (R, R) float64
        Meters, Unity frame (x east, z north); row 0 = south (z = position.z),
        column 0 = west.
    """
    t = bundle.terrain
    r = t.heightmap_resolution
    xs = t.position_m[0] + np.linspace(0.0, t.size_m[0], r)
    zs = t.position_m[2] + np.linspace(0.0, t.size_m[2], r)
    return np.meshgrid(xs, zs)


def inside_outline(outline_m, xs: np.ndarray, zs: np.ndarray) -> np.ndarray:
    """The points inside a water outline: an exact point-in-polygon test (scikit-image's), evaluated
    only within the outline's bounding box.

    Parameters
    ----------
    outline_m : (K, 2) array_like of float
        The outline's [x, z] points, meters.
    xs, zs : ndarray of float
        The points' x and z, meters, one shape.

    Returns
    -------
    ndarray of bool
        The shape of xs.
    """
    from skimage.measure import points_in_poly

    poly = np.asarray(outline_m, dtype=np.float64)
    out = np.zeros(xs.shape, bool)
    (x_lo, z_lo), (x_hi, z_hi) = poly.min(axis=0), poly.max(axis=0)
    near = (xs >= x_lo) & (xs <= x_hi) & (zs >= z_lo) & (zs <= z_hi)
    if near.any():
        out[near] = points_in_poly(np.stack([xs[near], zs[near]], axis=-1), poly)
    return out


def load_truth(scene_dir: Path) -> dict:
    """A scene folder's ground truth: truth.json's document with "heights" (float
    (G, G) m, row 0 = south), "labels" (uint8 (G, G), indices into its "classes")
    and, where the generator wrote it, "hidden" (bool (G, G): ground no camera ray
    reaches)."""
    gt = Path(scene_dir) / "ground_truth"
    truth = json.loads((gt / "truth.json").read_text())
    truth["heights"] = np.load(gt / "heightmap.npy")
    truth["labels"] = np.load(gt / "labels.npy")
    if (gt / "hidden.npy").exists():
        truth["hidden"] = np.load(gt / "hidden.npy")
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
    """Heightmap RMSE relative to the true height range, water IoU, and the share of texels whose
    dominant layer has the true category.

    Parameters
    ----------
    bundle : Bundle
    truth : dict
        load_truth's document: heights (G, G) meters, labels (G, G) uint8, classes,
        extent_m [x0, z0, size].
    visible : (R, R) bool, optional
        The heightmap vertices a camera sees; adds the RMSE over the visible land.

    Returns
    -------
    dict
        height_range_m (meters); rmse_m (meters, land vertices) and rmse_rel; with
        visible, rmse_visible_m, rmse_visible_rel and visible_fraction; water_iou over
        the heightmap's vertices (1.0 when neither has water); splat_accuracy, the
        share of splat texels (at their centers) whose strongest layer has
        EXPECTED_CATEGORY of the true class.
    """
    t = bundle.terrain
    height, label = _gt_sampler(truth)
    xs, zs = vertex_xz(bundle)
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
        bundle_water |= inside_outline(w.outline_m, xs, zs)
    gt_water = ~land
    union = (bundle_water | gt_water).sum()
    out["water_iou"] = float((bundle_water & gt_water).sum() / union) if union else 1.0
    a = t.alphamap_resolution
    c = (np.arange(a) + 0.5) / a
    tx = t.position_m[0] + c[None, :] * t.size_m[0]
    tz = t.position_m[2] + c[:, None] * t.size_m[2]
    gt_cat = np.array([EXPECTED_CATEGORY[n] for n in classes])[label(np.broadcast_to(tx, (a, a)), np.broadcast_to(tz, (a, a)))]
    dominant = np.array([layer.category for layer in t.layers])[np.argmax(t.splat, axis=2)]
    out["splat_accuracy"] = float((dominant == gt_cat).mean())
    return out


def cross_view_roughness(heights_m: np.ndarray, sel: np.ndarray, azimuth_deg: float, step_cells: float = 2.0) -> float:
    """How much rougher a surface is across the view than along it: the mean absolute
    second difference across the camera's heading over the one along it, at the
    selected cells. Streaks drawn along the lines of sight raise it; ground without
    a preferred direction gives about 1.

    Parameters
    ----------
    heights_m : (R, R) float
        Heights, meters; row 0 = south (z), column 0 = west (x).
    sel : (R, R) bool
        The cells to measure.
    azimuth_deg : float
        The camera's heading about +Y, from +z toward +x (scene.json's azimuth_deg).
    step_cells : float
        The second difference's step, grid cells.

    Returns
    -------
    float
        Unitless; NaN where no cell is selected.
    """
    rows, cols = np.nonzero(sel)
    if not len(rows):
        return float("nan")
    a = np.radians(azimuth_deg)
    h = np.asarray(heights_m, np.float64)

    def second_difference(d_col: float, d_row: float) -> float:
        at = lambda sign: ndimage.map_coordinates(h, [rows + sign * d_row, cols + sign * d_col], order=1, mode="nearest")
        return float(np.mean(np.abs(at(1.0) - 2.0 * h[rows, cols] + at(-1.0))))

    along = second_difference(step_cells * np.sin(a), step_cells * np.cos(a))
    across = second_difference(step_cells * np.cos(a), -step_cells * np.sin(a))
    return across / max(along, 1e-12)


def evaluate_surface(bundle: Bundle, truth: dict, edge_band_m: float = 16.0, azimuth_deg: float | None = None) -> dict:
    """Artefacts a hillshade shows: the neighbour height steps of the bundle's grid
    against the truth's on the same grid (their 99.9th percentile, ratio, and the
    share of steps more than twice the truth's largest step nearby: walls, spikes,
    saw-teeth), and the RMSE in a band along the terrain's border against inside it,
    relative to the true height range. Land only. With the camera's azimuth_deg and
    the truth's "hidden" mask, also "streak_ratio": cross_view_roughness of the
    hidden ground, the bundle's over the truth's on the same cells (streaks along
    the lines of sight, where each image column's crest shaped its own strip, give
    well over 1)."""
    t = bundle.terrain
    r = t.heightmap_resolution
    x0, z0 = t.position_m[0], t.position_m[2]
    xs = x0 + np.linspace(0.0, t.size_m[0], r)
    zs = z0 + np.linspace(0.0, t.size_m[2], r)
    xx, zz = np.meshgrid(xs, zs)
    height, label = _gt_sampler(truth)
    gt = height(xx, zz)
    ours = t.heights_m()
    land = label(xx, zz) != truth["classes"].index("water")
    out = {}
    excess, ratios = [], []
    for axis in (0, 1):
        d_ours = np.abs(np.diff(ours, axis=axis))
        d_gt = np.abs(np.diff(gt, axis=axis))
        both = np.minimum(np.delete(land, 0, axis=axis), np.delete(land, -1, axis=axis))
        # The truth's largest step within 2 cells: a real cliff allows a big step beside it.
        local = ndimage.maximum_filter(d_gt, size=5)
        excess.append((d_ours > 2.0 * local + 0.05)[both])
        ratios.append((float(np.quantile(d_ours[both], 0.999)), float(np.quantile(d_gt[both], 0.999))))
    out["step_p999_ratio"] = max(a / max(b, 1e-9) for a, b in ratios)
    out["excess_step_share"] = float(np.concatenate(excess).mean())
    cell = t.size_m[0] / (r - 1)
    band_cells = max(1, int(round(edge_band_m / cell)))
    band = np.zeros_like(land)
    band[:band_cells], band[-band_cells:], band[:, :band_cells], band[:, -band_cells:] = True, True, True, True
    h_range = float(np.ptp(truth["heights"]))
    err = ours - gt
    for name, sel in (("edge", band & land), ("interior", ~band & land)):
        out[f"{name}_rmse_rel"] = float(np.sqrt(np.mean(err[sel] ** 2)) / h_range) if sel.any() else float("nan")
    out["edge_min_error_m"] = float(err[band & land].min()) if (band & land).any() else float("nan")
    if azimuth_deg is not None and "hidden" in truth:
        x0_t, z0_t, size_t = truth["extent_m"]
        g = truth["hidden"].shape[0] - 1
        hr = np.clip(np.rint((zz - z0_t) / size_t * g), 0, g).astype(int)
        hc = np.clip(np.rint((xx - x0_t) / size_t * g), 0, g).astype(int)
        hidden = truth["hidden"][hr, hc] & land
        out["streak_ratio"] = (cross_view_roughness(ours, hidden, azimuth_deg)
                               / max(cross_view_roughness(gt, hidden, azimuth_deg), 1e-12))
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
    prefab's `source` instance id; medians, and the largest position error and how
    many are over 2 m off), and tree recall (a placed tree within 2 m)."""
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
            # A median hides the few buildings put on the wrong ground, tens of meters off.
            "position_error_m_max": float(max(pos)) if pos else float("nan"),
            "buildings_off_2m": int(sum(v > 2.0 for v in pos)),
            "height_error_rel_median": med(height), "yaw_error_deg_median": med(yaw),
            "tree_recall": found_trees / visible_trees if visible_trees else 1.0, "trees_visible": visible_trees}
