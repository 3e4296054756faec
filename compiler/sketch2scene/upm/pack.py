"""The Unity package as a tarball for Package Manager's "Add package from tarball":
the npm-pack layout (every file under `package/`, `.meta` files included) with
deterministic bytes (entries sorted, fixed mtime, uid/gid 0, no owner names, gzip
header without name or time).

    python -m sketch2scene.upm.pack unity_package -o build   # -> build/<name>-<version>.tgz
"""
from __future__ import annotations

import argparse
import gzip
import io
import json
import os
import sys
import tarfile
from pathlib import Path, PurePosixPath
from typing import Sequence

from . import meta, schemas

# npm pack stamps every entry with this time (1985-10-26T08:15:00Z); any fixed value works.
ENTRY_MTIME_S = 499162500
PREFIX = "package"


def package_files(root: Path) -> list[str]:
    """Package-relative paths of the files that go into the tarball, sorted: everything
    but dot-files and dot-folders (`~` folders such as Samples~ are included)."""
    root = Path(root)
    out = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if not d.startswith(".")]
        for f in filenames:
            if not f.startswith("."):
                rel = (Path(dirpath) / f).relative_to(root).as_posix()
                out.append(rel)
    return sorted(out)


def tarball_name(root: Path) -> str:
    """<name>-<version>.tgz, as `npm pack` names it."""
    doc = json.loads((Path(root) / "package.json").read_text("utf-8"))
    return f"{doc['name']}-{doc['version']}.tgz"


def tarball_bytes(root: Path) -> bytes:
    """The .tgz bytes of the package folder `root` (raises ValueError when its .meta
    files are out of date: a tarball without them imports nothing)."""
    root = Path(root)
    problems = meta.check(root)
    if problems:
        listing = "\n".join(p.format() for p in problems[:20])
        raise ValueError(f"{root}: {len(problems)} .meta problem(s); run `make unity-meta`:\n{listing}")
    embedded = root / schemas.TARGET
    if not embedded.is_file() or embedded.read_text("utf-8") != schemas.schemas_csharp():
        raise ValueError(f"{embedded} differs from schemas/; run `make unity-meta`")
    raw = io.BytesIO()
    with tarfile.open(fileobj=raw, mode="w", format=tarfile.USTAR_FORMAT) as tar:
        for rel in package_files(root):
            data = (root / rel).read_bytes()
            info = tarfile.TarInfo(str(PurePosixPath(PREFIX, rel)))
            info.size = len(data)
            info.mtime = ENTRY_MTIME_S
            info.mode = 0o644
            info.uid = info.gid = 0
            info.uname = info.gname = ""
            tar.addfile(info, io.BytesIO(data))
    out = io.BytesIO()
    with gzip.GzipFile(filename="", mode="wb", fileobj=out, mtime=0, compresslevel=9) as gz:
        gz.write(raw.getvalue())
    return out.getvalue()


def write_tarball(root: Path, out_dir: Path) -> Path:
    """Write `<name>-<version>.tgz` into out_dir atomically; returns its path."""
    data = tarball_bytes(root)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / tarball_name(root)
    tmp = target.with_suffix(".tgz.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, target)
    return target


def main(argv: Sequence[str] | None = None) -> int:
    """python -m sketch2scene.upm.pack PACKAGE: the package's tarball."""
    parser = argparse.ArgumentParser(prog="python -m sketch2scene.upm.pack", description=__doc__.split("\n\n")[0])
    parser.add_argument("package", type=Path, help="the Unity package folder (has package.json)")
    parser.add_argument("-o", "--output", type=Path, default=Path("build"), help="folder for the .tgz (default build/)")
    args = parser.parse_args(argv)
    if not (args.package / "package.json").is_file():
        print(f"{args.package}: no package.json", file=sys.stderr)
        return 2
    try:
        path = write_tarball(args.package, args.output)
    except ValueError as exc:
        print(exc, file=sys.stderr)
        return 1
    print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
