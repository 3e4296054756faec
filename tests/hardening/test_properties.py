"""Property-based tests (hypothesis) and time-boxed fuzzing of the loaders and the
validator: whatever the input, the answer is a result or an S2SError with a code,
never another exception."""
from __future__ import annotations

import json
import random
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from sketch2scene.bundle.reader import read_bundle
from sketch2scene.bundle.writer import serialize, write_bundle
from sketch2scene.errors import S2SError
from sketch2scene.examples import example_bundle
from sketch2scene.scene.loader import load_scene
from sketch2scene.scene.objects_loader import load_instances
from sketch2scene.bundle.validate import validate_bundle


def rle_counts_list(mask: np.ndarray) -> list[int]:
    """COCO's uncompressed RLE counts of a bool (H, W) mask, by its definition
    (column-major runs, starting with a run of zeros): the loader's list input."""
    flat = mask.T.reshape(-1)
    change = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    runs = np.diff(np.concatenate([[0], change, [flat.size]])).tolist()
    return [0] + runs if flat.size and flat[0] else runs


FUZZ = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


@given(arrays(bool, st.tuples(st.integers(1, 24), st.integers(1, 24))))
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_rle_round_trip(tmp_path_factory, mask):
    d = tmp_path_factory.mktemp("rle")
    seg = {"size": list(mask.shape), "counts": rle_counts_list(mask)}
    (d / "objects.json").write_text(json.dumps({"instances": [{"id": 1, "category": "house", "segmentation": seg}]}))
    inst, problems = load_instances(d / "objects.json", d, mask.shape)
    if mask.any():
        assert not problems and np.array_equal(inst[0].mask, mask)
    else:
        assert not inst and problems[0].code == "S2S-E113"


@given(st.lists(st.tuples(st.floats(-5, 45), st.floats(-5, 45)), min_size=3, max_size=12))
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_polygon_decoder_never_fails_and_stays_in_the_image(tmp_path_factory, pts):
    d = tmp_path_factory.mktemp("poly")
    seg = [[v for p in pts for v in p]]
    (d / "objects.json").write_text(json.dumps({"instances": [{"id": 1, "category": "house", "segmentation": seg}]}))
    inst, problems = load_instances(d / "objects.json", d, (40, 40))
    assert len(inst) + len(problems) == 1
    if inst:
        assert inst[0].mask.shape == (40, 40) and inst[0].mask.any()


@given(st.integers(0, 3), st.sampled_from([33, 65]), st.integers(1, 9), st.integers(0, 4), st.integers(0, 20), st.booleans(), st.booleans())
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_manifest_reader_round_trips_any_model(tmp_path_factory, seed, r, layers, prefabs, trees, details, water):
    d = tmp_path_factory.mktemp("rt") / "b"
    model = example_bundle(seed=seed, resolution=r, n_layers=layers, n_prefabs=prefabs, n_trees=trees,
                           with_details=details, with_water=water)
    files = write_bundle(model, d)
    assert validate_bundle(d) == []
    assert serialize(read_bundle(d)) == files


@pytest.fixture(scope="module")
def good_bundle(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("fuzz") / "b"
    write_bundle(example_bundle(seed=9), d)
    return d


@given(st.data())
@FUZZ
def test_validator_fuzz_byte_flips(good_bundle, tmp_path_factory, data):
    d = tmp_path_factory.mktemp("flip") / "b"
    shutil.copytree(good_bundle, d)
    files = sorted(p for p in d.rglob("*") if p.is_file())
    target = data.draw(st.sampled_from(files))
    raw = bytearray(target.read_bytes())
    for _ in range(data.draw(st.integers(1, 8))):
        i = data.draw(st.integers(0, len(raw) - 1))
        raw[i] = data.draw(st.integers(0, 255))
    if data.draw(st.booleans()):
        raw = raw[: data.draw(st.integers(0, len(raw)))]
    target.write_bytes(bytes(raw))
    problems = validate_bundle(d)  # must not raise
    assert all(p.code.startswith("S2S-") for p in problems)


def _mutate(value, rnd: random.Random):
    """Replace a random leaf of a JSON document with a hostile value."""
    hostile = [None, -1, 0, 1e308, "", "../../x", [], {}, True, "x" * 1000, -1e-300, [1, 2], {"a": None}]
    if isinstance(value, dict) and value:
        k = rnd.choice(sorted(value))
        if rnd.random() < 0.3:
            value.pop(k)
        else:
            value[k] = _mutate(value[k], rnd)
        return value
    if isinstance(value, list) and value:
        i = rnd.randrange(len(value))
        value[i] = _mutate(value[i], rnd)
        return value
    return rnd.choice(hostile)


@given(st.integers(0, 2**31))
@FUZZ
def test_scene_loader_fuzz(small_scene, tmp_path_factory, seed):
    d = tmp_path_factory.mktemp("scenefuzz") / "s"
    shutil.copytree(small_scene, d)
    rnd = random.Random(seed)
    doc = json.loads((d / "scene.json").read_text())
    for _ in range(rnd.randint(1, 3)):
        doc = _mutate(doc, rnd)
    (d / "scene.json").write_text(json.dumps(doc))
    try:
        load_scene(d)
    except S2SError as exc:
        assert exc.problems and all(p.code.startswith("S2S-E") for p in exc.problems)
