"""Terrain as a heightfield z = f(x, y) on a regular grid: synthetic volcanoes and real DEMs.

Plain NumPy (no Taichi): the simulation copies the grid and its gradients to Taichi fields once.
Node (i, j) lies at (x0 + j dx, y0 + i dy); row 0 is the south edge (DEM files, whose first row
is north, are flipped on reading). Heights between nodes are bilinear.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


class TerrainError(ValueError):
    """A DEM that cannot be read or used (missing file, holes, vent outside)."""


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
            raise TerrainError("grid spacings dx and dy must be positive")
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
            raise TerrainError(f"({x:.1f}, {y:.1f}) m lies off the map, which covers x "
                               f"{x_min:.1f} .. {x_max:.1f} m, y {y_min:.1f} .. {y_max:.1f} m")
        ny, nx = self.z.shape
        j0 = max(0, int(np.floor((x - half_width - self.x0) / self.dx)))
        j1 = min(nx - 1, int(np.ceil((x + half_width - self.x0) / self.dx)))
        i0 = max(0, int(np.floor((y - half_width - self.y0) / self.dy)))
        i1 = min(ny - 1, int(np.ceil((y + half_width - self.y0) / self.dy)))
        if j1 - j0 < 1 or i1 - i0 < 1:
            raise TerrainError(f"the window around ({x:g}, {y:g}) m lies outside the terrain "
                               f"{self.bounds}")
        return Heightfield(self.x0 + j0 * self.dx, self.y0 + i0 * self.dy, self.dx, self.dy,
                           self.z[i0:i1 + 1, j0:j1 + 1])

    def slope_degrees(self) -> np.ndarray:
        fx, fy = self.gradients()
        return np.degrees(np.arctan(np.hypot(fx, fy)))


def terrain_dataset(terrain: Heightfield):
    """The heightfield as an xarray Dataset (written to a run's terrain.nc for renderers)."""
    import xarray as xr

    ny, nx = terrain.shape
    return xr.Dataset({"z": (("y", "x"), terrain.z, {"units": "m"})},
                      coords={"x": terrain.x0 + terrain.dx * np.arange(nx),
                              "y": terrain.y0 + terrain.dy * np.arange(ny)})


# --- reading and writing DEMs -----------------------------------------------------------------
def read_dem(path: str | Path, window: tuple[float, float, float] | None = None) -> Heightfield:
    """Read an ESRI ASCII grid (.asc) or a raster xarray opens (GeoTIFF via rioxarray, netCDF).

    ``window = (x, y, half_width)`` crops around a point before holes are checked, so a DEM
    with NODATA corners can still be used away from them.
    """
    path = Path(path)
    if not path.is_file():
        raise TerrainError(f"DEM file {path} does not exist")
    try:
        if path.suffix.lower() == ".asc":
            x0, y0, dx, dy, z = _read_esri_ascii(path)
        else:
            x0, y0, dx, dy, z = _read_raster(path)
    except TerrainError:
        raise
    except Exception as error:  # any reader failure becomes one clear message
        raise TerrainError(f"DEM file {path} cannot be read: {error}") from error
    if window is None:
        return Heightfield(x0, y0, dx, dy, z)
    x, y, half = window
    grid = _Unchecked(x0, y0, dx, dy, z)
    return grid.crop(x, y, half)


class _Unchecked:
    """A grid that may hold holes, only to be cropped (holes are checked on the result)."""

    def __init__(self, x0, y0, dx, dy, z):
        self.x0, self.y0, self.dx, self.dy, self.z = x0, y0, dx, dy, z

    bounds = Heightfield.bounds
    crop = Heightfield.crop


def _read_esri_ascii(path: Path):
    header = {}
    with path.open() as handle:
        for _ in range(6):
            key, value = handle.readline().split()[:2]
            header[key.lower()] = float(value)
        data = np.loadtxt(handle, dtype=np.float64, ndmin=2)
    ncols, nrows, cell = int(header["ncols"]), int(header["nrows"]), header["cellsize"]
    if data.shape != (nrows, ncols):
        raise TerrainError(f"{path}: the header announces {nrows} x {ncols} values, the file "
                           f"holds {data.shape[0]} x {data.shape[1]}")
    if "xllcenter" in header:
        x0, y0 = header["xllcenter"], header["yllcenter"]
    else:
        x0, y0 = header["xllcorner"] + 0.5 * cell, header["yllcorner"] + 0.5 * cell
    nodata = header.get("nodata_value")
    if nodata is not None:
        data[data == nodata] = np.nan
    return x0, y0, cell, cell, data[::-1].copy()


def _read_raster(path: Path):
    import rioxarray  # noqa: F401  (registers the engine and the .rio accessor)
    import xarray as xr

    if path.suffix.lower() in (".nc", ".nc4", ".netcdf"):
        ds = xr.open_dataset(path)
        name = next(iter(ds.data_vars))
        grid = ds[name]
    else:
        grid = xr.open_dataarray(path, engine="rasterio").squeeze(drop=True)
        if "_FillValue" in grid.attrs:
            grid = grid.where(grid != grid.attrs["_FillValue"])
    x_name = next(n for n in grid.dims if n.lower() in ("x", "lon", "longitude", "easting"))
    y_name = next(n for n in grid.dims if n.lower() in ("y", "lat", "latitude", "northing"))
    grid = grid.transpose(y_name, x_name).sortby(y_name).sortby(x_name)
    x, y = grid[x_name].values, grid[y_name].values
    return float(x[0]), float(y[0]), float(x[1] - x[0]), float(y[1] - y[0]), \
        grid.values.astype(np.float64)


def write_esri_ascii(terrain: Heightfield, path: str | Path) -> None:
    ny, nx = terrain.z.shape
    if terrain.dx != terrain.dy:
        raise TerrainError("the ESRI ASCII grid needs square cells")
    header = (f"ncols {nx}\nnrows {ny}\nxllcenter {terrain.x0!r}\nyllcenter {terrain.y0!r}\n"
              f"cellsize {terrain.dx!r}\nNODATA_value -9999\n")
    body = "\n".join(" ".join(f"{v:.6f}" for v in row) for row in terrain.z[::-1])
    Path(path).write_text(header + body + "\n")


# --- synthetic volcanoes (seeded) -------------------------------------------------------------
def _smooth_noise(rng, shape, scale_cells: float) -> np.ndarray:
    """Random field smoothed over ~scale_cells (Gaussian filter in Fourier space; at most a
    sixth of the grid), zero mean and unit standard deviation."""
    scale_cells = min(scale_cells, min(shape) / 6.0)
    noise = rng.standard_normal(shape)
    ky = np.fft.fftfreq(shape[0])[:, None]
    kx = np.fft.fftfreq(shape[1])[None, :]
    smooth = np.real(np.fft.ifft2(np.fft.fft2(noise) * np.exp(-2 * (np.pi * scale_cells) ** 2
                                                              * (kx**2 + ky**2))))
    smooth -= smooth.mean()
    return smooth / (smooth.std() or 1.0)


def volcano_flank(size: float = 8000.0, cell: float = 20.0, relief: float = 800.0,
                  roughness: float = 0.08, valleys: int = 5, seed: int = 1) -> Heightfield:
    """A volcano flank for models 1-2: a slope falling from the summit (south) northwards,
    with radial valleys and ridges that split flows, and small-scale roughness."""
    rng = np.random.default_rng(seed)
    n = int(round(size / cell)) + 1
    y, x = np.meshgrid(np.linspace(0, size, n), np.linspace(0, size, n), indexing="ij")
    summit = np.array([0.5 * size, -0.35 * size])
    distance = np.hypot(x - summit[0], y - summit[1])
    azimuth = np.arctan2(y - summit[1], x - summit[0])
    cone = relief * np.exp(-distance / (0.55 * size))
    cone -= cone.min()
    phases = rng.uniform(0, 2 * np.pi, 2)
    corrugation = np.cos(valleys * (azimuth - np.pi / 2) * 6 + phases[0]) \
        + 0.5 * np.cos(valleys * 1.7 * (azimuth - np.pi / 2) * 6 + phases[1])
    ridges = 0.04 * relief * corrugation * np.clip(distance / size, 0, 1)
    bumps = roughness * relief * 0.25 * _smooth_noise(rng, x.shape, 300.0 / cell)
    return Heightfield(0.0, 0.0, cell, cell, cone + ridges + bumps)


def shield_volcano(size: float = 3000.0, cell: float = 5.0, relief: float = 400.0,
                   crater_radius: float = 60.0, crater_depth: float = 40.0,
                   side_craters: int = 2, roughness: float = 0.02, seed: int = 3) -> Heightfield:
    """A Hawaiian-type shield for model 3: gentle lower and steeper upper reaches, erosion-like
    radial gullies, a summit crater at the centre and smaller craters beside it."""
    rng = np.random.default_rng(seed)
    n = int(round(size / cell)) + 1
    y, x = np.meshgrid(np.linspace(-size / 2, size / 2, n), np.linspace(-size / 2, size / 2, n),
                       indexing="ij")
    rho = np.hypot(x, y)
    azimuth = np.arctan2(y, x)
    scale = 0.45 * size
    shield = relief * (1.0 / (1.0 + (rho / scale) ** 2) ** 1.5)
    gullies = 0.015 * relief * np.cos(23 * azimuth + rng.uniform(0, 2 * np.pi)) \
        * np.clip((rho - 2 * crater_radius) / scale, 0, 1)
    z = shield + gullies
    z -= crater_depth * np.exp(-(rho / crater_radius) ** 4)  # flat-floored summit crater
    for k in range(side_craters):
        angle = rng.uniform(0, 2 * np.pi)
        centre = (2.8 + 1.2 * k) * crater_radius * np.array([np.cos(angle), np.sin(angle)])
        r_small = crater_radius * rng.uniform(0.3, 0.5)
        z -= 0.4 * crater_depth * np.exp(-((np.hypot(x - centre[0], y - centre[1])) / r_small) ** 4)
    z += roughness * relief * _smooth_noise(rng, x.shape, 40.0 / cell)
    return Heightfield(-size / 2, -size / 2, cell, cell, z - z.min())


def inclined_plane(size: float, cell: float, slope_degrees: float) -> Heightfield:
    """A plane falling along +x at the given slope (z = 0 at x = 0)."""
    n = int(round(size / cell)) + 1
    x = np.linspace(-size / 2, size / 2, n)
    z = np.tile(-np.tan(np.radians(slope_degrees)) * x, (n, 1))
    return Heightfield(-size / 2, -size / 2, cell, cell, z)
