"""Where a bundle's things must land in Blender's world, computed from the bundle alone
(not from any exporter): the terrain's and each water body's bounds, and the world
bounds of every part of every prefab and tree, and a matcher for what Blender reports
(tests/export/blender_world.py).

Frames, written out here on purpose rather than taken from sketch2scene.frame:
Unity (x east, y up, z north, left-handed) -> Blender (Z up, right-handed):
(x, y, z)_blender = (-x, -z, y)_unity, the glTF / USD Y-up right-handed frame
(x_rh = -x_unity) turned +90 degrees about X. A .glb asset stores Unity's local
points mirrored (x_gltf = -x_unity), as glTFast reads them.
"""
from __future__ import annotations

import io
import json
import subprocess
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[2]
BLENDER_PY = ROOT / ".venv-blender" / "bin" / "python"
SCRIPT = Path(__file__).with_name("blender_world.py")


def to_blender(p_unity: np.ndarray) -> np.ndarray:
    p = np.asarray(p_unity, np.float64)
    return np.stack([-p[..., 0], -p[..., 2], p[..., 1]], axis=-1)


def _parts_unity(glb: bytes) -> list[np.ndarray]:
    """Each mesh part's vertices (N, 3) in the asset's Unity-frame local space, read by trimesh."""
    import trimesh

    scene = trimesh.load(io.BytesIO(glb), file_type="glb", force="scene")
    parts = []
    for node in scene.graph.nodes_geometry:
        matrix, geom = scene.graph[node]
        pts = trimesh.transform_points(scene.geometry[geom].vertices, matrix)
        parts.append(pts * [-1.0, 1.0, 1.0])
    return parts


def _box(pts: np.ndarray) -> np.ndarray:
    return np.concatenate([pts.min(axis=0), pts.max(axis=0)])


def expected_world(bundle) -> dict:
    """Blender-frame bounds [lo, hi] (6,) of the terrain, the water bodies by id, and the
    list of every instanced part (prefabs then trees)."""
    t = bundle.terrain
    x0, y0, z0 = t.position_m
    sx, sy, sz = t.size_m
    h = y0 + t.heights.astype(np.float64) / 65535.0 * sy
    terrain = _box(to_blender(np.array([[x0, h.min(), z0], [x0 + sx, h.max(), z0 + sz]])))
    water = {}
    for w in bundle.water:
        o = np.asarray(w.outline_m, np.float64)
        water[w.id] = _box(to_blender(np.column_stack([o[:, 0], np.full(len(o), w.level_m), o[:, 1]])))
    glb_of = {a.id: bundle.blobs[a.path] for a in bundle.assets}
    parts_of = {aid: _parts_unity(data) for aid, data in glb_of.items()}
    parts = []
    for p in bundle.prefabs:
        rot = Rotation.from_quat(p.rotation_xyzw)  # Unity's Quaternion * Vector3 is the Hamilton product
        for local in parts_of[p.asset]:
            parts.append(("prefab", p.id, _box(to_blender(rot.apply(local * p.scale) + p.position_m))))
    asset_of = {tp.id: tp.asset for tp in bundle.tree_prototypes}
    for k, tr in enumerate(bundle.trees):
        rot = Rotation.from_rotvec([0.0, tr.rotation_rad, 0.0])
        scale = np.array([tr.width_scale, tr.height_scale, tr.width_scale])
        for local in parts_of[asset_of[tr.prototype]]:
            parts.append(("tree", k, _box(to_blender(rot.apply(local * scale) + tr.position_m))))
    return {"terrain": terrain, "water": water, "parts": parts}


def blender_world(scene_file: Path, cwd: Path) -> dict:
    """Run Blender on scene_file; its report (see blender_world.py)."""
    assert BLENDER_PY.is_file(), f"Blender's Python missing at {BLENDER_PY}: `make test` creates it (bpy==4.5.3)"
    proc = subprocess.run([str(BLENDER_PY), str(SCRIPT), str(scene_file)], capture_output=True, text=True,
                          timeout=600, cwd=cwd)
    line = next((l for l in proc.stdout.splitlines() if l.startswith("S2S_WORLD ")), None)
    assert line, proc.stdout[-3000:] + proc.stderr[-3000:]
    return json.loads(line[len("S2S_WORLD "):])


def match_parts(expected: list, got: list[np.ndarray]) -> float:
    """Largest bound difference (m) of the best one-to-one matching of expected parts to
    Blender's instanced parts; inf when the counts differ."""
    if len(expected) != len(got):
        return float("inf")
    if not expected:
        return 0.0
    e = np.array([b for _, _, b in expected])
    g = np.array(got)
    cost = np.abs(e[:, None, :] - g[None, :, :]).max(axis=2)
    rows, cols = linear_sum_assignment(cost)
    return float(cost[rows, cols].max())


def world_problems(bundle, report: dict, terrain_prefix: str = "tile_", tol_m: float = 2e-3,
                   parts_are_meshes: bool = False, parts_tol_m: float | None = None) -> list[str]:
    """Everything in Blender's report that is not where the bundle puts it. Prefab and
    tree parts are Blender's instances (USD: collection instances, point instancers)
    or, with parts_are_meshes (glTF: nodes and GPU instances become mesh objects), the
    mesh objects that are neither terrain nor water."""
    want = expected_world(bundle)
    problems = []
    tiles = {k: v for k, v in report["meshes"].items() if k.startswith(terrain_prefix)}
    if not tiles:
        problems.append("no terrain meshes")
    else:
        got = np.concatenate([np.min([v["lo"] for v in tiles.values()], axis=0), np.max([v["hi"] for v in tiles.values()], axis=0)])
        if np.abs(got - want["terrain"]).max() > tol_m:
            problems.append(f"terrain bounds {got.round(3).tolist()} != {want['terrain'].round(3).tolist()}")
        for name, v in tiles.items():
            if v["normal"][2] < 0.5:
                problems.append(f"terrain mesh {name} faces {np.round(v['normal'], 3).tolist()}, not up (+Z)")
    for wid, box in want["water"].items():
        mesh = report["meshes"].get(wid)
        if mesh is None:
            problems.append(f"water {wid} missing")
            continue
        got = np.concatenate([mesh["lo"], mesh["hi"]])
        if np.abs(got - box).max() > tol_m:
            problems.append(f"water {wid} bounds {got.round(3).tolist()} != {box.round(3).tolist()}")
        if mesh["normal"][2] < 1 - 1e-6:
            problems.append(f"water {wid} faces {np.round(mesh['normal'], 4).tolist()}, not up (+Z)")
    got_parts = [np.concatenate([i["lo"], i["hi"]]) for i in report["instances"]]
    if parts_are_meshes:
        got_parts += [np.concatenate([v["lo"], v["hi"]]) for k, v in report["meshes"].items()
                      if not k.startswith(terrain_prefix) and k not in want["water"]]
    err = match_parts(want["parts"], got_parts)
    if err > (tol_m if parts_tol_m is None else parts_tol_m):
        problems.append(f"prefab/tree parts: {len(got_parts)} instanced in Blender, {len(want['parts'])} expected; "
                        f"worst bound error {err:.4f} m")
    return problems
