"""glTF 2.0 binary parser: .glb bytes -> plain data (meshes with their world
transforms in the glTF frame, PBR factors, embedded base-color images).

Only what exporters need; coordinates stay in glTF's right-handed Y-up frame."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..frame import quat_to_matrix

_COMPONENT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
_COUNT = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


@dataclass
class GltfImage:
    data: bytes
    mime_type: str  # "image/png" or "image/jpeg"


@dataclass
class GltfPrimitive:
    name: str
    points: np.ndarray  # float32 (N, 3), glTF frame, node transform applied
    normals: np.ndarray | None  # float32 (N, 3)
    uvs: np.ndarray | None  # float32 (N, 2), glTF convention (v down)
    indices: np.ndarray  # int32 (F, 3), counter-clockwise front faces
    base_color: tuple[float, float, float, float]  # linear RGBA factor
    metallic: float
    roughness: float
    base_color_image: int | None  # index into GltfAsset.images


@dataclass
class GltfAsset:
    primitives: list[GltfPrimitive]
    images: list[GltfImage]


def _matrix(node) -> np.ndarray:
    if node.matrix:
        return np.array(node.matrix, dtype=np.float64).reshape(4, 4).T
    m = np.eye(4)
    if node.scale:
        m = m @ np.diag([*node.scale, 1.0])
    if node.rotation:
        r = quat_to_matrix(node.rotation)
        rm = np.eye(4)
        rm[:3, :3] = r
        m = rm @ m
    if node.translation:
        t = np.eye(4)
        t[:3, 3] = node.translation
        m = t @ m
    return m


def read_glb(data: bytes) -> GltfAsset:
    import pygltflib

    gltf = pygltflib.GLTF2.load_from_bytes(data)
    blob = gltf.binary_blob() or b""

    def accessor(i: int) -> np.ndarray:
        acc = gltf.accessors[i]
        view = gltf.bufferViews[acc.bufferView]
        dtype = np.dtype(_COMPONENT[acc.componentType])
        n = _COUNT[acc.type]
        start = (view.byteOffset or 0) + (acc.byteOffset or 0)
        stride = view.byteStride or dtype.itemsize * n
        if stride == dtype.itemsize * n:
            arr = np.frombuffer(blob, dtype=dtype, count=acc.count * n, offset=start).reshape(acc.count, n)
        else:
            rows = [np.frombuffer(blob, dtype=dtype, count=n, offset=start + k * stride) for k in range(acc.count)]
            arr = np.array(rows)
        return arr.astype(np.float32) if dtype.kind == "f" else arr

    images = []
    for img in gltf.images or []:
        if img.bufferView is None:
            continue
        view = gltf.bufferViews[img.bufferView]
        images.append(GltfImage(blob[(view.byteOffset or 0) : (view.byteOffset or 0) + view.byteLength], img.mimeType or "image/png"))

    prims: list[GltfPrimitive] = []

    def visit(node_index: int, parent: np.ndarray) -> None:
        node = gltf.nodes[node_index]
        m = parent @ _matrix(node)
        if node.mesh is not None:
            mesh = gltf.meshes[node.mesh]
            normal_m = np.linalg.inv(m[:3, :3]).T
            for k, p in enumerate(mesh.primitives):
                if p.mode not in (None, 4):  # triangles only
                    continue
                pts = accessor(p.attributes.POSITION).astype(np.float64)
                pts = pts @ m[:3, :3].T + m[:3, 3]
                nrm = None
                if p.attributes.NORMAL is not None:
                    nrm = accessor(p.attributes.NORMAL).astype(np.float64) @ normal_m.T
                    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-12)
                uvs = accessor(p.attributes.TEXCOORD_0) if p.attributes.TEXCOORD_0 is not None else None
                idx = accessor(p.indices).reshape(-1) if p.indices is not None else np.arange(len(pts))
                if np.linalg.det(m[:3, :3]) < 0:  # a mirroring node flips the winding
                    idx = idx.reshape(-1, 3)[:, ::-1].reshape(-1)
                color, metal, rough, image = (1.0, 1.0, 1.0, 1.0), 1.0, 1.0, None
                if p.material is not None:
                    pbr = gltf.materials[p.material].pbrMetallicRoughness
                    if pbr is not None:
                        color = tuple(pbr.baseColorFactor or (1, 1, 1, 1))
                        metal = 1.0 if pbr.metallicFactor is None else pbr.metallicFactor
                        rough = 1.0 if pbr.roughnessFactor is None else pbr.roughnessFactor
                        if pbr.baseColorTexture is not None:
                            tex = gltf.textures[pbr.baseColorTexture.index]
                            image = tex.source
                prims.append(GltfPrimitive(f"{mesh.name or 'mesh'}_{k}", pts.astype(np.float32),
                                           None if nrm is None else nrm.astype(np.float32), uvs,
                                           idx.reshape(-1, 3).astype(np.int32), color, float(metal), float(rough), image))
        for child in node.children or []:
            visit(child, m)

    scene = gltf.scenes[gltf.scene if gltf.scene is not None else 0]
    for n in scene.nodes or []:
        visit(n, np.eye(4))
    return GltfAsset(prims, images)
