"""Bundle validation rules, in the manner of OpenUSD's checkers: each rule is a small
object that inspects a shared context and collects every problem it finds, with its
location, instead of stopping at the first.

Order matters only through `BundleContext`: rules that need decoded data ask the
context, which checks paths, sizes and hashes before reading and never allocates
more than the declared (and limit-checked) sizes.
"""
from __future__ import annotations

import hashlib
import math
import os
import re
from collections.abc import Mapping
from pathlib import Path, PurePosixPath
from typing import Any, Iterable

import numpy as np

from ... import jsonio
from ...assets.gltf_read import glb_problem
from .. import codecs
from ..manifest import MANIFEST_PATH
from ..model import BUNDLE_FORMAT, PLACEMENTS_FORMAT, WORLD_FORMAT, WORLD_PLACEMENTS_FORMAT
from ...defaults import (PLACEMENT_TOLERANCE_M, QUATERNION_NORM_TOLERANCE, TILE_EDGE_TOLERANCE_M,
                         WORLD_TILE_POSITION_TOLERANCE, WORLD_TILE_SIZE_TOLERANCE)
from ...errors import Problem, S2SError

# Limits checked before anything large is read or allocated.
MAX_FILE_BYTES = 16 * 1024**3

_DRIVE = re.compile(r"^[A-Za-z]:")


def unsafe_path_reason(rel: str) -> str | None:
    """Why `rel` is not a safe bundle-relative path, or None if it is."""
    if not isinstance(rel, str) or not rel:
        return "empty path"
    if "\\" in rel:
        return "backslash in path"
    if rel.startswith("/"):
        return "absolute path"
    if _DRIVE.match(rel):
        return "drive letter"
    if "\x00" in rel:
        return "NUL byte in path"
    parts = PurePosixPath(rel).parts
    if any(p == ".." for p in parts):
        return "'..' component"
    if any(p in ("", ".") for p in rel.split("/")):
        return "empty or '.' component"
    return None


class BundleContext:
    """Shared state of one validation: the parsed documents and cached file bytes."""

    def __init__(self, root: Path):
        self.root = Path(root)
        self.manifest: dict[str, Any] | None = None
        self.placements: dict[str, Any] | None = None
        self._bytes: dict[str, bytes] = {}
        self.splat_rgba: dict[str, np.ndarray] = {}  # decoded by TerrainRule, PNG row order
        self.bad_files: set[str] = set()  # files that failed a path, size or hash check
        # Checked files not kept in memory (a world's tile files: one tile at a time is
        # decoded); read() reads them again and checks their hash again.
        self.reread: set[str] = set()
        self.problems: list[Problem] = []
        # A world's publish: tiles the builder vouches for (check_bundle's trusted_tiles).
        self.trusted_tiles: dict[tuple[int, int], dict[str, Any]] = {}
        self.trusted_files: dict[str, dict[str, Any]] = {}

    def trust_tiles(self, records: Mapping[tuple[int, int], dict[str, Any]]) -> None:
        """Take the tiles' own records ((i, j) -> tile.json document, as their tasks
        wrote them) as vouched for: their files are checked from the records' hashes,
        edges and stats instead of being read again."""
        for ix, record in records.items():
            self.trusted_tiles[tuple(ix)] = record
            self.trusted_files.update(record.get("files", {}))

    def trusted(self, rel: str) -> bool:
        """True when `rel` is a trusted tile's file, listed with the hash and size its
        builder recorded, and has failed no check."""
        return rel not in self.bad_files and rel in self.trusted_files and self.trusted_files[rel] == self.files.get(rel)

    def add(self, problem: Problem) -> None:
        """Record one problem; rules collect every problem, they never stop at the first."""
        self.problems.append(problem)

    @property
    def files(self) -> dict[str, dict[str, Any]]:
        """manifest.json's file table: path -> {"sha256", "bytes"} ({} before it is read)."""
        return (self.manifest or {}).get("files", {})

    def check_path(self, rel: str, pointer: str) -> bool:
        """Path safety, symlinks, existence and listing; adds problems, returns ok."""
        reason = unsafe_path_reason(rel)
        if reason:
            self.add(Problem("S2S-E010", f"unsafe path ({reason})", file=MANIFEST_PATH, pointer=pointer, actual=rel))
            return False
        current = self.root
        for part in PurePosixPath(rel).parts:
            current = current / part
            if current.is_symlink():
                target = os.readlink(current)
                self.add(Problem("S2S-E011", "path goes through a symbolic link", file=rel, pointer=pointer, actual=target))
                return False
        try:
            mode = os.lstat(current).st_mode
        except OSError:
            mode = None
        if mode is None:
            self.add(Problem("S2S-E012", "file does not exist", file=rel, pointer=pointer))
            return False
        kind = jsonio.special_file_kind(mode)
        if kind:
            self.add(Problem("S2S-E017", f"path is {kind}, not a regular file; it was not opened", file=rel, pointer=pointer))
            return False
        if rel not in self.files and rel != MANIFEST_PATH:
            self.add(Problem("S2S-E013", "file is not listed in manifest.files", file=rel, pointer=pointer))
            return False
        return True

    def read(self, rel: str) -> bytes | None:
        """Bytes of a listed file whose path, size and hash checked out; else None."""
        if rel in self.bad_files or rel not in self.files:
            return None
        if rel in self.reread:
            entry = self.files[rel]
            try:
                data = jsonio.read_regular(self.root / rel, limit=entry["bytes"], what="bundle file")
            except (S2SError, OSError):
                data = None
            if data is None or hashlib.sha256(data).hexdigest() != entry["sha256"]:
                self.add(Problem("S2S-E014", "the file changed while the bundle was checked", file=rel))
                self.bad_files.add(rel)
                return None
            return data
        return self._bytes.get(rel)

    def store(self, rel: str, data: bytes) -> None:
        """Keep a checked file's bytes for the rules after this one."""
        self._bytes[rel] = data


class Rule:
    """One validation rule of the bundle format, run in DOCUMENT_RULES' order."""

    name = "rule"

    def check(self, ctx: BundleContext) -> None:
        """Add every problem this rule finds in the bundle to ctx (ctx.add)."""
        raise NotImplementedError


class ManifestRule(Rule):
    """manifest.json parses as strict JSON, names format 1 and matches the schema."""

    name = "manifest"

    def check(self, ctx: BundleContext) -> None:
        path = ctx.root / MANIFEST_PATH
        if path.is_symlink():
            ctx.add(Problem("S2S-E011", "manifest.json is a symbolic link", file=MANIFEST_PATH))
            return
        try:
            data = jsonio.read_regular(path, limit=jsonio.MAX_JSON_BYTES, what="manifest.json")
        except S2SError as exc:
            ctx.problems.extend(Problem(p.code, p.message, file=MANIFEST_PATH, actual=p.actual, expected=p.expected)
                                for p in exc.problems)
            return
        except OSError as exc:
            ctx.add(Problem("S2S-E001", f"cannot read manifest.json: {exc.strerror or exc}", file=MANIFEST_PATH))
            return
        try:
            doc = jsonio.parse_json(data, file=MANIFEST_PATH, code="S2S-E002")
        except S2SError as exc:
            ctx.problems.extend(exc.problems)
            return
        if not isinstance(doc, dict):
            ctx.add(Problem("S2S-E003", "manifest is not a JSON object", file=MANIFEST_PATH, pointer="/"))
            return
        fmt = doc.get("format")
        if isinstance(fmt, str) and fmt.startswith("sketch2scene.bundle/") and fmt not in (BUNDLE_FORMAT, WORLD_FORMAT):
            ctx.add(Problem("S2S-E004", "unsupported bundle format version", file=MANIFEST_PATH, pointer="/format",
                            actual=fmt, expected=f"{BUNDLE_FORMAT} or {WORLD_FORMAT}"))
            return
        # Unsafe paths get their own code, not a generic schema violation.
        problems = jsonio.schema_problems(doc, "bundle.schema.json", file=MANIFEST_PATH, code_for=_schema_code)
        for p in problems:
            ctx.add(p)
        if not problems:
            ctx.manifest = _integers(doc)


def _integers(manifest: dict[str, Any]) -> dict[str, Any]:
    """The manifest with its integer fields as int: JSON Schema's "integer" accepts 33.0."""
    t = manifest["terrain"]
    if "heightmap" in t:
        t["heightmap"]["resolution"] = int(t["heightmap"]["resolution"])
    for c in t.get("heightmap_copies", []):
        c["resolution"] = int(c["resolution"])
    t["alphamap_resolution"] = int(t["alphamap_resolution"])
    if "tile_grid" in t:
        g = t["tile_grid"]
        g["count"] = [int(v) for v in g["count"]]
        g["heightmap_resolution"] = int(g["heightmap_resolution"])
        for tile in t["tiles"]:
            tile["index"] = [int(v) for v in tile["index"]]
            tile["heightmap"]["resolution"] = int(tile["heightmap"]["resolution"])
    for d in manifest["details"]:
        d["density"]["resolution"] = int(d["density"]["resolution"])
        d["density"]["max_per_cell"] = int(d["density"]["max_per_cell"])
    for entry in manifest["files"].values():
        entry["bytes"] = int(entry["bytes"])
    return manifest


def _schema_code(err) -> str | None:
    """A specific code for schema errors that have one: unsafe paths, limits, sizes."""
    path = list(err.absolute_path)
    if err.validator in ("maximum", "maxItems", "maxProperties", "maxLength"):
        return "S2S-E050"
    if path[:2] == ["terrain", "size"]:
        return "S2S-E022"
    if err.validator in ("pattern", "propertyNames") or "relpath" in str(err.schema_path):
        instance = err.instance
        if isinstance(instance, str) and unsafe_path_reason(instance):
            return "S2S-E010"
    return None


def referenced_paths(manifest: dict[str, Any]) -> Iterable[tuple[str, str]]:
    """(path, JSON pointer) of every file the manifest refers to."""
    t = manifest["terrain"]
    if "heightmap" in t:
        yield t["heightmap"]["path"], "/terrain/heightmap/path"
    for k, c in enumerate(t.get("heightmap_copies", [])):
        yield c["path"], f"/terrain/heightmap_copies/{k}/path"
    for k, s in enumerate(t.get("splatmaps", [])):
        yield s["path"], f"/terrain/splatmaps/{k}/path"
    for n, tile in enumerate(t.get("tiles", [])):
        yield tile["heightmap"]["path"], f"/terrain/tiles/{n}/heightmap/path"
        for k, s in enumerate(tile["splatmaps"]):
            yield s["path"], f"/terrain/tiles/{n}/splatmaps/{k}/path"
        for k, d in enumerate(tile["details"]):
            yield d["path"], f"/terrain/tiles/{n}/details/{k}/path"
    for k, layer in enumerate(t["layers"]):
        yield layer["albedo"], f"/terrain/layers/{k}/albedo"
        if "normal" in layer:
            yield layer["normal"], f"/terrain/layers/{k}/normal"
    for k, d in enumerate(manifest["details"]):
        if "path" in d["density"]:
            yield d["density"]["path"], f"/details/{k}/density/path"
        if "texture" in d:
            yield d["texture"], f"/details/{k}/texture"
    for k, a in enumerate(manifest["assets"]):
        yield a["path"], f"/assets/{k}/path"
    yield manifest["placements"], "/placements"
    yield manifest["report"], "/report"


class FilesRule(Rule):
    """Every path is safe and listed; every listed file exists with its byte count and
    sha256; no unlisted file lies in the bundle folder."""

    name = "files"

    def check(self, ctx: BundleContext) -> None:
        m = ctx.manifest
        world = "tiles" in m["terrain"]
        for rel in ctx.files:
            if not ctx.check_path(rel, f"/files/{_escape(rel)}"):
                ctx.bad_files.add(rel)
        for rel, pointer in referenced_paths(m):
            if rel in ctx.bad_files:
                continue
            if not ctx.check_path(rel, pointer):
                ctx.bad_files.add(rel)
        for rel, entry in sorted(ctx.files.items()):
            if rel in ctx.bad_files:
                continue
            path = ctx.root / rel
            try:
                size = os.stat(path).st_size
            except OSError as exc:
                ctx.add(Problem("S2S-E012", f"file cannot be read: {exc.strerror or exc}", file=rel))
                ctx.bad_files.add(rel)
                continue
            if size != entry["bytes"]:
                ctx.add(Problem("S2S-E015", "byte count differs from manifest.files", file=rel,
                                pointer=f"/files/{_escape(rel)}/bytes", actual=size, expected=entry["bytes"]))
                ctx.bad_files.add(rel)
                continue
            if size > MAX_FILE_BYTES:
                ctx.add(Problem("S2S-E050", "file too large", file=rel, actual=size, expected=f"<= {MAX_FILE_BYTES}"))
                ctx.bad_files.add(rel)
                continue
            if world and ctx.trusted(rel):
                ctx.reread.add(rel)  # a rule that still reads it gets it hashed then
                continue
            try:
                data = jsonio.read_regular(path, limit=entry["bytes"], what="bundle file")
            except S2SError as exc:
                ctx.problems.extend(Problem(p.code, p.message, file=rel, actual=p.actual, expected=p.expected) for p in exc.problems)
                ctx.bad_files.add(rel)
                continue
            except OSError as exc:
                ctx.add(Problem("S2S-E012", f"file cannot be read: {exc.strerror or exc}", file=rel))
                ctx.bad_files.add(rel)
                continue
            digest = hashlib.sha256(data).hexdigest()
            if digest != entry["sha256"]:
                ctx.add(Problem("S2S-E014", "sha256 differs from manifest.files", file=rel,
                                pointer=f"/files/{_escape(rel)}/sha256", actual=digest, expected=entry["sha256"]))
                ctx.bad_files.add(rel)
                continue
            if world and rel.startswith("tiles/"):
                ctx.reread.add(rel)
            else:
                ctx.store(rel, data)
            del data
        listed = set(ctx.files) | {MANIFEST_PATH}
        folders, files, links, special = walk_bundle(ctx)
        for rel, target in links:
            ctx.add(Problem("S2S-E011", "the bundle folder holds a symbolic link (bundles hold regular files only)", file=rel, actual=target))
        for rel, kind in special:
            ctx.add(Problem("S2S-E017", f"the bundle folder holds {kind}", file=rel))
        for rel in files:
            if rel not in listed and not is_unity_meta(rel, listed, folders):
                ctx.add(Problem("S2S-E016", "file in the bundle folder is not listed in manifest.files", file=rel))


MAX_FOLDER_DEPTH = 32
MAX_FOLDER_ENTRIES = 100_000


def walk_bundle(ctx: BundleContext) -> tuple[set[str], list[str], list[tuple[str, str]], list[tuple[str, str]]]:
    """Folders, regular files, links (rel, target) and special files (rel, kind) under
    the bundle root, sorted, without following links; stops with S2S-E018 past
    MAX_FOLDER_DEPTH levels or MAX_FOLDER_ENTRIES entries (no recursion, no unbounded list)."""
    folders: set[str] = set()
    files: list[str] = []
    links: list[tuple[str, str]] = []
    special: list[tuple[str, str]] = []
    stack = [(ctx.root, "", 0)]
    seen = 0
    while stack:
        here, prefix, depth = stack.pop()
        try:
            with os.scandir(here) as it:
                entries = sorted(it, key=lambda e: e.name)
        except OSError as exc:
            ctx.add(Problem("S2S-E012", f"folder cannot be listed: {exc.strerror or exc}", file=prefix.rstrip("/") or "."))
            continue
        for e in entries:
            seen += 1
            if seen > MAX_FOLDER_ENTRIES:
                ctx.add(Problem("S2S-E018", "the bundle folder holds too many entries", expected=f"<= {MAX_FOLDER_ENTRIES}"))
                return folders, sorted(files), links, special
            rel = prefix + e.name
            if e.is_symlink():
                try:
                    links.append((rel, os.readlink(e.path)))
                except OSError:
                    links.append((rel, "?"))
            elif e.is_dir(follow_symlinks=False):
                if depth + 1 >= MAX_FOLDER_DEPTH:
                    ctx.add(Problem("S2S-E018", "the bundle folder is nested too deeply", file=rel, expected=f"<= {MAX_FOLDER_DEPTH} levels"))
                    continue
                folders.add(rel)
                stack.append((Path(e.path), rel + "/", depth + 1))
            elif e.is_file(follow_symlinks=False):
                files.append(rel)
            else:
                try:
                    kind = jsonio.special_file_kind(e.stat(follow_symlinks=False).st_mode) or "a special file"
                except OSError:
                    kind = "a special file"
                special.append((rel, kind))
    return folders, sorted(files), links, special


UNITY_META_SUFFIX = ".meta"


def is_unity_meta(rel: str, listed: set[str], folders: set[str]) -> bool:
    """A `.meta` file Unity wrote beside a bundle file or folder (a bundle under Assets/
    gets one for each): not part of the bundle. A `.meta` beside nothing is not one."""
    if not rel.endswith(UNITY_META_SUFFIX):
        return False
    of = rel[: -len(UNITY_META_SUFFIX)]
    return of in listed or of in folders


def _escape(rel: str) -> str:
    return rel.replace("~", "~0").replace("/", "~1")


def _is_pow2(n: int) -> bool:
    return n > 0 and n & (n - 1) == 0


def check_splatmaps(ctx: BundleContext, maps: list[dict], pointer: str, a: int, n_layers: int, *, keep: bool) -> np.ndarray | None:
    """One terrain's splat set: count ceil(L/4), each an A x A RGBA PNG, no weight in a channel
    without a layer, weights summing to 255.

    Problems go to ctx (S2S-E030 .. S2S-E035), each naming the file.

    Parameters
    ----------
    ctx : BundleContext
        Reads the files and collects the problems.
    maps : list of dict
        The manifest's splatmap entries ({"path", ...}), in layer order.
    pointer : str
        The entries' JSON pointer in the manifest, for the problems.
    a : int
        A, the alphamap resolution.
    n_layers : int
        L, the terrain's layers.
    keep : bool
        Store the decoded PNGs (A, A, 4) uint8, top row = north, in ctx.splat_rgba.

    Returns
    -------
    (A, A, L) uint8 or None
        The weights, row 0 = south, when every check passes; None otherwise.
    """
    expected_maps = (n_layers + 3) // 4
    if len(maps) != expected_maps:
        ctx.add(Problem("S2S-E034", "number of splatmaps is not ceil(layers / 4)", file=MANIFEST_PATH,
                        pointer=pointer, actual=len(maps), expected=expected_maps))
        return None
    total = None
    weights = np.empty((a, a, n_layers), np.uint8)
    for k, s in enumerate(maps):
        data = ctx.read(s["path"])
        if data is None:
            return None
        try:
            image = codecs.open_png(data)
        except Exception as exc:  # Pillow raises many kinds on corrupt data
            ctx.add(Problem("S2S-E030", f"not a readable PNG: {exc}", file=s["path"]))
            return None
        if image.size != (a, a):
            ctx.add(Problem("S2S-E031", "splatmap size differs from alphamap_resolution", file=s["path"],
                            actual=list(image.size), expected=[a, a]))
            return None
        if image.mode != "RGBA":
            ctx.add(Problem("S2S-E032", "splatmap is not 8-bit RGBA", file=s["path"], actual=image.mode, expected="RGBA"))
            return None
        try:
            rgba = np.asarray(image, dtype=np.uint8)
            if keep:
                ctx.splat_rgba[s["path"]] = rgba
        except Exception as exc:
            ctx.add(Problem("S2S-E030", f"PNG pixel data is corrupt: {exc}", file=s["path"]))
            return None
        used = min(4, n_layers - 4 * k)
        weights[:, :, 4 * k: 4 * k + used] = rgba[::-1, :, :used]
        # Channel by channel: numpy reduces a short last axis several times slower.
        stray = np.zeros(rgba.shape[:2], bool)
        for c in range(used, 4):
            stray |= rgba[:, :, c] != 0
        if stray.any():
            ys, xs = np.nonzero(stray)
            ctx.add(Problem("S2S-E035", "a channel with no layer carries weight", file=s["path"],
                            pointer=f"pixel ({int(xs[0])}, {int(ys[0])})", actual=int(rgba[ys[0], xs[0], used:].max()), expected=0))
        if total is None:
            total = np.zeros(rgba.shape[:2], np.int32)
        for c in range(used):
            total += rgba[:, :, c]
    if total is not None:
        bad = total != 255
        if bad.any():
            ys, xs = np.nonzero(bad)
            ctx.add(Problem("S2S-E033", f"splat weights do not sum to 255 at {int(bad.sum())} texels; first at the pixel given (PNG rows, top = north)",
                            file=maps[0]["path"], pointer=f"pixel ({int(xs[0])}, {int(ys[0])})",
                            actual=int(total[ys[0], xs[0]]), expected=255))
            return None
    return weights


def check_density(ctx: BundleContext, rel: str, resolution: int, max_per_cell: int) -> None:
    """A detail density map: resolution^2 8-bit gray PNG, values <= max_per_cell."""
    data = ctx.read(rel)
    if data is None:
        return
    try:
        image = codecs.open_png(data)
        if image.size != (resolution,) * 2 or image.mode != "L":
            ctx.add(Problem("S2S-E060", "density map size or mode is wrong", file=rel,
                            actual=[*image.size, image.mode], expected=[resolution, resolution, "L"]))
            return
        values = np.asarray(image, dtype=np.uint8)
    except Exception as exc:
        ctx.add(Problem("S2S-E060", f"density map is not a readable PNG: {exc}", file=rel))
        return
    if int(values.max(initial=0)) > max_per_cell:
        ys, xs = np.nonzero(values > max_per_cell)
        ctx.add(Problem("S2S-E060", "density exceeds max_per_cell", file=rel, pointer=f"pixel ({int(xs[0])}, {int(ys[0])})",
                        actual=int(values[ys[0], xs[0]]), expected=f"<= {max_per_cell}"))


def check_layer_names(ctx: BundleContext, layers: list[dict]) -> None:
    """Problems of terrain layer names used twice, compared without case."""
    # Layer names become asset file names (<name>.terrainlayer), which Windows and
    # macOS compare without case.
    seen: set[str] = set()
    for k, layer in enumerate(layers):
        if layer["name"].lower() in seen:
            ctx.add(Problem("S2S-E044", "layer name used twice (names are compared without case)", file=MANIFEST_PATH,
                            pointer=f"/terrain/layers/{k}/name", actual=layer["name"]))
        seen.add(layer["name"].lower())


class TerrainRule(Rule):
    """Heightmap resolution and RAW size, splat count, sizes, channels and per-texel sums
    (a single-terrain bundle; WorldTerrainRule checks a world's tiles)."""

    name = "terrain"

    def check(self, ctx: BundleContext) -> None:
        t = ctx.manifest["terrain"]
        if "tiles" in t:
            return
        check_layer_names(ctx, t["layers"])
        r = t["heightmap"]["resolution"]
        hm = t["heightmap"]["path"]
        if not _is_pow2(r - 1):
            ctx.add(Problem("S2S-E020", "heightmap resolution is not 2^n+1", file=MANIFEST_PATH,
                            pointer="/terrain/heightmap/resolution", actual=r, expected="2^n+1 in 33..4097"))
        entry = ctx.files.get(hm)
        if entry is not None and entry["bytes"] != r * r * 2:
            ctx.add(Problem("S2S-E021", "heightmap RAW size is not resolution^2 * 2", file=hm,
                            actual=entry["bytes"], expected=r * r * 2))
            ctx.bad_files.add(hm)
        self._copies(ctx, t)
        a = t["alphamap_resolution"]
        if not _is_pow2(a):
            ctx.add(Problem("S2S-E031", "alphamap resolution is not a power of two", file=MANIFEST_PATH,
                            pointer="/terrain/alphamap_resolution", actual=a, expected="power of two in 16..4096"))
            return
        check_splatmaps(ctx, t["splatmaps"], "/terrain/splatmaps", a, len(t["layers"]), keep=True)

    @staticmethod
    def _copies(ctx: BundleContext, t: dict) -> None:
        """Heightmap copies: each encoding once, the heightmap's resolution, decodable in
        its encoding, and holding the RAW's heights (png16: the same codes; exr32f: the
        same heights in meters, float32, within half a 16-bit step)."""
        r = t["heightmap"]["resolution"]
        hm = t["heightmap"]["path"]
        raw = ctx.read(hm) if _is_pow2(r - 1) else None
        codes = None
        if raw is not None and len(raw) == r * r * 2:
            codes = codecs.decode_r16(raw, r)
        seen: set[str] = set()
        for k, c in enumerate(t.get("heightmap_copies", [])):
            ptr = f"/terrain/heightmap_copies/{k}"
            if c["encoding"] in seen:
                ctx.add(Problem("S2S-E027", "heightmap copy encoding listed twice", file=MANIFEST_PATH, pointer=ptr + "/encoding",
                                actual=c["encoding"]))
                continue
            seen.add(c["encoding"])
            if c["resolution"] != r:
                ctx.add(Problem("S2S-E025", "heightmap copy resolution differs from the heightmap's", file=MANIFEST_PATH,
                                pointer=ptr + "/resolution", actual=c["resolution"], expected=r))
                continue
            data = ctx.read(c["path"])
            if data is None:
                continue
            if c["encoding"] == "png16":
                try:
                    image = codecs.open_png(data)
                except Exception as exc:
                    ctx.add(Problem("S2S-E023", f"not a readable PNG: {exc}", file=c["path"]))
                    continue
                if image.size != (r, r):
                    ctx.add(Problem("S2S-E025", "heightmap copy size differs from the heightmap resolution", file=c["path"],
                                    actual=list(image.size), expected=[r, r]))
                    continue
                try:
                    values = codecs.decode_png16(data)
                except Exception as exc:
                    ctx.add(Problem("S2S-E023", f"not a 16-bit grayscale PNG: {exc}", file=c["path"], actual=image.mode, expected="I;16"))
                    continue
                if codes is not None and not np.array_equal(values, codes):
                    ys, xs = np.nonzero(values != codes)
                    ctx.add(Problem("S2S-E026", f"heightmap copy differs from the RAW at {len(ys)} samples; first at the pixel given (top = north)",
                                    file=c["path"], pointer=f"pixel ({int(xs[0])}, {int(r - 1 - ys[0])})",
                                    actual=int(values[ys[0], xs[0]]), expected=int(codes[ys[0], xs[0]])))
            else:
                try:
                    w, h, names = codecs.exr_header_size(data)
                except ValueError as exc:
                    ctx.add(Problem("S2S-E024", str(exc), file=c["path"]))
                    continue
                if names != [codecs.EXR_CHANNEL]:
                    ctx.add(Problem("S2S-E024", "EXR channels are not a single R", file=c["path"], actual=names, expected=[codecs.EXR_CHANNEL]))
                    continue
                if (w, h) != (r, r):
                    ctx.add(Problem("S2S-E025", "heightmap copy size differs from the heightmap resolution", file=c["path"],
                                    actual=[w, h], expected=[r, r]))
                    continue
                try:
                    values = codecs.decode_exr32f(data)
                except ValueError as exc:
                    ctx.add(Problem("S2S-E024", str(exc), file=c["path"]))
                    continue
                if codes is not None:
                    want = t["position"][1] + codes.astype(np.float64) / 65535.0 * t["size"][1]
                    tol = 0.5 * t["size"][1] / 65535.0 + np.abs(want) * 2.0**-23
                    bad = ~(np.abs(values.astype(np.float64) - want) <= tol)  # NaN is bad too
                    if bad.any():
                        ys, xs = np.nonzero(bad)
                        ctx.add(Problem("S2S-E026", f"heightmap copy differs from the RAW at {len(ys)} samples; first at the pixel given (top = north)",
                                        file=c["path"], pointer=f"pixel ({int(xs[0])}, {int(r - 1 - ys[0])})",
                                        actual=float(values[ys[0], xs[0]]), expected=float(want[ys[0], xs[0]])))


class DetailsRule(Rule):
    """Detail density maps: size = resolution, 8-bit gray, values <= max_per_cell."""

    name = "details"

    def check(self, ctx: BundleContext) -> None:
        asset_ids = {a["id"] for a in ctx.manifest["assets"]}
        names = set()
        for k, d in enumerate(ctx.manifest["details"]):
            # Detail names become file names (details/<name>.png): compared without case.
            if d["name"].lower() in names:
                ctx.add(Problem("S2S-E044", "detail name used twice (names are compared without case)", file=MANIFEST_PATH,
                                pointer=f"/details/{k}/name", actual=d["name"]))
            names.add(d["name"].lower())
            if "asset" in d and d["asset"] not in asset_ids:
                ctx.add(Problem("S2S-E041", "detail asset id refers to no asset", file=MANIFEST_PATH, pointer=f"/details/{k}/asset", actual=d["asset"]))
            dens = d["density"]
            if "path" in dens:  # a world's maps lie in its tiles (WorldTerrainRule)
                check_density(ctx, dens["path"], dens["resolution"], dens["max_per_cell"])


def _inside(ctx: BundleContext, x: float, z: float, tol: float = PLACEMENT_TOLERANCE_M) -> bool:
    t = ctx.manifest["terrain"]
    (x0, _, z0), (sx, _, sz) = t["position"], t["size"]
    return x0 - tol <= x <= x0 + sx + tol and z0 - tol <= z <= z0 + sz + tol


class WaterRule(Rule):
    """Water bodies: unique ids, finite outlines of non-zero area inside the terrain."""

    name = "water"

    def check(self, ctx: BundleContext) -> None:
        ids = set()
        for k, w in enumerate(ctx.manifest["water"]):
            if w["id"] in ids:
                ctx.add(Problem("S2S-E044", "water id used twice", file=MANIFEST_PATH, pointer=f"/water/{k}/id", actual=w["id"]))
            ids.add(w["id"])
            pts = np.asarray(w["outline"], dtype=np.float64)
            if not np.isfinite(pts).all() or not math.isfinite(w["level"]):
                ctx.add(Problem("S2S-E051", "water outline or level is not finite", file=MANIFEST_PATH, pointer=f"/water/{k}"))
                continue
            area = 0.5 * abs(float(np.dot(pts[:, 0], np.roll(pts[:, 1], -1)) - np.dot(pts[:, 1], np.roll(pts[:, 0], -1))))
            if area <= 0:
                ctx.add(Problem("S2S-E061", "water outline has zero area", file=MANIFEST_PATH, pointer=f"/water/{k}/outline"))
            for i, (x, z) in enumerate(pts):
                if not _inside(ctx, x, z):
                    ctx.add(Problem("S2S-E061", "water outline point outside the terrain", file=MANIFEST_PATH,
                                    pointer=f"/water/{k}/outline/{i}", actual=[float(x), float(z)]))
                    break


class AssetsRule(Rule):
    """Every asset is a parseable glTF 2.0 binary with a default scene; ids unique;
    tree prototypes refer to assets."""

    name = "assets"

    def check(self, ctx: BundleContext) -> None:
        ids: set[str] = set()
        for k, a in enumerate(ctx.manifest["assets"]):
            if a["id"] in ids:
                ctx.add(Problem("S2S-E044", "asset id used twice", file=MANIFEST_PATH, pointer=f"/assets/{k}/id", actual=a["id"]))
            ids.add(a["id"])
            data = ctx.read(a["path"])
            if data is None:
                continue
            problem = glb_problem(data, a["path"])
            if problem:
                ctx.add(problem)
        protos = set()
        for k, p in enumerate(ctx.manifest["trees"]["prototypes"]):
            if p["id"] in protos:
                ctx.add(Problem("S2S-E044", "tree prototype id used twice", file=MANIFEST_PATH, pointer=f"/trees/prototypes/{k}/id", actual=p["id"]))
            protos.add(p["id"])
            if p["asset"] not in ids:
                ctx.add(Problem("S2S-E041", "tree prototype asset refers to no asset", file=MANIFEST_PATH,
                                pointer=f"/trees/prototypes/{k}/asset", actual=p["asset"]))


class PlacementsRule(Rule):
    """placements.json: schema, finite numbers, inside the terrain, references resolve,
    unit quaternions, positive scales, unique ids."""

    name = "placements"

    def check(self, ctx: BundleContext) -> None:
        rel = ctx.manifest["placements"]
        data = ctx.read(rel)
        if data is None:
            return
        try:
            doc = jsonio.parse_json(data, file=rel, code="S2S-E002")
        except S2SError as exc:
            ctx.problems.extend(exc.problems)
            return
        problems = jsonio.schema_problems(doc, "placements.schema.json", file=rel)
        if problems:
            ctx.problems.extend(problems)
            return
        world = "tiles" in ctx.manifest["terrain"]
        want = WORLD_PLACEMENTS_FORMAT if world else PLACEMENTS_FORMAT
        if doc["format"] != want:
            ctx.add(Problem("S2S-E004", "placements format does not match the bundle's", file=rel, pointer="/format",
                            actual=doc["format"], expected=want))
            return
        ctx.placements = doc
        assets = {a["id"] for a in ctx.manifest["assets"]}
        protos = {p["id"] for p in ctx.manifest["trees"]["prototypes"]}
        ids: set[str] = set()
        for k, p in enumerate(doc["prefabs"]):
            ptr = f"/prefabs/{k}"
            if p["id"] in ids:
                ctx.add(Problem("S2S-E044", "prefab id used twice", file=rel, pointer=ptr + "/id", actual=p["id"]))
            ids.add(p["id"])
            if p["asset"] not in assets:
                ctx.add(Problem("S2S-E041", "prefab asset refers to no asset", file=rel, pointer=ptr + "/asset", actual=p["asset"]))
            self._pose(ctx, rel, ptr, p["position"], p["rotation"], p["scale"])
            if world:
                tile_assignment(ctx, rel, ptr, p["position"], p["tile"])
        for k, t in enumerate(doc["trees"]):
            ptr = f"/trees/{k}"
            if t["prototype"] not in protos:
                ctx.add(Problem("S2S-E041", "tree prototype refers to no prototype", file=rel, pointer=ptr + "/prototype", actual=t["prototype"]))
            scale = [t["width_scale"], t["height_scale"], t["width_scale"]]
            self._pose(ctx, rel, ptr, t["position"], None, scale, rotation_rad=t["rotation_rad"])
            if world:
                tile_assignment(ctx, rel, ptr, t["position"], t["tile"])

    @staticmethod
    def _pose(ctx, rel, ptr, position, rotation, scale, rotation_rad=0.0) -> None:
        values = [*position, *(rotation or []), *scale, rotation_rad]
        if not all(math.isfinite(v) for v in values):
            ctx.add(Problem("S2S-E051", "placement has a non-finite number", file=rel, pointer=ptr))
            return
        if not _inside(ctx, position[0], position[2]):
            ctx.add(Problem("S2S-E040", "placement outside the terrain", file=rel, pointer=ptr + "/position", actual=position))
        if rotation is not None and abs(math.sqrt(sum(q * q for q in rotation)) - 1.0) > QUATERNION_NORM_TOLERANCE:
            ctx.add(Problem("S2S-E045", "rotation is not a unit quaternion", file=rel, pointer=ptr + "/rotation", actual=rotation))
        if min(scale) <= 0:
            ctx.add(Problem("S2S-E046", "scale is not positive", file=rel, pointer=ptr + "/scale", actual=scale))


def tile_assignment(ctx: BundleContext, rel: str, ptr: str, position: list[float], tile: list[int]) -> None:
    """S2S-E073 unless `tile` is a tile of the grid whose area holds `position` (within
    TILE_EDGE_TOLERANCE_M of a shared edge, PLACEMENT_TOLERANCE_M past the world's)."""
    t = ctx.manifest["terrain"]
    (n, m), (tw, td) = t["tile_grid"]["count"], t["tile_grid"]["tile_size"]
    i, j = tile
    if not (0 <= i < n and 0 <= j < m):
        ctx.add(Problem("S2S-E073", f"tile {list(tile)} is outside the {n} x {m} grid", file=rel, pointer=ptr + "/tile", actual=list(tile)))
        return
    if not all(math.isfinite(v) for v in position):
        return  # reported by _pose
    x0, z0 = t["position"][0], t["position"][2]
    lo = lambda k: PLACEMENT_TOLERANCE_M if k == 0 else TILE_EDGE_TOLERANCE_M
    hi = lambda k, last: PLACEMENT_TOLERANCE_M if k == last else TILE_EDGE_TOLERANCE_M
    x, z = position[0], position[2]
    inside_x = x0 + i * tw - lo(i) <= x <= x0 + (i + 1) * tw + hi(i, n - 1)
    inside_z = z0 + j * td - lo(j) <= z <= z0 + (j + 1) * td + hi(j, m - 1)
    if not (inside_x and inside_z):
        want = [min(max(math.floor((x - x0) / tw), 0), n - 1), min(max(math.floor((z - z0) / td), 0), m - 1)]
        ctx.add(Problem("S2S-E073", f"the instance at x {x:g}, z {z:g} lies in tile {want}, not in the tile it names",
                        file=rel, pointer=ptr + "/tile", actual=list(tile), expected=want))


class WorldGridRule(Rule):
    """A tiled world's grid: every (i, j) once, j-major, at its position, the grid's
    R = 2^n+1 everywhere, the layout's paths, ceil(L/4) splatmaps and the world's
    detail layers per tile, tile sizes that add up to the world, and a listed tile.json
    per tile that agrees with the manifest's hashes."""

    name = "world-grid"

    def check(self, ctx: BundleContext) -> None:
        from .. import tiles as T

        t = ctx.manifest["terrain"]
        if "tiles" not in t:
            return
        check_layer_names(ctx, t["layers"])
        g = t["tile_grid"]
        (n, m), r = g["count"], g["heightmap_resolution"]
        if not _is_pow2(r - 1):
            ctx.add(Problem("S2S-E072", "the grid's heightmap resolution is not 2^n+1", file=MANIFEST_PATH,
                            pointer="/terrain/tile_grid/heightmap_resolution", actual=r, expected="2^n+1 in 33..4097"))
        a = t["alphamap_resolution"]
        if not _is_pow2(a):
            ctx.add(Problem("S2S-E031", "alphamap resolution is not a power of two", file=MANIFEST_PATH,
                            pointer="/terrain/alphamap_resolution", actual=a, expected="power of two in 16..4096"))
        size, pos = t["size"], t["position"]
        want_size = [size[0] / n, size[2] / m]
        if any(abs(got - want) > WORLD_TILE_SIZE_TOLERANCE * max(1.0, abs(want)) + WORLD_TILE_SIZE_TOLERANCE for got, want in zip(g["tile_size"], want_size)):
            ctx.add(Problem("S2S-E071", "tile_size times the grid count is not the world's size", file=MANIFEST_PATH,
                            pointer="/terrain/tile_grid/tile_size", actual=g["tile_size"], expected=want_size))
        expected = [[i, j] for j in range(m) for i in range(n)]
        seen: dict[tuple[int, int], int] = {}
        n_maps = (len(t["layers"]) + 3) // 4
        detail_names = [d["name"] for d in ctx.manifest["details"]]
        for k, tile in enumerate(t["tiles"]):
            ptr = f"/terrain/tiles/{k}"
            ix = tuple(tile["index"])
            if not (ix[0] < n and ix[1] < m):
                ctx.add(Problem("S2S-E071", f"tile {list(ix)} lies outside the {n} x {m} grid", file=MANIFEST_PATH, pointer=ptr + "/index",
                                actual=list(ix)))
                continue
            if ix in seen:
                ctx.add(Problem("S2S-E071", f"tile {list(ix)} is listed twice", file=MANIFEST_PATH, pointer=ptr + "/index",
                                actual=list(ix)))
                continue
            seen[ix] = k
            if k < len(expected) and list(ix) != expected[k]:
                ctx.add(Problem("S2S-E071", "tiles are not listed j-major (j = 0: i = 0..N-1, then j = 1, ...)", file=MANIFEST_PATH,
                                pointer=ptr + "/index", actual=list(ix), expected=expected[k]))
            want_pos = [pos[0] + ix[0] * want_size[0], pos[1], pos[2] + ix[1] * want_size[1]]
            if any(abs(got - want) > WORLD_TILE_POSITION_TOLERANCE * max(1.0, abs(want)) for got, want in zip(tile["position"], want_pos)):
                ctx.add(Problem("S2S-E071", f"tile {list(ix)} is not at its place in the grid", file=MANIFEST_PATH,
                                pointer=ptr + "/position", actual=tile["position"], expected=[round(v, 6) for v in want_pos]))
            if tile["heightmap"]["resolution"] != r:
                ctx.add(Problem("S2S-E072", f"tile {list(ix)}'s heightmap resolution differs from the grid's", file=MANIFEST_PATH,
                                pointer=ptr + "/heightmap/resolution", actual=tile["heightmap"]["resolution"], expected=r))
            layout = {"heightmap": T.tile_heightmap_path(ix), **{f"splat {q}": T.tile_splat_path(ix, q) for q in range(n_maps)},
                      **{f"detail {name}": T.tile_detail_path(ix, name) for name in detail_names}}
            got = {"heightmap": tile["heightmap"]["path"], **{f"splat {q}": s["path"] for q, s in enumerate(tile["splatmaps"])},
                   **{f"detail {d['name']}": d["path"] for d in tile["details"]}}
            if len(tile["splatmaps"]) != n_maps:
                ctx.add(Problem("S2S-E075", f"tile {list(ix)} has {len(tile['splatmaps'])} splatmaps, not ceil(layers / 4)",
                                file=MANIFEST_PATH, pointer=ptr + "/splatmaps", actual=len(tile["splatmaps"]), expected=n_maps))
            elif [d["name"] for d in tile["details"]] != detail_names:
                ctx.add(Problem("S2S-E075", f"tile {list(ix)}'s detail maps are not the world's detail layers, in order",
                                file=MANIFEST_PATH, pointer=ptr + "/details", actual=[d["name"] for d in tile["details"]], expected=detail_names))
            elif got != layout:
                bad = next(key for key in layout if got.get(key) != layout[key])
                ctx.add(Problem("S2S-E075", f"tile {list(ix)}'s {bad} path does not follow the world's layout", file=MANIFEST_PATH,
                                pointer=ptr, actual=got.get(bad), expected=layout[bad]))
            self._record(ctx, ix, tile)
        for ix in expected:
            if tuple(ix) not in seen:
                ctx.add(Problem("S2S-E071", f"tile {ix} of the {n} x {m} grid is missing", file=MANIFEST_PATH, pointer="/terrain/tiles",
                                expected=ix))

    @staticmethod
    def _record(ctx: BundleContext, ix: tuple[int, int], tile: dict) -> None:
        """tiles/i_j/tile.json is listed and names the same files and hashes as the
        manifest (what --resume trusts)."""
        from .. import tiles as T

        rel = T.tile_record_path(ix)
        if rel not in ctx.files:
            ctx.add(Problem("S2S-E074", f"tile {list(ix)} has no tile.json listed in manifest.files", file=rel))
            return
        data = ctx.read(rel)
        if data is None:
            return
        try:
            record = jsonio.parse_json(data, file=rel, code="S2S-E002")
        except S2SError as exc:
            ctx.problems.extend(exc.problems)
            return
        if not isinstance(record, dict) or record.get("index") != list(ix) or not isinstance(record.get("files"), dict):
            ctx.add(Problem("S2S-E074", "tile.json is not this tile's record", file=rel))
            return
        tile_files = {p for p in (tile["heightmap"]["path"], *(s["path"] for s in tile["splatmaps"]), *(d["path"] for d in tile["details"]))}
        if set(record["files"]) != tile_files:
            ctx.add(Problem("S2S-E074", "tile.json lists other files than the manifest's tile entry", file=rel,
                            actual=sorted(map(str, record["files"])), expected=sorted(tile_files)))
            return
        for path in sorted(tile_files):
            if record["files"][path] != ctx.files.get(path):
                ctx.add(Problem("S2S-E074", "tile.json's hash of a file differs from manifest.files", file=rel,
                                pointer=f"/files/{_escape(path)}", actual=record["files"][path], expected=ctx.files.get(path)))


class WorldTerrainRule(Rule):
    """Every tile's heightmap (RAW size), splat set and detail maps as a single
    terrain's; then the seams: shared edge vertices equal bit for bit (S2S-E070) and
    splat weights continuous across edges (S2S-W070). One tile is decoded at a time;
    only its edges are kept."""

    name = "world-terrain"

    def check(self, ctx: BundleContext) -> None:
        from .. import tiles as T

        t = ctx.manifest["terrain"]
        if "tiles" not in t:
            return
        g = t["tile_grid"]
        count = tuple(g["count"])
        a, n_layers = t["alphamap_resolution"], len(t["layers"])
        details = {d["name"]: d["density"] for d in ctx.manifest["details"]}
        h_edges, s_edges, files = {}, {}, {}
        for k, tile in enumerate(t["tiles"]):
            ix = tuple(tile["index"])
            if ix in h_edges or not (ix[0] < count[0] and ix[1] < count[1]):
                continue  # reported by WorldGridRule
            r, hm = tile["heightmap"]["resolution"], tile["heightmap"]["path"]
            files[ix] = (hm, tile["splatmaps"][0]["path"] if tile["splatmaps"] else hm)
            entry = ctx.files.get(hm)
            if entry is not None and entry["bytes"] != r * r * 2:
                ctx.add(Problem("S2S-E021", "heightmap RAW size is not resolution^2 * 2", file=hm, actual=entry["bytes"], expected=r * r * 2))
                ctx.bad_files.add(hm)
            if self._from_record(ctx, ix, tile, r == g["heightmap_resolution"], a, n_layers, details, h_edges, s_edges):
                continue
            raw = ctx.read(hm)
            if raw is not None and r == g["heightmap_resolution"]:
                h_edges[ix] = T.tile_edges(codecs.decode_r16(raw, r))
            if _is_pow2(a):
                weights = check_splatmaps(ctx, tile["splatmaps"], f"/terrain/tiles/{k}/splatmaps", a, n_layers, keep=False)
                if weights is not None:
                    s_edges[ix] = T.splat_edges(weights)
            for d in tile["details"]:
                dens = details.get(d["name"])
                if dens is not None:
                    check_density(ctx, d["path"], dens["resolution"], dens["max_per_cell"])
        ctx.problems.extend(T.seam_problems(h_edges, count, file_of=lambda ix: files[ix][0]))
        warnings, _ = T.splat_seam_problems(s_edges, count, file_of=lambda ix: files[ix][1])
        ctx.problems.extend(warnings)

    @staticmethod
    def _from_record(ctx: BundleContext, ix, tile: dict, same_r: bool, a: int, n_layers: int, details: dict,
                     h_edges: dict, s_edges: dict) -> bool:
        """A trusted tile (check_bundle's trusted_tiles) checked from its record: its
        edges for the seams, its detail maxima against max_per_cell. False (the tile
        is read instead) unless the tile and every file of it are trusted."""
        from .. import tiles as T

        record = ctx.trusted_tiles.get(ix)
        paths = [tile["heightmap"]["path"], *(s["path"] for s in tile["splatmaps"]), *(d["path"] for d in tile["details"])]
        if record is None or not same_r or not all(ctx.trusted(p) for p in paths):
            return False
        got = T.summary_edges(record.get("edges"), tile["heightmap"]["resolution"], a, n_layers)
        if got is None:
            return False
        h_edges[ix], s_edges[ix], maxima = got
        for d in tile["details"]:
            dens = details.get(d["name"])
            if dens is not None and maxima.get(d["name"], 0) > dens["max_per_cell"]:
                ctx.add(Problem("S2S-E060", "density exceeds max_per_cell", file=d["path"],
                                actual=maxima[d["name"]], expected=f"<= {dens['max_per_cell']}"))
        return True


class ReportRule(Rule):
    """The build report: strict JSON."""

    name = "report"

    def check(self, ctx: BundleContext) -> None:
        rel = ctx.manifest["report"]
        data = ctx.read(rel)
        if data is not None:
            try:
                jsonio.parse_json(data, file=rel, code="S2S-E002")
            except S2SError as exc:
                ctx.problems.extend(exc.problems)


DOCUMENT_RULES: list[Rule] = [FilesRule(), TerrainRule(), WorldGridRule(), WorldTerrainRule(), DetailsRule(), WaterRule(),
                              AssetsRule(), PlacementsRule(), ReportRule()]
