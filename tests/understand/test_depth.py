"""Disparity from a monocular model, compiled as `kind: "disparity"`: a model that
sees the scene from distance D gives p = s / (D + d) + t; the compiler finds t and s
from the geometry (terrain.calibrate), so the heightmap is as good as the metric
compile's however near D is, while treating -p as affine depth (the first-order
conversion) is not."""
import json
import shutil

import numpy as np
import pytest

from sketch2scene.pipeline import compile_folder
from sketch2scene.synth.evaluate import evaluate_terrain, load_truth

from .conftest import read_exr_depth


def _compile_with(synth_scene, tmp_path, depth, kind, name):
    scene = tmp_path / name
    shutil.copytree(synth_scene, scene)
    np.save(scene / "depth.npy", depth.astype(np.float32))
    doc = json.loads((scene / "scene.json").read_text())
    doc["depth"] = {"path": "depth.npy", "kind": kind}
    (scene / "scene.json").write_text(json.dumps(doc))
    return compile_folder(scene)


@pytest.mark.parametrize("distance_m", [300.0, 3000.0])
def test_compile_from_disparity(synth_scene, tmp_path, distance_m):
    truth = load_truth(synth_scene)
    metric = evaluate_terrain(compile_folder(synth_scene).bundle, truth)["rmse_rel"]
    depth = read_exr_depth(synth_scene / "depth.exr")
    disparity = 5.0 / (distance_m + depth) + 0.2  # the model's unknown scale and shift
    result = _compile_with(synth_scene, tmp_path, disparity, "disparity", "disp")
    inverse = evaluate_terrain(result.bundle, truth)
    if distance_m < 1000:  # far away, 1 / (p - t) is nearly linear for any t: t is free
        spread = np.nanmax(disparity) - np.nanmin(disparity)
        assert result.bundle.report["calibration"]["shift"] == pytest.approx(0.2, abs=0.01 * spread)
    assert inverse["rmse_rel"] <= 1.1 * metric + 1e-3, (inverse, metric)
    assert inverse["water_iou"] >= 0.85
    if distance_m < 1000:
        # The first-order conversion degrades as D nears the scene's depth range (~300 m):
        # its tile edges bend, and the calibration refuses it or builds it badly.
        try:
            first = evaluate_terrain(_compile_with(synth_scene, tmp_path, -disparity, "affine", "first").bundle, truth)
        except Exception as exc:
            assert "S2S-E11" in str(exc)
        else:
            assert first["rmse_rel"] > 2 * inverse["rmse_rel"]
