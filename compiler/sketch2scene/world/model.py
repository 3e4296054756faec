"""The world model: terrain grid, terrain classes, water level and objects."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from scipy import ndimage

CLASSES = ["grass", "rock", "sand", "snow", "road", "water"]
CLASS_COLORS = {
    "grass": (0.30, 0.52, 0.20), "rock": (0.50, 0.48, 0.45), "sand": (0.86, 0.78, 0.56),
    "snow": (0.93, 0.95, 0.98), "road": (0.50, 0.42, 0.32), "water": (0.16, 0.38, 0.58),
}
# Object shapes the renderer draws: a box standing 2 m into the ground, a floating
# deck (a bridge), a tree; and a tree's crowns: a cone (a conifer), a round crown
# (a broadleaf tree), a round crown on a tall trunk (a palm).
SHAPES = ("box", "deck", "tree")
CROWNS = ("cone", "round", "palm")


class ViewOptions(Protocol):
    """What the renderer reads of a world's options (SynthOptions, RuggedOptions and
    WorldOptions all have these fields)."""

    size_px: int  # image width
    elevation_deg: float  # camera elevation below the horizon
    azimuth_deg: float  # camera heading about +Y, from +z toward +x
    terrain_size_m: float  # side of the square terrain
    relief_m: float  # height range of the ground (the rays start beyond it)
    seed: int  # the shading's noise


@dataclass
class WorldOptions:
    """The view of a world built by other means than a generator (the sketch's):
    size_px, elevation_deg, azimuth_deg, terrain_size_m, relief_m and seed, as
    ViewOptions describes them."""

    size_px: int = 768
    elevation_deg: float = 35.264
    azimuth_deg: float = 45.0
    terrain_size_m: float = 200.0
    relief_m: float = 30.0
    seed: int = 0


@dataclass
class WorldObject:
    """One object of a world as an exact shape (meters, Unity frame: +Y up, yaw
    about +Y); the renderer draws it and the truth lists it."""

    id: int
    category: str  # "building", "tree", "bridge", or a sketch's category name
    position_m: tuple[float, float, float]  # base center (a deck: its center at deck height)
    footprint_m: list[tuple[float, float]]  # [x, z] corners (boxes, decks) or crown circle polygon (trees)
    height_m: float
    yaw_rad: float  # Unity yaw: local x -> (cos yaw, -sin yaw) in (x, z)
    size_m: tuple[float, float]  # footprint width along local x, depth along local z
    color: tuple[float, float, float]  # linear-ish RGB in 0..1, as the renderer shades it
    shape: str = ""  # one of SHAPES; "" = by category ("tree" for trees, "box" otherwise)
    crown: str = "cone"  # a tree's crown, one of CROWNS

    def __post_init__(self) -> None:
        if not self.shape:
            self.shape = "tree" if self.category == "tree" else "box"


@dataclass
class World:
    """A square terrain of G x G height samples spanning options.terrain_size_m from
    (x0_m, z0_m), its terrain classes, one water level (None: no water) and its
    objects: what a generator or the sketch's builder makes and the renderer draws."""

    options: ViewOptions
    x0_m: float
    z0_m: float
    heights_m: np.ndarray  # float64 (G, G), row 0 = south, column 0 = west
    labels: np.ndarray  # uint8 (G, G) index into CLASSES
    water_level_m: float | None
    objects: list[WorldObject] = field(default_factory=list)
    features: dict = field(default_factory=dict)  # generator-specific truth (JSON-ready), copied into truth.json

    @property
    def cell_m(self) -> float:
        """Spacing of the height samples, meters."""
        return self.options.terrain_size_m / (self.heights_m.shape[0] - 1)

    def height_at(self, x, z) -> np.ndarray:
        """Bilinear terrain height at world points; points off the terrain take its nearest edge.

        Parameters
        ----------
        x, z : float or array of float
            World coordinates in meters (Unity frame: x east, z north), one shape.

        Returns
        -------
        ndarray of float64
            Heights y in meters, the shape of x.
        """
        g = self.heights_m.shape[0] - 1
        x, z = np.asarray(x, dtype=np.float64), np.asarray(z, dtype=np.float64)
        cols = np.clip((x.reshape(-1) - self.x0_m) / self.cell_m, 0, g)
        rows = np.clip((z.reshape(-1) - self.z0_m) / self.cell_m, 0, g)
        return ndimage.map_coordinates(self.heights_m, [rows, cols], order=1, mode="nearest").reshape(x.shape)

    def label_at(self, x, z) -> np.ndarray:
        """Terrain class of the nearest grid vertex at world points (clipped to the terrain).

        Parameters
        ----------
        x, z : float or array of float
            World coordinates in meters (Unity frame: x east, z north), one shape.

        Returns
        -------
        ndarray of uint8
            Indices into CLASSES, the shape of x.
        """
        g = self.heights_m.shape[0] - 1
        cols = np.clip(np.rint((np.asarray(x) - self.x0_m) / self.cell_m), 0, g).astype(int)
        rows = np.clip(np.rint((np.asarray(z) - self.z0_m) / self.cell_m), 0, g).astype(int)
        return self.labels[rows, cols]


FBM_SIGMAS = (6.0, 14.0, 32.0, 70.0)  # octave i filters with sigma g / FBM_SIGMAS[i]


def fbm(g: int, rng: np.random.Generator) -> np.ndarray:
    """Fractal noise: four octaves of Gaussian-filtered white noise (sigma g / FBM_SIGMAS[i] cells),
    periodic at the borders.

    Parameters
    ----------
    g : int
        Samples a side.
    rng : numpy.random.Generator
        Draws 4 (g, g) standard normal fields, one per octave.

    Returns
    -------
    (g, g) float64
        Unitless, scaled to [0, 1] (min 0, max 1).
    """
    out = np.zeros((g, g))
    for sigma in (g / div for div in FBM_SIGMAS):
        out += ndimage.gaussian_filter(rng.standard_normal((g, g)), sigma, mode="wrap") * sigma ** 0.9
    out -= out.min()
    return out / max(out.max(), 1e-12)


def _periodic_gaussian_response(g: int, sigma: float) -> np.ndarray:
    """DFT (g,) of the unit-sum Gaussian of sigma cells wrapped on a period of g
    cells (the kernel of a circular convolution)."""
    n = np.arange(g)
    d = np.minimum(n, g - n).astype(np.float64)
    k = sum(np.exp(-((d + m * g) ** 2) / (2 * sigma * sigma)) for m in (-1, 0, 1))
    return np.fft.fft(k / k.sum()).real


def fbm_smooth(g: int, rng: np.random.Generator, sigma_cells: float = 0.0) -> np.ndarray:
    """Fractal noise like fbm's (the same number of draws from rng), blurred by a further Gaussian of sigma_cells.

    Filtered as circular convolutions in the frequency domain on a period of G - 1
    cells (a power of two for the sketch's 2^n + 1 grids), so the last row and column
    repeat the first and the cost does not grow with the octaves' sigmas (a direct
    filter's grows with G^2 per sample).

    Parameters
    ----------
    g : int
        G, samples a side.
    rng : numpy.random.Generator
        Draws 4 (G, G) standard normal fields, one per octave.
    sigma_cells : float
        The further blur's sigma in cells; 0: none.

    Returns
    -------
    (G, G) float64
        Unitless, scaled to [0, 1]; row G - 1 repeats row 0, column G - 1 column 0.
    """
    from scipy import fft

    p = g - 1
    total = None
    for div in FBM_SIGMAS:
        sigma = g / div
        spectrum = fft.rfft2(rng.standard_normal((g, g))[:p, :p], workers=-1)
        resp = _periodic_gaussian_response(p, sigma)
        if sigma_cells > 0:
            resp = resp * _periodic_gaussian_response(p, sigma_cells)
        spectrum *= resp[:, None] * (resp[None, : p // 2 + 1] * sigma ** 0.9)
        if total is None:
            total = spectrum
        else:
            total += spectrum
    out = np.pad(fft.irfft2(total, s=(p, p), workers=-1), ((0, 1), (0, 1)), mode="wrap")
    out -= out.min()
    return out / max(out.max(), 1e-12)
