"""Disparity -> affine depth, checked on synthetic scenes with known depth: a model
that sees the scene from distance D gives disparity s / (D + d) + t; with t found
from the water's level surface and calibrated by the compiler, the heightmap is as
good as the metric compile's, however near D is; the first-order conversion is not."""
import json
import shutil

import numpy as np
import pytest

from sketch2scene.pipeline import compile_folder
from sketch2scene.synth.evaluate import evaluate_terrain, load_truth
from sketch2scene.scene.loader import load_scene
from sketch2scene.understand.depth import disparity_to_affine_depth, estimate_shift

from .conftest import read_exr_depth


def test_conversion_of_an_exact_affine_disparity_is_exact_up_to_scale_and_shift():
    depth = np.linspace(10, 50, 200).reshape(10, 20)
    out = disparity_to_affine_depth(-0.3 * depth + 7.0, np.ones_like(depth, bool)).astype(np.float64)
    k, c = np.polyfit(depth.ravel(), out.ravel(), 1)
    assert k > 0 and np.allclose(out, k * depth + c, atol=1e-5)


def test_invalid_pixels_stay_nan():
    disp = np.ones((4, 4))
    valid = np.zeros((4, 4), bool)
    valid[1:3, 1:3] = True
    out = disparity_to_affine_depth(disp, valid)
    assert np.isnan(out[~valid]).all() and np.isfinite(out[valid]).all()


def _compile_with(synth_scene, tmp_path, affine_depth, name):
    scene = tmp_path / name
    shutil.copytree(synth_scene, scene)
    np.save(scene / "depth.npy", affine_depth)
    doc = json.loads((scene / "scene.json").read_text())
    doc["depth"] = {"path": "depth.npy", "kind": "affine"}
    (scene / "scene.json").write_text(json.dumps(doc))
    return compile_folder(scene)


@pytest.mark.parametrize("distance_m", [300.0, 3000.0])
def test_compile_from_converted_disparity(synth_scene, tmp_path, distance_m):
    truth = load_truth(synth_scene)
    metric = evaluate_terrain(compile_folder(synth_scene).bundle, truth)["rmse_rel"]
    scene = load_scene(synth_scene)
    depth = read_exr_depth(synth_scene / "depth.exr")
    valid = np.isfinite(depth)
    disparity = 5.0 / (distance_m + depth) + 0.2  # the model's unknown scale and shift
    rows, cols = np.mgrid[0:depth.shape[0], 0:depth.shape[1]]
    _, y_offset = scene.camera.image_offsets_m(cols, rows)
    shift = estimate_shift(disparity, valid, scene.labels == scene.classes.index("water"), y_offset)
    assert shift == pytest.approx(0.2, abs=1e-4)
    inverse = evaluate_terrain(_compile_with(synth_scene, tmp_path, disparity_to_affine_depth(disparity, valid, shift), "inv").bundle, truth)
    first = evaluate_terrain(_compile_with(synth_scene, tmp_path, disparity_to_affine_depth(disparity, valid), "first").bundle, truth)
    assert inverse["rmse_rel"] <= 1.1 * metric + 1e-3, (inverse, metric)
    assert inverse["water_iou"] >= 0.85
    # The first-order conversion degrades as D nears the scene's depth range (~300 m).
    assert first["rmse_rel"] > 2 * inverse["rmse_rel"]


def test_too_little_water_falls_back_to_first_order():
    disparity = np.random.default_rng(0).uniform(0, 1, (40, 40))
    assert estimate_shift(disparity, np.ones((40, 40), bool), np.zeros((40, 40), bool), np.zeros((40, 40))) is None
