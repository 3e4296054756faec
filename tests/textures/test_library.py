import io
import json

import numpy as np
import pytest
from PIL import Image

from sketch2scene.errors import S2SError
from sketch2scene.textures.catalog import default_library, load_catalog, pick_tile
from sketch2scene.textures.procedural import DEFAULT_STYLES, generate_tile


@pytest.mark.parametrize("style", DEFAULT_STYLES, ids=lambda s: f"{s.category}_{s.variant}")
def test_default_tiles_are_seamless(style):
    albedo, normal = generate_tile(style, size_px=256)
    a = albedo.astype(float)
    # The step across the wrap-around seam is no larger than a typical interior step.
    interior = np.abs(np.diff(a, axis=1)).mean()
    seam = np.abs(a[:, 0] - a[:, -1]).mean()
    assert seam < 2.0 * interior + 1.0
    interior_v = np.abs(np.diff(a, axis=0)).mean()
    assert np.abs(a[0] - a[-1]).mean() < 2.0 * interior_v + 1.0
    assert normal[..., 2].min() >= 128  # tangent-space normals point out of the surface


def test_default_library_is_distinct_per_category_and_at_least_512px():
    tiles = default_library()
    cats = {t.category for t in tiles}
    assert {"grass", "rock", "sand", "snow", "road", "riverbed"} <= cats
    means = {c: np.mean([t.mean_color_srgb for t in tiles if t.category == c], axis=0) for c in cats}
    names = sorted(means)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            assert np.abs(means[a] - means[b]).sum() > 0.05, (a, b)
    albedo, _ = tiles[0].load()
    assert Image.open(io.BytesIO(albedo)).size[0] >= 512


def test_pick_tile_matches_color():
    tiles = default_library()
    assert pick_tile(tiles, "grass", (0.48, 0.5, 0.25)).id == "grass_dry"
    assert pick_tile(tiles, "grass", (0.15, 0.3, 0.1)).id == "grass_dark"
    with pytest.raises(S2SError):
        pick_tile(tiles, "lava", None)


def test_user_catalog(tmp_path):
    for name, color in (("a.png", (200, 30, 30)), ("b.png", (30, 200, 30))):
        Image.new("RGB", (64, 64), color).save(tmp_path / name)
    (tmp_path / "cat.json").write_text(json.dumps({"format": "sketch2scene.textures/1", "tiles": [
        {"id": "red", "category": "grass", "albedo": "a.png", "tile_size_m": 4},
        {"id": "green", "category": "grass", "albedo": "b.png", "tile_size_m": 4}]}))
    tiles = load_catalog(tmp_path / "cat.json")
    assert pick_tile(tiles, "grass", (0.1, 0.8, 0.1)).id == "green"
    (tmp_path / "bad.json").write_text(json.dumps({"format": "sketch2scene.textures/1", "tiles": [
        {"id": "x", "category": "grass", "albedo": "../../etc/passwd", "tile_size_m": 4}]}))
    with pytest.raises(S2SError) as err:
        load_catalog(tmp_path / "bad.json")
    assert err.value.problems[0].code == "S2S-E112" and err.value.problems[0].pointer == "/tiles/0/albedo"
