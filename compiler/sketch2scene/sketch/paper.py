"""The paper under a sketch: its color and its uneven lighting, as a smooth field,
and the picture white-balanced against it (ink as reflectance: 1 = bare paper).

A phone photo of gray paper under a desk lamp and a PNG drawn on white are read by
the same classifier after this step: inks are multiplicative (paper color x ink
transmittance x light), so dividing by the paper field in linear light removes the
paper's tint, the light's color cast and its falloff at once.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..defaults import PaperOptions
from ..geometry.srgb import linear_to_srgb, srgb_to_linear


@dataclass
class Paper:
    """field_lin: float32 (H, W, 3) linear RGB of bare paper at every pixel; rgb: its
    mean sRGB 0..255; unevenness: (max - min) / max of its luminance over the page;
    blocks_used: share of the page's blocks whose paper was seen."""

    field_lin: np.ndarray
    rgb: tuple[int, int, int]
    unevenness: float
    blocks_used: float


def _design(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.stack([np.ones_like(u), u, v, u * u, u * v, v * v], axis=-1)


def estimate_paper(rgb_u8: np.ndarray, opts: PaperOptions | None = None) -> Paper:
    """The paper's color and lighting over a picture, as a smooth field.

    Each block of a blocks x blocks grid votes the bright end (the vote_percentile
    of lightness) of its low-chroma pixels; a quadratic surface per linear channel is
    fitted to the votes' bright envelope.

    Parameters
    ----------
    rgb_u8 : (H, W, 3) uint8
        The picture, sRGB.
    opts : PaperOptions, optional
        The votes' and the fit's rules; None: the defaults.

    Returns
    -------
    Paper
        field_lin float32 (H, W, 3) linear RGB in field_min..1; all ones (and rgb
        white) when fewer than min_votes blocks saw paper.
    """
    from skimage.color import rgb2lab

    opts = opts or PaperOptions()
    blocks = opts.blocks
    h, w = rgb_u8.shape[:2]
    step = max(1, int(max(h, w) // opts.read_px))
    small = rgb_u8[::step, ::step].astype(np.float32) / 255.0
    lab = rgb2lab(small)
    chroma = np.hypot(lab[..., 1], lab[..., 2])
    sh, sw = small.shape[:2]
    lin = srgb_to_linear(small)
    us, vs, votes = [], [], []
    n_blocks = 0
    for bi in range(blocks):
        for bj in range(blocks):
            r0, r1 = bi * sh // blocks, (bi + 1) * sh // blocks
            c0, c1 = bj * sw // blocks, (bj + 1) * sw // blocks
            if r1 <= r0 or c1 <= c0:
                continue
            n_blocks += 1
            L = lab[r0:r1, c0:c1, 0]
            ok = chroma[r0:r1, c0:c1] < opts.chroma_max
            if ok.sum() < opts.min_paper_share * ok.size:
                continue
            cut = np.percentile(L[ok], opts.vote_percentile)
            sel = ok & (L >= cut - opts.vote_band_l)
            votes.append(lin[r0:r1, c0:c1][sel].mean(axis=0))
            us.append(((c0 + c1) / 2) / sw - 0.5)
            vs.append(((r0 + r1) / 2) / sh - 0.5)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    if len(votes) < opts.min_votes:  # no paper seen: take the picture as white-balanced already
        field = np.ones((h, w, 3), np.float32)
        return Paper(field, (255, 255, 255), 0.0, len(votes) / max(n_blocks, 1))
    A = _design(np.array(us), np.array(vs))
    y = np.array(votes)
    # Light falls off smoothly (by a bounded share a block): a vote far darker than a
    # nearby block's allows is ink covering the block (a large gray area), not paper.
    lum = y @ np.array([0.2126, 0.7152, 0.0722])
    pos = np.stack([us, vs], -1) * blocks
    d = np.linalg.norm(pos[:, None] - pos[None], axis=-1)
    allowed = (lum[None, :] * opts.falloff_per_block ** d).max(axis=1)
    valid = lum >= opts.falloff_keep * allowed
    if valid.sum() >= opts.min_votes:
        A, y = A[valid], y[valid]
    # Paper is the bright envelope: asymmetric least squares (votes above the surface
    # weigh far more than those below), so blocks under a gray road, a wash of ink or
    # a page mostly shaded gray do not pull the paper down.
    wgt = np.ones(len(y))
    for _ in range(opts.fit_iterations):
        sw_ = np.sqrt(wgt)[:, None]
        coef, *_ = np.linalg.lstsq(A * sw_, y * sw_, rcond=None)
        above = (y - A @ coef).mean(axis=1) >= 0
        wgt = np.where(above, opts.above_weight, opts.below_weight)
    field = _design(xx / w - 0.5, yy / h - 0.5) @ coef
    field = np.clip(field.astype(np.float32), opts.field_min, 1.0)
    lum = field @ np.array([0.2126, 0.7152, 0.0722], np.float32)
    mean_rgb = tuple(int(round(float(v) * 255)) for v in linear_to_srgb(field.reshape(-1, 3).mean(axis=0)))
    return Paper(field, mean_rgb, float((lum.max() - lum.min()) / max(lum.max(), 1e-6)), len(votes) / max(n_blocks, 1))


def white_balance(rgb_u8: np.ndarray, paper: Paper, opts: PaperOptions | None = None) -> np.ndarray:
    """The picture on white paper under even light.

    A picture already on white (within opts.white_unevenness) is left as it is, so
    clean digital sketches keep their exact colors.

    Parameters
    ----------
    rgb_u8 : (H, W, 3) uint8
        The picture, sRGB.
    paper : Paper
        Its paper field (estimate_paper), same H x W.
    opts : PaperOptions, optional
        white_unevenness and white_min_srgb; None: the defaults.

    Returns
    -------
    (H, W, 3) float32
        sRGB 0..1: the linear picture divided by the paper field, clipped to 0..1.
    """
    opts = opts or PaperOptions()
    srgb = rgb_u8.astype(np.float32) / 255.0
    if paper.unevenness < opts.white_unevenness and min(paper.rgb) >= opts.white_min_srgb:
        return srgb
    return linear_to_srgb(srgb_to_linear(srgb) / paper.field_lin).astype(np.float32)


def find_page(rgb_u8: np.ndarray, opts: PaperOptions | None = None) -> np.ndarray | None:
    """The page's corners in a photo of paper on another ground (the color the picture's border shows).

    Parameters
    ----------
    rgb_u8 : (H, W, 3) uint8
        The photo, sRGB.
    opts : PaperOptions, optional
        The page_* rules; None: the defaults.

    Returns
    -------
    (4, 2) float64 or None
        The corners' x (column), y (row) in pixels of the photo: top-left, top-right,
        bottom-right, bottom-left. None when no quadrilateral covers page_min_area to
        page_max_area of the picture, the ground is as light as the page, or a side
        is under page_min_side of the picture's longer side.
    """
    import cv2

    opts = opts or PaperOptions()
    h, w = rgb_u8.shape[:2]
    step = max(1, int(max(h, w) // opts.page_read_px))
    from scipy import ndimage

    small = cv2.GaussianBlur(np.ascontiguousarray(rgb_u8[::step, ::step]), (5, 5), 0).astype(np.float32)
    # The ground around the page is what the picture's border shows: pixels like it,
    # connected to the border, are ground; the rest is the page.
    border = np.concatenate([small[:4].reshape(-1, 3), small[-4:].reshape(-1, 3),
                             small[:, :4].reshape(-1, 3), small[:, -4:].reshape(-1, 3)])
    ground = np.median(border, axis=0)
    spread = np.median(np.abs(border - ground).sum(axis=1))
    like = np.abs(small - ground).sum(axis=-1) <= opts.page_ground_spread * spread + opts.page_ground_slack
    lab, _ = ndimage.label(like)
    edge_labels = np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))
    outside = np.isin(lab, edge_labels[edge_labels > 0])
    mask = (~outside).astype(np.uint8) * 255
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((9, 9), np.uint8))
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if not contours:
        return None
    page = max(contours, key=cv2.contourArea)
    hull = cv2.convexHull(page)
    if cv2.contourArea(hull) < opts.page_min_area * mask.size or cv2.contourArea(hull) > opts.page_max_area * mask.size:
        return None  # no page, or the page fills the picture (nothing to correct)
    quad = cv2.approxPolyDP(hull, opts.page_corner_tolerance * cv2.arcLength(hull, True), True).reshape(-1, 2).astype(np.float64)
    if len(quad) != 4:
        return None
    inside = mask > 0
    lum = small.mean(axis=-1)
    if np.median(lum[~inside]) > opts.page_ground_light * np.percentile(lum[inside], 75):
        return None  # the "ground" is as light as the page: a drawing on paper, not a page on a desk
    s, d = quad.sum(axis=1), quad[:, 0] - quad[:, 1]
    quad = np.array([quad[np.argmin(s)], quad[np.argmax(d)], quad[np.argmax(s)], quad[np.argmin(d)]])
    quad = _refine_corners(quad, page.reshape(-1, 2).astype(np.float64)) * step
    sides = np.linalg.norm(quad - np.roll(quad, 1, axis=0), axis=1)
    if sides.min() < opts.page_min_side * max(h, w):
        return None
    return quad


def _refine_corners(quad: np.ndarray, outline: np.ndarray) -> np.ndarray:
    """Corners as the intersections of lines fitted to the outline along each side's
    middle 80%: a corner the polygon approximation cut off (a dim corner, a curl) is
    restored where its two sides meet."""
    lines = []
    for i in range(4):
        a, b = quad[i], quad[(i + 1) % 4]
        ab = b - a
        length = float(np.linalg.norm(ab))
        t = (outline - a) @ ab / max(length * length, 1e-9)
        rel = outline - a
        dist = np.abs(ab[0] * rel[:, 1] - ab[1] * rel[:, 0]) / max(length, 1e-9)
        near = outline[(t > 0.1) & (t < 0.9) & (dist < 0.03 * length)]
        if len(near) < 5:
            return quad
        mean = near.mean(axis=0)
        _, _, vt = np.linalg.svd(near - mean)
        lines.append((mean, vt[0]))
    out = []
    for i in range(4):
        (p1, d1), (p2, d2) = lines[i - 1], lines[i]
        m = np.array([d1, -d2]).T
        if abs(np.linalg.det(m)) < 1e-6:
            return quad
        t = np.linalg.solve(m, p2 - p1)
        out.append(p1 + t[0] * d1)
    out = np.array(out)
    # A refinement that moves a corner far (a bad fit) is not trusted.
    return out if np.abs(out - quad).max() < 0.15 * np.ptp(quad, axis=0).max() else quad


def deskew(rgb_u8: np.ndarray, opts: PaperOptions | None = None) -> tuple[np.ndarray, np.ndarray | None]:
    """The page of a photo as a rectangle, so no drawn detail is lost.

    Parameters
    ----------
    rgb_u8 : (H, W, 3) uint8
        The photo, sRGB.
    opts : PaperOptions, optional
        find_page's rules; None: the defaults.

    Returns
    -------
    page : (H', W', 3) uint8
        The page warped to a rectangle whose sides are the quadrilateral's longer
        opposite sides (bilinear, border replicated); the photo itself when no page is
        found.
    corners : (4, 2) float64 or None
        find_page's corners in the photo (x, y pixels), None when no page is found.
    """
    import cv2

    quad = find_page(rgb_u8, opts)
    if quad is None:
        return rgb_u8, None
    tl, tr, br, bl = quad
    out_w = int(round(max(np.linalg.norm(tr - tl), np.linalg.norm(br - bl))))
    out_h = int(round(max(np.linalg.norm(bl - tl), np.linalg.norm(br - tr))))
    dst = np.array([(0, 0), (out_w - 1, 0), (out_w - 1, out_h - 1), (0, out_h - 1)], np.float32)
    m = cv2.getPerspectiveTransform(quad.astype(np.float32), dst)
    page = cv2.warpPerspective(np.ascontiguousarray(rgb_u8), m, (out_w, out_h), flags=cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_REPLICATE)
    return page, quad
