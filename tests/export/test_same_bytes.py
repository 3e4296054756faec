"""The exporters on a fixed bundle give the bytes recorded for them: a change meant
to be structural keeps them; one meant to change an export updates them
deliberately (the assertion prints the new ones)."""
import hashlib

from sketch2scene.examples import example_bundle
from sketch2scene.export.gltf_scene import export_gltf
from sketch2scene.export.godot import export_terrain3d
from sketch2scene.export.previews import previews
from sketch2scene.export.unreal import export_unreal
from sketch2scene.export.usd import export_usd

# sha256[:16] of every file each exporter writes for example_bundle(resolution=33, seed=6).
RECORDED = {
    "s.glb": "bb9a0fa94362f973", "s.usda": "e765e8243275184f",
    "s_textures/layer0_grass_albedo.png": "1f775d2dca5f8131", "s_textures/layer0_grass_mask.png": "39ddbf935aee5f19",
    "s_textures/layer0_grass_normal.png": "41d004d4f1073175", "s_textures/layer1_rock_albedo.png": "59600a5f3926cf6d",
    "s_textures/layer1_rock_mask.png": "9d0a2be86ff61678", "s_textures/layer1_rock_normal.png": "ff22d42b6392bc8d",
    "s_textures/layer2_sand_albedo.png": "0babbea23df7c94c", "s_textures/layer2_sand_mask.png": "626f44cce58936d0",
    "s_textures/layer2_sand_normal.png": "4df8000bf4e66de5", "s_textures/layer3_snow_albedo.png": "28aa8a4474a43b08",
    "s_textures/layer3_snow_mask.png": "92884f172ccb9103", "s_textures/layer3_snow_normal.png": "09af13f779225c1c",
    "s_textures/terrain_albedo.png": "f3b0d1df05b932cf", "t3d/color.png": "518fe11dd7c56262",
    "t3d/control.exr": "b3703e6a484ebb0a", "t3d/height.exr": "60ecb3955ae8249e",
    "s_textures/.sketch2scene-files": "79b28495712641f1", "t3d/.sketch2scene-files": "480d202e3f005926",
    "ue/.sketch2scene-files": "8c6bf0b2ce045540",
    "t3d/height.png": "c90f4daec98ae9b5", "t3d/splat_0.png": "f5113f0d7e6cf767",
    "t3d/terrain3d.json": "83084d5504e048f7", "ue/README.md": "0020e970935b44c9",
    "ue/assets/house.glb": "c2d76c79904f7fd6", "ue/assets/tree.glb": "0032ad1912506863",
    "ue/heightmap.png": "bfb099b69ca8da53", "ue/heightmap.r16": "f90d2ae30197fc97",
    "ue/landscape.json": "3fdb9289a63a66f1", "ue/placements.json": "c48c409bec26b2fa",
    "ue/spawn_actors.py": "1a7875556eba37eb", "ue/water/water_0.glb": "1f30801ba15d73d2",
    "ue/weightmaps/layer0_grass.png": "83147b341bcb4e34", "ue/weightmaps/layer1_rock.png": "a793f00c932af325",
    "ue/weightmaps/layer2_sand.png": "404e0ddecc15605a", "ue/weightmaps/layer3_snow.png": "1616bce04ec12728",
    "previews/heightmap.png": "c569faad95a9e3d7", "previews/splat.png": "4b831f1482708f72",
    "previews/placements.png": "7cb3297328b43af4", "previews/contact-sheet.png": "7e35df9d704b1af5",
}


def test_exports_of_a_fixed_bundle_keep_their_bytes(tmp_path):
    b = example_bundle(resolution=33, seed=6)
    export_usd(b, tmp_path / "s.usda")
    export_gltf(b, tmp_path / "s.glb")
    export_terrain3d(b, tmp_path / "t3d")
    export_unreal(b, tmp_path / "ue")
    got = {p.relative_to(tmp_path).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()[:16]
           for p in sorted(tmp_path.rglob("*")) if p.is_file()}
    got.update({k: hashlib.sha256(v).hexdigest()[:16] for k, v in previews(b).items()})
    assert got == RECORDED, got
