"""Bundle model -> OpenUSD stage (`sketch2scene export-usd`).

Reads the bundle model only. The bundle's Unity frame goes through `frame` (the one
conversion: x_rh = -x_unity, quaternion (x, -y, -z, w), winding reversed); USD is
right-handed, Y up by default, meters. Layout:

/World (Xform, kind assembly; rotated +90 degrees about X for --up-axis z)
  Terrain (kind component): tiles Mesh tile_R_C, material with the baked splat
    albedo, plus per-layer tile and mask textures as attributes (see docs/usd.md)
    A tiled world (bundle/tiles.World): Terrain (kind group) holds one Xform per
    world tile, Tile_I_J (kind component), with its meshes tile_I_J_R_C, its baked
    albedo and its layer masks; normals at tile edges use the neighbour's heights,
    so they equal those of the world as one terrain.
  Water/<id>: meshes at the water level, water material
  Prototypes (class): one prim per .glb asset, meshes and materials
  Prefabs/<id>: instanceable internal references to a prototype
  Trees/cell_I_J: UsdGeomPointInstancer per spatial cell
"""
from __future__ import annotations

import io
import math
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
from PIL import Image

from ..assets.gltf_read import read_glb
from ..bundle.codecs import png_bytes
from ..bundle.model import Bundle
from ..bundle.tiles import World
from ..bundle.writer import companion_refusal, staged_output
from ..defaults import BAKE_MIN_PX, BAKED_TERRAIN_ROUGHNESS, USD_WATER_DIFFUSE, WATER_OPACITY, WATER_ROUGHNESS, UsdOptions
from ..errors import fail
from ..frame import unity_to_rh_faces, unity_to_rh_points, unity_to_rh_quat
from ..geometry.heightgrid import grid_quads, heightfield_normals
from ..geometry.polygon import triangulate
from ..geometry.srgb import linear_to_srgb


def _vec3f(a):
    from pxr import Vt

    return Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(a, dtype=np.float32))


def _material(stage, path: str, color=(0.5, 0.5, 0.5), roughness=0.8, metallic=0.0, opacity=1.0,
              texture: str | None = None, normal: str | None = None, normal_scale: float = 1.0, repeat: bool = False):
    """A UsdPreviewSurface material, optionally with albedo and normal textures read
    through primvars:st."""
    from pxr import Sdf, UsdGeom, UsdShade

    looks = path.rsplit("/", 1)[0]
    if not stage.GetPrimAtPath(looks).IsValid():
        UsdGeom.Scope.Define(stage, looks)  # a typed group: importers drop typeless prims
    mat = UsdShade.Material.Define(stage, path)
    surf = UsdShade.Shader.Define(stage, f"{path}/PreviewSurface")
    surf.CreateIdAttr("UsdPreviewSurface")
    surf.CreateInput("roughness", Sdf.ValueTypeNames.Float).Set(float(roughness))
    surf.CreateInput("metallic", Sdf.ValueTypeNames.Float).Set(float(metallic))
    if opacity < 1.0:
        surf.CreateInput("opacity", Sdf.ValueTypeNames.Float).Set(float(opacity))
    mat.CreateSurfaceOutput().ConnectToSource(surf.ConnectableAPI(), "surface")
    if texture is None and normal is None:
        surf.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(tuple(float(c) for c in color))
        return mat
    reader = UsdShade.Shader.Define(stage, f"{path}/StReader")
    reader.CreateIdAttr("UsdPrimvarReader_float2")
    reader.CreateInput("varname", Sdf.ValueTypeNames.String).Set("st")
    wrap = "repeat" if repeat else "clamp"

    def uv_texture(name: str, file: str, color_space: str):
        tex = UsdShade.Shader.Define(stage, f"{path}/{name}")
        tex.CreateIdAttr("UsdUVTexture")
        tex.CreateInput("file", Sdf.ValueTypeNames.Asset).Set(file)
        tex.CreateInput("st", Sdf.ValueTypeNames.Float2).ConnectToSource(reader.ConnectableAPI(), "result")
        tex.CreateInput("wrapS", Sdf.ValueTypeNames.Token).Set(wrap)
        tex.CreateInput("wrapT", Sdf.ValueTypeNames.Token).Set(wrap)
        tex.CreateInput("sourceColorSpace", Sdf.ValueTypeNames.Token).Set(color_space)
        return tex

    if texture is not None:
        tex = uv_texture("AlbedoTexture", texture, "sRGB")
        surf.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).ConnectToSource(tex.ConnectableAPI(), "rgb")
        tex.CreateOutput("rgb", Sdf.ValueTypeNames.Float3)
    else:
        surf.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(tuple(float(c) for c in color))
    if normal is not None:
        ntex = uv_texture("NormalTexture", normal, "raw")
        ntex.CreateInput("scale", Sdf.ValueTypeNames.Float4).Set((2.0 * normal_scale, 2.0 * normal_scale, 2.0, 1.0))
        ntex.CreateInput("bias", Sdf.ValueTypeNames.Float4).Set((-normal_scale, -normal_scale, -1.0, 0.0))
        ntex.CreateOutput("rgb", Sdf.ValueTypeNames.Float3)
        surf.CreateInput("normal", Sdf.ValueTypeNames.Normal3f).ConnectToSource(ntex.ConnectableAPI(), "rgb")
    return mat


def _bind(prim, mat) -> None:
    from pxr import UsdShade

    UsdShade.MaterialBindingAPI.Apply(prim).Bind(mat)


def _face_arrays(faces_rh: np.ndarray) -> tuple:
    """(faceVertexCounts, faceVertexIndices) Vt arrays of faces (F, K): built once for
    meshes that share a topology (the terrain's tiles)."""
    from pxr import Vt

    return (Vt.IntArray.FromNumpy(np.full(len(faces_rh), faces_rh.shape[1], np.int32)),
            Vt.IntArray.FromNumpy(np.ascontiguousarray(faces_rh.reshape(-1), dtype=np.int32)))


def _mesh(stage, path: str, points_rh: np.ndarray, faces_rh: np.ndarray | tuple, normals_rh: np.ndarray | None = None,
          st: np.ndarray | None = None):
    """faces_rh: (F, K) vertex indices, or their _face_arrays."""
    from pxr import Sdf, UsdGeom, Vt

    mesh = UsdGeom.Mesh.Define(stage, path)
    mesh.CreatePointsAttr(_vec3f(points_rh))
    counts, indices = faces_rh if isinstance(faces_rh, tuple) else _face_arrays(faces_rh)
    mesh.CreateFaceVertexCountsAttr(counts)
    mesh.CreateFaceVertexIndicesAttr(indices)
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    mesh.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
    # The extent from a (3, N) copy: numpy reduces the rows of an (N, 3) array far slower.
    by_axis = np.ascontiguousarray(np.reshape(points_rh, (-1, 3)).T)
    mesh.CreateExtentAttr(_vec3f(np.stack([by_axis.min(axis=1), by_axis.max(axis=1)])))
    if normals_rh is not None:
        mesh.CreateNormalsAttr(_vec3f(normals_rh))
        mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
    if st is not None:
        pv = UsdGeom.PrimvarsAPI(mesh).CreatePrimvar("st", Sdf.ValueTypeNames.TexCoord2fArray, UsdGeom.Tokens.vertex)
        pv.Set(Vt.Vec2fArray.FromNumpy(np.ascontiguousarray(st, dtype=np.float32)))
    return mesh


def bake_albedo(bundle: Bundle, size_px: int) -> np.ndarray:
    """The splat-blended terrain albedo: each layer's tile sampled with repeat at its tile size and
    offset, weighted by the splat (nearest alphamap texel).

    Parameters
    ----------
    bundle : Bundle
        Its terrain's splat and layers, and the layers' albedo PNGs in bundle.blobs.
    size_px : int
        The texture's side S, pixels, spanning the terrain's x and z sizes.

    Returns
    -------
    (S, S, 3) uint8
        sRGB, top row = north, column 0 = west.
    """
    t = bundle.terrain
    a = t.alphamap_resolution
    c = (np.arange(size_px) + 0.5) / size_px
    xs = c * t.size_m[0]
    zs = c * t.size_m[2]
    # Splat weights at the bake texels (nearest alphamap texel), row 0 = south.
    ia = np.minimum((c * a).astype(int), a - 1)
    w = t.splat[ia][:, ia].astype(np.float32) / 255.0
    out = np.zeros((size_px, size_px, 3), np.float32)
    for k, layer in enumerate(t.layers):
        tile = np.asarray(Image.open(io.BytesIO(bundle.blobs[layer.albedo])).convert("RGB"), dtype=np.float32)
        th, tw = tile.shape[:2]
        sx, sz = layer.tile_size_m
        ox, oz = layer.tile_offset_m
        cols = (((xs + ox) / sx) % 1.0 * tw).astype(int) % tw
        rows = ((1.0 - ((zs + oz) / sz) % 1.0) * th).astype(int) % th  # image rows run north to south
        out += w[:, :, k : k + 1] * tile[rows][:, cols]
    return np.clip(np.rint(out[::-1]), 0, 255).astype(np.uint8)


def _terrain_part(stage, path: str, prefix: str, bundle: Bundle, opts: UsdOptions, write_texture, counts: dict,
                  margins: dict[str, np.ndarray] | None = None) -> None:
    """One terrain (a bundle's, or one world tile's) under the Xform `path`: its baked
    albedo material, its layer masks (attribute sketch2scene:layers:mask) and its
    meshes {prefix}R_C of at most tile_quads quads. `margins`: the neighbours' height
    samples (meters, one LOD step beyond each shared edge: "west"/"east" columns and
    "south"/"north" rows, south to north / west to east) that the edge normals use."""
    from pxr import Sdf

    t = bundle.terrain
    tag = prefix.rstrip("_")
    name = f"terrain_albedo_{tag}.png" if tag else "terrain_albedo.png"
    bake_px = int(min(opts.max_bake_px, max(BAKE_MIN_PX, math.ceil(max(t.size_m[0], t.size_m[2]) / opts.texel_m))))
    albedo_path = write_texture(name, png_bytes(bake_albedo(bundle, bake_px), "RGB"))
    terrain_mat = _material(stage, f"{path}/Looks/TerrainBaked", texture=albedo_path, roughness=BAKED_TERRAIN_ROUGHNESS)
    # Pillow encodes without holding the GIL: the layers' masks (A x A each) in parallel.
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        mask_pngs = list(pool.map(lambda k: png_bytes(t.splat[::-1, :, k], "L"), range(len(t.layers))))
    masks = [write_texture(f"layer{k}_{layer.category}_mask{'_' + tag if tag else ''}.png", mask_pngs[k]) for k, layer in enumerate(t.layers)]
    stage.GetPrimAtPath(path).CreateAttribute("sketch2scene:layers:mask", Sdf.ValueTypeNames.AssetArray).Set(masks)

    idx, xs, zs, grid, south, west = terrain_samples(t, opts.terrain_lod, margins)
    n = len(idx)
    x0, _, z0 = t.position_m
    # The arrays USD stores (float32), built per tile from whole-grid rows and
    # columns: the same values as float64 arithmetic rounded once.
    st_x, st_z = (xs - x0) / t.size_m[0], (zs - z0) / t.size_m[2]
    quads_of: dict[tuple[int, int], tuple] = {}  # tile shape -> its faces (tiles repeat one shape)
    q = opts.tile_quads
    for ti, r0 in enumerate(range(0, n - 1, q)):
        for tj, c0 in enumerate(range(0, n - 1, q)):
            rows, cols = slice(r0, min(r0 + q, n - 1) + 1), slice(c0, min(c0 + q, n - 1) + 1)
            shape = (rows.stop - rows.start, cols.stop - cols.start)
            g0, g1 = r0 + south, c0 + west  # the chunk's first sample in `grid`
            pts = np.empty((*shape, 3), np.float32)
            pts[..., 0], pts[..., 1], pts[..., 2] = xs[None, cols], grid[g0: g0 + shape[0], g1: g1 + shape[1]], zs[rows, None]
            st = np.empty((*shape, 2), np.float32)
            st[..., 0], st[..., 1] = st_x[None, cols], st_z[rows, None]
            if shape not in quads_of:
                quads_of[shape] = _face_arrays(unity_to_rh_faces(grid_quads(*shape)))
            # Normals of the chunk and a one-sample margin where the grid goes on, so
            # that they equal the whole grid's (central differences at chunk edges).
            mr, mc = slice(max(g0 - 1, 0), g0 + shape[0] + 1), slice(max(g1 - 1, 0), g1 + shape[1] + 1)
            normals = heightfield_normals(grid[mr, mc], xs[1] - xs[0], zs[1] - zs[0], np.float32)
            normals = normals[g0 - mr.start: g0 - mr.start + shape[0], g1 - mc.start: g1 - mc.start + shape[1]]
            mesh = _mesh(stage, f"{path}/tile_{prefix}{ti}_{tj}", unity_to_rh_points(pts.reshape(-1, 3), np.float32),
                         quads_of[shape], unity_to_rh_points(normals.reshape(-1, 3), np.float32), st.reshape(-1, 2))
            _bind(mesh.GetPrim(), terrain_mat)
            counts["terrain_tiles"] += 1


def terrain_samples(t, lod: int, margins: dict[str, np.ndarray] | None = None):
    """The terrain's heights at every 2^lod-th sample (and its last), with the neighbours' samples
    around them where the ground goes on (see _terrain_part).

    Parameters
    ----------
    t : Terrain
    lod : int
        Keep every 2^lod-th heightmap sample along each axis (at most R - 1 apart).
    margins : dict of str to (n,) float, optional
        tile_margins' neighbour samples, meters: "west"/"east" columns and
        "south"/"north" rows, ordered south to north / west to east.

    Returns
    -------
    idx : (n,) int64
        The heightmap indices kept (rows and columns alike).
    xs, zs : (n,) float64
        Their world x and z, meters, Unity frame.
    grid : (n + south + north, n + west + east) float64
        Heights in meters, row 0 = south; the terrain's own n x n samples at
        grid[south:, west:], a margin row or column where margins has that side.
    south, west : int
        1 where the grid has a south row (a west column) of margin, else 0.
    """
    r = t.heightmap_resolution
    step = min(2 ** lod, r - 1)
    idx = np.arange(0, r, step)
    if idx[-1] != r - 1:
        idx = np.append(idx, r - 1)
    n = len(idx)
    margins = margins or {}
    south, west = int("south" in margins), int("west" in margins)
    grid = np.zeros((n + south + int("north" in margins), n + west + int("east" in margins)))
    grid[south: south + n, west: west + n] = t.heights_m()[np.ix_(idx, idx)]
    for side, (rows, cols) in {"west": (slice(south, south + n), 0), "east": (slice(south, south + n), -1),
                               "south": (0, slice(west, west + n)), "north": (-1, slice(west, west + n))}.items():
        if side in margins:
            grid[rows, cols] = margins[side]
    x0, _, z0 = t.position_m
    xs = x0 + idx / (r - 1) * t.size_m[0]
    zs = z0 + idx / (r - 1) * t.size_m[2]
    return idx, xs, zs, grid, south, west


def tile_bundle(world: World, i: int, j: int) -> Bundle:
    """World tile (i, j) as a one-terrain model for the terrain writer: its position and
    extent, the world's height range, and the layers' texture offsets moved by the
    tile's origin so that the baked textures run on across tile edges."""
    import dataclasses

    from ..bundle.model import Terrain

    spec = world.spec
    tw, td = spec.tile_size_m
    layers = [dataclasses.replace(layer, tile_offset_m=(layer.tile_offset_m[0] + i * tw, layer.tile_offset_m[1] + j * td))
              for layer in spec.layers]
    terrain = Terrain(spec.tile_position_m((i, j)), (tw, spec.size_m[1], td), world.heights(i, j), world.splat(i, j), layers)
    return Bundle(terrain=terrain, generator_version=spec.generator_version, blobs=spec.blobs)


def tile_margins(world: World, i: int, j: int, lod: int) -> dict[str, np.ndarray]:
    """The neighbours' height samples one LOD step beyond each shared edge of a world tile (see
    _terrain_part); one neighbour is read at a time.

    Parameters
    ----------
    world : bundle.tiles.World
    i, j : int
        The tile's column (along x) and row (along z).
    lod : int
        The samples are 2^lod heightmap samples apart (at most R - 1).

    Returns
    -------
    dict of str to (n,) float64
        Heights in meters per side that has a neighbour: "west" and "east" (south to
        north), "south" and "north" (west to east).
    """
    n, m = world.tile_count
    r = world.spec.heightmap_resolution
    step = min(2 ** lod, r - 1)
    idx = np.arange(0, r, step)
    out = {}
    if i > 0:
        out["west"] = world.heights_m(i - 1, j)[idx, r - 1 - step]
    if i + 1 < n:
        out["east"] = world.heights_m(i + 1, j)[idx, step]
    if j > 0:
        out["south"] = world.heights_m(i, j - 1)[r - 1 - step, idx]
    if j + 1 < m:
        out["north"] = world.heights_m(i, j + 1)[step, idx]
    return out


def export_usd(bundle: Bundle | World, out_path: Path, options: UsdOptions | None = None) -> dict:
    """Write a bundle, or a tiled world as one stage with a prim per tile, as an
    OpenUSD stage, atomically (nothing is replaced unless the new export is complete
    and passes usd-core's validators).

    Parameters
    ----------
    bundle : Bundle or bundle.tiles.World
        The bundle model (Unity frame); converted through `frame`.
    out_path : path
        .usda or .usdc (beside it a <stem>_textures/ folder), or .usdz (one package).
    options : UsdOptions, optional
        defaults.UsdOptions() when None.

    Returns
    -------
    dict
        Counts for reports: terrain_tiles, prototypes, prefabs, trees, water (and
        world_tiles for a world).
    """
    opts = options or UsdOptions()
    out_path = Path(out_path).absolute()
    suffix = out_path.suffix.lower()
    if suffix not in (".usda", ".usdc", ".usdz"):
        raise fail("S2S-E901", "output must end in .usda, .usdc or .usdz", file=str(out_path), actual=suffix)
    if suffix != ".usdz":  # the texture folder beside the stage, checked before the long build
        why = companion_refusal(out_path.parent / f"{out_path.stem}_textures")
        if why:
            raise fail("S2S-E140", why, file=str(out_path.parent / f"{out_path.stem}_textures"))
    with staged_output(out_path, replace_file=True) as publish:
        tex_dir_name = f"{out_path.stem}_textures"
        tex_dir = publish.folder / tex_dir_name
        tex_dir.mkdir()
        stage_path = publish.folder / f"{out_path.stem}{'.usdc' if suffix == '.usdz' else suffix}"
        stage = _new_stage(stage_path, opts.up_axis)
        counts = {"terrain_tiles": 0, "prototypes": 0, "prefabs": 0, "trees": 0, "water": 0}

        def write_texture(name: str, data: bytes) -> str:
            (tex_dir / name).write_bytes(data)
            return f"./{tex_dir_name}/{name}"

        shared, origin_xz = _write_terrain(stage, bundle, opts, write_texture, counts)
        _write_water(stage, shared, counts)
        proto_path = _write_prototypes(stage, shared, write_texture, counts)
        _write_prefabs(stage, shared, proto_path, counts)
        _write_trees(stage, shared, origin_xz, opts, proto_path, counts)
        _save(stage)
        del stage
        _stage_for_publishing(publish, out_path, stage_path, tex_dir)
    return counts


def _new_stage(stage_path: Path, up_axis: str):
    """An empty stage in meters with /World (kind assembly) as its default prim;
    up_axis "z" rotates /World +90 degrees about X (the scene rotated, not relabelled)."""
    from pxr import Kind, Usd, UsdGeom

    stage = Usd.Stage.CreateNew(str(stage_path))
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z if up_axis == "z" else UsdGeom.Tokens.y)
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    Usd.ModelAPI(world.GetPrim()).SetKind(Kind.Tokens.assembly)
    if up_axis == "z":
        world.AddRotateXOp().Set(90.0)  # +Y becomes +Z
    return stage


def _save(stage) -> None:
    """Save the root layer; every prim must be typed (Blender's importer drops a
    typeless prim with its transform)."""
    untyped = [str(p.GetPath()) for p in stage.TraverseAll() if not p.GetTypeName()]
    if untyped:
        raise AssertionError(f"untyped USD prims: {untyped[:5]}")  # a bug here, not bad input
    stage.GetRootLayer().Save()


def _stage_for_publishing(publish, out_path: Path, stage_path: Path, tex_dir: Path) -> None:
    """What replaces out_path once usd-core's validators pass: the .usdz package, or
    the stage and its texture folder (an old export's folder is replaced only after
    the new one is complete)."""
    from pxr import Sdf, UsdUtils

    if out_path.suffix.lower() == ".usdz":
        package = publish.folder / out_path.name
        if not UsdUtils.CreateNewUsdzPackage(Sdf.AssetPath(str(stage_path)), str(package)):
            raise fail("S2S-E903", "usdz packaging failed", file=str(out_path))
        publish.publish = package
    else:
        publish.also_publish(tex_dir, out_path.parent / tex_dir.name)
        publish.publish = stage_path
    publish.check = _usd_problems


def _write_terrain(stage, bundle: Bundle | World, opts: UsdOptions, write_texture, counts: dict):
    """/World/Terrain: the layers' tile and normal textures with their names,
    categories and tile sizes as attributes, then the terrain (_terrain_part) or one
    Tile_I_J per world tile. Returns what the other writers read (the bundle, or the
    world's spec) and the terrain's origin (x0, z0) in meters."""
    from pxr import Gf, Kind, Sdf, Usd, UsdGeom

    world_tiles = isinstance(bundle, World)
    shared = bundle.spec if world_tiles else bundle
    layers = shared.layers if world_tiles else bundle.terrain.layers
    terrain = UsdGeom.Xform.Define(stage, "/World/Terrain")
    Usd.ModelAPI(terrain.GetPrim()).SetKind(Kind.Tokens.group if world_tiles else Kind.Tokens.component)
    layer_tiles, tile_sizes = [], []
    for k, layer in enumerate(layers):
        layer_tiles.append(write_texture(f"layer{k}_{layer.category}_albedo.png", shared.blobs[layer.albedo]))
        tile_sizes.append(Gf.Vec2f(*layer.tile_size_m))
        _material(stage, f"/World/Terrain/Looks/Layer{k}", texture=layer_tiles[-1], repeat=True,
                  normal=write_texture(f"layer{k}_{layer.category}_normal.png", shared.blobs[layer.normal]) if layer.normal else None,
                  normal_scale=layer.normal_scale, roughness=1.0 - layer.smoothness, metallic=layer.metallic)
    prim = terrain.GetPrim()
    prim.CreateAttribute("sketch2scene:layers:names", Sdf.ValueTypeNames.StringArray).Set([l.name for l in layers])
    prim.CreateAttribute("sketch2scene:layers:categories", Sdf.ValueTypeNames.StringArray).Set([l.category for l in layers])
    prim.CreateAttribute("sketch2scene:layers:albedo", Sdf.ValueTypeNames.AssetArray).Set(layer_tiles)
    prim.CreateAttribute("sketch2scene:layers:tileSize", Sdf.ValueTypeNames.Float2Array).Set(tile_sizes)
    if not world_tiles:
        t = bundle.terrain
        _terrain_part(stage, "/World/Terrain", "", bundle, opts, write_texture, counts)
        x0, _, z0 = t.position_m
    else:
        spec = bundle.spec
        x0, _, z0 = spec.position_m
        prim.CreateAttribute("sketch2scene:tiles:count", Sdf.ValueTypeNames.Int2).Set(Gf.Vec2i(*spec.tile_count))
        for i, j in bundle.indices():
            path = f"/World/Terrain/Tile_{i}_{j}"
            tile_xf = UsdGeom.Xform.Define(stage, path)
            Usd.ModelAPI(tile_xf.GetPrim()).SetKind(Kind.Tokens.component)
            tile_xf.GetPrim().CreateAttribute("sketch2scene:tile:index", Sdf.ValueTypeNames.Int2).Set(Gf.Vec2i(i, j))
            _terrain_part(stage, path, f"{i}_{j}_", tile_bundle(bundle, i, j), opts, write_texture, counts,
                          margins=tile_margins(bundle, i, j, opts.terrain_lod))
            counts["world_tiles"] = counts.get("world_tiles", 0) + 1
    return shared, (x0, z0)


def _write_water(stage, shared, counts: dict) -> None:
    """/World/Water/<id>: each water body's outline triangulated at its level, facing up."""
    from pxr import UsdGeom

    # Every group is typed (Xform or Scope): Blender's importer drops a typeless prim
    # with its transform, which left the water unrotated (a vertical sheet).
    UsdGeom.Xform.Define(stage, "/World/Water")
    water_mat = _material(stage, "/World/Water/Looks/Water", color=USD_WATER_DIFFUSE, roughness=WATER_ROUGHNESS,
                          opacity=WATER_OPACITY)
    for wb in shared.water:
        outline = np.asarray(wb.outline_m, float)
        tris = triangulate(outline)
        if len(tris) == 0:
            continue
        pts = np.column_stack([outline[:, 0], np.full(len(outline), wb.level_m), outline[:, 1]])
        up = np.tile([0.0, 1.0, 0.0], (len(pts), 1))
        m = _mesh(stage, f"/World/Water/{wb.id}", unity_to_rh_points(pts), unity_to_rh_faces(tris), unity_to_rh_points(up))
        _bind(m.GetPrim(), water_mat)
        counts["water"] += 1


def _write_prototypes(stage, shared, write_texture, counts: dict) -> dict[str, str]:
    """/World/Prototypes (a class): one prim per .glb asset with its meshes,
    materials and images; returns {asset id: prim path}."""
    from pxr import Kind, Usd, UsdGeom

    stage.CreateClassPrim("/World/Prototypes").SetTypeName("Scope")  # not rendered itself; referenced by instances
    proto_path = {}
    for asset in shared.assets:
        ppath = f"/World/Prototypes/{_ident(asset.id)}"
        xf = UsdGeom.Xform.Define(stage, ppath)
        Usd.ModelAPI(xf.GetPrim()).SetKind(Kind.Tokens.component)
        parsed = read_glb(shared.blobs[asset.path], asset.path)
        image_files = {}
        for k, img in enumerate(parsed.images):
            ext = ".jpg" if "jpeg" in img.mime_type else ".png"
            image_files[k] = write_texture(f"{_ident(asset.id)}_{k}{ext}", img.data)
        for k, p in enumerate(parsed.primitives):
            # glTF and USD are both right-handed Y-up: points go over unchanged.
            st = None if p.uvs is None else np.column_stack([p.uvs[:, 0], 1.0 - p.uvs[:, 1]])
            mesh = _mesh(stage, f"{ppath}/{_ident(p.name)}_{k}", p.points, p.indices, p.normals, st)
            color = tuple(linear_to_srgb(c) for c in p.base_color[:3])
            mat = _material(stage, f"{ppath}/Looks/m{k}", color=color, roughness=p.roughness, metallic=p.metallic,
                            texture=image_files.get(p.base_color_image) if st is not None else None)
            _bind(mesh.GetPrim(), mat)
        proto_path[asset.id] = ppath
        counts["prototypes"] += 1
    return proto_path


def _write_prefabs(stage, shared, proto_path: dict[str, str], counts: dict) -> None:
    """/World/Prefabs/<id>: instanceable references to their asset's prototype,
    translated, oriented and scaled."""
    from pxr import Gf, Sdf, UsdGeom

    UsdGeom.Scope.Define(stage, "/World/Prefabs")
    for p in shared.prefabs:
        path = f"/World/Prefabs/{_ident(p.id)}"
        xf = UsdGeom.Xform.Define(stage, path)
        prim = xf.GetPrim()
        prim.GetReferences().AddInternalReference(Sdf.Path(proto_path[p.asset]))
        prim.SetInstanceable(True)
        pos = unity_to_rh_points(np.array(p.position_m))
        qx, qy, qz, qw = unity_to_rh_quat(np.array(p.rotation_xyzw))
        xf.AddTranslateOp().Set(Gf.Vec3d(*map(float, pos)))
        xf.AddOrientOp().Set(Gf.Quatf(float(qw), float(qx), float(qy), float(qz)))
        xf.AddScaleOp().Set(Gf.Vec3f(*map(float, p.scale)))
        counts["prefabs"] += 1


def _write_trees(stage, shared, origin_xz: tuple[float, float], opts: UsdOptions, proto_path: dict[str, str],
                 counts: dict) -> None:
    """/World/Trees/cell_I_J: a PointInstancer per opts.tree_cell_m square cell,
    cells counted from the terrain's origin."""
    from pxr import Gf, Sdf, UsdGeom, Vt

    if not shared.trees:
        return
    x0, z0 = origin_xz
    UsdGeom.Scope.Define(stage, "/World/Trees")
    proto_ids = [tp.id for tp in shared.tree_prototypes]
    asset_of = {tp.id: tp.asset for tp in shared.tree_prototypes}
    cells: dict[tuple[int, int], list] = {}
    for tr in shared.trees:
        key = (int((tr.position_m[0] - x0) // opts.tree_cell_m), int((tr.position_m[2] - z0) // opts.tree_cell_m))
        cells.setdefault(key, []).append(tr)
    for (ci, cj), trees in sorted(cells.items()):
        ipath = f"/World/Trees/cell_{ci}_{cj}"
        inst = UsdGeom.PointInstancer.Define(stage, ipath)
        targets = []
        UsdGeom.Scope.Define(stage, f"{ipath}/Prototypes")
        for k, pid in enumerate(proto_ids):
            ref = UsdGeom.Xform.Define(stage, f"{ipath}/Prototypes/{_ident(pid)}").GetPrim()
            ref.GetReferences().AddInternalReference(Sdf.Path(proto_path[asset_of[pid]]))
            ref.SetInstanceable(True)
            targets.append(ref.GetPath())
        inst.CreatePrototypesRel().SetTargets(targets)
        pos = unity_to_rh_points(np.array([tr.position_m for tr in trees]))
        yaw = np.array([tr.rotation_rad for tr in trees])
        q_unity = np.stack([np.zeros_like(yaw), np.sin(yaw / 2), np.zeros_like(yaw), np.cos(yaw / 2)], axis=-1)
        q = unity_to_rh_quat(q_unity)
        inst.CreateProtoIndicesAttr(Vt.IntArray([proto_ids.index(tr.prototype) for tr in trees]))
        inst.CreatePositionsAttr(_vec3f(pos))
        inst.CreateOrientationsAttr(Vt.QuathArray([Gf.Quath(float(w), float(x), float(y), float(z)) for x, y, z, w in q]))
        inst.CreateScalesAttr(_vec3f([[tr.width_scale, tr.height_scale, tr.width_scale] for tr in trees]))
        counts["trees"] += len(trees)


def _usd_problems(path: Path) -> list:
    """usd-core's validators on the staged export, before it replaces anything."""
    from ..errors import Problem
    from .usd_check import usd_validation_errors

    return [Problem("S2S-E903", f"usd validation: {e}", file=path.name) for e in usd_validation_errors(path)]


def _ident(name: str) -> str:
    out = "".join(ch if ch.isalnum() or ch == "_" else "_" for ch in name)
    return out if out and not out[0].isdigit() else f"_{out}"
