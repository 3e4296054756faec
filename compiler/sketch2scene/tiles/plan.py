"""The tile grid of a world, decided before any tile is compiled."""
from __future__ import annotations

import re
from dataclasses import dataclass

from ..defaults import DETAIL_MAX_RESOLUTION, SPLAT_COARSE_SIGMA
from ..errors import fail
from ..terrain.filters import block_plan

MIN_TILE_RESOLUTION = 33
MAX_TILE_RESOLUTION = 4097
MAX_TILES_PER_SIDE = 256
_GRID = re.compile(r"^\s*([1-9][0-9]*)\s*[xX]\s*([1-9][0-9]*)\s*$")


def parse_tiles(text: str) -> tuple[int, int]:
    """"NxM" (N tiles east, M north) -> (N, M); S2S-E160 on anything else."""
    m = _GRID.match(str(text))
    if not m:
        raise fail("S2S-E160", "--tiles must be NxM (tiles east x tiles north), e.g. 8x8", actual=text)
    n, k = int(m.group(1)), int(m.group(2))
    if n > MAX_TILES_PER_SIDE or k > MAX_TILES_PER_SIDE:
        raise fail("S2S-E160", f"--tiles allows at most {MAX_TILES_PER_SIDE} tiles a side", actual=text)
    return n, k


def _is_pow2(n: int) -> bool:
    return n > 0 and n & (n - 1) == 0


def check_tile_resolution(r: int) -> int:
    """r when it is 2^n + 1 within Unity's heightmap range, else S2S-E160."""
    if not (MIN_TILE_RESOLUTION <= r <= MAX_TILE_RESOLUTION and _is_pow2(r - 1)):
        raise fail("S2S-E160", f"--tile-resolution must be 2^n+1 in {MIN_TILE_RESOLUTION}..{MAX_TILE_RESOLUTION}", actual=r)
    return r


def default_alphamap_resolution(tile_resolution: int) -> int:
    """Splat texels a side of a tile: 2 (R - 1) up to 2048, as the direct sketch
    route's (sketch.direct.direct_alphamap_resolution), a power of two for Unity."""
    from ..sketch.direct import direct_alphamap_resolution

    return direct_alphamap_resolution(tile_resolution)


@dataclass(frozen=True)
class TilePlan:
    """An N x M grid of square-celled tiles over a world of size_x_m x size_z_m.

    The world grid has N (R - 1) + 1 by M (R - 1) + 1 vertices; tile (i, j) owns
    columns i (R - 1) .. i (R - 1) + R - 1 and rows j (R - 1) .. j (R - 1) + R - 1
    (its edges shared with its neighbours). Its splat and details are compiled over
    `margin` more vertices on every side, so what crosses an edge blends the same
    on both sides."""

    count: tuple[int, int]  # (N east, M north)
    tile_resolution: int  # R = 2^n + 1
    alphamap_resolution: int  # A texels a side, per tile
    detail_resolution: int  # D a side, per tile
    x0_m: float
    z0_m: float
    size_x_m: float
    size_z_m: float
    margin: int  # vertices beyond each edge a tile's splat is compiled over

    @property
    def world_resolution(self) -> tuple[int, int]:
        """(columns, rows) of the whole world's vertex grid."""
        r = self.tile_resolution - 1
        return self.count[0] * r + 1, self.count[1] * r + 1

    @property
    def tile_size_m(self) -> tuple[float, float]:
        """(east, north) side of one tile, meters."""
        return self.size_x_m / self.count[0], self.size_z_m / self.count[1]

    @property
    def cell_m(self) -> tuple[float, float]:
        """(east, north) spacing of the world's height samples, meters."""
        cols, rows = self.world_resolution
        return self.size_x_m / (cols - 1), self.size_z_m / (rows - 1)

    def indices(self) -> list[tuple[int, int]]:
        """j-major, as the manifest lists them."""
        return [(i, j) for j in range(self.count[1]) for i in range(self.count[0])]

    def origin(self, index: tuple[int, int]) -> tuple[int, int]:
        """(column, row) of the tile's south-west vertex on the world grid."""
        r = self.tile_resolution - 1
        return index[0] * r, index[1] * r


def plan_tiles(count: tuple[int, int], tile_resolution: int, x0_m: float, z0_m: float, size_x_m: float,
               size_z_m: float, splat_blend_m: float, alphamap_resolution: int | None = None) -> TilePlan:
    """The grid, with the margin the splat blend needs (its Gaussian support on the
    blocks it runs on, plus the bilinear taps), a multiple of that block so every
    tile's blocks are the world's (R - 1 is a power of two: a power-of-two block
    divides it), and whole texels of the tile's splat."""
    n, m = count
    if n < 1 or m < 1:
        raise fail("S2S-E160", "a tile grid needs at least one tile each way", actual=list(count))
    r = check_tile_resolution(int(tile_resolution))
    a = int(alphamap_resolution) if alphamap_resolution else default_alphamap_resolution(r)
    if not (16 <= a <= 4096 and _is_pow2(a)):
        raise fail("S2S-E160", f"--alphamap-resolution must be a power of two in 16..4096 (with R {r})", actual=a)
    if not (size_x_m > 0 and size_z_m > 0):
        raise fail("S2S-E160", "the world's size must be positive", actual=[size_x_m, size_z_m])
    cell = max(size_x_m / (n * (r - 1)), size_z_m / (m * (r - 1)))
    sigma = max(splat_blend_m / cell, 0.0)
    block, coarse_sigma = block_plan(sigma, SPLAT_COARSE_SIGMA) if sigma > 0 else (1, 0.0)
    blocks = int(4.0 * coarse_sigma + 0.5) + 3
    margin = block * blocks
    margin += margin % 2
    margin = max(margin, 4)
    if margin * a % (r - 1):  # the margin must be whole texels of the tile's
        step = (r - 1) // a
        margin = -(-margin // step) * step
    return TilePlan((n, m), r, a, min(a, DETAIL_MAX_RESOLUTION), float(x0_m), float(z0_m), float(size_x_m),
                    float(size_z_m), int(margin))
