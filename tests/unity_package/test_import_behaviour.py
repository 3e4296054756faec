"""The Unity package's Editor layer run, not only compiled: TerrainBuilder against the
behaving Unity stubs (unity_package/Tests~/UnityStubs: Unity's rules for alphamaps,
detail resolution, 16-bit meshes, tree prototypes, undo, the asset database; a model
of glTFast's importer) on bundles the Python compiler writes here. Each NUnit test is
reported as its own pytest case."""
from __future__ import annotations

import dataclasses
import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from sketch2scene.assets import procedural
from sketch2scene.bundle.model import Asset, DetailLayer, TreePrototype, WaterBody
from sketch2scene.bundle.writer import write_bundle
from sketch2scene.examples import example_bundle

PKG = Path(__file__).resolve().parents[2] / "unity_package"
STUBS = PKG / "Tests~" / "UnityStubs"
MONO_HINT = "install Debian's Mono: apt-get install mono-mcs mono-runtime nunit-console libnunit-cil-dev libnewtonsoft-json-cil-dev"
NEWTONSOFT = ("/usr/lib/cli/Newtonsoft.Json-5.0/Newtonsoft.Json.dll",
              "/usr/lib/mono/gac/Newtonsoft.Json/6.0.0.0__b9a188c8922137c6/Newtonsoft.Json.dll")
NUNIT = ("/usr/lib/cli/nunit.framework-2.6.3/nunit.framework.dll",)
# Tests/Editor files compiled with the stub-backed tests: the Unity-only test (it runs
# here on the stubs) and what it needs (CoreTests' TinyBundle); only the fixtures in
# RUN are run (the pure core's own suite runs in test_csharp.py).
UNITY_ONLY_TESTS = [str(PKG / "Tests" / "Editor" / f) for f in ("CoreTests.cs", "TerrainDataTests.cs", "PolygonTests.cs")]
RUN = "Sketch2Scene.StubTests,Sketch2Scene.Tests.TerrainDataTests,Sketch2Scene.Tests.PolygonTests"


def _find(candidates: tuple[str, ...]) -> str:
    found = next((c for c in candidates if Path(c).is_file()), None)
    assert found, f"{candidates[0]} not found ({MONO_HINT})"
    return found


def _mcs(*args: str) -> None:
    proc = subprocess.run(["mcs", "-nologo", *args], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def build_stub_tests(out: Path) -> Path:
    """Compiles the core, the behaving stubs, the Editor layer against them, and the
    stub-backed tests (with the Unity-only test of Tests/Editor and the sample)."""
    for t in ("mcs", "mono", "nunit-console"):
        assert shutil.which(t), f"{t} not found: {MONO_HINT}"
    nj, nu = _find(NEWTONSOFT), _find(NUNIT)
    shutil.copy(nj, out / "Newtonsoft.Json.dll")
    shutil.copy(nu, out / "nunit.framework.dll")
    cs = lambda d: sorted(map(str, d.glob("*.cs")))  # noqa: E731
    _mcs("-warnaserror+", "-target:library", f"-out:{out}/Sketch2Scene.Runtime.dll", f"-r:{nj}", *cs(PKG / "Runtime" / "Core"))
    _mcs("-target:library", f"-out:{out}/UnityStubs.dll", str(STUBS / "UnityApi.cs"))
    _mcs("-warnaserror+", "-target:library", f"-out:{out}/Sketch2Scene.Editor.dll", f"-r:{out}/Sketch2Scene.Runtime.dll",
         f"-r:{out}/UnityStubs.dll", f"-r:{nj}", *cs(PKG / "Editor"))
    # The assembly name is the one UnityApi.cs gives InternalsVisibleTo.
    _mcs("-target:library", "-define:UNITY_2022_3_OR_NEWER", "-define:UNITY_EDITOR", f"-out:{out}/Sketch2Scene.StubTests.dll",
         f"-r:{out}/Sketch2Scene.Runtime.dll", f"-r:{out}/UnityStubs.dll", f"-r:{out}/Sketch2Scene.Editor.dll", f"-r:{nj}", f"-r:{nu}",
         *cs(STUBS / "Tests"), *UNITY_ONLY_TESTS, *cs(PKG / "Samples~" / "ImportDemo"))
    return out / "Sketch2Scene.StubTests.dll"


# ---------------------------------------------------------------------------- bundles


def _with_compiler_trees_and_details(bundle, seed: int):
    """The example bundle with the compiler's procedural trees (several primitives
    each), a mesh detail layer (the compiler's pebble) at a resolution Unity would
    truncate at 128 per patch, and tree colours where rounding and truncation differ."""
    rng = np.random.default_rng(seed)
    species = ["broadleaf", "conifer", "palm"]
    for s in species:
        path = f"assets/tree_{s}.glb"
        bundle.blobs[path] = procedural.tree(s)
        bundle.assets.append(Asset(f"tree_{s}", path, "tree", (-2, 0, -2), (2, 8, 2)))
        bundle.tree_prototypes.append(TreePrototype(f"tree_{s}", f"tree_{s}", 0.1))
    bundle.trees = [dataclasses.replace(t, prototype=(["tree"] + [f"tree_{s}" for s in species])[k % 4], color_srgb=(0.85, 1.0, 0.5))
                    for k, t in enumerate(bundle.trees)]
    bundle.blobs["assets/pebble.glb"] = procedural.pebble()
    bundle.assets.append(Asset("pebble", "assets/pebble.glb", "detail", (-0.15, 0, -0.15), (0.15, 0.1, 0.15)))
    density = np.clip(rng.poisson(2.0, size=(200, 200)), 0, 16).astype(np.uint8)
    bundle.details.append(DetailLayer("pebbles", "rock", "mesh", density, asset="pebble"))
    return bundle


def _big_water():
    b = example_bundle(resolution=33, n_layers=1, n_prefabs=0, n_trees=0, with_details=False, with_water=False, seed=7)
    n = 70_000
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    b.water.append(WaterBody("lake", 8.0, [(float(40 * np.cos(t)), float(30 * np.sin(t))) for t in a], area_m2=float(np.pi * 1200)))
    return b


@pytest.fixture(scope="module")
def bundles(tmp_path_factory, small_scene) -> Path:
    from sketch2scene.cli import main

    root = tmp_path_factory.mktemp("import-bundles")
    write_bundle(_with_compiler_trees_and_details(example_bundle(seed=1, n_layers=2), 1), root / "a")
    shutil.copytree(root / "a", root / "a_renamed" / "copy")
    # Another bundle for the same folder: fewer layers, no details, no water, one tree kind.
    b = example_bundle(seed=2, n_layers=1, n_prefabs=1, n_trees=5, with_details=False, with_water=False, size_m=(96.0, 30.0, 64.0))
    write_bundle(b, root / "b")
    # For undo: everything of "a" again (same assets), other terrain, more layers.
    write_bundle(_with_compiler_trees_and_details(example_bundle(seed=3, n_layers=4, size_m=(160.0, 25.0, 120.0)), 3), root / "b_undo")
    write_bundle(example_bundle(seed=5, n_layers=2), root / "island_x" / "island")
    write_bundle(example_bundle(seed=6, n_layers=3), root / "island_y" / "island")
    write_bundle(_big_water(), root / "bigwater")
    assert main(["compile", str(small_scene), "-o", str(root / "compiled"), "--quiet"]) == 0
    _write_worlds(root)
    return root


def _write_worlds(root: Path) -> None:
    """A 2 x 2 world, and the same world with one tile's interior heights changed
    (edges kept, so it is still a valid world)."""
    from sketch2scene.bundle import tiles as T

    spec, tiles = T.split_bundle(example_bundle(seed=8, n_layers=2, n_trees=24, n_prefabs=2), (2, 2))
    for name in ("world", "world_tile_changed"):
        if name == "world_tile_changed":
            tiles[3].heights = tiles[3].heights.copy()
            tiles[3].heights[1:-1, 1:-1] = 65535 - tiles[3].heights[1:-1, 1:-1]
        build = T.open_build(root / name)
        T.write_world(build, spec, [T.write_tile(build, spec, t) for t in tiles], target=root / name)


@pytest.fixture(scope="module")
def nunit_results(tmp_path_factory, bundles) -> dict[str, tuple[str, str]]:
    out = tmp_path_factory.mktemp("stub-tests")
    dll = build_stub_tests(out)
    env = dict(os.environ, S2S_TEST_BUNDLES=str(bundles))
    proc = subprocess.run(["nunit-console", "-nologo", "-noshadow", str(dll), f"-run={RUN}", f"-xml={out}/results.xml"],
                          capture_output=True, text=True, cwd=out, timeout=1200, env=env)
    assert (out / "results.xml").is_file(), proc.stdout + proc.stderr
    results = {}
    for case in ET.parse(out / "results.xml").iter("test-case"):
        failure = case.find("failure/message")
        results[case.get("name")] = (case.get("result"), "" if failure is None else failure.text or "")
    assert results, proc.stdout
    return results


# The NUnit tests this file vouches for; any other test in the assembly must pass too.
EXPECTED = [
    "StubRulesTests.SetAlphamapsThrowsWhenTheLayerCountDiffers",
    "StubRulesTests.SetDetailResolutionKeepsWholePatches",
    "StubRulesTests.MeshesOverSixteenBitIndicesNeedUInt32",
    "StubRulesTests.TreesWithoutALodGroupDrawTheRootRendererOnlyAndIgnoreRotation",
    "StubRulesTests.ColorToColor32Rounds",
    "StubRulesTests.DetailModesFollowThePipelinesShaders",
    "StubRulesTests.UndoRevertsRecordedObjectsOnlyAndTerrainDataLeavesTheSplatToItsTextures",
    "StubRulesTests.CreateAssetOverAnExistingAssetReplacesTheObject",
    "ImportBehaviourTests.EveryTreePrototypeDrawsAllItsPrimitivesAndItsRotation",
    "ImportBehaviourTests.AModelGltfastDidNotImportLeavesOutItsTreesOnly",
    "ImportBehaviourTests.TreeColoursAreRoundedToBytes",
    "ImportBehaviourTests.DetailsRenderInEveryPipeline",
    "ImportBehaviourTests.DetailLayersKeepTheirDensityAtTheTerrainsOneResolution",
    "ImportBehaviourTests.TheDetailResolutionIsAMultipleOfThePatch",
    "ImportBehaviourTests.ResamplingKeepsInstancesPerArea",
    "ImportBehaviourTests.WaterIsTransparentWithAShaderOfTheActivePipelineAndSaved",
    "ImportBehaviourTests.OutlinesBeyondSixteenBitIndicesGetThirtyTwoBitIndices",
    "ImportBehaviourTests.ASecondImportOfTheSameBundleLeavesTheSameAssetsAndObjects",
    "ImportBehaviourTests.ImportingAnotherBundleIntoTheFolderLeavesWhatAFreshImportWould",
    "ImportBehaviourTests.BundlesAreKnownByTheirManifestNotTheirFolderName",
    "ImportBehaviourTests.OneUndoRestoresThePreviousImportWhole",
    "ImportBehaviourTests.UndoingAFirstImportRemovesItsObjects",
    "ImportBehaviourTests.MenuPathsHaveNoStraySubmenus",
    "WorldImportTests.AWorldBecomesATerrainGroupWithOneTerrainPerTile",
    "WorldImportTests.NeighboursAreWiredLeftTopRightBottomWithTopNorth",
    "WorldImportTests.SharedEdgesHaveEqualHeightsInNeighbouringTerrains",
    "WorldImportTests.AReimportRebuildsOnlyTheTileWhoseFilesChanged",
    "WorldImportTests.AWorldAfterASingleTerrainInTheSameFolderReplacesItsTerrain",
    "TerrainDataTests.HeightsAndAlphamapsKeepTheBundleAxisOrder",
    "PolygonTests.ConvexOutlineOfTheValidatorsMaximumSize",
    "PolygonTests.ConcaveOutlinesInEitherOrientation",
    "PolygonTests.DenseWigglyOutline",
    "PolygonTests.DegenerateInputEnds",
]


def _cases(results: dict, test: str) -> dict:
    pattern = re.compile(r"(^|\.)" + re.escape(test) + r"(\(.*\))?$")
    return {name: r for name, r in results.items() if pattern.search(name)}


@pytest.mark.parametrize("test", EXPECTED)
def test_stub_backed_editor_test_passes(nunit_results, test):
    cases = _cases(nunit_results, test)
    assert cases, f"{test} did not run"
    failed = {name: msg for name, (result, msg) in cases.items() if result != "Success"}
    assert not failed, failed


def test_every_stub_backed_test_passes(nunit_results):
    failed = {name: msg for name, (result, msg) in nunit_results.items() if result != "Success"}
    assert not failed, failed
    assert len(nunit_results) >= len(EXPECTED)


def test_the_fixture_trees_are_multi_primitive_compiler_output(bundles):
    """The tree test means something: the compiler's .glb trees have several primitives
    with their own accessors (glTFast 6.0.1 makes a child object of each further one)."""
    import pygltflib

    for s in ("broadleaf", "conifer", "palm"):
        g = pygltflib.GLTF2.load_from_bytes((bundles / "a" / "assets" / f"tree_{s}.glb").read_bytes())
        prims = g.meshes[0].primitives
        assert len(prims) >= 2
        assert len({p.attributes.POSITION for p in prims}) == len(prims)
