"""Run inside the Unreal Editor (Tools > Execute Python Script, or `py spawn_actors.py`
in the Output Log): imports the .glb assets beside this file and spawns the prefabs,
trees and water of placements.json as actors in the open level. Written by
`sketch2scene export-unreal`; needs the Python Editor Script Plugin.

Actors go to the outliner folder Sketch2Scene/...; running the script again deletes
the actors it spawned before (tagged "sketch2scene") and spawns them anew."""
import json
import os

import unreal

HERE = os.path.dirname(os.path.abspath(__file__))
TAG = "sketch2scene"


def load_placements():
    """placements.json beside this script."""
    with open(os.path.join(HERE, "placements.json"), encoding="utf-8") as fh:
        return json.load(fh)


def import_assets(doc, items, folder):
    """item id -> the StaticMesh assets its .glb imported as."""
    tasks = []
    for a in items:
        task = unreal.AssetImportTask()
        task.filename = os.path.join(HERE, a["file"])
        task.destination_path = doc["content_path"] + "/" + folder + "/" + a["id"]
        task.automated = True
        task.replace_existing = True
        task.save = True
        tasks.append(task)
    unreal.AssetToolsHelpers.get_asset_tools().import_asset_tasks(tasks)
    meshes = {}
    for a, task in zip(items, tasks):
        for path in task.imported_object_paths:
            asset = unreal.load_asset(path)
            if isinstance(asset, unreal.StaticMesh):
                meshes.setdefault(a["id"], []).append(asset)
        if not meshes.get(a["id"]):
            unreal.log_warning("sketch2scene: {} imported no static mesh".format(a["file"]))
    return meshes


def spawn(actors, mesh, label, folder, location, quat, scale):
    """One static-mesh actor at location (cm), rotation quat (x, y, z, w), scale,
    labelled and tagged for the next run to replace."""
    actor = actors.spawn_actor_from_object(mesh, unreal.Vector(*location))
    actor.set_actor_rotation(unreal.Quat(*quat).rotator(), False)
    actor.set_actor_scale3d(unreal.Vector(*scale))
    actor.set_actor_label(label)
    actor.set_folder_path(folder)
    actor.tags = [TAG]
    return actor


def main():
    """Replace the actors an earlier run spawned with the placements' prefabs and trees."""
    doc = load_placements()
    actors = unreal.get_editor_subsystem(unreal.EditorActorSubsystem)
    for old in actors.get_all_level_actors():
        if TAG in [str(t) for t in old.tags]:
            actors.destroy_actor(old)
    meshes = import_assets(doc, doc["assets"], "Assets")
    water_meshes = import_assets(doc, [w for w in doc["water"] if "file" in w], "Water")
    count = 0
    for p in doc["prefabs"]:
        for k, mesh in enumerate(meshes.get(p["asset"], [])):
            spawn(actors, mesh, "{}_{}".format(p["id"], k), "Sketch2Scene/Prefabs", p["location_cm"], p["rotation_quat_xyzw"], p["scale"])
            count += 1
    for i, t in enumerate(doc["trees"]):
        for k, mesh in enumerate(meshes.get(t["asset"], [])):
            spawn(actors, mesh, "tree_{}_{}".format(i, k), "Sketch2Scene/Trees", t["location_cm"], t["rotation_quat_xyzw"], t["scale"])
            count += 1
    plane = unreal.load_asset("/Engine/BasicShapes/Plane")  # 100 x 100 cm, facing +Z
    for w in doc["water"]:
        if water_meshes.get(w["id"]):
            # The surface's vertices are world positions: spawned at the origin.
            for k, mesh in enumerate(water_meshes[w["id"]]):
                spawn(actors, mesh, "{}_{}".format(w["id"], k), "Sketch2Scene/Water", [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], [1.0, 1.0, 1.0])
                count += 1
            continue
        # No surface mesh imported: a plane over the water's bounds at its level.
        lo, hi = w["bounds_min_cm"], w["bounds_max_cm"]
        center = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, w["level_cm"]]
        size = [max(hi[0] - lo[0], 1.0) / 100.0, max(hi[1] - lo[1], 1.0) / 100.0, 1.0]
        spawn(actors, plane, w["id"], "Sketch2Scene/Water", center, [0.0, 0.0, 0.0, 1.0], size)
        count += 1
    unreal.log("sketch2scene: spawned {} actors".format(count))


if __name__ == "__main__":
    main()
