"""The gentle generator (synth.world) and the scene folders it renders: its lake,
road and objects keep their own rules, and fixed seeds give the bytes recorded
before the world model and renderer moved to the world package."""
import hashlib
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from sketch2scene.synth.render import synthesize
from sketch2scene.synth.world import CLASSES, SynthOptions, make_world

SMALL = dict(size_px=96, grid_resolution=65)
# sha256[:16] of every file of two scene folders, recorded with the generator and
# renderer as they were before the move: a structural change keeps these bytes; a
# change meant to alter the pictures updates them deliberately.
GOLDEN = {
    "gentle": (dict(seed=3, n_buildings=3, n_trees=6), {
        "basemap.png": "fc6dc20bb0406382", "depth.exr": "2e031eabee3bb4d4",
        "ground_truth/heightmap.npy": "c85aa90d65869935", "ground_truth/labels.npy": "4b622043f86a2989",
        "ground_truth/truth.json": "54d8037c37f22708", "image.png": "68776087be5a939a",
        "objects.json": "6f77acfedd6aa390", "scene.json": "b8884464ccaa9529", "terrain_labels.png": "7f4332c994525e20"}),
    "affine-png": (dict(size_px=80, seed=5, depth_kind="affine", depth_format="png16", n_buildings=2, n_trees=4), {
        "basemap.png": "2cc950256798380b", "depth.png": "51a2099b6ce735ea",
        "ground_truth/heightmap.npy": "f5d8c2d3e2e97741", "ground_truth/labels.npy": "fb0866c04728a029",
        "ground_truth/truth.json": "dfa538243f00e7fa", "image.png": "81f37ad9f393789d",
        "objects.json": "1fcacb900e35fa57", "scene.json": "d93e19fe5d9cf658", "terrain_labels.png": "7058b2c90b71634d"}),
}


@pytest.mark.parametrize("name", GOLDEN)
def test_fixed_seeds_give_the_recorded_scene_bytes(tmp_path, name):
    options, expected = GOLDEN[name]
    synthesize(tmp_path / name, SynthOptions(**{**SMALL, **options}))
    got = {p.relative_to(tmp_path / name).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()[:16]
           for p in sorted((tmp_path / name).rglob("*")) if p.is_file()}
    assert got == expected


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
