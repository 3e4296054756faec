"""Every default of the compiler, in one place. Stages take these options objects;
the CLI only fills them from its arguments.

The generators of ground truth keep theirs beside them (synth.world.SynthOptions,
synth.rugged.RuggedOptions, synth.monocular.MonocularOptions): the yardstick does
not move when the compiler's defaults do."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

TEXTURE_TILE_PX = 512
# The texture library (textures/): a tile's mean color, which picks the tile closest
# to a layer's basemap color, is that of the default tile generated this many texels
# a side (its noise is scale-free) or of a user tile resized to this many.
TEXTURE_MEAN_DEFAULT_PX = 128
TEXTURE_MEAN_USER_PX = 64
TEXTURE_DEFAULT_SMOOTHNESS = 0.1  # a user tile's smoothness when the catalog gives none (schemas/texture-catalog)
# A default tile's albedo: its two colors mixed by this share of smooth noise plus
# the rest of the category's pattern, then shaded by (a + b * the pattern).
TEXTURE_MIX_NOISE = 0.55
TEXTURE_MIX_PATTERN = 0.45
TEXTURE_PATTERN_SHADE = (0.85, 0.3)
TEXTURE_NORMAL_SLOPE_DIV = 64.0  # normal maps' strength is per 1/this of the tile's side, whatever its texels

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
    """Options of the terrain stages (`sketch2scene compile`)."""

    heightmap_resolution: int | None = None  # None: smallest 2^n+1 keeping the ground sampling
    alphamap_resolution: int | None = None  # None: heightmap resolution - 1
    # A gap in a depth column wider than this * level-ground spacing is occluded (filled
    # as a thin plate); narrower ones are bridged linearly. 4 beat 2.5 on the heightmap
    # RMSE of 13 of 14 synthetic worlds at 512-2048 px (bench/gap_sweep.py).
    occlusion_gap_factor: float = 4.0
    water_depth_m: float = 2.0  # lake bed depth below the water level
    shore_width_m: float = 6.0  # distance over which the bed reaches full depth
    # Land within this distance of water follows the water surface's measured
    # departure from level (a depth warp, or a sloping river that the bed makes
    # level), fading to none: else the bank stands as a step over the carved shore.
    shore_blend_m: float = 24.0
    min_water_area_m2: float = 4.0  # smaller water regions are treated as noise
    road_flatten_width_m: float = 3.0  # smoothing scale across a road (Gaussian sigma = half of it)
    road_edge_blend_m: float = 1.5  # feather joining a flattened road to its verges
    splat_blend_m: float = 0.5  # soft edge between terrain layers (Gaussian sigma, meters)
    height_margin_frac: float = 0.02  # headroom above/below the height range in the RAW encoding
    fill_relax_iterations: int = 40  # smoothing iterations per pyramid level in hole filling
    # Hidden ground: "valley" (below the line of sight, a valley prior under it),
    # "bound" (the smooth fill, cut at the line of sight) or "none" (the smooth fill).
    hidden_prior: str = "valley"
    # The valley's far side falls at this quantile of the visible slopes steeper than
    # the view ray: the median was too deep where sea cliffs are most of them.
    back_slope_quantile: float = 0.35
    # Gaussian sigma (grid cells) blending the valley prior across image columns:
    # each column has its own crest, and columns blended over fewer cells show as
    # streaks along the lines of sight (and the hidden ground is no more accurate).
    hidden_blend_cells: float = 8.0
    # Grid cells over which the valley's depth eases in from the visible ground (a
    # smoothstep of the distance to it), so the seam shows no step.
    hidden_seam_cells: float = 8.0
    calibration: "CalibrationOptions" = field(default_factory=lambda: CalibrationOptions())  # affine depth and disparity
    # (x0, z0, size_x, size_z) meters: the terrain's extent fixed from outside (a
    # world's tile, placed by the world's grid); None: around the reprojected points.
    extent_m: tuple[float, float, float, float] | None = None


@dataclass
class CalibrationOptions:
    """How affine depth and disparity are calibrated (terrain.calibrate)."""

    max_rel_sigma: float = 0.10  # a cue (or their combination) more uncertain than this refuses the scene
    warn_rel_sigma: float = 0.03  # above this the build report warns (S2S-W105; an error with --strict)
    refuse_rel_sigma: float = 0.5  # a combined scale more uncertain than this (1 sigma) refuses the scene (S2S-E116): no calibration
    warn_offset_rel: float = 0.01  # warn (S2S-W105) when the center offset may be off by more than this share of the depth range
    water_bodies_gain: float = 3.0  # the disparity shift takes each water body its own level where that fits this many times better than one level
    disagree_rel: float = 0.05  # strong cues further apart than this (and disagree_sigmas) refuse the scene
    disagree_sigmas: float = 3.0  # (see disagree_rel) their combined 1-sigma uncertainties
    min_edge_columns: int = 32  # image columns whose lowest terrain pixel is a tile edge
    max_edge_spread_px: float = 3.0  # tile-edge fit residual limit, in level-ground pixel spacings
    min_water_pixels: int = 400  # a water body smaller than this (pixels) gives no water-plane sample
    water_erode_px: int = 2  # water masks are eroded by this many pixels first (shore pixels mix land into the water's depth)
    prior_rel_sigma: float = 0.5  # the level-ground prior's assumed uncertainty: weak on real relief
    min_rel_sigma: float = 0.002  # floor of a cue's uncertainty (the jackknife can be overconfident)
    jackknife_blocks: int = 8  # blocks of a cue's samples left out in turn for its uncertainty
    max_cue_samples: int = 20000  # water pixels per fit (a regular subsample beyond)
    smooth_block_px: int = 16  # blocks (pixels a side) whose mean residual shows a smooth depth warp in a cue
    # A warp as long as a cue bends it less than it tilts it, and the tilt is what the
    # fit takes for scale: the block residual's share times this is the scale error
    # reported (the noisy monocular model of synth.monocular needs about 3 to be covered).
    smooth_gain: float = 3.0


# The calibration's fits (terrain/calibrate.py):
CALIB_IRLS_ITERATIONS = 12  # robust fits reweight at most this many times ...
CALIB_TUKEY_C = 4.685  # ... with Tukey's biweight cut at this many MAD sigmas (95% efficiency on Gaussian noise)
CALIB_BODY_MIN_DIV = 4  # a water body of at least min_water_pixels / this counts once the water as a whole has min_water_pixels
CALIB_SMOOTH_MIN_INLIERS = 16  # fewer residuals inside CALIB_SMOOTH_INLIER_SPREADS: no smooth-warp term ...
CALIB_SMOOTH_MIN_BLOCK_SAMPLES = 4  # ... and blocks of fewer samples than this are left out ...
CALIB_SMOOTH_MIN_BLOCKS = 4  # ... and fewer blocks than this give none either
CALIB_PRIOR_MIN_PAIRS = 16  # the level-ground prior needs this many vertical pixel pairs
CALIB_SHIFT_LOG_GRID = (-6.0, 8.0, 29)  # disparity shift search: log of its distance below min p, in units of p's range (linspace arguments)
CALIB_WALL_STEP_RANGE = (0.5, 2.0)  # a side wall's pixel-to-pixel depth step lies within these multiples of s * tan(e)
CALIB_WALL_MIN_PIXELS = 64  # the walls give the tile's middle with this many wall pixels ...
CALIB_WALL_MIN_SIDE_PIXELS = 32  # ... and this many on each side of the near corner
CALIB_WALL_SHIFT_MIN_PIXELS = 256  # the walls fit the disparity shift with this many wall pixels (and the above on each side) ...
CALIB_WALL_SHIFT_SAMPLES = 2500  # ... a regular subsample of at most this many (the shift's search fits them hundreds of times)
CALIB_WALL_CUE_SAMPLES = 4000  # the tile_walls scale cue fits a regular subsample of at most this many wall pixels
CALIB_WALL_SIDE_ROUNDS = 3  # the two wall planes' fit splits the pixels at their meeting point this many times
CALIB_EDGE_MIN_POINTS = 8  # the near boundary's fit of the tile's middle needs this many boundary pixels ...
CALIB_EDGE_TAN_RANGE = (0.2, 5.0)  # ... an azimuth whose tan(b) lies inside this (else an edge faces the camera) ...
CALIB_EDGE_SYMMETRY = 0.02  # ... and the terrain's outermost columns centred in the image within this share of their span
CALIB_CENTER_NEAREST_PX = 16  # the center depth is the median of this many valid pixels nearest to the center when its 4 are not all terrain
CALIB_CENTER_JUMP_GAIN = 4.0  # a gap between the center's depths this many times the rest of their spread is an occlusion edge
CALIB_CENTER_SPREAD_STEPS = 4.0  # their spread beyond this many level-ground row steps (s cot e) makes the offset uncertain
# A monocular model smooths depth across an occlusion edge over a few pixels, which pulls
# the center's own pixels towards each other: the depths within this many pixels of the
# center bound where the ray may meet the ground.
CALIB_CENTER_REACH_PX = 4
CALIB_CENTER_EDGE_STEPS = 3.0  # a step between two center pixels this many times the far steps on its line is an occlusion edge ...
CALIB_CENTER_GAP_LEVELS = 4.0  # ... and over this many level-ground row steps (s cot e)
# The tile edges' corner search (_fit_edges): a scan of this many corner offsets across the
# boundary (this many within this many scan steps of a hint), then golden-section
# refinement for this many iterations (without, with a hint).
CALIB_CORNER_SCAN = 49
CALIB_CORNER_HINT_SCAN = 9
CALIB_CORNER_HINT_STEPS = 2
CALIB_CORNER_REFINE = (20, 10)
# The disparity shift's refinement around the best of CALIB_SHIFT_LOG_GRID: with the
# edges alone a dense scan of this many points, a parabola through its lowest quantile
# (when at least this many points); with water this many golden-section iterations.
CALIB_SHIFT_DENSE = 41
CALIB_SHIFT_FIT_QUANTILE = 0.25
CALIB_SHIFT_FIT_MIN_POINTS = 5
CALIB_SHIFT_REFINE = 20
# Robust cuts of the calibration's cues, in robust spreads (1.4826 MAD) or sigmas:
CALIB_SMOOTH_INLIER_SPREADS = 3.0  # the smooth-warp term leaves out residuals beyond this many spreads (what the fit rejects)
CALIB_SIDE_SIGMAS = 3.0  # an occlusion edge's side within this many sigmas of the tile's middle is the middle's side
CALIB_WALL_PLANE_SPREADS = 3.0  # a wall pixel within this many spreads of its plane is the wall's own ...
CALIB_WALL_PLANE_MIN_PX = 0.25  # ... or within this share of a pixel, whichever is wider
CALIB_WALL_CORNER_GAP_PX = 3  # wall pixels this many pixels either side of the near corner are left out of both planes
CALIB_EDGE_ROWS_ABOVE = 3  # a near-boundary pixel needs this many terrain rows above it (its step is read from them)
CALIB_EDGE_STEP_MAX_ROWS = 4.0  # the boundary's own step is clipped at this many rows of level ground (s / sin e)

# The terrain's finishing stages (terrain/water.py, roads.py, splat.py, labels.py, grid.py):
# `compile` picks the smallest 2^n+1 heightmap in this range keeping the image's ground sampling.
HEIGHTMAP_RESOLUTION_MIN = 33
HEIGHTMAP_RESOLUTION_MAX = 4097
WATER_LEVEL_ERODE_CELLS = 2  # a body's level is the median of its vertices this many cells inside the shore ...
WATER_LEVEL_MIN_VERTICES = 8  # ... when at least this many (else of all its vertices), and of the visible ones among them when this many
WATER_WARP_SMOOTH_M = 8.0  # Gaussian sigma over which a water surface's departure from level is averaged (pixel noise out)
WATER_WARP_SUPPORT = 0.2  # ... and its average counts fully where this share of the Gaussian's weight is on seen water
WATER_WARP_SHORE_M = 2.5  # a water surface's departure from level is read this far inside its shore and more
WATER_WARP_COARSE_SIGMA = 4.0  # the average is fitted on a grid coarse enough that its sigma spans this many cells
WATER_BED_BELOW_LEVEL_M = 0.05  # even at the shore the bed lies this much below the level (no ground pokes through the surface)
WATER_OUTLINE_TOLERANCE_CELLS = 0.5  # a water outline is simplified (Douglas-Peucker) within this many cells
ROAD_MIN_SIGMA_CELLS = 0.5  # the road smoothing's Gaussian sigma is at least this many cells (a road narrower than a cell)
# The splat blend runs on blocks wherever its sigma spans 2 cells or more (coarse
# sigma ~1 block): a material transition needs its width, not an exact Gaussian,
# and the blur then costs the same at every heightmap resolution.
SPLAT_COARSE_SIGMA = 1.0
# Hidden ground's classes (terrain/labels.py) from a per-scene histogram P(class |
# height, slope) of the visible vertices:
LABEL_HIST_BINS = 16  # bins along height and along slope each
LABEL_RELABEL_BELOW = 0.3  # a hidden vertex is relabelled when its nearest label's probability is under this
LABEL_SAMPLE_M = 0.2  # vertex spacing of the height/slope statistics
LABEL_SLOPE_SMOOTH_M = 0.8  # Gaussian sigma the slope is smoothed by, meters (at least 2 sample cells)
LABEL_PRIOR_COUNT = 0.5  # pseudo-count added to every class of every bin (an empty bin is uniform)
LABEL_MIN_VISIBLE = 64  # fewer visible vertices: hidden ones keep their nearest label
# The heightfield from depth (terrain/compile.py, heightfield.py, filters.py, kernels.py):
HIDDEN_WARN_SHARE = 0.25  # more of the terrain hidden or outside the image than this share is reported (S2S-W102)
# A tile's side wall (heightfield.tile_side_tops) tops within this many rows under a
# column's lowest terrain pixel, at most this many times s * tan(e) per row deeper
# than that pixel (plus one pixel size), and continues down for WALL_CONFIRM_ROWS
# rows whose depth steps lie within these multiples of s * tan(e).
WALL_MAX_ROWS = 3
WALL_DEPTH_SLACK_PER_ROW = 1.5
WALL_CONFIRM_ROWS = 2
WALL_STEP_RANGE = (0.3, 3.0)
# The valley prior's back slope (heightfield.back_slope) is the ray's own slope with
# fewer steep visible cells than this count or this share of the inner visible ones.
BACK_SLOPE_MIN_CELLS = 64
BACK_SLOPE_MIN_SHARE = 0.005
# ... and eases toward it as the hidden share of the grid falls from the second to the
# first of these: ground that hides little of itself has shallow pockets behind its crests
# (the steep visible slopes are then cliffs facing the camera, not far sides).
BACK_SLOPE_HIDDEN_RAMP = (0.05, 0.08)
# Per-pixel depth noise (filters.depth_noise_m) above this share of the pixel size is
# smoothed before the slices are built (filters.denoise_depth), edge-preserving: a
# bilateral window of DENOISE_RADIUS_PX, spatial sigma DENOISE_SPACE_SIGMA_PX and range
# sigma DENOISE_RANGE_SIGMAS times the noise, so occlusion edges and scarps (steps of
# many noise sigmas) stay sharp. Clean depth measures a few hundredths of a pixel at
# 1 m pixels and up to about 0.12 at coarse ones (the ground's own curvature); the rugged
# sweep's noisy monocular depth 0.7-0.9.
DEPTH_DENOISE_MIN_PX = 0.25
DENOISE_RADIUS_PX = 2
DENOISE_SPACE_SIGMA_PX = 1.5
DENOISE_RANGE_SIGMAS = 3.0
# Hole filling (heightfield.fill_holes): the exact thin-plate solve runs on the first
# pyramid level at most this many cells a side with at most this many unknowns.
FILL_BIHARMONIC_SIDE = 513
FILL_MAX_DIRECT_UNKNOWNS = 65_536
# A grid vertex just in front of a column's nearest sample takes that sample's height
# within this share of the occlusion gap (kernels.sample_grid).
NEAR_EDGE_REACH_GAPS = 0.5
# terrain.filters.gaussian: blurs with a smaller sigma (cells) are exact; wider ones
# run on blocks with a coarse sigma of at least half this.
FILTER_EXACT_BELOW_SIGMA = 4.0


@dataclass
class CompileOptions:
    """Options of `sketch2scene compile` (pipeline.compile_folder).

    terrain, objects: the stages' options.
    textures_catalog: a user texture catalog JSON; None: the built-in library.
    seed: None: the scene's seed.
    strict: warnings that an estimate is weak become errors.
    """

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

DEFAULT_TILE_RESOLUTION = 1025  # sketch --tiles: heights per tile side
WORLD_PREVIEW_PX = 1024  # a tiled world's map previews: up to this side, at least PREVIEW_PX
HEIGHT_MARGIN_MIN_M = 0.5  # the RAW encoding's headroom above and below the height range is at least this

# A world from scene folders (tiles/scenes.py): a scene's camera center may lie this
# share of the tile size off its grid cell's center; neighbouring scenes' heights
# are blended to their shared edges over this share of the tile (R - 1 vertices);
# edges that disagree by more than SCENE_SEAM_WARN_M before blending are reported.
SCENE_GRID_TOLERANCE = 0.1
SCENE_SEAM_BLEND_FRACTION = 0.125
SCENE_SEAM_WARN_M = 1.0
DETAIL_MAX_PER_CELL = 16
# Detail layers' dithering and billboards (objects/scatter.py):
BLUE_NOISE_TILE_PX = 64  # the blue-noise threshold tile's side (it repeats over larger maps)
BLUE_NOISE_CUTOFF = 0.35  # its white noise is high-passed by min(f / this, 1)^2 (f in cycles per texel)
BILLBOARD_BLADES = 14  # grass blades drawn on a detail billboard ...
BILLBOARD_FLOWERS = 5  # ... and flowers added on the flowers one


@dataclass
class ObjectOptions:
    """Options of the objects stage (objects.compile.compile_objects).

    categories_path: a user category map JSON (schemas/category-map.schema.json).
    assets_catalog: a user asset catalog JSON (schemas/asset-catalog.schema.json).
    min_mask_px: smaller instances are reported (S2S-W104), not placed.
    min_trunks_seen: trees whose trunk is seen needed to place the trunk of those
    whose trunk the mask missed.
    bridge_clearance_m: a bridge deck's height above the highest water level.
    fit_workers: box fits at once (threads); None: numba's thread count.
    """

    categories_path: str | None = None
    assets_catalog: str | None = None
    min_mask_px: int = 12  # smaller instances are reported, not placed
    min_trunks_seen: int = 3  # trees with a seen trunk needed to place the trunk of those whose trunk the mask missed
    bridge_clearance_m: float = 1.0
    fit_workers: int | None = None  # box fits at once (threads); None: numba's thread count


# A building mask's top rows are told from its walls by color (objects/footprint.
# roof_pixels) only when the two medians differ by at least this much (Euclidean
# distance of 0..255 sRGB triples) and the mask has this many pixels: below, the
# shading gives no usable cue and the box is fitted from the silhouette alone.
ROOF_MIN_CONTRAST_SRGB = 12.0
ROOF_MIN_MASK_PX = 30

# The box fit of a building's mask (objects/footprint.py):
BOX_MIN_HEIGHT_M = 2.0  # a box's initial height is at least this
BOX_MIN_SIDE_M = 1.0  # ... and its initial sides at least this
BOX_EDGE_ON_ASPECT = 0.25  # near sides shorter than this share of the longer one: that face is seen edge-on (the roof gives the depth)
BOX_YAW_SEARCH_DEG = (-45.0, 45.0, 1.0)  # the initial yaw's search: start, stop, step (a rectangle repeats every 90 degrees)
BOX_YAW_SEARCH_PAD_M = 0.5  # sides grown by this in the search's bounding-rectangle area (thin outlines still rank)
BOX_FIT_SOFTNESS_PX = 0.6  # the soft silhouette's logistic scale, pixels (times the sample stride)
BOX_ROOF_LOSS_WEIGHT = 0.5  # the roof's coverage error counts this much against the silhouette's
BOX_FIT_PAD_MIN_PX = 6  # the fit looks at the mask's box grown by at least this ...
BOX_FIT_PAD_SHARE = 0.3  # ... or this share of its longer side
BOX_YAW_PARAM_SCALE = 0.2  # the optimizer's yaw unit, radians (the sides and center are in meters)
BOX_START_TURN_RAD = math.pi / 6  # besides the estimate and its swapped sides, starts turned by +- this
BOX_EXPLORE_SAMPLES = 48  # the exploring runs see at most this many pixels across (a strided grid) ...
BOX_POLISH_SAMPLES = 96  # ... the polishing run this many
BOX_EXPLORE_TOL = 1e-2  # Nelder-Mead's xatol and fatol of the exploring runs ...
BOX_EXPLORE_MAX_EVALS = 800  # ... and their evaluations each
BOX_POLISH_TOL = 1e-3  # the polishing run's xatol and fatol ...
BOX_POLISH_MAX_EVALS = 2000  # ... and its evaluations
# Trees and the ground under their feet (objects/footprint.py):
TREE_CROWN_ROW_SHARE = 0.5  # the crown's lowest row is the last at least this share of its widest
TREE_TRUNK_WIDTH_DIV = 3  # a stem below the crown at most 1/this of its width is a trunk seen
TREE_MISSED_TRUNK_ROWS = 0.5  # a trunk the mask missed reaches at most this many rows below it where every seen trunk shows one row ...
TREE_MISSED_TRUNK_PER_LONG = 2.0  # ... and this many more rows per share of seen trunks that show two rows or more
OCCLUSION_STEP_LEVELS = 4.0  # a column's depth step over this many level-ground steps may be an occlusion edge ...
OCCLUSION_STEP_NEIGHBOURS = 3.0  # ... and is one when it is this many times the steps beside it too
DEPTH_NEAR_COLUMNS = 3  # an invalid basemap depth is the median of its row's within this many columns

# Placing objects (objects/compile.py):
OBJECT_FALLBACK_SRGB = (0.7, 0.7, 0.7)  # an object's color (0..1) without a reference image or pixels
TREE_YAW_STEPS = 3600  # a tree's yaw is one of this many steps of the full turn, drawn from its id
BUILDING_FLAT_ROOF_ASPECT = 1.6  # a procedural building taller than this times its longer side has a flat roof (else gabled)
TREE_FOOT_HIDDEN_DILATE_PX = 2  # another instance this near below a tree's lowest row (pixels) hides its foot
HIDDEN_CROWN_MIN_SEEN = 3  # fully seen trees of a species needed to complete the hidden crowns of the others
BRIDGE_DECK_TOP_ABOVE_M = 1.0  # a bridge mask is unprojected onto the plane this far above the highest level + clearance
BRIDGE_WET_MARGIN_M = 0.2  # a bridge's end is on dry land where the ground is this far above the highest water level
BRIDGE_SPAN_STEP_M = 1.0  # a bridge grows by this at each wet end ...
BRIDGE_SPAN_MAX_STEPS = 200  # ... at most this many times
DETAIL_EXCLUDED_MAX_SHARE = 0.05  # detail layers stay off cells where DETAIL_EXCLUDED_CATEGORIES weigh this much or more
DETAIL_FLOWER_COLORS_SRGB = ((0.95, 0.85, 0.9), (0.95, 0.9, 0.6))  # the flowers layer's healthy and dry colors (0..1)

TREE_BEND_FACTOR = 0.3  # Unity TreePrototype.bendFactor of every tree prototype: how far wind bends it


# --- sketch input ---------------------------------------------------------------------
# The paper's color code: blue water, yellow building, orange bridge, gray road,
# green trees. Channel order of the one-hot form follows this order.
SKETCH_DEFAULT_LEGEND: dict[str, tuple[int, int, int]] = {
    "water": (40, 100, 220),
    "road": (128, 128, 128),
    "bridge": (240, 130, 30),
    "building": (245, 205, 40),
    "tree": (40, 160, 60),
}
SKETCH_BLANK_COLORS: tuple[tuple[int, int, int], ...] = ((255, 255, 255), (0, 0, 0))
# More shades of the default legend's categories, as people draw them (light and dark
# markers, MS Paint's palette, pens): matched by hue like the paper's own colors.
SKETCH_DEFAULT_SHADES: dict[str, tuple[tuple[int, int, int], ...]] = {
    "water": ((111, 168, 220), (125, 190, 225), (159, 197, 232), (63, 72, 204), (60, 120, 216), (28, 69, 135), (30, 90, 160)),
    "road": ((160, 160, 160), (100, 100, 100)),
    "bridge": ((246, 178, 107), (255, 127, 39), (230, 145, 56), (200, 100, 40)),
    "building": ((255, 217, 102), (255, 242, 0), (241, 194, 50), (230, 185, 35)),
    "tree": ((147, 196, 125), (34, 177, 76), (106, 168, 79), (30, 90, 50), (56, 118, 29)),
}


@dataclass(frozen=True)
class SketchReadOptions:
    """How a sketch picture is read (sketch/read.py). Lengths in pixels are fractions
    of the picture's shorter side, so a 256 px and a 2048 px drawing read alike."""

    chroma_min: float = 12.0  # CIELAB chroma from which a pixel's hue is trusted (after white balance)
    dark_chroma_gain: float = 0.5  # darker than dark_chroma_below_l, each unit of L asks this much more chroma
    dark_chroma_below_l: float = 35.0  # (see dark_chroma_gain)
    hue_widen_below_chroma: float = 25.0  # below this chroma a hue is less certain: the hue tolerance grows as 1 / chroma
    gray_lightness_tolerance: float = 25.0  # a low-chroma pixel matches a gray legend color within this CIELAB L
    hue_tolerance_deg: float = 16.0  # a hue this far from every legend hue matches none
    lightness_tolerance: float = 60.0  # lightness difference worth one hue tolerance (separates same-hue entries)
    paper_lightness: float = 80.0  # low-chroma pixels at least this light are paper
    dark_lightness: float = 25.0  # low-chroma pixels darker than this are pen or pencil ink
    min_width_frac: float = 0.008  # strokes thinner than this are lines (outlines, text, rulings), not areas
    gap_frac: float = 0.007  # gaps inside a fill (hatching, crayon grain) up to this wide are closed
    fringe_frac: float = 0.008  # unsure pixels this near a region join it (anti-aliasing, JPEG ringing, outlines)
    min_region_frac: float = 0.0004  # a region smaller than this share of the page is a speck
    outline_min_hole: float = 0.35  # a closed outline is filled when the hole it holds is at least this share of its ink ...
    outline_max_holes: int = 2  # ... it holds at most this many holes (more: a blob with holes, or a ruling's grid) ...
    outline_max_page: float = 0.25  # ... its hole is at most this share of the page ...
    outline_min_blank: float = 0.8  # ... and at least this share of the hole is blank (else a ring around something)
    gray_rim_width_mins: float = 2.0  # gray ink no deeper than this many min widths ...
    gray_rim_near_color: float = 0.5  # ... with at least this share of it that near colored ink is an outline, not a road
    crossing_max_page: float = 0.005  # a piece under this share of the page ...
    crossing_min_around: float = 0.6  # ... ringed at least this much by two or more categories is an ink crossing
    ruling_min_run: float = 0.33  # a row (column) whose thin ink runs along this share of the page may be a ruling ...
    ruling_min_lines: int = 4  # ... when at least this many such lines repeat; its ink then goes ...
    ruling_extend_run: float = 0.1  # ... with that of the rows beside it running along this share
    key_min_side: float = 0.06  # a drawn legend box is at least this share of the page's side along each axis ...
    key_max_area: float = 0.2  # ... at most this share of its area ...
    key_min_closed: float = 0.7  # ... closed (its inside this share of its bounding box) ...
    key_swatch_min: float = 0.005  # ... and holds swatches, each at least this share of its inside ...
    key_min_swatches: int = 3  # ... of this many categories
    unmatched_min_share: float = 0.001  # unmatched ink under this share of the page is not worth a warning
    max_read_px: int = 1024  # larger pictures are read box-filtered down by a whole factor (the grid is coarser)
MAX_SKETCH_PIXELS = 4096 * 4096
# The sketch's direct route (sketch/build.py, sketch/direct.py, sketch/world.py):
# it renders its concept image for the previews only; the contact sheet shows it
# 384 px high, so a side of 1024 px keeps it sharp there.
CONCEPT_PREVIEW_PX = 1024
CONCEPT_MIN_CELLS = 256  # the concept render draws the terrain on at least this many cells a side ...
CONCEPT_CELL_SLACK = 1.1  # ... or on cells up to this many pixels wide, whichever is finer
DIRECT_ALPHAMAP_MAX = 2048  # the direct route's default splat: twice the cells a side, up to this
RELIEF_PASS_CELLS = 256  # the iso warp's first passes shape the ground on at least this many cells a side
# The drawing-fidelity report's warnings (sketch/fidelity.py), as shares of the page:
SKETCH_ROAD_SHARE_WARN = 1 / 3  # more of the page read as road than this: paper or shading read as gray ink (S2S-W125)
SKETCH_INK_DROPPED_MIN = 0.002  # a category with this much ink but nothing read counts as dropped (S2S-W126)
SKETCH_INK_UNBUILT_WARN = 0.02  # this much of a category's ink and none of it built: strokes read as lines (S2S-W125)
# The fidelity report's picture (sketch/fidelity.py): a tile per drawn role ...
FIDELITY_TILE_PX = 256  # ... this many pixels a side ...
FIDELITY_CAPTION_PX = 24  # ... under a caption this high (the text inset FIDELITY_CAPTION_INSET_PX) ...
FIDELITY_CAPTION_INSET_PX = 4
FIDELITY_TILE_BORDER_PX = 2  # ... in a white border this wide ...
FIDELITY_CROP_MARGIN_CELLS = 12  # ... cropped to what was drawn or built with this margin (grid cells)
FIDELITY_DRAWN_SRGB = (230, 60, 50)  # drawn only ...
FIDELITY_BUILT_SRGB = (60, 120, 240)  # ... built only ...
FIDELITY_BOTH_SRGB = (255, 255, 255)  # ... both (0..255)
FIDELITY_TREE_CROWN_M = 2.0  # a tree's crown radius in the fidelity masks where its prototype gives none
# Reading the legend's colors (sketch/legend.py):
SKETCH_ALPHA_BLANK_BELOW = 128  # pixels with alpha under this are blank, not ink
SKETCH_HALO_MAX_PX = 3  # category runs narrower than this (a square opening) ...
SKETCH_HALO_NEAR_INK_PX = 2  # ... within this many pixels of pencil lines are an outline's halo, not a stroke
SKETCH_RIM_PX = 2  # a rim hugging another category's fill is at most twice this wide
SKETCH_MODE_FILTER_PX = 3  # the category mode filter's window side
# Colors (0..255 sRGB) of understood categories that neither the legend nor the default one has:
SKETCH_FALLBACK_PALETTE = ((200, 60, 160), (90, 200, 200), (150, 110, 60), (120, 120, 220), (220, 120, 120))
# The picture reader's warnings (sketch/read.py), as shares of the page:
SKETCH_LINES_WARN = 0.02  # more thin lines than this: strokes too thin to be areas (S2S-W123)
SKETCH_FAINT_INK_MIN = 0.005  # a category with this much ink ...
SKETCH_FAINT_READ_SHARE = 0.25  # ... of which less than this share was read warns of faint strokes (S2S-W124)


@dataclass(frozen=True)
class PaperOptions:
    """How the paper under a sketch is estimated (sketch/paper.py): its color and
    lighting as a smooth field fitted to the votes of blocks of the page."""

    blocks: int = 12  # blocks a side of the voting grid
    chroma_max: float = 22.0  # CIELAB chroma below which a pixel may be paper
    read_px: int = 192  # the votes read every k-th pixel, k = the picture's longer side // this (at least 1)
    min_paper_share: float = 0.15  # a block votes when at least this share of its pixels may be paper ...
    vote_percentile: float = 85.0  # ... for the mean of those within vote_band_l of this percentile of their lightness
    vote_band_l: float = 1.0  # (see vote_percentile), CIELAB L
    min_votes: int = 6  # fewer votes: no paper seen, the picture is taken as white-balanced already
    falloff_per_block: float = 0.88  # light falls off at most to this share a block ...
    falloff_keep: float = 0.97  # ... so a vote below this share of what its neighbours allow is ink, not paper
    above_weight: float = 0.9  # the fit's weight of votes above the surface (paper is the bright envelope) ...
    below_weight: float = 0.1  # ... and below it
    fit_iterations: int = 12  # reweighted least-squares rounds
    field_min: float = 0.02  # the field's smallest linear value (the division stays bounded)
    white_unevenness: float = 0.03  # a picture whose paper varies less than this ...
    white_min_srgb: int = 247  # ... and is at least this light in every channel is left as it is (clean digital sketches)
    page_read_px: int = 512  # a photo's page is found on every k-th pixel, k = its longer side // this (at least 1)
    page_ground_spread: float = 3.0  # pixels within this many times the border's spread of its color ...
    page_ground_slack: float = 30.0  # ... plus this (summed 0..255 channels) are the ground around the page
    page_min_area: float = 0.2  # a page covers at least this share of the photo ...
    page_max_area: float = 0.98  # ... and at most this (a page filling the photo needs no correction)
    page_corner_tolerance: float = 0.02  # the page's outline simplified within this share of its perimeter: 4 corners
    page_ground_light: float = 0.8  # ground lighter than this share of the page's upper-quartile brightness: no page
    page_min_side: float = 0.1  # a page's sides are at least this share of the photo's longer side


@dataclass
class SketchOptions:
    """Options of the sketch front (`sketch2scene sketch`)."""

    view: str = "iso"  # "iso": drawn in the isometric view of scene format v1; "top": a map, north up
    azimuth_deg: float = 45.0  # the iso view's heading about +Y, from +z toward +x
    elevation_deg: float = 35.264  # the iso view's elevation below the horizon
    terrain_size_m: float = 200.0  # side of the square terrain
    grid_resolution: int = 513  # world grid the layout is built on
    render_px: int = 768  # width of the rendered concept image the compiler reads
    max_color_distance: float = 45.0  # CIELAB distance beyond which an inked pixel matches no legend color
    lightness_weight: float = 0.5  # hue and chroma matter more than lightness for stroke colors
    ink_lightness_max: float = 42.0  # CIELAB L of pencil lines, blurred ones too (the road gray is L 54)
    min_blob_m2: float = 6.0  # smaller strokes of a category are noise
    building_lot_m: float = 14.0  # large building blobs are split into lots about this size
    building_max_side_m: float = 26.0  # a blob with a longer side is split
    building_gap_m: float = 1.0  # gap between neighbouring lots of one blob
    building_lot_min_fill: float = 0.4  # a lot cut from a blob is kept where the blob's cells cover this share of it ...
    building_lot_min_cells: int = 4  # ... and number at least this many (an L-shaped blob's empty corner is no lot)
    building_min_side_m: float = 3.0  # a lot's sides are at least this long
    building_height_m: tuple[float, float] = (4.5, 8.0)  # drawn heights uniform in this range
    building_color: tuple[float, float] = (0.5, 0.92)  # each channel of a building's color uniform in this range (0..1)
    tree_spacing_m: float = 4.2  # Poisson-disk spacing of drawn tree cover
    tree_crown_m: tuple[float, float] = (1.8, 2.8)  # crown radius
    tree_height_m: tuple[float, float] = (6.0, 11.0)  # uniform in this range
    tree_red_blue: tuple[float, float] = (0.15, 0.12)  # a tree's red and blue (0..1) ...
    tree_green: tuple[float, float] = (0.35, 0.5)  # ... and its green, uniform in this range
    road_width_m: float = 5.0  # width of roads invented to link buildings
    bridge_clearance_m: float = 1.0  # a bridge deck's height above the water
    bridge_deck_m: float = 0.8  # a deck's thickness
    bridge_overhang_m: float = 4.0  # a deck is this much longer than the water it spans ...
    bridge_min_width_m: float = 4.0  # ... and at least this wide
    bridge_color: tuple[float, float, float] = (0.55, 0.4, 0.28)  # a deck's color (0..1)
    bridge_end_probe_m: float = 2.0  # a deck spans the axis whose ends, probed this far beyond the blob, are dry
    water_gap_close_m: float = 8.0  # drawn water is closed over gaps this wide: a road across such a gap is a bridge
    tree_clearance_m: float = 2.0  # trees keep this far from lots, roads and water
    invented_tree_max_slope: float = 0.5  # trees invented on blank land only where the slope (rise over run) is below
    invented_tree_spacing_factor: float = 1.3  # their spacing: tree_spacing_m times this
    invented_grove_noise_min: float = 0.6  # invented trees grow in groves: where smooth fBm in [0, 1] is above this ...
    # ... which covers about a quarter of open land; invented_grove_density_factor
    # is one over that share, so that open land as a whole has the style's trees per
    # hectare (change the two together).
    invented_grove_density_factor: float = 4.0
    tree_jitter: float = 0.3  # trees sit on a grid of their spacing, each moved up to this share of it along each axis
    tree_cover_inset_m: float = 1.0  # trees are placed on drawn tree cover shrunk by this ...
    tree_cover_keep_m: float = 0.5  # ... and on its cells deeper inside the stroke than this (a thin stroke keeps trees)
    water_level_m: float = 2.0  # height of every water surface of a sketch's world
    water_depth_m: float = 3.0  # depth of a water bed away from its shores
    shore_rise_m: float = 0.6  # ground just outside water is this much above the level
    bank_width_m: float = 30.0  # distance over which the relief returns beside water
    bank_rise_m: float = 1.5  # extra height the bank gains over bank_rise_width_m from the water's edge
    bank_rise_width_m: float = 12.0  # (see bank_rise_m)
    bed_shelf_m: float = 0.4  # depth of the bed at the water's edge (a shallow shelf) ...
    bed_slope_width_m: float = 8.0  # ... from which it reaches water_depth_m over this distance
    road_slope_cost: float = 8.0  # invented roads: route cost per unit length is 1 + this * slope^2 ...
    road_water_cost: float = 25.0  # ... + this on water (a bridge) ...
    road_lot_cost: float = 1e4  # ... and this on a building lot (impassable in practice)
    road_door_m: float = 3.0  # a road starts this far outside its lot's circumscribed circle
    road_lot_clearance_m: float = 1.0  # invented roads route around lots grown by this ...
    road_lot_margin_m: float = 0.5  # ... and their width stops this far from a lot
    road_route_coarse_above: int = 300  # grids with more vertices a side route invented roads on a coarser grid ...
    road_route_step: int = 2  # ... of every this-many-th vertex (roads are meters wide)
    road_profile_sigma_m: float = 4.0  # roads are levelled to their ground smoothed along them by this Gaussian
    road_blend_m: float = 4.0  # levelled roads blend into the verges over this distance
    lot_blend_m: float = 4.0  # building platforms blend into the ground over this distance
    lot_platform_grow_m: float = 1.0  # a building's platform is its lot grown by this on every side
    bridge_min_excess_m: float = 1.0  # a deck is at least this much longer than it is wide
    relief_blur_div: float = 50.0  # the broad relief's extra Gaussian blur: sigma = grid vertices a side / this
    deskew: bool = False  # a photo of paper: find the page's quadrilateral and make it a rectangle first
    iso_footprint_share: float = 0.9  # iso: the picture's ground footprint spans this share of the terrain's side
    iso_warp_passes: int = 2  # iso: warps over the relief the previous pass built (the second settles land strokes)
    seed: int = 0  # every random choice of the world and the compile
    prompt: str = ""  # the scene's prompt; names a style when style is empty
    style: str = ""  # a STYLE_PRESETS name; empty: the one the prompt's words name (pick_style)
    relief: float = 1.0  # multiplier of the style's size-scaled relief (RELIEF_LEVELS names some)
    via_image: bool = False  # the paper's route: render the concept image and compile what it shows


SKETCH_CELL_M = 0.4  # world-grid spacing the default 513 grid gives a 200 m terrain
SKETCH_RENDER_PX_PER_M = 768 / 200.0  # concept-image width per meter of terrain side


def sketch_resolutions(terrain_size_m: float) -> tuple[int, int]:
    """(grid_resolution, render_px) that keep a sketch's world and concept image as
    fine as the 200 m defaults for any terrain size: the smallest 2^n+1 grid with
    cells of at most 0.4 m (257..2049), and the render width (384..4096 px)."""
    grid = 257
    while grid < 2049 and terrain_size_m / (grid - 1) > SKETCH_CELL_M:
        grid = 2 * (grid - 1) + 1
    render = int(min(4096, max(384, round(terrain_size_m * SKETCH_RENDER_PX_PER_M / 16) * 16)))
    return grid, render


@dataclass(frozen=True)
class StylePreset:
    """A landscape style of `sketch2scene sketch --style NAME` (`sketch2scene styles`
    lists them): relief, ground materials, tree species and density."""

    name: str
    description: str  # one line, printed by `sketch2scene styles`
    synonyms: tuple[str, ...]  # prompt words that select the preset when --style is not given
    relief_m: float  # relief range of a RELIEF_REFERENCE_SIZE_M terrain (scaled with the size: relief_range_m)
    tree_category: str  # category written for trees: maps to a species in CATEGORY_MAP
    open_land_trees_per_ha: float  # trees invented on blank open land when none are drawn
    beach_width_m: float  # sand beside water
    ground_class: str = "grass"  # the default ground material
    snow_above_quantile: float | None = None  # snow caps above this height quantile
    rock_slope: float = 0.55  # rock on slopes steeper than this (rise over run)


# In priority order: a prompt naming several ("a snowy alpine village", "a sandy
# beach") takes the first; the generic settlement words of temperate come last.
STYLE_PRESETS: tuple[StylePreset, ...] = (
    StylePreset("snowy", "winter land: snow-covered ground, conifers, rock on steep slopes",
                ("snow", "snowy", "winter", "wintry", "ice", "icy", "frozen", "arctic", "polar", "tundra", "glacier"),
                24.0, "pine", 30.0, 0.0, ground_class="snow", rock_slope=0.7),
    StylePreset("alpine", "mountain meadows: high relief, conifers, rock faces, snow caps on the highest tenth",
                ("alpine", "alps", "mountain", "mountains", "mountainous", "highland", "highlands", "peak", "peaks"),
                40.0, "pine", 25.0, 0.0, snow_above_quantile=0.9, rock_slope=0.6),
    StylePreset("coast", "seaside: low relief, wide sand beaches along water, palms",
                ("coast", "coastal", "coastline", "sea", "seaside", "seashore", "shore", "ocean", "beach", "beaches",
                 "island", "tropical", "lagoon", "bay", "harbor", "harbour", "port"),
                8.0, "palm", 10.0, 14.0),
    StylePreset("desert", "arid land: sand ground, sparse palms, rock on moderate slopes",
                ("desert", "dune", "dunes", "arid", "sand", "sandy", "oasis", "canyon", "savanna"),
                16.0, "palm", 2.0, 0.0, ground_class="sand", rock_slope=0.45),
    StylePreset("temperate", "green lowland: grass, broadleaf groves, narrow banks (the default)",
                ("temperate", "forest", "woods", "village", "meadow", "valley", "town", "river", "farm", "countryside"),
                14.0, "tree", 40.0, 3.0),
)
DEFAULT_STYLE = "temperate"
STYLE_NAMES = tuple(p.name for p in STYLE_PRESETS)

# Relief grows with the terrain's side as natural relief does (self-affine terrain:
# range ~ side^H, H about 0.5..0.8; 0.6 gives a 2 km map 4x the range of a 200 m one,
# so relative relief falls with size), while the relative relief (range / side) of a
# small map stays at most RELIEF_MAX_RELATIVE_GAIN times the style's at the reference
# side, so that a 50 m map is not a cliff: relief_range_m in sketch/world.py.
RELIEF_REFERENCE_SIZE_M = 200.0  # the side at which a style's relief_m applies as is
RELIEF_SIZE_EXPONENT = 0.6
RELIEF_MAX_RELATIVE_GAIN = 1.5  # binds below about 73 m (1.5^-2.5 of the reference side)
RELIEF_MAX_MULTIPLIER = 5.0
# --relief by name: multipliers of the style's size-scaled relief.
RELIEF_LEVELS: dict[str, float] = {"flat": 0.15, "gentle": 0.5, "normal": 1.0, "hilly": 1.6, "mountainous": 2.6}


# --- scene understanding from an image --------------------------------------------------
@dataclass
class UnderstandOptions:
    """Options of `sketch2scene understand`."""

    # The camera the concept image is taken to have (scene format v1): heading about
    # +Y from +z toward +x, and elevation below the horizon.
    azimuth_deg: float = 45.0
    elevation_deg: float = 35.264  # true isometric: atan(1 / sqrt(2))
    pixel_size_m: float = 0.4  # ground meters per image pixel across the view (sets the scene's scale)
    categories: tuple[str, ...] = ("building", "house", "tree", "bridge", "rock", "boat")  # detector queries
    detector_threshold: float = 0.15  # boxes scored below this are dropped
    nms_iou: float = 0.6  # boxes overlapping more than this are one object (the best-scoring query wins)
    min_instance_px: int = 12  # smaller segmented masks are dropped
    inpaint_dilate_px: int = 4  # grow foreground masks before inpainting the basemap
    inpaint_radius_px: int = 6  # OpenCV's inpainting radius, without a diffusion inpainter
    inpaint_prompt: str = "empty isometric terrain, ground only, no buildings, no trees, no objects"  # diffusion inpainter
    inpaint_steps: int = 30  # diffusion inpainter's denoising steps
    seed: int = 0  # the diffusion inpainter's noise
    background_min_value: int = 235  # near-white pixels connected to the border are the page, not terrain
    label_superpixel_px: int = 300  # mean SLIC superpixel area for smoothing terrain labels
    label_min_superpixels: int = 16  # at least this many superpixels, however small the image
    label_slic_compactness: float = 10.0  # SLIC's color-versus-space balance (higher: squarer superpixels)
    label_lightness_weight: float = 0.5  # CIELAB L's weight against a and b in the nearest-prototype match (shading varies L)
    device: str = "cpu"  # torch device of the local models ("cpu" or "cuda")


UNDERSTAND_MIN_IMAGE_PX = 32  # a concept image smaller than this a side is refused (S2S-E132)
DETECTION_MIN_BOX_PX = 2  # detected boxes narrower or lower than this (after clipping to the image) are dropped
INPAINT_MAX_PX = 1024  # the diffusion inpainter works on the image scaled down to at most this a side

# Terrain label classes of `understand` and their color prototypes (sRGB 0..1): a
# small nearest-prototype classifier over basemap colors, smoothed by superpixels.
TERRAIN_COLOR_PROTOTYPES: dict[str, tuple[tuple[float, float, float], ...]] = {
    "grass": ((0.30, 0.52, 0.20), (0.45, 0.62, 0.28), (0.20, 0.36, 0.14), (0.55, 0.65, 0.30)),
    "rock": ((0.50, 0.48, 0.45), (0.38, 0.37, 0.36), (0.62, 0.60, 0.57)),
    "sand": ((0.86, 0.78, 0.56), (0.76, 0.66, 0.45), (0.92, 0.86, 0.68)),
    "snow": ((0.93, 0.95, 0.98), (0.82, 0.86, 0.92)),
    "road": ((0.50, 0.42, 0.32), (0.42, 0.35, 0.27), (0.60, 0.52, 0.40)),
    "water": ((0.16, 0.38, 0.58), (0.10, 0.28, 0.45), (0.30, 0.52, 0.72)),
}


# --- exports and previews: they read the bundle model only ---------------------------
PREVIEW_PX = 512  # side of the bundle's north-up map previews
# Previews are pictures to look at, not data: zlib level 3 encodes them about 3x
# faster than level 6 for ~8% more bytes.
PREVIEW_PNG_LEVEL = 3
# The previews' look (export/previews/): colors sRGB 0..1; a shading pair (a, b) lights
# a pixel by a + b * the Lambert term.
PREVIEW_WATER_SRGB = (0.15, 0.35, 0.6)
PREVIEW_FOOTPRINT_SRGB = (0.9, 0.2, 0.1)  # prefab footprints on the placements map ...
PREVIEW_BRIDGE_SRGB = (0.95, 0.55, 0.1)  # ... and bridges' ...
PREVIEW_FOOTPRINT_ALPHA = 0.5  # ... filled at this opacity
PREVIEW_TREE_SRGB = (0.1, 0.4, 0.12)  # tree crowns on the placements map ...
PREVIEW_TREE_MIN_RADIUS_PX = 1.5  # ... drawn at least this wide ...
PREVIEW_TREE_CROWN_M = 2.0  # ... with this crown radius where the prototype gives none
PREVIEW_HILLSHADE_LIGHT = (-1.0, 1.4, 1.0)  # toward the maps' light (x east, y up, z north): north-west, 45 degrees up
PREVIEW_ELEVATION_LOW_SRGB = (0.35, 0.45, 0.25)  # the heightmap's color ramp: the lowest ground's color ...
PREVIEW_ELEVATION_GAIN_SRGB = (0.5, 0.35, 0.45)  # ... plus this times the elevation (0..1)
PREVIEW_HEIGHTMAP_SHADING = (0.35, 0.65)
PREVIEW_HEIGHTMAP_WATER_ALPHA = 0.5  # water's opacity over the heightmap ...
PREVIEW_PLACEMENTS_WATER_ALPHA = 0.8  # ... and over the placements map
PREVIEW_PLACEMENTS_SHADING = (0.55, 0.4)  # the placements map's gray ground
PREVIEW_SPLAT_SHADING = (0.55, 0.45)
PREVIEW_LAYER_FALLBACK_SRGB = (0.5, 0.5, 0.5)  # a layer without a mean color is drawn gray in the splat map and the iso render
PREVIEW_RENDER_LIGHT = (-0.4, 0.8, 0.45)  # toward the iso render's light, unnormalised (Unity frame)
PREVIEW_RENDER_SHADING = (0.45, 0.55)  # of |n . light|: faces away from the light are lit as those toward it
PREVIEW_MAX_TERRAIN_QUADS = 256  # the iso render's terrain mesh, quads a side at most: a preview needs no more
PREVIEW_WATER_LIFT_M = 0.02  # the iso render draws water this far above its level (no fighting with the bed)
SHEET_ROW_PX = 384  # the contact sheet's pictures are scaled to this height ...
SHEET_CAPTION_PX = 20  # ... under a caption this high


# The bundle check's tolerances (bundle/validate/rules.py):
PLACEMENT_TOLERANCE_M = 0.5  # a placement may sit this far past the terrain edge
TILE_EDGE_TOLERANCE_M = 1e-3  # a placement on a shared edge may name either tile
QUATERNION_NORM_TOLERANCE = 1e-3  # a rotation's norm may differ from 1 by this
WORLD_TILE_SIZE_TOLERANCE = 1e-6  # a world's tile_size may differ from its size / grid count by this, relative and absolute
WORLD_TILE_POSITION_TOLERANCE = 1e-5  # a tile's position may differ from its grid place by this relative to the coordinate (at least 1 m)


# The exporters' materials (export/usd.py, gltf_scene.py, godot.py):
BAKE_MIN_PX = 64  # a baked terrain albedo is at least this many texels a side
BAKED_TERRAIN_ROUGHNESS = 0.9  # the baked terrain material's roughness (USD, glTF)
WATER_ROUGHNESS = 0.05  # water surfaces' material: nearly a mirror ...
WATER_OPACITY = 0.75  # ... and this opaque (USD opacity, glTF base color alpha)
USD_WATER_DIFFUSE = (0.12, 0.32, 0.45)  # USD water's diffuseColor (linear); glTF takes each body's color_srgb
TERRAIN3D_COLOR_MAX_PX = 4096  # Terrain3D's color.png is baked at the vertex grid's side, at most this
UNREAL_Z_MARGIN_CM = 1.0  # the Unreal heightmap keeps this free at both ends of the 16-bit range (location.z is rounded to 1 cm)


@dataclass
class UsdOptions:
    """Options of `sketch2scene export-usd` (export/usd.py).

    up_axis: "y", or "z" (Omniverse, Unreal): the scene rotated +90 degrees about X.
    tile_quads: terrain tile side in quads (a mesh per tile).
    terrain_lod: keep every 2^lod-th heightmap sample (0: all).
    texel_m: texel size of the baked splat albedo, meters.
    max_bake_px: the baked albedo's side at most, pixels.
    tree_cell_m: side of the square cells the trees are instanced by (a
    PointInstancer each), meters.
    """

    up_axis: str = "y"
    tile_quads: int = 256
    terrain_lod: int = 0
    texel_m: float = 0.25
    max_bake_px: int = 4096
    tree_cell_m: float = 64.0


@dataclass
class GltfSceneOptions:
    """Options of `sketch2scene export-gltf` (export/gltf_scene.py).

    tile_quads: terrain tile side in quads (128: 129^2 vertices fit 16-bit indices).
    terrain_lod: keep every 2^lod-th heightmap sample (0: all).
    texel_m: texel size of the baked splat albedo, meters.
    max_bake_px: the baked albedo's side at most, pixels.
    gpu_instancing: trees in EXT_mesh_gpu_instancing; False: one node per tree
    (readers without the extension).
    """

    tile_quads: int = 128
    terrain_lod: int = 0
    texel_m: float = 0.25
    max_bake_px: int = 4096
    gpu_instancing: bool = True


@dataclass
class UnrealOptions:
    """Options of `sketch2scene export-unreal` (export/unreal.py).

    size: Landscape size in vertices, one of export.unreal.LANDSCAPE_SIZES; None:
    the one nearest the bundle's heightmap resolution.
    content_path: the Unreal content folder spawn_actors.py imports the assets into.
    """

    size: int | None = None
    content_path: str = "/Game/Sketch2Scene"

