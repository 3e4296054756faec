"""export-gltf: the Khronos glTF-Validator, Blender's glTF importer in world space,
the GPU instances and the terrain texture read back with pygltflib; the Terrain3D
maps read with OpenEXR / OpenCV against the bundle."""
from __future__ import annotations

import io
import json

import cv2
import numpy as np
import pygltflib
import pytest
from PIL import Image
from scipy.interpolate import RegularGridInterpolator

from sketch2scene.bundle.reader import read_bundle
from sketch2scene.bundle.writer import write_bundle
from sketch2scene.cli import main
from sketch2scene.examples import example_bundle
from sketch2scene.defaults import GltfSceneOptions
from sketch2scene.export.gltf_scene import export_gltf
from tests.assets.test_gltf import run_validator
from tests.export.test_usd import shifted_example
from tests.export.world_oracle import blender_world, world_problems


@pytest.fixture(scope="module")
def shifted(tmp_path_factory):
    root = tmp_path_factory.mktemp("gltf") / "b"
    write_bundle(shifted_example(resolution=33), root)
    return root


def _accessor(gltf, blob, i):
    acc = gltf.accessors[i]
    view = gltf.bufferViews[acc.bufferView]
    n = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[acc.type]
    dtype = {5126: np.float32, 5123: np.uint16, 5125: np.uint32}[acc.componentType]
    return np.frombuffer(blob, dtype, acc.count * n, (view.byteOffset or 0) + (acc.byteOffset or 0)).reshape(acc.count, n)


def test_validator_and_blender_world_bounds(shifted, tmp_path):
    """0 errors and 0 warnings from the Khronos validator (tiles of 7 quads: several
    tiles, an edge that is not a multiple); Blender imports terrain, water, prefabs and
    every instanced tree where the bundle puts them."""
    bundle = read_bundle(shifted)
    out = tmp_path / "scene.glb"
    assert main(["export-gltf", str(shifted), "-o", str(out), "--tile-quads", "7"]) == 0
    report = run_validator([out])[str(out)]
    assert report["errors"] == 0 and report["warnings"] == 0, report
    assert world_problems(bundle, blender_world(out, tmp_path), parts_are_meshes=True) == []


def test_instances_texture_and_frame_read_back(shifted, tmp_path):
    bundle = read_bundle(shifted)
    out = tmp_path / "scene.glb"
    counts = export_gltf(bundle, out, GltfSceneOptions(tile_quads=16))
    gltf = pygltflib.GLTF2.load(str(out))
    blob = gltf.binary_blob()
    assert gltf.extensionsUsed == ["EXT_mesh_gpu_instancing"] and not gltf.extensionsRequired
    inst = [n for n in gltf.nodes if n.extensions and "EXT_mesh_gpu_instancing" in n.extensions]
    from sketch2scene.assets.gltf_read import read_glb

    tree_asset = next(a for a in bundle.assets if a.id == bundle.tree_prototypes[0].asset)
    assert len(inst) == len(read_glb(bundle.blobs[tree_asset.path]).primitives)
    attrs = inst[0].extensions["EXT_mesh_gpu_instancing"]["attributes"]
    pos = _accessor(gltf, blob, attrs["TRANSLATION"])
    want = np.array([tr.position_m for tr in bundle.trees]) * [-1, 1, 1]  # glTF x = -Unity x
    np.testing.assert_allclose(pos, want, atol=1e-4)
    rot = _accessor(gltf, blob, attrs["ROTATION"])
    np.testing.assert_allclose(np.linalg.norm(rot, axis=1), 1.0, atol=1e-6)
    # A Unity yaw of theta about +Y is a yaw of -theta in the mirrored frame.
    yaw = np.array([tr.rotation_rad for tr in bundle.trees])
    np.testing.assert_allclose(np.abs(rot[:, 1]), np.abs(np.sin(yaw / 2)), atol=1e-6)
    assert (np.sign(rot[:, 1] * rot[:, 3]) == -np.sign(np.sin(yaw / 2) * np.cos(yaw / 2))).all()
    # The terrain material's texture is the baked splat, an embedded PNG.
    terrain_mat = next(m for m in gltf.materials if m.name == "TerrainBaked")
    image = gltf.images[gltf.textures[terrain_mat.pbrMetallicRoughness.baseColorTexture.index].source]
    view = gltf.bufferViews[image.bufferView]
    png = Image.open(io.BytesIO(blob[view.byteOffset : view.byteOffset + view.byteLength]))
    assert png.format == "PNG" and png.size[0] >= 64
    tiles = [n for n in gltf.nodes if n.name.startswith("tile_")]
    assert len(tiles) == counts["terrain_tiles"] == 4  # 32 quads in tiles of 16


def test_trees_as_plain_nodes_for_readers_without_gpu_instancing(shifted, tmp_path):
    bundle = read_bundle(shifted)
    out = tmp_path / "scene.glb"
    assert main(["export-gltf", str(shifted), "-o", str(out), "--no-gpu-instancing"]) == 0
    report = run_validator([out])[str(out)]
    assert report["errors"] == 0 and report["warnings"] == 0, report
    gltf = pygltflib.GLTF2.load(str(out))
    assert not gltf.extensionsUsed and not any(n.extensions for n in gltf.nodes)
    trees = next(n for n in gltf.nodes if n.name == "Trees")
    got = np.array([gltf.nodes[k].translation for k in trees.children])
    np.testing.assert_allclose(got, np.array([tr.position_m for tr in bundle.trees]) * [-1, 1, 1], atol=1e-4)
    from sketch2scene.assets.gltf_read import read_glb

    tree_asset = next(a for a in bundle.assets if a.id == bundle.tree_prototypes[0].asset)
    n_parts = len(read_glb(bundle.blobs[tree_asset.path]).primitives)
    assert [len(gltf.nodes[k].children) for k in trees.children] == [n_parts] * len(bundle.trees)


def test_refuses_other_suffixes_and_keeps_old_output(shifted, tmp_path, capsys):
    assert main(["export-gltf", str(shifted), "-o", str(tmp_path / "scene.gltf")]) == 2
    assert main(["export-gltf", str(shifted), "-o", str(tmp_path / "scene.glb"), "--tile-quads", "300"]) == 2
    assert list(tmp_path.iterdir()) == []


def test_terrain3d_maps_match_the_bundle(tmp_path):
    import OpenEXR

    b = example_bundle(resolution=33, n_layers=3, seed=4)
    write_bundle(b, tmp_path / "b")
    assert main(["export-gltf", str(tmp_path / "b"), "-o", str(tmp_path / "s.glb"), "--terrain3d", str(tmp_path / "t3d")]) == 0
    d = tmp_path / "t3d"
    doc = json.loads((d / "terrain3d.json").read_text())
    nx, nz = doc["size_px"]
    s = doc["vertex_spacing_m"]
    with OpenEXR.File(str(d / "height.exr")) as f:
        height = f.channels()["R"].pixels
    with OpenEXR.File(str(d / "control.exr")) as f:
        control = f.channels()["R"].pixels.view(np.uint32)
    assert height.shape == control.shape == (nz, nx) and height.dtype == np.float32
    png = cv2.imread(str(d / "height.png"), cv2.IMREAD_UNCHANGED)
    assert png.dtype == np.uint16 and png.shape == (nz, nx)
    t = b.terrain
    r = t.heightmap_resolution
    surface = RegularGridInterpolator((t.position_m[2] + np.arange(r) / (r - 1) * t.size_m[2],
                                       t.position_m[0] + np.arange(r) / (r - 1) * t.size_m[0]), t.heights_m())
    # Pixel (i, j) at Godot X = origin.x + i * s (x = -X), Z = origin.z + j * s (z = Z).
    ox, _, oz = doc["origin_m"]
    zz, xx = np.meshgrid(oz + np.arange(nz) * s, -(ox + np.arange(nx) * s), indexing="ij")
    zz = np.minimum(zz, t.position_m[2] + t.size_m[2])
    want = surface(np.stack([zz, np.clip(xx, t.position_m[0], t.position_m[0] + t.size_m[0])], -1))
    np.testing.assert_allclose(height, want, atol=t.size_m[1] / 65535 + 1e-4)
    np.testing.assert_allclose(doc["height_m"]["png16_base"] + png / 65535.0 * doc["height_m"]["png16_range"], want,
                               atol=t.size_m[1] / 65535 + 1e-4)
    # Control: Terrain3D's bit fields; the base texture is the strongest splat layer.
    base, over, blend = control >> 27 & 0x1F, control >> 22 & 0x1F, control >> 14 & 0xFF
    assert (control & 0x3FFF == 0).all() and base.max() < 3 and over.max() < 3
    splat = np.asarray(Image.open(d / "splat_0.png"), dtype=np.int64)[..., :3]
    assert (np.take_along_axis(splat, base[..., None].astype(np.int64), -1)[..., 0] == splat.max(axis=-1)).all()
    assert (blend <= 128).all()  # the overlay never outweighs the base


def test_exports_are_deterministic(tmp_path):
    from sketch2scene.export.godot import export_terrain3d
    from sketch2scene.export.unreal import export_unreal

    b = example_bundle(resolution=33, seed=6)
    for k in (0, 1):
        export_gltf(b, tmp_path / f"s{k}.glb")
        export_unreal(b, tmp_path / f"ue{k}")
        export_terrain3d(b, tmp_path / f"t{k}")
    assert (tmp_path / "s0.glb").read_bytes() == (tmp_path / "s1.glb").read_bytes()
    for name in ("ue", "t"):
        files = lambda root: {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}
        assert files(tmp_path / f"{name}0") == files(tmp_path / f"{name}1")
