"""Shared pieces of the exports: atomic output, resampling of the bundle's grids."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..bundle.writer import EXPORT_LISTING, check_output, export_folder_refusal, export_listing, staged_output


def _folder_rule(what: str) -> dict:
    return dict(may_replace=lambda d: export_folder_refusal(d, what), code="S2S-E140")


def check_folder_output(target: Path, what: str) -> None:
    """Fail (S2S-E140) before anything is built or written when the folder `target`
    could not be replaced by the export `what` (e.g. "Unreal export")."""
    check_output(Path(target), **_folder_rule(what))


def replace_folder(files: dict[str, bytes], target: Path, what: str) -> None:
    """Write `files` (relative path -> bytes) and their EXPORT_LISTING as the folder
    `target`, atomically (bundle.writer.staged_output: a temporary folder in the
    parent, swapped in). Only an empty folder or an earlier export holding exactly the
    files it listed is replaced (S2S-E140 otherwise, naming the files in the way)."""
    files = {**files, EXPORT_LISTING: export_listing(files)}
    with staged_output(Path(target), **_folder_rule(what)) as stage:
        for rel, data in sorted(files.items()):
            path = stage.folder / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)


def replace_file(data: bytes, target: Path) -> None:
    """Write one file atomically (a temporary folder in the parent, then a rename over
    the target); only a regular file is replaced (S2S-E140 otherwise)."""
    target = Path(target).absolute()
    with staged_output(target, replace_file=True, code="S2S-E140") as stage:
        path = stage.folder / target.name
        path.write_bytes(data)
        stage.publish = path


def _linear_weights(n_src: int, n_dst: int, mode: str) -> tuple[np.ndarray, np.ndarray]:
    """Indices i0 (n_dst,) and weights f of the linear interpolation that samples a
    grid of n_src values at n_dst positions. mode: "corners" (vertex grid -> vertex
    grid: dst 0 and n_dst - 1 land on src 0 and n_src - 1), "centers" (texels ->
    texels), "vertices_on_texels" (vertices over the extent of a texel grid)."""
    i = np.arange(n_dst, dtype=np.float64)
    if mode == "corners":
        pos = i * ((n_src - 1) / (n_dst - 1)) if n_dst > 1 else np.zeros(1)
    elif mode == "centers":
        pos = (i + 0.5) * (n_src / n_dst) - 0.5
    elif mode == "vertices_on_texels":
        pos = i / max(n_dst - 1, 1) * n_src - 0.5
    else:
        raise ValueError(f"unknown resampling mode {mode!r}")
    pos = np.clip(pos, 0.0, n_src - 1.0)
    i0 = np.minimum(np.floor(pos).astype(np.int64), max(n_src - 2, 0))
    return i0, pos - i0


def resample_blocks(grid: np.ndarray, rows: int, cols: int, mode: str = "corners", block_rows: int = 256,
                    row_pos: np.ndarray | None = None):
    """Bilinear resampling of a grid, separably, in blocks of rows: an 8129 x 8129 output with 8
    channels never holds more than one block (~130 MB) in float64.

    Parameters
    ----------
    grid : (H, W) or (H, W, C) array_like
        The values, any numeric dtype.
    rows, cols : int
        The output's size.
    mode : str
        Where the output samples fall on the grid (the same along both axes):
        "corners" (vertex grid -> vertex grid: first and last samples on the grid's
        first and last), "centers" (texels -> texels) or "vertices_on_texels"
        (vertices over the extent of a texel grid).
    block_rows : int
        Rows per block.
    row_pos : (rows,) array_like of float, optional
        Explicit fractional source rows instead of the mode's (columns keep the mode).

    Yields
    ------
    first_row : int
        The block's first output row.
    block : (n, cols) or (n, cols, C) float64
        Up to block_rows output rows.
    """
    g = np.asarray(grid)
    if row_pos is None:
        i0, f = _linear_weights(g.shape[0], rows, mode)
    else:
        pos = np.clip(np.asarray(row_pos, np.float64), 0.0, g.shape[0] - 1.0)
        i0 = np.minimum(np.floor(pos).astype(np.int64), max(g.shape[0] - 2, 0))
        f = pos - i0
    i1 = np.minimum(i0 + 1, g.shape[0] - 1)
    j0, fj = _linear_weights(g.shape[1], cols, mode)
    j1 = np.minimum(j0 + 1, g.shape[1] - 1)
    fr_shape = (-1,) + (1,) * (g.ndim - 1)
    fc_shape = (1, -1) + (1,) * (g.ndim - 2)
    for r0 in range(0, rows, block_rows):
        sl = slice(r0, min(r0 + block_rows, rows))
        fr = f[sl].reshape(fr_shape)
        tmp = g[i0[sl]].astype(np.float64) * (1.0 - fr) + g[i1[sl]].astype(np.float64) * fr
        yield r0, tmp[:, j0] * (1.0 - fj).reshape(fc_shape) + tmp[:, j1] * fj.reshape(fc_shape)


def resample(grid: np.ndarray, rows: int, cols: int, mode: str = "corners") -> np.ndarray:
    """Bilinear resampling of a grid, as resample_blocks does it, in one array.

    Parameters
    ----------
    grid : (H, W) or (H, W, C) array_like
        The values, any numeric dtype.
    rows, cols : int
        The output's size.
    mode : str
        "corners", "centers" or "vertices_on_texels" (resample_blocks).

    Returns
    -------
    (rows, cols) or (rows, cols, C) float64
    """
    g = np.asarray(grid)
    out = np.empty((rows, cols) + g.shape[2:], np.float64)
    for r0, blk in resample_blocks(g, rows, cols, mode):
        out[r0 : r0 + len(blk)] = blk
    return out
