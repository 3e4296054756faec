"""Bundle writer: model -> files, written atomically.

The bundle is serialized in memory, written into a temporary folder beside the
target, flushed, and only then swapped into place. A failure at any point leaves
the previous bundle (if any) untouched and no temporary folder behind.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from pathlib import Path

from ..errors import fail
from . import codecs
from .manifest import (
    HEIGHTMAP_PATH,
    MANIFEST_PATH,
    PLACEMENTS_PATH,
    REPORT_PATH,
    detail_density_path,
    dumps,
    manifest_document,
    placements_document,
    splat_path,
)
from .model import Bundle


def serialize(bundle: Bundle) -> dict[str, bytes]:
    """Every file of the bundle by relative path, manifest.json included."""
    t = bundle.terrain
    files: dict[str, bytes] = {HEIGHTMAP_PATH: codecs.encode_r16(t.heights)}
    for k, data in enumerate(codecs.encode_splatmaps(t.splat)):
        files[splat_path(k)] = data
    for d in bundle.details:
        files[detail_density_path(d.name)] = codecs.encode_gray8(d.density)
    files[PLACEMENTS_PATH] = dumps(placements_document(bundle))
    files[REPORT_PATH] = dumps(bundle.report)
    for path, data in bundle.blobs.items():
        if path in files or path == MANIFEST_PATH:
            raise ValueError(f"blob path {path} collides with a bundle file")
        files[path] = data
    listing = {p: {"sha256": hashlib.sha256(b).hexdigest(), "bytes": len(b)} for p, b in sorted(files.items())}
    files[MANIFEST_PATH] = dumps(manifest_document(bundle, listing))
    return files


def _is_replaceable(target: Path) -> bool:
    """Only an empty folder or a previous bundle may be replaced, never arbitrary data."""
    if not target.exists():
        return True
    if target.is_symlink() or not target.is_dir():
        return False
    return (target / MANIFEST_PATH).is_file() or not any(target.iterdir())


def write_files(files: dict[str, bytes], target: Path, *, _fail_after: int | None = None) -> None:
    """Write `files` as the folder `target`, atomically.

    `_fail_after` (tests only) raises after that many files, to prove atomicity.
    """
    target = Path(target).absolute()
    if not _is_replaceable(target):
        raise fail("S2S-E902", "refusing to replace a path that is not a bundle", file=str(target))
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
    old: Path | None = None
    try:
        for n, (rel, data) in enumerate(sorted(files.items())):
            if _fail_after is not None and n >= _fail_after:
                raise RuntimeError("injected failure while writing the bundle")
            path = tmp / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(path, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
            os.rmdir(old)
            os.rename(target, old)
        try:
            os.rename(tmp, target)
        except BaseException:
            if old is not None:
                os.rename(old, target)
                old = None
            raise
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def write_bundle(bundle: Bundle, target: Path) -> dict[str, bytes]:
    """Serialize and write `bundle` to the folder `target`; returns the files written."""
    files = serialize(bundle)
    write_files(files, target)
    return files
