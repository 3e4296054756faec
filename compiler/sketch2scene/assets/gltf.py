"""glTF 2.0 binary writer for meshes authored in the bundle's Unity frame.

Converts to glTF's right-handed frame through `frame` (x_rh = -x_unity, winding
reversed), writes PBR metallic-roughness materials, normals and a default scene.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pygltflib

from ..frame import unity_to_rh_faces, unity_to_rh_points
from ..geometry.srgb import srgb_to_linear


@dataclass
class MeshPart:
    """One primitive: vertices (N, 3) and normals (N, 3) in Unity frame meters, faces
    (F, 3) with cross(b - a, c - a) pointing outward on the raw coordinates. That is
    Unity's front face (clockwise seen from outside in its left-handed frame); the
    mirror to glTF plus the reversed winding keeps it front-facing there."""

    vertices: np.ndarray
    normals: np.ndarray
    faces: np.ndarray
    base_color_srgb: tuple[float, float, float]
    metallic: float = 0.0
    roughness: float = 0.8
    name: str = "part"


def glb_bytes(parts: list[MeshPart], name: str = "asset") -> bytes:
    """A .glb with one mesh of `parts` primitives under one node; deterministic."""
    blob = bytearray()
    views, accessors, prims, materials = [], [], [], []

    def add_view(data: bytes, target: int) -> int:
        while len(blob) % 4:
            blob.append(0)
        views.append(pygltflib.BufferView(buffer=0, byteOffset=len(blob), byteLength=len(data), target=target))
        blob.extend(data)
        return len(views) - 1

    for part in parts:
        v = unity_to_rh_points(part.vertices).astype(np.float32)
        n = unity_to_rh_points(part.normals).astype(np.float32)
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
        f = unity_to_rh_faces(np.asarray(part.faces)).astype(np.uint32)
        pos_acc = len(accessors)
        accessors.append(pygltflib.Accessor(bufferView=add_view(v.tobytes(), pygltflib.ARRAY_BUFFER), componentType=pygltflib.FLOAT,
                                            count=len(v), type=pygltflib.VEC3, min=v.min(axis=0).tolist(), max=v.max(axis=0).tolist()))
        accessors.append(pygltflib.Accessor(bufferView=add_view(n.tobytes(), pygltflib.ARRAY_BUFFER), componentType=pygltflib.FLOAT,
                                            count=len(n), type=pygltflib.VEC3))
        accessors.append(pygltflib.Accessor(bufferView=add_view(f.tobytes(), pygltflib.ELEMENT_ARRAY_BUFFER),
                                            componentType=pygltflib.UNSIGNED_INT, count=f.size, type=pygltflib.SCALAR))
        materials.append(pygltflib.Material(
            name=part.name,
            pbrMetallicRoughness=pygltflib.PbrMetallicRoughness(
                baseColorFactor=[*(srgb_to_linear(c) for c in part.base_color_srgb), 1.0],
                metallicFactor=float(part.metallic), roughnessFactor=float(part.roughness)),
        ))
        prims.append(pygltflib.Primitive(attributes=pygltflib.Attributes(POSITION=pos_acc, NORMAL=pos_acc + 1),
                                         indices=pos_acc + 2, material=len(materials) - 1))
    gltf = pygltflib.GLTF2(
        asset=pygltflib.Asset(version="2.0", generator="sketch2scene"),
        scene=0,
        scenes=[pygltflib.Scene(nodes=[0])],
        nodes=[pygltflib.Node(name=name, mesh=0)],
        meshes=[pygltflib.Mesh(name=name, primitives=prims)],
        materials=materials,
        accessors=accessors,
        bufferViews=views,
        buffers=[pygltflib.Buffer(byteLength=len(blob))],
    )
    gltf.set_binary_blob(bytes(blob))
    return b"".join(gltf.save_to_bytes())


def box_part(min_m, max_m, color_srgb, name: str = "box", roughness: float = 0.8) -> MeshPart:
    """An axis-aligned box with flat normals (24 vertices), Unity frame."""
    lo, hi = np.asarray(min_m, float), np.asarray(max_m, float)
    verts, norms, faces = [], [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            u, w = [a for a in range(3) if a != axis]
            normal = np.zeros(3)
            normal[axis] = sign
            quad = []
            for du, dw in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = np.empty(3)
                p[axis] = hi[axis] if sign > 0 else lo[axis]
                p[u] = hi[u] if du else lo[u]
                p[w] = hi[w] if dw else lo[w]
                quad.append(p)
            base = len(verts)
            verts.extend(quad)
            norms.extend([normal] * 4)
            tri = [(0, 1, 2), (0, 2, 3)]
            cross = np.cross(quad[1] - quad[0], quad[2] - quad[0])
            if np.dot(cross, normal) < 0:
                tri = [(0, 2, 1), (0, 3, 2)]
            faces.extend([(base + a, base + b, base + c) for a, b, c in tri])
    return MeshPart(np.array(verts), np.array(norms), np.array(faces), color_srgb, name=name, roughness=roughness)
