"""Bundle writer: model -> files, written atomically.

The bundle is serialized in memory, written into a temporary folder beside the
target, flushed, and only then swapped into place. A failure at any point leaves
the previous bundle (if any) untouched and no temporary folder behind; a build
killed outright leaves the old or the new bundle, and the next build removes its
leftovers.
"""
from __future__ import annotations

import ctypes
import errno
import fcntl
import hashlib
import os
import shutil
import sys
import tempfile
from pathlib import Path

from ..errors import fail
from . import codecs
from .manifest import (
    HEIGHTMAP_COPY_PATHS,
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
    for enc in t.heightmap_copies:
        files[HEIGHTMAP_COPY_PATHS[enc]] = (codecs.encode_png16(t.heights) if enc == "png16"
                                            else codecs.encode_exr32f(codecs.heights_f32(t.heights, t.position_m[1], t.size_m[1])))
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


def check_output(target: Path) -> None:
    """Fail fast (S2S-E902) when `target` could not be replaced by a bundle, before a
    long build; write_bundle checks again under its lock."""
    if not _is_replaceable(Path(target).absolute()):
        raise fail("S2S-E902", "refusing to replace a path that is not a bundle", file=str(target))


_RENAME_EXCHANGE = 2


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap two paths (Linux renameat2 RENAME_EXCHANGE); False where the
    system cannot, so the caller falls back to two renames."""
    if sys.platform != "linux":
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    at_fdcwd = -100
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.EOPNOTSUPP if hasattr(errno, "EOPNOTSUPP") else errno.EINVAL):
        return False
    raise OSError(err, os.strerror(err), str(a))


class _DirLock:
    """Exclusive lock on the target's parent folder for the whole write: concurrent
    builds to the same place take turns, and leftovers of killed builds can be
    removed safely while it is held."""

    def __init__(self, folder: Path):
        self.folder = folder

    def __enter__(self):
        self.fd = os.open(self.folder, os.O_RDONLY)
        fcntl.flock(self.fd, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc):
        fcntl.flock(self.fd, fcntl.LOCK_UN)
        os.close(self.fd)


def _remove_leftovers(target: Path) -> None:
    """Temporary folders of earlier builds of this target that were killed."""
    for stale in target.parent.glob(f".{target.name}.tmp-*"):
        shutil.rmtree(stale, ignore_errors=True)
    for stale in target.parent.glob(f".{target.name}.old-*"):
        shutil.rmtree(stale, ignore_errors=True)


def write_files(files: dict[str, bytes], target: Path, *, _fail_after: int | None = None) -> None:
    """Write `files` as the folder `target`, atomically.

    The files go to a temporary sibling folder, are flushed, and the folder is then
    swapped with the target in one atomic exchange (Linux), so a reader or a kill at
    any moment sees the old bundle or the new one, never a mix; elsewhere two
    renames are used. `_fail_after` (tests only) raises after that many files.
    """
    target = Path(target).absolute()
    if not _is_replaceable(target):
        raise fail("S2S-E902", "refusing to replace a path that is not a bundle", file=str(target))
    target.parent.mkdir(parents=True, exist_ok=True)
    with _DirLock(target.parent):
        _remove_leftovers(target)
        if not _is_replaceable(target):  # re-check under the lock
            raise fail("S2S-E902", "refusing to replace a path that is not a bundle", file=str(target))
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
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
            if target.exists() and _exchange(tmp, target):
                shutil.rmtree(tmp, ignore_errors=True)  # now holds the old bundle
                return
            old = None
            if target.exists():
                old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
                os.rmdir(old)
                os.rename(target, old)
            try:
                os.rename(tmp, target)
            except BaseException:
                if old is not None:
                    os.rename(old, target)
                raise
            if old is not None:
                shutil.rmtree(old, ignore_errors=True)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise


def write_bundle(bundle: Bundle, target: Path) -> dict[str, bytes]:
    """Serialize and write `bundle` to the folder `target`; returns the files written."""
    files = serialize(bundle)
    write_files(files, target)
    return files
