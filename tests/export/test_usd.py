"""USD export checked by usd-core's validators, by geometry read back, and by
Blender (bpy from PyPI, in its own venv, in a separate process)."""
from __future__ import annotations

import json
import math
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

from sketch2scene.bundle.model import Prefab
from sketch2scene.bundle.reader import read_bundle
from sketch2scene.bundle.writer import write_bundle
from sketch2scene.cli import main
from sketch2scene.examples import example_bundle
from sketch2scene.frame import yaw_to_unity_quat
from sketch2scene.export.usd_check import usd_validation_errors
from sketch2scene.defaults import UsdOptions
from sketch2scene.export.usd import export_usd

ROOT = Path(__file__).resolve().parents[2]
BLENDER_PY = ROOT / ".venv-blender" / "bin" / "python"


@pytest.fixture(scope="module")
def compiled(tmp_path_factory, small_scene) -> Path:
    out = tmp_path_factory.mktemp("usd") / "bundle"
    assert main(["compile", str(small_scene), "-o", str(out)]) == 0
    return out


@pytest.mark.parametrize("suffix", [".usda", ".usdc", ".usdz"])
def test_export_passes_usd_validation(compiled, tmp_path, suffix):
    out = tmp_path / f"scene{suffix}"
    assert main(["export-usd", str(compiled), "-o", str(out), "--check"]) == 0
    assert usd_validation_errors(out) == []
    if suffix == ".usdz":
        names = zipfile.ZipFile(out).namelist()
        assert names[0].endswith(".usdc") and any(n.endswith("terrain_albedo.png") for n in names)


def _terrain_points(stage):
    from pxr import UsdGeom

    pts = []
    for prim in stage.Traverse():
        if prim.GetName().startswith("tile_"):
            pts.append(np.array(UsdGeom.Mesh(prim).GetPointsAttr().Get()))
    return np.concatenate(pts)


def test_heights_round_trip_and_frame(compiled, tmp_path):
    from pxr import Usd, UsdGeom

    bundle = read_bundle(compiled)
    out = tmp_path / "s.usdc"
    export_usd(bundle, out)
    stage = Usd.Stage.Open(str(out))
    assert UsdGeom.GetStageUpAxis(stage) == "Y" and UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetDefaultPrim().GetPath() == "/World"
    pts = _terrain_points(stage)
    t = bundle.terrain
    r = t.heightmap_resolution
    # x_rh = -x_unity: map each point back to its heightmap sample.
    cols = np.rint((-pts[:, 0] - t.position_m[0]) / t.size_m[0] * (r - 1)).astype(int)
    rows = np.rint((pts[:, 2] - t.position_m[2]) / t.size_m[2] * (r - 1)).astype(int)
    assert cols.min() == 0 and cols.max() == r - 1 and rows.min() == 0 and rows.max() == r - 1
    np.testing.assert_allclose(pts[:, 1], t.heights_m()[rows, cols], atol=1e-3, rtol=1e-6)


def test_terrain_faces_point_up_and_prefab_pose(tmp_path):
    from pxr import Gf, Usd, UsdGeom

    b = example_bundle(n_trees=3, n_prefabs=0, with_details=False, with_water=False)
    yaw = math.radians(30)
    b.prefabs = [Prefab("p", "house", "building", (10.0, 5.0, -20.0), tuple(yaw_to_unity_quat(yaw)), (2.0, 1.0, 1.0), [], "1")]
    write_bundle(b, tmp_path / "b")
    bundle = read_bundle(tmp_path / "b")
    for axis, up in (("y", np.array([0, 1, 0])), ("z", np.array([0, 0, 1]))):
        out = tmp_path / f"s_{axis}.usda"
        export_usd(bundle, out, UsdOptions(up_axis=axis))
        stage = Usd.Stage.Open(str(out))
        mesh = UsdGeom.Mesh(stage.GetPrimAtPath("/World/Terrain/tile_0_0"))
        pts = np.array(mesh.GetPointsAttr().Get())
        idx = np.array(mesh.GetFaceVertexIndicesAttr().Get()).reshape(-1, 4)
        world = UsdGeom.Xformable(mesh.GetPrim()).ComputeLocalToWorldTransform(Usd.TimeCode.Default())
        m = np.array(world).T[:3, :3]
        a, bb, c = pts[idx[:, 0]], pts[idx[:, 1]], pts[idx[:, 2]]
        normals = np.cross(bb - a, c - a) @ m.T  # right-handed, counter-clockwise front faces
        assert (normals @ up > 0).all(), axis  # a heightfield's every face looks up
    # A known point: the house's local +x corner in Unity (4, 0, 0) rotated by the yaw
    # and scaled, then moved: Unity world = position + R(yaw) * (8, 0, 0).
    stage = Usd.Stage.Open(str(tmp_path / "s_y.usda"))
    prim = stage.GetPrimAtPath("/World/Prefabs/p")
    xf = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode.Default())
    local_gltf = Gf.Vec3d(-4.0, 0.0, 0.0)  # glTF stores the Unity point (4, 0, 0) mirrored
    got = np.array(xf.Transform(local_gltf))
    unity = np.array([10.0, 5.0, -20.0]) + np.array([math.cos(yaw), 0.0, -math.sin(yaw)]) * 8.0
    np.testing.assert_allclose(got, unity * [-1, 1, 1], atol=1e-5)
    assert prim.IsInstanceable()


def test_trees_are_point_instanced(compiled, tmp_path):
    from pxr import Usd, UsdGeom

    bundle = read_bundle(compiled)
    out = tmp_path / "s.usdc"
    export_usd(bundle, out, UsdOptions(tree_cell_m=50.0))
    stage = Usd.Stage.Open(str(out))
    instancers = [UsdGeom.PointInstancer(p) for p in stage.Traverse() if p.IsA(UsdGeom.PointInstancer)]
    assert len(instancers) > 1  # split into cells
    assert sum(len(i.GetPositionsAttr().Get()) for i in instancers) == len(bundle.trees)
    assert all(len(i.GetOrientationsAttr().Get()) == len(i.GetPositionsAttr().Get()) for i in instancers)


def test_invalid_bundle_is_refused_and_nothing_written(compiled, tmp_path, capsys):
    import shutil

    bad = tmp_path / "bad"
    shutil.copytree(compiled, bad)
    (bad / "stray.txt").write_text("x")
    assert main(["export-usd", str(bad), "-o", str(tmp_path / "out.usdc")]) == 1
    assert "S2S-E016" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad"]


@pytest.mark.parametrize("suffix", [".usdc", ".usdz"])
def test_blender_imports_the_export(compiled, tmp_path, suffix):
    assert BLENDER_PY.is_file(), f"Blender's Python missing at {BLENDER_PY}: `make test` creates it (bpy==4.5.3)"
    bundle = read_bundle(compiled)
    out = tmp_path / f"scene{suffix}"
    counts = export_usd(bundle, out)
    proc = subprocess.run([str(BLENDER_PY), str(Path(__file__).with_name("blender_check.py")), str(out), str(tmp_path / "preview.png")],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    line = next((l for l in proc.stdout.splitlines() if l.startswith("S2S_RESULT ")), None)
    assert line, proc.stdout[-3000:] + proc.stderr[-3000:]
    r = json.loads(line[len("S2S_RESULT "):])
    assert r["terrain_tiles"] == counts["terrain_tiles"]
    assert r["meshes"] >= counts["terrain_tiles"] + counts["water"]
    assert r["depsgraph_instances"] >= counts["prefabs"] + counts["trees"]
    t = bundle.terrain
    # Blender is Z-up: (x, y, z)_blender = (x_rh, -z_rh, y_rh), and x_rh = -x_unity.
    np.testing.assert_allclose(r["terrain_min"][:2], [-(t.position_m[0] + t.size_m[0]), -(t.position_m[2] + t.size_m[2])], atol=0.05)
    np.testing.assert_allclose(r["terrain_max"][:2], [-t.position_m[0], -t.position_m[2]], atol=0.05)
    assert "TerrainBaked" in r["textured_materials"]
    assert r["render_std"] > 0.02  # not a blank picture


def test_terrain_tiles_carry_the_whole_grids_normals(compiled, tmp_path):
    """Tiles (7 quads: not a divisor of the grid) get the normals of the whole grid,
    central differences across tile edges included, mirrored into the right-handed frame."""
    from pxr import Usd, UsdGeom

    from sketch2scene.geometry.heightgrid import heightfield_normals

    bundle = read_bundle(compiled)
    out = tmp_path / "s.usdc"
    export_usd(bundle, out, UsdOptions(tile_quads=7))
    t = bundle.terrain
    r = t.heightmap_resolution
    want = heightfield_normals(t.heights_m(), t.size_m[0] / (r - 1), t.size_m[2] / (r - 1)) * [-1, 1, 1]
    stage = Usd.Stage.Open(str(out))
    seen = 0
    for prim in stage.Traverse():
        if prim.GetName().startswith("tile_"):
            mesh = UsdGeom.Mesh(prim)
            pts = np.array(mesh.GetPointsAttr().Get())
            cols = np.rint((-pts[:, 0] - t.position_m[0]) / t.size_m[0] * (r - 1)).astype(int)
            rows = np.rint((pts[:, 2] - t.position_m[2]) / t.size_m[2] * (r - 1)).astype(int)
            np.testing.assert_array_equal(np.array(mesh.GetNormalsAttr().Get()), want[rows, cols].astype(np.float32))
            lo, hi = np.array(mesh.GetExtentAttr().Get())
            np.testing.assert_array_equal(lo, pts.min(axis=0))
            np.testing.assert_array_equal(hi, pts.max(axis=0))
            seen += len(pts)
    assert seen >= r * r


def shifted_example(**kw):
    """The example bundle moved off the origin (asymmetric in x and z, raised), so that
    a mirrored or unrotated axis shows in the bounds."""
    from dataclasses import replace

    b = example_bundle(**kw)
    d = np.array([37.0, 4.5, -61.0])
    t = b.terrain
    b.terrain = replace(t, position_m=tuple(np.add(t.position_m, d)))
    b.water = [replace(w, level_m=w.level_m + d[1], outline_m=[(x + d[0], z + d[2]) for x, z in w.outline_m]) for w in b.water]
    b.prefabs = [replace(p, position_m=tuple(np.add(p.position_m, d)), footprint_m=[(x + d[0], z + d[2]) for x, z in p.footprint_m])
                 for p in b.prefabs]
    b.trees = [replace(tr, position_m=tuple(np.add(tr.position_m, d))) for tr in b.trees]
    # Asymmetric assets, so that a rotation with the wrong sense or axis shows in the
    # bounds: a branch off the tree's trunk, and a tilted, turned, unevenly scaled shed.
    from sketch2scene.assets.gltf import box_part, glb_bytes
    from sketch2scene.bundle.model import Asset

    b.blobs["assets/tree.glb"] = glb_bytes([box_part((-0.3, 0, -0.3), (0.3, 2, 0.3), (0.4, 0.25, 0.1), name="trunk"),
                                            box_part((-1.5, 2, -1.5), (1.5, 6, 1.5), (0.2, 0.5, 0.2), name="crown"),
                                            box_part((0.3, 3, 0.1), (2.5, 3.4, 0.6), (0.4, 0.25, 0.1), name="branch")], name="tree")
    b.blobs["assets/shed.glb"] = glb_bytes([box_part((1, 0, 0), (5, 2, 1.5), (0.7, 0.6, 0.5), name="walls"),
                                            box_part((1, 2, 0), (3, 3, 1.5), (0.5, 0.2, 0.1), name="roof")], name="shed")
    b.assets.append(Asset("shed", "assets/shed.glb", "building", (1, 0, 0), (5, 3, 1.5)))
    if b.prefabs:
        from scipy.spatial.transform import Rotation

        q = Rotation.from_euler("YXZ", [50, 12, -7], degrees=True).as_quat()
        p0 = b.prefabs[0]
        b.prefabs.append(replace(p0, id="shed_0", asset="shed", rotation_xyzw=tuple(q), scale=(1.3, 0.9, 0.7),
                                 position_m=(p0.position_m[0] + 12.0, p0.position_m[1], p0.position_m[2] - 6.0)))
    return b


@pytest.mark.parametrize("suffix,up", [(".usdc", "y"), (".usdz", "z")])
def test_blender_puts_everything_where_the_bundle_does(tmp_path, suffix, up):
    """Blender's import, in world space: terrain bounds, water flat at its level facing
    up, and every part of every prefab and tree at its pose (bounds), for both up axes."""
    from tests.export.world_oracle import blender_world, world_problems

    write_bundle(shifted_example(resolution=33), tmp_path / "b")
    bundle = read_bundle(tmp_path / "b")
    out = tmp_path / f"scene{suffix}"
    export_usd(bundle, out, UsdOptions(up_axis=up))
    assert world_problems(bundle, blender_world(out, tmp_path)) == []


def test_blender_world_on_a_compiled_bundle_usd_and_gltf(compiled, tmp_path):
    """The world-space check on a compiled scene (its procedural assets, water from the
    labels), through USD (Z up) and the glTF scene (which shares this module's compiled
    bundle). USD stores point-instancer orientations as half floats (quath, the
    schema's type): a turned tree's points move by up to ~1.5e-3 of their distance from
    its pivot, allowed for here."""
    from sketch2scene.export.gltf_scene import export_gltf
    from tests.export.world_oracle import blender_world, world_problems

    bundle = read_bundle(compiled)
    assert bundle.trees and bundle.prefabs and bundle.water
    tree_assets = {tp.asset for tp in bundle.tree_prototypes}
    extent = max(max(np.subtract(a.bounds_max_m, a.bounds_min_m)) for a in bundle.assets if a.id in tree_assets)
    scale = max([tr.height_scale for tr in bundle.trees] + [tr.width_scale for tr in bundle.trees])
    export_usd(bundle, tmp_path / "s.usdc", UsdOptions(up_axis="z"))
    assert world_problems(bundle, blender_world(tmp_path / "s.usdc", tmp_path), parts_tol_m=2e-3 + 1.5e-3 * extent * scale) == []
    export_gltf(bundle, tmp_path / "s.glb")
    assert world_problems(bundle, blender_world(tmp_path / "s.glb", tmp_path), parts_are_meshes=True) == []


def test_every_prim_is_typed(tmp_path):
    from pxr import Usd

    b = example_bundle(resolution=33)
    out = tmp_path / "s.usda"
    export_usd(b, out)
    stage = Usd.Stage.Open(str(out))
    assert [str(p.GetPath()) for p in stage.TraverseAll() if not p.GetTypeName()] == []
