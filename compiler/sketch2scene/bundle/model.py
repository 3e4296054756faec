"""The bundle model: one typed description of a compiled scene.

Every writer and exporter reads this model, never the raw inputs. Arrays hold the
exact quantized values that go to disk, so model -> files -> model is lossless:

* heights: uint16 (R, R), row 0 = south edge (z = position.z), column 0 = west edge;
  value v means y = position.y + v / 65535 * size.y.
* splat: uint8 (A, A, L), same row order as heights (row 0 = south), weights over
  the L layers sum to exactly 255 at every texel. The PNG codec flips to north-up.
* detail density: uint8 (D, D), row 0 = south, instance count per cell.

All positions are world meters in the Unity frame (X east, Y up, Z north).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

BUNDLE_FORMAT = "sketch2scene.bundle/1"
PLACEMENTS_FORMAT = "sketch2scene.placements/1"
# A tiled world (bundle/tiles.py): the terrain is a grid of tiles; every prefab and
# tree names the tile that holds it.
WORLD_FORMAT = "sketch2scene.bundle/1.1"
WORLD_PLACEMENTS_FORMAT = "sketch2scene.placements/1.1"


@dataclass
class TerrainLayer:
    """One terrain layer (Unity TerrainLayer): a tiled texture and its splat channel."""

    name: str
    category: str
    albedo: str  # bundle-relative path of the albedo PNG
    tile_size_m: tuple[float, float] = (10.0, 10.0)
    tile_offset_m: tuple[float, float] = (0.0, 0.0)
    normal: str | None = None
    normal_scale: float = 1.0
    metallic: float = 0.0
    smoothness: float = 0.1
    mean_color_srgb: tuple[float, float, float] | None = None  # 0..1, tile average


@dataclass
class Terrain:
    """The heightmap (uint16 codes: y = position_m[1] + code / 65535 * size_m[1]),
    the splat and its layers of one terrain, Unity frame, meters; row 0 = south."""

    position_m: tuple[float, float, float]
    size_m: tuple[float, float, float]
    heights: np.ndarray  # uint16 (R, R)
    splat: np.ndarray  # uint8 (A, A, L)
    layers: list[TerrainLayer]
    # Extra encodings written beside the RAW16 heightmap (HEIGHTMAP_COPY_ENCODINGS):
    # "png16" (the RAW's codes, north up) and "exr32f" (world heights in meters).
    heightmap_copies: tuple[str, ...] = ()

    @property
    def heightmap_resolution(self) -> int:
        """R, heightmap samples a side."""
        return int(self.heights.shape[0])

    @property
    def alphamap_resolution(self) -> int:
        """A, splat texels a side."""
        return int(self.splat.shape[0])

    def heights_m(self, heights: np.ndarray | None = None) -> np.ndarray:
        """World heights of the heightmap or of samples of it.

        Parameters
        ----------
        heights : ndarray of uint16, optional
            Codes, any shape; None: the whole heightmap.

        Returns
        -------
        ndarray of float64
            Heights y in meters (position_m[1] + code / 65535 * size_m[1]), the shape of
            heights ((R, R), row 0 = south, for the heightmap).
        """
        heights = self.heights if heights is None else heights
        return self.position_m[1] + heights.astype(np.float64) / 65535.0 * self.size_m[1]


@dataclass
class DetailLayer:
    """A detail prototype with its density map (Unity detail layer, instance-count mode)."""

    name: str
    category: str
    render_mode: str  # "grass_billboard" or "mesh"
    density: np.ndarray | None  # uint8 (D, D), instances per cell, 0..max_per_cell; None in a WorldSpec (tiles hold the maps)
    max_per_cell: int = 16
    texture: str | None = None  # billboard texture (grass_billboard)
    asset: str | None = None  # asset id (mesh)
    min_width_m: float = 0.5
    max_width_m: float = 1.0
    min_height_m: float = 0.4
    max_height_m: float = 0.9
    healthy_color_srgb: tuple[float, float, float] = (0.45, 0.65, 0.25)
    dry_color_srgb: tuple[float, float, float] = (0.70, 0.65, 0.35)
    noise_spread: float = 0.3

    @property
    def resolution(self) -> int:
        """D, density texels a side."""
        return int(self.density.shape[0])


@dataclass
class TreePrototype:
    """A tree species the trees name: its mesh asset and Unity's bendFactor."""

    id: str
    asset: str  # asset id
    bend_factor: float = 0.0


@dataclass
class TreeInstance:
    """One tree: its prototype, base position (meters, Unity frame), scales of the
    prototype's width and height, yaw (radians) and tint (sRGB 0..1)."""

    prototype: str
    position_m: tuple[float, float, float]
    width_scale: float = 1.0
    height_scale: float = 1.0
    rotation_rad: float = 0.0
    color_srgb: tuple[float, float, float] = (1.0, 1.0, 1.0)
    tile: tuple[int, int] | None = None  # tiled worlds: the (i, j) of the tile that holds it


@dataclass
class Prefab:
    """One placed asset (building, bridge, rock, ...): position of its base (meters,
    Unity frame), rotation quaternion, scale, footprint and the scene instance it
    came from."""

    id: str
    asset: str
    category: str
    position_m: tuple[float, float, float]
    rotation_xyzw: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    footprint_m: list[tuple[float, float]] = field(default_factory=list)  # [[x, z], ...]
    source: str | None = None  # scene instance id
    tile: tuple[int, int] | None = None  # tiled worlds: the (i, j) of the tile that holds it


@dataclass
class WaterBody:
    """A level water surface: its height and outline (meters), color and area (m^2)."""

    id: str
    level_m: float  # world y of the surface
    outline_m: list[tuple[float, float]]  # closed polygon [[x, z], ...], counter-clockwise seen from +Y
    color_srgb: tuple[float, float, float] = (0.15, 0.35, 0.45)
    area_m2: float = 0.0


@dataclass
class Asset:
    """A .glb in the bundle and its bounds in its own frame (meters)."""

    id: str
    path: str  # bundle-relative path of the .glb
    category: str
    bounds_min_m: tuple[float, float, float]
    bounds_max_m: tuple[float, float, float]


@dataclass
class Bundle:
    """The one bundle model every writer reads: terrain, details, trees, prefabs,
    water, assets, the files carried as they are (blobs) and the build report."""

    terrain: Terrain
    generator_version: str
    details: list[DetailLayer] = field(default_factory=list)
    tree_prototypes: list[TreePrototype] = field(default_factory=list)
    trees: list[TreeInstance] = field(default_factory=list)
    prefabs: list[Prefab] = field(default_factory=list)
    water: list[WaterBody] = field(default_factory=list)
    assets: list[Asset] = field(default_factory=list)
    # Opaque payloads by bundle-relative path: texture PNGs, .glb assets, previews.
    blobs: dict[str, bytes] = field(default_factory=dict)
    # Deterministic build facts (calibration, warnings, statistics); no timings.
    report: dict[str, Any] = field(default_factory=dict)
    generator_name: str = "sketch2scene"

    def crown_radius_m(self, prototype_id: str) -> float:
        """Horizontal radius in meters of a tree prototype's asset at width scale 1."""
        proto = next((p for p in self.tree_prototypes if p.id == prototype_id), None)
        asset = next((a for a in self.assets if proto is not None and a.id == proto.asset), None)
        if asset is None:
            return 2.0
        return 0.5 * max(asset.bounds_max_m[0] - asset.bounds_min_m[0], asset.bounds_max_m[2] - asset.bounds_min_m[2])
