"""The two routes from a sketch's world to a bundle, scored against that world as
ground truth (synth.evaluate, which shares no code with the compiler): the direct
route keeps what the world knows; the image route (the paper's: render, then read
the picture) loses some of it. The figures of both are printed (-s)."""
import json

import numpy as np
import pytest

from sketch2scene.defaults import CompileOptions, SketchOptions
from sketch2scene.pipeline import compile_folder
from sketch2scene.sketch.build import compile_sketch, sketch_world
from sketch2scene.sketch.files import load_sketch
from sketch2scene.synth.evaluate import evaluate_objects, evaluate_terrain, load_truth
from sketch2scene.synth.render import render_scene
from sketch2scene.synth.sketches import save_sketch
from sketch2scene.world.model import CLASSES


@pytest.fixture(scope="module")
def routes(tmp_path_factory):
    root = tmp_path_factory.mktemp("routes")
    save_sketch(root / "s.png", "river_village", 384, seed=1, rough=True)
    opts = SketchOptions(seed=2, grid_resolution=257, render_px=384)
    sketch = load_sketch(root / "s.png", opts)
    direct = compile_sketch(sketch, opts)
    _, built = sketch_world(sketch, opts)
    render_scene(built.world, root / "scene")  # what the image route compiles, with its ground truth
    via = compile_folder(root / "scene", CompileOptions(seed=opts.seed)).bundle
    truth = load_truth(root / "scene")
    scores = {}
    for name, bundle in (("direct", direct.compile.bundle), ("via-image", via)):
        scores[name] = {**evaluate_terrain(bundle, truth), **evaluate_objects(bundle, truth)}
    print(json.dumps(scores, indent=1))
    return direct, built, scores


def test_the_direct_route_builds_the_world_it_was_given(routes):
    direct, built, scores = routes
    assert direct.world.world.heights_m.tolist() == built.world.heights_m.tolist()  # the same world, built once more
    d = scores["direct"]
    assert d["rmse_rel"] < 0.01 and d["water_iou"] > 0.95 and d["splat_accuracy"] > 0.95, d
    assert d["buildings_missing"] == 0 and d["footprint_iou_median"] > 0.99 and d["height_error_rel_median"] < 1e-6, d
    assert d["yaw_error_deg_median"] < 1e-6 and d["tree_recall"] == 1.0, d
    bundle = direct.compile.bundle
    assert len(bundle.trees) == sum(o.shape == "tree" for o in built.world.objects)
    assert bundle.report["sketch"]["route"] == "direct" and bundle.report["scene"]["source"] == "world"


def test_the_image_route_stays_close_to_the_direct_one(routes):
    """How close the paper's route comes: each measure within a bound of the direct
    route's (the bounds are the image route's known losses on this sketch, with margin)."""
    _, _, scores = routes
    d, v = scores["direct"], scores["via-image"]
    assert v["rmse_rel"] - d["rmse_rel"] < 0.03, (d, v)
    assert d["water_iou"] - v["water_iou"] < 0.1, (d, v)
    assert d["splat_accuracy"] - v["splat_accuracy"] < 0.1, (d, v)
    assert d["footprint_iou_median"] - v["footprint_iou_median"] < 0.4, (d, v)
    assert v["buildings_missing"] <= 1 and d["tree_recall"] - v["tree_recall"] < 0.4, (d, v)


def test_a_given_heightmap_resolution_resamples_the_world(routes):
    from sketch2scene.defaults import TerrainOptions
    from sketch2scene.sketch.direct import compile_world

    _, built, _ = routes
    options = CompileOptions(terrain=TerrainOptions(heightmap_resolution=129, alphamap_resolution=64), seed=2)
    bundle = compile_world(built.world, "test", options).bundle
    t = bundle.terrain
    assert t.heightmap_resolution == 129 and t.alphamap_resolution == 64
    world = built.world
    step = (world.heights_m.shape[0] - 1) // 128  # the coarse grid's vertices are every step-th of the world's
    land = world.labels[::step, ::step] != CLASSES.index("water")
    road = world.labels[::step, ::step] == CLASSES.index("road")
    err = np.abs(t.heights_m() - world.heights_m[::step, ::step])
    # Off the roads (which the compiler flattens on its coarser grid): the world's
    # heights, to the 16-bit quantization step.
    assert err[land & ~road].max() < 2 * t.size_m[1] / 65535 + 1e-9, err[land & ~road].max()
