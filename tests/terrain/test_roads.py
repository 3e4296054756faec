"""Road flattening: evaluated on the road and its feather only, with the bytes of
the whole-grid expression."""
import numpy as np
from scipy import ndimage

from sketch2scene.defaults import TerrainOptions
from sketch2scene.terrain.filters import distance_cells, smooth
from sketch2scene.terrain.grid import TerrainGrid
from sketch2scene.terrain.roads import flatten_roads


def _whole_grid(heights_m, road, cell, opts):
    sigma = max(opts.road_flatten_width_m / 2.0 / cell, 0.5)
    w = road.astype(np.float32)
    num, den = smooth(heights_m * w, sigma), smooth(w, sigma)
    flat = np.where(den > 1e-6, num / np.maximum(den, 1e-6), heights_m)
    blend = np.clip(1.0 - distance_cells(~road) * cell / max(opts.road_edge_blend_m, 1e-6), 0.0, 1.0)
    blend = blend * blend * (3 - 2 * blend)
    return heights_m * (1 - blend) + flat * blend


def test_flatten_roads_matches_the_whole_grid_blend_and_leaves_the_rest():
    rng = np.random.default_rng(5)
    n = 257
    heights = ndimage.gaussian_filter(rng.random((n, n)), 12) * 300.0
    road = np.zeros((n, n), bool)
    road[100:108, :] = True  # a straight road and a diagonal one
    yy, xx = np.mgrid[0:n, 0:n]
    road |= np.abs(yy - xx) < 3
    for cell_m in (0.1, 0.4):  # a blur on blocks, an exact one
        grid = TerrainGrid(resolution=n, x0_m=0.0, z0_m=0.0, size_x_m=cell_m * (n - 1), size_z_m=cell_m * (n - 1))
        opts = TerrainOptions()
        out = flatten_roads(heights, road, grid, opts)
        assert out.dtype == heights.dtype and np.array_equal(out, _whole_grid(heights, road, grid.cell_m, opts))
        far = distance_cells(~road) * grid.cell_m >= opts.road_edge_blend_m
        assert np.array_equal(out[far], heights[far]) and not np.array_equal(out[road], heights[road])
