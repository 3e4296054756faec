"""Small bundles built directly in the model, seeded: fixtures for tests, the
cross-language checks and edge cases (33 or 4097 resolution, 1 or 9 layers, no objects)."""
from __future__ import annotations

import numpy as np

from . import __version__
from .assets.gltf import box_part, glb_bytes
from .bundle.codecs import png_bytes, quantize_weights
from .bundle.model import (
    Asset,
    Bundle,
    DetailLayer,
    Prefab,
    Terrain,
    TerrainLayer,
    TreeInstance,
    TreePrototype,
    WaterBody,
)
from .frame import yaw_to_unity_quat
from .textures.catalog import default_library

_CATEGORIES = ["grass", "rock", "sand", "snow", "road", "riverbed", "dirt"]


def example_bundle(resolution: int = 65, n_layers: int = 4, n_prefabs: int = 2, n_trees: int = 12,
                   with_details: bool = True, with_water: bool = True, seed: int = 0,
                   size_m: tuple[float, float, float] = (128.0, 20.0, 96.0)) -> Bundle:
    """A valid bundle with hills, `n_layers` layers, a pond, box prefabs and trees."""
    rng = np.random.default_rng(seed)
    r = resolution
    a = max(16, r - 1)
    z, x = np.mgrid[0:r, 0:r] / (r - 1)
    heights = 0.5 + 0.25 * np.sin(2 * np.pi * x * 1.5) * np.cos(2 * np.pi * z) + 0.05 * rng.standard_normal((r, r))
    heights = np.clip(heights, 0, 1)
    zz, xx = (np.mgrid[0:a, 0:a] + 0.5) / a
    centers = rng.uniform(0, 1, size=(n_layers, 2))
    weights = np.stack([np.exp(-((xx - cx) ** 2 + (zz - cz) ** 2) * 8.0) for cx, cz in centers], axis=-1)
    tiles = default_library()
    layers, blobs = [], {}
    for k in range(n_layers):
        category = _CATEGORIES[k % len(_CATEGORIES)]
        tile = next(t for t in tiles if t.category == category)
        albedo, normal = tile.load()
        name = f"layer{k}_{category}"
        blobs[f"textures/{name}_albedo.png"] = albedo
        blobs[f"textures/{name}_normal.png"] = normal
        layers.append(TerrainLayer(name, category, f"textures/{name}_albedo.png", (tile.tile_size_m,) * 2, (0.0, 0.0),
                                   normal=f"textures/{name}_normal.png", smoothness=tile.smoothness,
                                   mean_color_srgb=tile.mean_color_srgb))
    terrain = Terrain((-size_m[0] / 2, 0.0, -size_m[2] / 2), size_m, np.rint(heights * 65535).astype(np.uint16),
                      quantize_weights(weights), layers)
    x0, _, z0 = terrain.position_m
    bundle = Bundle(terrain=terrain, generator_version=__version__, blobs=blobs,
                    report={"example": {"seed": seed}})

    heights_m = terrain.heights_m()

    def ground(px: float, pz: float) -> float:
        i = int(round((pz - z0) / size_m[2] * (r - 1)))
        j = int(round((px - x0) / size_m[0] * (r - 1)))
        return float(heights_m[i, j])

    if n_prefabs or n_trees:
        house = glb_bytes([box_part((-4, 0, -3), (4, 5, 3), (0.8, 0.7, 0.5), name="walls"),
                           box_part((-4.5, 5, -3.5), (4.5, 6, 3.5), (0.6, 0.2, 0.15), name="roof")], name="house")
        tree = glb_bytes([box_part((-0.3, 0, -0.3), (0.3, 2, 0.3), (0.4, 0.25, 0.1), name="trunk"),
                          box_part((-1.5, 2, -1.5), (1.5, 6, 1.5), (0.2, 0.5, 0.2), name="crown")], name="tree")
        blobs["assets/house.glb"] = house
        blobs["assets/tree.glb"] = tree
        bundle.assets = [Asset("house", "assets/house.glb", "building", (-4.5, 0, -3.5), (4.5, 6, 3.5)),
                         Asset("tree", "assets/tree.glb", "tree", (-1.5, 0, -1.5), (1.5, 6, 1.5))]
        bundle.tree_prototypes = [TreePrototype("tree", "tree", 0.2)]
    for k in range(n_prefabs):
        px, pz = rng.uniform(x0 + 10, x0 + size_m[0] - 10), rng.uniform(z0 + 10, z0 + size_m[2] - 10)
        yaw = float(rng.uniform(0, np.pi))
        c, s = np.cos(yaw), np.sin(yaw)
        corners = [(px + c * dx + s * dz, pz - s * dx + c * dz) for dx, dz in ((-4, -3), (4, -3), (4, 3), (-4, 3))]
        bundle.prefabs.append(Prefab(f"prefab_{k}", "house", "building", (px, ground(px, pz), pz),
                                     tuple(yaw_to_unity_quat(yaw)), (1.0, 1.0, 1.0), corners, source=str(k)))
    for k in range(n_trees):
        px, pz = rng.uniform(x0 + 2, x0 + size_m[0] - 2), rng.uniform(z0 + 2, z0 + size_m[2] - 2)
        bundle.trees.append(TreeInstance("tree", (px, ground(px, pz), pz), float(rng.uniform(0.8, 1.2)),
                                         float(rng.uniform(0.8, 1.3)), float(rng.uniform(0, 2 * np.pi)), (0.9, 1.0, 0.9)))
    if with_water:
        cx, cz = x0 + size_m[0] * 0.3, z0 + size_m[2] * 0.3
        ang = np.linspace(0, 2 * np.pi, 24, endpoint=False)
        bundle.water.append(WaterBody("water_0", 8.0, [(cx + 10 * np.cos(t), cz + 6 * np.sin(t)) for t in ang],
                                      area_m2=float(np.pi * 60)))
    if with_details:
        d = max(16, a)
        density = np.clip(rng.poisson(3.0, size=(d, d)), 0, 16).astype(np.uint8)
        blade = np.zeros((64, 32, 4), np.uint8)
        blade[8:, 12:20] = (90, 160, 60, 255)
        blobs["textures/detail_grass.png"] = png_bytes(blade, "RGBA")
        bundle.details.append(DetailLayer("grass", "grass", "grass_billboard", density, texture="textures/detail_grass.png"))
    return bundle
