"""The C# package, checked without a Unity Editor: the pure core and its NUnit tests
built with Mono's mcs and run with nunit-console; the Editor layer compiled against
a compile-only description of the Unity API it uses; and the C# reader compared with
the Python reader on the same bundles (summaries and validation codes)."""
from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from sketch2scene.bundle.reader import read_bundle
from sketch2scene.bundle.writer import write_bundle
from sketch2scene.examples import example_bundle
from sketch2scene.summary import bundle_summary
from sketch2scene.bundle.validate import validate_bundle
from tests.bundle.validate.test_rules import CASES, HARDENING_CASES

PKG = Path(__file__).resolve().parents[2] / "unity_package"
MONO_HINT = "install Debian's Mono: apt-get install mono-mcs mono-runtime nunit-console libnunit-cil-dev libnewtonsoft-json-cil-dev"


def _find(name: str, *candidates: str) -> str:
    for c in candidates:
        if Path(c).is_file():
            return c
    pytest.fail(f"{name} not found ({MONO_HINT})")


@pytest.fixture(scope="session")
def build(tmp_path_factory) -> Path:
    for tool in ("mcs", "mono", "nunit-console"):
        assert shutil.which(tool), f"{tool} not found: {MONO_HINT}"
    out = tmp_path_factory.mktemp("csharp")
    nj = _find("Newtonsoft.Json.dll", "/usr/lib/cli/Newtonsoft.Json-5.0/Newtonsoft.Json.dll",
               "/usr/lib/mono/gac/Newtonsoft.Json/6.0.0.0__b9a188c8922137c6/Newtonsoft.Json.dll")
    nu = _find("nunit.framework.dll", "/usr/lib/cli/nunit.framework-2.6.3/nunit.framework.dll")
    shutil.copy(nj, out / "Newtonsoft.Json.dll")
    shutil.copy(nu, out / "nunit.framework.dll")

    def mcs(*args: str) -> None:
        proc = subprocess.run(["mcs", "-nologo", *args], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stdout + proc.stderr

    runtime = sorted(map(str, (PKG / "Runtime" / "Core").glob("*.cs")))
    mcs("-warnaserror+", "-target:library", f"-out:{out}/Sketch2Scene.Runtime.dll", f"-r:{nj}", *runtime)
    mcs("-target:library", f"-out:{out}/UnityStubs.dll", str(PKG / "Tests~" / "UnityStubs" / "UnityApi.cs"))
    mcs("-warnaserror+", "-target:library", f"-out:{out}/Sketch2Scene.Editor.dll", f"-r:{out}/Sketch2Scene.Runtime.dll",
        f"-r:{out}/UnityStubs.dll", f"-r:{nj}", *sorted(map(str, (PKG / "Editor").glob("*.cs"))))
    mcs("-target:library", f"-out:{out}/Sketch2Scene.Tests.dll", f"-r:{out}/Sketch2Scene.Runtime.dll", f"-r:{nj}", f"-r:{nu}",
        *sorted(map(str, (PKG / "Tests" / "Editor").glob("*.cs"))))
    # The Unity-only tests, type-checked against the Unity API description (not run).
    mcs("-target:library", "-define:UNITY_2022_3_OR_NEWER", f"-out:{out}/Sketch2Scene.UnityTests.dll", f"-r:{out}/Sketch2Scene.Runtime.dll",
        f"-r:{out}/UnityStubs.dll", f"-r:{nj}", f"-r:{nu}", *sorted(map(str, (PKG / "Tests" / "Editor").glob("*.cs"))))
    mcs(f"-out:{out}/sketch2scene-tool.exe", f"-r:{out}/Sketch2Scene.Runtime.dll", f"-r:{nj}", str(PKG / "Tools~" / "Sketch2SceneTool.cs"))
    return out


def tool(build: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["mono", str(build / "sketch2scene-tool.exe"), *args], capture_output=True, text=True, timeout=600)


def test_nunit_suite_passes(build):
    proc = subprocess.run(["nunit-console", "-nologo", "-noshadow", str(build / "Sketch2Scene.Tests.dll")],
                          capture_output=True, text=True, cwd=build, timeout=600)
    m = re.search(r"Tests run: (\d+), Errors: (\d+), Failures: (\d+)", proc.stdout)
    assert m, proc.stdout + proc.stderr
    run, errors, failures = map(int, m.groups())
    assert run >= 10 and errors == 0 and failures == 0, proc.stdout
    assert proc.returncode == 0


def test_editor_layer_compile_checks_against_the_unity_api(build, tmp_path):
    # The build fixture compiled it; prove a wrong member name is caught.
    bad = tmp_path / "Bad.cs"
    bad.write_text("using UnityEngine; class Bad { void F(TerrainData d) { d.heightMapResolution = 33; } }")
    proc = subprocess.run(["mcs", "-nologo", "-target:library", f"-out:{tmp_path}/bad.dll", f"-r:{build}/UnityStubs.dll", str(bad)],
                          capture_output=True, text=True)
    assert proc.returncode != 0 and "heightMapResolution" in proc.stdout + proc.stderr


def _compare(build: Path, root: Path) -> None:
    proc = tool(build, "summary", str(root))
    assert proc.returncode == 0, proc.stderr
    cs = json.loads(proc.stdout)
    py = bundle_summary(read_bundle(root))
    for key in ("heightmap_resolution", "alphamap_resolution", "heights_sha256", "splat_sha256", "trees", "prefabs",
                "water_bodies", "assets", "tree_prototypes", "details", "generator"):
        assert cs[key] == py[key], key
    assert cs["layers"] == len(py["layers"])
    for key in ("first_prefab", "last_prefab", "first_tree", "last_tree"):
        if py[key] is None:
            assert cs[key] is None, key
        else:
            assert cs[key] == pytest.approx(py[key], abs=1e-4), key


@pytest.mark.parametrize("kwargs", [
    dict(resolution=33, n_layers=1),
    dict(resolution=129, n_layers=9),
    dict(resolution=65, n_layers=4, n_prefabs=0, n_trees=0, with_details=False, with_water=False),
    dict(resolution=4097, n_layers=2, n_prefabs=3, n_trees=5, with_details=False),
], ids=["r33-l1", "r129-l9", "no-objects", "r4097-l2"])
def test_csharp_reader_matches_python(build, tmp_path, kwargs):
    write_bundle(example_bundle(seed=4, **kwargs), tmp_path / "b")
    _compare(build, tmp_path / "b")


def test_csharp_reader_matches_python_on_a_compiled_scene(build, small_scene, tmp_path):
    from sketch2scene.cli import main

    assert main(["compile", str(small_scene), "-o", str(tmp_path / "b")]) == 0
    _compare(build, tmp_path / "b")
    assert tool(build, "validate", str(tmp_path / "b")).returncode == 0


@pytest.mark.parametrize("code", sorted({**CASES, **HARDENING_CASES}))
def test_csharp_validator_reports_the_same_code(build, tmp_path, code):
    root = tmp_path / "bundle"
    write_bundle(example_bundle(seed=3), root)
    {**CASES, **HARDENING_CASES}[code](root)
    proc = tool(build, "validate", str(root), "--json")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    codes = {p["code"] for p in json.loads(proc.stdout)["problems"]}
    # The same codes, not only the one the case is for.
    assert code in codes and codes == {p.code for p in validate_bundle(root)}, (code, codes)


def test_csharp_reads_and_validates_heightmap_copies(build, tmp_path):
    """Both copies valid in C# too; a PNG16 one code off is found by decoding it."""
    from tests.bundle.validate.test_rules import _png16_bumped

    b = example_bundle(seed=4, resolution=33, n_layers=2)
    b.terrain.heightmap_copies = ("png16", "exr32f")
    write_bundle(b, tmp_path / "b")
    _compare(build, tmp_path / "b")
    assert tool(build, "validate", str(tmp_path / "b")).returncode == 0, tool(build, "validate", str(tmp_path / "b")).stdout
    _png16_bumped(tmp_path / "b")
    proc = tool(build, "validate", str(tmp_path / "b"), "--json")
    assert {p["code"] for p in json.loads(proc.stdout)["problems"]} == {"S2S-E026"}


def test_usage_error_exits_2(build):
    assert tool(build, "frobnicate").returncode == 2


@pytest.mark.parametrize("kind", ["fifo", "folder", "dev-zero-link", "unlisted-fifo", "link-to-etc", "deep"])
def test_csharp_refuses_special_files_and_links_like_python(build, tmp_path, kind):
    import os

    root = tmp_path / "bundle"
    write_bundle(example_bundle(seed=3), root)
    if kind in ("fifo", "folder", "dev-zero-link"):
        (root / "manifest.json").unlink()
        {"fifo": lambda p: os.mkfifo(p), "folder": lambda p: p.mkdir(),
         "dev-zero-link": lambda p: os.symlink("/dev/zero", p)}[kind](root / "manifest.json")
    elif kind == "unlisted-fifo":
        os.mkfifo(root / "pipe")
    elif kind == "link-to-etc":
        os.symlink("/etc", root / "etc")
    else:
        (root / "/".join(["d"] * 40)).mkdir(parents=True)
    proc = tool(build, "validate", str(root), "--json")  # a FIFO opened for reading would hang here
    assert proc.returncode == 1, proc.stdout + proc.stderr
    codes = {p["code"] for p in json.loads(proc.stdout)["problems"]}
    assert codes == {p.code for p in validate_bundle(root)}, (kind, codes)
