"""Bundle writer: model -> files, written atomically.

The bundle is serialized in memory, written into a temporary folder beside the
target, flushed, validated, and only then swapped into place. A failure at any
point leaves the previous bundle (if any) untouched and no temporary folder
behind; a build killed outright leaves the old or the new bundle, and the next
build removes its leftovers. `staged_output` is the same machinery for every
exporter: only an empty folder, a bundle (or, for file outputs, a regular file) is
ever replaced.
"""
from __future__ import annotations

import ctypes
import errno
import fcntl
import hashlib
import os
import re
import secrets
import shutil
import stat
import sys
from contextlib import contextmanager
from pathlib import Path

from ..errors import Problem, S2SError, fail, os_problem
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


MAX_BUNDLE_ENTRIES = 100_000  # files and folders a folder may hold to be taken for a bundle
MAX_BUNDLE_DEPTH = 32

_TEMP_PREFIX = ".s2s.tmp-"
_TEMP_NAME = re.compile(r"^\.s2s\.tmp-[0-9a-f]{32}$")
# Written first into every temporary folder and removed just before it is checked and
# published: a folder named like ours holding it (or holding a bundle) is a leftover of
# a killed run; nothing else in the parent is ever removed.
_PARTIAL_MARKER = ".sketch2scene-partial"


def is_bundle_folder(folder: Path) -> bool:
    """True when `folder` (not a link) holds a manifest naming sketch2scene.bundle/1
    and only the files it lists (and Unity .meta files): a bundle, safe to replace.
    A tiled world (sketch2scene.bundle/1.1) is one too."""
    from ..jsonio import MAX_JSON_BYTES, parse_json
    from .model import BUNDLE_FORMAT, WORLD_FORMAT

    folder = Path(folder)
    try:
        if not stat.S_ISDIR(os.lstat(folder).st_mode):
            return False
        mpath = folder / MANIFEST_PATH
        st = os.lstat(mpath)
        if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_JSON_BYTES:
            return False
        doc = parse_json(_read_regular(mpath, MAX_JSON_BYTES), file=MANIFEST_PATH, code="S2S-E002")
    except (OSError, ValueError, S2SError):
        return False
    if not isinstance(doc, dict) or doc.get("format") not in (BUNDLE_FORMAT, WORLD_FORMAT) or not isinstance(doc.get("files"), dict):
        return False
    listed = set(doc["files"]) | {MANIFEST_PATH}
    seen = 0
    stack = [(folder, "", 0)]
    while stack:
        here, rel, depth = stack.pop()
        if depth > MAX_BUNDLE_DEPTH:
            return False
        try:
            entries = list(os.scandir(here))
        except OSError:
            return False
        for e in entries:
            seen += 1
            if seen > MAX_BUNDLE_ENTRIES:
                return False
            name = f"{rel}{e.name}"
            if e.is_symlink():
                return False
            if e.is_dir(follow_symlinks=False):
                stack.append((Path(e.path), name + "/", depth + 1))
            elif not e.is_file(follow_symlinks=False):
                return False
            elif name not in listed and not (name.endswith(".meta") and (name[:-5] in listed or _is_dir(folder / name[:-5]))):
                return False
    return True


def _is_dir(p: Path) -> bool:
    try:
        return stat.S_ISDIR(os.lstat(p).st_mode)
    except OSError:
        return False


def _read_regular(path: Path, limit: int) -> bytes:
    from ..jsonio import read_regular

    return read_regular(path, limit=limit, what="manifest.json")


# In every folder an export writes (and every companion folder): the relative paths of
# the files it wrote, one per line. A folder is taken for an earlier export, safe to
# replace, only when it holds exactly these: a file a user added keeps it.
EXPORT_LISTING = ".sketch2scene-files"


def export_listing(rels) -> bytes:
    """The EXPORT_LISTING document of an export's files (relative POSIX paths)."""
    return "".join(f"{r}\n" for r in sorted(set(rels) - {EXPORT_LISTING})).encode()


def _regular_files(folder: Path) -> list[str] | None:
    """Relative POSIX paths of the regular files under `folder`; None when it holds a
    link or anything but folders and files, or too many entries."""
    out, seen, stack = [], 0, [(folder, "", 0)]
    while stack:
        here, rel, depth = stack.pop()
        if depth > MAX_BUNDLE_DEPTH:
            return None
        with os.scandir(here) as it:
            for e in it:
                seen += 1
                if seen > MAX_BUNDLE_ENTRIES or e.is_symlink():
                    return None
                if e.is_dir(follow_symlinks=False):
                    stack.append((Path(e.path), f"{rel}{e.name}/", depth + 1))
                elif e.is_file(follow_symlinks=False):
                    out.append(f"{rel}{e.name}")
                else:
                    return None
    return sorted(out)


def export_folder_refusal(folder: Path, what: str) -> str | None:
    """Why the existing folder `folder` may not be replaced by an export (`what` names
    it, e.g. "Unreal export"); None when it is empty or an earlier export holding
    exactly the files its EXPORT_LISTING names."""
    try:
        files = _regular_files(Path(folder))
    except OSError as exc:
        raise S2SError(os_problem(exc, folder)) from None
    if files is None:
        return f"the folder exists and holds links or other data, so it is not an earlier {what}; nothing was touched"
    if not files:
        return None
    def shown(names: list[str]) -> str:
        return ", ".join(names[:5]) + (f" and {len(names) - 5} more" if len(names) > 5 else "")

    if EXPORT_LISTING not in files:
        return (f"the folder exists and is not an earlier {what}: it holds {shown(files)} and no {EXPORT_LISTING} "
                f"(the list of what an export wrote); pick another output or empty it; nothing was touched")
    try:
        listed = set((Path(folder) / EXPORT_LISTING).read_text(encoding="utf-8").splitlines())
    except (OSError, UnicodeDecodeError):
        listed = set()
    extra = sorted(set(files) - listed - {EXPORT_LISTING})
    if extra:
        return (f"the folder holds files the earlier {what} did not write ({shown(extra)}); move them or pick "
                f"another output; nothing was touched")
    return None


def refusal(target: Path, *, replace_file: bool = False, may_replace=None) -> str | None:
    """Why `target` may not be replaced (None: it may). A bundle output may replace
    nothing, an empty folder or a bundle (or, with `may_replace(folder) -> str | None`,
    what that rule allows: it returns why not, e.g. export_folder_refusal); a file
    output (`replace_file`) nothing or a regular file."""
    try:
        st = os.lstat(target)
    except FileNotFoundError:
        return None
    except NotADirectoryError:
        return "a component of the path is a file, not a folder"
    if stat.S_ISLNK(st.st_mode):
        return "the output is a symbolic link; name the real path"
    if replace_file:
        return None if stat.S_ISREG(st.st_mode) else "the output exists and is not a regular file"
    if not stat.S_ISDIR(st.st_mode):
        return "the output exists and is a file, not a bundle folder"
    try:
        with os.scandir(target) as it:
            empty = next(it, None) is None
    except OSError as exc:
        raise S2SError(os_problem(exc, target)) from None
    if empty:
        return None
    if may_replace is not None:
        return may_replace(target)
    if is_bundle_folder(target):
        return None
    return "the output folder exists and is not a bundle (its manifest.json does not list exactly its files); nothing was touched"


def check_output(target: Path, *, replace_file: bool = False, may_replace=None, code: str = "S2S-E902") -> None:
    """Fail fast (`code`, S2S-E902 by default) when `target` could not be replaced,
    before a long build; publishing checks again under its lock."""
    target = Path(target).absolute()
    why = refusal(target, replace_file=replace_file, may_replace=may_replace)
    if why:
        raise fail(code, why, file=str(target))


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
    if err in (errno.ENOSYS, errno.EINVAL, getattr(errno, "EOPNOTSUPP", errno.EINVAL)):
        return False
    raise OSError(err, os.strerror(err), str(b))


class _DirLock:
    """Exclusive lock on the target's parent folder for the whole write: concurrent
    builds to the same place take turns, and leftovers of killed builds can be
    removed safely while it is held."""

    def __init__(self, folder: Path):
        self.folder = folder

    def __enter__(self):
        self.fd = os.open(self.folder, os.O_RDONLY | os.O_DIRECTORY)
        fcntl.flock(self.fd, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc):
        fcntl.flock(self.fd, fcntl.LOCK_UN)
        os.close(self.fd)


def _remove_leftovers(parent: Path) -> None:
    """Temporary folders of earlier runs that were killed: only folders named like
    ours (a random token) that hold our marker, a bundle, or nothing."""
    try:
        entries = [e for e in os.scandir(parent) if _TEMP_NAME.match(e.name)]
    except OSError:
        return
    for e in entries:
        path = Path(e.path)
        if not e.is_dir(follow_symlinks=False):
            continue
        try:
            ours = (path / _PARTIAL_MARKER).is_file() or not any(os.scandir(path)) or is_bundle_folder(path)
        except OSError:
            continue
        if ours:
            _remove_ours(path)


def _remove_ours(path: Path) -> None:
    """Remove one of our temporary folders so that a kill at any moment leaves it
    recognizable: the marker is written first and removed last."""
    try:
        (path / _PARTIAL_MARKER).write_bytes(b"")
    except OSError:
        pass
    try:
        entries = list(os.scandir(path))
    except OSError:
        return
    for e in entries:
        if e.name == _PARTIAL_MARKER:
            continue
        try:
            if e.is_dir(follow_symlinks=False):
                shutil.rmtree(e.path, ignore_errors=True)
            else:
                os.unlink(e.path)
        except OSError:
            pass
    shutil.rmtree(path, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def fsync_dir(path: Path) -> None:
    """Flush a folder's entries to disk (a rename or a new file in it survives a
    crash); a file system that cannot is left as it is."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextmanager
def staged_output(target: Path, *, replace_file: bool = False, may_replace=None, code: str = "S2S-E902"):
    """The one way every writer publishes: yields a fresh temporary folder in the
    target's parent (named from a random token, mode from the umask); the caller
    fills it and sets `.publish` to the path inside it to move into place (the folder
    itself by default), and optionally `.check(path) -> list[Problem]`. On success
    the result is checked, then swapped in atomically; the old output stays until
    the new one is complete. On any failure nothing is published and the
    temporary folder is removed.

        with staged_output(target) as stage:
            write files under stage.folder
    """
    target = Path(target).absolute()
    rule = dict(replace_file=replace_file, may_replace=may_replace, code=code)
    check_output(target, **rule)
    try:
        with _staged(target, rule) as stage:
            yield stage
    except OSError as exc:  # named by the output the user asked for, not our temp folder
        raise S2SError(os_problem(exc, target)) from None


@contextmanager
def _staged(target: Path, rule: dict):
    target.parent.mkdir(parents=True, exist_ok=True)
    with _DirLock(target.parent):
        _remove_leftovers(target.parent)
        check_output(target, **rule)  # again, under the lock
        tmp = target.parent / f"{_TEMP_PREFIX}{secrets.token_hex(16)}"
        os.mkdir(tmp, 0o777 & ~_umask())
        stage = _Stage(tmp)
        try:
            (tmp / _PARTIAL_MARKER).write_bytes(b"")
            yield stage
            os.unlink(tmp / _PARTIAL_MARKER)
            source = stage.publish or tmp
            if stage.check is not None:
                problems = [p for p in stage.check(source) if p.is_error]
                if problems:
                    raise S2SError([Problem("S2S-E903", "the output failed its own validation; nothing was published",
                                            file=str(target)), *problems])
            fsync_dir(tmp)
            for extra_source, extra_target in stage.extra:
                if companion_refusal(extra_target):
                    raise fail("S2S-E902", "the output's companion folder changed; nothing was touched", file=str(extra_target))
                _swap_in(extra_source, extra_target, tmp)
            _swap_in(source, target, tmp)
            fsync_dir(target.parent)
        finally:
            _remove_ours(tmp)


class _Stage:
    def __init__(self, folder: Path):
        self.folder = folder
        self.publish: Path | None = None
        self.check = None
        self.extra: list[tuple[Path, Path]] = []

    def also_publish(self, source: Path, target: Path) -> None:
        """Publish the folder `source` as `target` too (just before the main output),
        e.g. an exporter's texture folder, with its EXPORT_LISTING; `target` must be
        absent, empty or what an earlier export wrote (export_folder_refusal)."""
        target = Path(target).absolute()
        if target.parent != self.folder.parent:
            raise ValueError("an extra output must lie beside the main one")
        why = companion_refusal(target)
        if why:
            raise fail("S2S-E902", why, file=str(target))
        source = Path(source)
        (source / EXPORT_LISTING).write_bytes(export_listing(_regular_files(source) or []))
        self.extra.append((source, target))


def companion_refusal(target: Path) -> str | None:
    """Why an export's companion folder (`target`, beside the main output) may not be
    replaced; None when it may (absent, empty, or an earlier export's)."""
    try:
        st = os.lstat(target)
    except FileNotFoundError:
        return None
    if not stat.S_ISDIR(st.st_mode):
        return "the output's companion folder exists and is not a folder"
    return export_folder_refusal(target, "export's companion folder")


def _swap_in(source: Path, target: Path, tmp: Path) -> None:
    """Move `source` onto `target`; the old content, if any, ends up inside `tmp` (or
    in a sibling temporary folder that is removed), never half-replaced."""
    if source.is_dir() and os.path.lexists(target):
        if _exchange(source, target):
            return
        old = target.parent / f"{_TEMP_PREFIX}{secrets.token_hex(16)}"
        os.rename(target, old)
        try:
            os.rename(source, target)
        except BaseException:
            os.rename(old, target)
            raise
        _remove_ours(old)
        return
    os.replace(source, target)


def write_files(files: dict[str, bytes], target: Path, *, validate: bool = True, _fail_after: int | None = None) -> None:
    """Write `files` as the folder `target`, atomically.

    The files go to a temporary sibling folder, are flushed, validated (unless
    `validate` is False) and the folder is then swapped with the target in one
    atomic exchange (Linux), so a reader or a kill at any moment sees the old bundle
    or the new one, never a mix. `_fail_after` (tests only) raises after that many
    files.
    """
    # manifest.json last: a folder killed before it is complete is no bundle.
    order = sorted((rel for rel in files if rel != MANIFEST_PATH)) + ([MANIFEST_PATH] if MANIFEST_PATH in files else [])
    with staged_output(target) as stage:
        made: set[Path] = set()
        for n, rel in enumerate(order):
            if _fail_after is not None and n >= _fail_after:
                raise RuntimeError("injected failure while writing the bundle")
            path = stage.folder / rel
            if path.parent not in made:
                path.parent.mkdir(parents=True, exist_ok=True)
                made.add(path.parent)
            with open(path, "wb") as fh:
                fh.write(files[rel])
                fh.flush()
                os.fsync(fh.fileno())
        if validate:
            stage.check = _bundle_problems


def _bundle_problems(folder: Path) -> list[Problem]:
    from .validate import check_bundle

    return check_bundle(folder).problems


def write_bundle(bundle: Bundle, target: Path) -> dict[str, bytes]:
    """Serialize and write `bundle` to the folder `target`; returns the files written."""
    files = serialize(bundle)
    write_files(files, target)
    return files
