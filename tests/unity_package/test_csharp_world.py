"""The C# reader and validator on tiled worlds (format 1.1), compared with Python's:
the same summary of every tile (heights and splat checksums, detail sums, which trees
and prefabs it holds) and the same codes on every broken world of the validator tests."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from sketch2scene.bundle import tiles as T
from sketch2scene.examples import example_bundle
from sketch2scene.summary import world_summary
from sketch2scene.bundle.validate import validate_bundle
from tests.unity_package.test_csharp import build, tool  # noqa: F401  (the compiled package, a fixture)
from tests.bundle.validate.test_world_rules import CASES, _splat_jump


@pytest.fixture(scope="module")
def world_template(tmp_path_factory) -> Path:
    spec, tiles = T.split_bundle(example_bundle(seed=3, n_trees=20, n_prefabs=3, n_layers=5), (2, 2))
    target = tmp_path_factory.mktemp("csworld") / "world"
    build_dir = T.open_build(target)
    T.write_world(build_dir, spec, [T.write_tile(build_dir, spec, t) for t in tiles], target=target)
    return target


def test_csharp_reader_agrees_with_python_on_every_tile(build, world_template):
    proc = tool(build, "summary", str(world_template))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    cs = json.loads(proc.stdout)
    py = world_summary(T.read_world(world_template))
    assert cs["format"] == py["format"] == "sketch2scene.bundle/1.1"
    assert cs["tile_count"] == py["tile_count"] == [2, 2]
    assert cs["heightmap_resolution"] == py["heightmap_resolution"] and cs["trees"] == py["trees"] == 20
    assert len(cs["tiles"]) == len(py["tiles"]) == 4
    for a, b in zip(cs["tiles"], py["tiles"]):
        assert a["index"] == b["index"]
        for key in ("heights_sha256", "splat_sha256", "details", "trees", "prefabs"):
            assert a[key] == b[key], (b["index"], key)
    # Every tile holds some trees: the assignment is compared on real data.
    assert all(t["trees"] for t in py["tiles"])
    assert tool(build, "validate", str(world_template)).returncode == 0


@pytest.mark.parametrize("case", sorted(CASES) + ["S2S-W070", "intact"])
def test_csharp_validator_gives_the_world_codes_python_gives(build, world_template, tmp_path, case):
    root = Path(shutil.copytree(world_template, tmp_path / "world"))
    if case == "S2S-W070":
        _splat_jump(root, layers=5)
    elif case != "intact":
        CASES[case](root)
    proc = tool(build, "validate", str(root), "--json")
    cs = {p["code"] for p in json.loads(proc.stdout)["problems"]}
    py = {p.code for p in validate_bundle(root)}
    assert cs == py, (case, cs, py)
    assert (case in py) if case != "intact" else py == set()
    assert proc.returncode == (1 if case.startswith("S2S-E") else 0)
