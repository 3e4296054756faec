"""The gentle generator (synth.world) and the scene folders it renders: its lake,
road and objects keep their own rules, and fixed seeds give recorded bytes."""
import hashlib
import math

import numpy as np
import pytest
from scipy import ndimage

from sketch2scene.synth.render import synthesize
from sketch2scene.synth.world import CLASSES, SynthOptions, make_world

SMALL = dict(size_px=96, grid_resolution=65)
# sha256[:16] of every file of two scene folders: a structural change keeps these
# bytes; a change meant to alter the folders updates them deliberately.
GOLDEN = {
    "gentle": (dict(seed=3, n_buildings=3, n_trees=6), {
        "basemap.png": "fc6dc20bb0406382", "depth.exr": "2e031eabee3bb4d4",
        "ground_truth/heightmap.npy": "c85aa90d65869935", "ground_truth/labels.npy": "4b622043f86a2989",
        "ground_truth/truth.json": "54d8037c37f22708", "image.png": "68776087be5a939a",
        "objects.json": "1a000584e6abd514", "scene.json": "a8ff04e6c8244d7a", "terrain_labels.png": "7f4332c994525e20"}),
    "affine-png": (dict(size_px=80, seed=5, depth_kind="affine", depth_format="png16", n_buildings=2, n_trees=4), {
        "basemap.png": "2cc950256798380b", "depth.png": "51a2099b6ce735ea",
        "ground_truth/heightmap.npy": "f5d8c2d3e2e97741", "ground_truth/labels.npy": "fb0866c04728a029",
        "ground_truth/truth.json": "dfa538243f00e7fa", "image.png": "81f37ad9f393789d",
        "objects.json": "1fbd128988b80952", "scene.json": "d93e19fe5d9cf658", "terrain_labels.png": "7058b2c90b71634d"}),
}


@pytest.mark.parametrize("name", GOLDEN)
def test_fixed_seeds_give_the_recorded_scene_bytes(tmp_path, name):
    options, expected = GOLDEN[name]
    synthesize(tmp_path / name, SynthOptions(**{**SMALL, **options}))
    got = {p.relative_to(tmp_path / name).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()[:16]
           for p in sorted((tmp_path / name).rglob("*")) if p.is_file()}
    assert got == expected


# sha256[:16] of every file of the bundle a fixed synthetic scene compiles to
# through the scene-folder path: a structural change keeps these bytes; a change of
# the compiler meant to change bundles updates them deliberately (the assertion
# prints the new ones).
COMPILED = (dict(size_px=224, grid_resolution=129, seed=3, n_buildings=3, n_trees=6), {
        "assets/pebble_b2ce7230.glb": "b2ce7230231e7950", "assets/tree_broadleaf_b4af3917.glb": "b4af3917c4cba408",
        "build-report.json": "0d1f26797490405a", "details/flowers.png": "98fb025f70512603",
        "details/grass.png": "68258c84220cd93e", "details/pebbles.png": "149f71e7ff4406b8",
        "manifest.json": "e0d22a4848b6d671", "placements.json": "e29487250048a09d",
        "previews/contact-sheet.png": "98694915e793d858", "previews/heightmap.png": "16a67e85ca853d7d",
        "previews/placements.png": "93823480929b566d", "previews/render.png": "8bdd16b7268d9afa",
        "previews/splat.png": "f4b3c2b31ed9d7fb", "terrain/heightmap.r16": "00eab84577f93330",
        "terrain/splat_0.png": "0606803706a46f41", "terrain/splat_1.png": "6c41dbd3c5580256",
        "textures/0_grass_albedo.png": "1f775d2dca5f8131", "textures/0_grass_normal.png": "41d004d4f1073175",
        "textures/1_rock_albedo.png": "59600a5f3926cf6d", "textures/1_rock_normal.png": "ff22d42b6392bc8d",
        "textures/2_sand_albedo.png": "0babbea23df7c94c", "textures/2_sand_normal.png": "4df8000bf4e66de5",
        "textures/3_snow_albedo.png": "c7ba3cc7e64a360d", "textures/3_snow_normal.png": "b977f754beaae755",
        "textures/4_road_albedo.png": "9fbceb4e2abdd2d5", "textures/4_road_normal.png": "f94b17f79725d98d",
        "textures/5_riverbed_albedo.png": "636b254b737d416d", "textures/5_riverbed_normal.png": "ebf126af9868b279",
        "textures/detail_flowers.png": "c636fa38fc530eb1", "textures/detail_grass.png": "3653d823557f810e",
})


def test_a_fixed_scene_compiles_to_the_recorded_bundle(tmp_path):
    from sketch2scene.bundle.writer import write_bundle
    from sketch2scene.pipeline import compile_folder

    options, expected = COMPILED
    synthesize(tmp_path / "scene", SynthOptions(**options))
    write_bundle(compile_folder(tmp_path / "scene").bundle, tmp_path / "bundle")
    got = {p.relative_to(tmp_path / "bundle").as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()[:16]
           for p in sorted((tmp_path / "bundle").rglob("*")) if p.is_file()}
    assert got == expected, got


@pytest.fixture(scope="module")
def world():
    return make_world(SynthOptions(grid_resolution=129, seed=4, n_buildings=6, n_trees=20))


def test_one_lake_below_its_level_and_a_road_across(world):
    water = world.labels == CLASSES.index("water")
    assert ndimage.label(water)[1] == 1
    assert (world.heights_m[water] < world.water_level_m).all()
    # Dry ground below the level was lifted above it (no second pond).
    assert (world.heights_m[~water] >= world.water_level_m).all()
    road = world.labels == CLASSES.index("road")
    # The road runs from the west border to the east one (one per column, none on water).
    assert road[:, 0].any() and road[:, -1].any() and not (road & water).any()


def test_objects_stand_on_allowed_ground_with_the_footprints_they_say(world):
    allowed = {CLASSES.index("grass"), CLASSES.index("sand")}
    buildings = [o for o in world.objects if o.category == "building"]
    trees = [o for o in world.objects if o.category == "tree"]
    assert len(buildings) == 6 and len(trees) == 20
    for o in buildings:
        corners = np.asarray(o.footprint_m)
        # Unity yaw: local x -> (cos, -sin) in (x, z); the first edge runs along local x.
        edge = corners[1] - corners[0]
        assert np.allclose(edge / np.linalg.norm(edge), [math.cos(o.yaw_rad), -math.sin(o.yaw_rad)])
        assert np.isclose(np.linalg.norm(edge), o.size_m[0]) and np.isclose(np.linalg.norm(corners[2] - corners[1]), o.size_m[1])
        assert np.allclose(corners.mean(axis=0), [o.position_m[0], o.position_m[2]])
        assert o.position_m[1] == pytest.approx(float(world.height_at(*corners.T).min()))
        assert int(world.label_at(o.position_m[0], o.position_m[2])) in allowed
    for o in trees:
        assert o.position_m[1] == pytest.approx(float(world.height_at(o.position_m[0], o.position_m[2])))
        assert o.shape == "tree" and o.size_m[0] == o.size_m[1]
    # No two objects overlap.
    centers = np.array([[o.position_m[0], o.position_m[2]] for o in world.objects])
    radii = np.array([0.5 * math.hypot(*o.size_m) if o.category == "building" else o.size_m[0] / 2 for o in world.objects])
    d = np.linalg.norm(centers[:, None] - centers[None], axis=-1) - radii[:, None] - radii[None]
    assert (d[~np.eye(len(centers), dtype=bool)] > 0).all()
