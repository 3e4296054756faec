"""Sketch bundles of a fixed sketch and seed keep their recorded bytes, by both
routes (direct, iso and top; the image route): a change meant to be structural
keeps them; one meant to change bundles updates them deliberately
(`.venv/bin/python -m tests.sketch.test_same_bytes` rewrites them)."""
import hashlib

import pytest

from sketch2scene.bundle.writer import write_bundle
from sketch2scene.defaults import SketchOptions
from sketch2scene.sketch.build import compile_sketch
from sketch2scene.sketch.files import load_sketch
from sketch2scene.synth.sketches import save_sketch

ROUTES = {"direct-iso": dict(view="iso"), "direct-top": dict(view="top"), "via-image": dict(view="iso", via_image=True)}
# sha256[:16] of every bundle file of save_sketch("river_village", 256, seed=1, rough=True)
# compiled with SketchOptions(seed=2, grid_resolution=257, render_px=384).
RECORDED = {
    "direct-iso": {
        "assets/bridge_c112189b.glb": "c112189b5b706247", "assets/building_220deb63.glb": "220deb63ba81e5e8",
        "assets/building_3a6fb5d1.glb": "3a6fb5d146774635", "assets/building_7674b8f8.glb": "7674b8f88bcff756",
        "assets/building_8ec3d436.glb": "8ec3d43691884acf", "assets/building_b421c73d.glb": "b421c73deeb3ea20",
        "assets/building_ce9ca1b6.glb": "ce9ca1b64a49a0a2", "assets/pebble_b2ce7230.glb": "b2ce7230231e7950",
        "assets/tree_broadleaf_b4af3917.glb": "b4af3917c4cba408", "build-report.json": "f2fad63f0b4d6a6d",
        "details/flowers.png": "eac8b5649a58ee24", "details/grass.png": "7258daff3e05083d",
        "details/pebbles.png": "47d7ef7154994380", "manifest.json": "7c39c43f25405773",
        "placements.json": "258b8b116a545af4", "previews/contact-sheet.png": "e47dce4522d48749",
        "previews/heightmap.png": "da4062528335dec8", "previews/layout-fidelity.png": "558cc19bafffddc2",
        "previews/placements.png": "8e496a52aebcd402", "previews/render.png": "80cb7db94c157c3f",
        "previews/splat.png": "f846c81e8bede7f6", "terrain/heightmap.r16": "24571428250b1433",
        "terrain/splat_0.png": "a9406544e375b05e", "terrain/splat_1.png": "b5078bb6c591a28b",
        "textures/0_grass_albedo.png": "1f775d2dca5f8131", "textures/0_grass_normal.png": "41d004d4f1073175",
        "textures/1_rock_albedo.png": "59600a5f3926cf6d", "textures/1_rock_normal.png": "ff22d42b6392bc8d",
        "textures/2_sand_albedo.png": "0babbea23df7c94c", "textures/2_sand_normal.png": "4df8000bf4e66de5",
        "textures/3_road_albedo.png": "9fbceb4e2abdd2d5", "textures/3_road_normal.png": "f94b17f79725d98d",
        "textures/4_riverbed_albedo.png": "636b254b737d416d", "textures/4_riverbed_normal.png": "ebf126af9868b279",
        "textures/detail_flowers.png": "c636fa38fc530eb1", "textures/detail_grass.png": "3653d823557f810e",
    },
    "direct-top": {
        "assets/bridge_3a30e457.glb": "3a30e45710579cd3", "assets/building_643800cf.glb": "643800cfda43fb50",
        "assets/building_6c17add1.glb": "6c17add1e54eadd1", "assets/building_b5143021.glb": "b514302111d57980",
        "assets/building_cc6bc234.glb": "cc6bc2344bb589cc", "assets/building_dc6b505c.glb": "dc6b505ce87e617d",
        "assets/building_f29dff55.glb": "f29dff55192c4406", "assets/pebble_b2ce7230.glb": "b2ce7230231e7950",
        "assets/tree_broadleaf_b4af3917.glb": "b4af3917c4cba408", "build-report.json": "8c8a6da6b1b1a46d",
        "details/flowers.png": "ebc33b3fcf36f576", "details/grass.png": "0157839abb5aa3af",
        "details/pebbles.png": "973dd856dff4b930", "manifest.json": "27a6a9c699470997",
        "placements.json": "d9df6b547edddc0b", "previews/contact-sheet.png": "93d984d454f48a67",
        "previews/heightmap.png": "d808cc81dc98393c", "previews/layout-fidelity.png": "925f3aefbec67564",
        "previews/placements.png": "98aa816ec1be582a", "previews/render.png": "8caefeae90e1d73e",
        "previews/splat.png": "e50468ad0680d66f", "terrain/heightmap.r16": "80a0eb485ccceb77",
        "terrain/splat_0.png": "1d932082f2b13966", "terrain/splat_1.png": "677faabdd97d55ab",
        "textures/0_grass_albedo.png": "1f775d2dca5f8131", "textures/0_grass_normal.png": "41d004d4f1073175",
        "textures/1_rock_albedo.png": "59600a5f3926cf6d", "textures/1_rock_normal.png": "ff22d42b6392bc8d",
        "textures/2_sand_albedo.png": "0babbea23df7c94c", "textures/2_sand_normal.png": "4df8000bf4e66de5",
        "textures/3_road_albedo.png": "9fbceb4e2abdd2d5", "textures/3_road_normal.png": "f94b17f79725d98d",
        "textures/4_riverbed_albedo.png": "636b254b737d416d", "textures/4_riverbed_normal.png": "ebf126af9868b279",
        "textures/detail_flowers.png": "c636fa38fc530eb1", "textures/detail_grass.png": "3653d823557f810e",
    },
    "via-image": {
        "assets/bridge_acaade1b.glb": "acaade1bfd285fe8", "assets/building_2c6b9820.glb": "2c6b9820e3cc6faa",
        "assets/building_2f4dd592.glb": "2f4dd592b6ae88f2", "assets/building_6c757ec8.glb": "6c757ec82ff26ec5",
        "assets/building_920662ad.glb": "920662adc443460d", "assets/building_ddcac171.glb": "ddcac1715a89d825",
        "assets/building_facda55a.glb": "facda55ae505892c", "assets/pebble_b2ce7230.glb": "b2ce7230231e7950",
        "assets/tree_broadleaf_b4af3917.glb": "b4af3917c4cba408", "build-report.json": "88dc30b5dfe2bd92",
        "details/flowers.png": "8e5814ab9a55568b", "details/grass.png": "34512b92dc3d1431",
        "details/pebbles.png": "9765541f774a4cff", "manifest.json": "cbfc99435f3967ae",
        "placements.json": "a59029597aabcdfb", "previews/contact-sheet.png": "5bf52f2da377ac5d",
        "previews/heightmap.png": "0a7a0c493f21f4dc", "previews/layout-fidelity.png": "94e87cf751eabef4",
        "previews/placements.png": "ed71d917aa3a1c55", "previews/render.png": "44f347fa4221055b",
        "previews/splat.png": "b2da331770e196c2", "terrain/heightmap.r16": "bbab0215eb854091",
        "terrain/splat_0.png": "3c4c7726f31e6e12", "terrain/splat_1.png": "9a5ef1ebfeaeb0a5",
        "textures/0_grass_albedo.png": "1f775d2dca5f8131", "textures/0_grass_normal.png": "41d004d4f1073175",
        "textures/1_rock_albedo.png": "59600a5f3926cf6d", "textures/1_rock_normal.png": "ff22d42b6392bc8d",
        "textures/2_sand_albedo.png": "0babbea23df7c94c", "textures/2_sand_normal.png": "4df8000bf4e66de5",
        "textures/3_road_albedo.png": "9fbceb4e2abdd2d5", "textures/3_road_normal.png": "f94b17f79725d98d",
        "textures/4_riverbed_albedo.png": "636b254b737d416d", "textures/4_riverbed_normal.png": "ebf126af9868b279",
        "textures/detail_flowers.png": "c636fa38fc530eb1", "textures/detail_grass.png": "3653d823557f810e",
    },
}


@pytest.fixture(scope="module")
def sketch_png(tmp_path_factory):
    path = tmp_path_factory.mktemp("sketch") / "s.png"
    save_sketch(path, "river_village", 256, seed=1, rough=True)
    return path


def _digests(sketch_png, out, route: str) -> dict[str, str]:
    """{bundle path: sha256[:16]} of the sketch compiled by a route into folder out."""
    opts = SketchOptions(seed=2, grid_resolution=257, render_px=384, **ROUTES[route])
    write_bundle(compile_sketch(load_sketch(sketch_png, opts), opts).compile.bundle, out)
    return {p.relative_to(out).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()[:16]
            for p in sorted(out.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("route", ROUTES)
def test_a_fixed_sketch_compiles_to_the_recorded_bundle(sketch_png, tmp_path, route):
    got = _digests(sketch_png, tmp_path / "b", route)
    assert got == RECORDED[route], got


def _regenerate() -> None:
    """Rewrite RECORDED with the bundles the current code compiles, every route:
    `.venv/bin/python -m tests.sketch.test_same_bytes` from the repository root."""
    import tempfile
    from pathlib import Path

    here = Path(__file__)
    src = here.read_text()
    with tempfile.TemporaryDirectory() as tmp:
        sketch = Path(tmp) / "s.png"
        save_sketch(sketch, "river_village", 256, seed=1, rough=True)
        for route in ROUTES:
            got = [f'"{k}": "{v}"' for k, v in _digests(sketch, Path(tmp) / route, route).items()]
            start = src.index(f'    "{route}": {{')
            end = src.index("    },", start)
            lines = [f'    "{route}": {{'] + ["        " + ", ".join(got[j:j + 2]) + "," for j in range(0, len(got), 2)]
            src = src[:start] + "\n".join(lines) + "\n" + src[end:]
    here.write_text(src)


if __name__ == "__main__":
    _regenerate()
