"""Water bodies: the bank follows a warped water surface before the bed is carved
(water.level_shores), and exact depth moves nothing."""
from __future__ import annotations

import numpy as np
import pytest

from sketch2scene.defaults import TerrainOptions
from sketch2scene.terrain.grid import TerrainGrid
from sketch2scene.terrain.water import extract_water, level_shores

CELL_M = 0.5
N = 257


def _coast(warp_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, TerrainGrid]:
    """A lake (a disk, level 10 m) in land rising 0.2 m per m from its shore, plus a
    warp that tilts everything by `warp_m` across the grid, as a monocular depth
    model's does; (true heights, warped heights, water mask, grid)."""
    grid = TerrainGrid(0.0, 0.0, (N - 1) * CELL_M, (N - 1) * CELL_M, N)
    xs, zs = grid.vertex_xz()
    r = np.hypot(xs - 64.0, zs - 64.0)
    water = r < 30.0
    true = np.where(water, 10.0, 10.0 + 0.2 * (r - 30.0))
    warp = warp_m * (xs / xs.max() - 0.5)
    return true, true + warp, water, grid


def _shore_steps(heights: np.ndarray, water: np.ndarray) -> float:
    """The largest height step between a land vertex and its water neighbour (m)."""
    steps = []
    for axis in (0, 1):
        d = np.abs(np.diff(heights, axis=axis))
        a, b = np.delete(water, -1, axis=axis), np.delete(water, 0, axis=axis)
        steps.append(d[a != b].max())
    return float(max(steps))


def test_a_level_water_surface_moves_nothing():
    true, _, water, grid = _coast(0.0)
    assert np.array_equal(level_shores(true, water, grid, TerrainOptions()), true)


def test_the_bank_follows_a_warped_surface_so_the_carved_shore_has_no_step():
    true, warped, water, grid = _coast(8.0)
    opts = TerrainOptions()
    # Carved as measured, the bank stands over the level bed by the warp there.
    carved_raw, _ = extract_water(warped, water, grid, opts)
    leveled = level_shores(warped, water, grid, opts)
    carved, bodies = extract_water(leveled, water, grid, opts)
    expected_step = 0.2 * CELL_M + 0.05  # the true bank's own step plus the bed's margin at the shore
    assert _shore_steps(carved_raw, water) > 2.0  # the warp's 4 m at the far side, against a level bed
    assert _shore_steps(carved, water) < expected_step + 0.5
    # Near the shore the land comes back to the truth (up to the level's own shift,
    # the warp's median over the water); far from it, it stays as measured.
    level_shift = bodies[0].level_m - 10.0
    xs, zs = grid.vertex_xz()
    r = np.hypot(xs - 64.0, zs - 64.0)
    bank = (r > 30.0) & (r < 32.0)
    assert np.abs(leveled[bank] - level_shift - true[bank]).max() < 0.5
    far = r > 30.0 + opts.shore_blend_m
    assert np.array_equal(leveled[far], warped[far])


@pytest.mark.parametrize("blend_m", [0.0, -1.0])
def test_no_blend_distance_leaves_the_heights(blend_m):
    _, warped, water, grid = _coast(8.0)
    opts = TerrainOptions(shore_blend_m=blend_m)
    assert np.array_equal(level_shores(warped, water, grid, opts), warped)
