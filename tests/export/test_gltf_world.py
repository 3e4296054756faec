"""export-gltf of a tiled world: one scene, a Terrain/Tile_I_J node per tile, checked
by the Khronos glTF-Validator and against the export of the same terrain whole."""
from __future__ import annotations

import numpy as np
import pygltflib

from sketch2scene.bundle import tiles as T
from sketch2scene.cli import main
from sketch2scene.examples import example_bundle
from sketch2scene.export.gltf_scene import export_gltf
from tests.assets.test_gltf import run_validator


def _terrain_vertices(path) -> dict[tuple, np.ndarray]:
    """Every terrain mesh vertex: point (rounded to 0.1 mm) -> normal; a vertex two
    tiles share must have one normal."""
    g = pygltflib.GLTF2.load(str(path))
    blob = g.binary_blob()

    def read(i):
        acc = g.accessors[i]
        view = g.bufferViews[acc.bufferView]
        return np.frombuffer(blob, np.float32, acc.count * 3, (view.byteOffset or 0) + (acc.byteOffset or 0)).reshape(-1, 3)

    out = {}
    for node in g.nodes:
        if node.mesh is None or not node.name.startswith("tile_"):
            continue
        prim = g.meshes[node.mesh].primitives[0]
        for p, n in zip(np.round(read(prim.attributes.POSITION).astype(np.float64), 4), read(prim.attributes.NORMAL)):
            key = tuple(p)
            if key in out:
                np.testing.assert_allclose(out[key], n, atol=2e-6)
            out[key] = n
    return out


def test_world_glb_validates_and_equals_the_whole_terrain(tmp_path):
    source = example_bundle(seed=6, n_trees=6, n_prefabs=2)
    spec, tiles = T.split_bundle(source, (2, 2))
    build = T.open_build(tmp_path / "world")
    T.write_world(build, spec, [T.write_tile(build, spec, t) for t in tiles], target=tmp_path / "world")
    out = tmp_path / "world.glb"
    assert main(["export-gltf", str(tmp_path / "world"), "-o", str(out), "--tile-quads", "16"]) == 0
    report = run_validator([out])[str(out)]
    assert report["errors"] == 0 and report["warnings"] == 0, report
    g = pygltflib.GLTF2.load(str(out))
    assert len(g.scenes) == 1
    tile_nodes = [n.name for n in g.nodes if n.name.startswith("Tile_")]
    assert sorted(tile_nodes) == ["Tile_0_0", "Tile_0_1", "Tile_1_0", "Tile_1_1"]
    export_gltf(source, tmp_path / "whole.glb")
    tiled, whole = _terrain_vertices(out), _terrain_vertices(tmp_path / "whole.glb")
    assert len(whole) == 65 * 65 and tiled.keys() == whole.keys()
    assert max(float(np.abs(tiled[k] - whole[k]).max()) for k in whole) < 2e-6
