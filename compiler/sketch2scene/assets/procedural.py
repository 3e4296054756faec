"""The default procedural asset library: every bundle is complete without user
assets. Meshes are built in the Unity frame, +Y up, meters, origin at the base
center, and written as glTF binaries by `assets.gltf`."""
from __future__ import annotations

import math

import numpy as np

from .gltf import MeshPart, box_part, glb_bytes


def _tri_mesh(vertices: np.ndarray, faces: np.ndarray, color, name: str, roughness: float = 0.8, smooth: bool = False) -> MeshPart:
    """Flat-shaded (split vertices) or smooth-shaded part from an indexed mesh whose
    faces have cross(b - a, c - a) pointing outward."""
    v = np.asarray(vertices, float)
    f = np.asarray(faces, np.int64)
    if smooth:
        fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
        vn = np.zeros_like(v)
        for k in range(3):
            np.add.at(vn, f[:, k], fn)
        vn /= np.maximum(np.linalg.norm(vn, axis=1, keepdims=True), 1e-12)
        return MeshPart(v, vn, f, color, roughness=roughness, name=name)
    tri = v[f].reshape(-1, 3)
    fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    fn /= np.maximum(np.linalg.norm(fn, axis=1, keepdims=True), 1e-12)
    return MeshPart(tri, np.repeat(fn, 3, axis=0), np.arange(len(tri)).reshape(-1, 3), color, roughness=roughness, name=name)


def _prism(points_xz: np.ndarray, y0: float, y1: float) -> tuple[np.ndarray, np.ndarray]:
    """Closed vertical prism over a counter-clockwise (seen from +Y... in x, z with
    positive shoelace) convex polygon, outward faces."""
    n = len(points_xz)
    bottom = np.column_stack([points_xz[:, 0], np.full(n, y0), points_xz[:, 1]])
    top = bottom.copy()
    top[:, 1] = y1
    v = np.concatenate([bottom, top])
    faces = []
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, i + n, j), (j, i + n, j + n)]
    for i in range(1, n - 1):
        faces.append((n, n + i + 1, n + i))  # top
        faces.append((0, i, i + 1))  # bottom
    v, f = np.array(v), np.array(faces)
    return v, _orient_outward(v, f)


def _orient_outward(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Flip faces whose normal points toward the centroid (convex solids)."""
    c = v.mean(axis=0)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    inward = np.einsum("ij,ij->i", n, v[f].mean(axis=1) - c) < 0
    f = f.copy()
    f[inward] = f[inward][:, ::-1]
    return f


def building(width_m: float, depth_m: float, height_m: float, wall_srgb, roof_srgb, roof: str = "gabled") -> bytes:
    """A building extruded from its footprint (local x = width, z = depth), flat or
    gabled roof, walls and roof colored from the instance's pixels."""
    w, d, h = float(width_m), float(depth_m), float(height_m)
    parts = []
    if roof == "gabled" and h > 3.0:
        eave = h * 0.75
        parts.append(box_part((-w / 2, 0, -d / 2), (w / 2, eave, d / 2), wall_srgb, name="walls"))
        # Ridge along the longer side.
        if w >= d:
            prof = np.array([[-d / 2, eave], [d / 2, eave], [0.0, h]])
            v = np.array([[x, y, z] for x in (-w / 2, w / 2) for z, y in prof])
        else:
            prof = np.array([[-w / 2, eave], [w / 2, eave], [0.0, h]])
            v = np.array([[x, y, z] for z in (-d / 2, d / 2) for x, y in prof])
        f = np.array([(0, 1, 2), (3, 4, 5), (0, 1, 4), (0, 4, 3), (1, 2, 5), (1, 5, 4), (2, 0, 3), (2, 3, 5)])
        parts.append(_tri_mesh(v, _orient_outward(v, f), roof_srgb, "roof", roughness=0.7))
    else:
        parts.append(box_part((-w / 2, 0, -d / 2), (w / 2, h * 0.97, d / 2), wall_srgb, name="walls"))
        parts.append(box_part((-w / 2 - 0.2, h * 0.97, -d / 2 - 0.2), (w / 2 + 0.2, h, d / 2 + 0.2), roof_srgb, name="roof"))
    return glb_bytes(parts, name="building")


TREE_SPECIES = ("broadleaf", "conifer", "palm")
TREE_NOMINAL_HEIGHT_M = 8.0
TREE_NOMINAL_CROWN_M = 4.0


def tree(species: str) -> bytes:
    """A tree of TREE_NOMINAL_HEIGHT_M with a crown of TREE_NOMINAL_CROWN_M."""
    h, r = TREE_NOMINAL_HEIGHT_M, TREE_NOMINAL_CROWN_M / 2
    bark = (0.35, 0.24, 0.14)
    parts = []
    if species == "conifer":
        parts.append(_cylinder(0.25, 0.0, h * 0.3, bark, "trunk"))
        parts.append(_cone(r, h * 0.2, h, (0.12, 0.32, 0.15), "crown"))
    elif species == "palm":
        parts.append(_cylinder(0.2, 0.0, h * 0.9, (0.45, 0.35, 0.22), "trunk"))
        for k in range(6):
            a = k * math.pi / 3
            tip = np.array([math.cos(a) * r, h * 0.75, math.sin(a) * r])
            base = np.array([0.0, h * 0.92, 0.0])
            side = np.array([-math.sin(a), 0.0, math.cos(a)]) * 0.5
            v = np.array([base - side, base + side, tip, base + [0, 0.15, 0]])
            parts.append(_tri_mesh(v, np.array([(0, 2, 1), (0, 1, 2), (0, 3, 2), (1, 2, 3)]), (0.25, 0.5, 0.18), f"frond{k}"))
    else:
        parts.append(_cylinder(0.3, 0.0, h * 0.45, bark, "trunk"))
        parts.append(_sphere(r, h - r, (0.22, 0.45, 0.16), "crown"))
    return glb_bytes(parts, name=f"tree_{species}")


def _cylinder(radius: float, y0: float, y1: float, color, name: str, sections: int = 10) -> MeshPart:
    a = np.linspace(0, 2 * np.pi, sections, endpoint=False)
    v, f = _prism(np.column_stack([radius * np.cos(a), radius * np.sin(a)]), y0, y1)
    return _tri_mesh(v, f, color, name)


def _cone(radius: float, y0: float, y1: float, color, name: str, sections: int = 12) -> MeshPart:
    a = np.linspace(0, 2 * np.pi, sections, endpoint=False)
    ring = np.column_stack([radius * np.cos(a), np.full(sections, y0), radius * np.sin(a)])
    v = np.concatenate([ring, [[0, y1, 0], [0, y0, 0]]])
    apex, center = sections, sections + 1
    f = [(i, (i + 1) % sections, apex) for i in range(sections)] + [(i, center, (i + 1) % sections) for i in range(sections)]
    return _tri_mesh(v, _orient_outward(v, np.array(f)), color, name)


def _icosphere(subdiv: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit icosphere (vertices, outward faces)."""
    t = (1 + 5**0.5) / 2
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
                  [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], float)
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6),
         (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    verts = [p / np.linalg.norm(p) for p in v]
    for _ in range(subdiv):
        mids: dict[tuple[int, int], int] = {}

        def mid(i: int, j: int) -> int:
            key = (min(i, j), max(i, j))
            if key not in mids:
                m = (verts[i] + verts[j]) / 2
                mids[key] = len(verts)
                verts.append(m / np.linalg.norm(m))
            return mids[key]

        new_f = []
        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new_f += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = new_f
    v = np.array(verts)
    return v, _orient_outward(v, np.array(f))


def _sphere(radius: float, cy: float, color, name: str) -> MeshPart:
    v, f = _icosphere(2)
    return _tri_mesh(v * radius + [0, cy, 0], f, color, name, smooth=True)


def _lumpy(radius: float, squash: float, color, name: str, seed: int) -> MeshPart:
    """A flat-shaded, randomly perturbed, squashed icosphere resting on y = 0."""
    v, f = _icosphere(1)
    v = v * (1.0 + 0.25 * np.random.default_rng(seed).uniform(-1, 1, (len(v), 1))) * radius
    v[:, 1] = v[:, 1] * squash
    v[:, 1] -= v[:, 1].min()
    return _tri_mesh(v, f, color, name)


def rock() -> bytes:
    """A 1 m wide, 0.7 m high boulder."""
    return glb_bytes([_lumpy(0.5, 0.7, (0.5, 0.48, 0.45), "rock", seed=3)], name="rock")


def bridge_deck(length_m: float, width_m: float) -> bytes:
    """A deck along local x with railings, top at y = 0 (placed at deck height)."""
    l, w = float(length_m), float(width_m)
    wood = (0.5, 0.36, 0.22)
    parts = [box_part((-l / 2, -0.4, -w / 2), (l / 2, 0.0, w / 2), wood, name="deck"),
             box_part((-l / 2, 0.0, -w / 2), (l / 2, 1.0, -w / 2 + 0.15), wood, name="rail_a"),
             box_part((-l / 2, 0.0, w / 2 - 0.15), (l / 2, 1.0, w / 2), wood, name="rail_b")]
    return glb_bytes(parts, name="bridge")


def prop(archetype: str) -> bytes:
    """A 1 x 1 x 1 m generic prop (boat, fence, umbrella, animal, unknown)."""
    colors = {"boat": (0.55, 0.35, 0.2), "fence": (0.6, 0.5, 0.35), "umbrella": (0.85, 0.3, 0.25), "animal": (0.7, 0.6, 0.5)}
    c = colors.get(archetype, (0.6, 0.6, 0.62))
    if archetype == "umbrella":
        parts = [_cylinder(0.03, 0.0, 0.85, (0.9, 0.9, 0.9), "pole"), _cone(0.5, 0.75, 1.0, c, "canopy")]
    elif archetype == "fence":
        parts = [box_part((-0.5, 0.0, -0.05), (0.5, 0.1, 0.05), c, name="rail_low"),
                 box_part((-0.5, 0.7, -0.05), (0.5, 0.8, 0.05), c, name="rail_high"),
                 box_part((-0.5, 0.0, -0.05), (-0.4, 1.0, 0.05), c, name="post_a"),
                 box_part((0.4, 0.0, -0.05), (0.5, 1.0, 0.05), c, name="post_b")]
    else:
        parts = [box_part((-0.5, 0.0, -0.5), (0.5, 1.0, 0.5), c, name=archetype)]
    return glb_bytes(parts, name=archetype)


def pebble() -> bytes:
    """The .glb of the pebble detail mesh: a lumpy, squashed stone of radius about 0.12 m."""
    return glb_bytes([_lumpy(0.12, 0.6, (0.55, 0.53, 0.5), "pebble", seed=7)], name="pebble")
