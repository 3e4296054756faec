"""USD export of a tiled world: one stage, one prim per tile, checked by usd-core's
validators, against the export of the same terrain as one bundle, and by Blender."""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sketch2scene.bundle import tiles as T
from sketch2scene.cli import main
from sketch2scene.examples import example_bundle
from sketch2scene.export.usd_check import usd_validation_errors
from sketch2scene.export.usd import export_usd
from tests.export.test_usd import BLENDER_PY


@pytest.fixture(scope="module")
def source():
    return example_bundle(seed=5, n_trees=8, n_prefabs=2)


@pytest.fixture(scope="module")
def world_dir(tmp_path_factory, source) -> Path:
    spec, tiles = T.split_bundle(source, (2, 2))
    target = tmp_path_factory.mktemp("usdworld") / "world"
    build = T.open_build(target)
    T.write_world(build, spec, [T.write_tile(build, spec, t) for t in tiles], target=target)
    return target


def _terrain_vertices(stage, under: str) -> dict[tuple, np.ndarray]:
    """Every terrain mesh vertex under `under`: point (rounded to 0.1 mm) -> normal."""
    from pxr import UsdGeom

    out = {}
    for prim in stage.Traverse():
        if prim.GetName().startswith("tile_") and str(prim.GetPath()).startswith(under):
            mesh = UsdGeom.Mesh(prim)
            pts, nrm = np.array(mesh.GetPointsAttr().Get()), np.array(mesh.GetNormalsAttr().Get())
            for p, n in zip(np.round(pts.astype(np.float64), 4), nrm):
                key = tuple(p)
                if key in out:  # a vertex two tiles share: one point, one normal
                    np.testing.assert_allclose(out[key], n, atol=2e-6)
                out[key] = n
    return out


def test_world_stage_has_one_prim_per_tile_and_passes_validation(world_dir, tmp_path, capsys):
    from pxr import Kind, Usd

    out = tmp_path / "world.usdc"
    assert main(["export-usd", str(world_dir), "-o", str(out), "--check"]) == 0
    assert "no errors" in capsys.readouterr().out
    assert usd_validation_errors(out) == []
    stage = Usd.Stage.Open(str(out))
    for i, j in [(0, 0), (1, 0), (0, 1), (1, 1)]:
        prim = stage.GetPrimAtPath(f"/World/Terrain/Tile_{i}_{j}")
        assert prim.IsValid() and Usd.ModelAPI(prim).GetKind() == Kind.Tokens.component
        assert tuple(prim.GetAttribute("sketch2scene:tile:index").Get()) == (i, j)
        assert len(prim.GetAttribute("sketch2scene:layers:mask").Get()) == 4
    tiles = [p for p in stage.GetPrimAtPath("/World/Terrain").GetChildren() if p.GetName().startswith("Tile_")]
    assert len(tiles) == 4
    assert len(stage.GetPrimAtPath("/World/Prefabs").GetChildren()) == 2


def test_world_terrain_equals_the_single_terrain_export(world_dir, source, tmp_path):
    """The world's tiles give the same vertices (and, with the neighbours' heights at
    tile edges, the same normals) as the terrain exported whole."""
    from pxr import Usd

    export_usd(T.read_world(world_dir), tmp_path / "w.usdc")
    export_usd(source, tmp_path / "b.usdc")
    tiled = _terrain_vertices(Usd.Stage.Open(str(tmp_path / "w.usdc")), "/World/Terrain/Tile_")
    whole = _terrain_vertices(Usd.Stage.Open(str(tmp_path / "b.usdc")), "/World/Terrain")
    assert len(whole) == 65 * 65 and tiled.keys() == whole.keys()
    worst = max(float(np.abs(tiled[k] - whole[k]).max()) for k in whole)
    assert worst < 2e-6


def test_blender_imports_the_world_with_the_worlds_bounds(world_dir, source, tmp_path):
    assert BLENDER_PY.is_file(), f"Blender's Python missing at {BLENDER_PY}: `make test` creates it (bpy==4.5.3)"
    out = tmp_path / "world.usdc"
    counts = export_usd(T.read_world(world_dir), out)
    script = Path(__file__).with_name("blender_check.py")
    proc = subprocess.run([str(BLENDER_PY), str(script), str(out), str(tmp_path / "preview.png")],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    line = next((l for l in proc.stdout.splitlines() if l.startswith("S2S_RESULT ")), None)
    assert line, proc.stdout[-3000:] + proc.stderr[-3000:]
    r = json.loads(line[len("S2S_RESULT "):])
    assert r["terrain_tiles"] == counts["terrain_tiles"] == 4
    t = source.terrain
    h = t.heights_m()
    # Blender is Z-up: (x, y, z)_blender = (x_rh, -z_rh, y_rh), and x_rh = -x_unity.
    np.testing.assert_allclose(r["terrain_min"], [-(t.position_m[0] + t.size_m[0]), -(t.position_m[2] + t.size_m[2]), h.min()], atol=0.01)
    np.testing.assert_allclose(r["terrain_max"], [-t.position_m[0], -t.position_m[2], h.max()], atol=0.01)
    assert r["depsgraph_instances"] >= 2 + 8
    assert r["render_std"] > 0.02
