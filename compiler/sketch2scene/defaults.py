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
    road_flatten_width_m: float = 3.0  # smoothing scale across a road (Gaussian sigma = half of it)
    road_edge_blend_m: float = 1.5
    splat_blend_m: float = 0.5  # soft edge between terrain layers (Gaussian sigma, meters)
    height_margin_frac: float = 0.02  # headroom above/below the height range in the RAW encoding
    fill_relax_iterations: int = 40  # smoothing iterations per pyramid level in hole filling


@dataclass
class CompileOptions:
    terrain: TerrainOptions = field(default_factory=TerrainOptions)
    objects: "ObjectOptions" = field(default_factory=lambda: ObjectOptions())
    textures_catalog: str | None = None  # user catalog JSON; None: the built-in library
    seed: int | None = None  # None: the scene's seed
    strict: bool = False


# Object category -> what it becomes. kind: "prefab" (with an archetype of the
# procedural library), "tree" (with a species), "detail" (a detail prototype name)
# or "skip". Unknown categories become generic props. Users override entries with
# `--categories MAP.json` ({"category": {"kind": ..., ...}}).
CATEGORY_MAP: dict[str, dict[str, str]] = {
    **{c: {"kind": "prefab", "archetype": "building"} for c in
       ("building", "house", "castle", "tower", "shop", "barn", "church", "hut", "cabin", "temple", "windmill")},
    "bridge": {"kind": "prefab", "archetype": "bridge"},
    **{c: {"kind": "prefab", "archetype": "rock"} for c in ("rock", "boulder", "stone")},
    **{c: {"kind": "prefab", "archetype": c} for c in ("boat", "fence", "umbrella", "animal")},
    **{c: {"kind": "prefab", "archetype": "animal"} for c in ("cow", "horse", "sheep", "deer")},
    "unknown": {"kind": "prefab", "archetype": "prop"},
    **{c: {"kind": "tree", "species": "broadleaf"} for c in ("tree", "oak", "broadleaf", "maple")},
    **{c: {"kind": "tree", "species": "conifer"} for c in ("pine", "conifer", "fir", "spruce")},
    "palm": {"kind": "tree", "species": "palm"},
    **{c: {"kind": "detail", "detail": "grass"} for c in ("grass", "bush", "shrub")},
    "flower": {"kind": "detail", "detail": "flowers"},
    **{c: {"kind": "skip"} for c in ("person", "bird", "cloud", "sky")},
}
DEFAULT_CATEGORY = {"kind": "prefab", "archetype": "prop"}


@dataclass(frozen=True)
class DetailRule:
    """A detail prototype scattered on terrain layers of some categories."""

    name: str
    render_mode: str  # "grass_billboard" or "mesh"
    on_categories: tuple[str, ...]
    per_m2: float  # instances per square meter at full layer weight
    min_width_m: float
    max_width_m: float
    min_height_m: float
    max_height_m: float


DETAIL_RULES: tuple[DetailRule, ...] = (
    DetailRule("grass", "grass_billboard", ("grass",), 4.0, 0.4, 0.8, 0.3, 0.7),
    DetailRule("flowers", "grass_billboard", ("grass",), 0.25, 0.3, 0.5, 0.3, 0.5),
    DetailRule("pebbles", "mesh", ("rock", "sand"), 0.15, 0.6, 1.2, 0.6, 1.2),
)
# Detail layers are never placed where these categories carry weight.
DETAIL_EXCLUDED_CATEGORIES = ("road", "riverbed")
DETAIL_MAX_RESOLUTION = 1024
DETAIL_MAX_PER_CELL = 16


@dataclass
class ObjectOptions:
    categories_path: str | None = None
    assets_catalog: str | None = None
    min_mask_px: int = 12  # smaller instances are reported, not placed
    bridge_clearance_m: float = 1.0
