"""A height grid as a surface: its normals and its cells as quads or triangles.

Grid convention (the Unity frame's): rows run along +z (row 0 = south), columns
along +x; vertex [i, j] of an (R, C) grid has the flat index i * C + j.
"""
from __future__ import annotations

import numpy as np


def heightfield_normals(heights_m: np.ndarray, dx_m: float, dz_m: float, dtype=np.float64) -> np.ndarray:
    """Unit normals of a heightfield in the Unity frame.

    np.gradient's differences (central inside, one-sided on the edges) and the
    vector (-gx, 1, -gz) over np.linalg.norm, by the same operations in the same
    order (same bits), without their stacked temporaries.

    Parameters
    ----------
    heights_m : (R, C) float, R and C >= 2
        Heights in meters; rows along z, columns along x.
    dx_m, dz_m : float
        Vertex spacing along x (columns) and z (rows), meters.
    dtype : np.float64 or np.float32
        Output type: float32 is the float64 result rounded once.

    Returns
    -------
    (R, C, 3) dtype
        Unit normals (x, y, z), y up.
    """
    h = np.asarray(heights_m, dtype=np.float64)
    out = np.empty((*h.shape, 3), dtype=dtype)
    gx, gz = np.empty_like(h), np.empty_like(h)
    gz[1:-1] = (h[2:] - h[:-2]) / (2.0 * dz_m)
    gz[0], gz[-1] = (h[1] - h[0]) / dz_m, (h[-1] - h[-2]) / dz_m
    gx[:, 1:-1] = (h[:, 2:] - h[:, :-2]) / (2.0 * dx_m)
    gx[:, 0], gx[:, -1] = (h[:, 1] - h[:, 0]) / dx_m, (h[:, -1] - h[:, -2]) / dx_m
    norm = gx * gx
    norm += 1.0
    norm += gz * gz
    np.sqrt(norm, out=norm)
    out[..., 0] = -gx / norm
    out[..., 1] = 1.0 / norm
    out[..., 2] = -gz / norm
    return out


def grid_quads(n_rows: int, n_cols: int) -> np.ndarray:
    """The cells of an (n_rows, n_cols) vertex grid as quads facing up (+Y) in the Unity frame: (a,
    north of a, north-east of a, east of a).

    Parameters
    ----------
    n_rows, n_cols : int
        Vertices per column and per row (>= 2).

    Returns
    -------
    ((n_rows - 1) * (n_cols - 1), 4) int64
        Flat vertex indices, cells in row-major order.
    """
    w = n_cols
    a = (np.arange(n_rows - 1)[:, None] * w + np.arange(w - 1)[None, :]).reshape(-1)
    return np.stack([a, a + w, a + w + 1, a + 1], axis=-1)


def grid_triangles(n_rows: int, n_cols: int, diagonal: str = "sw-ne") -> np.ndarray:
    """The cells of an (n_rows, n_cols) vertex grid as two triangles each, facing up
    (+Y) in the Unity frame (clockwise seen from above).

    Parameters
    ----------
    n_rows, n_cols : int
        Vertices per column and per row (>= 2).
    diagonal : "sw-ne" or "nw-se"
        The diagonal each cell is split along.

    Returns
    -------
    (2 * (n_rows - 1) * (n_cols - 1), 3) int64
        Flat vertex indices: every cell's first triangle (the one holding its
        south-west corner for "sw-ne", its north-west corner for "nw-se"), then
        every cell's second, cells in row-major order.
    """
    q = grid_quads(n_rows, n_cols)
    sw, nw, ne, se = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    if diagonal == "sw-ne":
        first, second = np.stack([sw, nw, ne], -1), np.stack([sw, ne, se], -1)
    elif diagonal == "nw-se":
        first, second = np.stack([sw, nw, se], -1), np.stack([se, nw, ne], -1)
    else:
        raise ValueError(f"diagonal must be 'sw-ne' or 'nw-se', not {diagonal!r}")
    return np.concatenate([first, second])
