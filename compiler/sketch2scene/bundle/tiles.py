"""Tiled worlds (bundle format 1.1): one terrain cut into a grid of N x M tiles.

A world folder holds the shared files of a v1 bundle (textures/, assets/, previews/,
placements.json with a tile id on every prefab and tree, build-report.json) and one
folder per tile::

    tiles/{i}_{j}/heightmap.r16       uint16 LE (R, R), row 0 = south (i counts east, j north)
    tiles/{i}_{j}/splat_{k}.png       RGBA8 (A, A), north up
    tiles/{i}_{j}/details/{name}.png  u8 instance counts (D, D), north up
    tiles/{i}_{j}/tile.json           the tile's record: the sha256 of its files, its edges

Neighbouring tiles share their edge vertices: heights[(i, j)][:, R-1] equals
heights[(i+1, j)][:, 0] and heights[(i, j)][R-1, :] equals heights[(i, j+1)][0, :], bit
for bit. All tiles use the world's vertical mapping: code v means
y = position.y + v / 65535 * size.y.

How a world is built and published
-----------------------------------
* The tiles of a world headed for TARGET accumulate in a build folder beside it,
  `.TARGET.s2s-world` (`build_folder`), never in TARGET itself: a good older world or
  bundle at TARGET stays as it is until the new one is published. `open_build` makes
  that folder (emptied unless resuming) with a partial marker in it.
* `write_tile` writes one tile atomically: its files go into a temporary folder under
  tiles/ (tile.json written last, everything flushed), which is then renamed to
  tiles/{i}_{j} in one step. A tile folder is complete iff its tile.json exists and
  the files match the hashes it lists; a killed worker leaves only a temporary folder,
  which `write_world` removes.
* `completed_tiles` lists the complete tiles (what --resume skips).
* `write_world` refuses a grid with a missing or damaged tile, checks every shared edge
  (S2S-E070) before anything is published (from the tiles' records: each task put
  its file hashes and its edges into tile.json, and a tile whose files still have the
  fingerprint (size, mtime, inode) taken when they were written or last hashed is not
  read again; any other tile is read, hashed and decoded), writes the shared files, then manifest.json
  LAST (temporary name, flushed, renamed), validates the whole world (a failure
  removes the manifest again), and with `target` swaps the build folder into place
  (one atomic exchange on Linux). Without `target` the folder itself becomes the
  world when its manifest lands.

A killed build therefore leaves a build folder without a manifest (no world; --resume
continues it) and the target untouched.
"""
from __future__ import annotations

import base64
import dataclasses
import hashlib
import json
import math
import os
import re
import secrets
import shutil
import stat
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from ..errors import Problem, S2SError, fail
from . import codecs
from .writer import fsync_dir
from .manifest import (
    COORDINATE_SYSTEM,
    MANIFEST_PATH,
    PLACEMENTS_PATH,
    REPORT_PATH,
    _v,
    dumps,
    layer_to_json,
    layers_from_json,
    placements_document,
    shared_sections,
)
from .model import (
    WORLD_FORMAT,
    Asset,
    Bundle,
    DetailLayer,
    Prefab,
    TerrainLayer,
    TreeInstance,
    TreePrototype,
    WaterBody,
)

TILES_DIR = "tiles"
TILE_RECORD = "tile.json"
TILE_FORMAT = "sketch2scene.tile/1.1"
MIN_TILE_RESOLUTION = 33  # Unity's TerrainData.heightmapResolution range
MAX_TILE_RESOLUTION = 4097
MIN_ALPHAMAP_RESOLUTION = 16  # Unity's TerrainData.alphamapResolution range
MAX_ALPHAMAP_RESOLUTION = 4096
SPLAT_JUMP_FACTOR = 2.0  # a jump across an edge beyond this times the tiles' own ...
SPLAT_JUMP_MARGIN = 4  # ... neighbour differences plus this many units is a warning
PARTIAL_MARKER = ".sketch2scene-partial"

_TILE_NAME = re.compile(r"^(0|[1-9][0-9]{0,5})_(0|[1-9][0-9]{0,5})$")
_TILE_TEMP = re.compile(r"^\.s2s-tile-(?:tmp|old)-[0-9]+_[0-9]+-[0-9a-f]{16}$")

Index = tuple[int, int]


# ------------------------------------------------------------------- layout


def tile_dir(index: Index) -> str:
    """Bundle path of tile (i, j)'s folder."""
    i, j = index
    return f"{TILES_DIR}/{int(i)}_{int(j)}"


def tile_heightmap_path(index: Index) -> str:
    """Bundle path of a tile's RAW16 heightmap."""
    return f"{tile_dir(index)}/heightmap.r16"


def tile_splat_path(index: Index, k: int) -> str:
    """Bundle path of a tile's k-th splatmap."""
    return f"{tile_dir(index)}/splat_{k}.png"


def tile_detail_path(index: Index, name: str) -> str:
    """Bundle path of a tile's density map of one detail layer."""
    return f"{tile_dir(index)}/details/{name}.png"


def tile_record_path(index: Index) -> str:
    """Bundle path of a tile's tile.json."""
    return f"{tile_dir(index)}/{TILE_RECORD}"


# ------------------------------------------------------------------- model


@dataclass
class TileData:
    """One tile's arrays: the unit a worker produces."""

    index: Index  # (i, j): i counts east, j north, from 0
    heights: np.ndarray  # uint16 (R, R), row 0 = south, codes in the world's vertical mapping
    splat: np.ndarray  # uint8 (A, A, L), row 0 = south, sums 255 per texel
    details: dict[str, np.ndarray] = field(default_factory=dict)  # name -> uint8 (D, D), row 0 = south


@dataclass
class WorldSpec:
    """Everything of a world but its tiles' arrays. Positions are world meters in the
    Unity frame; `size_m` is the whole world's, and its y the one height range every
    tile shares. `details` are DetailLayers with density None (the tiles hold the maps,
    each `detail_resolution` square). Prefabs and trees carry their tile or get the
    one `tile_of` gives."""

    position_m: tuple[float, float, float]
    size_m: tuple[float, float, float]
    tile_count: Index  # (N, M): tiles east, tiles north
    heightmap_resolution: int  # R = 2^n + 1, every tile
    alphamap_resolution: int  # A, every tile
    layers: list[TerrainLayer]
    generator_version: str
    detail_resolution: int = 0  # D, every tile and detail layer (0: no details)
    details: list[DetailLayer] = field(default_factory=list)
    tree_prototypes: list[TreePrototype] = field(default_factory=list)
    trees: list[TreeInstance] = field(default_factory=list)
    prefabs: list[Prefab] = field(default_factory=list)
    water: list[WaterBody] = field(default_factory=list)
    assets: list[Asset] = field(default_factory=list)
    blobs: dict[str, bytes] = field(default_factory=dict)  # shared textures, assets, previews
    report: dict[str, Any] = field(default_factory=dict)
    generator_name: str = "sketch2scene"

    @property
    def tile_size_m(self) -> tuple[float, float]:
        """(width east, depth north) of one tile in meters."""
        return self.size_m[0] / self.tile_count[0], self.size_m[2] / self.tile_count[1]

    def tile_position_m(self, index: Index) -> tuple[float, float, float]:
        """South-west bottom corner of tile `index`."""
        tw, td = self.tile_size_m
        return (self.position_m[0] + index[0] * tw, self.position_m[1], self.position_m[2] + index[1] * td)

    def indices(self) -> list[Index]:
        """Every tile of the grid, j-major (j = 0: i = 0..N-1, then j = 1, ...)."""
        n, m = self.tile_count
        return [(i, j) for j in range(m) for i in range(n)]

    @property
    def n_splatmaps(self) -> int:
        """Splatmaps per tile: four layers each."""
        return (len(self.layers) + 3) // 4


def tile_of(spec: WorldSpec, x_m: float, z_m: float) -> Index:
    """The tile that holds the point (x, z); a point on a shared edge goes to the east
    or north tile, one past the world's edge to the border tile."""
    tw, td = spec.tile_size_m
    n, m = spec.tile_count
    i = math.floor((x_m - spec.position_m[0]) / tw)
    j = math.floor((z_m - spec.position_m[2]) / td)
    return min(max(i, 0), n - 1), min(max(j, 0), m - 1)


def _tile_of_instance(spec: WorldSpec):
    def of(instance) -> Index:
        if instance.tile is not None:
            return tuple(int(v) for v in instance.tile)
        return tile_of(spec, instance.position_m[0], instance.position_m[2])

    return of


# ------------------------------------------------------------------- one tile


def tile_layout(spec: WorldSpec, index: Index) -> dict[str, Any]:
    """The manifest entry of tile `index` (index, position, heightmap, splatmaps, details)."""
    return {
        "index": [int(index[0]), int(index[1])],
        "position": _v(spec.tile_position_m(index)),
        "heightmap": {"path": tile_heightmap_path(index), "resolution": spec.heightmap_resolution, "encoding": "r16le"},
        "splatmaps": [{"path": tile_splat_path(index, k)} for k in range(spec.n_splatmaps)],
        "details": [{"name": d.name, "path": tile_detail_path(index, d.name)} for d in spec.details],
    }


def _check_tile_arrays(spec: WorldSpec, tile: TileData) -> None:
    n, m = spec.tile_count
    i, j = tile.index
    if not (0 <= i < n and 0 <= j < m):
        raise ValueError(f"tile {tile.index} is outside the {n} x {m} grid")
    r, a = spec.heightmap_resolution, spec.alphamap_resolution
    if tile.heights.dtype != np.uint16 or tile.heights.shape != (r, r):
        raise ValueError(f"tile {tile.index}: heights are {tile.heights.dtype} {tile.heights.shape}, expected uint16 ({r}, {r})")
    want = (a, a, len(spec.layers))
    if tile.splat.dtype != np.uint8 or tile.splat.shape != want:
        raise ValueError(f"tile {tile.index}: splat is {tile.splat.dtype} {tile.splat.shape}, expected uint8 {want}")
    sums = tile.splat.sum(axis=-1, dtype=np.int32)
    if (sums != 255).any():
        raise ValueError(f"tile {tile.index}: splat weights do not sum to 255 at {int((sums != 255).sum())} texels")
    names = [d.name for d in spec.details]
    if sorted(tile.details) != sorted(names):
        raise ValueError(f"tile {tile.index}: detail layers {sorted(tile.details)}, expected {sorted(names)}")
    dres = spec.detail_resolution
    for name, dens in tile.details.items():
        if dens.dtype != np.uint8 or dens.shape != (dres, dres):
            raise ValueError(f"tile {tile.index}: detail {name} is {dens.dtype} {dens.shape}, expected uint8 ({dres}, {dres})")


def encode_tile(spec: WorldSpec, tile: TileData) -> dict[str, bytes]:
    """The tile's files by world-relative path (tile.json not included)."""
    _check_tile_arrays(spec, tile)
    ix = tile.index
    files = {tile_heightmap_path(ix): codecs.encode_r16(tile.heights)}
    for k, data in enumerate(codecs.encode_splatmaps(tile.splat)):
        files[tile_splat_path(ix, k)] = data
    for d in spec.details:
        files[tile_detail_path(ix, d.name)] = codecs.encode_gray8(tile.details[d.name])
    return files


def _listing(files: Mapping[str, bytes]) -> dict[str, dict[str, Any]]:
    return {p: {"sha256": hashlib.sha256(b).hexdigest(), "bytes": len(b)} for p, b in sorted(files.items())}


def tile_record(spec: WorldSpec, tile: TileData, files: Mapping[str, bytes]) -> dict[str, Any]:
    """What tile.json holds: the manifest entry, the hashes of the tile's files, the
    height code range and `edges` (what publish checks the seams with, so that it
    reads no tile file: `tile_summary`)."""
    return {
        "format": TILE_FORMAT,
        **tile_layout(spec, tile.index),
        "files": _listing(files),
        "heights": {"min": int(tile.heights.min()), "max": int(tile.heights.max())},
        "edges": tile_summary(spec, tile),
    }


_SIDES = ("west", "east", "south", "north")


def _b64(a: np.ndarray, dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(a, dtype=dtype).tobytes()).decode("ascii")


def tile_summary(spec: WorldSpec, tile: TileData) -> dict[str, Any]:
    """The tile's edges as publish needs them, from its arrays: the four height edge
    rows (base64 of uint16 LE, R each, `tile_edges` order), the four splat edges
    (base64 of uint8 (A, L) row-major, `splat_edges` order), the largest neighbour
    difference just inside each splat edge, and each detail map's largest count."""
    h = tile_edges(tile.heights)
    s = splat_edges(tile.splat)
    return {
        "heights": {k: _b64(h[k], "<u2") for k in _SIDES},
        "splat": {k: _b64(s[k], "u1") for k in _SIDES},
        "splat_inner": {k: int(s[k + "_inner"]) for k in _SIDES},
        "details_max": {name: int(tile.details[name].max(initial=0)) for name in sorted(tile.details)},
    }


def summary_edges(summary: Any, r: int, a: int, n_layers: int) -> tuple[dict, dict, dict] | None:
    """(height edges as `tile_edges`, splat edges as `splat_edges`, detail maxima) from
    a tile record's `edges`; None when it is absent or not of these sizes."""
    try:
        h = {k: np.frombuffer(base64.b64decode(summary["heights"][k], validate=True), "<u2").astype(np.uint16) for k in _SIDES}
        s = {k: np.frombuffer(base64.b64decode(summary["splat"][k], validate=True), np.uint8).astype(np.int16) for k in _SIDES}
        inner = {k + "_inner": int(summary["splat_inner"][k]) for k in _SIDES}
        details = {str(k): int(v) for k, v in summary["details_max"].items()}
    except (KeyError, TypeError, ValueError, AttributeError):
        return None
    if any(v.shape != (r,) for v in h.values()) or any(v.size != a * n_layers for v in s.values()):
        return None
    return h, {**{k: v.reshape(a, n_layers) for k, v in s.items()}, **inner}, details


def _write_synced(path: Path, data: bytes) -> None:
    with open(path, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())


def write_tile(world_dir: Path, spec: WorldSpec, tile: TileData, *, _fail_after: int | None = None) -> dict[str, Any]:
    """Write tiles/{i}_{j}/ of `world_dir` atomically and return its record.

    The files go to a temporary folder under tiles/, tile.json last, all flushed; the
    folder then replaces tiles/{i}_{j} in one rename (an older copy of the tile is
    exchanged out and removed). `_fail_after` (tests only) raises after that many files."""
    world_dir = Path(world_dir)
    files = encode_tile(spec, tile)
    record = tile_record(spec, tile, files)
    tiles = world_dir / TILES_DIR
    tiles.mkdir(parents=True, exist_ok=True)
    i, j = tile.index
    tmp = tiles / f".s2s-tile-tmp-{i}_{j}-{secrets.token_hex(8)}"
    prefix = tile_dir(tile.index) + "/"
    os.mkdir(tmp)
    try:
        written = 0
        for rel in sorted(files):
            if _fail_after is not None and written >= _fail_after:
                raise RuntimeError("injected failure while writing the tile")
            path = tmp / rel[len(prefix):]
            path.parent.mkdir(parents=True, exist_ok=True)
            _write_synced(path, files[rel])
            written += 1
        if (tmp / "details").is_dir():
            fsync_dir(tmp / "details")
        if _fail_after is not None and written >= _fail_after:
            raise RuntimeError("injected failure while writing the tile")
        _write_synced(tmp / TILE_RECORD, dumps(record))
        fsync_dir(tmp)
        final = world_dir / tile_dir(tile.index)
        _replace_folder(tmp, final)
        fsync_dir(tiles)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return {**record, STAT_KEY: tile_stat(world_dir, tile.index, record)}


STAT_KEY = "_stat"  # in a record held in memory only (never in tile.json): `tile_stat` when it was verified


def tile_stat(world_dir: Path, index: Index, record: Mapping[str, Any]) -> dict[str, list[int]] | None:
    """{path: [bytes, mtime ns, inode]} of the tile's files and tile.json: the cheap
    fingerprint publish compares with the one taken when the files were written or
    verified (a file rewritten since then changes it); None if one is missing."""
    files = record.get("files") if isinstance(record, Mapping) else None
    if not isinstance(files, Mapping):
        return None
    out = {}
    for rel in sorted([*map(str, files), tile_record_path(index)]):
        try:
            st = os.lstat(Path(world_dir) / rel)
        except (OSError, TypeError, ValueError):
            return None
        out[str(rel)] = [int(st.st_size), int(st.st_mtime_ns), int(st.st_ino)]
    return out


def public_record(record: Mapping[str, Any]) -> dict[str, Any]:
    """The record as tile.json holds it (without the in-memory fingerprint)."""
    return {k: v for k, v in record.items() if k != STAT_KEY}


def _replace_folder(source: Path, target: Path) -> None:
    """Move the folder `source` onto `target`; an older `target` is removed after."""
    from .writer import _exchange

    if not os.path.lexists(target):
        os.rename(source, target)
        return
    if _exchange(source, target):  # the old folder is now at `source`, removed by the caller
        return
    old = target.parent / f".s2s-tile-old-{target.name}-{secrets.token_hex(8)}"
    os.rename(target, old)
    os.rename(source, target)
    shutil.rmtree(old, ignore_errors=True)


def _read_small(path: Path, limit: int) -> bytes | None:
    try:
        st = os.lstat(path)
    except OSError:
        return None
    if not stat.S_ISREG(st.st_mode) or st.st_size > limit:
        return None
    try:
        with open(path, "rb") as fh:
            return fh.read(limit + 1)
    except OSError:
        return None


MAX_TILE_RECORD_BYTES = 64 * 1024 * 1024


def _tile_problems(world_dir: Path, index: Index, record: Any, spec: WorldSpec | None, *,
                   read: bool = True) -> list[Problem]:
    """Why the tile folder `index` of `world_dir` is not complete with `record` (the
    parsed tile.json); [] when it is. Without `read` the files are not read (their
    fingerprint was checked by the caller): only the record and layout are."""
    rec_path = tile_record_path(index)
    if not isinstance(record, dict) or record.get("format") != TILE_FORMAT or not isinstance(record.get("files"), dict):
        return [Problem("S2S-E074", "tile.json is not a tile record", file=rec_path)]
    if record.get("index") != [index[0], index[1]]:
        return [Problem("S2S-E074", "tile.json names another tile", file=rec_path, actual=record.get("index"), expected=list(index))]
    problems = []
    if spec is not None:
        layout = tile_layout(spec, index)
        for key, want in layout.items():
            if record.get(key) != want:
                problems.append(Problem("S2S-E075", f"tile.json {key} differs from the world's layout", file=rec_path,
                                        actual=record.get(key), expected=want))
    prefix = tile_dir(index) + "/"
    for rel, entry in sorted(record["files"].items()):
        if not isinstance(rel, str) or not rel.startswith(prefix) or ".." in rel.split("/") or not isinstance(entry, dict):
            problems.append(Problem("S2S-E074", "tile.json lists a file outside its tile", file=rec_path, actual=str(rel)))
            continue
        if not read:
            continue
        want_bytes = entry.get("bytes")
        data = _read_small(world_dir / rel, want_bytes if isinstance(want_bytes, int) and want_bytes >= 0 else 0)
        if data is None or len(data) != want_bytes:
            problems.append(Problem("S2S-E074", "tile file is missing or its size differs from tile.json", file=rel,
                                    actual=None if data is None else len(data), expected=want_bytes))
            continue
        if hashlib.sha256(data).hexdigest() != entry.get("sha256"):
            problems.append(Problem("S2S-E074", "tile file's sha256 differs from tile.json", file=rel))
    return problems


def _load_record(world_dir: Path, index: Index) -> Any:
    data = _read_small(world_dir / tile_record_path(index), MAX_TILE_RECORD_BYTES)
    if data is None:
        return None
    try:
        return json.loads(data)
    except ValueError:
        return None


def completed_tiles(world_dir: Path, spec: WorldSpec | None = None) -> dict[Index, dict[str, Any]]:
    """The complete tiles of `world_dir` by (i, j), j-major: those whose tile.json
    exists and whose files match its hashes (and, with `spec`, whose layout is the
    spec's: a tile of another grid, resolution or layer set is not reused). Each
    record carries the fingerprint (STAT_KEY) its files had when they were hashed."""
    tiles = Path(world_dir) / TILES_DIR
    try:
        entries = list(os.scandir(tiles))
    except OSError:
        return {}
    done: dict[Index, dict[str, Any]] = {}
    for e in entries:
        match = _TILE_NAME.match(e.name)
        if not match or e.is_symlink() or not e.is_dir(follow_symlinks=False):
            continue
        index = (int(match.group(1)), int(match.group(2)))
        if spec is not None and not (index[0] < spec.tile_count[0] and index[1] < spec.tile_count[1]):
            continue
        record = _load_record(Path(world_dir), index)
        if not isinstance(record, dict):
            continue
        before = tile_stat(world_dir, index, record)
        if not _tile_problems(Path(world_dir), index, record, spec):
            done[index] = {**record, STAT_KEY: before}
    return dict(sorted(done.items(), key=lambda kv: (kv[0][1], kv[0][0])))


# ------------------------------------------------------------------- seams


def tile_edges(heights: np.ndarray) -> dict[str, np.ndarray]:
    """The four edge vertex rows of a tile's heights.

    Parameters
    ----------
    heights : (R, R) ndarray
        Heightmap codes (uint16) or meters, row 0 = south.

    Returns
    -------
    dict of str to (R,) ndarray
        Copies, heights' dtype: "west" and "east" columns from south to north, "south"
        and "north" rows from west to east.
    """
    return {"west": heights[:, 0].copy(), "east": heights[:, -1].copy(),
            "south": heights[0, :].copy(), "north": heights[-1, :].copy()}


def splat_edges(splat: np.ndarray) -> dict[str, np.ndarray]:
    """Edge texel columns and rows of a tile's splat and the largest neighbour difference just
    inside each edge: what the splat continuity check compares.

    Parameters
    ----------
    splat : (A, A, L) uint8
        Weights, row 0 = south.

    Returns
    -------
    dict
        "west", "east" (south to north), "south", "north" (west to east): (A, L)
        int16 copies of the edge texels; "west_inner", ...: int, the largest weight
        difference between the edge and the texels next to it.
    """
    # Copies of the outer two rows and columns only: a view would keep the whole
    # splat alive for as long as the edges are kept (every tile's, in a world check).
    cut = lambda a: np.array(a, dtype=np.int16)
    west, west1, east, east1 = cut(splat[:, 0]), cut(splat[:, 1]), cut(splat[:, -1]), cut(splat[:, -2])
    south, south1, north, north1 = cut(splat[0, :]), cut(splat[1, :]), cut(splat[-1, :]), cut(splat[-2, :])
    inner = lambda a, b: int(np.abs(a - b).max(initial=0))
    return {"west": west, "east": east, "south": south, "north": north,
            "west_inner": inner(west, west1), "east_inner": inner(east, east1),
            "south_inner": inner(south, south1), "north_inner": inner(north, north1)}


def neighbour_pairs(count: Index) -> Iterable[tuple[Index, Index, str]]:
    """(tile, neighbour, edge of tile) for every shared edge: east then north."""
    n, m = count
    for j in range(m):
        for i in range(n):
            if i + 1 < n:
                yield (i, j), (i + 1, j), "east"
            if j + 1 < m:
                yield (i, j), (i, j + 1), "north"


_OPPOSITE = {"east": "west", "north": "south"}


def seam_problems(edges: Mapping[Index, Mapping[str, np.ndarray]], count: Index,
                  file_of=tile_heightmap_path) -> list[Problem]:
    """S2S-E070 for every shared edge whose vertices differ between the two tiles.

    Parameters
    ----------
    edges : mapping of (i, j) to dict of str to (R,) ndarray
        Each tile's tile_edges of its uint16 codes; tiles absent are skipped.
    count : (int, int)
        Tiles along x and along z.
    file_of : callable
        (i, j) -> the bundle path a problem names.

    Returns
    -------
    list of Problem
        One per differing edge (east and north neighbours), with the largest code
        difference.
    """
    problems = []
    for a, b, edge in neighbour_pairs(count):
        if a not in edges or b not in edges:
            continue
        ea, eb = edges[a][edge], edges[b][_OPPOSITE[edge]]
        if ea.shape != eb.shape:
            continue  # a resolution problem, reported on its own
        diff = np.abs(ea.astype(np.int32) - eb.astype(np.int32))
        if diff.any():
            k = int(np.argmax(diff))
            problems.append(Problem(
                "S2S-E070",
                f"tiles {list(a)} and {list(b)} differ along their shared edge ({edge} edge of {list(a)}, "
                f"{_OPPOSITE[edge]} edge of {list(b)}) at {int((diff > 0).sum())} of {diff.size} vertices; "
                f"max code difference {int(diff.max())}, first at vertex {k} ({'south to north' if edge == 'east' else 'west to east'})",
                file=file_of(a), pointer=f"{edge} edge", actual=int(diff.max()), expected=0))
    return problems


def splat_seam_problems(edges: Mapping[Index, Mapping[str, Any]], count: Index,
                        file_of=lambda ix: tile_splat_path(ix, 0)) -> tuple[list[Problem], int]:
    """S2S-W070 where splat weights jump across a shared edge more than
    SPLAT_JUMP_FACTOR times the larger neighbour difference just inside either tile,
    plus SPLAT_JUMP_MARGIN; and the largest jump seen."""
    problems, worst = [], 0
    for a, b, edge in neighbour_pairs(count):
        if a not in edges or b not in edges:
            continue
        opp = _OPPOSITE[edge]
        ea, eb = edges[a][edge], edges[b][opp]
        if ea.shape != eb.shape:
            continue
        jump = int(np.abs(ea - eb).max(initial=0))
        worst = max(worst, jump)
        inside = max(edges[a][edge + "_inner"], edges[b][opp + "_inner"])
        if jump > SPLAT_JUMP_FACTOR * inside + SPLAT_JUMP_MARGIN:
            problems.append(Problem(
                "S2S-W070", f"splat weights jump by {jump} (of 255) across the edge between tiles {list(a)} and {list(b)} "
                f"({edge} edge of {list(a)}); inside the tiles neighbours differ by at most {inside}",
                file=file_of(a), pointer=f"{edge} edge", actual=jump, expected=f"<= {SPLAT_JUMP_FACTOR * inside + SPLAT_JUMP_MARGIN:g}"))
    return problems, worst


# ------------------------------------------------------------------- the world


def build_folder(target: Path) -> Path:
    """The folder beside `target` in which the tiles of a world headed for it accumulate."""
    target = Path(target).absolute()
    return target.parent / f".{target.name}.s2s-world"


def open_build(target: Path, *, resume: bool = False) -> Path:
    """Make (or, with `resume`, keep) the build folder of a world headed for `target`
    and return it. Fails fast (S2S-E902) when `target` may not be replaced: it must be
    absent, empty, a bundle or a world."""
    from .writer import check_output

    target = Path(target).absolute()
    check_output(target)
    build = build_folder(target)
    if os.path.lexists(build):
        if build.is_symlink() or not build.is_dir():
            raise fail("S2S-E902", "the build folder exists and is not a folder; nothing was touched", file=str(build))
        if not resume:
            _remove_build(build)
    build.mkdir(parents=True, exist_ok=True)
    (build / PARTIAL_MARKER).write_bytes(b"")
    return build


def _remove_build(build: Path) -> None:
    # Only a folder that is ours: our marker, our tiles, or a published world.
    names = {e.name for e in os.scandir(build)}
    if names and PARTIAL_MARKER not in names and MANIFEST_PATH not in names and names != {TILES_DIR}:
        raise fail("S2S-E902", "the build folder holds files that are not a world build; nothing was touched", file=str(build))
    shutil.rmtree(build)


def world_manifest(spec: WorldSpec, files: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The manifest of a tiled world; `files` maps every other file to {sha256, bytes}."""
    return {
        "format": WORLD_FORMAT,
        "generator": {"name": spec.generator_name, "version": spec.generator_version},
        "coordinate_system": dict(COORDINATE_SYSTEM),
        "terrain": {
            "position": _v(spec.position_m),
            "size": _v(spec.size_m),
            "alphamap_resolution": spec.alphamap_resolution,
            "layers": [layer_to_json(layer) for layer in spec.layers],
            "tile_grid": {"count": [int(v) for v in spec.tile_count], "tile_size": _v(spec.tile_size_m),
                          "heightmap_resolution": spec.heightmap_resolution},
            "tiles": [tile_layout(spec, ix) for ix in spec.indices()],
        },
        **shared_sections(spec, lambda d: {"resolution": spec.detail_resolution}),
        "placements": PLACEMENTS_PATH,
        "report": REPORT_PATH,
        "files": files,
    }


def shared_files(spec: WorldSpec, report: dict[str, Any] | None = None) -> dict[str, bytes]:
    """The world's files outside tiles/: placements (with tile ids), report, blobs."""
    files = {PLACEMENTS_PATH: dumps(placements_document(spec, tile_of=_tile_of_instance(spec))),
             REPORT_PATH: dumps(spec.report if report is None else report)}
    for path, data in spec.blobs.items():
        if path in files or path == MANIFEST_PATH or path.split("/")[0] == TILES_DIR:
            raise ValueError(f"blob path {path} collides with a world file")
        files[path] = data
    return files


def _as_records(records) -> dict[Index, dict[str, Any]]:
    if isinstance(records, Mapping):
        return {tuple(int(v) for v in k): r for k, r in records.items()}
    out: dict[Index, dict[str, Any]] = {}
    for r in records:
        out[tuple(int(v) for v in r["index"])] = r
    return out


def check_tiles(world_dir: Path, spec: WorldSpec, records) -> tuple[list[Problem], dict[str, Any]]:
    """Every tile of the grid present and intact with its record, and every shared
    edge equal: (problems, seam statistics). See `_check_tiles`."""
    problems, stats, _ = _check_tiles(world_dir, spec, records)
    return problems, stats


def _check_tiles(world_dir: Path, spec: WorldSpec, records) -> tuple[list[Problem], dict[str, Any], dict[Index, dict]]:
    """(problems, seam statistics, the tiles checked from their records alone).

    A tile whose record carries the fingerprint of its files (STAT_KEY: taken by
    write_tile right after writing them, or by completed_tiles right before hashing
    them) and whose files still have it is checked from tile.json alone: its files'
    hashes are the ones its task computed from the bytes it wrote, its edges the ones
    it took from the arrays it encoded. Any other tile (no fingerprint, or a file
    rewritten, moved or resized since) is read: every file hashed, the heights and
    splats decoded for the edges, one tile at a time."""
    world_dir = Path(world_dir)
    records = _as_records(records)
    problems: list[Problem] = []
    for ix in spec.indices():
        if ix not in records:
            problems.append(Problem("S2S-E071", f"tile {list(ix)} of the {spec.tile_count[0]} x {spec.tile_count[1]} grid is missing",
                                    file=tile_record_path(ix), expected=list(ix)))
    grid = set(spec.indices())
    for ix in records:
        if ix not in grid:
            problems.append(Problem("S2S-E071", f"tile {list(ix)} lies outside the {spec.tile_count[0]} x {spec.tile_count[1]} grid",
                                    file=tile_record_path(ix)))
    h_edges, s_edges, trusted = {}, {}, {}
    r, a, n_layers = spec.heightmap_resolution, spec.alphamap_resolution, len(spec.layers)
    for ix in spec.indices():
        if ix not in records:
            continue
        on_disk = _load_record(world_dir, ix)
        if on_disk != public_record(records[ix]):
            problems.append(Problem("S2S-E074", "tile.json is missing or differs from the tile's record", file=tile_record_path(ix)))
            continue
        stat_then = records[ix].get(STAT_KEY)
        summary = None
        if stat_then is not None and tile_stat(world_dir, ix, on_disk) == stat_then:
            summary = summary_edges(on_disk.get("edges"), r, a, n_layers)
        bad = _tile_problems(world_dir, ix, on_disk, spec, read=summary is None)
        if bad:
            problems.extend(bad)
            continue
        if summary is not None:
            h_edges[ix], s_edges[ix], _ = summary
            trusted[ix] = on_disk
            continue
        heights = codecs.decode_r16((world_dir / tile_heightmap_path(ix)).read_bytes(), r)
        h_edges[ix] = tile_edges(heights)
        splat = np.empty((a, a, n_layers), np.uint8)
        for k in range(spec.n_splatmaps):
            rgba = codecs.decode_splatmap((world_dir / tile_splat_path(ix, k)).read_bytes())
            used = min(4, n_layers - 4 * k)
            splat[:, :, 4 * k: 4 * k + used] = rgba[:, :, :used]
        s_edges[ix] = splat_edges(splat)
    problems.extend(seam_problems(h_edges, spec.tile_count))
    warnings, worst = splat_seam_problems(s_edges, spec.tile_count)
    problems.extend(warnings)
    stats = {"edges": sum(1 for _ in neighbour_pairs(spec.tile_count)), "max_height_code_difference":
             max((p.actual for p in problems if p.code == "S2S-E070"), default=0), "max_splat_jump": worst}
    return problems, stats, trusted


def write_world(world_dir: Path, spec: WorldSpec, records, *, target: Path | None = None,
                _fail_after: int | None = None) -> None:
    """Publish the world whose tiles lie in `world_dir` (records: from write_tile or
    completed_tiles, by index or as a list).

    Refuses (S2SError, nothing published) a grid with a missing, extra or damaged
    tile, or a shared edge that differs (S2S-E070). Writes the shared files, then
    manifest.json last, validates the world and, with `target`, swaps `world_dir` into
    `target` atomically (an older world or bundle there is removed only then).
    `_fail_after` (tests only) raises after that many shared files."""
    world_dir = Path(world_dir).absolute()
    records = _as_records(records)
    problems, seams, trusted = _check_tiles(world_dir, spec, records)
    errors = [p for p in problems if p.is_error]
    if errors:
        raise S2SError([Problem("S2S-E903", "the world's tiles are incomplete or do not join; nothing was published",
                                file=str(target or world_dir)), *errors])
    # The world's facts merged into what the builder reported (its own "world" entries kept).
    world = dict(spec.report.get("world", {}))
    world.update(tile_count=[int(v) for v in spec.tile_count], tiles=len(records), seams=seams,
                 seam_warnings=[p.as_dict() for p in problems if not p.is_error])
    report = {**spec.report, "world": world}
    files = shared_files(spec, report)
    _clear_for_publish(world_dir, spec, files)
    made: set[Path] = set()
    for n, rel in enumerate(sorted(files)):
        if _fail_after is not None and n >= _fail_after:
            raise RuntimeError("injected failure while writing the world")
        path = world_dir / rel
        if path.parent not in made:
            path.parent.mkdir(parents=True, exist_ok=True)
            made.add(path.parent)
        _write_synced(path, files[rel])
    listing = _listing(files)
    for ix in spec.indices():
        listing.update(records[ix]["files"])
        data = (world_dir / tile_record_path(ix)).read_bytes()
        listing[tile_record_path(ix)] = {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)}
    manifest = dumps(world_manifest(spec, dict(sorted(listing.items()))))
    tmp_manifest = world_dir / f".{MANIFEST_PATH}.tmp"
    _write_synced(tmp_manifest, manifest)
    if (world_dir / PARTIAL_MARKER).exists():
        os.unlink(world_dir / PARTIAL_MARKER)
    os.replace(tmp_manifest, world_dir / MANIFEST_PATH)
    fsync_dir(world_dir)
    from .validate import check_bundle

    invalid = [p for p in check_bundle(world_dir, trusted_tiles=trusted).problems if p.is_error]
    if invalid:
        os.unlink(world_dir / MANIFEST_PATH)
        raise S2SError([Problem("S2S-E903", "the world failed its own validation; nothing was published",
                                file=str(target or world_dir)), *invalid])
    if target is not None:
        _publish(world_dir, Path(target).absolute())


def _clear_for_publish(world_dir: Path, spec: WorldSpec, files: Mapping[str, bytes]) -> None:
    """Remove what would not belong to the world: temporary and stale tile folders of
    ours under tiles/, an older manifest, and (in a build folder, which holds only our
    files) shared files of an earlier attempt."""
    for stale in (world_dir / MANIFEST_PATH, world_dir / f".{MANIFEST_PATH}.tmp"):
        if stale.is_file() and not stale.is_symlink():
            os.unlink(stale)
    grid = {tile_dir(ix).split("/")[1] for ix in spec.indices()}
    tiles = world_dir / TILES_DIR
    for e in list(os.scandir(tiles)) if tiles.is_dir() else []:
        if e.is_symlink():
            continue
        if _TILE_TEMP.match(e.name) or (_TILE_NAME.match(e.name) and e.name not in grid):
            shutil.rmtree(e.path, ignore_errors=True)
    if (world_dir / PARTIAL_MARKER).exists():
        for e in list(os.scandir(world_dir)):
            if e.name in (TILES_DIR, PARTIAL_MARKER) or e.is_symlink():
                continue
            if e.is_dir(follow_symlinks=False):
                shutil.rmtree(e.path)
            else:
                os.unlink(e.path)


def _publish(build: Path, target: Path) -> None:
    """Swap the published build folder into `target` under the writer's lock."""
    from .writer import _DirLock, _remove_ours, _swap_in, check_output

    target.parent.mkdir(parents=True, exist_ok=True)
    with _DirLock(target.parent):
        check_output(target)
        existed = os.path.lexists(target)
        _swap_in(build, target, build)
        if existed and build.exists():  # the exchange left the old output here
            _remove_ours(build)
        fsync_dir(target.parent)


# ------------------------------------------------------------------- splitting a v1 bundle


def _is_pow2(n: int) -> bool:
    return n > 0 and n & (n - 1) == 0


def split_bundle(bundle: Bundle, count: Index) -> tuple[WorldSpec, list[TileData]]:
    """Cut a v1 bundle into an N x M world: tiles share their edge vertices (the
    bundle's own), splat and detail maps are partitioned. The heightmap is square, so
    equal tiles need N == M with (R - 1) / N a power of two (tile R >= 33), and the
    alphamap (detail) resolution divisible by N (>= 16 texels per tile)."""
    n, m = (int(v) for v in count)
    t = bundle.terrain
    r = t.heightmap_resolution
    if n < 1 or m < 1 or n != m:
        raise ValueError(f"a square heightmap splits into equal tiles only on a square grid, not {n} x {m}")
    if (r - 1) % n or not _is_pow2((r - 1) // n) or (r - 1) // n + 1 < MIN_TILE_RESOLUTION:
        raise ValueError(f"heightmap resolution {r} does not split into {n} tiles of 2^k+1 >= {MIN_TILE_RESOLUTION} heights")
    a = t.alphamap_resolution
    if a % n or a // n < MIN_ALPHAMAP_RESOLUTION or not _is_pow2(a // n):
        raise ValueError(f"alphamap resolution {a} does not split into {n} tiles of a power of two >= {MIN_ALPHAMAP_RESOLUTION}")
    d_res = bundle.details[0].resolution if bundle.details else 0
    if any(d.resolution != d_res for d in bundle.details) or d_res % n:
        raise ValueError(f"detail resolutions {[d.resolution for d in bundle.details]} do not split into {n} equal tiles")
    rt, at, dt = (r - 1) // n + 1, a // n, d_res // n
    spec = WorldSpec(
        position_m=tuple(t.position_m), size_m=tuple(t.size_m), tile_count=(n, m),
        heightmap_resolution=rt, alphamap_resolution=at, layers=list(t.layers),
        generator_version=bundle.generator_version, generator_name=bundle.generator_name,
        detail_resolution=dt, details=[dataclasses.replace(d, density=None) for d in bundle.details],
        tree_prototypes=list(bundle.tree_prototypes), water=list(bundle.water), assets=list(bundle.assets),
        blobs=dict(bundle.blobs), report=dict(bundle.report),
    )
    spec.trees = [dataclasses.replace(x, tile=tile_of(spec, x.position_m[0], x.position_m[2])) for x in bundle.trees]
    spec.prefabs = [dataclasses.replace(x, tile=tile_of(spec, x.position_m[0], x.position_m[2])) for x in bundle.prefabs]
    tiles = []
    for i, j in spec.indices():
        tiles.append(TileData(
            index=(i, j),
            heights=np.ascontiguousarray(t.heights[j * (rt - 1): j * (rt - 1) + rt, i * (rt - 1): i * (rt - 1) + rt]),
            splat=np.ascontiguousarray(t.splat[j * at: (j + 1) * at, i * at: (i + 1) * at]),
            details={d.name: np.ascontiguousarray(d.density[j * dt: (j + 1) * dt, i * dt: (i + 1) * dt]) for d in bundle.details},
        ))
    return spec, tiles


# ------------------------------------------------------------------- reading


class World:
    """A published world, its tiles loaded on demand (each file checked against the
    manifest's hash when it is read)."""

    def __init__(self, root: Path, manifest: dict[str, Any], placements: dict[str, Any], spec: WorldSpec):
        self.root = Path(root)
        self.manifest = manifest
        self.placements = placements
        self.spec = spec  # type: ignore[assignment]
        self._entries = {tuple(e["index"]): e for e in manifest["terrain"]["tiles"]}

    @property
    def tile_count(self) -> Index:
        """(tiles east, tiles north)."""
        return self.spec.tile_count

    def indices(self) -> list[Index]:
        """Every tile of the grid, j-major."""
        return self.spec.indices()

    def tile_entry(self, i: int, j: int) -> dict[str, Any]:
        """The manifest's record of tile (i, j)."""
        return self._entries[(i, j)]

    def _bytes(self, rel: str) -> bytes:
        entry = self.manifest["files"].get(rel)
        if entry is None:
            raise fail("S2S-E013", "file is not listed in manifest.files", file=rel)
        data = _read_small(self.root / rel, int(entry["bytes"]))
        if data is None or len(data) != entry["bytes"]:
            raise fail("S2S-E015", "file is missing or its byte count differs from manifest.files", file=rel)
        if hashlib.sha256(data).hexdigest() != entry["sha256"]:
            raise fail("S2S-E014", "sha256 differs from manifest.files", file=rel)
        return data

    def heights(self, i: int, j: int) -> np.ndarray:
        """One tile's heightmap, read and checked against the manifest now.

        Parameters
        ----------
        i, j : int
            The tile's index along x (east) and z (north).

        Returns
        -------
        (R, R) uint16
            Codes, row 0 = south.
        """
        e = self.tile_entry(i, j)["heightmap"]
        return codecs.decode_r16(self._bytes(e["path"]), int(e["resolution"]))

    def heights_m(self, i: int, j: int) -> np.ndarray:
        """One tile's world heights.

        Parameters
        ----------
        i, j : int
            The tile's index along x (east) and z (north).

        Returns
        -------
        (R, R) float64
            Heights y in meters, Unity frame, row 0 = south.
        """
        return self.spec.position_m[1] + self.heights(i, j).astype(np.float64) / 65535.0 * self.spec.size_m[1]

    def splat(self, i: int, j: int) -> np.ndarray:
        """One tile's splat weights, read and checked against the manifest now.

        Parameters
        ----------
        i, j : int
            The tile's index along x (east) and z (north).

        Returns
        -------
        (A, A, L) uint8
            Weights of the spec's L layers, row 0 = south.
        """
        n_layers = len(self.spec.layers)
        a = self.spec.alphamap_resolution
        out = np.empty((a, a, n_layers), np.uint8)
        for k, s in enumerate(self.tile_entry(i, j)["splatmaps"]):
            used = min(4, n_layers - 4 * k)
            out[:, :, 4 * k: 4 * k + used] = codecs.decode_splatmap(self._bytes(s["path"]))[:, :, :used]
        return out

    def details(self, i: int, j: int) -> dict[str, np.ndarray]:
        """One tile's detail density maps, read and checked against the manifest now.

        Parameters
        ----------
        i, j : int
            The tile's index along x (east) and z (north).

        Returns
        -------
        dict of str to (D, D) uint8
            Detail layer name -> instances per cell, row 0 = south.
        """
        return {d["name"]: codecs.decode_gray8(self._bytes(d["path"])) for d in self.tile_entry(i, j)["details"]}

    def tile(self, i: int, j: int) -> TileData:
        """Tile (i, j)'s heights, splat and details, read and checked now."""
        return TileData((i, j), self.heights(i, j), self.splat(i, j), self.details(i, j))

    def trees_of(self, i: int, j: int) -> list[TreeInstance]:
        """The trees tile (i, j) holds."""
        return [t for t in self.spec.trees if t.tile == (i, j)]

    def prefabs_of(self, i: int, j: int) -> list[Prefab]:
        """The prefabs tile (i, j) holds."""
        return [p for p in self.spec.prefabs if p.tile == (i, j)]


def is_world_manifest(doc: Any) -> bool:
    """Whether a parsed manifest.json is a tiled world's (format 1.1)."""
    return isinstance(doc, dict) and doc.get("format") == WORLD_FORMAT


def is_world_folder(root: Path) -> bool:
    """True when root/manifest.json parses and names format 1.1 (a tiled world); the
    commands that read either kind use it to choose a reader, which validates."""
    from .. import jsonio

    data = _read_small(Path(root) / MANIFEST_PATH, jsonio.MAX_JSON_BYTES)
    try:
        return data is not None and is_world_manifest(json.loads(data))
    except ValueError:
        return False


def read_world(root: Path) -> World:
    """Open a published world: validates it first (every problem raised as one
    S2SError), then loads the tiles on demand."""
    from .validate import check_bundle

    root = Path(root)
    ctx = check_bundle(root)
    errors = [p for p in ctx.problems if p.is_error]
    if errors:
        raise S2SError(errors)
    if not is_world_manifest(ctx.manifest):
        raise fail("S2S-E004", "a single-terrain bundle, not a tiled world (format sketch2scene.bundle/1.1)", file=MANIFEST_PATH,
                   pointer="/format", actual=ctx.manifest.get("format"), expected=WORLD_FORMAT)
    return world_from_documents(root, ctx.manifest, ctx.placements, ctx.read)


def world_from_documents(root: Path, m: dict[str, Any], placements: dict[str, Any], read) -> World:
    """A World over validated documents; `read(rel)` gives a checked file's bytes."""
    from .manifest import model_from_documents
    from .model import Terrain

    t = m["terrain"]
    grid = t["tile_grid"]
    generated = {m["placements"], m["report"]} | {rel for rel in m["files"] if rel.split("/")[0] == TILES_DIR}
    blobs = {rel: read(rel) for rel in sorted(m["files"]) if rel not in generated}
    report = json.loads(read(m["report"]))
    placeholder = Terrain(tuple(t["position"]), tuple(t["size"]), np.zeros((1, 1), np.uint16), np.zeros((1, 1, 1), np.uint8), [])
    shared = model_from_documents(m, {**placements, "format": None}, placeholder,
                                  {d["name"]: None for d in m["details"]}, blobs, report)
    for inst, doc in zip(shared.trees, placements["trees"]):
        inst.tile = tuple(doc["tile"])
    for inst, doc in zip(shared.prefabs, placements["prefabs"]):
        inst.tile = tuple(doc["tile"])
    spec = WorldSpec(
        position_m=tuple(float(v) for v in t["position"]), size_m=tuple(float(v) for v in t["size"]),
        tile_count=tuple(int(v) for v in grid["count"]), heightmap_resolution=int(grid["heightmap_resolution"]),
        alphamap_resolution=int(t["alphamap_resolution"]), layers=layers_from_json(t["layers"]),
        generator_version=shared.generator_version, generator_name=shared.generator_name,
        detail_resolution=int(m["details"][0]["density"]["resolution"]) if m["details"] else 0,
        details=shared.details, tree_prototypes=shared.tree_prototypes, trees=shared.trees, prefabs=shared.prefabs,
        water=shared.water, assets=shared.assets, blobs=blobs, report=report,
    )
    return World(root, m, placements, spec)
