"""Object placement accuracy on synthetic scenes (issue thresholds): rotated and
axis-aligned buildings, elevations 30 and 35.264."""
import pytest

from sketch2scene.pipeline import compile_folder
from sketch2scene.synth.evaluate import evaluate_objects, load_truth
from sketch2scene.synth.render import synthesize
from sketch2scene.synth.world import SynthOptions

CASES = [dict(elevation_deg=30.0, rotated_buildings=True, seed=1),
         dict(elevation_deg=35.264, rotated_buildings=True, seed=2),
         dict(elevation_deg=35.264, rotated_buildings=False, seed=0)]


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"e{c['elevation_deg']}-rot{c['rotated_buildings']}-s{c['seed']}")
def test_object_accuracy(tmp_path, case):
    scene = tmp_path / "scene"
    synthesize(scene, SynthOptions(size_px=512, n_buildings=8, n_trees=30, **case))
    result = compile_folder(scene)
    m = evaluate_objects(result.bundle, load_truth(scene))
    assert m["buildings"] >= 4 and m["buildings_missing"] == 0 and m["buildings_duplicated"] == 0, m
    assert m["footprint_iou_median"] >= 0.75, m
    assert m["position_error_m_median"] <= 1.0, m
    assert m["height_error_rel_median"] <= 0.10, m
    if case["rotated_buildings"]:
        assert m["yaw_error_deg_median"] <= 5.0, m
    assert m["tree_recall"] >= 0.9, m
    # Every instance is placed once or reported.
    placed = {p.source for p in result.bundle.prefabs}
    n_instances = len(result.bundle.report["objects"] and json_instances(scene))
    reported = sum(w["code"] in ("S2S-W103", "S2S-W104") for w in result.bundle.report["warnings"])
    assert len(placed) + len(result.bundle.trees) + reported == n_instances


def json_instances(scene):
    import json

    return json.loads((scene / "objects.json").read_text())["instances"]
