"""`make unity-package`: the npm-pack layout Package Manager's "Add package from
tarball" takes (every file under package/, .meta files included), with the same
bytes on every run and from any checkout."""
from __future__ import annotations

import gzip
import io
import os
import shutil
import tarfile
from pathlib import Path

import pytest

from sketch2scene.upm import meta, pack

PKG = Path(__file__).resolve().parents[2] / "unity_package"


def _members(data: bytes) -> list[tarfile.TarInfo]:
    with tarfile.open(fileobj=io.BytesIO(data), mode="r:gz") as tar:
        return tar.getmembers()


def test_layout_is_npm_pack_with_every_meta():
    data = pack.tarball_bytes(PKG)
    members = _members(data)
    names = [m.name for m in members]
    assert names == sorted(names)
    assert all(n.startswith("package/") for n in names)
    assert "package/package.json" in names and "package/package.json.meta" in names
    for rel in meta.present(PKG):
        assert f"package/{rel}" in names, rel
    # The sample, the docs and the tool travel too (Unity ignores `~` folders, the
    # Package Manager window imports samples from Samples~).
    assert any(n.startswith("package/Samples~/") for n in names)
    assert "package/Documentation~/index.md" in names
    assert set(names) == {f"package/{rel}" for rel in pack.package_files(PKG)}
    for m in members:
        assert m.isfile() and m.uid == 0 and m.gid == 0 and m.uname == "" and m.gname == ""
        assert m.mtime == pack.ENTRY_MTIME_S and m.mode == 0o644


def test_contents_are_the_package_files():
    with tarfile.open(fileobj=io.BytesIO(pack.tarball_bytes(PKG)), mode="r:gz") as tar:
        for m in tar.getmembers():
            rel = m.name.removeprefix("package/")
            assert tar.extractfile(m).read() == (PKG / rel).read_bytes(), rel


def test_same_bytes_from_another_checkout_and_other_mtimes(tmp_path):
    copy = Path(shutil.copytree(PKG, tmp_path / "elsewhere"))
    for p in copy.rglob("*"):
        os.utime(p, (1_000_000, 1_000_000))
    (copy / ".DS_Store").write_bytes(b"finder litter")
    first = pack.tarball_bytes(PKG)
    assert pack.tarball_bytes(copy) == first == pack.tarball_bytes(PKG)
    with gzip.GzipFile(fileobj=io.BytesIO(first)) as gz:
        gz.read()
        assert gz.mtime == 0
    assert first[3] & 0x08 == 0  # no FNAME field in the gzip header


def test_refuses_a_package_with_missing_meta(tmp_path):
    copy = Path(shutil.copytree(PKG, tmp_path / "pkg"))
    (copy / "Runtime/Core/Png.cs.meta").unlink()
    with pytest.raises(ValueError, match="Png.cs.meta: missing"):
        pack.tarball_bytes(copy)
    assert pack.main([str(copy), "-o", str(tmp_path / "out")]) == 1
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_command_writes_name_version_tgz(tmp_path):
    assert pack.main([str(PKG), "-o", str(tmp_path)]) == 0
    out = tmp_path / pack.tarball_name(PKG)
    assert out.name.startswith("com.sketch2scene.importer-") and out.name.endswith(".tgz")
    assert out.read_bytes() == pack.tarball_bytes(PKG)
    assert [p.name for p in tmp_path.iterdir()] == [out.name]


def test_refuses_a_package_whose_embedded_schemas_are_stale(tmp_path):
    from sketch2scene.upm import schemas

    copy = Path(shutil.copytree(PKG, tmp_path / "pkg"))
    target = copy / schemas.TARGET
    target.write_text(target.read_text().replace("maxItems", "maxItemz", 1))
    with pytest.raises(ValueError, match="differs from schemas/"):
        pack.tarball_bytes(copy)
