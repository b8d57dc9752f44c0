"""Terrain as a heightfield z = f(x, y) on a regular grid.

Plain NumPy (no Taichi): the simulation copies the grid and its gradients to Taichi fields once.
Node (i, j) lies at (x0 + j dx, y0 + i dy); row 0 is the south edge (DEM files, whose first row
is north, are flipped on reading: dem.py). Heights between nodes are bilinear. The seeded
synthetic volcanoes of the paper's models are in synthetic_volcanoes.py.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import OffMapError, TerrainError


@dataclass(frozen=True)
class Heightfield:
    x0: float
    y0: float
    dx: float
    dy: float
    z: np.ndarray  # (ny, nx), row 0 at y0

    def __post_init__(self):
        z = np.asarray(self.z, dtype=np.float64)
        if z.ndim != 2 or min(z.shape) < 2:
            raise TerrainError(f"a heightfield needs a 2-D grid of at least 2 x 2, got {z.shape}")
        if not np.isfinite(z).all():
            holes = int((~np.isfinite(z)).sum())
            raise TerrainError(f"the heightfield has {holes} cells without data (NODATA holes); "
                               "crop a window that avoids them or fill them first")
        if self.dx <= 0 or self.dy <= 0:
            raise TerrainError(f"grid spacings dx and dy must be positive, got {self.dx:g} and "
                               f"{self.dy:g} m")
        object.__setattr__(self, "z", z)

    @property
    def shape(self) -> tuple[int, int]:
        return self.z.shape

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the nodes."""
        ny, nx = self.z.shape
        return self.x0, self.x0 + (nx - 1) * self.dx, self.y0, self.y0 + (ny - 1) * self.dy

    def contains(self, x, y) -> np.ndarray:
        x_min, x_max, y_min, y_max = self.bounds
        return (np.asarray(x) >= x_min) & (np.asarray(x) <= x_max) & \
            (np.asarray(y) >= y_min) & (np.asarray(y) <= y_max)

    def height(self, x, y) -> np.ndarray:
        """Bilinear height at points (x, y) inside the grid."""
        ny, nx = self.z.shape
        u = np.clip((np.asarray(x, dtype=float) - self.x0) / self.dx, 0, nx - 1 - 1e-9)
        v = np.clip((np.asarray(y, dtype=float) - self.y0) / self.dy, 0, ny - 1 - 1e-9)
        j, i = np.floor(u).astype(int), np.floor(v).astype(int)
        a, b = u - j, v - i
        z = self.z
        return ((1 - a) * (1 - b) * z[i, j] + a * (1 - b) * z[i, j + 1]
                + (1 - a) * b * z[i + 1, j] + a * b * z[i + 1, j + 1])

    def gradients(self) -> tuple[np.ndarray, np.ndarray]:
        """(df/dx, df/dy) at the nodes (central differences, one-sided at the edges)."""
        fy, fx = np.gradient(self.z, self.dy, self.dx)
        return fx, fy

    def crop(self, x: float, y: float, half_width: float) -> "Heightfield":
        """The part of the grid within half_width of (x, y) (a window around a vent)."""
        x_min, x_max, y_min, y_max = self.bounds
        if not (x_min <= x <= x_max and y_min <= y <= y_max):
            raise OffMapError(f"({x:.1f}, {y:.1f}) m lies off the map, which covers x "
                               f"{x_min:.1f} .. {x_max:.1f} m, y {y_min:.1f} .. {y_max:.1f} m")
        ny, nx = self.z.shape
        j0 = max(0, int(np.floor((x - half_width - self.x0) / self.dx)))
        j1 = min(nx - 1, int(np.ceil((x + half_width - self.x0) / self.dx)))
        i0 = max(0, int(np.floor((y - half_width - self.y0) / self.dy)))
        i1 = min(ny - 1, int(np.ceil((y + half_width - self.y0) / self.dy)))
        if j1 - j0 < 1 or i1 - i0 < 1:
            raise OffMapError(f"the window around ({x:g}, {y:g}) m lies outside the terrain "
                               f"{self.bounds}")
        return Heightfield(self.x0 + j0 * self.dx, self.y0 + i0 * self.dy, self.dx, self.dy,
                           self.z[i0:i1 + 1, j0:j1 + 1])


def terrain_dataset(terrain: Heightfield):
    """The heightfield as an xarray Dataset (written to a run's terrain.nc for renderers)."""
    import xarray as xr

    ny, nx = terrain.shape
    return xr.Dataset({"z": (("y", "x"), terrain.z, {"units": "m"})},
                      coords={"x": terrain.x0 + terrain.dx * np.arange(nx),
                              "y": terrain.y0 + terrain.dy * np.arange(ny)})
