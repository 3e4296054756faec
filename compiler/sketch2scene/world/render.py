"""A world seen by an orthographic camera, by real ray casting (trimesh + Embree):
the shaded image, the metric depth, the terrain labels and the object masks.

The camera is written out from the scene-format formulas directly (scene format v1:
forward, right and up from azimuth and elevation), not imported from the compiler.
"""
from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from PIL import Image

from .model import CLASS_COLORS, CLASSES, World, WorldObject
from .raycast import cast

KIND_TERRAIN, KIND_WATER, KIND_SKIRT = -1, -2, -3
SKIRT_DROP_M = 10.0  # the diorama's side walls reach this far below the lowest ground
BOX_SINK_M = 2.0  # a box extends this far into the ground (no gap under it on a slope)
HEADROOM_M = 16.0  # the framed view keeps this much sky above the highest ground
LIGHT = (-0.4, 0.8, 0.45)  # toward the light, unnormalised
SKIRT_COLOR = (0.42, 0.33, 0.25)


@dataclass(frozen=True)
class View:
    """An orthographic camera of scene format v1: pixel (row, col) looks along
    forward from center + ((col + 0.5) - W/2) * s * right + (H/2 - (row + 0.5)) * s * up."""

    azimuth_deg: float
    elevation_deg: float
    pixel_size_m: float  # s
    center_m: tuple[float, float, float]
    width_px: int
    height_px: int


@dataclass
class Rendering:
    """What one view of a world shows."""

    view: View
    depth_m: np.ndarray  # float64 (H, W): terrain depth along forward from the center plane, NaN = none
    labels: np.ndarray  # uint8 (H, W): class index of the terrain or water seen under any object, 255 = none
    kinds: np.ndarray  # int64 (H, W): object id > 0, KIND_TERRAIN, KIND_WATER, KIND_SKIRT, 0 = background
    basemap: np.ndarray  # uint8 (H, W, 3) sRGB: the terrain alone
    image: np.ndarray  # uint8 (H, W, 3) sRGB: terrain and objects


def camera_vectors(az: float, el: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The orthographic camera's axes for an azimuth and an elevation.

    Parameters
    ----------
    az : float
        Heading about +Y in radians, from +z (north) toward +x (east).
    el : float
        Elevation below the horizon in radians (the camera looks down).

    Returns
    -------
    forward, right, up : (3,) float64
        Unit vectors in the Unity frame (x east, y up, z north): forward =
        (sin az cos el, -sin el, cos az cos el), right horizontal.
    """
    f = np.array([math.sin(az) * math.cos(el), -math.sin(el), math.cos(az) * math.cos(el)])
    r = np.array([math.cos(az), 0.0, -math.sin(az)])
    u = np.array([math.sin(az) * math.sin(el), math.cos(el), math.cos(az) * math.sin(el)])
    return f, r, u


def terrain_mesh(world: World) -> trimesh.Trimesh:
    """The height grid as two triangles per cell (vertices at the grid points)."""
    g = world.heights_m.shape[0]
    xs = world.x0_m + np.arange(g) * world.cell_m
    zs = world.z0_m + np.arange(g) * world.cell_m
    X, Z = np.meshgrid(xs, zs)
    verts = np.stack([X, world.heights_m, Z], axis=-1).reshape(-1, 3)
    idx = np.arange(g * g).reshape(g, g)
    a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, :-1], idx[1:, 1:]
    faces = np.concatenate([np.stack([a, c, b], -1).reshape(-1, 3), np.stack([b, c, d], -1).reshape(-1, 3)])
    return trimesh.Trimesh(verts, faces, process=False)


def _skirt_mesh(world: World) -> trimesh.Trimesh:
    """Vertical walls around the terrain down to a floor, as the sides of an
    isometric diorama: rays must not slip under the terrain's edge."""
    g = world.heights_m.shape[0]
    floor = float(world.heights_m.min()) - SKIRT_DROP_M
    xs = world.x0_m + np.arange(g) * world.cell_m
    zs = world.z0_m + np.arange(g) * world.cell_m
    h = world.heights_m
    edges = [np.stack([xs, h[0], np.full(g, zs[0])], -1), np.stack([np.full(g, xs[-1]), h[:, -1], zs], -1),
             np.stack([xs[::-1], h[-1, ::-1], np.full(g, zs[-1])], -1), np.stack([np.full(g, xs[0]), h[::-1, 0], zs[::-1]], -1)]
    top = np.concatenate(edges)
    bottom = top.copy()
    bottom[:, 1] = floor
    n = len(top)
    verts = np.concatenate([top, bottom])
    i = np.arange(n)
    j = (i + 1) % n
    faces = np.concatenate([np.stack([i, j, i + n], -1), np.stack([j, j + n, i + n], -1)])
    return trimesh.Trimesh(verts, faces, process=False)


@dataclass(frozen=True)
class Mesh:
    """Triangles as the ray caster reads them: vertices (V, 3) m, faces (F, 3) int."""

    vertices: np.ndarray
    faces: np.ndarray


_UP = trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0])  # trimesh's z axis -> +y


@functools.lru_cache(maxsize=None)
def _unit_part(kind: str) -> Mesh:
    """Unit cylinder (8 sections), cone (12) or icosphere (2 subdivisions): a tree's
    parts are these, scaled and moved (the same floats trimesh.creation gives at size)."""
    m = {"cylinder": lambda: trimesh.creation.cylinder(radius=1.0, height=1.0, sections=8),
         "cone": lambda: trimesh.creation.cone(radius=1.0, height=1.0, sections=12),
         "sphere": lambda: trimesh.creation.icosphere(subdivisions=2, radius=1.0)}[kind]()
    return Mesh(np.array(m.vertices), np.array(m.faces))


def _upright(kind: str, radius: float, height: float, at) -> np.ndarray:
    """Vertices of a unit cylinder or cone scaled to radius and height, turned upright, moved to at."""
    v = _unit_part(kind).vertices * (radius, radius, height)
    return trimesh.transformations.transform_points(v, _UP) + np.asarray(at, dtype=np.float64)


def _box_mesh(obj: WorldObject) -> Mesh:
    x, y, z = obj.position_m
    w, d = obj.size_m
    sink = BOX_SINK_M if obj.shape == "box" else 0.0  # a deck floats
    box = trimesh.creation.box((w, obj.height_m + sink, d))
    # trimesh is right-handed in math terms; build the rotation from the same
    # corner formula as the footprint: local x -> (cos, -sin), local z -> (sin, cos).
    c, s = math.cos(obj.yaw_rad), math.sin(obj.yaw_rad)
    m = np.eye(4)
    m[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    m[:3, 3] = (x, y + (obj.height_m - sink) / 2, z)
    box.apply_transform(m)
    return Mesh(np.array(box.vertices), np.array(box.faces))


def _tree_mesh(obj: WorldObject) -> Mesh:
    x, y, z = obj.position_m
    crown_r = obj.size_m[0] / 2
    trunk_h = obj.height_m * (0.7 if obj.crown == "palm" else 0.35)
    trunk = _upright("cylinder", 0.35, trunk_h + 1.0, (x, y + (trunk_h - 1.0) / 2, z))
    if obj.crown in ("round", "palm"):  # a round crown filling the height above the trunk
        crown_h = obj.height_m - trunk_h
        sphere = _unit_part("sphere")
        crown, crown_faces = sphere.vertices * (crown_r, crown_h / 2, crown_r) + (x, y + trunk_h + crown_h / 2, z), sphere.faces
    else:
        crown, crown_faces = _upright("cone", crown_r, obj.height_m - trunk_h, (x, y + trunk_h, z)), _unit_part("cone").faces
    return Mesh(np.concatenate([trunk, crown]), np.concatenate([_unit_part("cylinder").faces, crown_faces + len(trunk)]))


def object_mesh(obj: WorldObject) -> Mesh:
    """The object's shape in world coordinates (meters)."""
    return _box_mesh(obj) if obj.shape in ("box", "deck") else _tree_mesh(obj)


def scene_meshes(world: World) -> tuple[list, list]:
    """([(mesh, kind)] of the ground: terrain, skirt, water plane; [(mesh, id)] of the objects)."""
    size = world.options.terrain_size_m
    base = [(terrain_mesh(world), KIND_TERRAIN), (_skirt_mesh(world), KIND_SKIRT)]
    if world.water_level_m is not None:
        lv = world.water_level_m
        x0, z0 = world.x0_m, world.z0_m
        base.append((trimesh.Trimesh([[x0, lv, z0], [x0 + size, lv, z0], [x0 + size, lv, z0 + size], [x0, lv, z0 + size]],
                                     [[0, 2, 1], [0, 3, 2]], process=False), KIND_WATER))
    return base, [(object_mesh(o), o.id) for o in world.objects]


def _far_m(world: World) -> float:
    """How far behind the center plane rays start: beyond anything in view."""
    return 4.0 * (world.options.terrain_size_m + world.options.relief_m + float(np.ptp(world.heights_m)))


def _origins(center, r, u, f, s: float, w_px: int, h_px: int, far: float) -> np.ndarray:
    cols, rows = np.meshgrid(np.arange(w_px), np.arange(h_px))
    x_off = ((cols + 0.5) - w_px / 2) * s
    y_off = (h_px / 2 - (rows + 0.5)) * s
    return (np.asarray(center) + x_off[..., None] * r + y_off[..., None] * u - far * f).reshape(-1, 3)


def _ground_labels(world: World, origins, f, t_base, k_base) -> np.ndarray:
    hit = origins + np.nan_to_num(t_base)[:, None] * f
    labels = np.full(len(origins), 255, np.uint8)
    on_terrain = k_base == KIND_TERRAIN
    labels[on_terrain] = world.label_at(hit[on_terrain, 0], hit[on_terrain, 2])
    labels[k_base == KIND_WATER] = CLASSES.index("water")
    return labels


def _shade(world: World, kinds, normals, labels, shape_hw, seed: int) -> np.ndarray:
    """Lambert-shaded sRGB uint8 (H, W, 3) with a little grain, white background."""
    h_px, w_px = shape_hw
    light = np.array(LIGHT)
    light /= np.linalg.norm(light)
    palette = np.array([CLASS_COLORS[c] for c in CLASSES] + [(1, 1, 1)])
    grain = 1.0 + 0.06 * np.random.default_rng(seed + 17).standard_normal(h_px * w_px)
    col = palette[np.where(labels.reshape(-1) == 255, len(CLASSES), labels.reshape(-1))].copy()
    if world.objects:  # each object's pixels take its color (ids index a table)
        table = np.zeros((max(o.id for o in world.objects) + 1, 3))
        for o in world.objects:
            table[o.id] = o.color
        on = (kinds > 0) & (kinds < len(table))
        col[on] = table[kinds[on]]
    lam = 0.45 + 0.55 * np.clip(np.abs(normals @ light), 0, 1)
    img = np.clip(col * (lam * grain)[:, None], 0, 1)
    img[kinds == 0] = (1.0, 1.0, 1.0)
    img[kinds == KIND_SKIRT] = np.array(SKIRT_COLOR)[None] * lam[kinds == KIND_SKIRT, None]
    return np.rint(img * 255).astype(np.uint8).reshape(h_px, w_px, 3)


def frame_view(world: World, base_meshes: list | None = None) -> View:
    """The view of the world's options (azimuth, elevation, image width) that shows
    the whole terrain square with its objects: centered where the ray through the
    terrain's middle meets the ground."""
    opts = world.options
    f, r, u = camera_vectors(math.radians(opts.azimuth_deg), math.radians(opts.elevation_deg))
    size = opts.terrain_size_m
    base_meshes = base_meshes if base_meshes is not None else scene_meshes(world)[0]
    mid = np.array([world.x0_m + size / 2, float(world.height_at(world.x0_m + size / 2, world.z0_m + size / 2)), world.z0_m + size / 2])
    far = _far_m(world)
    t_c, _, _ = cast(base_meshes, (mid - far * f)[None], f)
    # mid lies on the ground, so the first hit is at it or nearer; a ray through a
    # mesh vertex can slip between its triangles and report a farther one.
    center = mid - far * f + (min(float(t_c[0]), far) if np.isfinite(t_c[0]) else far) * f
    top = max(float(world.heights_m.max()) + HEADROOM_M, max((o.position_m[1] + o.height_m + 1.0 for o in world.objects), default=0.0))
    corners = np.array([[world.x0_m + dx, y, world.z0_m + dz] for dx in (0, size) for dz in (0, size)
                        for y in (float(world.heights_m.min()), top)])
    rel = corners - center
    w_px = opts.size_px
    s = 2.0 * np.abs(rel @ r).max() / w_px * 1.02
    h_px = int(2 * math.ceil(np.abs(rel @ u).max() / s) + 4)
    return View(opts.azimuth_deg, opts.elevation_deg, float(s), tuple(float(v) for v in center), w_px, h_px)


def render(world: World, view: View | None = None) -> Rendering:
    """Everything a scene folder holds of the world seen by one view.

    Parameters
    ----------
    world : World
    view : View, optional
        The orthographic camera; None: frame_view (the whole terrain, options.size_px wide).

    Returns
    -------
    Rendering
        Two ray casts of H x W pixels: the ground alone (depth_m float64 (H, W)
        meters, labels uint8 (H, W), basemap uint8 (H, W, 3) sRGB) and with the
        objects (kinds int64 (H, W), image uint8 (H, W, 3) sRGB).
    """
    base_meshes, obj_meshes = scene_meshes(world)
    view = view or frame_view(world, base_meshes)
    f, r, u = camera_vectors(math.radians(view.azimuth_deg), math.radians(view.elevation_deg))
    far = _far_m(world)
    h_px, w_px = view.height_px, view.width_px
    origins = _origins(view.center_m, r, u, f, view.pixel_size_m, w_px, h_px, far)
    t_base, k_base, n_base = cast(base_meshes, origins, f)
    t_ref, k_ref, n_ref = cast(base_meshes + obj_meshes, origins, f) if obj_meshes else (t_base, k_base, n_base)
    labels = _ground_labels(world, origins, f, t_base, k_base)
    seed = world.options.seed
    return Rendering(view, (t_base - far).reshape(h_px, w_px), labels.reshape(h_px, w_px), k_ref.reshape(h_px, w_px),
                     _shade(world, k_base, n_base, labels, (h_px, w_px), seed),
                     _shade(world, k_ref, n_ref, labels, (h_px, w_px), seed))


def coarser(world: World, step: int) -> World:
    """The world on every step-th grid vertex (step divides G - 1), same objects."""
    if step <= 1:
        return world
    g = world.heights_m.shape[0]
    if (g - 1) % step:
        raise ValueError(f"grid step {step} does not divide {g - 1} cells")
    return World(world.options, world.x0_m, world.z0_m, world.heights_m[::step, ::step], world.labels[::step, ::step],
                 world.water_level_m, world.objects, world.features)


def render_image(world: World, view: View | None = None, grid_step: int = 1) -> np.ndarray:
    """The shaded image alone, in one cast.

    Where the first hit is ground, the ground-only cast would hit the same face, so
    the image is the one `render` makes.

    Parameters
    ----------
    world : World
    view : View, optional
        The orthographic camera; None: frame_view (the whole terrain).
    grid_step : int
        > 1 draws the terrain from every grid_step-th vertex (a preview whose pixels
        are wider than that many cells), its classes still from every vertex; it must
        divide G - 1.

    Returns
    -------
    (H, W, 3) uint8
        sRGB, H x W = view.height_px x view.width_px.
    """
    base_meshes, obj_meshes = scene_meshes(coarser(world, grid_step))
    view = view or frame_view(world, base_meshes)
    f, r, u = camera_vectors(math.radians(view.azimuth_deg), math.radians(view.elevation_deg))
    far = _far_m(world)
    origins = _origins(view.center_m, r, u, f, view.pixel_size_m, view.width_px, view.height_px, far)
    t, kinds, normals = cast(base_meshes + obj_meshes, origins, f)
    labels = _ground_labels(world, origins, f, t, kinds)
    return _shade(world, kinds, normals, labels, (view.height_px, view.width_px), world.options.seed)


def render_view(world: World, azimuth_deg: float, elevation_deg: float, pixel_size_m: float,
                center_m, width_px: int, height_px: int) -> np.ndarray:
    """The world seen by a given orthographic camera.

    Parameters
    ----------
    world : World
    azimuth_deg : float
        Heading about +Y in degrees, from +z toward +x.
    elevation_deg : float
        Elevation below the horizon, degrees.
    pixel_size_m : float
        Side of a pixel on the image plane, meters.
    center_m : sequence of 3 float
        The image center's world point, meters, Unity frame.
    width_px, height_px : int
        The image's size W, H.

    Returns
    -------
    (H, W, 3) uint8
        sRGB.
    """
    view = View(azimuth_deg, elevation_deg, pixel_size_m, tuple(float(v) for v in center_m), width_px, height_px)
    return render_image(world, view)


def instances(kinds: np.ndarray, world: World) -> list[dict]:
    """objects.json instances of the objects seen in a rendering.

    Parameters
    ----------
    kinds : ndarray, int (H, W)
        What each pixel shows (`Rendering.kinds`): an object's id where one is seen.
    world : World

    Returns
    -------
    list of dict
        One instance per object seen: id, category, score 1, bbox [x, y, w, h] px
        and the mask as compressed COCO RLE (pycocotools' encoding, column-major).
    """
    import pycocotools.mask as cocomask

    out = []
    h, w = kinds.shape
    for o in world.objects:
        mask = kinds == o.id
        if not mask.any():
            continue
        ys, xs = np.nonzero(mask)
        out.append({"id": str(o.id), "category": o.category, "score": 1.0,
                    "bbox": [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)],
                    "segmentation": {"size": [h, w], "counts": _rle_counts(cocomask, mask)}})
    return out


def _rle_counts(cocomask, mask: np.ndarray) -> str:
    """pycocotools' compressed RLE counts of a bool (H, W) mask, as JSON text."""
    return cocomask.encode(np.asfortranarray(mask, dtype=np.uint8))["counts"].decode("ascii")


def write_metric_exr(out_dir: Path, depth_m: np.ndarray) -> dict:
    """Write depth.exr (float32 channel Z, ZIP compression) of a metric depth.

    Parameters
    ----------
    out_dir : Path
        The scene folder.
    depth_m : (H, W) float
        Depth along the camera's forward in meters, NaN where nothing is seen.

    Returns
    -------
    dict
        Its scene.json entry: {"kind": "metric", "path": "depth.exr"}.
    """
    import OpenEXR

    exr = OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, {"Z": depth_m.astype(np.float32)})
    exr.write(str(Path(out_dir) / "depth.exr"))
    return {"kind": "metric", "path": "depth.exr"}


def write_scene(world: World, out_dir: Path, prompt: str, rendering: Rendering | None = None,
                depth_doc: dict | None = None) -> dict:
    """Write a scene folder (scene.json, image.png, basemap.png, terrain_labels.png,
    objects.json and, unless depth_doc says the depth file is written already, a
    metric depth.exr); returns the scene document."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rendering = rendering or render(world)
    view = rendering.view
    Image.fromarray(rendering.basemap).save(out_dir / "basemap.png")
    Image.fromarray(rendering.image).save(out_dir / "image.png")
    Image.fromarray(rendering.labels, mode="L").save(out_dir / "terrain_labels.png")
    depth_doc = depth_doc if depth_doc is not None else write_metric_exr(out_dir, rendering.depth_m)
    (out_dir / "objects.json").write_text(json.dumps({"instances": instances(rendering.kinds, world)}))
    size = world.options.terrain_size_m
    doc = {
        "format": "sketch2scene.scene/1",
        "camera": {"projection": "orthographic", "azimuth_deg": view.azimuth_deg, "elevation_deg": view.elevation_deg,
                   "pixel_size_m": view.pixel_size_m, "center_m": list(view.center_m)},
        "images": {"reference": "image.png", "basemap": "basemap.png"},
        "depth": depth_doc,
        "terrain_labels": {"path": "terrain_labels.png", "classes": CLASSES},
        "objects": {"path": "objects.json"},
        "terrain": {"size_m": [size, size]},
        "prompt": prompt,
        "seed": world.options.seed,
    }
    (out_dir / "scene.json").write_text(json.dumps(doc, indent=2))
    return doc


def hidden_ground(world: World, azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """Terrain grid vertices that no camera ray reaches: the ray from the vertex back towards the
    camera meets the terrain.

    Objects are ignored; water vertices count by their bed.

    Parameters
    ----------
    world : World
    azimuth_deg : float
        The camera's heading about +Y in degrees, from +z toward +x.
    elevation_deg : float
        The camera's elevation below the horizon, degrees.

    Returns
    -------
    (G, G) bool
        True where the vertex is hidden; row 0 = south, column 0 = west.
    """
    f, _, _ = camera_vectors(math.radians(azimuth_deg), math.radians(elevation_deg))
    g = world.heights_m.shape[0]
    xs = world.x0_m + np.arange(g) * world.cell_m
    zs = world.z0_m + np.arange(g) * world.cell_m
    X, Z = np.meshgrid(xs, zs)
    # Start a little off the surface (1 cm up, along the ray) so the vertex's own faces do not count.
    origins = np.stack([X, world.heights_m + 0.01, Z], -1).reshape(-1, 3) - 0.05 * f
    t, _, _ = cast([(terrain_mesh(world), KIND_TERRAIN)], origins, -f)
    return np.isfinite(t).reshape(g, g)
