"""Object placement accuracy on synthetic scenes (issue thresholds): rotated and
axis-aligned buildings, elevations 30 and 35.264."""
import numpy as np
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


def test_grove_crowns_keep_their_size(tmp_path):
    """In a dense grove the trees in front hide the crowns behind; those are completed
    from the fully seen trees, so crowns keep close to their true size."""
    from sketch2scene.defaults import SketchOptions
    from sketch2scene.sketch.files import Sketch
    from sketch2scene.sketch.warp import warp_to_ground
    from sketch2scene.sketch.world import build_world
    from sketch2scene.synth.render import render_scene

    masks = np.zeros((2, 256, 256), bool)
    yy, xx = np.mgrid[0:256, 0:256]
    masks[0] = (xx - 128) ** 2 + (yy - 128) ** 2 < 30 ** 2  # one grove, ~23 m across
    masks[1, 20:40, 20:60] = True  # a house
    opts = SketchOptions(view="top", grid_resolution=257, render_px=512)
    world = build_world(warp_to_ground(Sketch("g.png", ["tree", "building"], masks, "0" * 64), opts), opts).world
    for o in world.objects:  # cone crowns: what this checks is the completion of hidden ones
        o.crown = "cone"
    render_scene(world, tmp_path / "scene")
    bundle = compile_folder(tmp_path / "scene").bundle
    truth = [o for o in world.objects if o.shape == "tree"]
    placed = np.array([t.position_m for t in bundle.trees])
    ratios = []
    for o in truth:
        d = np.hypot(placed[:, 0] - o.position_m[0], placed[:, 2] - o.position_m[2])
        k = int(np.argmin(d))
        if d[k] < 2.0:
            ratios.append(bundle.trees[k].width_scale * bundle.crown_radius_m(bundle.trees[k].prototype) * 2 / o.size_m[0])
    assert len(truth) > 40 and len(ratios) > 0.6 * len(truth)
    assert 0.85 < float(np.median(ratios)) < 1.15, sorted(np.round(ratios, 2))


def test_bridge_deck_matches_the_crossing(tmp_path):
    """A deck floats over water: its footprint comes from its pixels on the deck's
    plane, not from the ground-standing box fit (which read this one as a 12 m wide
    slab along the river)."""
    from sketch2scene.defaults import SketchOptions
    from sketch2scene.sketch.build import compile_sketch
    from sketch2scene.sketch.files import load_sketch
    from sketch2scene.synth.evaluate import _polygon_iou
    from sketch2scene.synth.sketches import save_sketch

    save_sketch(tmp_path / "s.png", "river_village", 512, seed=1, rough=True)
    opts = SketchOptions(via_image=True)  # the deck as read from its pixels
    result = compile_sketch(load_sketch(tmp_path / "s.png", opts), opts)
    truth = [o for o in result.world.world.objects if o.category == "bridge"]
    built = [p for p in result.compile.bundle.prefabs if p.category == "bridge"]
    assert len(truth) == 1 and len(built) == 1
    assert _polygon_iou(truth[0].footprint_m, built[0].footprint_m) > 0.7


def test_buildings_behind_crests_stand_on_their_own_ground(tmp_path):
    """A rugged sweep world (synth.rugged) where crests in front hide the walls' foot
    of two buildings: the ground right below their masks lies tens of meters nearer.
    Each building still stands on the ground behind the crest, within 2 m of its
    place (the median would hide one put on the crest, 100 m off)."""
    from sketch2scene.synth.rugged import RuggedOptions

    scene = tmp_path / "scene"
    synthesize(scene, RuggedOptions(size_px=512, seed=103, water="none", relief_m=110.0, azimuth_deg=45.0,
                                    elevation_deg=35.0, depth_kind="metric"))
    m = evaluate_objects(compile_folder(scene).bundle, load_truth(scene))
    assert m["buildings"] >= 6 and m["buildings_missing"] == 0, m
    assert m["buildings_off_2m"] == 0, m
