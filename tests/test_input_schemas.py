"""The user's catalogs and category map are checked against their JSON Schemas:
every problem names the file, the field's JSON pointer and the value, with the
input's code; the schemas themselves are valid draft 2020-12."""
import json

import jsonschema
import pytest

from sketch2scene.assets.catalog import load_asset_catalog
from sketch2scene.errors import S2SError
from sketch2scene.jsonio import schemas_dir
from sketch2scene.objects.categories import load_category_map
from sketch2scene.textures.catalog import load_catalog

SCHEMAS = ("texture-catalog.schema.json", "asset-catalog.schema.json", "category-map.schema.json")


@pytest.mark.parametrize("name", SCHEMAS)
def test_the_schemas_are_valid(name):
    jsonschema.Draft202012Validator.check_schema(json.loads((schemas_dir() / name).read_text()))


def _problems(load, tmp_path, doc):
    path = tmp_path / "input.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(S2SError) as err:
        load(path)
    for p in err.value.problems:
        assert p.file == str(path)
    return {(p.code, p.pointer) for p in err.value.problems}


TILE = {"id": "g", "category": "grass", "albedo": "a.png", "tile_size_m": 4}


@pytest.mark.parametrize("doc, want", [
    ({"format": "sketch2scene.textures/2", "tiles": []}, {"/format"}),
    ({"format": "sketch2scene.textures/1"}, {"/"}),
    ({"format": "sketch2scene.textures/1", "tiles": [{**TILE, "tile_size_m": 0}]}, {"/tiles/0/tile_size_m"}),
    ({"format": "sketch2scene.textures/1", "tiles": [{**TILE, "tile_size_m": "4"}, {**TILE, "smoothness": "0.5"}]},
     {"/tiles/0/tile_size_m", "/tiles/1/smoothness"}),
    ({"format": "sketch2scene.textures/1", "tiles": [TILE, {k: v for k, v in TILE.items() if k != "albedo"}]}, {"/tiles/1"}),
    ({"format": "sketch2scene.textures/1", "tiles": [{**TILE, "normal": 3}]}, {"/tiles/0/normal"}),
])
def test_texture_catalog_problems(tmp_path, doc, want):
    assert _problems(load_catalog, tmp_path, doc) == {("S2S-E112", p) for p in want}


ASSET = {"id": "hut", "path": "hut.glb", "category": "building", "bounds": {"min": [-1, 0, -1], "max": [1, 2, 1]}}


@pytest.mark.parametrize("doc, want", [
    ({"format": "sketch2scene.assets/1", "assets": [{**ASSET, "bounds": {"min": [0, 0], "max": [1, 1, 1]}}]},
     {"/assets/0/bounds/min"}),
    ({"format": "sketch2scene.assets/1", "assets": [{**ASSET, "id": 7}, {**ASSET, "color": [0.5, 2, 0.5]}]},
     {"/assets/0/id", "/assets/1/color/1"}),
    ({"format": "sketch2scene.assets/1", "assets": [{**ASSET, "bounds": {"min": [0, 0, 0], "max": [1, 0, 1]}}]},
     {"/assets/0/bounds/max/1"}),  # max > min: checked by the loader after the schema
])
def test_asset_catalog_problems(tmp_path, doc, want):
    assert _problems(load_asset_catalog, tmp_path, doc) == {("S2S-E114", p) for p in want}


@pytest.mark.parametrize("doc, want", [
    ([1, 2], {"/"}),
    ({"hut": {"archetype": "building"}}, {"/hut"}),
    ({"hut": {"kind": "house"}}, {"/hut/kind"}),
    ({"hut": {"kind": "prefab"}, "fir": {"kind": "tree", "species": 3}}, {"/hut", "/fir/species"}),
    ({"fir": {"kind": "tree", "species": "baobab"}}, {"/fir/species"}),  # the names: checked by the loader
])
def test_category_map_problems(tmp_path, doc, want):
    assert _problems(load_category_map, tmp_path, doc) == {("S2S-E115", p) for p in want}
