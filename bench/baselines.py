"""Heightmap methods for `make bench`, on the same inputs and grid as our compile,
each timed from the scene's points (libraries imported before the clock starts):

* ours: sketch2scene.terrain.compile.reconstruct_heightfield (calibrate, unproject,
  rasterize, fill), timed cold (first call in the process: numba's kernel cache
  loads) and warm (the median of three more calls);
* the paper's route: colored point cloud from depth -> Open3D screened Poisson
  reconstruction (depth 9 and 10) -> bird's-eye depth render (ray casting straight
  down) -> h = d_max - d;
* scipy.interpolate.griddata (linear) of the reprojected points onto the grid;
* nearest-sample splatting without hole filling.

Run in a fresh process per call so each one's time and peak memory are its own.
"""
from __future__ import annotations

import json
import resource
import sys
import time
from pathlib import Path

import numpy as np


def _inputs(scene_dir: Path, bundle_dir: Path):
    from sketch2scene.bundle.reader import read_bundle
    from sketch2scene.scene.loader import load_scene
    from sketch2scene.terrain.grid import TerrainGrid

    scene = load_scene(scene_dir)
    bundle = read_bundle(bundle_dir)
    t = bundle.terrain
    grid = TerrainGrid(t.position_m[0], t.position_m[2], t.size_m[0], t.size_m[2], t.heightmap_resolution)
    valid = scene.valid
    rows, cols = np.nonzero(valid)
    pts = scene.camera.unproject(cols, rows, scene.depth[rows, cols])
    colors = scene.basemap[rows, cols].astype(np.float64) / 255.0
    return scene, bundle, grid, pts, colors


def poisson(pts, colors, grid, cam, depth: int) -> np.ndarray:
    import open3d as o3d  # imported before timing (main)

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
    pcd.colors = o3d.utility.Vector3dVector(colors)
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=4 * cam.pixel_size_m, max_nn=30))
    pcd.orient_normals_towards_camera_location(np.asarray(cam.center_m) - 1000.0 * cam.forward)
    mesh, _ = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(pcd, depth=depth)
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(mesh))
    xs, zs = grid.vertex_xz()
    top = float(pts[:, 1].max()) + 100.0  # the BEV camera plane; d_max - d below
    rays = np.stack([xs.ravel(), np.full(xs.size, top), zs.ravel(), np.zeros(xs.size), -np.ones(xs.size), np.zeros(xs.size)], axis=1)
    hit = scene.cast_rays(o3d.core.Tensor(rays.astype(np.float32)))["t_hit"].numpy()
    h = top - hit
    h[~np.isfinite(hit)] = np.nan
    return h.reshape(xs.shape)


def griddata_linear(pts, grid) -> np.ndarray:
    from scipy.interpolate import griddata

    xs, zs = grid.vertex_xz()
    return griddata(pts[:, [0, 2]], pts[:, 1], (xs, zs), method="linear")


def nearest_splat(pts, grid) -> np.ndarray:
    r = grid.resolution
    col = np.rint((pts[:, 0] - grid.x0_m) / grid.size_x_m * (r - 1)).astype(np.int64)
    row = np.rint((pts[:, 2] - grid.z0_m) / grid.size_z_m * (r - 1)).astype(np.int64)
    ok = (col >= 0) & (col < r) & (row >= 0) & (row < r)
    h = np.full((r, r), -np.inf)
    np.maximum.at(h.reshape(-1), row[ok] * r + col[ok], pts[ok, 1])  # the top sample wins
    h[~np.isfinite(h)] = np.nan
    return h


def ours(scene) -> tuple[np.ndarray, float]:
    """Heights (R, R) from our reconstruction and its cold (first-call) seconds."""
    from sketch2scene.defaults import TerrainOptions
    from sketch2scene.terrain.compile import reconstruct_heightfield

    t0 = time.perf_counter()
    relief = reconstruct_heightfield(scene, TerrainOptions())
    return relief.heights_m, time.perf_counter() - t0


def main() -> int:
    scene_dir, bundle_dir, method = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]
    from sketch2scene.synth.evaluate import _gt_sampler, load_truth

    scene, bundle, grid, pts, colors = _inputs(scene_dir, bundle_dir)
    if method.startswith("poisson"):
        import open3d  # noqa: F401  (import time is not the method's)
    if method == "griddata":
        import scipy.interpolate  # noqa: F401
    extra = {}
    t0 = time.perf_counter()
    if method == "ours":
        h, extra["cold_seconds"] = ours(scene)
        warm = []
        for _ in range(3):
            t1 = time.perf_counter()
            h = ours(scene)[0]
            warm.append(time.perf_counter() - t1)
        secs = float(np.median(warm))
        if h.shape != (grid.resolution, grid.resolution):
            raise SystemExit(f"ours: grid {h.shape} differs from the bundle's {grid.resolution}")
    else:
        if method.startswith("poisson"):
            h = poisson(pts, colors, grid, scene.camera, int(method[len("poisson"):]))
        elif method == "griddata":
            h = griddata_linear(pts, grid)
        else:
            h = nearest_splat(pts, grid)
        secs = time.perf_counter() - t0
    truth = load_truth(scene_dir)
    height, label = _gt_sampler(truth)
    xs, zs = grid.vertex_xz()
    land = label(xs, zs) != truth["classes"].index("water")
    covered = np.isfinite(h) & land
    err = h[covered] - height(xs, zs)[covered]
    print(json.dumps({"method": method, "seconds": secs, "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                      "rmse_rel": float(np.sqrt(np.mean(err**2)) / np.ptp(truth["heights"])),
                      "coverage": float(covered.sum() / land.sum()), **extra}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
