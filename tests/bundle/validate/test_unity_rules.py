"""Rules a Unity project needs of a bundle: the .meta files Unity writes beside a
bundle under Assets/ are ignored (nothing else is), layer and detail names are unique
without case (they become asset file names), and integers written 33.0 are integers."""
from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from sketch2scene.bundle.reader import read_bundle
from sketch2scene.bundle.validate import validate_bundle
from tests.conftest import edit_json

META = "fileFormatVersion: 2\nguid: 00000000000000000000000000000000\nDefaultImporter:\n"


def _add_unity_metas(root: Path) -> int:
    """A .meta beside every file and folder, as Unity's asset database writes them."""
    paths = [p for p in root.rglob("*")]
    for p in paths:
        p.with_name(p.name + ".meta").write_text(META)
    return len(paths)


def _codes(root: Path) -> list[str]:
    return [p.code for p in validate_bundle(root)]


def test_bundle_with_a_meta_beside_every_file_and_folder_is_valid(bundle_dir):
    assert _add_unity_metas(bundle_dir) > 15
    assert _codes(bundle_dir) == []
    read_bundle(bundle_dir)  # the reader accepts it too


def test_a_stray_file_is_still_reported_beside_the_metas(bundle_dir):
    _add_unity_metas(bundle_dir)
    (bundle_dir / "terrain" / "notes.txt").write_text("left over")
    (bundle_dir / "ghost.png.meta").write_text(META)  # beside nothing
    problems = validate_bundle(bundle_dir)
    assert sorted((p.code, p.file) for p in problems) == [("S2S-E016", "ghost.png.meta"), ("S2S-E016", "terrain/notes.txt")]


@pytest.mark.parametrize("transform", [lambda s: s, str.upper], ids=["same", "case"])
def test_layer_names_used_twice_are_reported(bundle_dir, transform):
    def dup(d):
        layers = d["terrain"]["layers"]
        layers[2]["name"] = transform(layers[0]["name"])
    edit_json(bundle_dir, "manifest.json", dup)
    (p,) = [p for p in validate_bundle(bundle_dir) if p.code == "S2S-E044"]
    assert p.pointer == "/terrain/layers/2/name" and p.file == "manifest.json"


def test_detail_names_differing_in_case_only_are_reported(bundle_dir):
    def dup(d):
        twin = json.loads(json.dumps(d["details"][0]))
        twin["name"] = twin["name"].upper()
        d["details"].append(twin)
    edit_json(bundle_dir, "manifest.json", dup)
    assert "S2S-E044" in _codes(bundle_dir)


def test_integers_written_with_a_point_are_integers(bundle_dir):
    def floats(d):
        d["terrain"]["heightmap"]["resolution"] = float(d["terrain"]["heightmap"]["resolution"])
        d["terrain"]["alphamap_resolution"] = float(d["terrain"]["alphamap_resolution"])
        d["details"][0]["density"]["max_per_cell"] = float(d["details"][0]["density"]["max_per_cell"])
        for entry in d["files"].values():
            entry["bytes"] = float(entry["bytes"])
    edit_json(bundle_dir, "manifest.json", floats)
    assert _codes(bundle_dir) == []
    assert read_bundle(bundle_dir).terrain.heights.shape[0] == 65


def test_trailing_newline_in_an_id_is_refused(bundle_dir):
    edit_json(bundle_dir, "manifest.json", lambda d: d["terrain"]["layers"][0].update(name="grass\n"))
    assert "S2S-E003" in _codes(bundle_dir)


def test_symlinked_meta_is_no_loophole(bundle_dir, tmp_path):
    # A .meta beside a listed file is ignored by the listing check, but a bundle holds
    # regular files only: a link, even one named like a .meta, is refused (never read).
    (tmp_path / "secret").write_text("x")
    os.symlink(tmp_path / "secret", bundle_dir / "manifest.json.meta")
    assert _codes(bundle_dir) == ["S2S-E011"]
