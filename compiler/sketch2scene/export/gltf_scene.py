"""Bundle model -> one glTF 2.0 binary scene (`sketch2scene export-gltf`), for Godot 4,
Blender, three.js and every other glTF reader.

glTF is right-handed, Y up, meters; the bundle's Unity frame goes through `frame`
(x_rh = -x_unity, quaternion (x, -y, -z, w), winding reversed), as glTFast reads
glTF back into Unity. Node tree:

    Sketch2Scene
      Terrain      tile_R_C: meshes of (tile_quads + 1)^2 vertices, one material with
                   the baked splat albedo (the USD export's bake), UVs over the terrain;
                   a tiled world: Tile_I_J per tile, its meshes tile_I_J_R_C and its
                   own baked material (edge normals from the neighbours' heights)
      Water        <id>: a mesh per water body, flat at its level, facing up
      Prefabs      <id>: translation / rotation / scale; one child node per asset part
      Trees        <prototype>_<part>: one node per prototype part, its instances in
                   EXT_mesh_gpu_instancing (TRANSLATION, ROTATION, SCALE)

Each asset part is one mesh, shared by every prefab node and instancer that uses it.
"""
from __future__ import annotations

import math

import numpy as np

from ..assets.gltf_read import read_glb
from ..bundle.codecs import png_bytes
from ..bundle.model import Bundle
from ..bundle.tiles import World
from ..defaults import BAKE_MIN_PX, BAKED_TERRAIN_ROUGHNESS, WATER_OPACITY, WATER_ROUGHNESS, GltfSceneOptions
from ..frame import unity_to_rh_faces, unity_to_rh_points, unity_to_rh_quat
from ..geometry.heightgrid import grid_triangles, heightfield_normals
from ..geometry.polygon import triangulate
from ..geometry.srgb import srgb_to_linear
from .common import replace_file
from .usd import bake_albedo, terrain_samples, tile_bundle, tile_margins

INSTANCING = "EXT_mesh_gpu_instancing"
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
FLOAT, UNSIGNED_SHORT, UNSIGNED_INT = 5126, 5123, 5125


class _Doc:
    """A growing glTF document with one binary buffer (4-byte aligned views)."""

    def __init__(self):
        import pygltflib

        self.g = pygltflib
        self.gltf = pygltflib.GLTF2(asset=pygltflib.Asset(version="2.0", generator="sketch2scene export-gltf"))
        self.blob = bytearray()

    def view(self, data: bytes, target: int | None = None) -> int:
        while len(self.blob) % 4:
            self.blob.append(0)
        self.gltf.bufferViews.append(self.g.BufferView(buffer=0, byteOffset=len(self.blob), byteLength=len(data), target=target))
        self.blob += data
        return len(self.gltf.bufferViews) - 1

    def accessor(self, array: np.ndarray, kind: str, target: int | None = ARRAY_BUFFER, bounds: bool = False,
                 normalized: bool = False) -> int:
        a = np.ascontiguousarray(array)
        ctype = {np.dtype(np.float32): FLOAT, np.dtype(np.uint16): UNSIGNED_SHORT, np.dtype(np.uint32): UNSIGNED_INT}[a.dtype]
        count = a.shape[0] if kind != "SCALAR" else a.size
        acc = self.g.Accessor(bufferView=self.view(a.tobytes(), target), componentType=ctype, count=int(count), type=kind)
        if bounds:
            flat = a.reshape(count, -1)
            acc.min = [float(v) for v in flat.min(axis=0)]
            acc.max = [float(v) for v in flat.max(axis=0)]
        if normalized:
            acc.normalized = True
        self.gltf.accessors.append(acc)
        return len(self.gltf.accessors) - 1

    def indices(self, tris: np.ndarray, n_vertices: int) -> int:
        dtype = np.uint16 if n_vertices <= 65535 else np.uint32
        return self.accessor(np.asarray(tris).reshape(-1).astype(dtype), "SCALAR", ELEMENT_ARRAY_BUFFER)

    def image(self, png: bytes, mime: str = "image/png") -> int:
        self.gltf.images.append(self.g.Image(bufferView=self.view(png), mimeType=mime))
        return len(self.gltf.images) - 1

    def texture(self, image: int, repeat: bool) -> int:
        wrap = 10497 if repeat else 33071  # REPEAT / CLAMP_TO_EDGE
        self.gltf.samplers.append(self.g.Sampler(magFilter=9729, minFilter=9987, wrapS=wrap, wrapT=wrap))
        self.gltf.textures.append(self.g.Texture(sampler=len(self.gltf.samplers) - 1, source=image))
        return len(self.gltf.textures) - 1

    def material(self, name: str, color=(1.0, 1.0, 1.0, 1.0), metallic=0.0, roughness=1.0, texture: int | None = None,
                 blend: bool = False, double_sided: bool = False) -> int:
        pbr = self.g.PbrMetallicRoughness(baseColorFactor=[float(c) for c in color], metallicFactor=float(metallic),
                                          roughnessFactor=float(roughness),
                                          baseColorTexture=self.g.TextureInfo(index=texture) if texture is not None else None)
        self.gltf.materials.append(self.g.Material(name=name, pbrMetallicRoughness=pbr, doubleSided=double_sided,
                                                   alphaMode="BLEND" if blend else "OPAQUE"))
        return len(self.gltf.materials) - 1

    def mesh(self, name: str, points, faces, material: int, normals=None, uvs=None) -> int:
        attrs = self.g.Attributes(POSITION=self.accessor(np.asarray(points, np.float32), "VEC3", bounds=True))
        if normals is not None:
            attrs.NORMAL = self.accessor(np.asarray(normals, np.float32), "VEC3")
        if uvs is not None:
            attrs.TEXCOORD_0 = self.accessor(np.asarray(uvs, np.float32), "VEC2")
        prim = self.g.Primitive(attributes=attrs, indices=self.indices(faces, len(points)), material=material, mode=4)
        self.gltf.meshes.append(self.g.Mesh(name=name, primitives=[prim]))
        return len(self.gltf.meshes) - 1

    def node(self, name: str, parent: int | None, **kw) -> int:
        self.gltf.nodes.append(self.g.Node(name=name, **kw))
        k = len(self.gltf.nodes) - 1
        if parent is not None:
            self.gltf.nodes[parent].children.append(k)
        return k

    def glb(self) -> bytes:
        while len(self.blob) % 4:
            self.blob.append(0)
        self.gltf.buffers = [self.g.Buffer(byteLength=len(self.blob))]
        self.gltf.set_binary_blob(bytes(self.blob))
        return b"".join(self.gltf.save_to_bytes())


def _terrain_meshes(d: _Doc, parent: int, bundle: Bundle, opts: GltfSceneOptions, counts: dict, prefix: str, margins) -> None:
    """One terrain (a bundle's or a world tile's) under node `parent`: its baked albedo
    material and meshes tile_{prefix}R_C; `margins` as for the USD export (the
    neighbours' samples that the edge normals use)."""
    t = bundle.terrain
    x0, _, z0 = t.position_m
    bake_px = int(min(opts.max_bake_px, max(BAKE_MIN_PX, math.ceil(max(t.size_m[0], t.size_m[2]) / opts.texel_m))))
    tex = d.texture(d.image(png_bytes(bake_albedo(bundle, bake_px), "RGB")), repeat=False)
    terrain_mat = d.material(f"TerrainBaked{'_' + prefix.rstrip('_') if prefix else ''}", roughness=BAKED_TERRAIN_ROUGHNESS, texture=tex)
    idx, xs, zs, grid, south, west = terrain_samples(t, opts.terrain_lod, margins)
    n = len(idx)
    u, v = (xs - x0) / t.size_m[0], 1.0 - (zs - z0) / t.size_m[2]  # image rows run north to south
    q = opts.tile_quads
    faces_of: dict[tuple[int, int], np.ndarray] = {}
    for ti, r0 in enumerate(range(0, n - 1, q)):
        for tj, c0 in enumerate(range(0, n - 1, q)):
            rows, cols = slice(r0, min(r0 + q, n - 1) + 1), slice(c0, min(c0 + q, n - 1) + 1)
            shape = (rows.stop - rows.start, cols.stop - cols.start)
            g0, g1 = r0 + south, c0 + west  # the chunk's first sample in `grid`
            pts = np.empty((*shape, 3))
            pts[..., 0], pts[..., 1], pts[..., 2] = xs[None, cols], grid[g0: g0 + shape[0], g1: g1 + shape[1]], zs[rows, None]
            uv = np.empty((*shape, 2))
            uv[..., 0], uv[..., 1] = u[None, cols], v[rows, None]
            if shape not in faces_of:
                faces_of[shape] = unity_to_rh_faces(grid_triangles(*shape))  # facing up, then mirrored
            mr, mc = slice(max(g0 - 1, 0), g0 + shape[0] + 1), slice(max(g1 - 1, 0), g1 + shape[1] + 1)
            normals = heightfield_normals(grid[mr, mc], xs[1] - xs[0], zs[1] - zs[0])
            normals = normals[g0 - mr.start: g0 - mr.start + shape[0], g1 - mc.start: g1 - mc.start + shape[1]]
            name = f"tile_{prefix}{ti}_{tj}"
            mesh = d.mesh(name, unity_to_rh_points(pts.reshape(-1, 3)), faces_of[shape], terrain_mat,
                          unity_to_rh_points(normals.reshape(-1, 3)), uv.reshape(-1, 2))
            d.node(name, parent, mesh=mesh)
            counts["terrain_tiles"] += 1


def build_gltf(bundle: Bundle | World, options: GltfSceneOptions | None = None) -> tuple[bytes, dict]:
    """The scene as .glb bytes (of a bundle, or of a tiled world: one scene, a node
    Terrain/Tile_I_J per tile), and counts for reports."""
    opts = options or GltfSceneOptions()
    d = _Doc()
    counts = {"terrain_tiles": 0, "water": 0, "prefabs": 0, "trees": 0, "asset_parts": 0}
    root = d.node("Sketch2Scene", None)
    d.gltf.scenes = [d.g.Scene(name="Sketch2Scene", nodes=[root])]
    d.gltf.scene = 0

    # ------------------------------------------------------------------ terrain
    terrain = d.node("Terrain", root)
    if isinstance(bundle, World):
        world, bundle = bundle, bundle.spec  # the shared parts below read the world's spec
        for i, j in world.indices():
            tile_node = d.node(f"Tile_{i}_{j}", terrain)
            _terrain_meshes(d, tile_node, tile_bundle(world, i, j), opts, counts, f"{i}_{j}_",
                            tile_margins(world, i, j, opts.terrain_lod))
    else:
        _terrain_meshes(d, terrain, bundle, opts, counts, "", None)

    # ------------------------------------------------------------------ water
    if bundle.water:
        water = d.node("Water", root)
        for wb in bundle.water:
            outline = np.asarray(wb.outline_m, float)
            tris = triangulate(outline)
            if len(tris) == 0:
                continue
            color = [*(srgb_to_linear(c) for c in wb.color_srgb), WATER_OPACITY]
            mat = d.material(f"Water_{wb.id}", color=color, roughness=WATER_ROUGHNESS, blend=True, double_sided=True)
            pts = np.column_stack([outline[:, 0], np.full(len(outline), wb.level_m), outline[:, 1]])
            up = np.tile([0.0, 1.0, 0.0], (len(pts), 1))
            mesh = d.mesh(wb.id, unity_to_rh_points(pts), unity_to_rh_faces(tris), mat, up)
            d.node(wb.id, water, mesh=mesh)
            counts["water"] += 1

    # ------------------------------------------------------------------ assets
    parts: dict[str, list[tuple[str, int]]] = {}  # asset id -> [(part name, mesh)]
    used = {p.asset for p in bundle.prefabs} | {tp.asset for tp in bundle.tree_prototypes
                                                 if any(tr.prototype == tp.id for tr in bundle.trees)}
    for asset in bundle.assets:
        if asset.id not in used:
            continue
        parsed = read_glb(bundle.blobs[asset.path])
        textures = {k: d.texture(d.image(img.data, img.mime_type), repeat=True) for k, img in enumerate(parsed.images)}
        parts[asset.id] = []
        for k, p in enumerate(parsed.primitives):
            tex_index = textures.get(p.base_color_image) if p.uvs is not None else None
            mat = d.material(f"{asset.id}_{p.name}", p.base_color, p.metallic, p.roughness, tex_index)
            # glTF assets are already in the glTF frame: points go over unchanged.
            mesh = d.mesh(f"{asset.id}_{p.name}", p.points, p.indices, mat, p.normals, p.uvs if tex_index is not None else None)
            parts[asset.id].append((p.name, mesh))
            counts["asset_parts"] += 1

    # ------------------------------------------------------------------ prefabs
    if bundle.prefabs:
        prefabs = d.node("Prefabs", root)
        for p in bundle.prefabs:
            qx, qy, qz, qw = unity_to_rh_quat(np.array(p.rotation_xyzw))
            node = d.node(p.id, prefabs, translation=[float(c) for c in unity_to_rh_points(np.array(p.position_m))],
                          rotation=[float(qx), float(qy), float(qz), float(qw)], scale=[float(s) for s in p.scale])
            for name, mesh in parts[p.asset]:
                d.node(f"{p.id}_{name}", node, mesh=mesh)
            counts["prefabs"] += 1

    # ------------------------------------------------------------------ trees
    if bundle.trees:
        trees = d.node("Trees", root)
        asset_of = {tp.id: tp.asset for tp in bundle.tree_prototypes}
        for tp in bundle.tree_prototypes:
            mine = [tr for tr in bundle.trees if tr.prototype == tp.id]
            if not mine:
                continue
            pos = unity_to_rh_points(np.array([tr.position_m for tr in mine])).astype(np.float32)
            yaw = np.array([tr.rotation_rad for tr in mine])
            q = unity_to_rh_quat(np.stack([np.zeros_like(yaw), np.sin(yaw / 2), np.zeros_like(yaw), np.cos(yaw / 2)], -1))
            q = (q / np.linalg.norm(q, axis=1, keepdims=True)).astype(np.float32)
            scale = np.array([[tr.width_scale, tr.height_scale, tr.width_scale] for tr in mine], np.float32)
            counts["trees"] += len(mine)
            if not opts.gpu_instancing:
                for k in range(len(mine)):
                    node = d.node(f"{tp.id}_{k}", trees, translation=pos[k].tolist(), rotation=q[k].tolist(), scale=scale[k].tolist())
                    for name, mesh in parts[asset_of[tp.id]]:
                        d.node(f"{tp.id}_{k}_{name}", node, mesh=mesh)
                continue
            attrs = {"TRANSLATION": d.accessor(pos, "VEC3", target=None), "ROTATION": d.accessor(q, "VEC4", target=None),
                     "SCALE": d.accessor(scale, "VEC3", target=None)}
            for name, mesh in parts[asset_of[tp.id]]:
                d.node(f"{tp.id}_{name}", trees, mesh=mesh, extensions={INSTANCING: {"attributes": attrs}})
        if opts.gpu_instancing:
            d.gltf.extensionsUsed = [INSTANCING]
    return d.glb(), counts


def water_glb(wb) -> bytes | None:
    """One water body as a .glb in world coordinates (glTF frame): its outline
    triangulated at its level, facing up; None for a degenerate outline."""
    outline = np.asarray(wb.outline_m, float)
    tris = triangulate(outline)
    if len(tris) == 0:
        return None
    d = _Doc()
    mat = d.material(f"Water_{wb.id}", color=[*(srgb_to_linear(c) for c in wb.color_srgb), WATER_OPACITY], roughness=WATER_ROUGHNESS,
                     blend=True, double_sided=True)
    pts = np.column_stack([outline[:, 0], np.full(len(outline), wb.level_m), outline[:, 1]])
    mesh = d.mesh(wb.id, unity_to_rh_points(pts), unity_to_rh_faces(tris), mat, np.tile([0.0, 1.0, 0.0], (len(pts), 1)))
    node = d.node(wb.id, None, mesh=mesh)
    d.gltf.scenes = [d.g.Scene(nodes=[node])]
    d.gltf.scene = 0
    return d.glb()


def export_gltf(bundle: Bundle | World, out_path, options: GltfSceneOptions | None = None) -> dict:
    """Write the .glb atomically; returns counts."""
    data, counts = build_gltf(bundle, options)
    replace_file(data, out_path)
    return counts
