"""Accuracy of the terrain compile on synthetic ray-cast scenes with ground truth,
for metric and affine depth at several camera elevations (issue thresholds)."""
import json

import numpy as np
import pytest

from sketch2scene.pipeline import compile_folder
from sketch2scene.synth.evaluate import evaluate_terrain, load_truth
from sketch2scene.synth.render import synthesize
from sketch2scene.synth.world import SynthOptions

CASES = [
    dict(elevation_deg=35.264, depth_kind="metric", seed=0),
    dict(elevation_deg=30.0, depth_kind="metric", seed=1),
    dict(elevation_deg=35.264, depth_kind="affine", seed=2),
    dict(elevation_deg=30.0, depth_kind="affine", seed=3, azimuth_deg=30.0),
    dict(elevation_deg=55.0, depth_kind="metric", seed=4, azimuth_deg=60.0),
]


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(f"{v}" for v in c.values()))
def test_terrain_accuracy(tmp_path, case):
    scene = tmp_path / "scene"
    synthesize(scene, SynthOptions(size_px=512, n_buildings=4, n_trees=10, **case))
    if case["depth_kind"] == "affine":
        _offset_within_the_center_ambiguity(scene, compile_folder(scene))
        # The shape with the offset along the view given (orthographic images cannot
        # observe it): scale, heights, water and splat are all estimated.
        truth = json.loads((scene / "ground_truth" / "truth.json").read_text())["depth_affine"]
        doc = json.loads((scene / "scene.json").read_text())
        doc["depth"]["offset"] = truth["b"]
        (scene / "scene.json").write_text(json.dumps(doc))
    result = compile_folder(scene)
    m = evaluate_terrain(result.bundle, load_truth(scene), result.terrain.visible)
    assert m["rmse_rel"] <= 0.02, m
    assert m["rmse_visible_rel"] <= 0.01, m
    assert m["water_iou"] >= 0.9, m
    assert m["splat_accuracy"] >= 0.9, m
    if case["depth_kind"] == "affine":
        cal = result.bundle.report["calibration"]
        assert cal["scale"] == pytest.approx(0.37, rel=0.01)  # the synthetic a
        assert any(w["code"] == "S2S-W101" for w in result.bundle.report["warnings"])


def _offset_within_the_center_ambiguity(scene, result):
    """The estimated offset b is off the truth by at most the depth spread of the
    pixels around the image-center ray (what the center convention leaves open)."""
    truth = json.loads((scene / "ground_truth" / "truth.json").read_text())["depth_affine"]
    cal = result.bundle.report["calibration"]
    depth = np.load(scene / "depth.npy") if (scene / "depth.npy").exists() else None
    if depth is None:
        import OpenEXR

        with OpenEXR.File(str(scene / "depth.exr"), separate_channels=True) as exr:
            depth = np.asarray(exr.channels()["Z"].pixels, dtype=np.float64)
    h, w = depth.shape
    around = cal["scale"] * depth[h // 2 - 1:h // 2 + 1, w // 2 - 1:w // 2 + 1]
    assert abs(cal["offset_m"] - truth["b"]) <= max(float(np.ptp(around)), 0.05 * np.abs(truth["b"])), (cal, truth)
