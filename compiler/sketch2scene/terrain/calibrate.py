"""Depth calibration: affine depth or disparity -> metric depth along the view.

Monocular models give depth only up to an unknown affine map: `affine` depth d has
true depth D = a * d + b, and `disparity` p (inverse depth, larger = nearer, what
Depth-Anything predicts) has D = a / (p - t) + b, i.e. it is affine in 1 / (p - t)
once its shift t is known. The offset b is fixed by the scene convention that the
image-center ray meets the terrain at `camera.center_m` (depth 0 there). The scale a
and the shift t come from the geometry, by cues that each measure them independently:

* `tile_edges`: the terrain is a rectangle aligned with the world axes (a diorama,
  as in scene format v1). Its near boundary is always visible: the lowest terrain
  pixel of each image column. Unprojected with the right a, those points lie on two
  straight lines at the rectangle's known directions (a "V" in the plane of image
  column and horizontal distance along the view); a wrong a bends and tilts them.
* `tile_walls`: the diorama's side walls, where the image shows them (non-terrain
  pixels under the near boundary whose depth grows as a vertical face's does), lie
  on two vertical planes at the rectangle's directions: tens of pixels per column
  where the edge has one.
* `water_plane`: water surfaces are level, so over each water body the depth is
  affine in the image-up offset with the slope cot(e) / a.
* `level_ground_prior`: the median depth step down the image columns, which is
  s * cot(e) / a on level ground. Real relief biases it (slopes facing the camera
  dominate what is visible), so it is a weak cue: never enough on its own.

Each cue gives a with an uncertainty (a jackknife over blocks of its samples, which
captures correlated errors that a least-squares standard error would not). Cues that
are measured combine by inverse variance; cues that disagree, or a combination that
is too uncertain, refuse the scene with an error naming each cue and the fix (give
`depth.scale` in scene.json, or metric depth) rather than build a terrain three
times too big. For disparity the shift t is the one that makes the strong cues fit
best: level water, else planar side walls (each wall column's depth linear down
it), else straight tile edges.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy import ndimage

from ..defaults import (CALIB_BODY_MIN_DIV, CALIB_CENTER_JUMP_GAIN, CALIB_CENTER_NEAREST_PX, CALIB_CENTER_SPREAD_STEPS,
                        CALIB_CORNER_HINT_SCAN, CALIB_CORNER_HINT_STEPS, CALIB_CORNER_REFINE, CALIB_CORNER_SCAN,
                        CALIB_SHIFT_DENSE, CALIB_SHIFT_FIT_MIN_POINTS, CALIB_SHIFT_FIT_QUANTILE, CALIB_SHIFT_REFINE,
                        CALIB_EDGE_MIN_POINTS, CALIB_EDGE_SYMMETRY, CALIB_EDGE_TAN_RANGE, CALIB_IRLS_ITERATIONS, CALIB_PRIOR_MIN_PAIRS, CALIB_SHIFT_LOG_GRID,
                        CALIB_SMOOTH_MIN_BLOCK_SAMPLES, CALIB_SMOOTH_MIN_BLOCKS, CALIB_SMOOTH_MIN_INLIERS, CALIB_TUKEY_C,
                        CALIB_WALL_MIN_PIXELS, CALIB_WALL_MIN_SIDE_PIXELS, CALIB_WALL_STEP_RANGE, CALIB_SMOOTH_INLIER_SPREADS,
                        CALIB_SIDE_SIGMAS, CALIB_WALL_PLANE_SPREADS, CALIB_WALL_PLANE_MIN_PX, CALIB_WALL_CORNER_GAP_PX,
                        CALIB_EDGE_ROWS_ABOVE, CALIB_EDGE_STEP_MAX_ROWS, CALIB_CENTER_REACH_PX, CALIB_CENTER_EDGE_STEPS, CALIB_CENTER_GAP_LEVELS, CALIB_WALL_SHIFT_MIN_PIXELS,
                        CALIB_WALL_SIDE_ROUNDS, CALIB_WALL_SHIFT_SAMPLES, CALIB_WALL_CUE_SAMPLES, CalibrationOptions)
from ..errors import Problem, S2SError, fail
from ..geometry.camera import OrthoCamera

CUE_EDGES, CUE_WALLS, CUE_WATER, CUE_PRIOR = "tile_edges", "tile_walls", "water_plane", "level_ground_prior"
SCENE_FILE = "scene.json"  # where the depth object and its fixes live
FIX_HINT = 'give the scale as "depth": {"scale": ...} in scene.json, or metric depth'


@dataclass(frozen=True)
class CueEstimate:
    """One cue's measurement of the affine scale a (None when it could not measure)."""

    name: str
    scale: float | None
    rel_sigma: float  # 1-sigma uncertainty of the scale, relative (inf when unmeasured)
    samples: int
    residual_m: float  # robust spread (1.4826 MAD) of the cue's fit residuals, meters
    note: str = ""  # what failed, when it did
    rel_sys: float = 0.0  # relative scale error that the residuals' smooth part may cause (depth warp), see _smooth_rel
    warp_m: float = float("nan")  # how far that smooth part may move one point against the fit: meters along the view, see _smooth_rel; NaN where not measured

    def as_dict(self) -> dict:
        """The build report's record of the cue (JSON-ready, rounded)."""
        return {"cue": self.name, "scale": None if self.scale is None else round(float(self.scale), 9),
                "rel_sigma": None if not np.isfinite(self.rel_sigma) else round(float(self.rel_sigma), 6),
                "samples": int(self.samples),
                "residual_m": None if not np.isfinite(self.residual_m) else round(float(self.residual_m), 6),
                # A fit the cue rejected measured no warp: left out, not 0.
                **({"smooth_rel_sigma": round(float(self.rel_sys), 6), "smooth_warp_m": round(float(self.warp_m), 6)}
                   if self.scale is not None and np.isfinite(self.warp_m) and self.name != CUE_PRIOR else {}),
                **({"note": self.note} if self.note else {})}


@dataclass
class Calibration:
    """The affine map found for the scene's depth, D = scale * d + offset_m (for
    disparity: D = scale / (p - shift) + offset_m), D in meters along the view, with
    how it was found and its uncertainty."""

    scale: float  # a
    offset_m: float  # b
    method: str  # "metric", "given", or the cues used, joined by "+"
    samples: int
    rel_sigma: float = 0.0  # 1-sigma relative uncertainty of the scale
    shift: float | None = None  # disparity shift t (disparity only)
    offset_sigma_m: float = 0.0  # how far b may be off (m): half the depth jump at the image center (0 where continuous), with the cues' smooth warp
    offset_method: str = "none"  # what fixed b: "center" (the image-center ray), "center_side", "tile_middle", "behind_crest", "crest_side", "given"; "none" for metric depth
    cues: list[CueEstimate] = field(default_factory=list)

    def to_metric(self, raw: np.ndarray) -> np.ndarray:
        """Metric depth of raw depth-file values under this calibration.

        Parameters
        ----------
        raw : array_like of float
            Affine depth d, or disparity p when shift is set; any shape.

        Returns
        -------
        ndarray of float64
            D = scale * d + offset_m (disparity: scale / (p - shift) + offset_m), meters
            along the view, raw's shape; inf or NaN where p equals the shift.
        """
        raw = np.asarray(raw, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):  # a page's disparity may sit at the shift
            values = 1.0 / (raw - self.shift) if self.shift is not None else raw
        return self.scale * values + self.offset_m


def calibrate_depth(camera: OrthoCamera, depth: np.ndarray, valid: np.ndarray, water: np.ndarray | None, kind: str,
                    given: dict | None = None, opts: CalibrationOptions | None = None
                    ) -> tuple[np.ndarray, Calibration, list[Problem]]:
    """Metric depth of a scene's depth file, the calibration used, and warnings.

    Parameters
    ----------
    camera : OrthoCamera
        The scene's camera (Unity frame); the offset makes its center ray meet the
        terrain at center_m.
    depth : (H, W) float
        Raw values of the scene's depth file.
    valid : (H, W) bool
        Terrain pixels.
    water : (H, W) bool or None
        Water pixels.
    kind : str
        "metric", "affine" or "disparity".
    given : dict, optional
        The scene's `depth` object; its `scale`, `shift` and `offset` override the
        estimates (with a scale and no offset, the cues are still measured, for the
        depth's warp in the offset's uncertainty).
    opts : CalibrationOptions, optional
        The cues' thresholds; None: the defaults.

    Returns
    -------
    metric : (H, W) float64
        Depth along the camera's forward in meters, NaN where invalid.
    calibration : Calibration
    problems : list of Problem
        S2S-W101 (what was found) and S2S-W105 (an uncertain scale or offset).
        Refusals (S2S-E111, S2S-E116, S2S-E117) are raised.
    """
    opts = opts or CalibrationOptions()
    given = given or {}
    if kind == "metric":
        return np.where(valid, depth, np.nan), Calibration(1.0, 0.0, "metric", int(valid.sum())), []
    valid = valid & np.isfinite(depth)
    shift, shift_rel_sigma = None, 0.0
    if kind == "disparity":
        shift, shift_rel_sigma = (float(given["shift"]), 0.0) if "shift" in given \
            else _estimate_shift(camera, depth, valid, water, opts, with_sigma="scale" not in given)
        values = _inverse(depth, valid, shift)
    else:
        values = np.where(valid, depth, np.nan)
    # With a given scale and no offset the cues are still wanted: the offset leaves
    # the terrain to the depth's smooth warp, which they show.
    cues = (measure_cues(camera, values, valid, water, opts, _every_pixel(depth, 1.0, shift))
            if "scale" not in given or "offset" not in given else [])
    if "scale" in given:
        scale, rel_sigma, method, n, doubt = float(given["scale"]), 0.0, "given", int(valid.sum()), ""
        # Each cue's warp at its own scale, rescaled to the given one (the report lists
        # them, the scale is the user's).
        cues = [replace(c, warp_m=c.warp_m * scale / c.scale) if c.scale is not None and c.scale > 0 else c for c in cues]
    else:
        scale, rel_sigma, method, n, doubt = combine_cues(cues, opts)
        # The cues measure a at the estimated shift; as far as the shift itself is
        # uncertain (_estimate_shift), so is the terrain's size.
        rel_sigma = float(np.hypot(rel_sigma, shift_rel_sigma))
        if not rel_sigma <= opts.refuse_rel_sigma:
            parts = ([doubt] if doubt else []) + ([f"the disparity shift alone +-{shift_rel_sigma:.0%}"] if shift_rel_sigma > 0 else [])
            why = "; ".join(parts) or "the cues' own uncertainty with the depth's smooth warp"
            raise fail("S2S-E116", f"{kind} depth cannot be calibrated reliably: the scale from {method} is known only to "
                                   f"+-{rel_sigma:.0%} (1 sigma; {why}); "
                                   + ('give "depth": {"shift": ..., "scale": ...} in scene.json, or metric depth' if shift is not None
                                      else FIX_HINT), file=SCENE_FILE, pointer="/depth",
                       actual=round(rel_sigma, 6) if np.isfinite(rel_sigma) else None,
                       expected=f"<= {opts.refuse_rel_sigma}")
    warp_m, warp_cue = depth_warp(cues)
    metric = scale * values
    offset_method, disagree_m = "given", 0.0
    if "offset" in given:
        offset, spread_m, center_spread_m = float(given["offset"]), 0.0, 0.0
    else:
        middle = _tile_middle_depth(camera, metric, valid, _every_pixel(depth, scale, shift))
        center = _center_depth(metric, valid, *(() if middle is None else middle))
        offset, spread_m, offset_method = -center, center_offset_uncertainty_m(camera, metric, valid), "center"
        # Where the center ray meets an occlusion edge or a face seen edge-on, the tile's
        # middle (the camera aims at it) pins the offset, if it is the sharper and lies
        # where the center's pixels allow.
        if spread_m > 0.0 and middle is not None and middle[1] < spread_m:
            pinned = _middle_offset(metric, valid, middle, camera.pixel_size_m / np.tan(camera.elevation_rad))
            if pinned is not None:
                offset, spread_m, offset_method = -pinned[0], pinned[1], pinned[2]
            else:
                # The middle lies outside what the center's pixels allow: one of the
                # two is wrong, and the offset is known no better than they agree.
                disagree_m = abs(center - middle[0])
                spread_m = max(spread_m, disagree_m)
        # The offset puts the center ray's own depth right; a smooth warp of the depth
        # moves the rest of the terrain against it, as far as the cues' residuals show.
        center_spread_m, spread_m = spread_m, float(np.hypot(spread_m, warp_m))
    calib = Calibration(float(scale), float(offset), method, n, float(rel_sigma), shift, cues=cues)
    calib.offset_method = offset_method
    warnings = [Problem("S2S-W101", f"{kind} depth calibrated by {method}: scale {scale:.6g} (+-{rel_sigma:.1%}), "
                                    f"offset {offset:.6g} m (+-{spread_m:.3g} m, {offset_method})"
                                    + (f", shift {shift:.6g}" if shift is not None else ""),
                        actual=round(scale, 6))]
    calib.offset_sigma_m = spread_m
    depth_range_m = float(np.nanmax(np.where(valid, metric, np.nan)) - np.nanmin(np.where(valid, metric, np.nan)))
    if spread_m > opts.warn_offset_rel * depth_range_m:
        reasons = []
        if center_spread_m > 0.0:
            reasons.append("the image-center ray falls on an occlusion edge or a face seen edge-on" if offset_method == "center"
                           else "the image-center ray falls on an occlusion edge and the tile's middle is read from its corners "
                                f"to +-{center_spread_m:.3g} m")
            if disagree_m > 0.0:
                reasons[-1] += f", and the depth there and the tile's middle (from its corners) are {disagree_m:.3g} m apart"
        if warp_m > 0.0:
            reasons.append(f"the depth has a smooth warp that moves the terrain against the image center by +-{warp_m:.3g} m "
                           f"(the {warp_cue} cue's residuals)")
        why = "; ".join(reasons)
        warnings.append(Problem("S2S-W105", f"the depth offset is uncertain by +-{spread_m:.3g} m along the view: {why}, "
                                            "so the terrain may sit "
                                            'that far nearer or farther; give "depth": {"offset": ...} in scene.json, or metric depth',
                                file=SCENE_FILE, pointer="/depth", actual=round(spread_m, 6),
                                expected=f"<= {opts.warn_offset_rel * depth_range_m:.6g} m ({opts.warn_offset_rel:.0%} of the depth range)"))
    if rel_sigma > opts.warn_rel_sigma:
        warnings.append(Problem("S2S-W105", f"the depth scale is uncertain: +-{rel_sigma:.1%} (1 sigma) from {method}"
                                            + (f" ({doubt})" if doubt else "") + f"; {FIX_HINT}",
                                actual=round(rel_sigma, 6), expected=f"<= {opts.warn_rel_sigma}"))
    return np.where(valid, metric + offset, np.nan), calib, warnings


def _every_pixel(raw: np.ndarray, scale: float, shift: float | None) -> np.ndarray:
    """Metric depth up to the offset (H, W) of every pixel with a depth value, the
    tile's side walls and whatever else the image shows included: NaN where there is
    none (or, for disparity, where it is not above the shift)."""
    raw = np.asarray(raw, dtype=np.float64)
    if shift is None:
        return np.where(np.isfinite(raw), scale * raw, np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.isfinite(raw) & (raw > shift), scale / (raw - shift), np.nan)


def _inverse(disparity: np.ndarray, valid: np.ndarray, shift: float) -> np.ndarray:
    """1 / (p - t) over the valid pixels (NaN elsewhere); refuses a shift that is
    not below every valid disparity (depth would not grow away from the camera)."""
    p = np.where(valid, disparity, np.nan)
    if not np.nanmin(p) > shift:
        raise fail("S2S-E111", "the disparity shift must be below every disparity value", file=SCENE_FILE, pointer="/depth/shift",
                   actual=shift, expected=f"< {float(np.nanmin(p)):.6g}")
    return 1.0 / (p - shift)


def measure_cues(camera: OrthoCamera, values: np.ndarray, valid: np.ndarray, water: np.ndarray | None,
                 opts: CalibrationOptions, every: np.ndarray | None = None) -> list[CueEstimate]:
    """Every cue's estimate of the scale a for depth that is affine in `values`.

    Parameters
    ----------
    camera : OrthoCamera
    values : (H, W) float64
        Affine depth (or 1 / (p - t) for disparity), NaN where invalid.
    valid : (H, W) bool
        Terrain pixels.
    water : (H, W) bool or None
        Water pixels.
    opts : CalibrationOptions
    every : (H, W) float64, optional
        The same values of every pixel with depth, the tile's side walls included;
        None: no tile_walls cue.

    Returns
    -------
    list of CueEstimate
        tile_edges, tile_walls (with `every`), water_plane, level_ground_prior, in
        that order.
    """
    edges = edges_cue(camera, values, valid, opts)
    walls = [walls_cue(camera, values, every, valid, edges, opts)] if every is not None else []
    return [edges, *walls, water_cue(camera, values, valid, water, opts), prior_cue(camera, values, valid, opts)]


def combine_cues(cues: list[CueEstimate], opts: CalibrationOptions) -> tuple[float, float, str, int, str]:
    """Inverse-variance mean of the strong cues: (scale, rel_sigma, method, samples,
    doubt: the weak cue that widened rel_sigma beyond the strong cues' own, "" when
    none did).
    Refuses (S2S-E117) when strong cues disagree and (S2S-E116) when no cue is
    strong enough; a weak cue alone never calibrates."""
    measured = [c for c in cues if c.scale is not None and c.scale > 0 and np.isfinite(c.rel_sigma)]
    strong = [c for c in measured if c.rel_sigma <= opts.max_rel_sigma and c.name != CUE_PRIOR]
    if not strong:
        detail = "; ".join(f"{c.name}: " + (c.note or f"scale {c.scale:.4g} +-{c.rel_sigma:.0%}") for c in cues)
        raise fail("S2S-E116", f"affine depth cannot be calibrated reliably ({detail}); {FIX_HINT}",
                   file=SCENE_FILE, pointer="/depth", expected=f"a cue with uncertainty <= {opts.max_rel_sigma:.0%}")
    for i, c in enumerate(strong):
        for d in strong[i + 1:]:
            # Each cue's uncertainty with the part a smooth depth warp may cause: two
            # cues a warp bends differently disagree by that much and no more.
            ratio = abs(np.log(c.scale / d.scale))
            if ratio > opts.disagree_rel and ratio > opts.disagree_sigmas * float(np.hypot(np.hypot(c.rel_sigma, c.rel_sys),
                                                                                             np.hypot(d.rel_sigma, d.rel_sys))):
                raise fail("S2S-E117", f"depth calibration cues disagree: {c.name} gives scale {c.scale:.4g} "
                                       f"(+-{c.rel_sigma:.1%}), {d.name} {d.scale:.4g} (+-{d.rel_sigma:.1%}); {FIX_HINT}",
                           file=SCENE_FILE, pointer="/depth", actual=[round(float(c.scale), 6), round(float(d.scale), 6)])
    w = np.array([1.0 / c.rel_sigma ** 2 for c in strong])
    log_cues = np.log([c.scale for c in strong])
    log_a = float(np.sum(w * log_cues) / w.sum())
    # Beside the statistical part: the error a smooth depth warp may cause in each
    # cue (not averaged away: the same warp biases every pixel of a cue alike), and
    # the cues' own scatter about their mean (independent cues that disagree
    # measure that error directly).
    smooth = float(np.sum(w * np.array([c.rel_sys for c in strong])) / w.sum())
    scatter = float(np.sqrt(np.sum(w * (log_cues - log_a) ** 2) / w.sum())) if len(strong) > 1 else 0.0
    rel_sigma = float(np.sqrt(1.0 / w.sum() + smooth ** 2 + scatter ** 2))
    # A weak cue too uncertain to calibrate still refutes: the part of its gap from
    # the result that its own uncertainty does not explain says one of the two is
    # off by that much (a disparity shift read from one small lake's curvature,
    # which a warp bends, is precise and wrong alike). The prior never refutes: real
    # relief biases it by design.
    doubt, worst = "", 0.0
    for c in measured:
        if c in strong or c.name == CUE_PRIOR:
            continue
        gap = abs(float(np.log(c.scale)) - log_a)
        excess = gap - float(np.hypot(c.rel_sigma, c.rel_sys))
        if excess > worst:
            worst = excess
            doubt = (f"the {c.name} cue, too uncertain to calibrate (+-{gap - excess:.0%}), gives scale {c.scale:.4g}, "
                     f"{np.exp(gap):.2f} times apart")
    rel_sigma = float(np.hypot(rel_sigma, worst))
    return float(np.exp(log_a)), rel_sigma, "+".join(c.name for c in strong), int(sum(c.samples for c in strong)), doubt


def depth_warp(cues: list[CueEstimate]) -> tuple[float, str]:
    """How far (m along the view) a smooth error of the depth may move the terrain
    against the image center, and the cue that shows it: the largest smooth warp of
    the cues that measured a scale, weak ones included ((0, "") without any).

    Each cue sees the warp on its own pixels only (a lake's surface, the tile's near
    boundary), so the one that shows the most of it speaks for the terrain; a cue's
    scale precision says nothing of how much of the image it spans. A weak cue
    counts too: where a fit elsewhere (a disparity shift from one lake) has taken
    the warp into itself, the other cues' residuals still show it."""
    measured = [c for c in cues if c.scale is not None and c.scale > 0 and c.name != CUE_PRIOR and np.isfinite(c.warp_m)]
    if not measured:
        return 0.0, ""
    worst = max(measured, key=lambda c: c.warp_m)
    return float(worst.warp_m), worst.name


# --- the cues ---------------------------------------------------------------------

def edge_points(valid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lowest terrain pixel of each column where it is a tile edge: not cut by the image's
    bottom or sides, with terrain above it.

    Parameters
    ----------
    valid : (H, W) bool
        Terrain pixels, row 0 = top.

    Returns
    -------
    cols, rows : (K,) int64
        The pixels, one per column kept, in column order.
    """
    h, w = valid.shape
    has = valid.any(axis=0)
    bottom = h - 1 - np.argmax(valid[::-1, :], axis=0)
    cols = np.arange(w)
    ok = has & (bottom < h - 1) & (bottom >= CALIB_EDGE_ROWS_ABOVE) & (cols > 0) & (cols < w - 1)
    for k in range(1, CALIB_EDGE_ROWS_ABOVE + 1):
        ok &= valid[np.maximum(bottom - k, 0), cols]
    return cols[ok], bottom[ok]


def _v_shape(u: np.ndarray, tan_b: float) -> np.ndarray:
    """Horizontal distance along the view of a rectangle's near boundary above its
    near corner, at image offset u from it (the edges' slopes tan b and cot b)."""
    if tan_b < 1e-3:  # an edge faces the camera squarely: the boundary is level
        return np.zeros_like(u)
    return np.maximum(u * tan_b, -u / tan_b)


def _median_abs(values: np.ndarray) -> float:
    """np.median(np.abs(values)) (NaN when empty) without its per-call overhead: the
    robust fits take it hundreds of thousands of times per disparity scene."""
    a = np.abs(values)
    n = len(a)
    if n == 0:
        return float("nan")
    k = n // 2
    if n % 2:
        return float(np.partition(a, k)[k])
    part = np.partition(a, (k - 1, k))
    return 0.5 * (float(part[k - 1]) + float(part[k]))


def _weighted_lstsq(design: np.ndarray, target: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """argmin_x sum(weights * (design @ x - target)^2) for design (n, k). Two columns
    (the edge and water fits, called thousands of times per disparity scene) solve
    their 2 x 2 normal equations, equilibrated, where those are well conditioned; an
    SVD least squares of the whole design each time was most of the calibration's
    time. Other designs, and ill-conditioned ones, take the SVD."""
    if design.shape[1] == 2:
        wd = design * weights[:, None]
        g = design.T @ wd
        rhs = wd.T @ target
        if g[0, 0] > 0.0 and g[1, 1] > 0.0:
            n0, n1 = float(np.sqrt(g[0, 0])), float(np.sqrt(g[1, 1]))
            b = float(g[0, 1]) / (n0 * n1)  # the equilibrated matrix is [[1, b], [b, 1]]
            det = 1.0 - b * b
            if det > 1e-10:  # condition number (1 + |b|) / (1 - |b|) below about 2e10
                r0, r1 = float(rhs[0]) / n0, float(rhs[1]) / n1
                return np.array([(r0 - b * r1) / det / n0, (r1 - b * r0) / det / n1])
    sw = np.sqrt(weights)
    return np.linalg.lstsq(design * sw[:, None], target * sw, rcond=None)[0]


def _irls(design: np.ndarray, target: np.ndarray, iterations: int = CALIB_IRLS_ITERATIONS) -> tuple[np.ndarray, np.ndarray]:
    """Robust least squares (Tukey's biweight on the MAD scale): (solution, residuals)."""
    weights = np.ones(len(target))
    sol = np.zeros(design.shape[1])
    for _ in range(iterations):
        sol = _weighted_lstsq(design, target, weights)
        resid = target - design @ sol
        sigma = 1.4826 * _median_abs(resid[weights > 0]) + 1e-12
        z = resid / (CALIB_TUKEY_C * sigma)
        weights = np.where(np.abs(z) < 1, (1 - z * z) ** 2, 0.0)
        if weights.sum() < design.shape[1] + 2:
            break
    return sol, target - design @ sol


def _fit_edges(q: np.ndarray, y_up: np.ndarray, value: np.ndarray, camera: OrthoCamera, q0_hint: float | None = None,
               search: bool = True) -> tuple[float, float, float]:
    """Fit a * value * cos(e) + y_up * sin(e) = T0 + V(q - q0): (a, robust residual
    spread in meters, q0). q: image-right offsets of the points (m); the corner q0 is
    searched (near q0_hint when given), or taken as q0_hint when not `search`."""
    e = camera.elevation_rad
    tan_b = float(np.tan(np.mod(camera.azimuth_rad, np.pi / 2)))
    design = np.stack([value * np.cos(e), -np.ones_like(value)], axis=1)

    def fit(q0: float) -> tuple[float, float]:
        sol, resid = _irls(design, _v_shape(q - q0, tan_b) - y_up * np.sin(e))
        return float(sol[0]), 1.4826 * _median_abs(resid)

    if not search and q0_hint is not None:
        return (*fit(q0_hint), q0_hint)
    lo, hi = float(q.min()), float(q.max())
    if q0_hint is None:
        grid = np.linspace(lo, hi, CALIB_CORNER_SCAN)
    else:
        step = (hi - lo) / (CALIB_CORNER_SCAN - 1)
        grid = np.linspace(max(lo, q0_hint - CALIB_CORNER_HINT_STEPS * step), min(hi, q0_hint + CALIB_CORNER_HINT_STEPS * step),
                           CALIB_CORNER_HINT_SCAN)
    spreads = [fit(g)[1] for g in grid]
    k = int(np.argmin(spreads))
    a_lo, a_hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    q0 = _golden_min(lambda g: fit(g)[1], a_lo, a_hi, CALIB_CORNER_REFINE[0] if q0_hint is None else CALIB_CORNER_REFINE[1])
    a, spread = fit(q0)
    return a, spread, q0


def _golden_min(f, lo: float, hi: float, iterations: int) -> float:
    """The minimum of a unimodal f on [lo, hi] by golden-section search: the middle of
    the bracket left after `iterations` steps."""
    for _ in range(iterations):
        m1, m2 = lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo)
        if f(m1) < f(m2):
            hi = m2
        else:
            lo = m1
    return 0.5 * (lo + hi)


def _subsample(rows: np.ndarray, cols: np.ndarray, limit: int) -> tuple[np.ndarray, np.ndarray]:
    """A regular subsample of at most `limit` pixels: keeps a fit's cost bounded."""
    step = max(1, int(np.ceil(len(rows) / limit)))
    return rows[::step], cols[::step]


def _smooth_rel(keys: np.ndarray, resid_m: np.ndarray, signal_m: np.ndarray, spread_m: float) -> tuple[float, float]:
    """How far (relative) a smooth error in the depth may bias a cue's scale, and how
    far (m) it moves one point against the cue's fit.

    The second is the robust spread of the cue's residuals (m) averaged over blocks of
    pixels (`keys`: each sample's block); the first is that over the robust spread of
    the signal the scale multiplies (m). Pixel noise averages out in the blocks; a
    warp of the depth does not, and its part that looks like a scale change is of the
    same order as the part the fit leaves. Residuals beyond CALIB_SMOOTH_INLIER_SPREADS
    spreads (what the fit rejects) are left out. (0, 0) where the blocks are too few."""
    inlier = np.abs(resid_m - np.median(resid_m)) <= max(CALIB_SMOOTH_INLIER_SPREADS * spread_m, 1e-9)
    if inlier.sum() < CALIB_SMOOTH_MIN_INLIERS:
        return 0.0, 0.0
    keys, resid_m = keys[inlier], resid_m[inlier]
    uniq, inv = np.unique(keys, return_inverse=True)
    counts = np.bincount(inv)
    order = np.argsort(inv, kind="stable")
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    medians = np.array([np.median(resid_m[order[a:a + n]]) for a, n in zip(starts, counts)])[counts >= CALIB_SMOOTH_MIN_BLOCK_SAMPLES]
    if len(medians) < CALIB_SMOOTH_MIN_BLOCKS:
        return 0.0, 0.0
    blocks = 1.4826 * float(np.median(np.abs(medians - np.median(medians))))
    signal = 1.4826 * float(np.median(np.abs(signal_m[inlier] - np.median(signal_m[inlier]))))
    return (blocks / signal if signal > 0 else 0.0), blocks


def _jackknife(estimates: np.ndarray) -> float:
    n = len(estimates)
    return float(np.sqrt((n - 1) / n * np.sum((estimates - estimates.mean()) ** 2)))


def _depth_slopes(disparity: np.ndarray, valid: np.ndarray, ref: tuple[float, float],
                  others: list[tuple[float, float]]) -> np.ndarray:
    """How much larger the terrain is at other disparity calibrations than at `ref`:
    the log of the slope of the depth a / (p - t) at each (t, a) of `others` against
    ref's, over the valid pixels, both taken about their means; NaN where a depth is
    not positive (a <= 0, or t not below every disparity). The a of D = a / (p - t) + b
    and t trade off with little change to the depth: its slope is what a shift's
    uncertainty does to the terrain."""
    p = disparity[valid]
    with np.errstate(divide="ignore", invalid="ignore"):
        d0 = ref[1] / (p - ref[0])
        d0 = d0 - d0.mean()
        out = []
        for t, a in others:
            if not (a > 0 and (p > t).all()):
                out.append(np.nan)
                continue
            d = a / (p - t)
            slope = float(d0 @ (d - d.mean()) / (d0 @ d0))
            out.append(np.log(slope) if slope > 0 else np.nan)
    return np.array(out)


def edges_cue(camera: OrthoCamera, values: np.ndarray, valid: np.ndarray, opts: CalibrationOptions) -> CueEstimate:
    """The `tile_edges` cue: the scale a that makes the lowest terrain pixel of each column lie on
    the tile's two straight edges, with a jackknife uncertainty.

    Parameters
    ----------
    camera : OrthoCamera
    values : (H, W) float64
        The depth values to calibrate.
    valid : (H, W) bool
        Terrain pixels.
    opts : CalibrationOptions

    Returns
    -------
    CueEstimate
        Unmeasured (scale None) with a note when too few columns end on an edge or
        the scale is not positive; rel_sigma inf when the fit is not two edges
        (residual spread in meters over max_edge_spread_px level-ground spacings).
    """
    cols, rows = edge_points(valid)
    if len(cols) < opts.min_edge_columns:
        return CueEstimate(CUE_EDGES, None, np.inf, len(cols), np.inf,
                           f"{len(cols)} columns end on a tile edge (need {opts.min_edge_columns}): the terrain is cut by the image")
    q, y_up = camera.image_offsets_m(cols, rows)
    v = values[rows, cols]
    a, spread, q0 = _fit_edges(q, y_up, v, camera)
    if not a > 0:
        return CueEstimate(CUE_EDGES, None, np.inf, len(cols), spread, "the tile edges give a non-positive scale")
    blocks = np.array_split(np.arange(len(q)), opts.jackknife_blocks)
    loo = []
    for b in blocks:
        keep = np.ones(len(q), bool)
        keep[b] = False
        loo.append(_fit_edges(q[keep], y_up[keep], v[keep], camera, q0)[0])
    rel = _jackknife(np.log(np.maximum(np.array(loo), 1e-300)))
    # The fit must explain the edge to within a few ground cells, else it is not a tile edge.
    if spread > opts.max_edge_spread_px * camera.level_ground_spacing_m:
        return CueEstimate(CUE_EDGES, a, np.inf, len(cols), spread,
                           f"the terrain's lower boundary is not two straight tile edges (residual {spread:.3g} m)")
    e = camera.elevation_rad
    signal = a * v * np.cos(e)
    resid = signal + y_up * np.sin(e) - _v_shape(q - q0, float(np.tan(np.mod(camera.azimuth_rad, np.pi / 2))))
    smooth, warp = _smooth_rel(cols // opts.smooth_block_px, resid, signal, spread)
    # Residuals are horizontal distances along the view: depth times cos e.
    return CueEstimate(CUE_EDGES, a, max(rel, opts.min_rel_sigma), len(cols), spread, rel_sys=opts.smooth_gain * smooth,
                       warp_m=opts.smooth_gain * warp / np.cos(e))


def walls_cue(camera: OrthoCamera, values: np.ndarray, every: np.ndarray, valid: np.ndarray, edges: CueEstimate,
              opts: CalibrationOptions) -> CueEstimate:
    """The `tile_walls` cue: the scale a that puts the tile's side walls on two
    vertical planes at the tile's directions (_fit_walls), with a jackknife
    uncertainty over blocks of wall columns. Where one of the tile's edges is short
    in the image (an azimuth near 0 or 90 degrees), its wall still has tens of
    pixels a column, where its edge has a few.

    Parameters
    ----------
    camera : OrthoCamera
    values : (H, W) float64
        The terrain's depth values to calibrate (NaN off the terrain).
    every : (H, W) float64
        The same values of every pixel with depth, the walls' included.
    valid : (H, W) bool
        Terrain pixels.
    edges : CueEstimate
        The tile_edges cue: its scale finds the walls (a wall's depth step down a
        column need only be within a factor of two of s tan e).
    opts : CalibrationOptions

    Returns
    -------
    CueEstimate
        Unmeasured (scale None) with a note without the edges' scale, or where the
        image shows too little wall on either side of the near corner; rel_sigma inf
        when the walls are not two planes (residual spread over max_edge_spread_px
        level-ground spacings).
    """
    tan_b = float(np.tan(np.mod(camera.azimuth_rad, np.pi / 2)))
    if edges.scale is None or not CALIB_EDGE_TAN_RANGE[0] < tan_b < CALIB_EDGE_TAN_RANGE[1]:
        return CueEstimate(CUE_WALLS, None, np.inf, 0, np.inf, "no tile-edge scale to find the walls by, or a wall faces the camera")
    cols, rows = wall_pixels(camera, edges.scale * every, valid)
    if len(cols) < CALIB_WALL_SHIFT_MIN_PIXELS:
        return CueEstimate(CUE_WALLS, None, np.inf, len(cols), np.inf, f"{len(cols)} side-wall pixels (need {CALIB_WALL_SHIFT_MIN_PIXELS})")
    rows, cols = _subsample(rows, cols, CALIB_WALL_CUE_SAMPLES)
    q, y_up = camera.image_offsets_m(cols, rows)
    v = every[rows, cols]
    ec, er = edge_points(valid)
    eq, ey = camera.image_offsets_m(ec, er)
    q0 = _fit_edges(eq, ey, values[er, ec], camera)[2]
    a, spread, q0, sel, resid = _fit_walls(q, y_up, v, camera, q0)
    if not a > 0:
        return CueEstimate(CUE_WALLS, None, np.inf, len(cols), spread, "the side walls give no positive scale, or too few pixels on one side")
    loo = []
    for block in np.array_split(np.argsort(q, kind="stable"), opts.jackknife_blocks):
        keep = np.ones(len(q), bool)
        keep[block] = False
        loo.append(_fit_walls(q[keep], y_up[keep], v[keep], camera, q0)[0])
    loo = np.array(loo)
    rel = _jackknife(np.log(loo)) if (loo > 0).all() else np.inf
    if spread > opts.max_edge_spread_px * camera.level_ground_spacing_m:
        return CueEstimate(CUE_WALLS, a, np.inf, len(cols), spread, f"the side walls are not two planes (residual {spread:.3g} m)")
    signal = a * v[sel] * np.cos(camera.elevation_rad)
    smooth, warp = _smooth_rel(cols[sel] // opts.smooth_block_px, resid, signal, spread)
    return CueEstimate(CUE_WALLS, a, max(rel, opts.min_rel_sigma), int(sel.sum()), spread, rel_sys=opts.smooth_gain * smooth,
                       warp_m=opts.smooth_gain * warp / np.cos(camera.elevation_rad))


@dataclass(frozen=True)
class _WaterSamples:
    """Interior pixels of the water bodies large enough to measure, subsampled."""

    rows: np.ndarray
    cols: np.ndarray
    y_up_m: np.ndarray  # image-up offsets of the pixels, meters
    body: np.ndarray  # index of each pixel's body, 0..n_bodies-1
    n_bodies: int


def _water_samples(camera: OrthoCamera, valid: np.ndarray, water: np.ndarray, opts: CalibrationOptions
                   ) -> _WaterSamples | int:
    """The water cue's samples, or the count of usable water pixels when too few."""
    # Shore pixels mix land into the water's depth: use the interior of each body.
    mask = ndimage.binary_erosion(valid & water, iterations=opts.water_erode_px)
    lab, n = ndimage.label(mask)
    if n == 0 or mask.sum() < opts.min_water_pixels:
        return int(mask.sum())
    sizes = ndimage.sum_labels(np.ones_like(lab), lab, np.arange(1, n + 1))
    bodies = [i + 1 for i in np.flatnonzero(sizes >= opts.min_water_pixels // CALIB_BODY_MIN_DIV)]
    rows, cols = _subsample(*np.nonzero(np.isin(lab, bodies)), opts.max_cue_samples)
    _, y_up = camera.image_offsets_m(cols, rows)
    return _WaterSamples(rows, cols, y_up, np.searchsorted(bodies, lab[rows, cols]), len(bodies))


def _water_fit(camera: OrthoCamera, w: _WaterSamples, v: np.ndarray, sel: np.ndarray) -> tuple[float, float]:
    """Level water over each body (own intercept): v = k * Y + c_body, a = cot(e) / k.
    Returns (a, robust residual spread in meters at that a); a <= 0 when k is not positive."""
    design = np.concatenate([w.y_up_m[sel, None], (w.body[sel, None] == np.arange(w.n_bodies)[None]).astype(float)], axis=1)
    design = design[:, np.concatenate([[True], np.isin(np.arange(w.n_bodies), w.body[sel])])]
    sol, resid = _irls(design, v[sel])
    k = float(sol[0])
    a = 1.0 / np.tan(camera.elevation_rad) / k if k != 0 else -1.0
    return a, 1.4826 * _median_abs(resid) * abs(a)


def water_cue(camera: OrthoCamera, values: np.ndarray, valid: np.ndarray, water: np.ndarray | None,
              opts: CalibrationOptions) -> CueEstimate:
    """Level water: over each water body (own intercept), value = k * Y + c, a = cot(e) / k, with a
    jackknife uncertainty over blocks of image columns.

    Parameters
    ----------
    camera : OrthoCamera
    values : (H, W) float64
        The depth values to calibrate.
    valid : (H, W) bool
        Terrain pixels.
    water : (H, W) bool or None
        Water pixels; None: unmeasured.
    opts : CalibrationOptions

    Returns
    -------
    CueEstimate
        Unmeasured with a note when there are too few interior water pixels or the
        scale is not positive.
    """
    if water is None:
        return CueEstimate(CUE_WATER, None, np.inf, 0, np.inf, "the scene has no water class")
    w = _water_samples(camera, valid, water, opts)
    if isinstance(w, int):
        return CueEstimate(CUE_WATER, None, np.inf, w, np.inf, f"{w} water pixels (need {opts.min_water_pixels})")
    v = values[w.rows, w.cols]
    cols = w.cols

    def fit(sel: np.ndarray) -> tuple[float, float]:
        return _water_fit(camera, w, v, sel)

    a, spread = fit(np.ones(len(v), bool))
    if not a > 0:
        return CueEstimate(CUE_WATER, None, np.inf, len(v), spread, "the water surface gives a non-positive scale")
    # Meters off each body's own level at this scale.
    slope = w.y_up_m / np.tan(camera.elevation_rad)
    resid = a * v - slope
    for b in range(w.n_bodies):
        resid[w.body == b] -= np.median(resid[w.body == b])
    block = opts.smooth_block_px
    smooth, warp = _smooth_rel((w.rows // block) * (camera.width_px // block + 1) + w.cols // block, resid, slope, spread)
    # Blocks of image columns: neighbouring pixels share their errors.
    order = np.argsort(cols, kind="stable")
    loo = []
    for b in np.array_split(order, opts.jackknife_blocks):
        sel = np.ones(len(v), bool)
        sel[b] = False
        loo.append(fit(sel)[0])
    loo = np.array(loo)
    rel = _jackknife(np.log(np.maximum(loo, 1e-300))) if (loo > 0).all() else np.inf
    return CueEstimate(CUE_WATER, a, max(rel, opts.min_rel_sigma), len(v), spread, rel_sys=opts.smooth_gain * smooth,
                       warp_m=opts.smooth_gain * warp)


def prior_cue(camera: OrthoCamera, values: np.ndarray, valid: np.ndarray, opts: CalibrationOptions) -> CueEstimate:
    """The median depth step one pixel down the columns, as if the ground were level: a = -s cot(e) / median step.

    Parameters
    ----------
    camera : OrthoCamera
    values : (H, W) float64
        The depth values to calibrate.
    valid : (H, W) bool
        Terrain pixels.
    opts : CalibrationOptions
        Its prior_rel_sigma is the cue's uncertainty.

    Returns
    -------
    CueEstimate
        Unmeasured with a note for fewer than CALIB_PRIOR_MIN_PAIRS vertical pixel pairs or depth that
        does not grow up the image.
    """
    both = valid[1:, :] & valid[:-1, :]
    step = (values[1:, :] - values[:-1, :])[both]
    if step.size < CALIB_PRIOR_MIN_PAIRS:
        return CueEstimate(CUE_PRIOR, None, np.inf, int(step.size), np.inf, "too few vertical pixel pairs")
    med = float(np.median(step))
    a = -camera.pixel_size_m / np.tan(camera.elevation_rad) / med if med != 0 else -1.0
    if not a > 0:
        return CueEstimate(CUE_PRIOR, None, np.inf, int(step.size), np.inf, "depth does not grow up the image")
    return CueEstimate(CUE_PRIOR, a, opts.prior_rel_sigma, int(step.size), np.nan)


# --- disparity shift --------------------------------------------------------------

def _estimate_shift(camera: OrthoCamera, disparity: np.ndarray, valid: np.ndarray, water: np.ndarray | None,
                    opts: CalibrationOptions, with_sigma: bool = True) -> tuple[float, float]:
    """The shift t of D = a / (p - t) + b that makes the strong cues fit best: the
    water level where there is water, else the tile edges straight (the residual
    spread, in meters at each candidate's own scale). t = p_min - exp(u) * spread(p), u on a
    grid then refined; u -> infinity is the first-order conversion.

    Returns (t, the relative uncertainty of the scale that t's own uncertainty
    implies, _depth_slopes): with water, a jackknife over its image columns (0 for
    exact level water; 0 without `with_sigma`, as where the scale is given); with the
    walls, one over their columns; with the edges alone, the shift within which the
    residual rises by its own roughness."""
    p = disparity[valid]
    p_min, spread = float(p.min()), float(np.ptp(p)) or 1.0
    cols, rows = edge_points(valid)
    have_edges = len(cols) >= opts.min_edge_columns
    if have_edges:
        q, y_up = camera.image_offsets_m(cols, rows)
        pe = disparity[rows, cols]
    w = _water_samples(camera, valid, water, opts) if water is not None else 0
    has_water = not isinstance(w, int)
    if not have_edges and not has_water:
        raise fail("S2S-E116", "disparity needs its shift, and neither tile edges nor a water surface measure it; "
                               'give "depth": {"shift": ..., "scale": ...} in scene.json, or metric depth', file=SCENE_FILE, pointer="/depth")
    if has_water:
        pw = disparity[w.rows, w.cols]
        every = np.ones(len(pw), bool)
        # All water at one level, every pixel of it: far apart in the image, small
        # ponds pin the level best where the scene has one.
        sr, sc = _subsample(*np.nonzero(ndimage.binary_erosion(valid & water, iterations=opts.water_erode_px)), opts.max_cue_samples)
        shared_design = np.stack([camera.image_offsets_m(sc, sr)[1], np.ones(len(sr))], axis=1)
        ps = disparity[sr, sc]
        cot_e = 1.0 / np.tan(camera.elevation_rad)

    def water_at(u: float, model: str, keep: np.ndarray | None = None) -> tuple[float, float]:
        """(a, residual spread in m) at shift u of a water model, on the `keep`
        samples of it (all by default)."""
        t = p_min - float(np.exp(u)) * spread
        if model == "shared":
            sel = slice(None) if keep is None else keep
            sol, resid = _irls(shared_design[sel], 1.0 / (ps[sel] - t))
            a = cot_e / sol[0] if sol[0] != 0 else -1.0
            return a, 1.4826 * _median_abs(resid) * a
        return _water_fit(camera, w, 1.0 / (pw - t), every if keep is None else keep)

    def score(u: float, model: str, keep: np.ndarray | None = None) -> float:
        """Residual spread (m) at shift u of one model: "shared" (all water at one
        level), "bodies" (each water body its own level) or "edges"."""
        t = p_min - float(np.exp(u)) * spread
        if model in ("shared", "bodies"):
            a, s = water_at(u, model, keep)
        else:
            # The corner is refitted at every shift: held at another shift's corner,
            # the residual's minimum moves away from the true shift.
            a, s, _ = _fit_edges(q, y_up, 1.0 / (pe - t), camera)
        return s if a > 0 else np.inf

    def best_u(us: np.ndarray, model: str, scores: np.ndarray | None = None, keep: np.ndarray | None = None
               ) -> tuple[float, float]:
        scores = np.array([score(u, model, keep) for u in us]) if scores is None else scores
        if not np.isfinite(scores).any():
            raise fail("S2S-E111", "no disparity shift gives a positive depth scale: disparity must be larger nearer the camera",
                       file=SCENE_FILE, pointer="/depth")
        k = int(np.argmin(scores))
        lo, hi = us[max(k - 1, 0)], us[min(k + 1, len(us) - 1)]
        if model == "edges":
            # The edges' residual is flat and rough near its minimum (a few percent of
            # scale apart, pixel noise decides): the vertex of a parabola through the
            # lowest quarter of a dense scan is steadier than any single minimum, and
            # the scan's roughness about it says how far the shift is known.
            dense = np.linspace(lo, hi, CALIB_SHIFT_DENSE)
            vals = np.array([score(u, model) for u in dense])
            finite = np.where(np.isfinite(vals), vals, np.nan)
            low = np.isfinite(vals) & (vals <= np.nanquantile(finite, CALIB_SHIFT_FIT_QUANTILE))
            if low.sum() >= CALIB_SHIFT_FIT_MIN_POINTS:
                c2, c1, c0 = np.polyfit(dense[low], vals[low], 2)
                if c2 > 0 and lo <= -c1 / (2 * c2) <= hi:
                    rough = 1.4826 * float(np.median(np.abs(vals[low] - np.polyval([c2, c1, c0], dense[low]))))
                    return float(-c1 / (2 * c2)), float(np.sqrt(max(rough, 1e-12) / c2))
            return float(dense[int(np.nanargmin(finite))]), float(hi - lo) / 2
        return _golden_min(lambda v: score(v, model, keep), lo, hi, CALIB_SHIFT_REFINE), 0.0

    def water_shift_rel_sigma(u: float, model: str) -> float:
        """How far the depth's scale is known given the water's shift: a jackknife
        over blocks of the water's image columns, each block left out in turn and
        the shift searched again, of the scale the depth takes at each (the slope of
        its metric depth against the full fit's, at each shift's own water scale).
        Exact level water gives the same shift every time: 0. A smooth warp of the
        disparity bends the surface's curvature, which is all that fixes t, and the
        blocks disagree by about that much (_depth_slopes)."""
        cols = sc if model == "shared" else w.cols
        left_out = []
        for block in np.array_split(np.argsort(cols, kind="stable"), opts.jackknife_blocks):
            keep = np.ones(len(cols), bool)
            keep[block] = False
            try:
                u_k, _ = best_u(grid, model, keep=keep)
            except S2SError:  # no shift fits the rest: the water does not fix it
                return np.inf
            left_out.append((p_min - float(np.exp(u_k)) * spread, water_at(u_k, model, keep)[0]))
        logs = _depth_slopes(disparity, valid, (p_min - float(np.exp(u)) * spread, water_at(u, model)[0]), left_out)
        return _jackknife(logs) if np.isfinite(logs).all() else np.inf

    grid = np.linspace(*CALIB_SHIFT_LOG_GRID)
    if has_water:
        # Level water fixes t alone: all water at one level (far-apart ponds pin it
        # best), or each body at its own (a sea and a lake) where that fits several
        # times better. Each model is searched on its own:
        # the minimum of the two has two minima.
        u, _ = best_u(grid, "shared")
        u_body, _ = best_u(grid, "bodies")
        model = "shared"
        if opts.water_bodies_gain * score(u_body, "bodies") < score(u, "shared"):
            u, model = u_body, "bodies"
        return p_min - float(np.exp(u)) * spread, (water_shift_rel_sigma(u, model) if with_sigma else 0.0)
    else:
        # The side walls, where the image shows them, are the sharper: the edges'
        # coarse scan only finds them (their depth step need only be within a factor
        # of two), and the edges' own refinement is needed only without them.
        scores = np.array([score(u, "edges") for u in grid])
        if np.isfinite(scores).any():
            walls = _wall_shift(camera, disparity, valid, p_min, spread, float(grid[int(np.argmin(scores))]), opts)
            if walls is not None:
                u, rel = walls
                return p_min - float(np.exp(u)) * spread, rel
        u, u_sigma = best_u(grid, "edges", scores)
    t = p_min - float(np.exp(u)) * spread
    if u_sigma == 0.0:
        return t, 0.0
    at = [(p_min - float(np.exp(v)) * spread, _fit_edges(q, y_up, 1.0 / (pe - (p_min - float(np.exp(v)) * spread)), camera)[0])
          for v in (u - u_sigma, u, u + u_sigma)]
    logs = _depth_slopes(disparity, valid, at[1], [at[0], at[2]])
    return t, (0.5 * abs(float(logs[1] - logs[0])) if np.isfinite(logs).all() else np.inf)


def wall_pixels(camera: OrthoCamera, depth: np.ndarray, valid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pixels of the tile's side walls: in each column, the run of non-terrain
    pixels with finite depth that starts right under the lowest terrain pixel (at
    the top one in a column without terrain, as near the tile's side corners) and
    whose depth grows down the run as a vertical face's does (s tan(e) per row,
    within a factor of two). A page behind the diorama, whatever depth a model
    gives it, does not continue as a wall.

    Parameters
    ----------
    camera : OrthoCamera
        The scene's camera (its pixel size and elevation give a wall's step).
    depth : (H, W) float64
        Metric depth up to its offset of every pixel, NaN where there is none.
    valid : (H, W) bool
        Terrain pixels.

    Returns
    -------
    cols : (n,) int64
        Image columns of the wall pixels.
    rows : (n,) int64
        Their image rows.
    """
    h, w = valid.shape
    finite = np.isfinite(depth)
    has = valid.any(axis=0)
    start = np.where(has, h - valid[::-1, :].argmax(axis=0), np.where(finite.any(axis=0), finite.argmax(axis=0), h))
    rows = np.arange(h)[:, None]
    with np.errstate(invalid="ignore"):
        step = np.diff(depth, axis=0, prepend=np.nan)
        wall_step = camera.pixel_size_m * np.tan(camera.elevation_rad)
        face = (step >= CALIB_WALL_STEP_RANGE[0] * wall_step) & (step <= CALIB_WALL_STEP_RANGE[1] * wall_step)
    below = rows >= start[None, :]
    first = rows == start[None, :]
    cand = finite & ~valid & below
    # The run's first pixel has no wall above it to compare with; the run stops at
    # the first pixel that is not a wall.
    run = np.logical_and.accumulate(~below | (cand & (face | first)), axis=0) & cand
    # The first pixel counts where the one under it continues the wall.
    run &= ~first | np.roll(run, -1, axis=0)
    r, c = np.nonzero(run)
    return c, r


def _fit_walls(q: np.ndarray, y_up: np.ndarray, value: np.ndarray, camera: OrthoCamera, q0: float
               ) -> tuple[float, float, float, np.ndarray, np.ndarray]:
    """Fit the tile's two near walls, a * value * cos(e) + y_up * sin(e) = L - q / tan b
    on the left of the corner and R + q tan b on its right, robustly: (a, residual
    spread in m, the corner q0 where the planes meet, the fitted pixels (bool, q's
    shape) and their residuals in m). Linear in (a, L, R) once each pixel has its
    side; the sides are re-split at the planes' meeting point, a few pixels either
    side of it left out, from the corner `q0` given; a = -1 where a side has too few
    pixels."""
    e, gap = camera.elevation_rad, CALIB_WALL_CORNER_GAP_PX * camera.pixel_size_m
    tan_b = float(np.tan(np.mod(camera.azimuth_rad, np.pi / 2)))
    a, spread, sel, resid = -1.0, np.inf, np.zeros(len(q), bool), np.zeros(0)
    for _ in range(CALIB_WALL_SIDE_ROUNDS):
        left, right = q < q0 - gap, q > q0 + gap
        if min(left.sum(), right.sum()) < CALIB_WALL_MIN_SIDE_PIXELS:
            return -1.0, np.inf, q0, np.zeros(len(q), bool), np.zeros(0)
        sel = left | right
        design = np.stack([value[sel] * np.cos(e), -left[sel].astype(np.float64), -right[sel].astype(np.float64)], axis=1)
        target = -y_up[sel] * np.sin(e) + np.where(left[sel], -q[sel] / tan_b, q[sel] * tan_b)
        (a, wall_l, wall_r), resid = _irls(design, target)
        spread = 1.4826 * _median_abs(resid)
        q0 = float((wall_l - wall_r) / (tan_b + 1.0 / tan_b))
    return float(a), spread, q0, sel, resid


def _wall_shift(camera: OrthoCamera, disparity: np.ndarray, valid: np.ndarray, p_min: float, spread: float,
                u_start: float, opts: CalibrationOptions) -> tuple[float, float] | None:
    """The disparity shift from the tile's side walls: (u, the relative uncertainty of
    the scale it implies), t = p_min - exp(u) * spread as in _estimate_shift; None
    where the image shows too little wall (_wall_samples, found at u_start's shift).

    Each wall column is a vertical segment whose depth must grow linearly down it,
    and the columns lie on the tile's two vertical planes (_fit_walls). The fit's
    residual against u is a V with its tip at the true shift, which a golden-section
    search finds. The uncertainty is a jackknife over blocks of wall columns, of the
    terrain's size at each (_depth_slopes)."""
    def t_of(u: float) -> float:
        return p_min - float(np.exp(u)) * spread

    walls = _wall_samples(camera, disparity, valid, t_of(u_start))
    if walls is None:
        return None
    q, y_up, p, q0 = walls

    def fit(u: float, sel: np.ndarray) -> tuple[float, float]:
        t = t_of(u)
        if not (p[sel] > t).all():
            return np.inf, -1.0
        a, s = _fit_walls(q[sel], y_up[sel], 1.0 / (p[sel] - t), camera, q0)[:2]
        return (s if a > 0 else np.inf), a

    def golden(sel: np.ndarray, lo: float, hi: float) -> float:
        return _golden_min(lambda v: fit(v, sel)[0], lo, hi, CALIB_SHIFT_REFINE)

    every = np.ones(len(q), bool)
    grid = np.linspace(*CALIB_SHIFT_LOG_GRID)
    step = float(grid[1] - grid[0])
    scores = np.array([fit(g, every)[0] for g in grid])
    if not np.isfinite(scores).any():
        return None
    k = int(np.argmin(scores))
    u = golden(every, grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)])
    order = np.argsort(q, kind="stable")
    left_out = []
    for block in np.array_split(order, opts.jackknife_blocks):
        keep = every.copy()
        keep[block] = False
        u_k = golden(keep, u - 0.5 * step, u + 0.5 * step)
        left_out.append((t_of(u_k), fit(u_k, keep)[1]))
    logs = _depth_slopes(disparity, valid, (t_of(u), fit(u, every)[1]), left_out)
    if not np.isfinite(logs).all():
        return u, np.inf
    return u, max(_jackknife(logs), opts.min_rel_sigma)


def _wall_samples(camera: OrthoCamera, disparity: np.ndarray, valid: np.ndarray, shift: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float] | None:
    """The side walls' pixels for the disparity shift's fit: (q, y_up, p, q0), their
    image offsets (m), disparities and the near corner's offset q0; None where the
    image shows too little wall on either side of the corner. The walls are found
    in the depth that a first `shift` gives (their step down a column need only be
    within a factor of two of a wall's), with that shift's tile-edge scale."""
    cols, rows = edge_points(valid)
    tan_b = float(np.tan(np.mod(camera.azimuth_rad, np.pi / 2)))
    if len(cols) < CALIB_EDGE_MIN_POINTS or not CALIB_EDGE_TAN_RANGE[0] < tan_b < CALIB_EDGE_TAN_RANGE[1]:
        return None  # (a wall facing the camera squarely has no corner to split the walls at)
    q, y_up = camera.image_offsets_m(cols, rows)
    with np.errstate(divide="ignore", invalid="ignore"):
        a, _, q0 = _fit_edges(q, y_up, 1.0 / (disparity[rows, cols] - shift), camera)
    if not a > 0:
        return None
    wc, wr = wall_pixels(camera, _every_pixel(disparity, a, shift), valid)
    wq, _ = camera.image_offsets_m(wc, wr)
    gap = CALIB_WALL_CORNER_GAP_PX * camera.pixel_size_m
    if len(wc) < CALIB_WALL_SHIFT_MIN_PIXELS or min((wq < q0 - gap).sum(), (wq > q0 + gap).sum()) < CALIB_WALL_MIN_SIDE_PIXELS:
        return None
    wr, wc = _subsample(wr, wc, CALIB_WALL_SHIFT_SAMPLES)
    wq, wy = camera.image_offsets_m(wc, wr)
    return wq, wy, disparity[wr, wc], q0


def _wall_middle(camera: OrthoCamera, every: np.ndarray, valid: np.ndarray, q0: float
                 ) -> tuple[float, float, float, float, float] | None:
    """The tile's near walls as two vertical planes: (L, R, q_lo, q_hi, spread_m) where
    the left wall is t + q / tan b = L and the right t - q tan b = R (t: horizontal
    distance along the view up to the offset, q: image-right offset, m), q_lo, q_hi
    the outermost wall columns' centers and spread_m the walls' robust residual; None
    without enough wall on each side of the near corner q0."""
    cols, rows = wall_pixels(camera, every, valid)
    if len(cols) < CALIB_WALL_MIN_PIXELS:
        return None
    e, s = camera.elevation_rad, camera.pixel_size_m
    tan_b = float(np.tan(np.mod(camera.azimuth_rad, np.pi / 2)))
    q, y_up = camera.image_offsets_m(cols, rows)
    t = y_up * np.sin(e) + every[rows, cols] * np.cos(e)
    left, right = q < q0 - CALIB_WALL_CORNER_GAP_PX * s, q > q0 + CALIB_WALL_CORNER_GAP_PX * s
    if left.sum() < CALIB_WALL_MIN_SIDE_PIXELS or right.sum() < CALIB_WALL_MIN_SIDE_PIXELS:
        return None
    lv, rv = t[left] + q[left] / tan_b, t[right] - q[right] * tan_b
    L, R = float(np.median(lv)), float(np.median(rv))
    spread = 1.4826 * float(np.median(np.abs(np.concatenate([lv - L, rv - R]))))
    # Only the walls' own pixels bound the tile's width: pixels far off the planes
    # are something else.
    on = np.concatenate([np.abs(lv - L), np.abs(rv - R)]) <= max(CALIB_WALL_PLANE_SPREADS * spread, CALIB_WALL_PLANE_MIN_PX * s)
    qs = np.concatenate([q[left], q[right]])[on]
    return L, R, float(qs.min()), float(qs.max()), spread


def _tile_middle_depth(camera: OrthoCamera, metric: np.ndarray, valid: np.ndarray,
                       every: np.ndarray | None = None) -> tuple[float, float] | None:
    """The center depth that puts the tile's middle on the image-center ray at depth
    0, where the tile's two side corners (the ends of its near boundary, opposite
    corners of the rectangle, so their midpoint is the middle) straddle the center
    column symmetrically, as they do when the camera aims at the tile's middle; and
    how far it may be off (m). None otherwise. metric: scaled depth (H, W) before its
    offset.

    The near boundary is fitted as the tile's two edges (a V in image column and
    horizontal distance along the view, _v_shape) and read at the corners' columns:
    the terrain's outermost columns, half a pixel further out. The boundary's own
    last pixels stop short of the corners where the tile thins out, which would put
    the middle nearer by meters."""
    cols, rows = edge_points(valid)
    if len(cols) < CALIB_EDGE_MIN_POINTS:
        return None
    tan_b = float(np.tan(np.mod(camera.azimuth_rad, np.pi / 2)))
    if not CALIB_EDGE_TAN_RANGE[0] < tan_b < CALIB_EDGE_TAN_RANGE[1]:  # an edge faces the camera: its ends are not the side corners
        return None
    seen = np.flatnonzero(valid.any(axis=0))
    if seen[0] == 0 or seen[-1] == valid.shape[1] - 1:  # the tile is cut by the image's sides
        return None
    s, e = camera.pixel_size_m, camera.elevation_rad
    (q_lo, q_hi), _ = camera.image_offsets_m(np.array([seen[0], seen[-1]]), np.zeros(2))
    q_lo, q_hi = q_lo - 0.5 * s, q_hi + 0.5 * s
    if abs(q_lo + q_hi) > CALIB_EDGE_SYMMETRY * (q_hi - q_lo):
        return None
    q, y_up = camera.image_offsets_m(cols, rows)
    t = y_up * np.sin(e) + metric[rows, cols] * np.cos(e)  # along the view, up to the offset
    # The edge lies between the boundary pixel's center and the next one's, half a row
    # below on average: there by the terrain's own step from the row above.
    above = y_up * np.sin(e) + s * np.sin(e) + metric[rows - 1, cols] * np.cos(e)
    step = np.clip(above - t, 0.0, CALIB_EDGE_STEP_MAX_ROWS * s / np.sin(e))
    _, spread, q0 = _fit_edges(q, y_up, metric[rows, cols], camera)
    t0 = float(np.median(t - 0.5 * step - _v_shape(q - q0, tan_b)))
    ends = t0 + _v_shape(np.array([q_lo, q_hi]) - q0, tan_b)
    # Each corner lies within about a pixel and a half of its column's edge: the tile
    # thins out towards it (as sin e (tan b + cot b) rows per column) until no pixel
    # center falls on it. Along its edge's slope (cot b on the left, tan b on the
    # right), plus the fit's spread.
    thin_px = 0.5 + 1.0 / (np.sin(e) * (tan_b + 1.0 / tan_b))
    sigma = 0.5 * thin_px * s * (1.0 / tan_b + tan_b) + spread / np.sqrt(len(cols))
    walls = _wall_middle(camera, every, valid, q0) if every is not None else None
    if walls is not None:
        L, R, wq_lo, wq_hi, wall_spread = walls
        # The walls are planes that reach the corners: their outermost columns end
        # within half a pixel of them (uniform: s / sqrt(12) each), where the terrain
        # thins out a pixel or more before.
        q_lo, q_hi = min(q_lo, wq_lo - 0.5 * s), max(q_hi, wq_hi + 0.5 * s)
        if abs(q_lo + q_hi) <= CALIB_EDGE_SYMMETRY * (q_hi - q_lo):
            t_ends = (L - q_lo / tan_b, R + q_hi * tan_b)
            corner = s / np.sqrt(12.0)
            wall_sigma = 0.5 * float(np.hypot(corner / tan_b, corner * tan_b)) + wall_spread
            if wall_sigma < sigma:
                return float(0.5 * (t_ends[0] + t_ends[1]) / np.cos(e)), float(wall_sigma / np.cos(e))
    return float(0.5 * (ends[0] + ends[1]) / np.cos(e)), float(sigma / np.cos(e))


def _center_depth(depth: np.ndarray, valid: np.ndarray, hint: float | None = None, hint_sigma: float = np.inf) -> float:
    """Depth on the image-center ray: bilinear between the (up to 4) pixels around
    it when they are all terrain, else the median of the CALIB_CENTER_NEAREST_PX valid pixels nearest to
    it. Steep ground changes depth by meters from pixel to pixel, so anything wider
    than the center's own pixels shifts the whole terrain. Where those pixels
    straddle an occlusion edge the ray meets one side only (or a steep face between
    them), which pixels cannot tell: of the two sides and the mean, the one nearest
    to `hint` (the tile middle's depth, uncertain by `hint_sigma` m) is taken. A hint
    beyond both sides by over CALIB_SIDE_SIGMAS sigmas says only that the ray meets
    the ground in front of the tile's middle (a ridge hides it), not on which side:
    the bilinear value stands then."""
    around, k = _center_block(depth, valid)
    if around is not None:
        if hint is not None and k is not None:
            # Or the ray grazes a steep face between them: the mean stays a candidate.
            gap = float(around[k + 1] - around[k])
            sides = (float(np.mean(around[: k + 1])), float(np.mean(around[k + 1:])))
            candidates = [_side_at_center(depth, valid, side, 0.5 * gap) for side in sides]
            reach = CALIB_SIDE_SIGMAS * hint_sigma
            if min(candidates) - reach <= hint <= max(candidates) + reach:
                return min(candidates + [float(np.mean(around))], key=lambda v: abs(v - hint))
        return float(np.mean(around))
    h, w = depth.shape
    rows, cols = np.nonzero(valid)
    nearest = np.argsort(np.hypot(rows + 0.5 - h / 2, cols + 0.5 - w / 2), kind="stable")[:CALIB_CENTER_NEAREST_PX]
    return float(np.median(depth[rows[nearest], cols[nearest]]))


def _middle_offset(depth: np.ndarray, valid: np.ndarray, middle: tuple[float, float], level_m: float
                   ) -> tuple[float, float, str] | None:
    """The depth on the image-center ray (up to the offset, m), its uncertainty (m)
    and how it was found, where the center's pixels are ambiguous and the tile's
    middle (depth, sigma, _tile_middle_depth: on the center ray, as the camera aims
    at it) is known; None where the middle lies outside what those pixels allow.
    depth: metric depth up to the offset (H, W); level_m: level ground's depth step
    between rows (s cot e, m).

    * The middle near one side of an occlusion edge: the ray meets the ground at the
      middle, on that side. The middle is taken, or that side's own plane extended
      to the ray where that is the sharper ("tile_middle", "center_side"; the
      middle's uncertainty is reported either way). Unless that is the far side and
      fewer of the four pixels show it than the near one: then the near crest most
      likely covers the ray (the scene's center is the ray's first hit), and its
      plane is taken, uncertain by half the jump ("crest_side").
    * The middle between the sides, near neither: it lies behind the crest of the
      near side, which the ray meets in front of it. The near side's plane extended
      to the ray is nearer than the crest (its depth grows faster and faster up to
      the silhouette), the middle farther: the ray's depth is the middle of that
      bracket, uncertain by half its width ("behind_crest").
    * Otherwise (no edge between the pixels, or both sides near the middle: steep
      smooth ground), the middle where it lies within the range of the center's
      four pixels, or beyond them but within that of the pixels near the center
      (_center_reach: smoothing across an edge narrows the center's own four) on
      the side the four lean to."""
    around, _ = _center_block(depth, valid)
    if around is None:
        return None
    m, sm = middle
    pairs = _center_edges(depth, valid, level_m)
    if len(around) >= 2 and (pairs is None or any(edge for _, _, edge in pairs)):
        # An edge runs between them (or that cannot be told): split them at the jump
        # the middle falls in where that is an edge's (only pairs an edge separates
        # span it; a ray meets no ground farther than the middle, and three surfaces
        # may meet at the center), else at their largest, whether or not it stands
        # out from the rest (a face seen edge-on spreads one side over tens of meters).
        def edge_gap(j: int) -> bool:
            spans = [edge for lo, hi, edge in pairs or [] if lo <= around[j] and hi >= around[j + 1]]
            return bool(spans) and all(spans)

        inside = [j for j in range(len(around) - 1) if around[j] <= m < around[j + 1] and edge_gap(j)]
        k = inside[0] if inside else int(np.argmax(np.diff(around)))
        gap = float(around[k + 1] - around[k])
        sides = [_side_plane(depth, valid, float(np.mean(part)), 0.5 * gap) for part in (around[: k + 1], around[k + 1:])]
        near = [v for v in sides if abs(v[0] - m) <= CALIB_SIDE_SIGMAS * sm]
        if len(near) == 1:
            v, sv = near[0]
            if near[0] is sides[1] and len(around) - (k + 1) < k + 1:
                # The middle is on the far side, seen in fewer of the four pixels
                # than the near one: the crest most likely covers the ray, which then
                # meets it first. Which side the ray takes is uncertain by the gap.
                return sides[0][0], max(0.5 * gap, sm), "crest_side"
            return (m, sm, "tile_middle") if sm <= sv else (v, sm, "center_side")
        if not near and sides[0][0] < m < sides[1][0]:
            lo = sides[0][0]
            return 0.5 * (lo + m), max(0.5 * (m - lo), sm), "behind_crest"
    lo, hi = _center_reach(depth, valid)
    if around[0] - sm <= m <= around[-1] + sm:
        return m, sm, "tile_middle"
    if min(around[0], lo) - sm <= m <= max(around[-1], hi) + sm:
        # Beyond the center's own pixels, only on the side they lean to: smoothed
        # across an edge, they mix its two sides, more of the one the ray meets. On
        # the other, the ray most likely meets a crest in front of the middle.
        mean, other = float(np.mean(around)), (lo if m > around[-1] else hi)
        if abs(m - mean) <= abs(other - mean):
            return m, sm, "tile_middle"
    return None


def _center_edges(depth: np.ndarray, valid: np.ndarray, level_m: float) -> list[tuple[float, float, bool]] | None:
    """Each pair of neighbouring image-center pixels: its nearer and its farther
    depth (m, up to the offset) and whether an occlusion edge separates them; None
    where that cannot be read (a line runs off the image or its steps are invalid).

    Each pair's step, down its column or along its row, is an edge where it is over
    CALIB_CENTER_EDGE_STEPS times the steps CALIB_CENTER_REACH_PX to +2 pixels away
    on that line (the least of those on each side, then the larger side: the far
    steps lie beyond the few pixels over which a monocular model smooths an edge)
    and over CALIB_CENTER_GAP_LEVELS level-ground steps (level_m, s cot e): along a
    row, where depth barely changes, noise alone would pass the first test. A face
    seen almost edge-on spreads the pixels over tens of meters too, but its steps
    grow smoothly. depth, valid: (H, W)."""
    h, w = depth.shape
    rs, cs = _center_rows_cols(h, w)
    n = CALIB_CENTER_REACH_PX
    d = np.where(valid, depth, np.nan)
    lines = []
    if len(rs) == 2:  # pairs down the center columns
        if rs[0] - n - 2 < 0 or rs[1] + n + 2 > h - 1:
            return None
        lines += [d[rs[0] - n - 2:rs[1] + n + 3, c] for c in cs]
    if len(cs) == 2:  # pairs along the center rows
        if cs[0] - n - 2 < 0 or cs[1] + n + 2 > w - 1:
            return None
        lines += [d[r, cs[0] - n - 2:cs[1] + n + 3] for r in rs]
    edges = []
    for line in lines:
        steps = np.abs(np.diff(line))
        near, far = steps[:3], steps[-3:]
        if not np.isfinite(steps[n + 2]) or not (np.isfinite(near).any() or np.isfinite(far).any()):
            return None
        beside = max(float(np.nanmin(side)) for side in (near, far) if np.isfinite(side).any())
        a, b = float(line[n + 2]), float(line[n + 3])
        edges.append((min(a, b), max(a, b),
                      bool(steps[n + 2] > max(CALIB_CENTER_EDGE_STEPS * beside, CALIB_CENTER_GAP_LEVELS * level_m))))
    return edges


def _center_reach(depth: np.ndarray, valid: np.ndarray) -> tuple[float, float]:
    """The least and greatest depth (m, up to the offset) of the terrain pixels within
    CALIB_CENTER_REACH_PX pixels of the image center: where depth smoothed across an
    occlusion edge has pulled the center's own pixels together, the edge's sides are
    still found this far out. depth, valid: (H, W)."""
    h, w = depth.shape
    r = CALIB_CENTER_REACH_PX
    near = np.s_[max(h // 2 - r, 0):h // 2 + r, max(w // 2 - r, 0):w // 2 + r]
    seen = depth[near][valid[near]]
    return float(seen.min()), float(seen.max())


def _center_side(depth: np.ndarray, valid: np.ndarray, middle: tuple[float, float]) -> float | None:
    """Where the image-center pixels straddle an occlusion edge: the side the tile's
    middle (depth, sigma in m, _tile_middle_depth) falls on, extended to the center
    ray (_side_at_center), when it alone lies within CALIB_SIDE_SIGMAS sigmas of the middle; None
    otherwise (no edge, or the middle between both sides: the ray may meet the face
    between them)."""
    around, k = _center_block(depth, valid)
    if around is None or k is None:
        return None
    gap = float(around[k + 1] - around[k])
    sides = [_side_at_center(depth, valid, float(np.mean(part)), 0.5 * gap) for part in (around[: k + 1], around[k + 1:])]
    near = [v for v in sides if abs(v - middle[0]) <= CALIB_SIDE_SIGMAS * middle[1]]
    return near[0] if len(near) == 1 else None


def _center_rows_cols(h: int, w: int) -> tuple[list[int], list[int]]:
    """The rows and the columns of the (up to 4) pixels around the image-center ray
    of an h x w image: two each where the size is even, one where it is odd."""
    return sorted({(h - 1) // 2, h // 2}), sorted({(w - 1) // 2, w // 2})


def _center_block(depth: np.ndarray, valid: np.ndarray) -> tuple[np.ndarray | None, int | None]:
    """The (up to 4) depths around the image-center ray, sorted, when they are all
    terrain (else None), and the index k of an occlusion edge between around[k] and
    around[k + 1] (None when there is none)."""
    h, w = depth.shape
    rs, cs = _center_rows_cols(h, w)
    if not valid[np.ix_(rs, cs)].all():
        return None, None
    around = np.sort(depth[np.ix_(rs, cs)].ravel())
    if len(around) < 2:
        return around, None
    gaps = np.diff(around)
    k = int(np.argmax(gaps))
    # Neighbouring rows of level ground differ by less than a few meters per pixel; a
    # jump of many times the rest of the spread is an occlusion edge.
    rest = float(np.ptp(around[: k + 1]) + np.ptp(around[k + 1:]))
    return around, (k if gaps[k] > CALIB_CENTER_JUMP_GAIN * max(rest, 1e-9) else None)


def center_offset_uncertainty_m(camera: OrthoCamera, depth: np.ndarray, valid: np.ndarray) -> float:
    """How far the offset b may be off because the image-center ray falls on an occlusion edge or a
    face seen edge-on.

    Half the depth spread of the pixels around it where that spread is over CALIB_CENTER_SPREAD_STEPS
    times level ground's step between rows (s cot e), or it has a jump; else 0.

    Parameters
    ----------
    camera : OrthoCamera
    depth : (H, W) float64
        Metric depth up to b, meters along the view.
    valid : (H, W) bool
        Terrain pixels.

    Returns
    -------
    float
        Meters along the view.
    """
    around, k = _center_block(depth, valid)
    if around is None:
        return 0.0
    spread = float(around[-1] - around[0])
    level_step = camera.pixel_size_m / np.tan(camera.elevation_rad)
    return 0.5 * spread if k is not None or spread > CALIB_CENTER_SPREAD_STEPS * level_step else 0.0


def _side_at_center(depth: np.ndarray, valid: np.ndarray, side_m: float, within_m: float) -> float:
    """One side of an occlusion edge extended to the image-center ray: a plane
    through the pixels of the 4 x 4 block around the center whose depth is within
    `within_m` of the side's, evaluated there (the side's mean if they are too few)."""
    return _side_plane(depth, valid, side_m, within_m)[0]


def _side_plane(depth: np.ndarray, valid: np.ndarray, side_m: float, within_m: float) -> tuple[float, float]:
    """_side_at_center's value (m) and how far it may be off (m): half the plane's
    depth step per row, as the center ray lies half a row from the pixels' centers
    (inf where the pixels are too few for a plane)."""
    h, w = depth.shape
    r, c = np.mgrid[max(h // 2 - 2, 0):min(h // 2 + 2, h), max(w // 2 - 2, 0):min(w // 2 + 2, w)]
    d = depth[r, c]
    mine = valid[r, c] & (np.abs(d - side_m) < within_m)
    design = np.stack([np.ones(int(mine.sum())), c[mine] + 0.5 - w / 2, r[mine] + 0.5 - h / 2], axis=1)
    if len(design) < 4 or np.linalg.matrix_rank(design) < 3:
        return side_m, np.inf
    sol = np.linalg.lstsq(design, d[mine], rcond=None)[0]
    return float(sol[0]), 0.5 * abs(float(sol[2]))
