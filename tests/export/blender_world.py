"""Run by Blender's Python (bpy from PyPI, its own venv), never by the test venv:
imports a scene file (USD or glTF) headless and reports, as JSON, the world-space
geometry Blender made of it: per mesh object its vertex bounds and area-weighted
mean face normal, and per instance (collection instances, point instancers) the
world bounds of the instanced mesh. Blender is Z-up.

    python blender_world.py SCENE.(usdc|usda|usdz|glb)
"""
import json
import sys

import bpy
import numpy as np

path = sys.argv[-1]
bpy.ops.wm.read_factory_settings(use_empty=True)
if path.lower().endswith((".glb", ".gltf")):
    bpy.ops.import_scene.gltf(filepath=path)
else:
    bpy.ops.wm.usd_import(filepath=path)
depsgraph = bpy.context.evaluated_depsgraph_get()


def world_geometry(obj, matrix):
    """(lo, hi, mean unit normal, vertex count) of an evaluated mesh object under `matrix`."""
    mesh = obj.to_mesh()
    try:
        n = len(mesh.vertices)
        if n == 0:
            return None
        co = np.empty(n * 3, np.float64)
        mesh.vertices.foreach_get("co", co)
        m = np.array(matrix, np.float64)
        pts = co.reshape(-1, 3) @ m[:3, :3].T + m[:3, 3]
        polys = len(mesh.polygons)
        normal = [0.0, 0.0, 0.0]
        if polys:
            nrm = np.empty(polys * 3, np.float64)
            area = np.empty(polys, np.float64)
            mesh.polygons.foreach_get("normal", nrm)
            mesh.polygons.foreach_get("area", area)
            # Normals transform by the inverse transpose; the determinant's sign keeps
            # a mirrored transform's faces pointing where they render.
            lin = m[:3, :3]
            nw = nrm.reshape(-1, 3) @ np.linalg.inv(lin)
            nw /= np.linalg.norm(nw, axis=1, keepdims=True) + 1e-30
            mean = (nw * area[:, None]).sum(axis=0)
            normal = list(mean / (np.linalg.norm(mean) + 1e-30))
        return list(pts.min(axis=0)), list(pts.max(axis=0)), normal, n
    finally:
        obj.to_mesh_clear()


meshes = {}
instances = []
for inst in depsgraph.object_instances:
    obj = inst.object
    if obj.type != "MESH":
        continue
    geo = world_geometry(obj, inst.matrix_world)
    if geo is None:
        continue
    lo, hi, normal, n = geo
    if inst.is_instance:
        instances.append({"parent": inst.parent.original.name if inst.parent else None,
                          "object": obj.original.name, "lo": lo, "hi": hi})
    else:
        meshes[obj.original.name] = {"lo": lo, "hi": hi, "normal": normal, "vertices": n}
chains = {}
for obj in bpy.data.objects:
    names, p = [], obj.parent
    while p is not None:
        names.append(p.name)
        p = p.parent
    chains[obj.name] = names
print("S2S_WORLD " + json.dumps({"meshes": meshes, "instances": instances, "parents": chains,
                                 "types": {o.name: o.type for o in bpy.data.objects}}))
