"""Hidden ground on rugged synthetic worlds (synth.rugged, an independent oracle):
the line-of-sight bound holds the true ground under it, and the valley fill under
the bound beats the smooth fill and scipy's griddata on the hidden cells."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import griddata

from sketch2scene.defaults import CompileOptions, TerrainOptions
from sketch2scene.errors import S2SError
from sketch2scene.pipeline import compile_scene
from sketch2scene.scene.loader import load_scene
from sketch2scene.synth.evaluate import _gt_sampler, load_truth
from sketch2scene.synth.render import synthesize
from sketch2scene.synth.rugged import RuggedOptions
from sketch2scene.terrain import compile as terrain_compile
from sketch2scene.terrain.compile import reconstruct_heightfield


@pytest.fixture(scope="module")
def dry_valleys(tmp_path_factory):
    """A dry rugged tile at a low camera: a third of it hidden behind ridges."""
    out = tmp_path_factory.mktemp("los") / "scene"
    synthesize(out, RuggedOptions(size_px=384, seed=11, elevation_deg=25.0, water="none", n_buildings=0, n_trees=0))
    scene = load_scene(out)
    truth = load_truth(out)
    height, _ = _gt_sampler(truth)
    return scene, truth, height


def _hidden_truth(relief, height):
    xs, zs = relief.grid.vertex_xz()
    return height(xs, zs), ~relief.visible


def test_the_true_hidden_ground_lies_under_the_line_of_sight(dry_valleys, monkeypatch):
    scene, _, height = dry_valleys
    seen = {}
    original = terrain_compile.sight_limits

    def spy(*args, **kwargs):
        seen["limits"] = original(*args, **kwargs)
        return seen["limits"]

    monkeypatch.setattr(terrain_compile, "sight_limits", spy)
    relief = reconstruct_heightfield(scene, TerrainOptions())
    gt, hidden = _hidden_truth(relief, height)
    bound = seen["limits"].bound_m
    has = hidden & np.isfinite(bound)
    assert has.sum() > 0.5 * hidden.sum() > 0
    # Within a pixel's height of the grazing ray (the bound is drawn through pixel centers).
    assert (gt[has] <= bound[has] + 2 * scene.camera.pixel_size_m).mean() > 0.999
    assert np.all(relief.heights_m[has] <= bound[has] + 1e-9)


def test_valley_fill_beats_the_smooth_fill_and_griddata_on_hidden_ground(dry_valleys):
    scene, truth, height = dry_valleys
    rmse = {}
    for mode in ("none", "valley"):
        relief = reconstruct_heightfield(scene, TerrainOptions(hidden_prior=mode))
        gt, hidden = _hidden_truth(relief, height)
        rmse[mode] = float(np.sqrt(np.mean((relief.heights_m[hidden] - gt[hidden]) ** 2)))
    rows, cols = np.nonzero(np.isfinite(relief.depth_m))
    pts = scene.camera.unproject(cols, rows, relief.depth_m[rows, cols])
    xs, zs = relief.grid.vertex_xz()
    g = griddata(pts[:, [0, 2]], pts[:, 1], (xs, zs), method="linear")
    both = hidden & np.isfinite(g)
    rmse["griddata"] = float(np.sqrt(np.mean((g[both] - gt[both]) ** 2)))
    rmse["valley_on_griddata_cells"] = float(np.sqrt(np.mean((relief.heights_m[both] - gt[both]) ** 2)))
    assert rmse["valley"] < 0.9 * rmse["none"], rmse
    assert rmse["valley_on_griddata_cells"] < 0.9 * rmse["griddata"], rmse


def test_strict_refuses_a_terrain_mostly_filled(dry_valleys):
    scene = dry_valleys[0]
    compile_scene(scene, CompileOptions())  # warns only
    with pytest.raises(S2SError) as err:
        compile_scene(scene, CompileOptions(strict=True))
    assert err.value.problems[0].code == "S2S-E116" and "--strict" in err.value.problems[0].message


def test_no_border_spikes_walls_saw_teeth_or_streaks(dry_valleys):
    """The artefacts a hillshade shows, against the truth on the same grid: the
    neighbour height steps' 99.9th percentile against the truth's, the share of
    steps beyond twice the truth's largest step nearby, the terrain's border band
    against its inside, and the hidden ground's streaks along the lines of sight
    (its roughness across the view over along it, against the truth's). With the
    valley's depth blurred over 2 cells and cut off at the visible ground these
    were 1.57, 3.4% and a streak ratio of 4.4; the bounds fail on that."""
    from sketch2scene.synth.evaluate import evaluate_surface

    scene, truth, _ = dry_valleys
    bundle = compile_scene(scene, CompileOptions()).bundle
    m = evaluate_surface(bundle, truth, azimuth_deg=scene.camera.azimuth_rad * 180.0 / np.pi)
    assert m["step_p999_ratio"] <= 1.5, m
    assert m["excess_step_share"] <= 0.025, m
    assert m["edge_rmse_rel"] <= 1.25 * m["interior_rmse_rel"], m
    assert m["streak_ratio"] <= 2.5, m


def test_ground_at_the_near_edges_follows_the_tile_sides(dry_valleys):
    """Where a crest at the tile's edge hides the ground behind it, the side wall
    below shows the edge's height: the border band is not extrapolated downwards
    (it was, by up to 18 m, from the visible ground behind the crest)."""
    scene, truth, height = dry_valleys
    relief = reconstruct_heightfield(scene, TerrainOptions())
    xs, zs = relief.grid.vertex_xz()
    err = relief.heights_m - height(xs, zs)
    band = max(1, int(round(16.0 / relief.grid.cell_m)))
    near = np.zeros_like(err, bool)  # azimuth 45: the near edges are x = x0 and z = z0
    near[:band] = True
    near[:, :band] = True
    relief_m = float(np.ptp(truth["heights"]))
    assert err[near].min() > -0.05 * relief_m, err[near].min()
    assert np.sqrt(np.mean(err[near] ** 2)) < 0.02 * relief_m


def test_tile_side_tops_are_walls_not_the_page(dry_valleys):
    from sketch2scene.terrain.heightfield import tile_side_tops

    scene = dry_valleys[0]
    cols, rows, terrain_rows = tile_side_tops(scene.depth, scene.valid, scene.camera)
    assert len(cols) == scene.valid.any(axis=0).sum()  # the renderer draws the sides
    assert (scene.labels[rows, cols] == 255).all() and not scene.valid[rows, cols].any()
    assert scene.valid[terrain_rows, cols].all() and (rows > terrain_rows).all()
    # A depth model's page behind the diorama (here nearer than everything) and no
    # side walls drawn: nothing is taken for the tile's edge.
    page = np.where(scene.valid, scene.depth, -500.0)
    assert len(tile_side_tops(page, scene.valid, scene.camera)[0]) == 0


def test_the_back_slope_eases_to_the_ray_where_little_is_hidden(dry_valleys):
    from sketch2scene.defaults import BACK_SLOPE_HIDDEN_RAMP
    from sketch2scene.terrain.heightfield import back_slope

    cam = dry_valleys[0].camera
    tan_e, cell = float(np.tan(cam.elevation_rad)), 0.5
    # A plane facing the camera (rising away from it) at twice the ray's slope: every inner cell is steep.
    zz, xx = np.mgrid[0:200, 0:200] * cell
    heights = 2.0 * tan_e * (xx * np.sin(cam.azimuth_rad) + zz * np.cos(cam.azimuth_rad))
    lo, hi = BACK_SLOPE_HIDDEN_RAMP
    slopes = []
    for hidden_share in (lo / 2, (lo + hi) / 2, 2 * hi):
        visible = np.ones(heights.shape, dtype=bool)
        visible.ravel()[:int(round(hidden_share * visible.size))] = False
        slopes.append(back_slope(heights, visible, cell, cam, 0.35))
    gz, gx = np.gradient(heights, cell)
    rise = float(np.median(gx * np.sin(cam.azimuth_rad) + gz * np.cos(cam.azimuth_rad)))
    assert slopes[0] == pytest.approx(tan_e)
    assert tan_e < slopes[1] < slopes[2]
    assert slopes[2] == pytest.approx(rise, rel=1e-6)
