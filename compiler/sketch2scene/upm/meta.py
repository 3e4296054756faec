"""`.meta` files for every file and folder of a Unity package.

Git, tarball and registry packages are immutable: Unity cannot write a missing
`.meta` there and ignores the asset ("has no meta file, but it's in an immutable
folder"), so the package must ship one for every file and folder Unity imports.

Each GUID is the MD5 of the package name and the package-relative path, so it is
stable across machines and runs, and unique while paths are. Unity skips hidden
assets (names starting with '.', ending with '~', named 'cvs', or ending in
'.tmp'); nothing under such a folder gets a `.meta`.

    python -m sketch2scene.upm.meta unity_package           # write missing, fix changed, remove stale
    python -m sketch2scene.upm.meta --check unity_package   # exit 1 listing what is out of date
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Sequence

META_SUFFIX = ".meta"

# The importer block Unity writes for each kind of asset (as in Unity's own packages,
# e.g. com.unity.cloud.gltfast). Trailing spaces after "userData:" etc. are Unity's.
_TAIL = "  externalObjects: {}\n  userData: \n  assetBundleName: \n  assetBundleVariant: \n"
_IMPORTERS = {
    "folder": "folderAsset: yes\nDefaultImporter:\n" + _TAIL,
    "default": "DefaultImporter:\n" + _TAIL,
    "mono": ("MonoImporter:\n  externalObjects: {}\n  serializedVersion: 2\n  defaultReferences: []\n"
             "  executionOrder: 0\n  icon: {instanceID: 0}\n  userData: \n  assetBundleName: \n  assetBundleVariant: \n"),
    "asmdef": "AssemblyDefinitionImporter:\n" + _TAIL,
    "asmref": "AssemblyDefinitionReferenceImporter:\n" + _TAIL,
    "text": "TextScriptImporter:\n" + _TAIL,
    "package": "PackageManifestImporter:\n" + _TAIL,
}
# Extensions Unity imports as a TextAsset (TextScriptImporter).
_TEXT_EXTENSIONS = {".txt", ".md", ".json", ".xml", ".html", ".htm", ".bytes", ".csv", ".yaml", ".fnt"}
# Kinds whose importer has settings we do not template (textures, models, audio...):
# a DefaultImporter .meta would import them wrongly, so the generator refuses them.
_UNTEMPLATED = {".png", ".jpg", ".jpeg", ".tga", ".psd", ".exr", ".hdr", ".tif", ".tiff", ".gif", ".bmp",
                ".fbx", ".obj", ".glb", ".gltf", ".wav", ".mp3", ".ogg", ".shader", ".hlsl", ".cginc",
                ".mat", ".prefab", ".unity", ".asset", ".dll"}
_GUID = re.compile(r"^guid: ([0-9a-f]{32})$", re.MULTILINE)


def hidden(name: str) -> bool:
    """True for a file or folder name Unity's asset database skips."""
    return name.startswith(".") or name.endswith("~") or name.lower() == "cvs" or name.endswith(".tmp")


def importer_kind(rel: str, is_dir: bool) -> str:
    """The importer block for a package-relative path (raises for untemplated kinds)."""
    if is_dir:
        return "folder"
    name = PurePosixPath(rel).name
    if rel == "package.json":
        return "package"
    ext = PurePosixPath(name).suffix.lower()
    if ext in _UNTEMPLATED:
        raise ValueError(f"{rel}: no .meta template for '{ext}' files (their importer has settings); write its .meta in Unity")
    if ext == ".cs":
        return "mono"
    if ext == ".asmdef":
        return "asmdef"
    if ext == ".asmref":
        return "asmref"
    if ext in _TEXT_EXTENSIONS:
        return "text"
    return "default"


def package_name(root: Path) -> str:
    """The name in the package's package.json."""
    return json.loads((Path(root) / "package.json").read_text("utf-8"))["name"]


def guid_for(package: str, rel: str) -> str:
    """32 hex digits from the package name and the package-relative POSIX path."""
    return hashlib.md5(f"{package}/{rel}".encode("utf-8")).hexdigest()


def meta_text(rel: str, is_dir: bool, guid: str) -> str:
    """The `.meta` file of an asset: its guid and the importer Unity uses for its kind."""
    return f"fileFormatVersion: 2\nguid: {guid}\n" + _IMPORTERS[importer_kind(rel, is_dir)]


def assets(root: Path) -> list[tuple[str, bool]]:
    """(package-relative path, is folder) of every asset Unity imports, sorted; not the
    `.meta` files themselves, nothing inside hidden folders."""
    root = Path(root)
    out: list[tuple[str, bool]] = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if not hidden(d))
        here = Path(dirpath)
        for d in dirnames:
            out.append(((here / d).relative_to(root).as_posix(), True))
        for f in sorted(filenames):
            if not hidden(f) and not f.endswith(META_SUFFIX):
                out.append(((here / f).relative_to(root).as_posix(), False))
    return sorted(out)


def expected(root: Path) -> dict[str, str]:
    """package-relative `.meta` path -> its text, for every asset."""
    package = package_name(root)
    return {rel + META_SUFFIX: meta_text(rel, is_dir, guid_for(package, rel)) for rel, is_dir in assets(root)}


def present(root: Path) -> list[str]:
    """Every `.meta` file in the package, hidden folders included (package-relative, sorted)."""
    root = Path(root)
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*" + META_SUFFIX) if p.is_file())


@dataclass(frozen=True)
class MetaProblem:
    """A `.meta` file that differs from the generated set."""

    path: str  # package-relative .meta path
    kind: str  # missing | stale | changed | hidden | duplicate-guid
    detail: str

    def format(self) -> str:
        """One line: path: kind: detail."""
        return f"{self.path}: {self.kind}: {self.detail}"


def check(root: Path) -> list[MetaProblem]:
    """What differs from the generated set: missing, stale (asset gone), changed text,
    inside a hidden folder, or a GUID used by two .meta files."""
    root = Path(root)
    want = expected(root)
    have = present(root)
    problems: list[MetaProblem] = []
    for rel in sorted(set(want) - set(have)):
        problems.append(MetaProblem(rel, "missing", "the asset has no .meta; Unity ignores it in an immutable package"))
    by_guid: dict[str, str] = {}
    for rel in have:
        text = (root / rel).read_text("utf-8", errors="replace")
        m = _GUID.search(text)
        if m:
            if m.group(1) in by_guid:
                problems.append(MetaProblem(rel, "duplicate-guid", f"guid {m.group(1)} is also in {by_guid[m.group(1)]}"))
            by_guid.setdefault(m.group(1), rel)
        if any(hidden(part) for part in PurePosixPath(rel).parts[:-1]):
            problems.append(MetaProblem(rel, "hidden", "inside a folder Unity ignores; it must not have .meta files"))
        elif rel not in want:
            problems.append(MetaProblem(rel, "stale", "its file or folder no longer exists"))
        elif text != want[rel]:
            problems.append(MetaProblem(rel, "changed", "differs from the generated .meta (guid or importer)"))
    return problems


def write(root: Path) -> list[str]:
    """Make the package's .meta files the generated set; returns what changed."""
    root = Path(root)
    want = expected(root)
    changed = []
    for rel, text in want.items():
        path = root / rel
        if not path.is_file() or path.read_text("utf-8", errors="replace") != text:
            path.write_text(text, "utf-8", newline="\n")
            changed.append(f"wrote {rel}")
    for rel in present(root):
        if rel not in want:
            (root / rel).unlink()
            changed.append(f"removed {rel}")
    return changed


def main(argv: Sequence[str] | None = None) -> int:
    """python -m sketch2scene.upm.meta PACKAGE [--check]."""
    parser = argparse.ArgumentParser(prog="python -m sketch2scene.upm.meta", description=__doc__.split("\n\n")[0])
    parser.add_argument("package", type=Path, help="the Unity package folder (has package.json)")
    parser.add_argument("--check", action="store_true", help="report what is out of date, change nothing")
    args = parser.parse_args(argv)
    if not (args.package / "package.json").is_file():
        print(f"{args.package}: no package.json", file=sys.stderr)
        return 2
    try:
        if args.check:
            problems = check(args.package)
            for p in problems:
                print(p.format(), file=sys.stderr)
            if problems:
                print(f"{len(problems)} .meta problem(s); run `make unity-meta`", file=sys.stderr)
            return 1 if problems else 0
        for line in write(args.package):
            print(line)
    except ValueError as exc:
        print(exc, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
