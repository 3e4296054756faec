"""Compiled inner loops of the terrain stage (numba, cached on disk).

Each kernel is one pass over the arrays it must touch, doing per element what the
numpy version did in several whole-array passes (timings against a plain copy of
the same bytes: docs/benchmarks.md). Parallel loops write disjoint outputs; partial
results per chunk are combined in a fixed order, so results do not depend on the
thread count: same inputs, same bytes.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..bundle.codecs import quantize_shares
from ..jit import parallel_kernel

_TILE = 64  # grid vertices per side of a rasterization tile
# A texel whose layer shares are all at least this at its four taps gets 255 of that
# layer: the largest-remainder rule gives a layer everything above 254.5/255 =
# 0.998039 of the sum, and shares sum to 1 to float32 rounding (~1e-6), far inside
# the margin.
_SOLID_SHARE = 0.9981


@parallel_kernel
def build_columns(depth_m, sin_e, cos_e, center_y_m, pixel_size_m, ground_x, ground_z, ts, ys, srcs, counts,
                  extent_xz):
    """Per image column, the valid pixels' slice samples from the bottom row up (the
    order of increasing t on terrain), then sorted by t (stable insertion sort, so
    equal t keep bottom-up order; near-sorted columns cost one pass).

    depth_m: float64 (H, W), NaN = no terrain; ground_x, ground_z: float64 (4,), a
    pixel's world x (or z) = [0] + X [1] + Y [2] + d [3] with (X, Y) its image offsets
    and d its depth, in meters. Outputs (filled here):
    ts: float64 (W, H + 2) t (meters along h) of the k-th sample of column c at
    [c, k + 1], with sentinels -inf before and +inf after the samples (branch-free
    search); ys: float64 (W, H) its height at [c, k]; srcs: int64 (W, H) its flat
    pixel index row*W+col; counts: int64 (W,) samples per column. Column-major, so
    that a column's samples are contiguous for the walks of sample_grid;
    extent_xz: float64 (ceil(W/64), 4) per column block, min x, min z, max x, max z
    of the samples' ground positions (inf where a block has none)."""
    h, w = depth_m.shape
    n_blocks = (w + 63) // 64
    for b in prange(n_blocks):
        c0, c1 = b * 64, min(w, b * 64 + 64)
        x_lo, z_lo, x_hi, z_hi = np.inf, np.inf, -np.inf, -np.inf
        for c in range(c0, c1):
            counts[c] = 0
            ts[c, 0] = -np.inf
        unsorted = np.zeros(c1 - c0, np.bool_)
        for r in range(h - 1, -1, -1):
            y_off = (h / 2 - (r + 0.5)) * pixel_size_m
            for c in range(c0, c1):
                d = depth_m[r, c]
                if math.isfinite(d):
                    k = counts[c]
                    t = y_off * sin_e + d * cos_e
                    if t < ts[c, k]:
                        unsorted[c - c0] = True
                    ts[c, k + 1] = t
                    ys[c, k] = center_y_m + y_off * cos_e - d * sin_e
                    srcs[c, k] = r * w + c
                    counts[c] = k + 1
                    x_off = ((c + 0.5) - w / 2) * pixel_size_m
                    x = ground_x[0] + x_off * ground_x[1] + y_off * ground_x[2] + d * ground_x[3]
                    z = ground_z[0] + x_off * ground_z[1] + y_off * ground_z[2] + d * ground_z[3]
                    x_lo, x_hi = min(x_lo, x), max(x_hi, x)
                    z_lo, z_hi = min(z_lo, z), max(z_hi, z)
        extent_xz[b, 0], extent_xz[b, 1], extent_xz[b, 2], extent_xz[b, 3] = x_lo, z_lo, x_hi, z_hi
        for c in range(c0, c1):
            n = counts[c]
            for m in range(n + 1, h + 2):
                ts[c, m] = np.inf
            if unsorted[c - c0]:
                for k in range(1, n):
                    t, y, s = ts[c, k + 1], ys[c, k], srcs[c, k]
                    m = k
                    while m > 0 and ts[c, m] > t:
                        ts[c, m + 1], ys[c, m], srcs[c, m] = ts[c, m], ys[c, m - 1], srcs[c, m - 1]
                        m -= 1
                    ts[c, m + 1], ys[c, m], srcs[c, m] = t, y, s


@njit(inline="always")
def _first_at_least(ts, c, n, q, guess):
    """Sample index k in [0, n] of the first sample of column c with t >= q (n: none).

    Samples sit at [c, 1..n] of ts with -inf / +inf sentinels around them, so the
    walk from the previous answer (`guess`, < 0: none) needs no bounds checks; long
    walks give way to binary search."""
    m = min(max(guess, 0), n) + 1
    for _ in range(8):
        if ts[c, m] < q:
            m += 1
        elif ts[c, m - 1] >= q:
            m -= 1
        else:
            return m - 1
    lo, hi = 1, n + 1
    while lo < hi:
        mid = (lo + hi) // 2
        if ts[c, mid] < q:
            lo = mid + 1
        else:
            hi = mid
    return lo - 1


@njit(inline="always")
def _sample_column(ts, ys, srcs, counts, c, q, max_gap_m, near_reach_m, ptr):
    """(height or NaN, nearest source pixel or -1) at distance q in column c: linear
    between the two samples bracketing q unless they are more than max_gap_m apart;
    the nearest sample's height up to near_reach_m in front of it."""
    if c < 0 or c >= counts.shape[0]:
        return np.nan, -1
    n = counts[c]
    if n == 0:
        return np.nan, -1
    hi = _first_at_least(ts, c, n, q, ptr[c])
    ptr[c] = hi
    lo_ok, hi_ok = hi > 0, hi < n
    t_lo, t_hi = ts[c, hi], ts[c, hi + 1]  # sentinels where missing
    height = np.nan
    if lo_ok and hi_ok:
        gap = t_hi - t_lo
        if gap <= max_gap_m:
            frac = (q - t_lo) / gap if gap > 0 else q - t_lo
            height = ys[c, hi - 1] + (ys[c, hi] - ys[c, hi - 1]) * frac
    elif hi == 0 and t_hi - q <= near_reach_m:
        # Just in front of the column's nearest sample, between it and the tile's
        # edge (the lowest pixel's center lies inside the tile): that sample's height,
        # so steep ground reaching the border is not left to the fill. (Not a line
        # through the first two: at a tile's side wall they share one t.)
        height = ys[c, 0]
    if hi_ok and (not lo_ok or t_hi - q < q - t_lo):
        return height, srcs[c, hi]
    if lo_ok:
        return height, srcs[c, hi - 1]
    return height, -1


@parallel_kernel
def sample_grid(ts, ys, srcs, counts, xs_m, zs_m, center_x_m, center_z_m, cos_a, sin_a, pixel_size_m, width_px,
                max_gap_m, near_reach_m, height_m, source_px, visible, n_threads):
    """Bird's-eye samples of the visible terrain at every grid vertex (z_i, x_j).

    xs_m: float64 (R,) vertex x per grid column; zs_m: float64 (R,) vertex z per grid
    row. Outputs (R, R): height_m float64 (NaN = hidden), source_px int64 (nearest
    source pixel of a visible vertex, -1 for a hidden one), visible bool. n_threads:
    numba.get_num_threads() (an argument: the kernel could not be cached asking it).
    near_reach_m: how far in front of a column's nearest sample it still gives its
    height, meters (defaults.NEAR_EDGE_REACH_GAPS of max_gap_m).
    A vertex interpolates linearly in t within the two image columns bracketing it,
    then across them (camera.slice_coords gives the column and t)."""
    r_rows, r_cols = zs_m.shape[0], xs_m.shape[0]
    inv_px = 1.0 / pixel_size_m  # a multiply per vertex, not a divide
    half_w = width_px / 2 - 0.5
    # Bands of rows, at least 16 of them, dealt to the threads in turn (thread t
    # takes bands t, t + T, ...): the work per band is uneven, hidden ground is
    # cheap, and contiguous halves left one thread idle a third of the run.
    band_rows = max(8, min(_TILE, r_rows // 16))
    n_bands = (r_rows + band_rows - 1) // band_rows
    n_threads = max(1, min(n_threads, n_bands))
    for thread in prange(n_threads):
        for band in range(thread, n_bands, n_threads):
            i0, i1 = band * band_rows, min(r_rows, band * band_rows + band_rows)
            # Consecutive grid rows hit nearby samples of each column: walk from there.
            ptr = np.full(width_px, -1, np.int64)
            # Tiles, because a grid row runs diagonally through the (sample, column)
            # arrays: a tile's samples fit the caches and the TLB, a whole row's do not.
            for j0 in range(0, r_cols, _TILE):
                j1 = min(r_cols, j0 + _TILE)
                for i in range(i0, i1):
                    dz = zs_m[i] - center_z_m
                    for j in range(j0, j1):
                        dx = xs_m[j] - center_x_m
                        col_f = (dx * cos_a - dz * sin_a) * inv_px + half_w
                        t = dx * sin_a + dz * cos_a
                        c0 = int(math.floor(col_f))
                        w1 = col_f - c0
                        h0, s0 = _sample_column(ts, ys, srcs, counts, c0, t, max_gap_m, near_reach_m, ptr)
                        h1, s1 = _sample_column(ts, ys, srcs, counts, c0 + 1, t, max_gap_m, near_reach_m, ptr)
                        f0, f1 = math.isfinite(h0), math.isfinite(h1)
                        if f0 and f1:
                            height_m[i, j] = h0 + (h1 - h0) * w1
                        elif f0:
                            height_m[i, j] = h0
                        else:
                            height_m[i, j] = h1
                        visible[i, j] = f0 or f1
                        if f0 or f1:
                            source_px[i, j] = s0 if (w1 < 0.5 and s0 >= 0) or s1 < 0 else s1
                        else:
                            source_px[i, j] = -1  # a hidden vertex has no source of its own


@parallel_kernel
def halve_masked(values, known, coarse, coarse_known):
    """One pyramid level down: the mean of the known cells of each 2 x 2 block (an
    odd last row or column repeated); a block with none is unknown (value 0).

    values: float64 (h, w); known: bool (h, w); coarse: float64 and coarse_known:
    bool, both (ceil(h/2), ceil(w/2))."""
    h, w = values.shape
    ch, cw = coarse.shape
    for i in prange(ch):
        for j in range(cw):
            s = 0.0
            n = 0
            for r in (min(2 * i, h - 1), min(2 * i + 1, h - 1)):
                for c in (min(2 * j, w - 1), min(2 * j + 1, w - 1)):
                    if known[r, c]:
                        s += values[r, c]
                        n += 1
            coarse_known[i, j] = n > 0
            coarse[i, j] = s / n if n > 0 else 0.0


@parallel_kernel
def upsample_unknowns(coarse, unknown, h, w, flat):
    """Start the unknown cells of a row-major (h, w) field `flat` from the bilinear
    upsampling (x2, cell centers aligned, edges clamped) of the coarser level.

    coarse: float64 (ceil(h/2), ceil(w/2)); unknown: int64 (U,) flat indices."""
    ch, cw = coarse.shape
    for k in prange(unknown.shape[0]):
        idx = unknown[k]
        fy, r0, r1 = _tap(idx // w, 2, ch)
        fx, c0, c1 = _tap(idx % w, 2, cw)
        top = coarse[r0, c0] * (1 - fx) + coarse[r0, c1] * fx
        bottom = coarse[r1, c0] * (1 - fx) + coarse[r1, c1] * fx
        flat[idx] = top * (1 - fy) + bottom * fy


@parallel_kernel
def relax_unknowns(flat, unknown, h, w, iterations, scratch):
    """Jacobi sweeps of the 4-neighbour Laplacian (replicated borders) over the
    unknown cells of a row-major (h, w) field `flat`, known cells held fixed.

    unknown: int64 (U,) flat indices; scratch: float64 (U,)."""
    n = unknown.shape[0]
    for _ in range(iterations):
        for k in prange(n):
            idx = unknown[k]
            r, c = idx // w, idx % w
            up = max(r - 1, 0) * w + c
            down = min(r + 1, h - 1) * w + c
            left = r * w + max(c - 1, 0)
            right = r * w + min(c + 1, w - 1)
            scratch[k] = 0.25 * (flat[up] + flat[down] + flat[left] + flat[right])
        for k in prange(n):
            flat[unknown[k]] = scratch[k]


@parallel_kernel
def gather_sources(voronoi, known_flat, source_px, labels_px, colors_px, class_out, colors_out):
    """Class and color of each vertex from the source pixel of its nearest visible
    vertex, in one pass.

    voronoi: int32 (R, R), 1-based rank of the nearest visible vertex among the
    visible ones in raster order (OpenCV's DIST_LABEL_PIXEL labels); known_flat:
    int64 (K,) flat indices of the visible vertices; source_px: int64 (R, R) flat
    pixel index per vertex; labels_px: uint8 (H * W,); colors_px: uint8 (H * W, 3).
    Outputs: class_out uint8 (R, R), colors_out uint8 (R, R, 3)."""
    h, w = voronoi.shape
    src_flat = source_px.reshape(h * w)
    for r in prange(h):
        for c in range(w):
            px = src_flat[known_flat[voronoi[r, c] - 1]]
            class_out[r, c] = labels_px[px]
            colors_out[r, c, 0] = colors_px[px, 0]
            colors_out[r, c, 1] = colors_px[px, 1]
            colors_out[r, c, 2] = colors_px[px, 2]


@parallel_kernel
def class_presence(class_idx, n_classes):
    """bool (C,): whether each class occurs in class_idx, uint8 (R, R), every value
    < C. An OR of one bit per vertex (no loop-carried memory, so SIMD) up to 63
    classes, a flag store per vertex beyond."""
    h, w = class_idx.shape
    n_chunks = min(h, 64)
    seen = np.zeros((n_chunks, n_classes), np.bool_)
    for chunk in prange(n_chunks):
        if n_classes <= 63:
            bits = np.int64(0)
            for r in range(chunk * h // n_chunks, (chunk + 1) * h // n_chunks):
                for c in range(w):
                    bits |= np.int64(1) << np.int64(class_idx[r, c])
            for ci in range(n_classes):
                seen[chunk, ci] = (bits >> ci) & 1 == 1
        else:
            for r in range(chunk * h // n_chunks, (chunk + 1) * h // n_chunks):
                for c in range(w):
                    seen[chunk, class_idx[r, c]] = True
    out = np.zeros(n_classes, np.bool_)
    for chunk in range(n_chunks):
        for ci in range(n_classes):
            out[ci] |= seen[chunk, ci]
    return out


@parallel_kernel
def block_layer_shares(class_idx, layer_of_class, k, out):
    """Share of each layer's vertices in k x k blocks of a vertex grid, the grid
    padded to a multiple of k by repeating its last row and column (k = 1: one-hot
    per vertex).

    class_idx: uint8 (R, R); layer_of_class: int64 (C,), the layer of each class
    (>= 0 for every class that occurs); out: float32 (L, ceil(R/k), ceil(R/k))."""
    h, w = class_idx.shape
    n_layers, bh, bw = out.shape
    inv = np.float32(1.0) / np.float32(k * k)
    for bi in prange(bh):
        counts = np.zeros((n_layers, bw), np.int32)
        for rr in range(bi * k, bi * k + k):
            r = min(rr, h - 1)
            for bj in range(bw):
                lo = bj * k
                if lo + k <= w:
                    # A block's row is mostly one class: one increment then
                    # (counting vertex by vertex into one counter waits on each
                    # increment); the comparison has no branch.
                    first = class_idx[r, lo]
                    diff = 0
                    for cc in range(lo + 1, lo + k):
                        diff |= class_idx[r, cc] ^ first
                    if diff == 0:
                        counts[layer_of_class[first], bj] += k
                        continue
                for cc in range(lo, lo + k):
                    counts[layer_of_class[class_idx[r, min(cc, w - 1)]], bj] += 1
        for li in range(n_layers):
            for bj in range(bw):
                out[li, bi, bj] = np.float32(counts[li, bj]) * inv


@parallel_kernel
def class_color_sums(class_idx, colors, n_classes):
    """(sums int64 (C, 3), counts int64 (C,)) of the uint8 colors (R, R, 3) of the
    vertices of each class. Integer sums: exact in any order."""
    h, w = class_idx.shape
    n_chunks = min(h, 64)
    part = np.zeros((n_chunks, n_classes, 4), np.int64)
    for chunk in prange(n_chunks):
        for r in range(chunk * h // n_chunks, (chunk + 1) * h // n_chunks):
            for c in range(w):
                k = class_idx[r, c]
                part[chunk, k, 0] += colors[r, c, 0]
                part[chunk, k, 1] += colors[r, c, 1]
                part[chunk, k, 2] += colors[r, c, 2]
                part[chunk, k, 3] += 1
    total = part.sum(axis=0)
    return total[:, :3].copy(), total[:, 3].copy()


@parallel_kernel
def texel_splat(fields, k, vertex_res, out):
    """uint8 splat weights at texel centers from per-layer fields.

    fields: float32 (L, h, w), the layer shares at block centers of k x k vertex
    blocks (k = 1: at the vertices); vertex_res: R; out: uint8 (A, A, L), zeroed by
    the caller (np.zeros: calloc, free on fresh pages; zeroing the rows here cost a
    third of the kernel), of which only the non-zero weights are written. Texel i's
    center sits at vertex coordinate (i + 0.5) / A * (R - 1); fields are sampled
    bilinearly there (clamped), then quantized to sum 255 (codecs.quantize_shares;
    bytes identical to codecs.quantize_weights of the sampled shares,
    tests/terrain/test_kernels.py)."""
    n_layers, fh, fw = fields.shape
    a_rows, a_cols = out.shape[0], out.shape[1]
    flat_out = out.reshape(a_rows * a_cols, n_layers)
    col_f = np.empty(a_cols)
    col_0 = np.empty(a_cols, np.int64)
    col_1 = np.empty(a_cols, np.int64)
    for j in range(a_cols):
        col_f[j], col_0[j], col_1[j] = _tap((j + 0.5) / a_cols * (vertex_res - 1), k, fw)
    # Texels j_start[c] .. j_start[c + 1] - 1 share their column taps (c, col_1).
    j_start = np.searchsorted(col_0, np.arange(fw + 1))
    # Per field sample: the layer whose share is (nearly) 1, -1 where none is (a texel
    # whose four taps share one such layer gets 255 of it: the rule gives the
    # dominant layer everything above 254.5/255, and most of a terrain is the inside
    # of one material), and the bit mask of the layers with any share (Gaussian
    # kernels are truncated: away from a seam the other layers' shares are exactly
    # 0; -1 = all layers, where they do not fit the mask).
    solid = np.full((fh, fw), -1, np.int64)
    present = np.zeros((fh, fw), np.int64)
    for r in prange(fh):
        for c in range(fw):
            bits = 0
            for li in range(n_layers):
                v = fields[li, r, c]
                if v >= _SOLID_SHARE:
                    solid[r, c] = li
                if v != 0:
                    bits |= 1 << li
            present[r, c] = bits if n_layers <= 62 else -1
    for i in prange(a_rows):
        w = np.empty(n_layers, np.float64)
        active = np.empty(n_layers, np.int64)
        tap0, tap1 = np.empty(n_layers), np.empty(n_layers)
        fr, r0, r1 = _tap((i + 0.5) / a_rows * (vertex_res - 1), k, fh)
        # Blend the two field rows once per texel row, then only across columns.
        rows = np.empty((n_layers, fw), np.float32)
        for li in range(n_layers):
            for c in range(fw):
                rows[li, c] = fields[li, r0, c] * (1 - fr) + fields[li, r1, c] * fr
        row_solid = np.empty(fw, np.int64)
        row_bits = np.empty(fw, np.int64)
        for c in range(fw):
            row_solid[c] = solid[r0, c] if solid[r0, c] == solid[r1, c] else -1
            row_bits[c] = present[r0, c] | present[r1, c]
        row0 = i * a_cols
        for c0 in range(fw):
            ja, jb = j_start[c0], j_start[c0 + 1]
            if ja == jb:
                continue
            c1 = col_1[ja]
            layer = row_solid[c0]
            if layer >= 0 and layer == row_solid[c1]:
                for j in range(ja, jb):
                    flat_out[row0 + j, layer] = 255
                continue
            # The layers with a share at any of the four taps; the others stay 0.
            bits = row_bits[c0] | row_bits[c1]
            low = bits & -bits
            high = bits ^ low
            if bits > 0 and high != 0 and high & (high - 1) == 0:
                la, lb = _bit_index(low), _bit_index(high)
                a0, a1, b0, b1 = rows[la, c0], rows[la, c1], rows[lb, c0], rows[lb, c1]
                for j in range(ja, jb):
                    fc = col_f[j]
                    wa = max(a0 * (1 - fc) + a1 * fc, 0.0)
                    wb = max(b0 * (1 - fc) + b1 * fc, 0.0)
                    if not _two_layer_shares(wa, wb, la, lb, 255.0, flat_out, row0 + j):
                        active[0], active[1], w[0], w[1] = la, lb, wa, wb
                        quantize_shares(w, active, 2, 255.0, flat_out, row0 + j)
                continue
            rest = high ^ (high & -high)  # bits with the two lowest cleared
            if bits > 0 and high != 0 and rest != 0 and rest & (rest - 1) == 0:
                la, lb, lc = _bit_index(low), _bit_index(high & -high), _bit_index(rest)
                a0, a1, b0, b1 = rows[la, c0], rows[la, c1], rows[lb, c0], rows[lb, c1]
                d0, d1 = rows[lc, c0], rows[lc, c1]
                for j in range(ja, jb):
                    fc = col_f[j]
                    wa = max(a0 * (1 - fc) + a1 * fc, 0.0)
                    wb = max(b0 * (1 - fc) + b1 * fc, 0.0)
                    wc = max(d0 * (1 - fc) + d1 * fc, 0.0)
                    if not _three_layer_shares(wa, wb, wc, la, lb, lc, 255.0, flat_out, row0 + j):
                        active[0], active[1], active[2], w[0], w[1], w[2] = la, lb, lc, wa, wb, wc
                        quantize_shares(w, active, 3, 255.0, flat_out, row0 + j)
                continue
            m = 0
            for li in range(n_layers):
                if bits < 0 or bits >> li & 1:
                    active[m] = li
                    m += 1
            for q in range(m):
                tap0[q], tap1[q] = rows[active[q], c0], rows[active[q], c1]
            for j in range(ja, jb):
                fc = col_f[j]
                for q in range(m):
                    w[q] = tap0[q] * (1 - fc) + tap1[q] * fc
                quantize_shares(w, active, m, 255.0, flat_out, row0 + j)


@njit(inline="always")
def _bit_index(bit):
    i = 0
    while bit > 1:
        bit >>= 1
        i += 1
    return i


@njit(inline="always")
def _two_layer_shares(wa, wb, la, lb, total, out, row):
    """codecs.quantize_shares for the weights wa >= 0 of layer la and wb >= 0 of
    layer lb > la, all other layers 0: rounding half up, by the same float
    operations (its one-dominant-layer case gives the same bytes); False, out
    untouched, for the rare cases the general rule settles (no weight, or the
    rounded shares do not sum to total)."""
    s = wa + wb
    if s <= 0.0:
        return False
    qa, qb = np.floor(wa / s * total + 0.5), np.floor(wb / s * total + 0.5)
    if qa + qb != total:
        return False
    out[row, la], out[row, lb] = np.uint8(qa), np.uint8(qb)
    return True


@njit(inline="always")
def _three_layer_shares(wa, wb, wc, la, lb, lc, total, out, row):
    """codecs.quantize_shares for three layers la < lb < lc, whole (rounding half
    up, else the largest remainders: with three layers that is often needed), by
    the same float operations and without its scratch copies; False, out untouched,
    for a texel without weight."""
    s = wa + wb + wc
    if s <= 0.0:
        return False
    xa, xb, xc = wa / s * total, wb / s * total, wc / s * total
    qa, qb, qc = np.floor(xa + 0.5), np.floor(xb + 0.5), np.floor(xc + 0.5)
    if qa + qb + qc != total:
        qa, qb, qc = np.floor(xa), np.floor(xb), np.floor(xc)
        ra, rb, rc = xa - qa, xb - qb, xc - qc
        missing = total - (qa + qb + qc)
        # The rank of each remainder (ties to the lower layer) against missing.
        qa += 1.0 if (rb > ra) + (rc > ra) < missing else 0.0
        qb += 1.0 if (ra >= rb) + (rc > rb) < missing else 0.0
        qc += 1.0 if (ra >= rc) + (rb >= rc) < missing else 0.0
    out[row, la], out[row, lb], out[row, lc] = np.uint8(qa), np.uint8(qb), np.uint8(qc)
    return True


@njit(inline="always")
def _tap(v, k, n):
    """Bilinear taps (fraction, i0, i1) at vertex coordinate v of a field whose
    samples sit at block centers (i + 0.5) k - 0.5, clamped to [0, n - 1]."""
    x = (v + 0.5) / k - 0.5
    x = min(max(x, 0.0), n - 1.0)
    i0 = min(int(x), max(n - 2, 0))
    i1 = min(i0 + 1, n - 1)
    return x - i0, i0, i1


@njit(inline="always")
def ground_at(heights_m, x0_m, z0_m, size_x_m, size_z_m, x_m, z_m):
    """Bilinear height of the vertex grid heights_m (R, R; row 0 = south, spanning
    [x0, x0 + size_x] x [z0, z0 + size_z]) at (x_m, z_m), clamped to the grid."""
    r = heights_m.shape[0] - 1
    c = min(max((x_m - x0_m) / size_x_m * r, 0.0), float(r))
    q = min(max((z_m - z0_m) / size_z_m * r, 0.0), float(r))
    j0, i0 = min(int(c), r - 1), min(int(q), r - 1)
    tc, tq = c - j0, q - i0
    south = heights_m[i0, j0] * (1.0 - tc) + heights_m[i0, j0 + 1] * tc
    north = heights_m[i0 + 1, j0] * (1.0 - tc) + heights_m[i0 + 1, j0 + 1] * tc
    return south * (1.0 - tq) + north * tq


@njit(cache=True)
def ground_heights(heights_m, x0_m, z0_m, size_x_m, size_z_m, x_m, z_m, out):
    """ground_at for points x_m, z_m (N,) into out (N,)."""
    for i in range(x_m.shape[0]):
        out[i] = ground_at(heights_m, x0_m, z0_m, size_x_m, size_z_m, x_m[i], z_m[i])


@njit(inline="always")
def _column_bound(ts, ys, counts, c, q, tan_e, lift_m, m_back, open_top):
    """(upper bound, prior) of hidden ground at distance q along column c, both NaN
    where the column says nothing: in a gap between samples, below the ray that lands
    on the far sample; beyond the last sample, below the ray that passed over it (when
    that ray met no terrain: open_top[c]). The prior is a valley under the bound: the
    crest's far side falls at m_back, the far sample's slope runs back to it."""
    if c < 0 or c >= counts.shape[0]:
        return np.nan, np.nan
    n = counts[c]
    if n == 0:
        return np.nan, np.nan
    hi = _first_at_least(ts, c, n, q, -1)
    if hi == 0:  # in front of the tile's near edge
        return np.nan, np.nan
    t_lo, y_lo = ts[c, hi], ys[c, hi - 1]
    if hi == n:
        if not open_top[c]:
            return np.nan, np.nan
        bound = y_lo + lift_m - (q - t_lo) * tan_e
        return bound, min(bound, y_lo - (q - t_lo) * m_back)
    t_hi, y_hi = ts[c, hi + 1], ys[c, hi]
    bound = y_hi + (t_hi - q) * tan_e
    # The visible slope just beyond the far sample, rising away, run back toward
    # the crest: where that ground falls away (the foot of a back slope) it rises
    # toward the crest, and the valley is no deeper than the ground allows. Not
    # steeper than the ray, which passed over it.
    m_front = 0.0
    k = hi + 2
    if k < n and ts[c, k + 1] - t_hi > 0:
        m_front = max(-tan_e, (ys[c, k] - y_hi) / (ts[c, k + 1] - t_hi))
    valley = max(y_lo - (q - t_lo) * m_back, y_hi - (t_hi - q) * m_front)
    return bound, min(bound, valley)


@parallel_kernel
def hidden_bounds(ts, ys, counts, xs_m, zs_m, center_x_m, center_z_m, cos_a, sin_a, pixel_size_m, width_px,
                  tan_e, lift_m, m_back, open_top, visible, bound_m, prior_m):
    """Line-of-sight bound and valley prior (float64 (R, R), NaN where none) at every
    hidden grid vertex (visible[i, j] False), from the two image columns bracketing
    it, interpolated across them as sample_grid does."""
    r_rows, r_cols = zs_m.shape[0], xs_m.shape[0]
    half_w = width_px / 2 - 0.5
    for i in prange(r_rows):
        dz = zs_m[i] - center_z_m
        for j in range(r_cols):
            if visible[i, j]:
                bound_m[i, j] = np.nan
                prior_m[i, j] = np.nan
                continue
            dx = xs_m[j] - center_x_m
            col_f = (dx * cos_a - dz * sin_a) / pixel_size_m + half_w
            t = dx * sin_a + dz * cos_a
            c0 = int(math.floor(col_f))
            w1 = col_f - c0
            b0, p0 = _column_bound(ts, ys, counts, c0, t, tan_e, lift_m, m_back, open_top)
            b1, p1 = _column_bound(ts, ys, counts, c0 + 1, t, tan_e, lift_m, m_back, open_top)
            if math.isfinite(b0) and math.isfinite(b1):
                bound_m[i, j] = b0 + (b1 - b0) * w1
                prior_m[i, j] = p0 + (p1 - p0) * w1
            elif math.isfinite(b0):
                bound_m[i, j], prior_m[i, j] = b0, p0
            else:
                bound_m[i, j], prior_m[i, j] = b1, p1
