"""Every default of the compiler, in one place. Stages take these options objects;
the CLI only fills them from its arguments."""
from __future__ import annotations

from dataclasses import dataclass, field

TEXTURE_TILE_PX = 512

# Terrain label class -> texture category. `water` is special: its surface becomes a
# water body and the bed under it gets the riverbed texture.
CLASS_TO_CATEGORY: dict[str, str] = {
    "grass": "grass",
    "rock": "rock",
    "sand": "sand",
    "snow": "snow",
    "road": "road",
    "water": "riverbed",
    "dirt": "dirt",
    "mud": "riverbed",
    "beach": "sand",
    "ice": "snow",
    "path": "road",
    "gravel": "road",
}

LAYER_METALLIC = 0.0


@dataclass
class TerrainOptions:
    """Options of the terrain stages (compile, issue 3)."""

    heightmap_resolution: int | None = None  # None: smallest 2^n+1 keeping the ground sampling
    alphamap_resolution: int | None = None  # None: heightmap resolution - 1
    occlusion_gap_factor: float = 2.5  # a gap in a depth column wider than this * level-ground spacing is occluded
    water_depth_m: float = 2.0  # lake bed depth below the water level
    shore_width_m: float = 6.0  # distance over which the bed reaches full depth
    min_water_area_m2: float = 4.0  # smaller water regions are treated as noise
    road_flatten_width_m: float = 6.0  # smoothing scale across a road
    road_edge_blend_m: float = 2.0
    splat_blend_m: float = 0.5  # soft edge between terrain layers (Gaussian sigma, meters)
    height_margin_frac: float = 0.02  # headroom above/below the height range in the RAW encoding
    fill_relax_iterations: int = 40  # smoothing iterations per pyramid level in hole filling


@dataclass
class CompileOptions:
    terrain: TerrainOptions = field(default_factory=TerrainOptions)
    textures_catalog: str | None = None  # user catalog JSON; None: the built-in library
    seed: int | None = None  # None: the scene's seed
    strict: bool = False
