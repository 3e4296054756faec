import json
import math

import numpy as np

from sketch2scene.assets.gltf import box_part, glb_bytes
from sketch2scene.bundle.model import WaterBody
from sketch2scene.bundle.reader import read_bundle
from sketch2scene.cli import main
from sketch2scene.objects.compile import _span_water


def test_bridge_spans_the_water_it_crosses():
    # A river 30 m wide along z (x in -15..15) at level 0; banks at +2 m.
    ground = lambda x, z: np.where(np.abs(np.asarray(x)) < 15, -1.5, 2.0)
    water = [WaterBody("w", 0.0, [(-15, -50), (15, -50), (15, 50), (-15, 50)])]
    (cx, cz), yaw, length, width, deck = _span_water((2.0, 0.0), 0.0, 8.0, 4.0, water, ground, clearance=1.0)
    ax = np.array([math.cos(yaw), -math.sin(yaw)])
    ends = [np.array([cx, cz]) + ax * s * length / 2 for s in (-1, 1)]
    assert all(abs(e[0]) >= 15 for e in ends), ends
    assert length < 40 and width == 4.0 and deck >= 2.0


def test_details_avoid_water_and_roads(small_scene, tmp_path):
    assert main(["compile", str(small_scene), "-o", str(tmp_path / "b")]) == 0
    b = read_bundle(tmp_path / "b")
    t = b.terrain
    assert b.details, "the grass layer should carry grass details"
    cats = [layer.category for layer in t.layers]
    for d in b.details:
        step = t.alphamap_resolution // d.resolution
        w = t.splat.astype(float).reshape(d.resolution, step, d.resolution, step, -1).mean(axis=(1, 3)) / 255
        banned = sum(w[:, :, k] for k, c in enumerate(cats) if c in ("road", "riverbed"))
        assert not d.density[banned > 0.05].any(), d.name
        assert d.density.max() <= d.max_per_cell


def test_category_map_override_and_errors(small_scene, tmp_path, capsys):
    (tmp_path / "map.json").write_text(json.dumps({"building": {"kind": "skip"}, "tree": {"kind": "tree", "species": "palm"}}))
    assert main(["compile", str(small_scene), "-o", str(tmp_path / "b"), "--categories", str(tmp_path / "map.json")]) == 0
    b = read_bundle(tmp_path / "b")
    assert not b.prefabs and b.trees and {p.id for p in b.tree_prototypes} == {"palm"}
    (tmp_path / "bad.json").write_text(json.dumps({"tree": {"kind": "tree", "species": "baobab"}}))
    assert main(["compile", str(small_scene), "-o", str(tmp_path / "c"), "--categories", str(tmp_path / "bad.json")]) == 1
    err = capsys.readouterr().err
    assert "S2S-E115" in err and "baobab" in err


def test_user_asset_library_is_used_and_scaled(small_scene, tmp_path):
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "hut.glb").write_bytes(glb_bytes([box_part((-1, 0, -1), (1, 2, 1), (0.8, 0.6, 0.4))], name="hut"))
    (lib / "assets.json").write_text(json.dumps({"format": "sketch2scene.assets/1", "assets": [
        {"id": "hut", "path": "hut.glb", "category": "building", "bounds": {"min": [-1, 0, -1], "max": [1, 2, 1]}}]}))
    assert main(["compile", str(small_scene), "-o", str(tmp_path / "b"), "--assets", str(lib / "assets.json")]) == 0
    b = read_bundle(tmp_path / "b")
    assert b.prefabs
    hut = [a for a in b.assets if a.id.startswith("hut")]
    assert hut and all(p.asset == hut[0].id for p in b.prefabs)
    assert all(s > 0 for p in b.prefabs for s in p.scale) and any(abs(p.scale[0] - 1) > 0.1 for p in b.prefabs)
    (lib / "bad.json").write_text(json.dumps({"format": "sketch2scene.assets/1", "assets": [
        {"id": "x", "path": "assets.json", "category": "building", "bounds": {"min": [0, 0, 0], "max": [1, 1, 1]}}]}))
    assert main(["compile", str(small_scene), "-o", str(tmp_path / "c"), "--assets", str(lib / "bad.json")]) == 1


def test_box_fits_on_several_threads_equal_the_fits_one_at_a_time(small_scene):
    """The box fits run on a thread pool (ObjectOptions.fit_workers): the placements
    do not depend on how many run at once."""
    from sketch2scene.defaults import CompileOptions, ObjectOptions
    from sketch2scene.pipeline import compile_folder

    def prefabs(workers):
        return compile_folder(small_scene, CompileOptions(objects=ObjectOptions(fit_workers=workers))).bundle.prefabs

    one = prefabs(1)
    assert len(one) >= 2 and prefabs(3) == one
