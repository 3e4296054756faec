"""An isometric picture of the compiled scene, seen by the input's camera (from the
build report), so it can sit beside the concept image: terrain colored by its splat,
water, prefabs and trees from their own .glb assets, Lambert-shaded."""
from __future__ import annotations

import math

import numpy as np
import trimesh

from ...assets.gltf_read import read_glb
from ...bundle.model import Bundle
from ...defaults import (PREVIEW_LAYER_FALLBACK_SRGB, PREVIEW_MAX_TERRAIN_QUADS as MAX_TERRAIN_QUADS, PREVIEW_RENDER_LIGHT,
                         PREVIEW_RENDER_SHADING, PREVIEW_WATER_LIFT_M, PREVIEW_WATER_SRGB as WATER_SRGB)
from ...frame import quat_to_matrix, unity_to_rh_points, yaw_to_unity_quat
from ...geometry.camera import OrthoCamera
from ...geometry.heightgrid import grid_triangles
from ...geometry.polygon import triangulate
from ...geometry.raycast import face_hits
from ...geometry.srgb import linear_to_srgb

LIGHT = np.array(PREVIEW_RENDER_LIGHT) / np.linalg.norm(PREVIEW_RENDER_LIGHT)


def _terrain(bundle: Bundle) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = bundle.terrain
    h = t.heights_m()
    step = max(1, (h.shape[0] - 1) // MAX_TERRAIN_QUADS)
    h = h[::step, ::step]
    n = h.shape[0]
    u = np.linspace(0, 1, n)
    zz, xx = np.meshgrid(t.position_m[2] + u * t.size_m[2], t.position_m[0] + u * t.size_m[0], indexing="ij")
    verts = np.stack([xx, h, zz], axis=-1).reshape(-1, 3)
    faces = grid_triangles(n, n, diagonal="nw-se")
    colors = np.array([layer.mean_color_srgb or PREVIEW_LAYER_FALLBACK_SRGB for layer in t.layers])
    centers = verts[faces].mean(axis=1)
    A = t.alphamap_resolution
    ci = np.clip(((centers[:, 0] - t.position_m[0]) / t.size_m[0] * A).astype(int), 0, A - 1)
    ri = np.clip(((centers[:, 2] - t.position_m[2]) / t.size_m[2] * A).astype(int), 0, A - 1)
    face_rgb = (t.splat[ri, ci].astype(np.float64) / 255.0) @ colors
    return verts, faces, face_rgb


def _asset_parts(bundle: Bundle) -> dict[str, list[tuple[np.ndarray, np.ndarray, np.ndarray]]]:
    """asset id -> [(points (N, 3) Unity frame, faces (F, 3), sRGB (3,))]."""
    out = {}
    for asset in bundle.assets:
        data = bundle.blobs.get(asset.path)
        if data is None:
            continue
        parts = []
        for prim in read_glb(data).primitives:
            rgb = linear_to_srgb(np.asarray(prim.base_color[:3], dtype=np.float64))
            parts.append((unity_to_rh_points(prim.points), prim.indices, rgb))
        out[asset.id] = parts
    return out


def render_bundle(bundle: Bundle, width_px: int, camera: OrthoCamera | None = None) -> np.ndarray | None:
    """The compiled scene seen by an orthographic camera, rescaled to a width.

    Parameters
    ----------
    bundle : Bundle
    width_px : int
        The picture's width W, pixels; the height keeps the camera's aspect.
    camera : OrthoCamera, optional
        The view (Unity frame); None: the build report's scene camera.

    Returns
    -------
    (H, W, 3) uint8 or None
        sRGB, white where no surface is hit; None when there is no camera.
    """
    if camera is None:
        scene = bundle.report.get("scene", {})
        cam_doc = scene.get("camera")
        if not cam_doc or not scene.get("width_px"):
            return None
        camera = OrthoCamera(math.radians(cam_doc["azimuth_deg"]), math.radians(cam_doc["elevation_deg"]),
                             cam_doc["pixel_size_m"], tuple(cam_doc["center_m"]), scene["width_px"], scene["height_px"])
    scale = width_px / camera.width_px
    height_px = max(1, int(round(camera.height_px * scale)))
    cam = OrthoCamera(camera.azimuth_rad, camera.elevation_rad, camera.pixel_size_m / scale, camera.center_m,
                      width_px, height_px)
    verts, faces, face_rgb = _terrain(bundle)
    pieces_v, pieces_f, pieces_c = [verts], [faces], [face_rgb]
    offset = len(verts)

    def add(points, tris, rgb):
        nonlocal offset
        pieces_v.append(points)
        pieces_f.append(tris + offset)
        pieces_c.append(np.broadcast_to(rgb, (len(tris), 3)))
        offset += len(points)

    for body in bundle.water:
        pts = np.asarray(body.outline_m, dtype=np.float64)
        tris = triangulate(pts)
        if len(tris):
            add(np.stack([pts[:, 0], np.full(len(pts), body.level_m + PREVIEW_WATER_LIFT_M), pts[:, 1]], -1), tris, np.array(WATER_SRGB))
    parts = _asset_parts(bundle)
    for p in bundle.prefabs:
        rot = quat_to_matrix(p.rotation_xyzw)
        for pts, tris, rgb in parts.get(p.asset, []):
            add((pts * np.asarray(p.scale)) @ rot.T + np.asarray(p.position_m), tris, rgb)
    proto_asset = {proto.id: proto.asset for proto in bundle.tree_prototypes}
    for tr in bundle.trees:
        rot = quat_to_matrix(yaw_to_unity_quat(tr.rotation_rad))
        s = np.array([tr.width_scale, tr.height_scale, tr.width_scale])
        for pts, tris, rgb in parts.get(proto_asset.get(tr.prototype, ""), []):
            add((pts * s) @ rot.T + np.asarray(tr.position_m), tris, rgb * np.asarray(tr.color_srgb))
    mesh = trimesh.Trimesh(np.concatenate(pieces_v), np.concatenate(pieces_f), process=False)
    colors = np.concatenate(pieces_c)
    cols, rows = np.meshgrid(np.arange(width_px), np.arange(height_px))
    far = 4.0 * (max(bundle.terrain.size_m) + bundle.terrain.size_m[1])
    origins = cam.unproject(cols.ravel(), rows.ravel(), np.full(cols.size, -far))
    face = face_hits(mesh, origins, cam.forward)
    img = np.ones((cols.size, 3))
    hit = face >= 0
    ambient, direct = PREVIEW_RENDER_SHADING
    lam = ambient + direct * np.abs(mesh.face_normals[face[hit]] @ LIGHT)
    img[hit] = colors[face[hit]] * lam[:, None]
    return np.rint(np.clip(img, 0, 1) * 255).astype(np.uint8).reshape(height_px, width_px, 3)
