"""Run by Blender's Python (bpy from PyPI, its own venv), never by the test venv:
imports a USD file headless, reports what Blender made of it as JSON, and renders a
small Cycles CPU preview.

    python blender_check.py SCENE.usdc PREVIEW.png
"""
import json
import math
import sys

import bpy
from mathutils import Vector

path, png = sys.argv[-2], sys.argv[-1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.wm.usd_import(filepath=path)
scene = bpy.context.scene
objects = list(scene.objects)
meshes = [o for o in objects if o.type == "MESH"]
tiles = [o for o in meshes if o.name.startswith("tile_")]
lo = Vector((math.inf,) * 3)
hi = Vector((-math.inf,) * 3)
for o in tiles:
    for corner in o.bound_box:
        w = o.matrix_world @ Vector(corner)
        lo = Vector(map(min, lo, w))
        hi = Vector(map(max, hi, w))
textured = sorted({m.name for m in bpy.data.materials if m.use_nodes and any(
    n.type == "TEX_IMAGE" and n.image is not None and n.image.size[0] > 0 for n in m.node_tree.nodes)})
instances = [o for o in objects if o.instance_type == "COLLECTION" and o.instance_collection is not None]
depsgraph = bpy.context.evaluated_depsgraph_get()
instanced = sum(1 for inst in depsgraph.object_instances if inst.is_instance)

# A camera above the terrain's south-west, looking at its center, and a sun.
center = (lo + hi) / 2
size = max(hi.x - lo.x, hi.y - lo.y, hi.z - lo.z)
cam_data = bpy.data.cameras.new("preview")
cam = bpy.data.objects.new("preview", cam_data)
scene.collection.objects.link(cam)
cam.location = center + Vector((-0.9, -0.9, 0.9)) * size if scene.get("up_z") else center + Vector((size * 0.9, size * 0.9, size * 0.9))
direction = center - cam.location
cam.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
cam_data.clip_end = size * 10
scene.camera = cam
sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
sun.rotation_euler = (0.6, 0.2, 0.8)
scene.collection.objects.link(sun)
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 4
scene.render.resolution_x, scene.render.resolution_y = 96, 64
scene.render.filepath = png
bpy.ops.render.render(write_still=True)
img = bpy.data.images.load(png)
px = list(img.pixels)
lum = [0.2126 * px[i] + 0.7152 * px[i + 1] + 0.0722 * px[i + 2] for i in range(0, len(px), 4)]
mean = sum(lum) / len(lum)
std = (sum((v - mean) ** 2 for v in lum) / len(lum)) ** 0.5
print("S2S_RESULT " + json.dumps({
    "objects": len(objects), "meshes": len(meshes), "terrain_tiles": len(tiles),
    "terrain_min": list(lo), "terrain_max": list(hi), "textured_materials": textured,
    "collection_instances": len(instances), "depsgraph_instances": instanced,
    "render_mean": mean, "render_std": std,
}))
