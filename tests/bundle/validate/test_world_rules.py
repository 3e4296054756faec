"""The validator on tiled worlds (format 1.1): one deliberately broken world per world
code, each edited consistently (tile.json and manifest hashes updated) so that only
the intended problem remains; the intact world gives no problem at all."""
from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from sketch2scene.bundle import tiles as T
from sketch2scene.cli import main
from sketch2scene.errors import CODES
from sketch2scene.examples import example_bundle
from sketch2scene.bundle.validate import validate_bundle


@pytest.fixture(scope="module")
def world_template(tmp_path_factory) -> Path:
    spec, tiles = T.split_bundle(example_bundle(seed=3, n_trees=20, n_prefabs=3), (2, 2))
    target = tmp_path_factory.mktemp("worlds") / "world"
    build = T.open_build(target)
    T.write_world(build, spec, [T.write_tile(build, spec, t) for t in tiles], target=target)
    return target


@pytest.fixture
def world(world_template, tmp_path) -> Path:
    return Path(shutil.copytree(world_template, tmp_path / "world"))


def _manifest(root):
    return json.loads((root / "manifest.json").read_text())


def _save_manifest(root, doc):
    (root / "manifest.json").write_text(json.dumps(doc))


def _entry(data: bytes) -> dict:
    return {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)}


def rewrite_tile_file(root: Path, rel: str, data: bytes) -> None:
    """Replace a tile's file and update its hash in tile.json and the manifest, as a
    writer that produced it would have."""
    (root / rel).write_bytes(data)
    record_rel = "/".join(rel.split("/")[:2]) + "/tile.json"
    record = json.loads((root / record_rel).read_text())
    record["files"][rel] = _entry(data)
    record_bytes = json.dumps(record).encode()
    (root / record_rel).write_bytes(record_bytes)
    m = _manifest(root)
    m["files"][rel] = _entry(data)
    m["files"][record_rel] = _entry(record_bytes)
    _save_manifest(root, m)


def _heights(root, ix):
    return np.frombuffer((root / T.tile_heightmap_path(ix)).read_bytes(), "<u2").reshape(33, 33).copy()


def _edge_vertex(root):
    h = _heights(root, (1, 0))
    h[10, 0] = h[10, 0] + 300 if h[10, 0] < 60000 else h[10, 0] - 300  # west edge of (1, 0), shared with (0, 0)
    rewrite_tile_file(root, T.tile_heightmap_path((1, 0)), h.astype("<u2").tobytes())


def _drop_tile(root):
    m = _manifest(root)
    m["terrain"]["tiles"] = [t for t in m["terrain"]["tiles"] if t["index"] != [0, 1]]
    m["files"] = {k: v for k, v in m["files"].items() if not k.startswith("tiles/0_1/")}
    _save_manifest(root, m)
    shutil.rmtree(root / "tiles/0_1")


def _wrong_tree_tile(root):
    doc = json.loads((root / "placements.json").read_text())
    tree = doc["trees"][0]
    tree["tile"] = [1 - tree["tile"][0], tree["tile"][1]]
    data = json.dumps(doc).encode()
    (root / "placements.json").write_bytes(data)
    m = _manifest(root)
    m["files"]["placements.json"] = _entry(data)
    _save_manifest(root, m)


def _resolution(root):
    m = _manifest(root)
    m["terrain"]["tiles"][2]["heightmap"]["resolution"] = 65
    _save_manifest(root, m)


def _layout(root):
    m = _manifest(root)
    t = m["terrain"]["tiles"][1]
    t["heightmap"]["path"], t["splatmaps"][0]["path"] = t["splatmaps"][0]["path"], t["heightmap"]["path"]
    _save_manifest(root, m)


def _tile_record_hash(root):
    record = json.loads((root / "tiles/1_1/tile.json").read_text())
    record["files"]["tiles/1_1/heightmap.r16"]["sha256"] = "0" * 64
    data = json.dumps(record).encode()
    (root / "tiles/1_1/tile.json").write_bytes(data)
    m = _manifest(root)
    m["files"]["tiles/1_1/tile.json"] = _entry(data)
    _save_manifest(root, m)


CASES = {
    "S2S-E070": _edge_vertex,
    "S2S-E071": _drop_tile,
    "S2S-E072": _resolution,
    "S2S-E073": _wrong_tree_tile,
    "S2S-E074": _tile_record_hash,
    "S2S-E075": _layout,
}


def test_every_world_code_has_a_case():
    assert set(CASES) == {c for c in CODES if c.startswith("S2S-E07")}


def test_intact_world_has_no_problem(world):
    assert validate_bundle(world) == []


@pytest.mark.parametrize("code", sorted(CASES))
def test_broken_world_reports_its_code(world, code):
    CASES[code](world)
    problems = validate_bundle(world)
    assert code in {p.code for p in problems}, [p.format() for p in problems]


def test_seam_error_names_the_two_tiles_the_edge_and_the_difference(world):
    _edge_vertex(world)
    problems = validate_bundle(world)
    assert [p.code for p in problems] == ["S2S-E070"], [p.format() for p in problems]
    p = problems[0]
    assert "[0, 0] and [1, 0]" in p.message and "east edge of [0, 0]" in p.message and "west edge of [1, 0]" in p.message
    assert p.actual == 300 and p.file == "tiles/0_0/heightmap.r16"
    assert "at 1 of 33 vertices" in p.message and "vertex 10" in p.message


def test_a_dropped_tile_is_named(world):
    _drop_tile(world)
    problems = validate_bundle(world)
    missing = [p for p in problems if p.code == "S2S-E071" and "missing" in p.message]
    assert len(missing) == 1 and missing[0].expected == [0, 1]


def test_wrong_tile_on_a_tree_names_the_right_one(world):
    _wrong_tree_tile(world)
    problems = validate_bundle(world)
    assert [p.code for p in problems] == ["S2S-E073"]
    doc = json.loads((world / "placements.json").read_text())
    assert problems[0].pointer == "/trees/0/tile" and problems[0].actual == doc["trees"][0]["tile"]
    assert problems[0].expected == [1 - doc["trees"][0]["tile"][0], doc["trees"][0]["tile"][1]]


def _splat_jump(root: Path, layers: int = 4) -> None:
    """Tile (1, 1) all in layer 3: a hard edge towards (0, 1) and (1, 0)."""
    from sketch2scene.bundle import codecs

    s = np.zeros((32, 32, layers), np.uint8)
    s[:, :, 3] = 255
    for k, data in enumerate(codecs.encode_splatmaps(s)):
        rewrite_tile_file(root, T.tile_splat_path((1, 1), k), data)


def test_splat_jump_is_a_warning_not_an_error(world):
    _splat_jump(world)
    problems = validate_bundle(world)
    assert {p.code for p in problems} == {"S2S-W070"} and len(problems) == 2


def test_schema_keeps_the_two_formats_apart(world, bundle_dir):
    m = _manifest(world)
    m["terrain"]["heightmap"] = {"path": "tiles/0_0/heightmap.r16", "resolution": 33, "encoding": "r16le"}
    _save_manifest(world, m)
    assert "S2S-E003" in {p.code for p in validate_bundle(world)}
    m = _manifest(bundle_dir)
    m["terrain"]["tiles"] = []
    _save_manifest(bundle_dir, m)
    assert "S2S-E003" in {p.code for p in validate_bundle(bundle_dir)}


def test_placements_format_must_match_the_bundle(world):
    doc = json.loads((world / "placements.json").read_text())
    doc["format"] = "sketch2scene.placements/1"
    for x in doc["trees"] + doc["prefabs"]:
        x.pop("tile")
    data = json.dumps(doc).encode()
    (world / "placements.json").write_bytes(data)
    m = _manifest(world)
    m["files"]["placements.json"] = _entry(data)
    _save_manifest(world, m)
    assert "S2S-E004" in {p.code for p in validate_bundle(world)}


def test_cli_validate_and_info_on_a_world(world, capsys):
    assert main(["validate", str(world)]) == 0
    assert "valid" in capsys.readouterr().out
    assert main(["info", str(world), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["tile_count"] == [2, 2] and s["world_heights"] == [65, 65] and len(s["tiles"]) == 4
    assert sum(len(t["trees"]) for t in s["tiles"]) == s["trees"] == 20
    assert main(["info", str(world)]) == 0
    text = capsys.readouterr().out
    assert "2 x 2 tiles of 64 x 48 m" in text and "[1, 1] at" in text
    _edge_vertex(world)
    assert main(["validate", str(world)]) == 1
    assert "S2S-E070" in capsys.readouterr().out
