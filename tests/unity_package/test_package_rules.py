"""One set of rules: the C# validator (which interprets the embedded JSON Schemas)
and the Python validator report the same codes on one bundle per schema rule
mutated (schema_mutations.py; the broken bundles of tests/bundle/validate/test_rules.py are
compared in test_csharp.py), and both accept the same valid variants."""
from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import tempfile
from functools import lru_cache
from pathlib import Path

import pytest

from sketch2scene.bundle.writer import write_bundle
from sketch2scene.examples import example_bundle
from sketch2scene.upm import schemas as embedded
from sketch2scene.bundle.validate import validate_bundle
from tests.unity_package.schema_mutations import Mutation, mutations
from tests.unity_package.test_csharp import PKG, build  # noqa: F401  (the compiled package, a fixture)

SEED = 3


def _write_base(root: Path) -> Path:
    # With both heightmap copies, so that their schema rules are mutated too.
    b = example_bundle(seed=SEED)
    b.terrain.heightmap_copies = ("png16", "exr32f")
    write_bundle(b, root)
    return root


@lru_cache(maxsize=None)
def _corpus() -> tuple[tuple[Mutation, ...], tuple[str, ...]]:
    with tempfile.TemporaryDirectory() as tmp:
        base = _write_base(Path(tmp) / "b")
        out, skipped = [], []
        for document in ("manifest.json", "placements.json"):
            doc = json.loads((base / document).read_text("utf-8"))
            found, large = mutations(document, doc)
            out += found
            skipped += large
    return tuple(out), tuple(skipped)


MUTATIONS = {m.name: m for m in _corpus()[0]}


def _replace(root: Path, rel: str, data: bytes) -> None:
    # The copy's files are hard links to the base bundle's: unlink before writing.
    (root / rel).unlink()
    (root / rel).write_bytes(data)


def _apply(base: Path, root: Path, m: Mutation) -> None:
    shutil.copytree(base, root, copy_function=os.link)
    doc = m.apply(json.loads((base / m.document).read_text("utf-8")))
    data = json.dumps(doc).encode()
    _replace(root, m.document, data)
    if m.document != "manifest.json":
        manifest = json.loads((base / "manifest.json").read_text("utf-8"))
        manifest["files"][m.document] = {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)}
        _replace(root, "manifest.json", json.dumps(manifest).encode())


def _csharp_problems(build: Path, roots: list[Path]) -> dict[str, list[dict]]:
    out = {}
    for i in range(0, len(roots), 100):
        chunk = [str(r) for r in roots[i:i + 100]]
        proc = subprocess.run(["mono", str(build / "sketch2scene-tool.exe"), "validate-each", *chunk],
                              capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr
        for line in proc.stdout.splitlines():
            doc = json.loads(line)
            out[doc["bundle"]] = doc["problems"] if "problems" in doc else [{"code": "CRASH", "message": doc["crash"], "pointer": None}]
    return out


@pytest.fixture(scope="module")
def results(build, tmp_path_factory):  # noqa: F811
    """name -> (Python problems, C# problems) for every mutation."""
    tmp = tmp_path_factory.mktemp("mutations")
    base = _write_base(tmp / "base")
    roots = {}
    for i, (name, m) in enumerate(MUTATIONS.items()):
        roots[name] = tmp / f"m{i:04d}"
        _apply(base, roots[name], m)
    cs = _csharp_problems(build, list(roots.values()))
    return {name: (validate_bundle(root), cs[str(root)]) for name, root in roots.items()}


def test_the_walk_covers_every_keyword_the_schemas_use():
    used = set()

    def visit(schema):  # schema nodes only, not the property names under properties/$defs
        if not isinstance(schema, dict):
            return
        used.update(schema)
        for key, value in schema.items():
            if key in ("properties", "$defs"):
                for sub in value.values():
                    visit(sub)
            elif key == "allOf":
                for sub in value:
                    visit(sub)
            elif isinstance(value, dict):
                visit(value)
    for file in embedded.EMBEDDED.values():
        visit(json.loads((embedded.schemas_dir() / file).read_text("utf-8")))
    keywords = used & {"type", "const", "enum", "pattern", "minLength", "maxLength", "minimum", "maximum", "exclusiveMinimum",
                       "exclusiveMaximum", "minItems", "maxItems", "required", "additionalProperties", "propertyNames",
                       "maxProperties", "minProperties", "then", "else", "uniqueItems", "format", "multipleOf", "oneOf", "anyOf",
                       "not", "contains", "prefixItems", "dependentRequired", "patternProperties"}
    mutated = {m.keyword for m in MUTATIONS.values()}
    # maxProperties (files: 200,000 entries) is only exceeded in the C# unit tests.
    assert keywords - {"maxProperties"} <= mutated, keywords - mutated
    assert {"unique", "valid"} <= mutated


def test_only_the_huge_limits_are_left_unmutated():
    assert set(_corpus()[1]) == {"manifest.json /files maxProperties", "placements.json /prefabs maxItems",
                                 "placements.json /trees maxItems"}


def test_the_corpus_has_the_rules_the_issue_names():
    names = set(MUTATIONS)
    for name in ["manifest.json /terrain/layers/*/name pattern 'sub/dir'", "manifest.json /terrain/layers/*/name pattern 'a:b*?'",
                 "manifest.json /terrain/layers/*/metallic maximum above", "manifest.json /terrain/layers/*/tile_size/* exclusiveMinimum at",
                 "manifest.json /terrain/layers/*/name unique same", "manifest.json /terrain/layers/*/name unique case",
                 "manifest.json /terrain/layers/* additionalProperties", "placements.json /trees/*/color/* maximum above",
                 "manifest.json /details/* then render_mode='mesh'", "manifest.json /generator/version valid 2024-05-01T12:00:00"]:
        assert name in names, name
    assert len(MUTATIONS) > 150


@pytest.mark.parametrize("name", sorted(MUTATIONS))
def test_both_validators_agree(results, name):
    m = MUTATIONS[name]
    py, cs = results[name]
    py_codes = {p.code for p in py if p.is_error}
    cs_codes = {p["code"] for p in cs if "-E" in p["code"]}
    if m.valid:
        assert py_codes == set() and cs_codes == set(), ([p.format() for p in py], cs)
        return
    assert py_codes, f"the mutation breaks no rule: {name}"
    assert cs_codes == py_codes, ([p.format() for p in py], cs)
    # Each reports the broken rule where it was broken.
    assert m.pointer in {p.pointer for p in py}, ([p.format() for p in py], m.pointer)
    assert m.pointer in {p["pointer"] for p in cs}, (cs, m.pointer)


def test_the_embedded_schemas_are_the_schemas():
    assert (PKG / embedded.TARGET).read_text("utf-8") == embedded.schemas_csharp(), "run `make unity-meta`"


def _tool_problems(build: Path, root: Path) -> list[dict]:  # noqa: F811
    return _csharp_problems(build, [root])[str(root)]


def test_both_ignore_the_meta_files_unity_writes_and_nothing_else(build, tmp_path):  # noqa: F811
    from tests.bundle.validate.test_unity_rules import META, _add_unity_metas

    root = _write_base(tmp_path / "Assets" / "bundle")
    assert _add_unity_metas(root) > 15
    assert validate_bundle(root) == [] and _tool_problems(build, root) == []
    (root / "terrain" / "notes.txt").write_text("left over")
    (root / "ghost.png.meta").write_text(META)
    py = sorted((p.code, p.file) for p in validate_bundle(root))
    cs = sorted((p["code"], p["file"]) for p in _tool_problems(build, root))
    assert py == cs == [("S2S-E016", "ghost.png.meta"), ("S2S-E016", "terrain/notes.txt")]


def test_a_date_like_version_stays_a_string(build, tmp_path):  # noqa: F811
    root = _write_base(tmp_path / "b")
    manifest = json.loads((root / "manifest.json").read_text())
    manifest["generator"]["version"] = "2024-05-01T12:00:00"
    (root / "manifest.json").write_text(json.dumps(manifest))
    assert _tool_problems(build, root) == []
    proc = subprocess.run(["mono", str(build / "sketch2scene-tool.exe"), "summary", str(root)], capture_output=True, text=True, timeout=600)
    assert json.loads(proc.stdout)["generator"].endswith(" 2024-05-01T12:00:00")


@pytest.mark.parametrize("field", ["level", "alphamap_resolution"])
@pytest.mark.parametrize("literal", ["1e400", "-1e400", "1" * 400 + ".5"])
def test_a_number_beyond_the_double_range_is_non_finite_in_both(build, tmp_path, literal, field):  # noqa: F811
    root = _write_base(tmp_path / "b")
    text = (root / "manifest.json").read_text()
    value = re.search(rf'"{field}": (-?[0-9.e+-]+)', text)
    (root / "manifest.json").write_text(text[:value.start(1)] + literal + text[value.end(1):])
    py = {p.code for p in validate_bundle(root)}
    cs = {p["code"] for p in _tool_problems(build, root)}
    assert py == cs == {"S2S-E051"}
