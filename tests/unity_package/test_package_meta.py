"""Every file and folder of the Unity package has its .meta (Unity ignores assets
without one in an immutable git/tarball package), with a stable, unique GUID and the
importer Unity uses for its kind; nothing inside `~` folders has one."""
from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from sketch2scene.upm import meta

PKG = Path(__file__).resolve().parents[2] / "unity_package"
META_RE = re.compile(r"^fileFormatVersion: 2\nguid: [0-9a-f]{32}\n(folderAsset: yes\n)?[A-Za-z]+Importer:\n")


@pytest.fixture
def pkg(tmp_path) -> Path:
    return Path(shutil.copytree(PKG, tmp_path / "com.example", ignore=shutil.ignore_patterns("__pycache__")))


def test_the_package_has_every_meta_and_nothing_stale():
    problems = meta.check(PKG)
    assert problems == [], "\n".join(p.format() for p in problems) + "\nrun `make unity-meta`"


def test_every_asset_and_folder_is_covered():
    metas = set(meta.present(PKG))
    for path in PKG.rglob("*"):
        rel = path.relative_to(PKG)
        if any(meta.hidden(part) for part in rel.parts) or path.suffix == ".meta":
            continue
        assert f"{rel.as_posix()}.meta" in metas, rel
    # The layout Unity needs at least: the manifest, each assembly and its folders.
    for rel in ("package.json.meta", "Runtime.meta", "Runtime/Core.meta", "Runtime/Sketch2Scene.Runtime.asmdef.meta",
                "Editor.meta", "Editor/Sketch2Scene.Editor.asmdef.meta", "Tests/Editor/Sketch2Scene.Tests.Editor.asmdef.meta"):
        assert rel in metas, rel


def test_no_meta_inside_folders_unity_ignores():
    for rel in meta.present(PKG):
        assert not any(part.endswith("~") or part.startswith(".") for part in Path(rel).parts[:-1]), rel


def test_guids_are_unique_and_the_format_is_unitys():
    guids = {}
    for rel in meta.present(PKG):
        text = (PKG / rel).read_text()
        assert META_RE.match(text), rel
        guid = re.search(r"^guid: (\w+)$", text, re.M).group(1)
        assert guid not in guids, (rel, guids.get(guid))
        guids[guid] = rel


@pytest.mark.parametrize("rel, is_dir, importer", [
    ("Runtime", True, "folderAsset: yes\nDefaultImporter:"),
    ("Runtime/Core/Bundle.cs", False, "MonoImporter:\n  externalObjects: {}\n  serializedVersion: 2"),
    ("Runtime/Sketch2Scene.Runtime.asmdef", False, "AssemblyDefinitionImporter:"),
    ("README.md", False, "TextScriptImporter:"),
    ("Data/x.json", False, "TextScriptImporter:"),
    ("package.json", False, "PackageManifestImporter:"),
    ("LICENSE", False, "DefaultImporter:"),
])
def test_importer_per_kind(rel, is_dir, importer):
    text = meta.meta_text(rel, is_dir, "0" * 32)
    assert text.startswith("fileFormatVersion: 2\nguid: " + "0" * 32 + "\n" + importer)
    assert text.endswith("  assetBundleVariant: \n")


def test_kinds_with_importer_settings_are_refused():
    with pytest.raises(ValueError, match=r"\.png"):
        meta.meta_text("Textures/a.png", False, "0" * 32)


def test_guid_depends_on_package_and_path_only(pkg):
    assert meta.expected(pkg) == meta.expected(PKG)  # another folder, same GUIDs
    a = meta.guid_for("com.sketch2scene.importer", "Runtime/Core/Bundle.cs")
    assert re.fullmatch(r"[0-9a-f]{32}", a)
    assert a != meta.guid_for("com.sketch2scene.importer", "Runtime/Core/Png.cs")
    assert a != meta.guid_for("com.other", "Runtime/Core/Bundle.cs")


def _kinds(root):
    return {(p.path, p.kind) for p in meta.check(root)}


def test_missing_meta_is_reported(pkg):
    (pkg / "Runtime/Core/Png.cs.meta").unlink()
    (pkg / "Runtime/Core/New.cs").write_text("class New {}")
    (pkg / "Runtime/Extra").mkdir()
    (pkg / "Runtime/Extra/A.cs").write_text("class A {}")
    assert _kinds(pkg) == {("Runtime/Core/Png.cs.meta", "missing"), ("Runtime/Core/New.cs.meta", "missing"),
                           ("Runtime/Extra.meta", "missing"), ("Runtime/Extra/A.cs.meta", "missing")}


def test_stale_meta_of_a_deleted_file_is_reported(pkg):
    (pkg / "Runtime/Core/Polygon.cs").unlink()
    assert _kinds(pkg) == {("Runtime/Core/Polygon.cs.meta", "stale")}


def test_duplicated_guid_is_reported(pkg):
    text = (pkg / "Runtime/Core/Png.cs.meta").read_text()
    (pkg / "Runtime/Core/Png.cs.meta").write_text(text)
    (pkg / "Runtime/Core/Polygon.cs.meta").write_text(text)
    kinds = _kinds(pkg)
    assert ("Runtime/Core/Polygon.cs.meta", "duplicate-guid") in kinds
    assert ("Runtime/Core/Polygon.cs.meta", "changed") in kinds


def test_meta_in_a_tilde_folder_is_reported(pkg):
    (pkg / "Samples~/ImportDemo/ImportDemo.cs.meta").write_text(meta.meta_text("x.cs", False, "1" * 32))
    assert _kinds(pkg) == {("Samples~/ImportDemo/ImportDemo.cs.meta", "hidden")}


def test_write_repairs_everything_and_is_idempotent(pkg):
    (pkg / "Runtime/Core/Png.cs.meta").unlink()
    (pkg / "Runtime/Core/Polygon.cs").unlink()
    (pkg / "Runtime/Core/Problem.cs.meta").write_text("fileFormatVersion: 2\nguid: " + "f" * 32 + "\n")
    (pkg / "Samples~/ImportDemo/ImportDemo.cs.meta").write_text("x")
    assert meta.check(pkg)
    meta.write(pkg)
    assert meta.check(pkg) == []
    assert meta.write(pkg) == []


def test_command_line_check_exits_1_with_the_listing(pkg, capsys):
    assert meta.main(["--check", str(pkg)]) == 0
    (pkg / "README.md.meta").unlink()
    assert meta.main(["--check", str(pkg)]) == 1
    assert "README.md.meta: missing" in capsys.readouterr().err
    assert meta.main([str(pkg)]) == 0 and meta.main(["--check", str(pkg)]) == 0
