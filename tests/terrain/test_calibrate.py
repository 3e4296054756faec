"""Depth calibration on rugged synthetic ground (synth.rugged, an independent oracle):
the scale from the tile edges, the side walls and the water, the disparity shift,
and refusals when the cues are too weak or disagree."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sketch2scene.errors import S2SError
from sketch2scene.pipeline import compile_folder
from sketch2scene.scene.loader import load_scene
from sketch2scene.synth.evaluate import evaluate_terrain, load_truth
from sketch2scene.synth.render import synthesize
from sketch2scene.synth.rugged import RuggedOptions
from sketch2scene.terrain.calibrate import calibrate_depth, prior_cue
from sketch2scene.defaults import CalibrationOptions


def _true_scale(scene: Path) -> float:
    model = json.loads((scene / "ground_truth" / "truth.json").read_text())["depth_model"]
    return float(model["a"] if "a" in model else model["A"])


@pytest.fixture(scope="module")
def rugged(tmp_path_factory) -> dict[str, Path]:
    """One rugged coast seen at 30 degrees, with each depth kind (same world)."""
    root = tmp_path_factory.mktemp("rugged")
    out = {}
    for kind in ("metric", "affine", "disparity"):
        out[kind] = root / kind
        synthesize(out[kind], RuggedOptions(size_px=384, seed=5, elevation_deg=30.0, depth_kind=kind, water="sea",
                                            n_buildings=3, n_trees=10))
    return out


def test_affine_scale_on_rugged_ground_within_3_percent_where_the_level_ground_prior_fails(rugged):
    scene = load_scene(rugged["affine"])
    water = scene.labels == scene.classes.index("water")
    _, calib, _ = calibrate_depth(scene.camera, scene.depth, scene.valid, water, "affine")
    truth = _true_scale(rugged["affine"])
    assert calib.scale == pytest.approx(truth, rel=0.03)
    assert calib.rel_sigma < 0.03
    assert "tile_edges" in calib.method


def test_tile_edges_calibrate_a_dry_rugged_tile_where_the_level_ground_prior_fails(tmp_path):
    scene_dir = tmp_path / "dry"
    synthesize(scene_dir, RuggedOptions(size_px=384, seed=7, elevation_deg=35.0, depth_kind="affine", water="none",
                                        n_buildings=0, n_trees=0))
    scene = load_scene(scene_dir)
    _, calib, _ = calibrate_depth(scene.camera, scene.depth, scene.valid, None, "affine")
    truth = _true_scale(scene_dir)
    edges = next(c for c in calib.cues if c.name == "tile_edges")
    assert edges.scale == pytest.approx(truth, rel=0.03) and calib.scale == pytest.approx(truth, rel=0.03)
    assert calib.method == "tile_edges+tile_walls"
    # The old estimate, the median depth step, is far off on the same ground.
    prior = prior_cue(scene.camera, scene.depth, scene.valid, CalibrationOptions())
    assert abs(prior.scale / truth - 1) > 0.1, prior


def _with_true_offset(scene: Path, to: Path) -> Path:
    """A copy of a scene whose scene.json gives its depth model's true offset (b, or B)."""
    import shutil

    shutil.copytree(scene, to)
    model = json.loads((scene / "ground_truth" / "truth.json").read_text())["depth_model"]
    doc = json.loads((to / "scene.json").read_text())
    doc["depth"]["offset"] = float(model["b"] if "b" in model else model["B"])
    (to / "scene.json").write_text(json.dumps(doc))
    return to


def test_affine_and_disparity_compile_as_well_as_metric(rugged, tmp_path):
    """The scale and shift found leave the terrain within 10% of the metric compile's
    (the offset given: test_the_center_ray_fixes_the_offset measures it alone)."""
    truth = load_truth(rugged["metric"])
    rmse = {"metric": evaluate_terrain(compile_folder(rugged["metric"]).bundle, truth)["rmse_rel"]}
    for kind in ("affine", "disparity"):
        scene = _with_true_offset(rugged[kind], tmp_path / kind)
        rmse[kind] = evaluate_terrain(compile_folder(scene).bundle, truth)["rmse_rel"]
        assert rmse[kind] <= 1.10 * rmse["metric"] + 0.001, rmse


def test_the_center_ray_fixes_the_offset(rugged):
    """The offset puts depth 0 where the image-center ray meets the ground. Read from
    the four pixels around that ray, on this steep ground (their depths 10 m apart),
    it is off by about 0.5 m: within a third of level ground's row step."""
    for kind in ("affine", "disparity"):
        scene = load_scene(rugged[kind])
        water = scene.labels == scene.classes.index("water")
        _, calib, _ = calibrate_depth(scene.camera, scene.depth, scene.valid, water, kind)
        model = json.loads((rugged[kind] / "ground_truth" / "truth.json").read_text())["depth_model"]
        # Where the scale found is off by a factor, so is the depth of the ground at the center.
        true_offset = (model["b"] / model["a"] if kind == "affine" else model["B"] / model["A"]) * calib.scale
        row_step_m = scene.camera.pixel_size_m / np.tan(scene.camera.elevation_rad)
        assert abs(calib.offset_m - true_offset) <= row_step_m / 3, (kind, calib.offset_m, true_offset, row_step_m)


def test_terrain_extent_follows_the_recovered_scale(rugged, tmp_path):
    # Without terrain.size_m the extent comes from the reprojected points alone.
    scene = tmp_path / "scene"
    import shutil

    shutil.copytree(rugged["affine"], scene)
    doc = json.loads((scene / "scene.json").read_text())
    size = doc.pop("terrain")["size_m"][0]
    (scene / "scene.json").write_text(json.dumps(doc))
    result = compile_folder(scene)
    assert result.bundle.terrain.size_m[0] == pytest.approx(size, rel=0.02)


def test_given_scale_overrides_the_cues(rugged, tmp_path):
    import shutil

    scene = tmp_path / "scene"
    shutil.copytree(rugged["affine"], scene)
    doc = json.loads((scene / "scene.json").read_text())
    doc["depth"]["scale"] = 1.25 * _true_scale(scene)
    (scene / "scene.json").write_text(json.dumps(doc))
    report = compile_folder(scene).bundle.report["calibration"]
    assert report["method"] == "given" and report["scale"] == pytest.approx(doc["depth"]["scale"])


def test_cut_terrain_without_water_is_refused_naming_the_cues(rugged):
    # The image's frame cuts the terrain (no tile edge), there is no water: only the
    # level-ground prior is left, which must never calibrate on its own.
    scene = load_scene(rugged["affine"])
    h, w = scene.depth.shape
    valid = scene.valid.copy()
    rows = np.nonzero(valid.any(axis=1))[0]
    valid[(rows.min() + rows.max()) // 2:] = False
    with pytest.raises(S2SError) as err:
        calibrate_depth(scene.camera, scene.depth, valid, None, "affine")
    p = err.value.problems[0]
    assert p.code == "S2S-E116"
    for name in ("tile_edges", "water_plane", "level_ground_prior", '"scale"'):
        assert name in p.message


def test_disagreeing_cues_are_refused(rugged):
    scene = load_scene(rugged["affine"])
    water = scene.labels == scene.classes.index("water")
    depth = scene.depth.copy()
    # The water's depth is stretched: its level-plane scale moves 20% from the edges'.
    med = np.nanmedian(depth[water])
    depth[water] = med + (depth[water] - med) / 1.2
    with pytest.raises(S2SError) as err:
        calibrate_depth(scene.camera, depth, scene.valid, water, "affine")
    assert err.value.problems[0].code == "S2S-E117"
    assert "tile_edges" in err.value.problems[0].message and "water_plane" in err.value.problems[0].message


def test_disparity_shift_is_recovered(rugged):
    scene = load_scene(rugged["disparity"])
    model = json.loads((rugged["disparity"] / "ground_truth" / "truth.json").read_text())["depth_model"]
    water = scene.labels == scene.classes.index("water")
    metric, calib, _ = calibrate_depth(scene.camera, scene.depth, scene.valid, water, "disparity")
    true = load_scene(rugged["metric"]).depth
    both = np.isfinite(metric) & np.isfinite(true)
    # Up to the offset (fixed by the center convention in both), depth agrees within
    # a small share of the depth range.
    diff = (metric - true)[both]
    assert np.abs(diff - np.median(diff)).max() < 0.01 * np.ptp(true[both])
    assert calib.shift == pytest.approx(model["t"], abs=0.05 * np.ptp(scene.depth[scene.valid]))


def _dry_disparity(root: Path, seed: int) -> Path:
    """A dry rugged tile seen at 25 degrees from azimuth 70 (one near edge short in
    the image), disparity depth, no objects."""
    scene_dir = root / f"dry-{seed}"
    synthesize(scene_dir, RuggedOptions(size_px=384, seed=seed, elevation_deg=25.0, azimuth_deg=70.0, depth_kind="disparity",
                                        water="none", relief_m=110.0, n_buildings=0, n_trees=0))
    return scene_dir


def test_disparity_shift_on_a_dry_tile_from_its_side_walls(tmp_path, monkeypatch):
    import sketch2scene.terrain.calibrate as calibrate

    scene_dir = _dry_disparity(tmp_path, 21)
    scene = load_scene(scene_dir)
    model = json.loads((scene_dir / "ground_truth" / "truth.json").read_text())["depth_model"]
    _, calib, _ = calibrate_depth(scene.camera, scene.depth, scene.valid, None, "disparity")
    assert calib.scale == pytest.approx(model["A"], rel=0.01)
    assert calib.shift == pytest.approx(model["t"], abs=0.005 * np.ptp(scene.depth[scene.valid]))
    # The tile's lower boundary alone leaves the shift far off on this tile.
    monkeypatch.setattr(calibrate, "_wall_shift", lambda *args, **kwargs: None)
    try:
        _, edges_only, _ = calibrate_depth(scene.camera, scene.depth, scene.valid, None, "disparity")
    except S2SError as err:
        assert err.code in ("S2S-E116", "S2S-E117")
    else:
        assert abs(edges_only.scale / model["A"] - 1) > 0.1


def test_side_walls_calibrate_where_a_short_tile_edge_leaves_the_edges_uncertain(tmp_path):
    scene_dir = _dry_disparity(tmp_path, 23)
    scene = load_scene(scene_dir)
    model = json.loads((scene_dir / "ground_truth" / "truth.json").read_text())["depth_model"]
    _, calib, _ = calibrate_depth(scene.camera, scene.depth, scene.valid, None, "disparity")
    cues = {c.name: c for c in calib.cues}
    assert cues["tile_edges"].rel_sigma > 0.1  # too weak to calibrate on its own
    assert cues["tile_walls"].rel_sigma <= 0.01 and calib.method == "tile_walls"
    assert calib.scale == pytest.approx(model["A"], rel=0.01) and calib.rel_sigma <= 0.01


def test_center_depth_on_an_occlusion_edge_takes_the_side_of_the_tile_middle():
    from sketch2scene.terrain.calibrate import _center_depth

    rows, cols = np.mgrid[0:40, 0:60].astype(float)
    near = -150.0 + 3.0 * (20 - rows)  # a ridge's face, left of the center column
    far = 0.5 * (20 - rows) + 0.1 * (cols - 30)  # the ground behind it
    depth = np.where(cols < 30, near, far)
    valid = np.ones_like(depth, bool)
    # Each side's plane through its own pixels, at the exact center (pixel row 19.5,
    # column 29.5 in these formulas' terms).
    assert _center_depth(depth, valid, hint=5.0) == pytest.approx(0.5 * 0.5 - 0.1 * 0.5, abs=1e-9)
    assert _center_depth(depth, valid, hint=-140.0) == pytest.approx(-150.0 + 1.5, abs=1e-9)
    # Without a hint, or on smooth ground, the bilinear value.
    assert _center_depth(depth, valid) == pytest.approx(np.mean(depth[19:21, 29:31]))
    assert _center_depth(far, valid, hint=-140.0) == pytest.approx(np.mean(far[19:21, 29:31]))
    # A middle far behind both sides (a ridge hides it from the ray) cannot pick a
    # side: the bilinear value, not the far side nearest to it.
    assert _center_depth(depth, valid, hint=60.0, hint_sigma=1.0) == pytest.approx(np.mean(depth[19:21, 29:31]))
    assert _center_depth(depth, valid, hint=3.0, hint_sigma=1.0) == pytest.approx(0.5 * 0.5 - 0.1 * 0.5, abs=1e-9)


def test_center_side_is_the_side_the_tile_middle_alone_falls_near():
    from sketch2scene.terrain.calibrate import _center_side

    rows, cols = np.mgrid[0:40, 0:60].astype(float)
    near = -150.0 + 3.0 * (20 - rows)  # a ridge's face, left of the center column
    far = 0.5 * (20 - rows) + 0.1 * (cols - 30)  # the ground behind it, through the center ray
    depth = np.where(cols < 30, near, far)
    valid = np.ones_like(depth, bool)
    exact = 0.5 * 0.5 - 0.1 * 0.5  # the far side's plane at the image center
    # A middle 2.3 sigma off still picks the far side; the side's own value is taken.
    assert _center_side(depth, valid, (4.5, 1.95)) == pytest.approx(exact, abs=1e-9)
    assert _center_side(depth, valid, (-147.0, 2.0)) == pytest.approx(-150.0 + 1.5, abs=1e-9)
    # A middle between the sides (the ray may meet the face between them), or no edge.
    assert _center_side(depth, valid, (-75.0, 2.0)) is None
    assert _center_side(far, valid, (0.0, 2.0)) is None


def test_an_offset_on_an_occlusion_edge_is_reported_with_its_size():
    from sketch2scene.geometry.camera import OrthoCamera
    from sketch2scene.terrain.calibrate import center_offset_uncertainty_m

    cam = OrthoCamera(np.radians(45.0), np.radians(30.0), 1.0, (0.0, 0.0, 0.0), 60, 40)
    rows, cols = np.mgrid[0:40, 0:60].astype(float)
    far = 0.5 * (20 - rows) + 0.1 * (cols - 30)
    depth = np.where(cols < 30, -150.0 + 3.0 * (20 - rows), far)
    valid = np.ones_like(depth, bool)
    around = depth[19:21, 29:31]
    assert center_offset_uncertainty_m(cam, depth, valid) == pytest.approx(0.5 * np.ptp(around))
    assert center_offset_uncertainty_m(cam, far, valid) == 0.0
    _, calib, warnings = calibrate_depth(cam, depth, valid, None, "affine", given={"scale": 1.0})
    offset = [w for w in warnings if w.code == "S2S-W105" and "offset" in w.message]
    assert offset and offset[0].actual == pytest.approx(0.5 * np.ptp(around), rel=1e-6), warnings
    assert calib.offset_sigma_m == pytest.approx(0.5 * np.ptp(around))
    _, _, warnings = calibrate_depth(cam, far, valid, None, "affine", given={"scale": 1.0})
    assert not [w for w in warnings if w.code == "S2S-W105"], warnings
    # A given offset needs no center.
    _, _, warnings = calibrate_depth(cam, depth, valid, None, "affine", given={"scale": 1.0, "offset": 3.0})
    assert not [w for w in warnings if w.code == "S2S-W105"], warnings


def test_disparity_shift_from_two_water_bodies_at_different_levels():
    """A sea and a lake 6 m above it: each body has its own level, so the shift that
    makes both level is exact; one shared level for all water was not."""
    from sketch2scene.geometry.camera import OrthoCamera

    cam = OrthoCamera(np.radians(45.0), np.radians(30.0), 1.0, (0.0, 40.0, 0.0), 128, 128)
    rows, cols = np.mgrid[0:128, 0:128]
    level = np.where(cols < 60, 0.0, 6.0)
    level[:, 60:68] = 9.0  # a causeway between them keeps them apart
    y0 = cam.unproject(cols.ravel(), rows.ravel(), np.zeros(rows.size))[:, 1].reshape(rows.shape)
    depth = (level - y0) / cam.forward[1]
    lo, span = float(depth.min()), float(np.ptp(depth))
    b_true = lo - 1.5 * span
    a_true, t_true = 40.0 * span, 0.7
    disparity = a_true / (depth - b_true) + t_true
    water = (cols < 60) | (cols >= 68)
    valid = np.ones_like(water)
    _, calib, _ = calibrate_depth(cam, disparity, valid, water, "disparity")
    assert "water_plane" in calib.method
    assert calib.shift == pytest.approx(t_true, abs=1e-3 * np.ptp(disparity))
    assert calib.scale == pytest.approx(a_true, rel=0.005)


def _cliff_tile_depth(cam, half_m: float, drop_m: float) -> np.ndarray:
    """Depth (H, W) of a square tile [-half, half]^2: a plateau y = 0 on the camera's
    side of a cliff through the tile's middle (u = 0, u along the camera's horizontal
    forward direction), low ground y = -drop beyond it; NaN where a ray misses the
    tile's top (or meets its side walls). Each ray intersected with the faces."""
    rows, cols = np.mgrid[0:cam.height_px, 0:cam.width_px]
    o = cam.unproject(cols.ravel(), rows.ravel(), np.zeros(rows.size))
    f = cam.forward
    h = cam.horizontal[[0, 2]] / np.linalg.norm(cam.horizontal[[0, 2]])

    def at(t):
        p = o + t[:, None] * f
        return p, (np.abs(p[:, 0]) <= half_m) & (np.abs(p[:, 2]) <= half_m), p[:, [0, 2]] @ h

    t_top = -o[:, 1] / f[1]
    _, inside_top, u_top = at(t_top)
    t_cliff = -(o[:, [0, 2]] @ h) / (f[[0, 2]] @ h)
    p_cliff, inside_cliff, _ = at(t_cliff)
    t_low = (-drop_m - o[:, 1]) / f[1]
    _, inside_low, u_low = at(t_low)
    on_cliff = inside_cliff & (p_cliff[:, 1] <= 0) & (p_cliff[:, 1] >= -drop_m)
    depth = np.where(inside_top & (u_top < 0), t_top,
                     np.where(on_cliff, t_cliff, np.where(inside_low & (u_low > 0) & (u_top >= 0), t_low, np.nan)))
    # A ray that passes the tile's top plane before the tile meets its near side wall.
    before = ~inside_top & (u_top < 0)
    return np.where(before, np.nan, depth).reshape(rows.shape)


@pytest.mark.parametrize("elevation_deg", [25.0, 45.0])
def test_an_offset_on_an_occlusion_edge_is_pinned_by_the_tiles_middle(elevation_deg):
    """The image-center ray grazes a cliff's crest through the tile's middle: its
    pixels straddle a jump of tens of meters. The tile's corners, symmetric about
    the center column, place its middle on the center ray: the offset comes from
    them, to within the uncertainty the build report gives."""
    from sketch2scene.geometry.camera import OrthoCamera

    cam = OrthoCamera(np.radians(45.0), np.radians(elevation_deg), 1.0, (0.0, 0.0, 0.0), 190, 150)
    true = _cliff_tile_depth(cam, 60.0, 12.0)
    valid = np.isfinite(true)
    assert not valid[:, 0].any() and not valid[:, -1].any() and not valid[-1].any()
    stored = true - 37.0  # affine depth with a = 1, b = 37 m
    metric, calib, warnings = calibrate_depth(cam, np.where(valid, stored, 0.0), valid, None, "affine",
                                              given={"scale": 1.0})
    # The center's pixels alone leave half the jump: several meters.
    from sketch2scene.terrain.calibrate import center_offset_uncertainty_m

    center_spread = center_offset_uncertainty_m(cam, np.where(valid, stored, np.nan), valid)
    assert center_spread > 5.0
    # The ray grazes the plateau's crest: the middle picks that side, whose own plane
    # meets the ray.
    assert calib.offset_method in ("tile_middle", "center_side")
    err = float(np.nanmedian(metric - true))
    assert abs(err) <= calib.offset_sigma_m < 0.5 * center_spread, (err, calib.offset_sigma_m, center_spread)
    # Still reported where it is above the warning level (1% of this small tile's depth range).
    offset = [w for w in warnings if w.code == "S2S-W105" and "offset" in w.message]
    range_m = float(np.nanmax(metric) - np.nanmin(metric))
    assert bool(offset) == (calib.offset_sigma_m > 0.01 * range_m), warnings
    assert all(w.actual == pytest.approx(calib.offset_sigma_m, rel=1e-6) and "tile's middle" in w.message for w in offset)


@pytest.mark.parametrize("elevation_deg", [25.0, 35.0, 45.0])
def test_an_offset_on_a_smoothed_occlusion_edge_is_pinned_by_the_tiles_middle(elevation_deg):
    """A monocular model's depth, smoothed across the cliff's occlusion edge
    (synth.monocular, no warp, no noise): the center's four pixels are pulled
    together, the middle lies outside their range, yet within the depths a few
    pixels away. The middle pins the offset; the center's blended pixels would put
    the terrain tens of meters off."""
    from sketch2scene.geometry.camera import OrthoCamera
    from sketch2scene.synth.monocular import MonocularOptions, model_errors
    from sketch2scene.terrain.calibrate import _center_block, _tile_middle_depth

    cam = OrthoCamera(np.radians(45.0), np.radians(elevation_deg), 1.0, (0.0, 0.0, 0.0), 190, 150)
    true = _cliff_tile_depth(cam, 60.0, 30.0)
    valid = np.isfinite(true)
    smoothed = model_errors(true, MonocularOptions(warp_frac=0.0, warp_scale_frac=0.0, noise_frac=0.0),
                            np.random.default_rng(0))
    stored = np.where(valid, smoothed - 37.0, 0.0)  # a = 1, b = 37 m
    around, _ = _center_block(np.where(valid, stored, np.nan), valid)
    middle, _ = _tile_middle_depth(cam, np.where(valid, stored, np.nan), valid)
    assert not around[0] <= middle <= around[-1], (around, middle)
    metric, calib, _ = calibrate_depth(cam, stored, valid, None, "affine", given={"scale": 1.0})
    err = float(np.nanmedian(metric - true))
    assert calib.offset_method == "tile_middle"
    assert abs(err) <= 2.0 * calib.offset_sigma_m and calib.offset_sigma_m < 0.5 * np.ptp(around), (err, calib.offset_sigma_m, around)
    assert abs(err) < 0.2 * np.ptp(around)  # the blended pixels' mean is off by most of their spread


def test_an_offset_the_center_and_the_middle_disagree_on_is_uncertain_by_their_gap(monkeypatch):
    """Where the tile's middle lies beyond every depth near the center, one of the two
    is wrong: the offset's reported uncertainty is at least their gap, and --strict
    (S2S-W105 is a weak estimate) refuses it."""
    from sketch2scene.geometry.camera import OrthoCamera
    from sketch2scene.pipeline import WEAK_ESTIMATES
    from sketch2scene.terrain import calibrate as calibrate_module
    from sketch2scene.terrain.calibrate import _center_depth

    cam = OrthoCamera(np.radians(45.0), np.radians(30.0), 1.0, (0.0, 0.0, 0.0), 60, 40)
    rows, cols = np.mgrid[0:40, 0:60].astype(float)
    depth = np.where(cols < 30, -150.0 + 3.0 * (20 - rows), 0.5 * (20 - rows) + 0.1 * (cols - 30))
    valid = np.ones_like(depth, bool)
    monkeypatch.setattr(calibrate_module, "_tile_middle_depth", lambda *args, **kwargs: (400.0, 0.5))
    _, calib, warnings = calibrate_depth(cam, depth, valid, None, "affine", given={"scale": 1.0})
    center = _center_depth(depth, valid, 400.0, 0.5)
    assert calib.offset_method == "center" and calib.offset_m == pytest.approx(-center)
    assert calib.offset_sigma_m == pytest.approx(400.0 - center)
    offset = [w for w in warnings if w.code == "S2S-W105" and "offset" in w.message]
    assert offset and offset[0].actual == pytest.approx(calib.offset_sigma_m, rel=1e-6)
    assert "tile's middle" in offset[0].message and "apart" in offset[0].message
    assert "S2S-W105" in WEAK_ESTIMATES


def test_tile_middle_from_the_side_walls_within_its_half_pixel(rugged):
    """The tile's middle on the center ray, read from its side walls' corners, against
    the truth's tile square (its corners' horizontal distance along the view); the
    terrain's own near boundary thins out before the corners and is farther off."""
    from sketch2scene.terrain.calibrate import _tile_middle_depth, wall_pixels

    scene = load_scene(rugged["metric"])
    cam = scene.camera
    truth = json.loads((rugged["metric"] / "ground_truth" / "truth.json").read_text())
    x0, z0, size = truth["extent_m"]
    corners = np.array([[x0 + dx, 0.0, z0 + dz] for dx in (0, size) for dz in (0, size)]) - np.asarray(cam.center_m)
    q, t = corners @ cam.right, corners @ cam.horizontal
    true_middle = 0.5 * (t[np.argmin(q)] + t[np.argmax(q)]) / np.cos(cam.elevation_rad)
    valid = scene.valid & np.isfinite(scene.depth)
    terrain = np.where(valid, scene.depth, np.nan)
    cols, rows = wall_pixels(cam, scene.depth, valid)
    assert len(cols) > 1000 and not valid[rows, cols].any()
    walls = _tile_middle_depth(cam, terrain, valid, scene.depth)
    alone = _tile_middle_depth(cam, terrain, valid)
    # The corners lie within half a pixel (1.5 m here) beyond the outermost wall columns.
    assert abs(walls[0] - true_middle) <= 2.0 * walls[1] and walls[1] < 0.5, (walls, true_middle)
    assert abs(alone[0] - true_middle) > 3.0 * abs(walls[0] - true_middle), (alone, walls, true_middle)
    # Without walls (a page behind the tile at the depth of its nearest point) the
    # terrain's corners are used.
    page = np.where(valid, scene.depth, np.nanmin(terrain))
    assert _tile_middle_depth(cam, terrain, valid, page) == pytest.approx(alone)


def test_middle_behind_the_crest_the_ray_meets_gives_the_bracket():
    from sketch2scene.terrain.calibrate import _middle_offset

    rows, cols = np.mgrid[0:40, 0:60].astype(float)
    near = -20.0 - 10.0 * (rows - 20)  # a face seen almost edge-on, below the center
    far = 30.0 + 0.5 * (20 - rows)  # the ground beyond its crest
    depth = np.where(rows >= 20, near, far)
    valid = np.ones_like(depth, bool)
    near_at_ray = -20.0 + 10.0 * 0.5  # the near face's plane half a row up, at the ray
    # Hidden behind the crest: between the near plane (nearer than the crest) and
    # the middle (farther), the middle of the bracket.
    got = _middle_offset(depth, valid, (5.0, 0.3), 1.0)
    assert got[2] == "behind_crest"
    assert got[0] == pytest.approx(0.5 * (near_at_ray + 5.0)) and got[1] == pytest.approx(0.5 * (5.0 - near_at_ray))
    # On the near face: the sharp middle itself, not the face's plane (uncertain by
    # half its 10 m step per row).
    assert _middle_offset(depth, valid, (-15.4, 0.3), 1.0) == pytest.approx((-15.4, 0.3, "tile_middle"))
    # An imprecise middle only picks the side, whose plane is then the sharper.
    got = _middle_offset(depth, valid, (31.0, 2.0), 1.0)
    assert got[2] == "center_side" and got[0] == pytest.approx(30.0 + 0.5 * 0.5)


def test_middle_on_a_steep_smooth_face_is_taken_as_it_is():
    """A face seen almost edge-on spreads the four center pixels over tens of meters
    with no occlusion edge between them: the ray meets the face where the tile's
    middle is, so the middle itself pins the offset, not a bracket behind a crest
    that is not there."""
    from sketch2scene.terrain.calibrate import _middle_offset

    rows, cols = np.mgrid[0:40, 0:60].astype(float)
    up = 19.5 - rows  # rows above the center ray, which lies between rows 19 and 20
    depth = 6.0 * up + 0.15 * up ** 2 + 1.5 * (cols - 29.5)  # steps of 6 m per row, steepening smoothly
    valid = np.ones_like(depth, bool)
    assert _middle_offset(depth, valid, (0.0, 0.3), 1.0) == pytest.approx((0.0, 0.3, "tile_middle"))
    # The same face cut by a crest 40 m nearer, below the center: a middle between
    # the two sides is behind the crest again.
    crest = np.where(rows >= 20, depth - 40.0, depth)
    assert _middle_offset(crest, valid, (-20.0, 0.3), 1.0)[2] == "behind_crest"


def test_steep_face_beside_far_ground_keeps_the_middle_on_the_face():
    """An occlusion edge between the center columns (far level ground on the left, a
    steep smooth face on the right, 10 m per row): the middle where the face meets
    the ray is taken as it is, not split off at the face's own steep step between
    the center rows, which is no edge, whatever its size."""
    from sketch2scene.terrain.calibrate import _middle_offset

    rows, cols = np.mgrid[0:40, 0:60].astype(float)
    depth = np.where(cols >= 30, 10.0 * (19.5 - rows), 40.0 + 1.0 * (19.5 - rows))
    valid = np.ones_like(depth, bool)
    assert _middle_offset(depth, valid, (0.0, 0.3), 1.0) == pytest.approx((0.0, 0.3, "tile_middle"))


def test_noise_along_the_rows_makes_no_edge_on_a_steep_face():
    """On a steep smooth face level along the image rows (orthographic: depth barely
    changes across), the steps along a row are noise alone; a step a few times
    another is no edge there, so the middle on the face is taken in every draw."""
    from sketch2scene.terrain.calibrate import _middle_offset

    rows, cols = np.mgrid[0:40, 0:60].astype(float)
    up = 19.5 - rows
    face = 6.0 * up + 0.15 * up ** 2
    valid = np.ones_like(face, bool)
    rng = np.random.default_rng(0)
    for sigma in (0.02, 0.3, 1.0):
        got = [_middle_offset(face + rng.normal(0.0, sigma, face.shape), valid, (0.0, 0.3), 1.0) for _ in range(40)]
        assert all(g is not None and g[2] == "tile_middle" for g in got), (sigma, [g for g in got if g is None or g[2] != "tile_middle"][:3])


def test_three_surfaces_at_the_center_split_where_the_middle_falls():
    """A near face below the center and two surfaces beyond it above, at 20 m and 100
    m: the ray, which meets no ground beyond the tile's middle (3 m), meets the near
    face, so the bracket runs from that face's plane at the ray (-4.5 m) to the
    middle, whatever the largest of the jumps. A jump the middle falls in that is
    no edge's (the steps beside it as large) splits nothing."""
    from sketch2scene.terrain.calibrate import _middle_offset

    rows, cols = np.mgrid[0:40, 0:60].astype(float)
    near = -7.0 - 5.0 * (rows - 20) + 2.0 * (cols - 29.5)
    depth = np.where(rows >= 20, near, np.where(cols < 30, 100.0, 20.0) + 0.5 * (19.5 - rows))
    valid = np.ones_like(depth, bool)
    got = _middle_offset(depth, valid, (3.0, 0.3), 1.0)
    assert got[2] == "behind_crest"
    assert got[0] == pytest.approx(0.5 * (-4.5 + 3.0)) and got[1] == pytest.approx(0.5 * (3.0 + 4.5))
    # The near face as steep as its jump to the 20 m surface (10 m per row against
    # 26 m): that jump is no edge's, so the split is at the largest, to the 100 m
    # surface, and the middle lies on the near side's plane.
    steep = np.where(rows >= 20, -7.0 - 10.0 * (rows - 20) + 2.0 * (cols - 29.5), depth)
    assert _middle_offset(steep, valid, (3.0, 0.3), 1.0)[2] != "behind_crest"


def test_middle_beyond_blurred_center_pixels_only_on_the_side_they_lean_to():
    """Depth smoothed across an occlusion edge at the center: the four center pixels
    mix the near side (0 m) and the far one (40 m), which lie just outside them. The
    tile's middle on the far side is taken only where they lean far; leaning near,
    the ray most likely meets the crest in front of the middle, and nothing is
    pinned (the caller then reports the two disagreeing)."""
    from sketch2scene.terrain.calibrate import _middle_offset

    rows, cols = np.mgrid[0:40, 0:60].astype(float)
    for center, expected in ((9.5, None), (29.5, "tile_middle")):
        depth = np.where(rows < 18, 40.0, np.where(rows > 21, 0.0, center + 0.5 * (cols - 29.5) + 0.3 * (19.5 - rows)))
        valid = np.ones_like(depth, bool)
        got = _middle_offset(depth, valid, (40.0, 0.3), 1.0)
        assert (got if got is None else got[2]) == expected, (center, got)


@pytest.fixture(scope="module")
def noisy_coast(tmp_path_factory) -> Path:
    """A rugged coast at 30 degrees in noisy affine depth (the sweep's world 101):
    smoothing across occlusion edges, a low-frequency warp and noise."""
    root = tmp_path_factory.mktemp("noisy") / "coast"
    synthesize(root, RuggedOptions(size_px=512, seed=101, elevation_deg=30.0, depth_kind="noisy_affine", water="sea"))
    return root


def test_noisy_depth_reports_a_scale_uncertainty_that_covers_its_error(noisy_coast):
    scene = load_scene(noisy_coast)
    water = scene.labels == scene.classes.index("water")
    _, calib, warnings = calibrate_depth(scene.camera, scene.depth, scene.valid, water, scene.depth_kind)
    err = abs(np.log(calib.scale / _true_scale(noisy_coast)))
    # The warp biases the cues by more than their jackknife says; the report's
    # uncertainty must cover the error (within 2 sigma) and warn above 3%.
    assert err <= 2.0 * calib.rel_sigma, (err, calib.rel_sigma, [c.as_dict() for c in calib.cues])
    assert calib.rel_sigma > 0.03
    assert [w for w in warnings if w.code == "S2S-W105" and "scale" in w.message]
    assert all("smooth_rel_sigma" in c.as_dict() for c in calib.cues
               if c.name != "level_ground_prior" and c.scale and np.isfinite(c.rel_sigma))


def test_strict_refuses_noisy_depth_whose_scale_is_not_known_to_3_percent(noisy_coast):
    from sketch2scene.defaults import CompileOptions

    with pytest.raises(S2SError) as err:
        compile_folder(noisy_coast, CompileOptions(strict=True))
    assert any(p.code == "S2S-E116" and "depth scale is uncertain" in p.message for p in err.value.problems)


def _bulk_offset_error_m(metric: np.ndarray, true_m: np.ndarray, ok: np.ndarray) -> float:
    """Where the terrain sits against the truth along the view (m): the intercept at
    true depth 0 (the image center) of a line fitted to our depth's error against
    the true depth, trimmed to its best 80% three times (scale error is the slope)."""
    x, y = true_m[ok], metric[ok] - true_m[ok]
    keep = np.ones(len(y), bool)
    for _ in range(3):
        slope, intercept = np.polyfit(x[keep], y[keep], 1)
        r = np.abs(y - (slope * x + intercept))
        keep = r <= np.quantile(r, 0.8)
    return float(intercept)


def test_noisy_depth_reports_an_offset_uncertainty_that_covers_its_warp(tmp_path):
    """The center ray's own depth is continuous here, so the offset puts it right;
    the warp still moves the rest of the terrain against it by meters. The reported
    uncertainty must cover that (within 2 sigma, as for the scale) and warn."""
    root = tmp_path / "coast"
    synthesize(root, RuggedOptions(size_px=384, seed=104, elevation_deg=25.0, depth_kind="noisy_affine", water="sea"))
    scene = load_scene(root)
    water = scene.labels == scene.classes.index("water")
    metric, calib, warnings = calibrate_depth(scene.camera, scene.depth, scene.valid, water, scene.depth_kind)
    true_m = np.load(root / "ground_truth" / "depth_m.npy")
    ok = scene.valid & np.isfinite(metric) & np.isfinite(true_m)
    err = _bulk_offset_error_m(metric, true_m, ok)
    assert calib.offset_method == "center"
    assert 2.0 < abs(err) <= 2.0 * calib.offset_sigma_m, (err, calib.offset_sigma_m, [c.as_dict() for c in calib.cues])
    offset = [w for w in warnings if w.code == "S2S-W105" and "offset" in w.message]
    assert offset and "smooth warp" in offset[0].message and offset[0].actual == pytest.approx(calib.offset_sigma_m, rel=1e-6)
    assert all(c.as_dict()["smooth_warp_m"] > 0 for c in calib.cues
               if c.name != "level_ground_prior" and c.scale and np.isfinite(c.rel_sigma))
    # The true scale given: nothing left to measure for it, but the warp still moves
    # the terrain against the center ray, and the report still says so.
    metric, given, warnings = calibrate_depth(scene.camera, scene.depth, scene.valid, water, scene.depth_kind,
                                              {"scale": _true_scale(root)})
    err = _bulk_offset_error_m(metric, true_m, ok)
    assert given.method == "given" and given.scale == _true_scale(root)
    assert 2.0 < abs(err) <= 2.0 * given.offset_sigma_m, (err, given.offset_sigma_m)
    assert [w for w in warnings if w.code == "S2S-W105" and "smooth warp" in w.message]


@pytest.mark.parametrize("seed, water", [(101, "sea"), (103, "none")])
def test_noisy_depth_without_its_warp_calibrates_within_1_percent(tmp_path, seed, water):
    """The same monocular errors less the low-frequency warp (smoothing across
    occlusion edges and pixel noise stay): the cues hold the scale to 1%. What is
    left beyond 3% on noisy depth is the warp, which these cues cannot tell from a
    change of scale."""
    from sketch2scene.synth.monocular import MonocularOptions

    root = tmp_path / "no-warp"
    synthesize(root, RuggedOptions(size_px=384, seed=seed, elevation_deg=30.0, depth_kind="noisy_affine", water=water,
                                   depth=MonocularOptions(warp_frac=0.0, warp_scale_frac=0.0)))
    scene = load_scene(root)
    water_px = scene.labels == scene.classes.index("water")
    _, calib, _ = calibrate_depth(scene.camera, scene.depth, scene.valid, water_px, scene.depth_kind)
    err = abs(np.log(calib.scale / _true_scale(root)))
    assert err <= 0.01, (err, [c.as_dict() for c in calib.cues])
    assert err <= 2.0 * calib.rel_sigma


def test_middle_on_a_far_side_that_one_center_pixel_shows_takes_the_crest():
    from sketch2scene.terrain.calibrate import _middle_offset

    rows, cols = np.mgrid[0:40, 0:60].astype(float)
    near = 0.5 * (20 - rows)  # the crest's face, in three of the four center pixels
    far = 40.0 + 0.5 * (20 - rows)  # the ground beyond it, in the fourth
    depth = np.where((rows >= 20) | (cols < 30), near, far)
    valid = np.ones_like(depth, bool)
    # The middle lies on the far ground, but the crest most likely covers the ray
    # (the scene's center is its first hit): the near side, uncertain by half the jump.
    got = _middle_offset(depth, valid, (40.3, 0.3), 1.0)
    assert got[2] == "crest_side"
    assert got[0] == pytest.approx(0.5 * 0.5, abs=0.3) and got[1] >= 19.0


def test_a_weak_cue_beyond_its_own_uncertainty_widens_the_scale():
    """A cue too uncertain to calibrate still refutes a result it lies beyond its own
    uncertainty from: the part of the gap its uncertainty does not explain is added."""
    from sketch2scene.terrain.calibrate import CueEstimate, combine_cues

    opts = CalibrationOptions()
    water = CueEstimate("water_plane", 1000.0, 0.005, 900, 1.0, rel_sys=0.01)
    prior = CueEstimate("level_ground_prior", 3000.0, 0.5, 9000, np.inf)
    near = CueEstimate("tile_edges", 1100.0, 0.2, 400, 5.0, rel_sys=0.3)
    far = CueEstimate("tile_edges", 2000.0, 0.2, 400, 5.0, rel_sys=0.3)
    scale, base, method, _, doubt = combine_cues([near, water, prior], opts)
    assert scale == pytest.approx(1000.0) and (method, doubt) == ("water_plane", "") and base < 0.02
    scale, rel, method, _, doubt = combine_cues([far, water, prior], opts)
    assert scale == pytest.approx(1000.0) and method == "water_plane"
    assert rel == pytest.approx(np.hypot(base, np.log(2.0) - np.hypot(0.2, 0.3)))
    assert "tile_edges" in doubt and "2.00 times" in doubt
    # The level-ground prior never refutes: it is weak by design on real relief.
    assert combine_cues([water, CueEstimate("level_ground_prior", 9000.0, 0.5, 9000, np.inf)], opts)[4] == ""


def test_depth_warp_is_the_largest_any_measuring_cue_shows():
    from sketch2scene.terrain.calibrate import CueEstimate, depth_warp

    cues = [CueEstimate("tile_edges", 1.0, 0.3, 400, 5.0, warp_m=12.0),  # weak, still a measure of the warp
            CueEstimate("water_plane", 1.0, 0.01, 900, 1.0, warp_m=0.5),
            CueEstimate("tile_walls", None, np.inf, 10, np.inf, warp_m=99.0),  # unmeasured
            CueEstimate("level_ground_prior", 1.0, 0.5, 9000, np.inf, warp_m=50.0)]
    assert depth_warp(cues) == (12.0, "tile_edges")
    assert depth_warp(cues[2:]) == (0.0, "")


def test_a_rejected_cue_reports_no_warp_rather_than_zero():
    """A cue whose fit it rejected (a scale, rel_sigma inf, no warp measured) shows
    no smooth figures in its report, instead of saying 0, and no warp in the
    offset's uncertainty; a cue that measured a warp keeps it in both, also where its
    jackknife failed (rel_sigma inf)."""
    from sketch2scene.terrain.calibrate import CueEstimate, depth_warp

    rejected = CueEstimate("tile_walls", 1.2, np.inf, 300, 4.0, "the side walls are not two planes")
    kept = CueEstimate("water_plane", 1.2, 0.02, 300, 0.4, rel_sys=0.01, warp_m=0.8)
    unsure = CueEstimate("tile_edges", 1.2, np.inf, 300, 0.4, rel_sys=0.01, warp_m=0.5)
    assert "smooth_warp_m" not in rejected.as_dict() and "smooth_rel_sigma" not in rejected.as_dict()
    assert kept.as_dict()["smooth_warp_m"] == 0.8 and kept.as_dict()["smooth_rel_sigma"] == 0.01
    assert unsure.as_dict()["smooth_warp_m"] == 0.5
    assert depth_warp([rejected]) == (0.0, "")
    assert depth_warp([rejected, unsure]) == (0.5, "tile_edges")


def test_weighted_least_squares_match_numpys_svd_solution():
    """The cue fits' 2 x 2 normal equations give numpy's SVD least squares, also on
    badly scaled columns (1 / (p - t) next to a column of ones); a singular design
    (every weight of one column's rows zero) falls back to the SVD's."""
    from sketch2scene.terrain.calibrate import _median_abs, _weighted_lstsq

    rng = np.random.default_rng(21)
    for scale in (1.0, 1e-6, 1e6):
        design = np.stack([scale * rng.uniform(0.5, 2.0, 400), -np.ones(400)], axis=1)
        target = design @ np.array([3.0 / scale, 0.7]) + rng.normal(0, 0.01, 400)
        w = rng.uniform(0, 1, 400)
        sw = np.sqrt(w)
        want = np.linalg.lstsq(design * sw[:, None], target * sw, rcond=None)[0]
        assert _weighted_lstsq(design, target, w) == pytest.approx(want, rel=1e-9)
    design = np.stack([np.r_[np.zeros(200), np.ones(200)], np.ones(400)], axis=1)
    w = np.r_[np.ones(200), np.zeros(200)]  # the first column is all zero where weighted
    sw = np.sqrt(w)
    want = np.linalg.lstsq(design * sw[:, None], np.ones(400) * sw, rcond=None)[0]
    assert _weighted_lstsq(design, np.ones(400), w) == pytest.approx(want)
    three = rng.normal(size=(50, 3))
    assert _weighted_lstsq(three, three @ [1.0, 2.0, 3.0], np.ones(50)) == pytest.approx([1.0, 2.0, 3.0])
    for n in (1, 2, 5, 6, 1001):
        v = rng.normal(size=n)
        assert _median_abs(v) == float(np.median(np.abs(v)))
    assert np.isnan(_median_abs(np.zeros(0)))


def test_depth_slopes_measure_the_terrain_size_not_the_disparity_scale():
    from sketch2scene.terrain.calibrate import _depth_slopes

    rows, cols = np.mgrid[0:30, 0:40].astype(float)
    p = 2.0 + 0.05 * rows + 0.01 * cols
    valid = np.ones_like(p, bool)
    got = _depth_slopes(p, valid, (0.5, 100.0), [(0.5, 200.0), (0.5, 50.0), (0.5, -1.0), (2.5, 100.0)])
    assert got[:2] == pytest.approx([np.log(2.0), np.log(0.5)])
    assert np.isnan(got[2]) and np.isnan(got[3])  # no positive depth; a shift above some disparity
    # A nearby shift with the scale that keeps the depth's span: nearly the same terrain.
    d0 = 100.0 / (p - 0.5)
    a = np.ptp(d0) / np.ptp(1.0 / (p - 0.4))
    assert abs(_depth_slopes(p, valid, (0.5, 100.0), [(0.4, a)])[0]) < 0.01


@pytest.mark.parametrize("seed, elevation", [(105, 25.0), (105, 30.0)])
def test_noisy_disparity_from_one_lake_refuses_or_covers_its_error(tmp_path, seed, elevation):
    """Disparity whose shift only a small lake's curvature fixes, with a monocular
    model's errors made on the disparity: a warp bends that curvature, so the water
    is precise and wrong alike. The calibration must refuse (S2S-E116) or report a
    scale uncertainty that covers the terrain's size error within 2 sigma."""
    from sketch2scene.synth.rugged import rugged_sweep_cases

    case = next(c for c in rugged_sweep_cases(("noisy_disparity",)) if (c["seed"], c["elevation_deg"]) == (seed, elevation))
    root = tmp_path / "lake"
    synthesize(root, RuggedOptions(size_px=384, **case))
    scene = load_scene(root)
    water = scene.labels == scene.classes.index("water")
    try:
        metric, calib, warnings = calibrate_depth(scene.camera, scene.depth, scene.valid, water, scene.depth_kind)
    except S2SError as err:
        assert any(p.code == "S2S-E116" and "tile_edges" in p.message and '"shift"' in p.message for p in err.problems)
        return
    true_m = np.load(root / "ground_truth" / "depth_m.npy")
    ok = scene.valid & np.isfinite(metric) & np.isfinite(true_m)
    ours, truth = metric[ok] - metric[ok].mean(), true_m[ok] - true_m[ok].mean()
    size_err = abs(np.log(float(ours @ truth / (ours @ ours))))
    assert size_err > 0.05  # the case is a hard one: a 5% error at least
    assert size_err <= 2.0 * calib.rel_sigma, (size_err, calib.rel_sigma, [c.as_dict() for c in calib.cues])
    assert [w for w in warnings if w.code == "S2S-W105" and "scale" in w.message]


def test_a_scale_known_to_worse_than_the_refusal_limit_is_refused(monkeypatch):
    """However the cues combine, a scale whose 1-sigma uncertainty passes
    refuse_rel_sigma is no calibration: S2S-E116 with the figure and the limit."""
    from sketch2scene.geometry.camera import OrthoCamera
    from sketch2scene.terrain import calibrate as calibrate_module

    cam = OrthoCamera(np.radians(45.0), np.radians(30.0), 1.0, (0.0, 0.0, 0.0), 60, 40)
    rows, cols = np.mgrid[0:40, 0:60].astype(float)
    depth = 0.5 * (20 - rows) + 0.1 * (cols - 30)
    valid = np.ones_like(depth, bool)
    doubt = "the tile_edges cue, too uncertain to calibrate (+-40%), gives scale 2, 2.00 times apart"
    monkeypatch.setattr(calibrate_module, "measure_cues", lambda *args, **kwargs: [])
    monkeypatch.setattr(calibrate_module, "combine_cues", lambda cues, opts: (1.0, 0.6, "water_plane", 100, doubt))
    with pytest.raises(S2SError) as err:
        calibrate_depth(cam, depth, valid, None, "affine")
    (problem,) = err.value.problems
    assert problem.code == "S2S-E116" and problem.actual == pytest.approx(0.6) and problem.expected == "<= 0.5"
    assert "+-60%" in problem.message and doubt in problem.message and '"scale"' in problem.message
    monkeypatch.setattr(calibrate_module, "combine_cues", lambda cues, opts: (1.0, 0.45, "water_plane", 100, doubt))
    _, calib, warnings = calibrate_depth(cam, depth, valid, None, "affine")
    assert calib.rel_sigma == pytest.approx(0.45)
    assert [w for w in warnings if w.code == "S2S-W105" and doubt in w.message]
