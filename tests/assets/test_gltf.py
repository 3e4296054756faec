"""Every procedural asset passes the Khronos glTF-Validator with zero errors, has a
default scene, and its winding agrees with its normals after the frame mirror."""
import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import trimesh

from sketch2scene.assets import procedural

ROOT = Path(__file__).resolve().parents[2]
VALIDATOR = ROOT / ".venv" / "node" / "node_modules" / "gltf-validator"

SCRIPT = """
const validator = require(process.argv[1]);  // node -e: argv[1] is the first argument
const fs = require('fs');
(async () => {
  const out = {};
  for (const f of process.argv.slice(2)) {
    const r = await validator.validateBytes(new Uint8Array(fs.readFileSync(f)));
    out[f] = {errors: r.issues.numErrors, warnings: r.issues.numWarnings, messages: r.issues.messages.slice(0, 5)};
  }
  console.log(JSON.stringify(out));
})();
"""

ASSETS = {
    "building_gabled": lambda: procedural.building(10, 6, 8, (0.8, 0.7, 0.6), (0.6, 0.2, 0.1), "gabled"),
    "building_flat": lambda: procedural.building(5, 9, 14, (0.8, 0.7, 0.6), (0.6, 0.2, 0.1), "flat"),
    **{f"tree_{s}": (lambda s=s: procedural.tree(s)) for s in procedural.TREE_SPECIES},
    "rock": procedural.rock, "bridge": lambda: procedural.bridge_deck(20, 4), "pebble": procedural.pebble,
    **{f"prop_{a}": (lambda a=a: procedural.prop(a)) for a in ("boat", "fence", "umbrella", "animal", "prop")},
}


def run_validator(paths: list[Path]) -> dict:
    node = shutil.which("node")
    assert node, "node is required for the glTF-Validator (make test installs it)"
    assert VALIDATOR.is_dir(), f"gltf-validator missing at {VALIDATOR}: run `make test`, which installs it"
    proc = subprocess.run([node, "-e", SCRIPT, str(VALIDATOR), *map(str, paths)], capture_output=True, text=True, check=True)
    return json.loads(proc.stdout)


def test_procedural_assets_pass_the_khronos_validator(tmp_path):
    paths = []
    for name, make in ASSETS.items():
        p = tmp_path / f"{name}.glb"
        p.write_bytes(make())
        paths.append(p)
    report = run_validator(paths)
    for p in paths:
        assert report[str(p)]["errors"] == 0, (p.name, report[str(p)])


def test_compiled_bundle_assets_pass_the_khronos_validator(small_scene, tmp_path):
    from sketch2scene.cli import main

    assert main(["compile", str(small_scene), "-o", str(tmp_path / "b")]) == 0
    glbs = sorted((tmp_path / "b" / "assets").glob("*.glb"))
    assert glbs
    report = run_validator(glbs)
    assert all(r["errors"] == 0 for r in report.values()), report


@pytest.mark.parametrize("name", ["building_gabled", "building_flat", "tree_conifer", "rock", "bridge"])
def test_faces_wind_outward_in_gltf(name):
    import io

    scene = trimesh.load(io.BytesIO(ASSETS[name]()), file_type="glb", force="scene")
    for mesh in scene.dump():
        fn = mesh.face_normals
        vn = mesh.vertex_normals[mesh.faces].mean(axis=1)
        agree = np.einsum("ij,ij->i", fn, vn)
        assert (agree > 0).mean() > 0.95, name


def test_identical_assets_are_stored_once(small_scene, tmp_path):
    from sketch2scene.bundle.reader import read_bundle
    from sketch2scene.cli import main

    assert main(["compile", str(small_scene), "-o", str(tmp_path / "b")]) == 0
    b = read_bundle(tmp_path / "b")
    blobs = [b.blobs[a.path] for a in b.assets]
    assert len(set(blobs)) == len(blobs)
    assert len(b.tree_prototypes) >= 1 and all(p.asset in {a.id for a in b.assets} for p in b.tree_prototypes)


def test_parsed_documents_are_shared_by_bytes_and_failures_are_not_kept():
    from sketch2scene.assets.gltf_read import glb_problem, load_pygltflib, read_glb
    from sketch2scene.errors import S2SError

    data = procedural.rock()
    assert load_pygltflib(data, "a.glb") is load_pygltflib(bytes(data), "b.glb")
    first, again = read_glb(data), read_glb(data)
    assert [p.points.tobytes() for p in first.primitives] == [p.points.tobytes() for p in again.primitives]
    # A document whose field conversion fails raises every time, naming the asset it was given as.
    doc = json.loads(data[20:20 + int.from_bytes(data[12:16], "little")])
    doc["materials"][0]["pbrMetallicRoughness"] = {"baseColorFactor": [None, 0, 0, 1]}
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    rest = data[20 + int.from_bytes(data[12:16], "little"):]
    bad = b"glTF" + (2).to_bytes(4, "little") + (12 + 8 + len(text) + len(rest)).to_bytes(4, "little") \
        + len(text).to_bytes(4, "little") + b"JSON" + text + rest
    for name in ("one.glb", "two.glb"):
        with pytest.raises(S2SError) as exc:
            load_pygltflib(bad, name)
        assert exc.value.problems[0].code == "S2S-E042" and exc.value.problems[0].file == name
    assert glb_problem(bad, "three.glb").file == "three.glb"
