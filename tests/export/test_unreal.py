"""export-unreal, checked with independent readers (OpenCV, Pillow, scipy) against the
bundle: the Landscape heightmap's size, bit depth and Z scale, the weight maps, and the
actors' transforms."""
from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest
from PIL import Image
from scipy.interpolate import RegularGridInterpolator
from scipy.spatial.transform import Rotation

from sketch2scene.bundle.model import Prefab
from sketch2scene.cli import main
from sketch2scene.examples import example_bundle
from sketch2scene.export.unreal import LANDSCAPE_SIZES, export_unreal


def _bundle_surface(t):
    """The bundle's terrain as a bilinear surface y(z, x) in meters (scipy)."""
    r = t.heightmap_resolution
    zs = t.position_m[2] + np.arange(r) / (r - 1) * t.size_m[2]
    xs = t.position_m[0] + np.arange(r) / (r - 1) * t.size_m[0]
    return RegularGridInterpolator((zs, xs), t.position_m[1] + t.heights / 65535.0 * t.size_m[1])


def _check_heights(t, out: Path, n: int) -> None:
    doc = json.loads((out / "landscape.json").read_text())
    assert doc["heightmap"]["size"] == n
    img = Image.open(out / "heightmap.png")
    assert img.size == (n, n) and img.mode in ("I;16", "I;16B")
    v = cv2.imread(str(out / "heightmap.png"), cv2.IMREAD_UNCHANGED)
    assert v.dtype == np.uint16 and v.shape == (n, n)
    raw = np.frombuffer((out / "heightmap.r16").read_bytes(), "<u2").reshape(n, n)
    np.testing.assert_array_equal(raw, v)
    (lx, ly, lz), (sx, sy, sz) = doc["transform"]["location_cm"], doc["transform"]["scale"]
    # The documented placement of every sample (Unreal's rules: X = location + i * scale,
    # Z = location.z + (v - 32768) * scale.z / 128), taken back to Unity meters:
    # (X, Y, Z) cm = 100 * (-x, z, y).
    i = np.arange(n)
    x_m = -(lx + i * sx) / 100.0
    z_m = (ly + i * sy) / 100.0
    y_m = (lz + (v.astype(np.float64) - 32768.0) * sz / 128.0) / 100.0
    zz, xx = np.meshgrid(z_m, x_m, indexing="ij")
    want = _bundle_surface(t)(np.stack([np.clip(zz, *sorted([z_m[0], z_m[-1]])), np.clip(xx, min(x_m), max(x_m))], axis=-1))
    step = t.size_m[1] / 65535.0
    err = np.abs(y_m - want)
    assert err.max() <= step, (err.max(), step)
    # The extent is the bundle's.
    np.testing.assert_allclose([x_m.min(), x_m.max(), z_m.min(), z_m.max()],
                               [t.position_m[0], t.position_m[0] + t.size_m[0], t.position_m[2], t.position_m[2] + t.size_m[2]], atol=1e-6)


def test_2049_bundle_gives_a_2017_landscape_within_one_step(tmp_path):
    b = example_bundle(resolution=2049, n_layers=2, n_prefabs=1, n_trees=3, with_details=False, seed=5,
                       size_m=(1500.0, 180.0, 1100.0))
    export_unreal(b, tmp_path / "ue")
    doc = json.loads((tmp_path / "ue" / "landscape.json").read_text())
    assert doc["layout"] == {"quads_per_section": 63, "sections_per_component": "2x2", "component_size_quads": 126,
                             "components": [16, 16]}
    _check_heights(b.terrain, tmp_path / "ue", 2017)


@pytest.mark.parametrize("size", [505, 1009])
def test_layout_and_heights_at_other_sizes(tmp_path, size):
    b = example_bundle(resolution=65, n_layers=3, seed=2)
    assert main(["example", "-o", str(tmp_path / "b"), "--resolution", "65", "--layers", "3", "--seed", "2"]) == 0
    assert main(["export-unreal", str(tmp_path / "b"), "-o", str(tmp_path / "ue"), "--size", str(size)]) == 0
    doc = json.loads((tmp_path / "ue" / "landscape.json").read_text())
    lay = doc["layout"]
    assert lay["components"][0] * lay["component_size_quads"] + 1 == size
    assert lay["component_size_quads"] == 2 * lay["quads_per_section"] and lay["quads_per_section"] in (63, 127)
    _check_heights(b.terrain, tmp_path / "ue", size)


def test_weight_maps_follow_the_splat_and_sum_to_255(tmp_path):
    b = example_bundle(resolution=65, n_layers=5, seed=1)
    doc = export_unreal(b, tmp_path / "ue")
    n = doc["heightmap"]["size"]
    t = b.terrain
    maps = []
    for k, w in enumerate(doc["weightmaps"]):
        assert w["layer"] == t.layers[k].name
        img = Image.open(tmp_path / "ue" / w["path"])
        assert img.mode == "L" and img.size == (n, n)
        maps.append(np.asarray(img, dtype=np.int64))
    assert (np.sum(maps, axis=0) == 255).all()
    # The splat at the vertices' positions, texel centers at (k + 0.5) / A (scipy), and
    # Unreal's columns running west: column i is x = east edge - i / (n - 1) * size.x.
    a = t.alphamap_resolution
    c = (np.arange(a) + 0.5) / a
    u = np.arange(n) / (n - 1)
    uz, ux = np.meshgrid(np.clip(u, c[0], c[-1]), np.clip(1.0 - u, c[0], c[-1]), indexing="ij")
    for k in range(len(t.layers)):
        want = RegularGridInterpolator((c, c), t.splat[:, :, k].astype(np.float64))(np.stack([uz, ux], axis=-1))
        assert np.abs(maps[k] - want).max() <= 1.0 + 1e-9


def test_prefab_and_tree_transforms_put_asset_points_where_unity_does(tmp_path):
    """Unreal's actor transform (location + rotation(quat) * (scale * mesh point)) of the
    asset's points as Unreal's glTF importer reads them (UE (X, Y, Z) = 100 * glTF
    (x, z, y)) lands where the Unity pose puts them, mapped (X, Y, Z) = 100 * (-x, z, y)."""
    import io

    import trimesh

    b = example_bundle(resolution=33, n_trees=4, n_prefabs=0, with_details=False, with_water=False, seed=3)
    yaw = math.radians(37.0)
    b.prefabs = [Prefab("p", "house", "building", (12.0, 4.0, -9.0), (0.1, math.sin(yaw / 2), 0.05,
                 math.cos(yaw / 2)), (1.5, 0.8, 2.0), [], "0")]
    q = np.array(b.prefabs[0].rotation_xyzw)
    b.prefabs[0].rotation_xyzw = tuple(q / np.linalg.norm(q))
    export_unreal(b, tmp_path / "ue")
    pl = json.loads((tmp_path / "ue" / "placements.json").read_text())
    glb = {a.id: trimesh.load(io.BytesIO(b.blobs[a.path]), file_type="glb", force="mesh").vertices for a in b.assets}

    def to_ue(p_unity):
        p = np.asarray(p_unity, float)
        return 100.0 * np.stack([-p[..., 0], p[..., 2], p[..., 1]], axis=-1)

    poses = [(b.prefabs[0].asset, b.prefabs[0].position_m, Rotation.from_quat(b.prefabs[0].rotation_xyzw), np.array(b.prefabs[0].scale),
              pl["prefabs"][0])]
    asset_of = {p.id: p.asset for p in b.tree_prototypes}
    for tr, entry in zip(b.trees, pl["trees"]):
        poses.append((asset_of[tr.prototype], tr.position_m, Rotation.from_rotvec([0, tr.rotation_rad, 0]),
                      np.array([tr.width_scale, tr.height_scale, tr.width_scale]), entry))
    assert len(pl["trees"]) == len(b.trees)
    for asset, pos, rot, scale, entry in poses:
        pts_gltf = glb[asset]
        unity_local = pts_gltf * [-1, 1, 1]
        want = to_ue(rot.apply(unity_local * scale) + pos)
        imported = 100.0 * pts_gltf[:, [0, 2, 1]]
        got = np.array(entry["location_cm"]) + Rotation.from_quat(entry["rotation_quat_xyzw"]).apply(imported * entry["scale"])
        np.testing.assert_allclose(got, want, atol=0.05)


def test_water_bounds_and_refusals(tmp_path, capsys):
    b = example_bundle(resolution=33, seed=0)
    export_unreal(b, tmp_path / "ue")
    w = json.loads((tmp_path / "ue" / "placements.json").read_text())["water"][0]
    o = np.array(b.water[0].outline_m)
    np.testing.assert_allclose(w["bounds_min_cm"][:2], [-100 * o[:, 0].max(), 100 * o[:, 1].min()], atol=0.01)
    assert w["level_cm"] == pytest.approx(100 * b.water[0].level_m)
    # The surface .glb, as Unreal's glTF importer reads it (UE = 100 * glTF (x, z, y)),
    # spans the outline's bounds flat at the level.
    import trimesh

    mesh = trimesh.load(tmp_path / "ue" / w["file"], force="mesh")
    ue = 100.0 * mesh.vertices[:, [0, 2, 1]]
    np.testing.assert_allclose(ue.min(axis=0), w["bounds_min_cm"], atol=0.01)
    np.testing.assert_allclose(ue.max(axis=0), w["bounds_max_cm"], atol=0.01)
    assert np.ptp(ue[:, 2]) < 1e-6
    from tests.assets.test_gltf import run_validator

    assert run_validator([tmp_path / "ue" / w["file"]])[str(tmp_path / "ue" / w["file"])]["errors"] == 0
    # A second export replaces the first; a folder that is not an export is kept.
    export_unreal(b, tmp_path / "ue")
    other = tmp_path / "mine"
    other.mkdir()
    (other / "notes.txt").write_text("keep")
    assert main(["example", "-o", str(tmp_path / "b"), "--resolution", "33"]) == 0
    assert main(["export-unreal", str(tmp_path / "b"), "-o", str(other)]) == 1
    assert "S2S-E140" in capsys.readouterr().err and (other / "notes.txt").read_text() == "keep"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b", "mine", "ue"]
    assert main(["export-unreal", str(tmp_path / "b"), "-o", str(tmp_path / "x"), "--size", "1000"]) == 2
    assert "505, 1009, 2017, 4033, 8129" in capsys.readouterr().err


def test_heightmap_resolution_error_names_unity_and_export_unreal(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["compile", str(tmp_path), "-o", str(tmp_path / "b"), "--heightmap-resolution", "1009"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "2^n+1" in err and "Unity" in err and "export-unreal" in err and "1009" in err


def test_sizes_table():
    for n, (qps, sections, comps) in LANDSCAPE_SIZES.items():
        assert comps * qps * sections + 1 == n and sections == 2


def test_spawn_script_compiles_and_drives_the_editor_api(tmp_path, monkeypatch):
    """spawn_actors.py against a recording stand-in for the `unreal` module: it
    imports each asset once and spawns one actor per mesh part of each prefab and tree,
    plus one plane per water body, at the placements' transforms."""
    import runpy
    import sys
    import types

    b = example_bundle(resolution=33, seed=0)
    export_unreal(b, tmp_path / "ue")
    pl = json.loads((tmp_path / "ue" / "placements.json").read_text())
    spawned, imports = [], []

    class Obj:
        def __init__(self, *a, **k):
            self.args, self.kw = a, k

    class StaticMesh(Obj):
        pass

    class Actor:
        def __init__(self, mesh, loc):
            self.mesh, self.loc, self.tags = mesh, loc, []

        def set_actor_rotation(self, rot, teleport):
            self.rot = rot

        def set_actor_scale3d(self, s):
            self.scale = s

        def set_actor_label(self, label):
            self.label = label

        def set_folder_path(self, f):
            self.folder = f

    class Subsystem:
        def get_all_level_actors(self):
            return []

        def spawn_actor_from_object(self, mesh, loc):
            spawned.append(Actor(mesh, loc))
            return spawned[-1]

    class Task:
        imported_object_paths = ()

    class Tools:
        def import_asset_tasks(self, tasks):
            for t in tasks:
                imports.append(t.filename)
                t.imported_object_paths = [t.filename + ":0", t.filename + ":1"]

    fake = types.ModuleType("unreal")
    fake.AssetImportTask = Task
    fake.StaticMesh = StaticMesh
    fake.EditorActorSubsystem = Subsystem
    fake.AssetToolsHelpers = types.SimpleNamespace(get_asset_tools=lambda: Tools())
    fake.get_editor_subsystem = lambda cls: cls()
    fake.load_asset = lambda path: StaticMesh(path)
    fake.Vector = lambda *a: tuple(a)
    fake.Quat = lambda *q: types.SimpleNamespace(rotator=lambda: tuple(q))
    fake.log = fake.log_warning = lambda msg: None
    monkeypatch.setitem(sys.modules, "unreal", fake)
    runpy.run_path(str(tmp_path / "ue" / "spawn_actors.py"), run_name="__main__")
    assert sorted(imports) == sorted(str(tmp_path / "ue" / a["file"]) for a in pl["assets"] + pl["water"])
    assert len(spawned) == 2 * (len(pl["prefabs"]) + len(pl["trees"]) + len(pl["water"]))
    first = spawned[0]
    assert first.loc == tuple(pl["prefabs"][0]["location_cm"]) and first.rot == tuple(pl["prefabs"][0]["rotation_quat_xyzw"])
    assert first.folder == "Sketch2Scene/Prefabs" and spawned[-1].folder == "Sketch2Scene/Water"


def test_each_landscape_size_is_its_components_sections_and_quads():
    """Unreal's layout: size = components x sections x quads per section + 1 vertices a side."""
    for n, (qps, sections, comps) in LANDSCAPE_SIZES.items():
        assert comps * sections * qps + 1 == n, n
