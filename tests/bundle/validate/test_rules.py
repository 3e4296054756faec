"""One deliberately broken bundle per validator error code (data-driven), plus path
traversal and symlink escapes. Each case must produce its code, and the intact
bundle must produce none."""
from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np
import pygltflib
import pytest
from PIL import Image

from sketch2scene.cli import main
from sketch2scene.errors import CODES
from sketch2scene.bundle.validate import validate_bundle
from tests.conftest import edit_json, rehash

SPLAT = "terrain/splat_0.png"
ALBEDO = "textures/layer0_grass_albedo.png"


def _write_png(root: Path, rel: str, array: np.ndarray) -> None:
    buf = io.BytesIO()
    Image.fromarray(array).save(buf, format="PNG")
    (root / rel).write_bytes(buf.getvalue())
    rehash(root, rel)


def _png_bytes(array: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(array).save(buf, format="PNG")
    return buf.getvalue()


def _splat(root: Path) -> np.ndarray:
    return np.array(Image.open(root / SPLAT))


def _glb_without_scene(root: Path) -> None:
    gltf = pygltflib.GLTF2.load_from_bytes((root / "assets/house.glb").read_bytes())
    gltf.scene = None
    (root / "assets/house.glb").write_bytes(b"".join(gltf.save_to_bytes()))
    rehash(root, "assets/house.glb")


def _set(path, value):
    def fn(doc):
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return fn


def _bump_pixel(root):
    s = _splat(root)
    s[3, 5, 0] = np.uint8((int(s[3, 5, 0]) + 1) % 256)
    _write_png(root, SPLAT, s)


def _add_copy(root: Path, encoding: str, data: bytes | None = None, resolution: int | None = None, entries: int = 1) -> None:
    """Give the bundle a heightmap copy (the right one unless `data` is given), listed
    `entries` times in the manifest."""
    from sketch2scene.bundle import codecs
    from sketch2scene.bundle.manifest import HEIGHTMAP_COPY_PATHS

    m = json.loads((root / "manifest.json").read_text())
    t = m["terrain"]
    r = t["heightmap"]["resolution"]
    codes = codecs.decode_r16((root / "terrain/heightmap.r16").read_bytes(), r)
    if data is None:
        data = (codecs.encode_png16(codes) if encoding == "png16"
                else codecs.encode_exr32f(codecs.heights_f32(codes, t["position"][1], t["size"][1])))
    rel = HEIGHTMAP_COPY_PATHS[encoding]
    (root / rel).write_bytes(data)
    rehash(root, rel)
    edit_json(root, "manifest.json", lambda d: d["terrain"].__setitem__(
        "heightmap_copies", [{"path": rel, "encoding": encoding, "resolution": resolution or r}] * entries))


def _png16_bumped(root: Path) -> None:
    from sketch2scene.bundle import codecs

    r = json.loads((root / "manifest.json").read_text())["terrain"]["heightmap"]["resolution"]
    codes = codecs.decode_r16((root / "terrain/heightmap.r16").read_bytes(), r)
    codes[5, 7] ^= 1
    _add_copy(root, "png16", codecs.encode_png16(codes))


CASES = {
    "S2S-E001": lambda r: (r / "manifest.json").unlink(),
    "S2S-E002": lambda r: (r / "manifest.json").write_text('{"format": "a", "format": "b"}'),
    "S2S-E003": lambda r: edit_json(r, "manifest.json", lambda d: d["terrain"].pop("layers")),
    "S2S-E004": lambda r: edit_json(r, "manifest.json", _set(["format"], "sketch2scene.bundle/2")),
    "S2S-E010": lambda r: edit_json(r, "manifest.json", _set(["terrain", "layers", 0, "albedo"], "../../secret.png")),
    "S2S-E011": lambda r: ((r / ALBEDO).unlink(), os.symlink("/etc/hostname", r / ALBEDO)),
    "S2S-E012": lambda r: (r / ALBEDO).unlink(),
    "S2S-E013": lambda r: edit_json(r, "manifest.json", lambda d: d["files"].pop(ALBEDO)),
    "S2S-E014": lambda r: (r / ALBEDO).write_bytes(b"X" + (r / ALBEDO).read_bytes()[1:]),
    "S2S-E015": lambda r: (r / ALBEDO).write_bytes((r / ALBEDO).read_bytes() + b"\0"),
    "S2S-E016": lambda r: (r / "stray.txt").write_text("left over"),
    "S2S-E020": lambda r: edit_json(r, "manifest.json", _set(["terrain", "heightmap", "resolution"], 64)),
    "S2S-E021": lambda r: ((r / "terrain/heightmap.r16").write_bytes((r / "terrain/heightmap.r16").read_bytes()[:-2]),
                           rehash(r, "terrain/heightmap.r16")),
    "S2S-E022": lambda r: edit_json(r, "manifest.json", _set(["terrain", "size", 1], -5.0)),
    "S2S-E023": lambda r: _add_copy(r, "png16", _png_bytes(np.zeros((65, 65), np.uint8))),
    "S2S-E024": lambda r: _add_copy(r, "exr32f", b"\x76\x2f\x31\x01" + b"not an exr header" * 4),
    "S2S-E025": lambda r: _add_copy(r, "exr32f", resolution=33),
    "S2S-E026": _png16_bumped,
    "S2S-E027": lambda r: _add_copy(r, "png16", entries=2),
    "S2S-E030": lambda r: ((r / SPLAT).write_bytes(b"\x89PNG\r\n\x1a\n garbage"), rehash(r, SPLAT)),
    "S2S-E031": lambda r: _write_png(r, SPLAT, np.full((32, 32, 4), (255, 0, 0, 0), np.uint8)),
    "S2S-E032": lambda r: _write_png(r, SPLAT, _splat(r)[:, :, :3]),
    "S2S-E033": _bump_pixel,
    "S2S-E034": lambda r: edit_json(r, "manifest.json", lambda d: d["terrain"]["splatmaps"].append({"path": SPLAT})),
    "S2S-E035": lambda r: (edit_json(r, "manifest.json", lambda d: d["terrain"]["layers"].pop()),),
    "S2S-E040": lambda r: edit_json(r, "placements.json", _set(["prefabs", 0, "position", 0], 5000.0)),
    "S2S-E041": lambda r: edit_json(r, "placements.json", _set(["prefabs", 0, "asset"], "castle")),
    "S2S-E042": lambda r: ((r / "assets/house.glb").write_bytes(b"solid cube\nendsolid\n" * 3), rehash(r, "assets/house.glb")),
    "S2S-E043": _glb_without_scene,
    "S2S-E044": lambda r: edit_json(r, "placements.json", _set(["prefabs", 1, "id"], "prefab_0")),
    "S2S-E045": lambda r: edit_json(r, "placements.json", _set(["prefabs", 0, "rotation"], [0, 0.5, 0, 0.5])),
    "S2S-E046": lambda r: edit_json(r, "placements.json", _set(["prefabs", 0, "scale"], [1, -1, 1])),
    "S2S-E050": lambda r: edit_json(r, "manifest.json", _set(["terrain", "heightmap", "resolution"], 1_000_000_001)),
    "S2S-E051": lambda r: ((r / "placements.json").write_text((r / "placements.json").read_text().replace('"position": [', '"position": [NaN, ', 1))
                          , rehash(r, "placements.json")),
    "S2S-E060": lambda r: _write_png(r, "details/grass.png", np.full((64, 64), 200, np.uint8)),
    "S2S-E061": lambda r: edit_json(r, "manifest.json", _set(["water", 0, "outline", 0], [9000.0, 0.0])),
}

def _edit_glb(root: Path, fn, rel: str = "assets/house.glb") -> None:
    """Rewrite a .glb's JSON chunk through `fn(doc, blob)` (the BIN chunk kept as is)."""
    import struct

    data = (root / rel).read_bytes()
    n = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + n])
    pos = 20 + n
    blob = data[pos + 8:]
    fn(doc, blob)
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    out = struct.pack("<II", len(js), 0x4E4F534A) + js + data[pos:]
    (root / rel).write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(out)) + out)
    rehash(root, rel)


def _glb_cycle(doc, blob):
    doc["nodes"].append({"name": "loop", "children": [0]})
    doc["nodes"][0]["children"] = [1]


def _glb_not_png_image(doc, blob):
    doc["images"] = [{"bufferView": 0, "mimeType": "image/png"}]
    doc["textures"] = [{"source": 0}]


def _nest(root: Path, levels: int) -> None:
    p = root / "deep"
    for k in range(levels):
        p = p / f"d{k}"
    p.mkdir(parents=True)


# The hardening cases: special files, links and depth in the folder; tampered glTF.
HARDENING_CASES = {
    "S2S-E017": lambda r: ((r / ALBEDO).unlink(), os.mkfifo(r / ALBEDO)),
    "S2S-E018": lambda r: _nest(r, 40),
    "S2S-E062": lambda r: _edit_glb(r, lambda d, b: d["accessors"][0].update(bufferView=99)),
    "S2S-E063": lambda r: _edit_glb(r, lambda d, b: d["bufferViews"][0].update(byteLength=10**6)),
    "S2S-E064": lambda r: _edit_glb(r, lambda d, b: d["accessors"][0].update(componentType=5124)),
    "S2S-E065": lambda r: _edit_glb(r, _glb_cycle),
    "S2S-E066": lambda r: _edit_glb(r, lambda d, b: d["accessors"][0].update(count=10**9)),
    "S2S-E067": lambda r: _edit_glb(r, _glb_not_png_image),
}

# Codes that only the compiler (scene input), the CLI or the warnings use; and the
# one a reader gives when a writer keeps swapping the bundle under it (tests/hardening).
NOT_VALIDATOR = {c for c in CODES if not c.startswith("S2S-E0")} | {"S2S-E019"}
# The tiled world's codes have their cases on worlds (tests/bundle/test_tiles.py, tests/bundle/validate/test_world_rules.py).
WORLD_CODES = {c for c in CODES if c.startswith("S2S-E07")}


def test_every_validator_code_has_a_case():
    assert set(CASES) | set(HARDENING_CASES) == set(CODES) - NOT_VALIDATOR - WORLD_CODES


@pytest.mark.parametrize("code", sorted(HARDENING_CASES))
def test_hardened_bundle_reports_its_code(bundle_dir, code):
    HARDENING_CASES[code](bundle_dir)
    problems = validate_bundle(bundle_dir)
    assert code in {p.code for p in problems}, [p.format() for p in problems]


def test_unlisted_links_and_fifos_in_the_folder_are_reported_not_followed(bundle_dir):
    os.symlink("/etc", bundle_dir / "etc")
    os.symlink("loop", bundle_dir / "loop")
    os.mkfifo(bundle_dir / "pipe")
    problems = validate_bundle(bundle_dir)
    assert [(p.code, p.file) for p in problems] == [("S2S-E011", "etc"), ("S2S-E011", "loop"), ("S2S-E017", "pipe")]


def test_intact_bundle_is_valid(bundle_dir):
    assert validate_bundle(bundle_dir) == []


@pytest.mark.parametrize("code", sorted(CASES))
def test_broken_bundle_reports_its_code(bundle_dir, code, capsys):
    CASES[code](bundle_dir)
    problems = validate_bundle(bundle_dir)
    assert code in {p.code for p in problems}, [p.format() for p in problems]
    # The CLI exits 1 and prints the code; --json is machine readable.
    assert main(["validate", str(bundle_dir), "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["valid"] is False and code in {p["code"] for p in report["problems"]}


@pytest.mark.parametrize("path", ["/etc/passwd", "../outside.png", "textures/../../x.png", "C:/Windows/x.png",
                                  "textures\\a.png", "./textures/a.png"])
def test_unsafe_paths_are_rejected(bundle_dir, path):
    edit_json(bundle_dir, "manifest.json", _set(["terrain", "layers", 0, "albedo"], path))
    assert "S2S-E010" in {p.code for p in validate_bundle(bundle_dir)}


def test_unsafe_path_in_files_listing(bundle_dir):
    edit_json(bundle_dir, "manifest.json", lambda d: d["files"].update({"../evil": {"sha256": "0" * 64, "bytes": 1}}))
    assert "S2S-E010" in {p.code for p in validate_bundle(bundle_dir)}


def test_symlinked_folder_escape(bundle_dir, tmp_path):
    outside = tmp_path / "outside"
    (outside).mkdir()
    for p in (bundle_dir / "textures").iterdir():
        (outside / p.name).write_bytes(p.read_bytes())
    import shutil
    shutil.rmtree(bundle_dir / "textures")
    os.symlink(outside, bundle_dir / "textures")
    problems = validate_bundle(bundle_dir)
    assert "S2S-E011" in {p.code for p in problems}


def test_problems_name_file_pointer_and_values(bundle_dir):
    edit_json(bundle_dir, "placements.json", _set(["prefabs", 0, "scale"], [1, 0, 1]))
    (p,) = [p for p in validate_bundle(bundle_dir) if p.code == "S2S-E046"]
    assert p.file == "placements.json" and p.pointer == "/prefabs/0/scale" and p.actual == [1, 0, 1]


def test_collects_every_problem_not_only_the_first(bundle_dir):
    CASES["S2S-E016"](bundle_dir)
    CASES["S2S-E046"](bundle_dir)
    CASES["S2S-E061"](bundle_dir)
    codes = {p.code for p in validate_bundle(bundle_dir)}
    assert {"S2S-E016", "S2S-E046", "S2S-E061"} <= codes


def test_missing_folder_and_usage_errors(tmp_path, capsys):
    assert main(["validate", str(tmp_path / "nope")]) == 1
    with pytest.raises(SystemExit) as exc:
        main(["validate"])
    assert exc.value.code == 2
    assert "S2S-E901" in capsys.readouterr().err


@pytest.mark.parametrize("encoding", ["png16", "exr32f"])
def test_intact_heightmap_copies_are_valid(bundle_dir, encoding):
    _add_copy(bundle_dir, encoding)
    assert validate_bundle(bundle_dir) == []


def test_exr_copy_with_one_wrong_height_is_caught(bundle_dir):
    """Half a 16-bit step of tolerance: a sample one step off is reported."""
    from sketch2scene.bundle import codecs

    m = json.loads((bundle_dir / "manifest.json").read_text())["terrain"]
    codes = codecs.decode_r16((bundle_dir / "terrain/heightmap.r16").read_bytes(), m["heightmap"]["resolution"])
    h = codecs.heights_f32(codes, m["position"][1], m["size"][1])
    h[3, 4] += m["size"][1] / 65535.0
    _add_copy(bundle_dir, "exr32f", codecs.encode_exr32f(h))
    problems = validate_bundle(bundle_dir)
    assert [p.code for p in problems] == ["S2S-E026"]
    assert problems[0].pointer == f"pixel (4, {m['heightmap']['resolution'] - 1 - 3})"
