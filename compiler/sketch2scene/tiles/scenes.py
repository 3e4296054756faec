"""A world from a folder of scene folders: each scene compiled to one tile.

The grid (`plan_scene_world`, from the scene.json files alone): every scene gives
`terrain.size_m` as a square of the same side S (its tile); its camera's `center_m`
(the ground point on the image-center ray) places it: the scenes' centers are
rounded to cells of an S x S grid, whose origin is the median of their offsets
within their cells (one center a little off its cell's middle does not move the
grid). A center more than SCENE_GRID_TOLERANCE S from its cell's middle, two scenes
in one cell, or a cell of the bounding N x M grid without a scene is S2S-E165,
naming the scene folder and the field. Adjacency follows from the cells.

Pass 1 (one Dask task per scene, `scene_pass_task`): the scene compiled as one
terrain over exactly its cell (TerrainOptions.extent_m) at the world's R and A, as
`compile` compiles it; its float heights and classes are kept in the build folder
(passes/{i}_{j}/, renamed into place whole), with a summary: edges, classes, layers
and their textures, objects, water, report.

Stitch (the client, edges only): one target per shared edge, the mean of the two
scenes' edges, whose ends go to the mean of every scene at that corner (faded in
over the blend); the world's one height range from the tiles' ranges and their
corrections.

Pass 2 (one task per tile, `scene_tile_task`): the tile's heights plus the
correction that takes its edges to their targets, faded into the interior over
the blend (a Coons patch of the edge differences), the edges then set to the
targets themselves: both tiles of an edge quantize the same floats, so their codes
are equal bit for bit. The splat is compiled from the classes of the tile grown by
the plan's margin, taken from the neighbours' classes beyond the edges (each
vertex's classes from one owner tile), so both sides of an edge blend the same
classes the same way; the details follow from the splat. A task holds its own
tile's arrays and the classes of its neighbours.
"""
from __future__ import annotations

import hashlib
import os
import pickle
import secrets
import shutil
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..defaults import (CLASS_TO_CATEGORY, DETAIL_RULES, HEIGHT_MARGIN_MIN_M, SCENE_GRID_TOLERANCE,
                        SCENE_SEAM_BLEND_FRACTION, SCENE_SEAM_WARN_M, CompileOptions, TerrainOptions)
from ..errors import Problem, S2SError, fail
from .plan import MAX_TILES_PER_SIDE, TilePlan, check_tile_resolution, plan_tiles

SCENE_FILE = "scene.json"
PASSES_DIR = "passes"  # in the build folder: pass 1's results, removed at publish
PASS_SUMMARY = "pass.pkl"
SCENES_MARK = ".s2s-scenes"  # in the build folder: the digest of the scenes and the plan (for --resume)
EDGES = ("W", "E", "S", "N")

Index = tuple[int, int]


# ------------------------------------------------------------------- the grid


def scene_folders(root: Path) -> list[Path]:
    """The scene folders of `root` (its subfolders holding a scene.json), by name."""
    root = Path(root)
    try:
        entries = sorted(os.scandir(root), key=lambda e: e.name)
    except OSError:
        return []
    return [Path(e.path) for e in entries
            if not e.name.startswith(".") and e.is_dir(follow_symlinks=False) and (Path(e.path) / SCENE_FILE).is_file()]


def is_scene_world(root: Path) -> bool:
    """True when `root` is a folder of scene folders (no scene.json of its own)."""
    root = Path(root)
    return root.is_dir() and not (root / SCENE_FILE).exists() and bool(scene_folders(root))


@dataclass(frozen=True)
class SceneCell:
    """One scene folder of a world of scenes and the grid cell it fills."""

    index: Index  # (i, j): i counts east, j north
    folder: str  # absolute path of the scene folder
    center_m: tuple[float, float]  # its camera's center (x, z)


@dataclass(frozen=True)
class SceneWorldPlan:
    """The grid of a world of scenes: the tile plan (N x M tiles of R heights over
    S-meter cells), the scene of each cell (j-major), the height blend (vertices)."""

    plan: TilePlan
    cells: tuple[SceneCell, ...]
    blend: int
    digest: str  # sha256 of the plan, the options and every file of every scene folder

    def cell(self, index: Index) -> SceneCell:
        """The scene of tile (i, j)."""
        return next(c for c in self.cells if c.index == tuple(index))

    def extent_m(self, index: Index) -> tuple[float, float, float, float]:
        """(x0, z0, size_x, size_z) of the tile's cell."""
        tw, td = self.plan.tile_size_m
        return (self.plan.x0_m + index[0] * tw, self.plan.z0_m + index[1] * td, tw, td)


def _folder_digest(h, folder: Path) -> None:
    for p in sorted(folder.rglob("*")):
        if p.is_file() and not p.is_symlink():
            h.update(p.relative_to(folder).as_posix().encode() + b"\0")
            h.update(hashlib.sha256(p.read_bytes()).digest())


def plan_scene_world(root: Path, compile_opts: CompileOptions, tile_resolution: int | None = None) -> SceneWorldPlan:
    """The grid of the scene folders in `root` (the rule in the module's docstring).
    R: tile_resolution, else the finest any scene's ground sampling asks
    (terrain.grid.resolution_for, as `compile` picks it); A: the options' alphamap
    resolution, else R - 1. Raises S2S-E165 with every problem found."""
    from .. import __version__, jsonio
    from ..terrain.grid import resolution_for

    root = Path(root)
    folders = scene_folders(root)
    if not folders:
        raise fail("S2S-E165", "the folder holds no scene folder (a subfolder with a scene.json)", file=str(root))
    docs = [jsonio.read_checked(f / SCENE_FILE, "scene.schema.json", code="S2S-E103", what=SCENE_FILE) for f in folders]
    problems: list[Problem] = []
    sides: dict[Path, float] = {}
    for f, doc in zip(folders, docs):
        size = doc.get("terrain", {}).get("size_m")
        where = dict(file=str(f / SCENE_FILE), pointer="/terrain/size_m")
        if size is None:
            problems.append(Problem("S2S-E165", "a scene of a world needs terrain.size_m, its tile's side (the tiles are "
                                                "equal squares)", **where))
        elif float(size[0]) != float(size[1]):
            problems.append(Problem("S2S-E165", "a scene of a world covers a square tile", actual=list(size),
                                    expected="[S, S]", **where))
        else:
            sides[f] = float(size[0])
    if problems:
        raise S2SError(problems)
    side = sides[folders[0]]
    for f in folders[1:]:
        if sides[f] != side:
            problems.append(Problem("S2S-E165", f"tile side differs from {folders[0].name}'s: the tiles of a world are equal",
                                    file=str(f / SCENE_FILE), pointer="/terrain/size_m", actual=[sides[f]] * 2,
                                    expected=[side, side]))
    if problems:
        raise S2SError(problems)

    centers = np.array([[float(d["camera"]["center_m"][0]), float(d["camera"]["center_m"][2])] for d in docs])
    first = np.rint((centers - centers.min(axis=0)) / side).astype(np.int64)
    origin = np.median(centers - (first + 0.5) * side, axis=0)  # south-west corner of cell (0, 0)
    cells = np.rint((centers - origin) / side - 0.5).astype(np.int64)
    shift = cells.min(axis=0)
    cells -= shift
    origin = origin + shift * side
    seen: dict[Index, Path] = {}
    for f, c, cell in zip(folders, centers, cells):
        index = (int(cell[0]), int(cell[1]))
        middle = origin + (cell + 0.5) * side
        off = float(np.abs(c - middle).max())
        where = dict(file=str(f / SCENE_FILE), pointer="/camera/center_m")
        if off > SCENE_GRID_TOLERANCE * side:
            problems.append(Problem(
                "S2S-E165", f"the camera's center (x {c[0]:g}, z {c[1]:g}) lies {off:.2f} m off the middle of grid cell "
                f"{list(index)} (x {middle[0]:g}, z {middle[1]:g}); the scenes' centers must sit on a grid of "
                f"{side:g} m cells (within {SCENE_GRID_TOLERANCE:g} of a cell)", actual=[c[0], c[1]],
                expected=[float(middle[0]), float(middle[1])], **where))
        elif index in seen:
            problems.append(Problem("S2S-E165", f"two scenes in grid cell {list(index)}: {seen[index].name} and {f.name}",
                                    actual=list(index), **where))
        else:
            seen[index] = f
    n, m = int(cells[:, 0].max()) + 1, int(cells[:, 1].max()) + 1
    if not problems:
        gaps = [[i, j] for j in range(m) for i in range(n) if (i, j) not in seen]
        if gaps:
            problems.append(Problem(
                "S2S-E165", f"no scene covers grid cell(s) {gaps} of the {n} x {m} grid the scenes span (cells of "
                f"{side:g} m from x {origin[0]:g}, z {origin[1]:g}): a world is a full rectangle of tiles",
                file=str(root), actual=gaps))
        if max(n, m) > MAX_TILES_PER_SIDE:
            problems.append(Problem("S2S-E165", f"the scenes span {n} x {m} cells; at most {MAX_TILES_PER_SIDE} a side",
                                    file=str(root), actual=[n, m]))
    if problems:
        raise S2SError(problems)

    if tile_resolution is None:
        need = max(resolution_for(side, float(d["camera"]["pixel_size_m"])) for d in docs)
        tile_resolution = need
    r = check_tile_resolution(int(tile_resolution))
    a = compile_opts.terrain.alphamap_resolution or r - 1
    plan = plan_tiles((n, m), r, float(origin[0]), float(origin[1]), n * side, m * side, compile_opts.terrain.splat_blend_m, a)
    blend = int(max(2, min(round(SCENE_SEAM_BLEND_FRACTION * (r - 1)), (r - 1) // 2 - 1)))
    ordered = sorted(((seen[(i, j)], (i, j), centers[folders.index(seen[(i, j)])]) for j in range(m) for i in range(n)),
                     key=lambda t: (t[1][1], t[1][0]))
    scene_cells = tuple(SceneCell(ix, str(f.absolute()), (float(c[0]), float(c[1]))) for f, ix, c in ordered)
    h = hashlib.sha256(f"{__version__}|{plan!r}|{blend}|{compile_opts!r}".encode())
    for cell in scene_cells:
        h.update(f"|{cell.index}|{Path(cell.folder).name}|".encode())
        _folder_digest(h, Path(cell.folder))
    return SceneWorldPlan(plan, scene_cells, blend, h.hexdigest())


# ------------------------------------------------------------------- pass 1


@dataclass
class ScenePass:
    """What pass 1 keeps of one scene's compile besides its arrays (pass.pkl)."""

    index: Index
    folder: str
    classes: list[str]  # the scene's class names (its classes.npy indexes them)
    present: list[str]  # the classes at its vertices
    edges: dict[str, np.ndarray]  # "W", "E" (R,) south to north; "S", "N" (R,) west to east; float64 m
    h_min: float
    h_max: float
    layers: list  # TerrainLayers, its own order and names
    details: list  # DetailLayers, density None
    tree_prototypes: list
    trees: list
    prefabs: list
    water: list
    assets: list
    blobs: dict[str, bytes]  # its layers' and details' textures, its assets ({} in the client's copy)
    blob_sha: dict[str, str]  # sha256 of each of those
    report: dict[str, Any]
    warnings: list[dict]

    def light(self) -> "ScenePass":
        """The copy the client keeps: everything but the blobs' bytes (they stay in
        the build folder until the stitch reads the ones the world uses)."""
        return replace(self, blobs={})


def pass_dir(build: Path, index: Index) -> Path:
    """Where tile (i, j)'s first-pass result is kept in the build folder."""
    return Path(build) / PASSES_DIR / f"{int(index[0])}_{int(index[1])}"


def tile_edges_m(h: np.ndarray) -> dict[str, np.ndarray]:
    """The four edges of a tile's heights.

    Parameters
    ----------
    h : (R, R) ndarray of float
        Heights in meters, row 0 = south.

    Returns
    -------
    dict of str to (R,) ndarray
        Copies: "W", "E" columns from south to north, "S", "N" rows from west to east.
    """
    return {"W": h[:, 0].copy(), "E": h[:, -1].copy(), "S": h[0, :].copy(), "N": h[-1, :].copy()}


@dataclass(frozen=True)
class ScenePassJob:
    """What one first-pass task compiles: the scene folder of tile (i, j) and its options."""

    index: Index
    folder: str
    options: CompileOptions  # the terrain's extent, R and A fixed to the tile's


def _scene_problems(err: S2SError, folder: str) -> S2SError:
    """The scene's problems with their files named under its folder."""
    return S2SError([replace(p, file=str(Path(folder) / p.file) if p.file else folder) for p in err.problems])


def scene_pass_task(job: ScenePassJob, _spec, build_dir: str, index: Index):
    """One Dask task: compile scene `job` over its tile and keep the result in the
    build folder (passes/{i}_{j}: heights.npy float64 (R, R), classes.npy uint8
    (R, R), pass.pkl; renamed into place whole). Returns (index, ScenePass,
    warnings as dicts, seconds)."""
    from ..pipeline import compile_folder
    from .schedule import release_memory

    t0 = time.perf_counter()
    try:
        result = compile_folder(Path(job.folder), job.options)
    except S2SError as e:
        raise _scene_problems(e, job.folder) from None
    b = result.bundle
    heights = np.ascontiguousarray(result.terrain.heights_m, dtype=np.float64)
    classes = np.ascontiguousarray(result.terrain.class_idx, dtype=np.uint8)
    names = list(b.report["scene"]["classes"])
    if classes.size and int(classes.max()) >= len(names):
        raise ValueError(f"{job.folder}: a vertex class {int(classes.max())} is outside its {len(names)} classes")
    present = [names[k] for k in np.flatnonzero(np.bincount(classes.ravel(), minlength=len(names)))]
    wanted = {layer.albedo for layer in b.terrain.layers} | {layer.normal for layer in b.terrain.layers if layer.normal}
    wanted |= {d.texture for d in b.details if d.texture} | {a.path for a in b.assets}
    warnings = [replace(w, file=str(Path(job.folder) / w.file) if w.file else job.folder).as_dict() for w in result.warnings]
    summary = ScenePass(
        index=tuple(index), folder=job.folder, classes=names, present=present, edges=tile_edges_m(heights),
        h_min=min([float(heights.min())] + [w.level_m for w in b.water]),
        h_max=max([float(heights.max())] + [w.level_m for w in b.water]),
        layers=list(b.terrain.layers), details=[replace(d, density=None) for d in b.details],
        tree_prototypes=list(b.tree_prototypes), trees=list(b.trees), prefabs=list(b.prefabs), water=list(b.water),
        assets=list(b.assets), blobs={p: b.blobs[p] for p in sorted(wanted)},
        blob_sha={p: hashlib.sha256(b.blobs[p]).hexdigest() for p in sorted(wanted)},
        report={k: b.report.get(k) for k in ("scene", "calibration", "terrain", "counts")}, warnings=warnings)
    _write_pass(Path(build_dir), summary, heights, classes)
    del result, b, heights, classes
    release_memory()
    return tuple(index), summary.light(), [], time.perf_counter() - t0


def _write_pass(build: Path, summary: ScenePass, heights: np.ndarray, classes: np.ndarray) -> None:
    final = pass_dir(build, summary.index)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.parent / f".tmp-{final.name}-{secrets.token_hex(8)}"
    tmp.mkdir()
    try:
        for name, data in (("heights.npy", heights), ("classes.npy", classes)):
            with open(tmp / name, "wb") as fh:
                np.save(fh, data)
                fh.flush()
                os.fsync(fh.fileno())
        with open(tmp / PASS_SUMMARY, "wb") as fh:  # last: the folder is complete once it is renamed
            pickle.dump(summary, fh, protocol=pickle.HIGHEST_PROTOCOL)
            fh.flush()
            os.fsync(fh.fileno())
        if final.exists():
            shutil.rmtree(final)
        os.rename(tmp, final)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def load_pass(build: Path, index: Index, r: int) -> ScenePass | None:
    """The kept pass-1 result of tile `index`, None unless it is complete (its
    summary loads and its arrays are (R, R))."""
    d = pass_dir(build, index)
    try:
        with open(d / PASS_SUMMARY, "rb") as fh:
            summary = pickle.load(fh)
        shapes = [np.load(d / name, mmap_mode="r").shape for name in ("heights.npy", "classes.npy")]
    except (OSError, ValueError, EOFError, pickle.UnpicklingError, AttributeError):
        return None
    if not isinstance(summary, ScenePass) or tuple(summary.index) != tuple(index) or shapes != [(r, r), (r, r)]:
        return None
    return summary.light()


def pass_blob_reader(build: Path) -> Callable[[Index, str], bytes]:
    """(index, path) -> the bytes of a blob kept by that tile's pass 1 (the last
    tile's summary is kept loaded: the stitch reads tile by tile)."""
    cache: dict[Index, ScenePass] = {}

    def read(index: Index, path: str) -> bytes:
        index = tuple(index)
        if index not in cache:
            cache.clear()
            with open(pass_dir(build, index) / PASS_SUMMARY, "rb") as fh:
                cache[index] = pickle.load(fh)
        return cache[index].blobs[path]

    return read


# ------------------------------------------------------------------- stitch


def _fade(r: int, blend: int) -> np.ndarray:
    """phi(d) for d = 0 .. R-1 vertices from an edge: 1 at the edge, 0 from `blend`
    on, smoothstep between (flat at both ends)."""
    t = np.clip(1.0 - np.arange(r, dtype=np.float64) / blend, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _phi(d: np.ndarray, blend: int) -> np.ndarray:
    t = np.clip(1.0 - np.asarray(d, dtype=np.float64) / blend, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def seam_correction(deltas: dict[str, np.ndarray], rows: np.ndarray, cols: np.ndarray, r: int, blend: int) -> np.ndarray:
    """The height correction that is deltas[e] on each edge e and fades to 0 at `blend` vertices
    inside: a Coons patch of the four edge corrections with smoothstep weights.

    Parameters
    ----------
    deltas : dict of str to (R,) float
        Corrections in meters on the edges "W", "E" (south to north) and "S", "N"
        (west to east); they agree at the corners.
    rows, cols : array_like of float
        Tile-grid coordinates 0 .. R - 1 (row 0 = south), shapes that broadcast.
    r : int
        R, vertices a side.
    blend : int
        Vertices over which each edge's correction fades out.

    Returns
    -------
    ndarray of float64
        Corrections in meters, the broadcast shape of rows and cols.
    """
    k = np.arange(r, dtype=np.float64)
    rows, cols = np.asarray(rows, dtype=np.float64), np.asarray(cols, dtype=np.float64)
    pw, pe, ps, pn = _phi(cols, blend), _phi(r - 1 - cols, blend), _phi(rows, blend), _phi(r - 1 - rows, blend)
    c = (pw * np.interp(rows, k, deltas["W"]) + pe * np.interp(rows, k, deltas["E"])
         + ps * np.interp(cols, k, deltas["S"]) + pn * np.interp(cols, k, deltas["N"]))
    c = c - (pw * ps * deltas["W"][0] + pe * ps * deltas["E"][0] + pw * pn * deltas["W"][-1] + pe * pn * deltas["E"][-1])
    return c


def edge_targets(passes: dict[Index, ScenePass], count: Index, r: int, blend: int) -> dict[Index, dict[str, np.ndarray]]:
    """Per tile, the heights its four edges take.

    On an edge two tiles share, the mean of their edges; at a corner, the mean of
    every tile there (j-major), faded into the edges over `blend`; on the world's
    border the tile's own edge (but its corners). Both tiles of an edge get the same
    array.

    Parameters
    ----------
    passes : dict of (i, j) to ScenePass
        Every tile's first pass, with its edges (tile_edges_m, meters).
    count : (int, int)
        Tiles along x and along z.
    r : int
        R, vertices a tile side.
    blend : int
        Vertices over which a corner's value fades into its edges.

    Returns
    -------
    dict of (i, j) to dict of str to (R,) float64
        Heights in meters for "W", "E" (south to north), "S", "N" (west to east).
    """
    n, m = count
    fade = _fade(r, blend)

    def corner(ci: int, cj: int) -> float:
        vals = []
        for j in (cj - 1, cj):
            for i in (ci - 1, ci):
                if 0 <= i < n and 0 <= j < m:
                    e = passes[(i, j)].edges
                    vals.append(float((e["N"] if cj == j + 1 else e["S"])[-1 if ci == i + 1 else 0]))
        return sum(vals) / len(vals)

    def target(sides: list[np.ndarray], c0: float, c1: float) -> np.ndarray:
        mid = sides[0].copy() if len(sides) == 1 else (sides[0] + sides[1]) / 2.0
        t = mid + fade * (c0 - mid[0]) + fade[::-1] * (c1 - mid[-1])
        t[0], t[-1] = c0, c1
        return t

    out: dict[Index, dict[str, np.ndarray]] = {(i, j): {} for j in range(m) for i in range(n)}
    for j in range(m):  # edges running north, at world columns ci
        for ci in range(n + 1):
            sides = ([passes[(ci - 1, j)].edges["E"]] if ci > 0 else []) + ([passes[(ci, j)].edges["W"]] if ci < n else [])
            t = target(sides, corner(ci, j), corner(ci, j + 1))
            if ci > 0:
                out[(ci - 1, j)]["E"] = t
            if ci < n:
                out[(ci, j)]["W"] = t
    for cj in range(m + 1):  # edges running east, at world rows cj
        for i in range(n):
            sides = ([passes[(i, cj - 1)].edges["N"]] if cj > 0 else []) + ([passes[(i, cj)].edges["S"]] if cj < m else [])
            t = target(sides, corner(i, cj), corner(i + 1, cj))
            if cj > 0:
                out[(i, cj - 1)]["N"] = t
            if cj < m:
                out[(i, cj)]["S"] = t
    return out


@dataclass
class SceneTileSource:
    """What every pass-2 task reads (the edges' targets and the world's tables; the
    tiles' own arrays stay in the build folder). `plan`, `layers`, `detail_names`,
    `size_y_m` and `seed` are what tiles.sketch.tile_details reads."""

    plan: TilePlan
    blend: int
    targets: dict[Index, dict[str, np.ndarray]]
    world_classes: list[str]
    class_luts: dict[Index, np.ndarray]  # uint8 (C_scene,): scene class index -> world class index
    layer_of_class: dict[str, int]  # world class name -> world layer index
    layers: list
    detail_names: list[str]
    base_y_m: float
    size_y_m: float
    terrain_opts: TerrainOptions
    seed: int


def stitch(wplan: SceneWorldPlan, passes: dict[Index, ScenePass], compile_opts: CompileOptions,
           read_blob: Callable[[Index, str], bytes]):
    """The world's shared parts from pass 1 (passes: the light summaries; read_blob:
    a blob's bytes by tile and path): (SceneTileSource, bundle.tiles.WorldSpec,
    warnings)."""
    from .. import __version__
    from ..bundle.tiles import WorldSpec

    plan = wplan.plan
    r, (n, m) = plan.tile_resolution, plan.count
    order = plan.indices()
    warnings: list[Problem] = []
    for ix in order:
        warnings += [Problem(**w) for w in passes[ix].warnings]
    targets = edge_targets(passes, plan.count, r, wplan.blend)

    # How far the scenes disagree along their shared edges (before the blend).
    seams = []
    for ix in order:
        for nb, e, o in (((ix[0] + 1, ix[1]), "E", "W"), ((ix[0], ix[1] + 1), "N", "S")):
            if nb in passes:
                d = float(np.abs(passes[ix].edges[e] - passes[nb].edges[o]).max())
                seams.append({"tiles": [list(ix), list(nb)], "max_disagreement_m": round(d, 4)})
                if d > SCENE_SEAM_WARN_M:
                    a, b = Path(passes[ix].folder).name, Path(passes[nb].folder).name
                    warnings.append(Problem("S2S-W161", f"scenes {a} and {b} (tiles {list(ix)} and {list(nb)}) disagree by up "
                                                        f"to {d:.2f} m along their shared edge; blended over "
                                                        f"{wplan.blend} vertices", file=passes[nb].folder,
                                            actual=round(d, 4), expected=f"<= {SCENE_SEAM_WARN_M:g}"))
    # One height range: every tile's, widened by its correction (|Coons| <= 3 max |delta|).
    lo, hi = np.inf, -np.inf
    for ix in order:
        worst = max(float(np.abs(targets[ix][e] - passes[ix].edges[e]).max()) for e in EDGES)
        lo, hi = min(lo, passes[ix].h_min - 3 * worst), max(hi, passes[ix].h_max + 3 * worst)
    margin = max((hi - lo) * compile_opts.terrain.height_margin_frac, HEIGHT_MARGIN_MIN_M)
    base_y, size_y = float(lo - margin), float(hi - lo + 2 * margin)

    # Classes and layers: one layer per texture category, the first scene's (j-major) texture.
    world_classes: list[str] = []
    for ix in order:
        world_classes += [c for c in passes[ix].classes if c not in world_classes]
    luts = {ix: np.array([world_classes.index(c) for c in passes[ix].classes], dtype=np.uint8) for ix in order}
    blobs: dict[str, bytes] = {}
    blob_sha: dict[str, str] = {}

    def _unique_blob(path: str, ix: Index, src_path: str, what: str) -> None:
        sha = passes[ix].blob_sha[src_path]
        if path in blob_sha:
            if blob_sha[path] != sha:
                raise ValueError(f"two scenes give different files for {path} ({what})")
            return
        blob_sha[path] = sha
        blobs[path] = read_blob(ix, src_path)

    layers, categories, chosen = [], [], {}
    for ix in order:
        p = passes[ix]
        for layer in p.layers:
            if layer.category in categories:
                continue
            k = len(categories)
            categories.append(layer.category)
            name = f"{k}_{layer.category}"
            albedo = f"textures/{name}_albedo.png"
            _unique_blob(albedo, ix, layer.albedo, "a layer's albedo")
            normal = None
            if layer.normal:
                normal = f"textures/{name}_normal.png"
                _unique_blob(normal, ix, layer.normal, "a layer's normal map")
            layers.append(replace(layer, name=name, albedo=albedo, normal=normal))
            chosen[name] = (p.report.get("terrain") or {}).get("layers", {}).get(layer.name)
    present = [c for c in world_classes if any(c in passes[ix].present for ix in order)]
    layer_of_class = {c: categories.index(CLASS_TO_CATEGORY[c]) for c in present}

    # Objects, each corrected by its tile's height correction where it stands.
    spec_prefabs, spec_trees, spec_water, protos, assets = [], [], [], {}, {}
    tw, td = plan.tile_size_m
    cx, cz = plan.cell_m
    for ix in order:
        p = passes[ix]
        deltas = {e: targets[ix][e] - p.edges[e] for e in EDGES}
        x0, z0 = plan.x0_m + ix[0] * tw, plan.z0_m + ix[1] * td

        def lift(pos):
            rows = np.clip((pos[2] - z0) / cz, 0, r - 1)
            cols = np.clip((pos[0] - x0) / cx, 0, r - 1)
            return (pos[0], float(pos[1] + seam_correction(deltas, rows, cols, r, wplan.blend)), pos[2])

        rename = {}
        for proto in p.tree_prototypes:
            have = protos.get(proto.id)
            if have is None or have == proto:
                protos[proto.id] = proto
            else:  # the same species id with another asset (user catalogs): kept apart
                new = f"{proto.id}_t{ix[0]}_{ix[1]}"
                rename[proto.id] = new
                protos[new] = replace(proto, id=new)
        for a in p.assets:
            if a.id in assets and assets[a.id] != a:
                raise ValueError(f"two scenes give different assets under the id {a.id}")
            assets[a.id] = a
            _unique_blob(a.path, ix, a.path, "an asset")
        # A scene keeps only what stands in its own cell (closed on the world's border):
        # beyond it, the terrain is its neighbour's, and so are the objects.
        def inside(pos) -> bool:
            east, north = ix[0] == n - 1, ix[1] == m - 1
            return (x0 <= pos[0] and (pos[0] <= x0 + tw if east else pos[0] < x0 + tw)
                    and z0 <= pos[2] and (pos[2] <= z0 + td if north else pos[2] < z0 + td))

        trees = [t for t in p.trees if inside(t.position_m)]
        prefabs = [q for q in p.prefabs if inside(q.position_m)]
        dropped = (len(p.trees) - len(trees), len(p.prefabs) - len(prefabs))
        if any(dropped):
            warnings.append(Problem("S2S-W162", f"scene {Path(p.folder).name} (tile {list(ix)}) places {dropped[0]} tree(s) and "
                                                f"{dropped[1]} prefab(s) outside its tile; left out", file=p.folder,
                                    actual=list(dropped)))
        spec_trees += [replace(t, prototype=rename.get(t.prototype, t.prototype), position_m=lift(t.position_m), tile=None)
                       for t in trees]
        spec_prefabs += [replace(q, id=f"t{ix[0]}_{ix[1]}_{q.id}", position_m=lift(q.position_m), tile=None) for q in prefabs]
        spec_water += [replace(w, id=f"t{ix[0]}_{ix[1]}_{w.id}") for w in p.water]

    # Detail layers: those any scene found, in the rules' order, the first scene's definition.
    defs = {}
    for ix in order:
        for d in passes[ix].details:
            if d.name not in defs:
                defs[d.name] = d
                if d.texture:
                    _unique_blob(d.texture, ix, d.texture, "a detail texture")
    details = [defs[rule.name] for rule in DETAIL_RULES if rule.name in defs]

    seed = compile_opts.seed if compile_opts.seed is not None else int((passes[order[0]].report.get("scene") or {}).get("seed", 0))
    report = {
        "scene": {"source": "scenes", "seed": seed, "prompt": (passes[order[0]].report.get("scene") or {}).get("prompt", "")},
        "scenes": [{"index": list(ix), "folder": Path(passes[ix].folder).name,
                    "camera": (passes[ix].report.get("scene") or {}).get("camera"),
                    "input_sha256": (passes[ix].report.get("scene") or {}).get("input_sha256"),
                    "calibration": passes[ix].report.get("calibration"),
                    "hidden_fraction": (passes[ix].report.get("terrain") or {}).get("hidden_fraction")} for ix in order],
        "terrain": {"heightmap_resolution": r, "alphamap_resolution": plan.alphamap_resolution, "cell_m": round(cx, 6),
                    "world_resolution": list(plan.world_resolution), "tile_margin": plan.margin,
                    "seam_blend_vertices": wplan.blend, "height_range_m": [round(lo, 4), round(hi, 4)], "layers": chosen},
        "seams": seams,
        "warnings": [w.as_dict() for w in warnings],
        "counts": {"prefabs": len(spec_prefabs), "trees": len(spec_trees), "detail_layers": len(details),
                   "water_bodies": len(spec_water), "terrain_layers": len(layers), "assets": len(assets),
                   "warnings": len(warnings)},
    }
    spec = WorldSpec(
        position_m=(plan.x0_m, base_y, plan.z0_m), size_m=(plan.size_x_m, size_y, plan.size_z_m), tile_count=plan.count,
        heightmap_resolution=r, alphamap_resolution=plan.alphamap_resolution, layers=layers,
        generator_version=__version__, detail_resolution=plan.detail_resolution if details else 0, details=details,
        tree_prototypes=[protos[k] for k in sorted(protos)], trees=spec_trees, prefabs=spec_prefabs, water=spec_water,
        assets=[assets[k] for k in sorted(assets)], blobs=dict(sorted(blobs.items())), report=report)
    source = SceneTileSource(plan, wplan.blend, targets, world_classes, luts, layer_of_class, layers,
                             [d.name for d in details], base_y, size_y, compile_opts.terrain, int(seed))
    return source, spec, warnings


# ------------------------------------------------------------------- pass 2


def _window_classes(src: SceneTileSource, build: Path, index: Index) -> np.ndarray:
    """uint8 (W, W), W = R + 2 margin, world class indices: the classes at the
    window's world vertices, each from the tile that owns it (a shared vertex: the
    tile east or north of it), clamped beyond the world's edge."""
    plan = src.plan
    r, mg = plan.tile_resolution, plan.margin
    n, m = plan.count
    c0, r0 = plan.origin(index)
    cols, rows = plan.world_resolution
    w = r + 2 * mg
    wc = np.clip(np.arange(c0 - mg, c0 - mg + w), 0, cols - 1)
    wr = np.clip(np.arange(r0 - mg, r0 - mg + w), 0, rows - 1)
    ti, tj = np.minimum(wc // (r - 1), n - 1), np.minimum(wr // (r - 1), m - 1)
    lc, lr = wc - ti * (r - 1), wr - tj * (r - 1)
    out = np.empty((w, w), dtype=np.uint8)
    for j in np.unique(tj):
        for i in np.unique(ti):
            owner = (int(i), int(j))
            cls = src.class_luts[owner][np.load(pass_dir(build, owner) / "classes.npy")]
            sel_r, sel_c = tj == j, ti == i
            out[np.ix_(sel_r, sel_c)] = cls[np.ix_(lr[sel_r], lc[sel_c])]
    return out


def scene_tile_task(src: SceneTileSource, spec, build_dir: str, index: Index):
    """One Dask task: tile `index` of a world of scenes from its pass-1 result,
    stitched to its neighbours, written by bundle.tiles.write_tile."""
    from ..bundle.codecs import quantize_heights
    from ..bundle.tiles import TileData, write_tile
    from .schedule import release_memory
    from .sketch import tile_details, window_splat

    t0 = time.perf_counter()
    build = Path(build_dir)
    index = (int(index[0]), int(index[1]))
    r = src.plan.tile_resolution
    h = np.load(pass_dir(build, index) / "heights.npy")
    own = tile_edges_m(h)
    tg = src.targets[index]
    deltas = {e: tg[e] - own[e] for e in EDGES}
    k = np.arange(r, dtype=np.float64)
    h = h + seam_correction(deltas, k[:, None], k[None, :], r, src.blend)
    h[:, 0], h[:, -1], h[0, :], h[-1, :] = tg["W"], tg["E"], tg["S"], tg["N"]
    heights = quantize_heights(h, src.base_y_m, src.size_y_m)
    del h
    classes = _window_classes(src, build, index)
    splat = window_splat(classes, src.world_classes, src.layer_of_class, src.plan, src.terrain_opts)
    del classes
    details, warnings = tile_details(src, index, splat)
    record = write_tile(build, spec, TileData(index, heights, splat, details))
    del heights, splat, details
    release_memory()
    return index, record, [w.as_dict() for w in warnings], time.perf_counter() - t0


# ------------------------------------------------------------------- the build


def build_scene_world(root: Path, target: Path, compile_opts: CompileOptions, *, tile_resolution: int | None = None,
                      workers: int | None = None, scheduler: str | None = None, resume: bool = False,
                      progress: Callable[[str], None] | None = None, cluster=None):
    """Compile the folder of scene folders `root` into the world at `target`:
    plan, pass 1 (one task per scene), stitch, pass 2 (one task per tile), publish
    (bundle.tiles.write_world: manifest last, swapped in). With `resume`, the kept
    pass-1 results and complete tiles of an interrupted build of the same inputs
    are reused. Returns (schedule.TileRun of pass 2, warnings, {stage: seconds})."""
    from ..bundle.tiles import open_build
    from .schedule import INPUTS_MARK, TileRun, build_world, connect, inputs_digest, run_tiles

    say = progress or (lambda line: None)
    t0 = time.perf_counter()
    timings: dict[str, float] = {}
    wplan = plan_scene_world(root, compile_opts, tile_resolution)
    plan = wplan.plan
    r = plan.tile_resolution
    say(f"world of {len(wplan.cells)} scene(s): {plan.count[0]}x{plan.count[1]} tiles of {r}^2 "
        f"({plan.tile_size_m[0]:g} m each, from x {plan.x0_m:g}, z {plan.z0_m:g}), seams blended over {wplan.blend} vertices")
    target = Path(target)
    build = open_build(target, resume=resume)
    mark = build / SCENES_MARK
    if resume and (not mark.is_file() or mark.read_text().strip() != wplan.digest):
        say("the interrupted build was of other scenes or options: nothing of it is reused")
        build = open_build(target, resume=False)
    mark.write_text(wplan.digest + "\n")
    timings["plan"] = time.perf_counter() - t0

    passes: dict[Index, ScenePass] = {}
    if resume:
        for cell in wplan.cells:
            got = load_pass(build, cell.index, r)
            if got is not None:
                passes[cell.index] = got
    todo = [c for c in wplan.cells if c.index not in passes]
    own = cluster is None
    c = None
    try:
        t1 = time.perf_counter()
        c = connect(workers, scheduler) if own else cluster
        timings["cluster"] = time.perf_counter() - t1
        run1 = TileRun()
        if todo:
            say(f"pass 1: {len(todo)} scene(s) to compile" + (f", {len(passes)} kept from the interrupted build" if passes else "")
                + f" on {c.n_workers()} worker(s) at {c.address}")
            jobs = {}
            for cell in todo:
                opts = replace(compile_opts, terrain=replace(compile_opts.terrain, heightmap_resolution=r,
                                                             alphamap_resolution=plan.alphamap_resolution,
                                                             extent_m=wplan.extent_m(cell.index)))
                jobs[cell.index] = ScenePassJob(cell.index, cell.folder, opts)
            t1 = time.perf_counter()
            got, run1 = run_tiles(c, build, None, [cell.index for cell in todo], scene_pass_task, None, say,
                                  per_tile=jobs, label="scene")
            passes.update(got)
            timings["pass1"] = time.perf_counter() - t1
        t1 = time.perf_counter()
        source, spec, warnings = stitch(wplan, passes, compile_opts, pass_blob_reader(build))
        timings["stitch"] = time.perf_counter() - t1
        digest = inputs_digest(spec, source)
        marked = build / INPUTS_MARK
        if marked.is_file() and marked.read_text().strip() != digest:
            shutil.rmtree(build / "tiles", ignore_errors=True)  # tiles of another stitch: not reused
        marked.write_text(digest + "\n")
        run = build_world(target, spec, scene_tile_task, source, resume=True, progress=say, cluster=c)
    finally:
        if own and c is not None:
            c.close()
    run.tile_s.update({f"scene_{k}": v for k, v in run1.tile_s.items()})
    warnings = list(warnings) + list(run.warnings)
    timings["total"] = time.perf_counter() - t0
    return run, warnings, timings
