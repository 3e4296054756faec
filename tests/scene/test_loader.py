"""Scene folder errors: each names the file, the field and the value, exits 1 and
writes nothing."""
import json
import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from sketch2scene.cli import main
from sketch2scene.errors import S2SError
from sketch2scene.scene.loader import load_scene
from tests.conftest import copy_scene


def _edit(scene: Path, fn):
    doc = json.loads((scene / "scene.json").read_text())
    fn(doc)
    (scene / "scene.json").write_text(json.dumps(doc))


def _code(scene: Path) -> str:
    with pytest.raises(S2SError) as err:
        load_scene(scene)
    return err.value.problems[0]


def test_loads_the_synthetic_scene(small_scene):
    s = load_scene(small_scene)
    assert s.basemap.shape[:2] == s.depth.shape == s.labels.shape
    assert s.valid.any() and s.depth_kind == "metric"


CASES = {
    "missing_camera_field": (lambda s: _edit(s, lambda d: d["camera"].pop("pixel_size_m")), "S2S-E103", "/camera"),
    "elevation_out_of_range": (lambda s: _edit(s, lambda d: d["camera"].update(elevation_deg=95)), "S2S-E103", "/camera/elevation_deg"),
    "number_as_string": (lambda s: _edit(s, lambda d: d["camera"].update(pixel_size_m="0.5")), "S2S-E103", "/camera/pixel_size_m"),
    "unknown_class": (lambda s: _edit(s, lambda d: d["terrain_labels"].update(classes=["grass", "lava"])), "S2S-E108", "/terrain_labels/classes/1"),
    "missing_file": (lambda s: (s / "depth.exr").unlink(), "S2S-E104", "/depth/path"),
    "path_outside": (lambda s: _edit(s, lambda d: d["images"].update(basemap="../../secret.png")), "S2S-E109", "/images/basemap"),
    "name_too_long": (lambda s: _edit(s, lambda d: d["images"].update(basemap="x" * 5000)), "S2S-E104", "/images/basemap"),
    "absolute_path": (lambda s: _edit(s, lambda d: d["images"].update(basemap="/etc/passwd")), "S2S-E109", "/images/basemap"),
    "symlink_outside": (lambda s: ((s / "basemap.png").unlink(), os.symlink("/etc/hostname", s / "basemap.png")), "S2S-E109", "/images/basemap"),
    "not_json": (lambda s: (s / "scene.json").write_bytes(b"\xff\xfe{"), "S2S-E102", None),
    "duplicate_keys": (lambda s: (s / "scene.json").write_text('{"format": "x", "format": "y"}'), "S2S-E102", None),
    "bad_format": (lambda s: _edit(s, lambda d: d.update(format="sketch2scene.scene/9")), "S2S-E103", "/format"),
    "size_mismatch": (lambda s: Image.new("L", (10, 10)).save(s / "terrain_labels.png"), "S2S-E106", None),
    "labels_out_of_range": (lambda s: Image.fromarray(np.full(np.array(Image.open(s / "terrain_labels.png")).shape, 9, np.uint8)).save(s / "terrain_labels.png"), "S2S-E108", None),
    "all_labels_unknown": (lambda s: Image.fromarray(np.full(np.array(Image.open(s / "terrain_labels.png")).shape, 255, np.uint8)).save(s / "terrain_labels.png"), "S2S-E107", None),
    "corrupt_depth": (lambda s: (s / "depth.exr").write_bytes(b"not an exr file at all"), "S2S-E105", None),
    "corrupt_basemap": (lambda s: (s / "basemap.png").write_bytes((s / "basemap.png").read_bytes()[:100]), "S2S-E105", None),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_scene_is_reported_with_code_file_and_field(small_scene, tmp_path, case):
    scene = copy_scene(small_scene, tmp_path / "scene")
    mutate, code, pointer = CASES[case]
    mutate(scene)
    problem = _code(scene)
    assert problem.code == code, problem.format()
    if pointer:
        assert problem.pointer.startswith(pointer), problem.format()
    assert problem.file


def test_cli_bad_scene_exits_1_and_keeps_existing_bundle(small_scene, tmp_path, capsys):
    scene = copy_scene(small_scene, tmp_path / "scene")
    out = tmp_path / "bundle"
    assert main(["compile", str(scene), "-o", str(out)]) == 0
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    CASES["unknown_class"][0](scene)
    assert main(["compile", str(scene), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "S2S-E108" in err and "lava" in err and "Traceback" not in err
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bundle", "scene"]


def test_bad_scene_writes_nothing(small_scene, tmp_path):
    scene = copy_scene(small_scene, tmp_path / "scene")
    CASES["missing_file"][0](scene)
    assert main(["compile", str(scene), "-o", str(tmp_path / "out")]) == 1
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("fmt", ["npy", "png16"])
def test_depth_formats_agree_with_exr(small_scene, tmp_path, fmt):
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.world import SynthOptions

    other = tmp_path / fmt
    synthesize(other, SynthOptions(size_px=256, seed=2, n_buildings=3, n_trees=8, depth_format=fmt))
    a, b = load_scene(small_scene), load_scene(other)
    valid = a.valid & b.valid
    assert valid.sum() > 1000
    tol = 1e-4 if fmt == "npy" else 2e-3  # 16-bit quantization of the depth range
    assert np.abs(a.depth[valid] - b.depth[valid]).max() < tol * max(1.0, np.ptp(a.depth[valid]))


def test_a_misspelled_key_is_reported_with_the_key_it_likely_means(small_scene, tmp_path):
    scene = copy_scene(small_scene, tmp_path / "s")
    doc = json.loads((scene / "scene.json").read_text())
    doc["camera"]["elevaton_deg"] = 30
    doc["depth"]["colour"] = "x"  # unknown, like no known key: still reported inside a known object
    doc["terain"] = {"size_m": [10, 10]}
    doc["my_tool"] = {"run": 3}  # the top level takes tools' own keys: not reported
    (scene / "scene.json").write_text(json.dumps(doc))
    got = {(w.pointer, w.message.endswith("?)")) for w in load_scene(scene).key_warnings}
    assert {w.code for w in load_scene(scene).key_warnings} == {"S2S-W110"}
    assert got == {("/camera/elevaton_deg", True), ("/depth/colour", False), ("/terain", True)}
    assert "'elevation_deg'" in next(w.message for w in load_scene(scene).key_warnings if w.pointer == "/camera/elevaton_deg")
    assert load_scene(small_scene).key_warnings == []
