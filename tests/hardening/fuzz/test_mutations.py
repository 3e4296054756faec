"""Hypothesis-driven mutations of bundles (manifest, placements), .glb files (JSON
leaves and raw bytes) and scene folders: whatever the mutation, the answer is a list
of coded problems or a clean load, never another exception. `make test` runs a few
examples of each; `make fuzz` (S2S_FUZZ_EXAMPLES=2000) runs them for minutes and
prints the counts by outcome."""
from __future__ import annotations

import json
import os
import shutil
import struct
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sketch2scene.bundle.reader import read_bundle
from sketch2scene.bundle.writer import write_bundle
from sketch2scene.errors import S2SError
from sketch2scene.examples import example_bundle
from sketch2scene.bundle.validate import check_bundle
from tests.conftest import rehash
from tests.hardening.fuzz.conftest import OUTCOMES

EXAMPLES = int(os.environ.get("S2S_FUZZ_EXAMPLES", "5"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=EXAMPLES <= 50,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

HOSTILE = st.one_of(
    st.none(), st.booleans(), st.integers(-2**70, 2**70), st.sampled_from([0, -1, 1, 2**31, 2**53 + 1, 10**9]),
    st.floats(allow_nan=False, allow_infinity=False), st.sampled_from([1e308, -1e308, 5e-324, 1e9, -1e9]),
    st.text(max_size=20), st.sampled_from(["../x", "/etc/passwd", "a\\b", "", "x" * 300, "assets/house.glb"]),
    st.lists(st.integers(-5, 5), max_size=5), st.dictionaries(st.text(max_size=5), st.integers(), max_size=3))


def _leaves(doc, path=()):
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(doc, list):
        for k, v in enumerate(doc[:8]):
            yield from _leaves(v, path + (k,))
    yield path


def _set(doc, path, value):
    if not path:
        return value
    node = doc
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return doc


@pytest.fixture(scope="module")
def pristine(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("pristine") / "bundle"
    write_bundle(example_bundle(seed=3, resolution=33, n_layers=2), root)
    return root


def _fresh(pristine: Path, tmp_path_factory) -> Path:
    dst = tmp_path_factory.mktemp("m") / "bundle"
    shutil.copytree(pristine, dst)
    return dst


def _judge(root: Path, what: str) -> None:
    ctx = check_bundle(root)
    errors = [p for p in ctx.problems if p.is_error]
    for p in ctx.problems:
        assert p.code.startswith("S2S-") and p.format()
    if errors:
        OUTCOMES[f"{what}: refused"] += 1
        return
    read_bundle(root)  # what validates must load
    OUTCOMES[f"{what}: accepted"] += 1


@pytest.mark.parametrize("rel", ["manifest.json", "placements.json"])
@given(data=st.data())
@FUZZ
def test_mutated_bundle_documents(pristine, tmp_path_factory, rel, data):
    root = _fresh(pristine, tmp_path_factory)
    doc = json.loads((root / rel).read_text())
    paths = list(_leaves(doc))
    for _ in range(data.draw(st.integers(1, 3))):
        doc = _set(doc, data.draw(st.sampled_from(paths)), data.draw(HOSTILE))
        paths = list(_leaves(doc))
    (root / rel).write_text(json.dumps(doc))
    if rel != "manifest.json":
        rehash(root, rel)
    _judge(root, rel)


def _glb_parts(data: bytes):
    n = struct.unpack_from("<I", data, 12)[0]
    return json.loads(data[20:20 + n]), data[20 + n:]


def _glb(doc, rest: bytes) -> bytes:
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + rest
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


@given(data=st.data())
@FUZZ
def test_mutated_glb(pristine, tmp_path_factory, data):
    from sketch2scene.assets.gltf_read import read_glb
    from sketch2scene.assets.gltf_read import glb_problem

    blob = (pristine / "assets/house.glb").read_bytes()
    if data.draw(st.booleans()):
        doc, rest = _glb_parts(blob)
        paths = list(_leaves(doc))
        for _ in range(data.draw(st.integers(1, 3))):
            doc = _set(doc, data.draw(st.sampled_from(paths)), data.draw(HOSTILE))
            paths = list(_leaves(doc))
        blob = _glb(doc, rest)
    else:
        raw = bytearray(blob)
        for _ in range(data.draw(st.integers(1, 8))):
            raw[data.draw(st.integers(0, len(raw) - 1))] = data.draw(st.integers(0, 255))
        blob = bytes(raw)
    problem = glb_problem(blob, "assets/house.glb")
    if problem is not None:
        assert problem.code.startswith("S2S-E0")
        OUTCOMES["glb: refused"] += 1
        return
    try:
        read_glb(blob, "assets/house.glb")
        OUTCOMES["glb: accepted"] += 1
    except S2SError as exc:  # what only the mesh reader sees (triangle indices)
        assert exc.problems[0].code == "S2S-E062"
        OUTCOMES["glb: refused on read"] += 1


@pytest.fixture(scope="module")
def pristine_scene(tmp_path_factory) -> Path:
    from sketch2scene.synth.render import synthesize
    from sketch2scene.synth.world import SynthOptions

    out = tmp_path_factory.mktemp("pscene") / "scene"
    synthesize(out, SynthOptions(size_px=96, seed=1, n_buildings=1, n_trees=2))
    return out


@pytest.mark.parametrize("rel", ["scene.json", "objects.json"])
@given(data=st.data())
@FUZZ
def test_mutated_scene_documents(pristine_scene, tmp_path_factory, rel, data):
    from sketch2scene.scene.loader import load_scene

    root = tmp_path_factory.mktemp("s") / "scene"
    shutil.copytree(pristine_scene, root)
    doc = json.loads((root / rel).read_text())
    paths = list(_leaves(doc))
    for _ in range(data.draw(st.integers(1, 3))):
        doc = _set(doc, data.draw(st.sampled_from(paths)), data.draw(HOSTILE))
        paths = list(_leaves(doc))
    (root / rel).write_text(json.dumps(doc))
    try:
        scene = load_scene(root)
        OUTCOMES[f"{rel}: accepted"] += 1
        del scene
    except S2SError as exc:
        assert all(p.code.startswith("S2S-") for p in exc.problems)
        OUTCOMES[f"{rel}: refused"] += 1
